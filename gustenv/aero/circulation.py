"""The bound-circulation problem: AIC assembly, its LU, right-hand side and induced velocities.

No-penetration at every collocation point (frame G)::

    Σ_r A[c, r] Γ_r = −(V_bg − V_body + V_wake) · n_c

with ``A`` the normal velocity induced at collocation point c by ring r of unit circulation.
In a *steady* solve the Kutta condition is folded into ``A``: each wake strip ring carries its
trailing-edge ring's circulation, so its influence is added to that ring's column
(:class:`SteadyStrip`).
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from scipy.linalg import lu_factor, lu_solve
from scipy.linalg.lapack import dgetrs as _getrs

from gustenv.aero import _fastpath, _kernels
from gustenv.aero.farfield import _grid_layout
from gustenv.aero.lattice import Lattice

__all__ = ["BoundSystem", "DirectBound", "SteadyStrip", "steady_strip", "ring_velocities",
           "normalwash"]


class SteadyStrip(NamedTuple):
    """The wake of a steady solve as ring grids for the blocked kernels: one straight ring
    per trailing-edge panel, from the trailing-edge ring line to the far ends (G), folded
    into the column of that panel's ring ``te``."""

    verts: np.ndarray      #: (3, nv) vertices [m], surface by surface, rows (TE line, ends)
    off: np.ndarray        #: (n_surf,) first vertex of each strip
    rows: np.ndarray       #: (n_surf,) ones
    cols: np.ndarray       #: (n_surf,) trailing-edge panels N of each surface
    ring_off: np.ndarray   #: (n_surf,) first strip ring of each surface
    te: np.ndarray         #: (sum N,) the bound ring owning each strip ring


def steady_strip(lattice: Lattice, te_lines, ends) -> SteadyStrip:
    """The :class:`SteadyStrip` from each surface's trailing-edge ring line ``te_lines[k]``
    to ``ends[k]`` ((N+1, 3) each, G [m])."""
    lay = _grid_layout(tuple((1, s.n) for s in lattice.surfaces))
    verts = np.concatenate([np.concatenate([t, e]) for t, e in zip(te_lines, ends)])
    # ring_off writable like a lattice's offsets: one numba specialisation of the kernels
    return SteadyStrip(np.ascontiguousarray(verts.T), lay["off"], lay["rows"], lay["cols"],
                       np.array(lay["goff"]), np.concatenate(lattice.geometry.te_rings))


def ring_velocities(targets, verts, off, rows, cols, ring_off, core, rc4) -> tuple:
    """(v, hit): velocity v (nr, 3, nt) [1/m] at ``targets`` (nt, 3) [m] per unit
    circulation of rings laid out as grids, and the first target on a segment (−1: none)
    (:func:`~gustenv.aero._kernels.grid_ring_velocity_blocked`)."""
    out = np.empty((int(ring_off[-1] + rows[-1] * cols[-1]), 3, targets.shape[0]))
    hit = _kernels.grid_ring_velocity_blocked(targets, verts, off, rows, cols, ring_off, core,
                                              rc4, out)
    return out, hit


def normalwash(targets, normals, *grids) -> tuple:
    """(A, hit): the normal-wash A (nt, nr) [1/m] along ``normals`` (nt, 3) of unit-circulation
    rings at ``targets``; ``grids`` and ``hit`` as :func:`ring_velocities`."""
    v, hit = ring_velocities(targets, *grids)
    return np.einsum("rxt,tx->tr", v, normals), hit


@lru_cache(maxsize=16)
def _probe(n: int) -> np.ndarray:
    """Up to 8 vertex indices spread over 0..n-1 (the rigid fit's quick distance checks)."""
    p = np.unique(np.linspace(0, n - 1, 8).astype(np.int64))
    p.setflags(write=False)
    return p


class RigidReference:
    """Ring vertices (nv, 3) of a lattice, kept to recognise a later lattice as a rigid
    motion of them: :meth:`match` returns the best-fit rotation (Kabsch) when every vertex
    is within ``tol`` of the fitted rigid motion — and, given the panel ``normals`` (nb, 3)
    here and a ``normal_tol``, every normal within that angle [rad] of its rotated
    reference (a deflected control surface turns its panels' normals far more than the
    bending that moves its vertices as much)."""

    def __init__(self, verts: np.ndarray, normals: np.ndarray | None = None):
        self.normals = None if normals is None else normals.copy()
        self.last_error = np.inf     # residual [m] of the last successful match
        self.probe = _probe(verts.shape[0])
        self.verts, self.radii, self.extent, self.probe_d = _fastpath.rigid_reference(
            verts, self.probe)

    def match(self, verts: np.ndarray, tol: float, normals: np.ndarray | None = None,
              normal_tol: float | None = None):
        """Rotation R (3, 3) with verts ≈ R·ref + t within ``tol`` [m] (at least 1e-12 of the
        extent: round-off) and, with ``normal_tol``, ``normals`` within ``normal_tol`` [rad]
        of R·(reference normals); else None. A match leaves its largest vertex residual
        [m] in ``last_error``."""
        if verts.shape != self.verts.shape:
            return None
        tol = max(tol, 1e-12 * self.extent)
        # necessary conditions first (a rigid motion keeps the distances between a few
        # spread-out vertices, then every distance from the centroid), then the fit
        err, rot = _fastpath.rigid_fit(verts, self.probe, self.probe_d, self.verts,
                                       self.radii, 2.0 * tol)
        if not err <= tol:
            return None
        if normal_tol is not None and self.normals is not None:
            turned = np.einsum("ij,ij->i", normals, self.normals @ rot.T)
            if not turned.min() >= np.cos(normal_tol):
                return None
        self.last_error = err
        return rot


class BoundSystem:
    """Assembles and factors the AIC of a lattice, reusing it when the geometry repeats.

    The AIC (normal-wash per unit ring circulation) is invariant under rigid motion of the
    whole lattice. So when the new lattice vertices are the cached ones moved rigidly —
    best-fit rotation R and translation (Kabsch), largest residual at most ``reuse_tol`` —
    the LU is reused: a rigid aircraft translating and rotating in G is factored once. With
    it goes the bound velocity matrix at the force points (velocity per unit ring
    circulation, covariant: rotated by R), built at the first reuse when ``reuse_tol`` is 0
    and at every factorisation when it is > 0. Without a reuse the force-point velocities
    are summed directly over the bound segments once Γ is known.

    A ``reuse_tol`` > 0 is an approximation for deforming lattices: the AIC, LU and velocity
    matrix of the cached geometry are used for any lattice within ``reuse_tol`` of a rigid
    motion of it (error ∝ the residual; measured in ``tests/aero/test_reuse.py``). The
    velocity matrix may have a tighter tolerance of its own, ``velocity_tol``; it is then
    rebuilt at the current geometry, without refactoring, when only it is out of tolerance.
    The strategy's settings are validated by :class:`~gustenv.aero.numerics.DirectSolve`.

    Parameters
    ----------
    core : float
        Vortex core cut-off radius [m].
    reuse_tol : float or None
        Largest vertex residual [m] of the rigid fit for reuse of the AIC and LU (0: exact
        rigid motion only, up to round-off of 1e-12 times the lattice extent; None: never
        reuse).
    rc : float
        Smooth (Vatistas) core radius [m]; 0 for the hard cut-off only.
    refine : int
        For a new (deformed) geometry, at most this many steps of iterative refinement with
        the cached LU, ``Γ += LU⁻¹ (b − A Γ)``, before a fresh factorisation; accepted only
        when the last correction is at round-off (≤ 4 ε max|Γ|), so the result is the direct
        solution to round-off. Within an FSI step the AIC changes by ~1e-6 relative and two or
        three steps suffice. 0: factor every new geometry. Not used when ``reuse_tol`` > 0
        (a new geometry is then factored to become the reference).
    velocity_tol : float or None
        The same for the bound velocity matrix (default: ``reuse_tol``; at most it).
    normal_tol : float or None
        With ``reuse_tol`` > 0, the LU is reused only if every panel normal is also within
        this angle [rad] of its rotated reference (:meth:`RigidReference.match`): a
        deflected flap turns its normals by the deflection while moving its vertices only
        deflection × flap chord.
    increment_tol : float or None
        Tolerance [m] of the refined solver's increment velocity matrix
        (:meth:`increment_matrix`).
    """

    def __init__(self, core: float, reuse_tol: float | None = 0.0, rc: float = 0.0,
                 refine: int = 6, velocity_tol: float | None = None,
                 normal_tol: float | None = None, increment_tol: float | None = None):
        self.normal_tol = None if normal_tol is None else float(normal_tol)
        self.refine = int(refine)
        self.refinements = 0         # solves accepted from refinement
        self.factorisations = 0
        self.velocity_matrices = 0   # bound velocity matrices built
        self.core = float(core)
        self.rc4 = float(rc) ** 4
        self.reuse_tol = None if reuse_tol is None else float(reuse_tol)
        self.velocity_tol = self.reuse_tol if velocity_tol is None else float(velocity_tol)
        self._lu_ref: RigidReference | None = None      # geometry of the cached LU
        self._lu = None
        self._vel_ref: RigidReference | None = None     # geometry of the velocity matrix
        self._bvel = None            # (nb, 3 * nf) velocity matrix, in _vel_ref's frame
        self._last_aic = None        # (ring vertices, AIC) of the last unsteady assembly
        self.assemblies = 0
        self.increment_tol = None if increment_tol is None else float(increment_tol)
        self._inc_ref: RigidReference | None = None     # geometry of the increment matrix
        self._inc = None

    def _assemble(self, lattice: Lattice, strip):
        g = lattice.geometry
        last = self._last_aic
        if (strip is None and last is not None and last[0].shape == g.ring_verts.shape
                and np.array_equal(last[0], g.ring_verts)):
            return last[1]                  # the same geometry as the last assembly
        self.assemblies += 1
        aic, hit = normalwash(g.colloc, g.normals, g.ring_verts, g.grid_off, g.grid_rows,
                              g.grid_cols, g.offsets[:-1], self.core, self.rc4)
        if hit >= 0:
            self._raise_crossing(lattice, int(hit))
        if strip is not None:
            aic[:, strip.te] += normalwash(g.colloc, g.normals, *strip[:5], self.core,
                                           self.rc4)[0]
            self._last_aic = None
        else:
            self._last_aic = (g.ring_verts.copy(), aic)
        return aic

    def _factor(self, aic, lattice: Lattice, strip):
        self.factorisations += 1
        lu = lu_factor(aic, check_finite=True)
        diag = np.abs(np.diag(lu[0]))
        if not (diag > 1e-14 * diag.max()).all():
            i = int(np.argmin(diag))
            raise ValueError(f"the influence matrix is singular near {lattice.locate_panel(i)}:"
                             " overlapping or folded panels")
        self._bvel = self._vel_ref = None
        if strip is not None:
            self._lu_ref, self._lu = None, None
        else:
            g = lattice.geometry
            self._lu_ref, self._lu = RigidReference(g.ring_verts.T, g.normals), lu
            if self.reuse_tol:
                self._set_velocity_matrix(lattice, self._lu_ref)
        return lu

    def _set_velocity_matrix(self, lattice: Lattice, ref: RigidReference):
        self.velocity_matrices += 1
        self._bvel, self._vel_ref = self._velocity_matrix(lattice), ref

    def _velocity_matrix(self, lattice: Lattice) -> np.ndarray:
        """(nb, 3 * nf) velocity at the force points per unit ring Γ:
        ``(gamma @ m).reshape(3, nf).T`` is the bound-induced velocity there (nf, 3)."""
        g = lattice.geometry
        v, _ = ring_velocities(g.force_points, g.ring_verts, g.grid_off, g.grid_rows,
                               g.grid_cols, g.offsets[:-1], self.core, self.rc4)
        return v.reshape(v.shape[0], -1)

    def steady_velocity(self, lattice: Lattice, gamma: np.ndarray,
                        strip: SteadyStrip) -> np.ndarray:
        """Velocity (nf, 3) [m/s] induced at the force points by the bound rings of
        circulation ``gamma`` (nb,) and the steady ``strip`` (carrying the trailing-edge
        rings' circulation)."""
        w, _ = ring_velocities(lattice.geometry.force_points, *strip[:5], self.core, self.rc4)
        v = gamma @ self._velocity_matrix(lattice) + gamma[strip.te] @ w.reshape(w.shape[0], -1)
        return v.reshape(3, -1).T

    def _velocities(self, lattice: Lattice, verts: np.ndarray, lu_rot: np.ndarray):
        """(bvel, rot) for a lattice the cached LU serves (rotation ``lu_rot`` from its
        geometry): the velocity matrix reused within ``velocity_tol`` of a rigid motion of its
        geometry, else built at this one."""
        if self._bvel is not None:
            # the LU's fit serves when the matrix shares its geometry and is close enough
            same = (self._vel_ref is self._lu_ref
                    and self._lu_ref.last_error <= max(self.velocity_tol,
                                                       1e-12 * self._lu_ref.extent))
            rot = lu_rot if same else self._vel_ref.match(verts, self.velocity_tol)
            if rot is not None:
                return self._bvel, rot
        self._set_velocity_matrix(lattice, RigidReference(verts))
        return self._bvel, np.eye(3)

    def circulation(self, lattice: Lattice, rhs: np.ndarray, strip=None):
        """Γ (nb,) solving ``A Γ = rhs`` for ``lattice`` (with a folded steady ``strip``).

        Reuses the cached LU after a rigid motion (within ``reuse_tol``); otherwise assembles
        the AIC and refines with the cached LU (see ``refine``), factoring afresh when that
        does not converge.

        Returns
        -------
        gamma : (nb,) float64
        reused : None or (bvel, rot)
            The bound velocity matrix (:meth:`_velocity_matrix` layout) when there is one —
            on a reuse, or after a factorisation with ``reuse_tol`` > 0 — and the rotation
            taking its velocities to the current frame.
        """
        if strip is None and self._lu_ref is not None and self.reuse_tol is not None:
            verts = lattice.geometry.ring_verts.T
            rot = self._lu_ref.match(verts, self.reuse_tol, lattice.geometry.normals,
                                     self.normal_tol)
            if rot is not None:
                return self.solve(self._lu, rhs), self._velocities(lattice, verts, rot)
        aic = self._assemble(lattice, strip)
        lu = self._lu
        # with reuse_tol > 0 a fresh factorisation becomes the new reference geometry, so the
        # next sub-iterations (within reuse_tol of it) reuse it; refinement would keep an old one
        if (strip is None and self.refine and not self.reuse_tol and lu is not None
                and lu[0].shape == aic.shape):
            x = self.solve(lu, rhs)
            prev = np.inf
            for _ in range(self.refine):
                dx = self.solve(lu, rhs - aic @ x)
                x += dx
                step = float(np.abs(dx).max())
                if step <= 4.0 * np.finfo(float).eps * float(np.abs(x).max()):
                    self.refinements += 1
                    return x, None
                if not step < 0.1 * prev:             # not converging fast: refactor
                    break
                prev = step
        gamma = self.solve(self._factor(aic, lattice, strip), rhs)
        if strip is None and self._bvel is not None:    # built with the factorisation
            return gamma, (self._bvel, np.eye(3))
        return gamma, None

    # -- for a refined solve (:class:`~gustenv.aero.refined.RefinedBound`): the cached LU
    #    whatever the lattice it was factored for, corrected by the caller against the
    #    current lattice's normal-wash, and a velocity matrix that only carries increments of Γ
    def cached_lu(self, lattice: Lattice):
        """The LU of the last factorisation (of any earlier lattice of this size), or a
        factorisation of ``lattice`` when there is none. The AIC is invariant under rigid
        motion and changes by ~1e-5 relative as the HALE bends in turbulence, so one
        refinement step against the exact normal-wash makes it exact to ~1e-10."""
        if self._lu is None or self._lu[0].shape[0] != lattice.n_panels:
            return self.refactor(lattice)
        return self._lu

    def refactor(self, lattice: Lattice):
        """Assemble and factor the AIC of ``lattice`` (it becomes the cached LU)."""
        return self._factor(self._assemble(lattice, None), lattice, None)

    def increment_matrix(self, lattice: Lattice):
        """(bvel, rot): a bound velocity matrix at the force points (:meth:`_velocity_matrix`
        layout) kept while ``lattice`` is within ``increment_tol`` [m] of a rigid motion of
        the geometry it was built for, and the rotation to the current frame; rebuilt here
        otherwise. It multiplies only changes of Γ within a time step (a refinement's
        correction, an FSI sub-iteration's update), so its error enters scaled by them —
        and it is kept in float32 (half the memory traffic of the product)."""
        verts = lattice.geometry.ring_verts.T
        if self._inc is not None and self.increment_tol is not None:
            rot = self._inc_ref.match(verts, self.increment_tol)
            if rot is not None:
                return self._inc, rot
        self.velocity_matrices += 1
        self._inc = self._velocity_matrix(lattice).astype(np.float32)
        self._inc_ref = RigidReference(verts)
        return self._inc, np.eye(3)

    def _raise_crossing(self, lattice: Lattice, t: int):
        g = lattice.geometry
        p = g.colloc[t]
        d = g.seg_b - g.seg_a
        u = np.clip(np.einsum("ij,ij->i", p - g.seg_a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
        dist = np.linalg.norm(p - (g.seg_a + u[:, None] * d), axis=1)
        s = int(np.argmin(dist))
        owner = g.ring_p[s] if g.ring_p[s] >= 0 else g.ring_m[s]
        raise ValueError(
            f"surfaces cross or coincide: the collocation point of {lattice.locate_panel(t)} "
            f"at {p.tolist()} m lies within the vortex core ({self.core:.3g} m) of a bound "
            f"segment of {lattice.locate_panel(int(owner))} (distance {dist[s]:.3g} m)")

    @staticmethod
    def solve(lu, rhs: np.ndarray) -> np.ndarray:
        """Γ (nb,) for the right-hand side (nb,)."""
        x, info = _getrs(lu[0], lu[1], rhs)
        if info != 0:
            return lu_solve(lu, rhs, check_finite=False)
        return x


class DirectBound:
    """Γ and the bound velocity at the force points of an unsteady solve from the LU of the
    current lattice (:class:`BoundSystem`, a :class:`~gustenv.aero.numerics.DirectSolve`);
    the interface of :class:`~gustenv.aero.refined.RefinedBound`."""

    def __init__(self, system: BoundSystem):
        self.system = system

    def solve(self, lattice: Lattice, rhs: np.ndarray, step: int, bound_pass) -> tuple:
        """(Γ (nb,), bound velocity at the force points (nf, 3) [m/s], G) for ``lattice`` and
        the right-hand side ``rhs`` (nb,): from the bound velocity matrix when the system
        has one for this lattice, else ``bound_pass(gamma, targets, surfaces)``. ``step`` is
        not used (the interface of the refined solver)."""
        gamma, reused = self.system.circulation(lattice, rhs)
        if reused is not None:
            bvel, rot = reused
            return gamma, (gamma @ bvel).reshape(3, -1).T @ rot.T
        g = lattice.geometry
        nc = g.colloc.shape[0]
        return gamma, bound_pass(gamma, g.force_points, g.target_surface[nc:])
