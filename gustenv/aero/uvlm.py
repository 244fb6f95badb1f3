"""The vortex-lattice solver: steady VLM and unsteady UVLM with a background-convected wake.

Use::

    uvlm = UVLM(lattice, dt=0.025, rho=1.225, background=wind, wake_rows=20)
    res0 = uvlm.initialise(t=0.0, mode="steady")     # or "impulsive"
    for n in range(1, 100):
        res = uvlm.step(new_lattice, t=n * 0.025)     # advance() then solve()

``step`` = :meth:`UVLM.advance` (convect the wake with the background flow and shed a row)
followed by :meth:`UVLM.solve` (attach the wake to the given geometry, solve Γ, compute the
loads). A coupled (FSI) step calls ``advance`` once and ``solve`` as often as it iterates.
:meth:`UVLM.steady` is a stateless steady VLM with a straight wake (horseshoe by default).

Time step and chordwise panel: the wake is attached to the trailing-edge ring line, a quarter
panel behind the trailing edge, so the vortex shed in a step sits Δx/4 behind it — the usual
quarter of the step's wake panel ``U dt`` only when ``U dt`` equals the chordwise panel Δx.
Away from that the unsteady loads carry an O(1) error: in the 2D limit against Theodorsen
(plunge, k = 0.5, M = 16) ``U dt = 4 Δx`` puts the lift 32 % low and the moment about 30 %
chord 89 % off, ``U dt = 2 Δx`` 12 % and 35 %, ``U dt = Δx`` 0.04 % and 0.2 %; at M = 4,
``U dt = Δx / 2`` gives +10 % and 17 %. Refine M and dt together
(``docs/torsion/README.md``).
"""

from __future__ import annotations

import numpy as np

from gustenv.aero.background import Background, PointBlock
from gustenv.aero.circulation import (BoundSystem, segment_gamma, velocity_from_segments,
                                      wake_strip_segments)
from gustenv.aero.farfield import PRECISIONS, far_wake_velocity, pack_far_wake, pack_lattice
from gustenv.aero.forces import AeroResult, compute_loads
from gustenv.aero import _fastpath
from gustenv.aero.lattice import Lattice
from gustenv.aero.nearfield import pack_extended, pack_near
from gustenv.aero.refined import RefinedBound
from gustenv.aero.wake import Wake, velocity_from_grids, wake_grids

__all__ = ["UVLM"]

#: Length of the "horseshoe" wake relative to the lattice extent (closing vortex this far).
HORSESHOE_FACTOR = 1e6

#: Bound solvers of an unsteady solve (see :class:`UVLM`).
BOUND_SOLVERS = ("direct", "refined")

def _positive(name, value):
    v = float(value)
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be finite and > 0; got {value!r}")
    return v


class UVLM:
    """Unsteady vortex-lattice solver for a :class:`~gustenv.aero.Lattice`.

    Parameters
    ----------
    lattice : Lattice
        Initial geometry (frame G). Later geometry comes in through ``solve``/``step``; it
        must keep the surfaces, their order and sizes.
    dt : float
        Time step [s] (> 0).
    rho : float
        Air density [kg/m³].
    background : None, object with ``velocity(points, t)``, or callable
        Ambient flow in G [m/s] (None: still air).
    wake_rows : int or None
        Wake truncation: rows kept per surface (None: unlimited).
    core_radius : float
        Hard vortex-core cut-off [m]: no induction closer than this to a segment.
    smooth_core : float
        Radius [m] of a smooth Vatistas (n = 2) core on every vortex segment, bound and wake
        (0: off). A few percent of a chord keeps a wake vortex that passes close to a
        collocation point (a tail or fin in the wing's wake) from inducing a spike.
    gamma_dot_order : {1, 2}
        Backward-difference order of Γ̇ in the unsteady force.
    aic_reuse_tol : float or None
        The LU and bound velocity matrix are reused when the lattice has only moved rigidly
        (residual of the best rigid fit ≤ this [m]; None: never); see
        :class:`~gustenv.aero.circulation.BoundSystem`. 0 (default): exact rigid motion
        only — exact. > 0: an approximation for a deforming lattice (FSI sub-iterations
        within a few mm of each other), error ∝ the residual (HALE FSI step, 2 mm: nodal
        loads within 4e-5).
    aic_normal_tol : float or None
        With ``aic_reuse_tol`` > 0, also require every panel normal within this angle [rad]
        of its rotated reference before reusing the LU (None: no such check). The AIC's rows
        are normal-washes, so a deflected control surface — whose panels turn by the
        deflection while its vertices move only deflection × flap chord — invalidates them
        long before a bending wing does; with it the tolerance on the vertices can be
        several times larger (:class:`~gustenv.aero.circulation.BoundSystem`).
    velocity_reuse_tol : float or None
        The tolerance [m] of the bound velocity matrix at the force points, which may be
        tighter than ``aic_reuse_tol`` (None: the same): when only it is exceeded the matrix
        is rebuilt at the current geometry without refactoring the AIC. The loads are more
        sensitive to it than to the AIC's (:class:`~gustenv.aero.circulation.BoundSystem`).
    wake_reuse_tol : float or None
        Within one time step the wake beyond its first row is fixed in G, so its induced
        velocity at the collocation and force points is kept from the step's first solve and
        reused by later solves (FSI sub-iterations) at every point that has not moved by more
        than this [m] since its value was computed (error ≤ tol × the far wake's velocity
        gradient); the points that moved further are recomputed alone. 0 (default) reuses
        only for unchanged points — exact; None never reuses. The first wake row, attached to
        the moving trailing edge, is always recomputed.
    near_wake_reuse_tol : float or None
        Within one time step the first wake row's strengths are fixed and its leading edge
        moves with the trailing edge, so its induced velocity at the collocation and force
        points changes only as the lattice moves relative to the row's trailing edge (the
        vertex row shed at the step's start). With a tolerance [m], that velocity is kept
        from the solve that computed it while no target has moved more than this from where
        it was (error ≤ tol / the row length, 0.25 m on the HALE, of the row's velocity);
        FSI sub-iterations move the HALE's lattice by 0.1 mm, then 0.01 mm. None (default):
        recomputed at every solve — exact.
    far_wake_opening : float
        θ ≥ 0. The far wake (rows ≥ 1) acts on each block of 16 targets through a row
        hierarchy: a run of ring rows whose streamwise length is at most θ times its
        distance from the block (bounding boxes) is merged into one ring row of mean
        circulation, in runs of 2, 4, ... 16 as the rows recede (a one-dimensional tree code;
        error O(θ²) of the merged rows' contribution; :mod:`gustenv.aero.farfield`). 0
        (default): every row — exact. On the flexible HALE in turbulence, θ = 0.25: the far
        wake's velocity within 1e-4 m/s (6.5e-4 of its largest value), 2x faster.
    far_wake_precision : {"double", "single"}
        Arithmetic of the far-wake evaluation (sums are double either way). "single": float32
        segments, ~1e-6 relative error, ~1.5x faster. Default "double".
    lu_refinement : int
        For a deformed lattice, at most this many steps of iterative refinement with the
        last LU before factoring afresh; the result equals the direct solve to round-off
        (see :class:`~gustenv.aero.circulation.BoundSystem`). 0: factor every new geometry.
    bound_solver : {"direct", "refined"}
        How an unsteady solve finds Γ and the bound velocity at the force points.
        "direct" (default): an LU and a bound velocity matrix of the current lattice, reused
        as ``aic_reuse_tol``, ``aic_normal_tol`` and ``velocity_reuse_tol`` allow.
        "refined" (:mod:`gustenv.aero.refined`): the step's first solve takes Γ₀ from the
        cached LU, whatever lattice it was factored for, evaluates the bound rings (Γ₀) at
        all targets in one pass of the far-wake kernel (rows merged at
        ``far_wake_opening``, in ``far_wake_precision``) — the exact normal-wash at the
        collocation points and the bound velocity at the force points — and corrects Γ by
        iterative refinement, ``Γ += LU⁻¹ (b − A Γ)``, until the correction is within
        ``refine_tol`` of max |Γ| (else, after three passes, the AIC is factored afresh).
        The AIC changes little as a lattice bends or its controls move, so factorisations
        become rare (none in 100 HALE steps). Later solves of the step whose lattice is
        within ``anchor_tol`` of a rigid motion of the first one's are increments on it:
        ``ΔΓ = LU⁻¹ Δb``, and the bound velocity is the first solve's, rotated, plus a
        velocity matrix times ΔΓ (a float32 matrix kept within ``velocity_reuse_tol`` of a
        rigid motion of the lattice it was built for: it only multiplies changes of Γ).
        The first wake row (``near_wake_reuse_tol``) and the far wake (``wake_reuse_tol``)
        are handled as with "direct"; the ``aic_*`` options do not apply.
    refine_tol : float
        Relative size of the last refinement correction accepted by a "refined" solve
        (default 1e-4).
    background_reuse_tol : float or None
        Within a time step the background flow is sampled at one time, so at a solve target
        it depends on the target's position only: with a tolerance [m], the step's first
        sample is kept at the targets that moved at most this since (error ≤ tol × the
        flow's gradient: 1 mm × 1 /s = 1e-3 m/s), the others are sampled afresh. None
        (default): sampled at every solve. (On the HALE, 1 mm saves 0.4 ms per coupled step
        but raises the root-moment error under random controls 0.106 → 0.125 N m, so the
        coupled simulation leaves it off.)
    anchor_tol : float or None
        Largest rigid-fit residual [m] of a later solve's lattice from the step's first for
        a "refined" increment (default 1 mm; None: every solve is a first solve). Within an
        FSI step the HALE's lattice moves 0.3–1.9 mm from the first solve, of which all but
        0.26–0.72 mm is rigid.
    """

    def __init__(self, lattice: Lattice, dt: float, *, rho: float = 1.225, background=None,
                 wake_rows: int | None = None, core_radius: float = 1e-6,
                 smooth_core: float = 0.0,
                 gamma_dot_order: int = 2, aic_reuse_tol: float | None = 0.0,
                 velocity_reuse_tol: float | None = None, aic_normal_tol: float | None = None,
                 near_wake_reuse_tol: float | None = None,
                 wake_reuse_tol: float | None = 0.0,
                 far_wake_opening: float = 0.0, far_wake_precision: str = "double",
                 lu_refinement: int = 6, bound_solver: str = "direct",
                 refine_tol: float = 1e-4, anchor_tol: float | None = 1e-3,
                 background_reuse_tol: float | None = None):
        if not isinstance(lattice, Lattice):
            raise ValueError(f"lattice must be a gustenv.aero.Lattice; got {type(lattice)!r}")
        self.lattice = lattice
        self.dt = _positive("dt [s]", dt)
        self.rho = _positive("rho [kg/m^3]", rho)
        self.core = _positive("core_radius [m]", core_radius)
        if not (np.isfinite(smooth_core) and smooth_core >= 0.0):
            raise ValueError(f"smooth_core must be finite and >= 0 [m]; got {smooth_core!r}")
        self.rc = float(smooth_core)
        if gamma_dot_order not in (1, 2):
            raise ValueError(f"gamma_dot_order must be 1 or 2; got {gamma_dot_order!r}")
        self.gamma_dot_order = gamma_dot_order
        self.background = Background(background)
        self.wake_rows = wake_rows
        self.wakes = [Wake(s.name, s.n, wake_rows) for s in lattice.surfaces]
        if bound_solver not in BOUND_SOLVERS:
            raise ValueError(f"bound_solver must be one of {BOUND_SOLVERS}; got "
                             f"{bound_solver!r}")
        self._refined = None         # RefinedBound with bound_solver="refined"
        if bound_solver == "refined":
            if anchor_tol is not None and not float(anchor_tol) >= 0.0:
                raise ValueError(f"anchor_tol must be >= 0 [m] or None; got {anchor_tol!r}")
            self.system = BoundSystem(self.core, None, self.rc, 0,
                                      increment_tol=velocity_reuse_tol)
            self._refined = RefinedBound(self.system, _positive("refine_tol", refine_tol),
                                         None if anchor_tol is None else float(anchor_tol))
        else:
            self.system = BoundSystem(self.core, aic_reuse_tol, self.rc, lu_refinement,
                                      velocity_tol=velocity_reuse_tol,
                                      normal_tol=aic_normal_tol)
        if background_reuse_tol is not None and not float(background_reuse_tol) >= 0.0:
            raise ValueError(f"background_reuse_tol must be >= 0 [m] or None; got "
                             f"{background_reuse_tol!r}")
        self.background_reuse_tol = (None if background_reuse_tol is None
                                     else float(background_reuse_tol))
        self._bg = None              # (step id, t, targets, background velocity) of this step
        self.t = None
        self.result: AeroResult | None = None
        self._hist: list = []        # Γ of previous accepted steps, newest first
        if wake_reuse_tol is not None and not (float(wake_reuse_tol) >= 0.0):
            raise ValueError(f"wake_reuse_tol must be >= 0 [m] or None; got {wake_reuse_tol!r}")
        self.wake_reuse_tol = wake_reuse_tol
        if near_wake_reuse_tol is not None and not (float(near_wake_reuse_tol) >= 0.0):
            raise ValueError(f"near_wake_reuse_tol must be >= 0 [m] or None; got "
                             f"{near_wake_reuse_tol!r}")
        self.near_reuse_tol = (None if near_wake_reuse_tol is None
                               else float(near_wake_reuse_tol))
        self._near = None            # (step id, targets, first-row velocity) of this step
        if not (np.isfinite(far_wake_opening) and far_wake_opening >= 0.0):
            raise ValueError(f"far_wake_opening must be finite and >= 0; got "
                             f"{far_wake_opening!r}")
        if far_wake_precision not in PRECISIONS:
            raise ValueError(f"far_wake_precision must be one of {sorted(PRECISIONS)}; got "
                             f"{far_wake_precision!r}")
        self.far_opening = float(far_wake_opening)
        self.far_precision = far_wake_precision
        self._far_pack = None        # (step id, FarWake) of the current step's far wake
        self.far_wake_full = 0       # far-wake evaluations at all targets / at moved ones
        self.far_wake_partial = 0
        self._step_id = 0
        self._far = None             # (step id, targets, far-wake velocity)

    # ------------------------------------------------------------------ helpers
    def _check_lattice(self, lattice):
        if lattice is None:
            return self.lattice
        if not isinstance(lattice, Lattice):
            raise ValueError(f"lattice must be a gustenv.aero.Lattice; got {type(lattice)!r}")
        if lattice.names != self.lattice.names or lattice.shapes != self.lattice.shapes:
            raise ValueError(f"new lattice surfaces {list(zip(lattice.names, lattice.shapes))}"
                             f" differ from the solver's "
                             f"{list(zip(self.lattice.names, self.lattice.shapes))}")
        return lattice

    def _blocks(self, lattice):
        """The solve targets (``geometry.targets``) as sample blocks that name a point in an
        error message: the collocation points, then the force points."""
        g = lattice.geometry
        return [PointBlock(g.colloc, lambda i: f"the collocation point of "
                                               f"{lattice.locate_panel(i)}"),
                PointBlock(g.force_points, lambda i: self._seg_name(lattice, g.force_seg[i]))]

    @staticmethod
    def _seg_name(lattice, s):
        g = lattice.geometry
        r = g.ring_p[s] if g.ring_p[s] >= 0 else g.ring_m[s]
        return f"a bound-segment midpoint of {lattice.locate_panel(int(r))}"

    def _te_relative_velocity(self, lattice, t):
        g = lattice.geometry
        blocks = [PointBlock(R[-1], lambda i, k=k: f"trailing-edge vertex {i} of surface "
                                                   f"{lattice.names[k]!r}")
                  for k, R in enumerate(g.rings)]
        vb = self.background.sample(blocks, t)
        out = []
        for k, R in enumerate(g.rings):
            v = vb[k] - g.ring_vel[k][-1]
            speed = np.linalg.norm(v, axis=1)
            if not (speed > 0).all():
                i = int(np.argmin(speed))
                raise ValueError(f"no flow relative to the trailing edge of surface "
                                 f"{lattice.names[k]!r} at vertex {i}: cannot align a steady "
                                 f"wake (relative speed {speed[i]} m/s)")
            out.append(v)
        return out

    def _solve(self, lattice, t, strip, wake_segs, gamma_dot_fn):
        if self._refined is not None and wake_segs is None:
            return self._solve_refined(lattice, t, gamma_dot_fn)
        g = lattice.geometry
        nc = g.colloc.shape[0]
        mids = g.force_points
        vb = self._background_at(lattice, t)
        if wake_segs is None:
            # unsteady: far wake (fixed within the step) at collocation and force points,
            # first wake row at the collocation points; after the solve the bound rings and
            # the first wake row together at the force points (one grid, shared vertices)
            v_far = self._far_wake_velocity(g.targets, g.target_surface)
            if self.near_reuse_tol is None:
                near = pack_near(g, self.wakes)
                v_near_c = velocity_from_grids(g.colloc, near, self.core, rc=self.rc)
                v_near_m = None
            else:
                v_near = self._near_wake_velocity(g)
                v_near_c, v_near_m = v_near[:nc], v_near[nc:]
            v_c = v_far[:nc] + v_near_c
        else:
            v_far = None
            v_c = velocity_from_segments(g.colloc, *wake_segs, self.core, rc=self.rc)
        rhs = -np.einsum("ij,ij->i", vb[:nc] - g.colloc_vel + v_c, g.normals)
        gamma, reused = self.system.circulation(lattice, rhs, strip)
        if not np.isfinite(gamma).all():
            i = int(np.argmax(~np.isfinite(gamma)))
            raise ValueError(f"non-finite circulation at {lattice.locate_panel(i)}")
        # velocity at force points: background - body + wake + bound (+ steady strip)
        v_mid = vb[nc:] - g.force_vel
        if v_far is not None:
            v_mid += v_far[nc:]
            if reused is not None:
                bvel, rot = reused
                v_mid += (gamma @ bvel).reshape(3, -1).T @ rot.T
                if v_near_m is None:
                    velocity_from_grids(mids, near, self.core, out=v_mid, rc=self.rc)
                else:
                    v_mid += v_near_m
            else:                   # bound rings and first wake row in one grid, exact
                velocity_from_grids(mids, pack_extended(g, self.wakes, gamma), self.core,
                                    out=v_mid, rc=self.rc)
        else:                       # steady: nothing is cached (reused is None)
            velocity_from_segments(mids, *wake_segs, self.core, out=v_mid, rc=self.rc)
            velocity_from_segments(mids, g.seg_a, g.seg_b,
                                   segment_gamma(g.ring_p, g.ring_m, gamma), self.core,
                                   out=v_mid, rc=self.rc)
        if strip is not None:
            sa, sb, rp, rm = wake_strip_segments(lattice, *strip)
            velocity_from_segments(mids, sa, sb, segment_gamma(rp, rm, gamma), self.core,
                                   out=v_mid, rc=self.rc)
        v_all = np.zeros((g.seg_a.shape[0], 3))
        v_all[g.force_seg] = v_mid
        gdot = gamma_dot_fn(gamma)
        return compute_loads(lattice, t, gamma, gdot, v_all, self.rho)

    def _solve_refined(self, lattice, t, gamma_dot_fn):
        """An unsteady solve with ``bound_solver="refined"`` (see :class:`UVLM`)."""
        g = lattice.geometry
        nc = g.colloc.shape[0]
        vb = self._background_at(lattice, t)
        v_far = self._far_wake_velocity(g.targets, g.target_surface)
        if self.near_reuse_tol is None:
            v_near = self._near_velocity_at(g)
        else:
            v_near = self._near_wake_velocity(g)
        rhs = np.empty(nc)
        _fastpath.known_rhs(vb, v_far, v_near, g.colloc_vel, g.normals, rhs)
        gamma, v_bound = self._refined.solve(
            lattice, rhs, self._step_id,
            lambda gam, pts, surf: self._bound_pass(lattice, gam, pts, surf))
        if not np.isfinite(gamma).all():
            i = int(np.argmax(~np.isfinite(gamma)))
            raise ValueError(f"non-finite circulation at {lattice.locate_panel(i)}")
        v_all = np.empty((g.seg_a.shape[0], 3))
        _fastpath.force_velocity(vb, v_far, v_near, v_bound, g.force_vel, g.force_seg, nc, v_all)
        return compute_loads(lattice, t, gamma, gamma_dot_fn(gamma), v_all, self.rho)

    def _bound_pass(self, lattice, gamma, targets, surf):
        """Velocity (n, 3) of the bound rings alone (``gamma``, closed at the trailing-edge
        ring line) at ``targets`` lying on surfaces ``surf``: one pass of the far-wake
        kernel."""
        g = lattice.geometry
        pack = pack_lattice(g, gamma)
        return far_wake_velocity(targets, surf, pack, core=self.core, rc=self.rc,
                                 opening=self.far_opening, precision=self.far_precision)

    def _background_at(self, lattice, t):
        """Background velocity (nt, 3) at the solve targets at time ``t``; within a time step
        kept at the targets that moved at most ``background_reuse_tol`` since it was
        sampled there (the others are sampled afresh)."""
        g = lattice.geometry
        tol = self.background_reuse_tol
        c = self._bg
        if (tol is not None and c is not None and c[0] == self._step_id and c[1] == t
                and c[2].shape == g.targets.shape):
            moved = _fastpath.moved_points(g.targets, c[2], tol)
            if moved.size == 0:
                return c[3]
            if moved.size < g.targets.shape[0]:
                pts = np.ascontiguousarray(g.targets[moved])
                blocks = self._blocks(lattice)
                names = [PointBlock(pts, lambda i: self._target_name(blocks, moved[i]))]
                c[2][moved] = pts
                c[3][moved] = self.background.sample_stacked(pts, names, t)
                return c[3].copy()
        vb = self.background.sample_stacked(g.targets, self._blocks(lattice), t)
        if tol is not None:
            self._bg = (self._step_id, t, g.targets.copy(), vb.copy())
        return vb

    @staticmethod
    def _target_name(blocks, i):
        """Describe solve target ``i`` of the stacked ``blocks``."""
        for b in blocks:
            if i < b.points.shape[0]:
                return b.describe(i)
            i -= b.points.shape[0]
        raise IndexError(i)

    def _near_wake_velocity(self, g):
        """Velocity (nt, 3) of the first wake row at all solve targets of geometry ``g``,
        kept within the time step while no target has moved more than
        ``near_wake_reuse_tol`` from where it was computed."""
        c = self._near
        if (c is not None and c[0] == self._step_id and c[1].shape == g.targets.shape
                and _fastpath.max_displacement(g.targets, c[1]) <= self.near_reuse_tol):
            return c[2]
        v = self._near_velocity_at(g)
        self._near = (self._step_id, g.targets.copy(), v)
        return v

    def _near_velocity_at(self, g):
        """The first wake row's velocity (nt, 3) at the solve targets of geometry ``g``
        (exact; the far-wake kernel in float32 is no faster for this one short row)."""
        return velocity_from_grids(np.ascontiguousarray(g.targets), pack_near(g, self.wakes),
                                   self.core, rc=self.rc)

    def _far_wake_velocity(self, targets, surf):
        c = self._far
        tol = self.wake_reuse_tol
        if tol is not None and c is not None and c[0] == self._step_id \
                and c[1].shape == targets.shape:
            # per target: reuse where it moved <= tol, recompute only the others
            moved = _fastpath.moved_points(targets, c[1], tol)
            if moved.size == 0:
                return c[2]
            if moved.size < targets.shape[0]:
                sub = np.ascontiguousarray(targets[moved])
                c[1][moved] = sub
                c[2][moved] = self._far_velocity_at(sub, surf[moved])
                self.far_wake_partial += 1
                return c[2].copy()
        v = self._far_velocity_at(targets, surf)
        self.far_wake_full += 1
        self._far = (self._step_id, targets.copy(), v)
        return v.copy()

    def _far_velocity_at(self, targets, surf):
        """Far-wake (rows >= 1) velocity at ``targets`` (nt, 3) lying on surfaces ``surf``
        (nt,): exact by default; rows merged by distance with ``far_wake_opening`` > 0 and in
        float32 with ``far_wake_precision="single"`` (:mod:`gustenv.aero.farfield`)."""
        if self.far_opening == 0.0 and self.far_precision == "double":
            return velocity_from_grids(targets, wake_grids(self.wakes, "far"), self.core,
                                       rc=self.rc)
        if self._far_pack is None or self._far_pack[0] != self._step_id:
            self._far_pack = (self._step_id, pack_far_wake(self.wakes))   # moved: repack
        return far_wake_velocity(targets, surf, self._far_pack[1], core=self.core, rc=self.rc,
                                 opening=self.far_opening, precision=self.far_precision)

    # ------------------------------------------------------------------ steady
    def steady(self, lattice: Lattice | None = None, t: float = 0.0,
               wake_length: float | None = None) -> AeroResult:
        """Steady VLM: a straight wake ring behind every trailing-edge panel.

        Each wake ring runs from the trailing-edge ring line along the local flow relative to
        the trailing edge (background − body velocity there) for ``wake_length`` [m]; None
        means a horseshoe (closing vortex 1e6 lattice extents away). Does not change the
        unsteady state.

        Returns
        -------
        AeroResult
            Loads with Γ̇ = 0.
        """
        lattice = self._check_lattice(lattice)
        te_lines, ends = self._strip(lattice, t, wake_length)
        return self._solve(lattice, t, (te_lines, ends), (np.zeros((0, 3)),) * 2 + (np.zeros(0),),
                           lambda gam: np.zeros_like(gam))

    def _strip(self, lattice, t, wake_length):
        g = lattice.geometry
        if wake_length is None:
            pts = np.concatenate([s.vertices.reshape(-1, 3) for s in lattice.surfaces])
            length = HORSESHOE_FACTOR * float(np.ptp(pts, axis=0).max())
        else:
            length = _positive("wake_length [m]", wake_length)
        vrel = self._te_relative_velocity(lattice, t)
        te_lines = [R[-1] for R in g.rings]
        ends = [R[-1] + length * v / np.linalg.norm(v, axis=1)[:, None]
                for R, v in zip(g.rings, vrel)]
        return te_lines, ends

    # ------------------------------------------------------------------ unsteady
    def initialise(self, lattice: Lattice | None = None, t: float = 0.0,
                   mode: str = "steady") -> AeroResult:
        """Start the time integration at time ``t`` [s].

        Parameters
        ----------
        lattice : Lattice, optional
            Geometry at ``t`` (default: the constructor's).
        t : float
            Start time [s].
        mode : {"steady", "impulsive"}
            "steady": the converged steady solution with a straight wake of ``wake_rows``
            rows, each row as long as the relative flow travels in ``dt`` (SHARPy's static
            wake). "impulsive": no wake, and the circulation was zero before ``t`` (an
            impulsive start; the first Γ̇ is the impulsive spike Γ/Δt).
        """
        lattice = self._check_lattice(lattice)
        self.lattice = lattice
        self._step_id += 1
        g = lattice.geometry
        self.wakes = [Wake(s.name, s.n, self.wake_rows) for s in lattice.surfaces]
        if mode == "steady":
            if self.wake_rows is None:
                raise ValueError("a steady initialisation needs a finite wake_rows (>= 1); "
                                 "got None")
            vrel = self._te_relative_velocity(lattice, t)
            te_lines = [R[-1] for R in g.rings]
            ends = [R[-1] + self.wake_rows * self.dt * v for R, v in zip(g.rings, vrel)]
            res = self._solve(lattice, t, (te_lines, ends), (np.zeros((0, 3)),) * 2
                              + (np.zeros(0),), lambda gam: np.zeros_like(gam))
            for k, w in enumerate(self.wakes):
                w.set_straight(te_lines[k], self.dt * vrel[k], self.wake_rows,
                               res.gamma[g.te_rings[k]])
            self._hist = [res.gamma.copy(), res.gamma.copy()]
        elif mode == "impulsive":
            for k, w in enumerate(self.wakes):
                w.attach(g.rings[k][-1])
            self._hist = [np.zeros(lattice.n_panels)]
            res = self._solve(lattice, t, None, None, self._gamma_dot)
        else:
            raise ValueError(f"mode must be 'steady' or 'impulsive'; got {mode!r}")
        self.t = float(t)
        self.result = res
        return res

    def _gamma_dot(self, gamma):
        h = self._hist
        if self.gamma_dot_order == 2 and len(h) >= 2:
            return (3.0 * gamma - 4.0 * h[0] + h[1]) / (2.0 * self.dt)
        return (gamma - h[0]) / self.dt

    def advance(self, t: float | None = None) -> None:
        """Move to the next time level ``t`` (default ``self.t + dt``; must equal it).

        Convects every wake vertex with the background velocity sampled there at the current
        time, and sheds a new row carrying the current trailing-edge circulations.

        Raises
        ------
        ValueError
            Not initialised, ``t`` is not one step ahead, or the background flow fails / is
            not finite at a wake vertex (named by surface, row and column).
        """
        if self.result is None:
            raise ValueError("call initialise() before advance()/step()")
        t_new = self.t + self.dt if t is None else float(t)
        if abs(t_new - (self.t + self.dt)) > 1e-9 * max(1.0, abs(self.t)):
            raise ValueError(f"t = {t!r} s is not one step (dt = {self.dt} s) after the current "
                             f"time {self.t} s")
        blocks = [PointBlock(w.vertices.reshape(-1, 3), w.describe_vertex) for w in self.wakes]
        vel = self.background.sample(blocks, self.t)
        g = self.lattice.geometry
        for k, w in enumerate(self.wakes):
            w.convect_and_shed(vel[k].reshape(w.vertices.shape), self.dt,
                               self.result.gamma[g.te_rings[k]])
        self._hist = [self.result.gamma.copy()] + self._hist[:1]
        self.t = t_new
        self._step_id += 1

    def solve(self, lattice: Lattice | None = None) -> AeroResult:
        """Solve the current time level with the given geometry (FSI sub-iterations).

        Attaches wake row 0 to the new trailing edge, solves the circulation and computes the
        loads. Repeated calls within a time level replace each other.
        """
        if self.result is None:
            raise ValueError("call initialise() before solve()")
        lattice = self._check_lattice(lattice)
        g = lattice.geometry
        for k, w in enumerate(self.wakes):
            w.attach(g.rings[k][-1])
        res = self._solve(lattice, self.t, None, None, self._gamma_dot)
        self.lattice = lattice
        self.result = res
        return res

    def step(self, lattice: Lattice | None = None, t: float | None = None) -> AeroResult:
        """:meth:`advance` to ``t`` then :meth:`solve` with ``lattice``."""
        self.advance(t)
        return self.solve(lattice)
