"""The vortex-lattice solver: steady VLM and unsteady UVLM with a background-convected wake.

Use::

    uvlm = UVLM(lattice, dt=0.025, rho=1.225, background=wind, wake_rows=20,
                numerics=UVLMNumerics.coupled())     # default: UVLMNumerics.exact()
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

from gustenv.aero import _fastpath
from gustenv.aero.background import Background, PointBlock
from gustenv.aero.circulation import BoundSystem, DirectBound, steady_strip
from gustenv.aero.farfield import far_wake_velocity, pack_far_wake, pack_lattice, pack_near_row
from gustenv.aero.forces import AeroResult, compute_loads
from gustenv.aero.lattice import Lattice
from gustenv.aero.numerics import FarField, RefinedSolve, UVLMNumerics
from gustenv.aero.refined import RefinedBound
from gustenv.aero.wake import Wake

__all__ = ["UVLM", "StepCache"]

#: Length of the "horseshoe" wake relative to the lattice extent (closing vortex this far).
HORSESHOE_FACTOR = 1e6

_EXACT_FIELD = FarField()


def _positive(name, value):
    v = float(value)
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be finite and > 0; got {value!r}")
    return v


class StepCache:
    """A velocity (n, 3) [m/s] at the solve targets, kept for the rest of a time step.

    :meth:`get` returns the kept values while the targets are within ``tol`` [m] (largest
    coordinate change) of where they were computed, and calls ``compute`` otherwise:
    ``partial`` — for the moved targets alone; else for all of them once any moved. ``tol``
    None: computed at every call. The returned array must not be modified.
    """

    def __init__(self, tol: float | None, partial: bool):
        self.tol = None if tol is None else float(tol)
        self.partial = partial
        self.step = None
        self.points = self.values = None
        self.full = 0                # evaluations at all targets / at the moved ones
        self.updates = 0

    def get(self, step: int, points: np.ndarray, compute) -> np.ndarray:
        """Values at ``points`` (n, 3) in time step ``step``; ``compute(idx)`` gives them at
        ``points[idx]`` (idx None: all)."""
        tol = self.tol
        if tol is not None and self.step == step and self.points.shape == points.shape:
            if not self.partial:
                if _fastpath.max_displacement(points, self.points) <= tol:
                    return self.values
            else:
                moved = _fastpath.moved_points(points, self.points, tol)
                if moved.size == 0:
                    return self.values
                if moved.size < points.shape[0]:
                    values = self.values.copy()      # earlier results stay as returned
                    values[moved] = compute(moved)
                    self.points[moved] = points[moved]
                    self.values = values
                    self.updates += 1
                    return values
        values = compute(None)
        self.full += 1
        if tol is not None:
            self.step, self.points, self.values = step, points.copy(), values
        return values


class UVLM:
    """Unsteady vortex-lattice solver for a :class:`~gustenv.aero.Lattice`.

    The arguments are the physics; how an unsteady solve is carried out — bound solver, far
    field, reuse within a time step, Γ̇ order — is ``numerics``
    (:class:`~gustenv.aero.numerics.UVLMNumerics`).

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
    numerics : UVLMNumerics
        Default :meth:`~gustenv.aero.numerics.UVLMNumerics.exact` (every solve exact to
        round-off); the coupled simulation uses
        :meth:`~gustenv.aero.numerics.UVLMNumerics.coupled`.
    """

    def __init__(self, lattice: Lattice, dt: float, *, rho: float = 1.225, background=None,
                 wake_rows: int | None = None, core_radius: float = 1e-6,
                 smooth_core: float = 0.0, numerics: UVLMNumerics = UVLMNumerics()):
        if not isinstance(lattice, Lattice):
            raise ValueError(f"lattice must be a gustenv.aero.Lattice; got {type(lattice)!r}")
        if not isinstance(numerics, UVLMNumerics):
            raise ValueError(f"numerics must be a gustenv.aero.UVLMNumerics; got {numerics!r}")
        self.lattice = lattice
        self.dt = _positive("dt [s]", dt)
        self.rho = _positive("rho [kg/m^3]", rho)
        self.core = _positive("core_radius [m]", core_radius)
        if not (np.isfinite(smooth_core) and smooth_core >= 0.0):
            raise ValueError(f"smooth_core must be finite and >= 0 [m]; got {smooth_core!r}")
        self.rc = float(smooth_core)
        self.numerics = numerics
        self.background = Background(background)
        self.wake_rows = wake_rows
        self.wakes = [Wake(s.name, s.n, wake_rows) for s in lattice.surfaces]
        b = numerics.bound
        if isinstance(b, RefinedSolve):
            self.system = BoundSystem(self.core, None, self.rc, 0,
                                      increment_tol=b.increment_tol)
            self._bound = RefinedBound(self.system, b.refine_tol, b.anchor_tol)
            self._bound_field = numerics.far_field
        else:
            self.system = BoundSystem(self.core, b.aic_reuse_tol, self.rc, b.lu_refinement,
                                      velocity_tol=b.velocity_tol, normal_tol=b.normal_tol)
            self._bound = DirectBound(self.system)
            self._bound_field = _EXACT_FIELD
        r = numerics.reuse
        self._bg = StepCache(r.background_tol, partial=True)
        self._far = StepCache(r.far_wake_tol, partial=True)
        self._near = StepCache(r.near_wake_tol, partial=False)
        self._far_pack = None        # the far wake packed for the far-field kernel
        self._hist = [np.zeros(lattice.n_panels)]
        self.t = 0.0
        self.result: AeroResult | None = None
        self._step_id = 0

    @property
    def far_wake_full(self) -> int:
        """Far-wake evaluations at all solve targets."""
        return self._far.full

    @property
    def far_wake_partial(self) -> int:
        """Far-wake evaluations at the targets that moved beyond ``far_wake_tol`` alone."""
        return self._far.updates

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

    @staticmethod
    def _check_gamma(lattice, gamma):
        if not np.isfinite(gamma).all():
            i = int(np.argmax(~np.isfinite(gamma)))
            raise ValueError(f"non-finite circulation at {lattice.locate_panel(i)}")

    def _solve_unsteady(self, lattice):
        """Γ and the loads of ``lattice`` at the current time level: background, far wake and
        first wake row at all solve targets (kept within the step as ``numerics.reuse``
        allows), Γ and the bound velocity at the force points from the bound strategy."""
        g = lattice.geometry
        nc = g.colloc.shape[0]
        step = self._step_id
        targets = g.targets
        vb = self._bg.get(step, targets, lambda idx: self._sample_targets(lattice, idx))
        v_far = self._far.get(step, targets, lambda idx: self._far_velocity_at(g, idx))
        v_near = self._near.get(step, targets, lambda idx: far_wake_velocity(
            targets, g.target_surface, pack_near_row(self.wakes), core=self.core, rc=self.rc,
            precision=self.numerics.far_field.precision))
        rhs = np.empty(nc)
        _fastpath.known_rhs(vb, v_far, v_near, g.colloc_vel, g.normals, rhs)
        gamma, v_bound = self._bound.solve(
            lattice, rhs, step,
            lambda gam, pts, surf: self._bound_pass(lattice, gam, pts, surf))
        self._check_gamma(lattice, gamma)
        v_all = np.empty((g.seg_a.shape[0], 3))
        _fastpath.force_velocity(vb, v_far, v_near, v_bound, g.force_vel, g.force_seg, nc, v_all)
        return compute_loads(lattice, self.t, gamma, self._gamma_dot(gamma), v_all, self.rho)

    def _solve_steady(self, lattice, t, strip):
        """Γ and the loads of ``lattice`` at time ``t`` with a steady wake ``strip``
        (:class:`~gustenv.aero.circulation.SteadyStrip`, folded into the AIC); nothing is
        cached."""
        g = lattice.geometry
        nc = g.colloc.shape[0]
        vb = self.background.sample_stacked(g.targets, self._blocks(lattice), t)
        rhs = -np.einsum("ij,ij->i", vb[:nc] - g.colloc_vel, g.normals)
        gamma, _ = self.system.circulation(lattice, rhs, strip)
        self._check_gamma(lattice, gamma)
        v_all = np.zeros((g.seg_a.shape[0], 3))
        v_all[g.force_seg] = (vb[nc:] - g.force_vel
                              + self.system.steady_velocity(lattice, gamma, strip))
        return compute_loads(lattice, t, gamma, np.zeros_like(gamma), v_all, self.rho)

    def _bound_pass(self, lattice, gamma, targets, surf):
        """Velocity (n, 3) of the bound rings alone (``gamma``, closed at the trailing-edge
        ring line) at ``targets`` lying on surfaces ``surf``: one pass of the far-field
        kernel (exact for a direct bound solve, as ``numerics.far_field`` for a refined
        one)."""
        f = self._bound_field
        return far_wake_velocity(targets, surf, pack_lattice(lattice.geometry, gamma),
                                 core=self.core, rc=self.rc, opening=f.opening,
                                 precision=f.precision)

    def _sample_targets(self, lattice, idx):
        """Background velocity at the solve targets (``idx`` None) or at targets ``idx``."""
        g = lattice.geometry
        blocks = self._blocks(lattice)
        if idx is None:
            return self.background.sample_stacked(g.targets, blocks, self.t)
        pts = np.ascontiguousarray(g.targets[idx])
        names = [PointBlock(pts, lambda i: self._target_name(blocks, idx[i]))]
        return self.background.sample_stacked(pts, names, self.t)

    @staticmethod
    def _target_name(blocks, i):
        """Describe solve target ``i`` of the stacked ``blocks``."""
        for b in blocks:
            if i < b.points.shape[0]:
                return b.describe(i)
            i -= b.points.shape[0]
        raise IndexError(i)

    def _far_velocity_at(self, g, idx):
        """Far-wake (rows >= 1) velocity at the solve targets of geometry ``g`` (``idx``
        None) or at targets ``idx``, as ``numerics.far_field`` says
        (:mod:`gustenv.aero.farfield`)."""
        targets, surf = g.targets, g.target_surface
        if idx is not None:
            targets, surf = np.ascontiguousarray(targets[idx]), surf[idx]
        f = self.numerics.far_field
        if self._far_pack is None:
            self._far_pack = pack_far_wake(self.wakes)
        return far_wake_velocity(targets, surf, self._far_pack, core=self.core, rc=self.rc,
                                 opening=f.opening, precision=f.precision)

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
        return self._solve_steady(lattice, t, steady_strip(lattice, te_lines, ends))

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
        self._far_pack = None
        if mode == "steady":
            if self.wake_rows is None:
                raise ValueError("a steady initialisation needs a finite wake_rows (>= 1); "
                                 "got None")
            vrel = self._te_relative_velocity(lattice, t)
            te_lines = [R[-1] for R in g.rings]
            ends = [R[-1] + self.wake_rows * self.dt * v for R, v in zip(g.rings, vrel)]
            res = self._solve_steady(lattice, t, steady_strip(lattice, te_lines, ends))
            for k, w in enumerate(self.wakes):
                w.set_straight(te_lines[k], self.dt * vrel[k], self.wake_rows,
                               res.gamma[g.te_rings[k]])
            self._hist = [res.gamma.copy(), res.gamma.copy()]
        elif mode == "impulsive":
            for k, w in enumerate(self.wakes):
                w.attach(g.rings[k][-1])
            self._hist = [np.zeros(lattice.n_panels)]
            self.t = float(t)
            res = self._solve_unsteady(lattice)
        else:
            raise ValueError(f"mode must be 'steady' or 'impulsive'; got {mode!r}")
        self.t = float(t)
        self.result = res
        return res

    def _gamma_dot(self, gamma):
        h = self._hist
        if self.numerics.gamma_dot_order == 2 and len(h) >= 2:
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
        self._far_pack = None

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
        res = self._solve_unsteady(lattice)
        self.lattice = lattice
        self.result = res
        return res

    def step(self, lattice: Lattice | None = None, t: float | None = None) -> AeroResult:
        """:meth:`advance` to ``t`` then :meth:`solve` with ``lattice``."""
        self.advance(t)
        return self.solve(lattice)
