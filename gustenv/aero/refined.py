"""Refined bound solves: a cached LU corrected against the current lattice, and FSI
sub-iterations as increments (:class:`~gustenv.aero.numerics.RefinedSolve`).

The AIC (normal-wash per unit ring circulation) is invariant under rigid motion and changes
little as a lattice bends: on the HALE in turbulence the LU of step 1, 80 steps later, gives Γ
within 2e-5 of the exact solution, and one refinement step within 3e-10 (with the controls
moved ±0.05 rad every step: 2e-3 and 4e-5). So the **first solve of a time step** takes
``Γ₀ = LU⁻¹ b`` from the cached LU, whatever lattice it was factored for, evaluates the bound
rings at Γ₀ at all solve targets in one pass (the caller's ``bound_pass``, the far-wake
kernel) — the exact normal-wash ``A Γ₀`` at the collocation points and the bound velocity at
the force points — and refines, ``Γ += LU⁻¹ (b − A Γ)`` (Golub & Van Loan, *Matrix
Computations*, §3.5.3), until the correction is within ``refine_tol`` of max |Γ|; after
:data:`REFINE_PASSES` passes without that it factors the current AIC. The bound velocity
follows the correction through a velocity matrix that only ever multiplies such small
changes of Γ (float32, reused within its own tolerance of a rigid motion).

**Later solves of the step** — FSI sub-iterations, whose lattice stays within
``anchor_tol`` of a rigid motion R of the first solve's — are increments on it:
``ΔΓ = LU⁻¹ (b − b₀)`` and the bound velocity ``R v₀ + (velocity matrix) ΔΓ``; their error
is first order in the lattice's non-rigid motion since the first solve.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from gustenv.aero import _fastpath
from gustenv.aero.circulation import BoundSystem, RigidReference
from gustenv.aero.lattice import Lattice

__all__ = ["RefinedBound", "REFINE_PASSES"]

#: Refinement passes of a first solve before the AIC is factored afresh.
REFINE_PASSES = 3

_EYE = np.eye(3)


class _Anchor:
    """The first solve of a time step: the step id, the ring vertices (for the rigid fit of
    a later lattice), Γ and the right-hand side, the bound velocity at the force points (G),
    and the velocity matrix for increments with the rotation from its frame to this
    lattice's."""

    __slots__ = ("step", "ref", "gamma", "rhs", "v_bound", "bvel", "rot")

    def __init__(self, step, ref, gamma, rhs, v_bound, bvel, rot):
        self.step, self.ref, self.gamma, self.rhs = step, ref, gamma, rhs
        self.v_bound, self.bvel, self.rot = v_bound, bvel, rot

    def velocity(self, dg, rot=_EYE):
        """Bound velocity (nf, 3) at the force points for Γ = this Γ + ``dg`` (nb,), on a
        lattice moved rigidly by ``rot`` (3, 3) from this one."""
        w = dg.astype(self.bvel.dtype) @ self.bvel
        out = np.empty_like(self.v_bound)
        _fastpath.rotated_sum(self.v_bound, rot, w, rot @ self.rot, out)
        return out


class RefinedBound:
    """Γ and the bound velocity at the force points of unsteady solves (module docstring).

    Parameters
    ----------
    system : BoundSystem
        Holds the cached LU and the increment velocity matrix (its ``increment_tol``).
    refine_tol : float
        Relative size of the last refinement correction accepted (> 0).
    anchor_tol : float or None
        Largest rigid-fit residual [m] of a later solve's lattice from the step's first for
        an increment (None: every solve is a first solve).
    """

    def __init__(self, system: BoundSystem, refine_tol: float, anchor_tol: float | None):
        self.system = system
        self.refine_tol = refine_tol
        self.anchor_tol = anchor_tol
        self._anchor: _Anchor | None = None

    def solve(self, lattice: Lattice, rhs: np.ndarray, step: int,
              bound_pass: Callable) -> tuple:
        """(Γ (nb,), bound velocity at the force points (nf, 3) [m/s], G) for ``lattice``
        and the right-hand side ``rhs`` (nb,) of time step ``step``. ``bound_pass(gamma,
        targets, surfaces)`` evaluates the bound rings of ``lattice`` at points (n, 3)
        lying on the given surfaces."""
        a = self._anchor
        if a is not None and a.step == step and self.anchor_tol is not None:
            rot = a.ref.match(lattice.geometry.ring_verts.T, self.anchor_tol)
            if rot is not None:              # an increment on the step's first solve
                dg = self.system.solve(self.system.cached_lu(lattice), rhs - a.rhs)
                return a.gamma + dg, a.velocity(dg, rot)
        a = self._anchor = self._first_solve(lattice, rhs, step, bound_pass)
        return a.gamma, a.v_bound

    def _first_solve(self, lattice, rhs, step, bound_pass) -> _Anchor:
        g = lattice.geometry
        nc = g.colloc.shape[0]
        sysm = self.system
        lu = sysm.cached_lu(lattice)
        gamma = sysm.solve(lu, rhs)
        u = bound_pass(gamma, g.targets, g.target_surface)
        u_c, v_bound = u[:nc], u[nc:]
        moved = np.zeros_like(gamma)         # Γ's change since v_bound was evaluated
        for k in range(REFINE_PASSES + 1):
            if k == REFINE_PASSES:           # not converging: factor this lattice's AIC
                gamma = sysm.solve(sysm.refactor(lattice), rhs)
                v_bound = bound_pass(gamma, g.force_points, g.target_surface[nc:])
                moved[:] = 0.0
                break
            dg = sysm.solve(lu, rhs - np.einsum("ij,ij->i", u_c, g.normals))
            gamma = gamma + dg
            moved += dg
            if np.abs(dg).max() <= self.refine_tol * np.abs(gamma).max():
                break
            u_c = bound_pass(gamma, g.colloc, g.target_surface[:nc])
        bvel, rot = sysm.increment_matrix(lattice)
        a = _Anchor(step, RigidReference(g.ring_verts.T), gamma, rhs, v_bound, bvel, rot)
        a.v_bound = a.velocity(moved)
        return a
