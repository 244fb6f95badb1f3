"""Nonlinear beam dynamics: a steppable Newmark-beta integrator, clamped or free-flying.

Formulation
-----------
The nodal positions and rotations are integrated in the inertial frame G (absolute
coordinates), monolithically, with implicit Newmark-beta and Newton iterations on the full
consistent tangent (mass, gyroscopic, geometric, follower terms). Translations use the classic
Newmark relations; rotations use them on the material (body-frame) angular velocity and
acceleration of each node with the update ``R_n+1 = R_n exp(theta)`` (Simo & Vu-Quoc 1988).
``gamma = 1/2 + damping``, ``beta = (gamma + 1/2)^2 / 4``; damping = 0 is the trapezoidal rule.

Frame A (DESIGN.md) is the body frame attached to a reference node (the wing root): its origin
is that node's position and its orientation that node's rotation times the initial orientation.
With ``free=True`` nothing is constrained, so A's position, velocity, angular velocity and
orientation quaternion (:meth:`NewmarkIntegrator.frame_A`) are integrated together with the
elastic motion -- the same dynamics as SHARPy's root-clamped-in-a-free-A formulation, written in
absolute coordinates. With ``free=False`` the beam's clamped nodes follow a prescribed motion
of A (:class:`FrameMotion`, default: at rest).

The integrator owns no time loop: call :meth:`NewmarkIntegrator.step` once per time step with
the loads at the new time. For strongly coupled FSI, where the loads depend on the structure's
state at the new time, the step can instead be opened, corrected once per FSI iteration and
committed (:meth:`~NewmarkIntegrator.begin_step`, :meth:`~NewmarkIntegrator.iterate`,
:meth:`~NewmarkIntegrator.commit`): each FSI iteration is then a single (modified) Newton
correction of the structure, so the two converge together.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.linalg import splu

from gustenv.errors import ConvergenceError
from gustenv.structure import _kernels as K
from gustenv.structure.assembly import Assembler, BeamState, Loads
from gustenv.structure.beam import Beam
from gustenv.structure.rotations import quat_mul, rotmat
from gustenv.structure.statics import newton

__all__ = ["FrameMotion", "NewmarkIntegrator", "initial_state"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FrameMotion:
    """Prescribed motion of frame A in G at one instant (for a clamped beam).

    Attributes
    ----------
    pos : (3,) origin of A in G [m];  quat : (4,) orientation of A in G (unit quaternion);
    vel : (3,) [m/s], omega : (3,) [rad/s], acc : (3,) [m/s^2], alpha : (3,) [rad/s^2]:
    velocity and acceleration of the origin, angular velocity and acceleration, all in G.
    """

    pos: tuple | np.ndarray = (0.0, 0.0, 0.0)
    quat: tuple | np.ndarray = (1.0, 0.0, 0.0, 0.0)
    vel: tuple | np.ndarray = (0.0, 0.0, 0.0)
    omega: tuple | np.ndarray = (0.0, 0.0, 0.0)
    acc: tuple | np.ndarray = (0.0, 0.0, 0.0)
    alpha: tuple | np.ndarray = (0.0, 0.0, 0.0)

    def node_states(self, beam: Beam) -> tuple:
        """Rigid motion of every node attached to A: (pos, quat, vel, acc, omega_s, alpha_s)."""
        for name in ("pos", "vel", "omega", "acc", "alpha"):
            v = np.asarray(getattr(self, name), float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ValueError(f"FrameMotion.{name} must be a finite (3,) vector; got {v}")
        q = np.asarray(self.quat, float)
        if q.shape != (4,) or abs(np.linalg.norm(q) - 1.0) > 1e-9:
            raise ValueError(f"FrameMotion.quat must be a unit quaternion; got {q}")
        c = rotmat(q)
        r = beam.nodes @ c.T
        w, al = np.asarray(self.omega, float), np.asarray(self.alpha, float)
        nn = beam.n_nodes
        pos = np.asarray(self.pos, float) + r
        vel = np.asarray(self.vel, float) + np.cross(w, r)
        acc = np.asarray(self.acc, float) + np.cross(al, r) + np.cross(w, np.cross(w, r))
        return (pos, np.tile(q, (nn, 1)), vel, acc, np.tile(w, (nn, 1)), np.tile(al, (nn, 1)))


@dataclass(eq=False)
class _OpenStep:
    """Book-keeping of a step opened by :meth:`NewmarkIntegrator.begin_step`."""

    base: BeamState              # state at t
    motion: FrameMotion          # prescribed motion of A at t + dt (clamped beams)
    ps: tuple | None             # prescribed node states at t + dt
    inc: np.ndarray | None = None    # current iterate of the increment, (n_nodes * 6,)
    trial: BeamState | None = None   # state at t + dt of ``inc``
    loads: Loads | None = None       # loads of the last iterate
    fscale: float = 0.0              # norm of the external loads of the first iterate
    history: list = field(default_factory=list)   # residual norms at each correction
    last_correction: float | None = None


def initial_state(beam: Beam, motion: FrameMotion | None = None,
                  deformed: BeamState | None = None) -> BeamState:
    """Initial dynamic state in G: the beam (undeformed, or ``deformed`` given in A) moving
    rigidly with frame A (accelerations are computed by the integrator)."""
    mo = motion or FrameMotion()
    pos, quat, vel, _, w, _ = mo.node_states(beam)
    if deformed is not None:
        c = rotmat(np.asarray(mo.quat, float))
        r = deformed.pos @ c.T
        pos = np.asarray(mo.pos, float) + r
        vel = np.asarray(mo.vel, float) + np.cross(np.asarray(mo.omega, float), r)
        quat = np.array([quat_mul(np.asarray(mo.quat, float), q) for q in deformed.quat])
    omega_m = np.einsum("nji,nj->ni", np.array([rotmat(q) for q in quat]), w)
    z = np.zeros_like(pos)
    return BeamState(pos, quat, vel, z, omega_m, z.copy(), 0.0)


class NewmarkIntegrator:
    """Steppable implicit Newmark-beta integrator of the nonlinear beam.

    Parameters
    ----------
    beam : Beam
    dt : float
        Time step [s], > 0.
    state : BeamState, optional
        Initial state in G (default :func:`initial_state`). Accelerations are recomputed from
        the equations of motion with ``loads``.
    loads : Loads, optional
        Loads at the initial time (for the initial accelerations).
    free : bool
        Free flight (no node constrained) if True; otherwise ``beam.clamped`` nodes follow
        frame A's prescribed motion.
    damping : float
        Newmark numerical damping, ``gamma = 1/2 + damping``, in [0, 0.5]. SHARPy's 0.005 by
        default.
    reference_node : int
        Node carrying frame A (default: the first clamped node, else 0).
    tol, max_iter
        Newton tolerance (relative residual) and iteration limit per step; non-convergence
        raises :class:`~gustenv.errors.ConvergenceError` with the residual history.
    motion : FrameMotion, optional
        Initial motion of frame A (clamped beams; default at rest).
    reuse_tangent : bool
        Modified Newton: keep the factorised consistent tangent across iterations and steps,
        refreshing it when the residual falls by less than 4x per iteration (default True);
        False for full Newton every iteration.
    tangent_max_age : int
        :meth:`iterate` with ``tangent="auto"``: refactorise the tangent at the first correction
        of a step once it is this many committed steps old (default 20).
    tangent_contraction : float
        :meth:`iterate` with ``tangent="auto"``: refactorise when a correction is larger than
        this fraction of the previous one of the same step (default 0.5).
    tangent_rtol : float
        :meth:`iterate` with ``tangent="auto"``: refactorise when a correction is larger than
        this fraction of the step's increment (default 1e-4). Measured in the coupled HALE
        flight (IQN-ILS FSI, tolerance 1e-4, 40 steps): 1e-3 and 1e-4 need as many FSI
        iterations as a fresh tangent at every correction (4.7 per step) with 2.6 and 3.4
        refactorisations per step; 1e-2 makes the FSI iteration diverge.
    max_substeps : int
        If Newton fails, the step is retried as two half steps (loads interpolated linearly
        in time), recursively up to this depth (2**depth substeps); ``self.substeps`` counts
        the splits. Not available in a step that changes the prescribed motion (the motion
        between the two instants is unknown). 0 disables it.
    """

    def __init__(self, beam: Beam, dt: float, state: BeamState | None = None,
                 loads: Loads | None = None, *, free: bool = False, damping: float = 0.005,
                 reference_node: int | None = None, tol: float = 1e-9, max_iter: int = 25,
                 motion: FrameMotion | None = None, reuse_tangent: bool = True,
                 max_substeps: int = 3, tangent_max_age: int = 20,
                 tangent_contraction: float = 0.5, tangent_rtol: float = 1e-4):
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt = {dt}; must be > 0")
        if not (0.0 <= damping <= 0.5):
            raise ValueError(f"damping = {damping}; valid range [0, 0.5]")
        if not free and not beam.clamped:
            raise ValueError("beam has no clamped node; pass free=True for free flight")
        self.beam = beam
        self.dt = float(dt)
        self.gamma = 0.5 + damping
        self.beta = 0.25 * (self.gamma + 0.5) ** 2
        self.free = bool(free)
        self.tol, self.max_iter = tol, max_iter
        self.reuse_tangent = bool(reuse_tangent)
        self._tangent: dict = {}
        if int(tangent_max_age) < 1:
            raise ValueError(f"tangent_max_age = {tangent_max_age}; must be >= 1")
        if not (0.0 < tangent_contraction < 1.0):
            raise ValueError(f"tangent_contraction = {tangent_contraction}; valid range (0, 1)")
        self.tangent_max_age = int(tangent_max_age)
        self.tangent_contraction = float(tangent_contraction)
        if not tangent_rtol >= 0.0:
            raise ValueError(f"tangent_rtol = {tangent_rtol}; must be >= 0")
        self.tangent_rtol = float(tangent_rtol)
        self._open: _OpenStep | None = None
        if int(max_substeps) < 0:
            raise ValueError(f"max_substeps = {max_substeps}; must be >= 0")
        self.max_substep_depth = int(max_substeps)
        self.substeps = 0
        self._warm = None          # (start state, dt, converged increment) of the last step
        self._warm_ok = False
        presc = () if free else beam.clamped
        self.asm = Assembler(beam, presc)
        ref = reference_node if reference_node is not None else (beam.clamped[0] if
                                                                 beam.clamped else 0)
        if not 0 <= ref < beam.n_nodes:
            raise ValueError(f"reference_node = {ref}; valid 0..{beam.n_nodes - 1}")
        self.reference_node = int(ref)
        self.motion = motion or FrameMotion()
        st = state if state is not None else initial_state(beam, self.motion)
        self.iterations: list[int] = []
        self.step_count = 0
        self._last_loads = (loads or Loads()).resolved(beam)
        self.state = self._with_accelerations(st, self._last_loads)
        self._produced = self.state

    # ------------------------------------------------------------------ internals
    def _prescribed(self, motion: FrameMotion) -> tuple:
        return motion.node_states(self.beam)

    def _with_accelerations(self, st: BeamState, lo: Loads) -> BeamState:
        """Solve M a0 = f_ext - f_int - f_gyro for the initial accelerations."""
        b = self.beam
        nn = b.n_nodes
        z = np.zeros((nn, 3))
        ws = st.omega_spatial()
        allp = Assembler(b, tuple(range(nn)))
        acc_p, alpha_p = np.zeros((nn, 3)), np.zeros((nn, 3))
        if not self.free:  # the prescribed nodes' accelerations load the free ones
            ps = self._prescribed(self.motion)
            pr = self.asm.presc
            acc_p[pr], alpha_p[pr] = ps[3][pr], ps[5][pr]
        r, _ = allp.evaluate(st, np.zeros(6 * nn), lo, K.STIFF | K.INERTIA | K.EXTERNAL,
                             prescribed_state=(st.pos, st.quat, st.vel, acc_p, ws, alpha_p),
                             want_jac=False)
        acc, alpha = np.zeros((nn, 3)), np.zeros((nn, 3))
        if self.asm.n_free:
            _, mmat = self.asm.evaluate(st, np.zeros(6 * nn), lo, K.INERTIA | K.MASSMODE,
                                        prescribed_state=(st.pos, st.quat) + (z,) * 4)
            a = np.zeros(6 * nn)
            a[self.asm.free_dofs] = splu(mmat).solve(-r[self.asm.free])
            a = a.reshape(-1, 6)
            acc, alpha = a[:, :3], a[:, 3:]
        if not self.free:
            ps = self._prescribed(self.motion)
            pr = self.asm.presc
            acc[pr] = ps[3][pr]
            alpha[pr] = np.einsum("nji,nj->ni", st.rotmats()[pr], ps[5][pr])
        return BeamState(st.pos, st.quat, st.vel, acc, st.omega, alpha, st.time)

    # ------------------------------------------------------------------ public API
    def step(self, loads: Loads | None = None, motion: FrameMotion | None = None,
             warm_start: bool = False) -> BeamState:
        """Advance one time step.

        Parameters
        ----------
        loads : Loads, optional
            External loads at the new time ``t + dt`` (dead loads in G, follower loads in the
            nodal/material frames, gravity in G).
        motion : FrameMotion, optional
            Prescribed motion of frame A at ``t + dt`` (clamped beams only; default: the last
            one given, initially at rest).
        warm_start : bool
            Start Newton from the increment of the last step taken from this same state
            (after :meth:`restore`, e.g. in FSI sub-iterations whose loads change little)
            instead of the Newmark predictor. Ignored when there is no such step.

        Returns
        -------
        BeamState at ``t + dt`` (also stored in ``self.state``).
        """
        self._check_closed("step()")
        moved = motion is not None
        if moved:
            if self.free:
                raise ValueError("a prescribed FrameMotion is meaningless for a free beam")
            self.motion = motion
        lo = (loads or Loads()).resolved(self.beam)
        ps = None if self.free else self._prescribed(self.motion)
        t0 = self.state.time
        # loads at the start of the step (for sub-steps): the last step's, unless the state was
        # replaced from outside (then the new loads are used over the whole step)
        lo_start = self._last_loads if self.state is self._produced else lo
        self._warm_ok = warm_start
        self.state, its = self._advance(self.state, lo_start, lo, self.dt, ps,
                                        0 if not moved else self.max_substep_depth)
        self.state = BeamState(self.state.pos, self.state.quat, self.state.vel,
                               self.state.acc, self.state.omega, self.state.alpha,
                               t0 + self.dt)
        self._last_loads = lo
        self._produced = self.state
        self.iterations.append(its)
        self.step_count += 1
        return self.state

    def checkpoint(self) -> dict:
        """Everything :meth:`restore` needs to redo steps from now (e.g. FSI sub-iterations)."""
        return {"state": self.state, "iterations": list(self.iterations),
                "step_count": self.step_count, "loads": self._last_loads,
                "motion": self.motion, "substeps": self.substeps,
                "tangent": {k: dict(v) for k, v in self._tangent.items()}}

    def restore(self, cp: dict) -> None:
        """Return to a :meth:`checkpoint` (including the factorised tangent then in use, so a
        redone step is bit-identical). An open step (:meth:`begin_step`) is abandoned."""
        self._open = None
        self.state = cp["state"]
        self._produced = cp["state"]
        self.iterations = list(cp["iterations"])
        self.step_count = cp["step_count"]
        self._last_loads = cp["loads"]
        self.motion = cp["motion"]
        self.substeps = cp["substeps"]
        self._tangent = {k: dict(v) for k, v in cp["tangent"].items()}

    # ------------------------------------------------------------------ FSI stepping
    def _check_closed(self, what: str) -> None:
        if self._open is not None:
            raise RuntimeError(f"{what} while a step is open (begin_step): commit() or "
                               "abandon() it first")

    def begin_step(self, motion: FrameMotion | None = None) -> None:
        """Open step n+1 (from ``self.state`` to ``t + dt``) for :meth:`iterate`.

        Parameters
        ----------
        motion : FrameMotion, optional
            Prescribed motion of frame A at ``t + dt`` (clamped beams only; default: the last
            one given). It becomes ``self.motion`` at :meth:`commit`.

        Raises ``RuntimeError`` if a step is open already, ``ValueError`` for a motion given
        to a free beam.
        """
        self._check_closed("begin_step()")
        if motion is not None and self.free:
            raise ValueError("a prescribed FrameMotion is meaningless for a free beam")
        mo = motion if motion is not None else self.motion
        ps = None if self.free else self._prescribed(mo)
        self._open = _OpenStep(self.state, mo, ps)

    def iterate(self, loads: Loads | None = None, *,
                tangent: str = "auto") -> tuple[BeamState, dict]:
        """One Newton correction of the open step's increment with ``loads`` at ``t + dt``.

        The first call of a step starts from the predictor of :meth:`step` (the better of
        constant acceleration and constant velocity), later calls from the previous iterate.
        The loads may change from call to call (FSI iterations); with constant loads the
        iterates converge to the state :meth:`step` gives.

        Parameters
        ----------
        loads : Loads, optional
            External loads at ``t + dt``.
        tangent : {"auto", "refresh", "reuse"}
            Factorised tangent to correct with. ``"auto"``: keep the last one (across
            corrections and steps) and refactorise it at the current iterate when there is
            none, when it is ``tangent_max_age`` committed steps old (checked at the first
            correction of a step), or when the correction it gives is larger than
            ``tangent_contraction`` times the previous correction of this step (the correction
            is then recomputed with the fresh tangent). ``"refresh"``: refactorise now.
            ``"reuse"``: keep the last one (refactorise only if there is none).

        Returns
        -------
        trial : BeamState
            The state at ``t + dt`` of the corrected increment.
        info : dict
            ``residual``: relative residual norm before this correction (free DOFs, divided
            by the larger of the first residual of the step and the external loads' norm --
            the measure :meth:`step` converges to ``tol``); ``residual_abs`` the norm itself
            [N, N m]; ``correction``: 2-norm of the change of the increment (m and rad
            mixed); ``increment``: 2-norm of the corrected increment; ``refreshed``: whether
            the tangent was refactorised; ``iteration``: 1 for the first correction of the
            step; ``converged``: ``residual <= tol`` (the previous trial already met the
            tolerance of :meth:`step`).

        Raises
        ------
        RuntimeError
            No open step (call :meth:`begin_step`), or bad ``tangent``.
        ConvergenceError
            Non-finite residual, or a singular tangent (residual history attached).
        """
        o = self._open
        if o is None:
            raise RuntimeError("iterate() needs an open step: call begin_step() first")
        if tangent not in ("auto", "refresh", "reuse"):
            raise ValueError(f"tangent = {tangent!r}; valid: 'auto', 'refresh', 'reuse'")
        lo = (loads or Loads()).resolved(self.beam)
        st, dt, asm = o.base, self.dt, self.asm
        mode = K.STIFF | K.INERTIA | K.EXTERNAL | K.DYNAMIC
        cache = self._tangent.setdefault(dt, {})
        first = o.inc is None
        refresh = (tangent == "refresh" or "lu" not in cache or
                   (tangent == "auto" and first and
                    cache.get("age", 0) >= self.tangent_max_age))
        if first:
            self._warm_ok = False
            r_ext, _ = asm.evaluate(st, np.zeros(6 * self.beam.n_nodes), lo, K.EXTERNAL, dt,
                                    self.beta, self.gamma, o.ps, want_jac=False)
            o.fscale = float(np.linalg.norm(r_ext[asm.free]))
            inc, r = self._predictor(st, lo, dt, o.ps, mode)
            if refresh:
                self._factorise(o, inc, lo, cache)
        else:
            inc = o.inc
            if refresh:
                r = self._factorise(o, inc, lo, cache)
            else:
                r, _ = asm.evaluate(st, inc, lo, mode, dt, self.beta, self.gamma, o.ps,
                                    want_jac=False)
        rf = r if asm.n_free == r.size else r[asm.free]
        nr = float(np.sqrt(rf @ rf))
        o.history.append(nr)
        if not np.isfinite(nr):
            raise ConvergenceError("beam Newmark (iterate)", o.history,
                                   step=self.step_count + 1, tolerance=self.tol)
        scale = max(o.history[0], o.fscale)
        delta = cache["lu"].solve(-rf)
        dn = float(np.sqrt(delta @ delta))
        inc_norm = float(np.sqrt(inc @ inc))
        if tangent == "auto" and not refresh and (
                dn > self.tangent_rtol * inc_norm or
                (len(o.history) > 2 and dn > self.tangent_contraction * o.last_correction)):
            # a large correction (where a stale tangent's error, ~ a tenth of it, would
            # matter), or the stale tangent no longer contracts: refactorise at this iterate
            self._factorise(o, inc, lo, cache)
            refresh = True
            delta = cache["lu"].solve(-rf)
            dn = float(np.sqrt(delta @ delta))
        big = np.abs(delta.reshape(-1, 6)[:, 3:]).max() if delta.size else 0.0
        if big > 0.5:  # as in newton(): at most 0.5 rad per node and correction
            delta = delta * (0.5 / big)
            dn *= 0.5 / big
        inc = inc.copy()
        if asm.n_free == inc.size:
            inc += delta
        else:
            inc[asm.free_dofs] += delta
        o.inc, o.loads, o.last_correction = inc, lo, dn
        o.trial = self._state_from_increment(st, inc, dt, o.ps)
        rel = nr / scale if scale > 0 else 0.0
        info = {"residual": rel, "residual_abs": nr, "correction": dn,
                "increment": float(np.sqrt(inc @ inc)), "refreshed": refresh,
                "iteration": len(o.history), "converged": rel <= self.tol}
        return o.trial, info

    def _factorise(self, o: _OpenStep, inc: np.ndarray, lo: Loads, cache: dict) -> np.ndarray:
        """Refactorise the tangent at ``inc`` into ``cache``; returns the residual there."""
        try:
            r, lu = self.asm.evaluate(o.base, inc, lo, K.STIFF | K.INERTIA | K.EXTERNAL |
                                      K.DYNAMIC, self.dt, self.beta, self.gamma, o.ps,
                                      want_jac="lu")
        except RuntimeError:  # singular tangent
            cache.pop("lu", None)
            raise ConvergenceError("beam Newmark (iterate: singular tangent)", o.history,
                                   step=self.step_count + 1, tolerance=self.tol) from None
        cache["lu"], cache["kmax"], cache["age"] = lu, lu.kmax, 0
        return r

    def commit(self) -> BeamState:
        """Accept the last :meth:`iterate` trial as the state at ``t + dt``; returns it (also
        ``self.state``). ``self.iterations`` records the number of corrections. Raises
        ``RuntimeError`` without an open step or before the first :meth:`iterate`."""
        o = self._open
        if o is None:
            raise RuntimeError("commit() needs an open step: call begin_step() first")
        if o.trial is None:
            raise RuntimeError("commit() before any iterate(): the open step has no trial state")
        self.state = o.trial
        self.motion = o.motion
        self._last_loads = o.loads
        self._produced = self.state
        self._warm = (o.base, self.dt, o.inc.copy())
        self.iterations.append(len(o.history))
        self.step_count += 1
        cache = self._tangent.get(self.dt)
        if cache is not None and "lu" in cache:
            cache["age"] = cache.get("age", 0) + 1
        self._open = None
        return self.state

    def abandon(self) -> None:
        """Drop the open step (if any); the state stays at ``t``."""
        self._open = None

    @property
    def step_open(self) -> bool:
        """Whether a step is open (:meth:`begin_step` without :meth:`commit`/:meth:`abandon`)."""
        return self._open is not None

    def _advance(self, st: BeamState, lo0: Loads, lo1: Loads, dt: float, ps, depth: int):
        """Newmark step of size dt; on non-convergence, two half steps (linearly interpolated
        loads), at most ``max_substep_depth`` levels deep."""
        try:
            return self._newmark(st, lo1, dt, ps)
        except ConvergenceError:
            if depth >= self.max_substep_depth:
                raise
        self.substeps += 1
        log.info("beam Newmark: step %d split in two (dt = %g s)", self.step_count + 1, dt / 2)
        mid = Loads(*(0.5 * (getattr(lo0, f) + getattr(lo1, f)) for f in
                      ("dead", "follower", "distributed_dead", "distributed_follower",
                       "gravity")))
        s1, i1 = self._advance(st, lo0, mid, 0.5 * dt, ps, depth + 1)
        s2, i2 = self._advance(s1, mid, lo1, 0.5 * dt, ps, depth + 1)
        return s2, i1 + i2

    def _predictor(self, st: BeamState, lo: Loads, dt: float, ps, mode: int) -> tuple:
        """Starting increment of Newton and its residual: the candidate with the smallest
        residual among

        * constant acceleration, ``[dt v + dt^2/2 a, dt Omega + dt^2/2 A]`` (exact for smooth
          motion to O(dt^3); trial accelerations = the last ones),
        * constant velocity, ``[dt v, dt Omega]`` (trial accelerations ~ -the last ones),
        * with ``warm_start``, the converged increment of the last step from this same state.

        Why not constant acceleration alone: members that are light and very stiff (the HALE
        tail: 0.1 kg/m, EA = 1.5e8 N, omega dt up to ~1e3) take accelerations of hundreds of
        m/s^2 from a small load imbalance; extrapolating them over the step puts the member
        ``dt^2/2 a`` (centimetres, tenths of a radian) away from its elastic equilibrium -- a
        residual ~ (omega dt)^2 times the imbalance, 1e7-1e8 N -- and Newton, started that far
        out in a nonlinear region, wanders and fails. In such a stiff mode the discrete
        solution barely moves within a step, which the constant-velocity guess matches. Each
        extra candidate costs one residual evaluation (no tangent), ~5 % of a full-Newton
        iteration; the winner's residual is Newton's first.
        """
        h = 0.5 * dt * dt
        cands = [np.concatenate([dt * st.vel + h * st.acc, dt * st.omega + h * st.alpha],
                                axis=1).ravel(),
                 np.concatenate([dt * st.vel, dt * st.omega], axis=1).ravel()]
        warm = self._warm
        if self._warm_ok and warm is not None and warm[0] is st and warm[1] == dt:
            cands.insert(0, warm[2].copy())
        best, r_best, n_best = cands[-1], None, np.inf
        for c in cands:
            r, _ = self.asm.evaluate(st, c, lo, mode, dt, self.beta, self.gamma, ps,
                                     want_jac=False)
            nr = float(np.linalg.norm(r[self.asm.free]))
            if nr < n_best:  # NaN never wins
                best, r_best, n_best = c, r, nr
        return best, r_best

    def _newmark(self, st: BeamState, lo: Loads, dt: float, ps):
        be, ga = self.beta, self.gamma
        mode = K.STIFF | K.INERTIA | K.EXTERNAL | K.DYNAMIC
        inc0, r0 = self._predictor(st, lo, dt, ps, mode)
        cache = self._tangent.setdefault(dt, {}) if self.reuse_tangent else None
        inc, _, hist = newton(self.asm, st, lo, mode,
                              dt=dt, beta=be, gamma=ga, prescribed_state=ps, tol=self.tol,
                              max_iter=self.max_iter, step=self.step_count + 1,
                              solver="beam Newmark", inc0=inc0, tangent_cache=cache, r0=r0)
        self._warm = (st, dt, inc.copy())
        return self._state_from_increment(st, inc, dt, ps), len(hist) - 1

    def _state_from_increment(self, st: BeamState, inc: np.ndarray, dt: float,
                              ps) -> BeamState:
        """The state at ``st.time + dt`` that the Newmark relations give for increment ``inc``
        (prescribed nodes as ``ps``)."""
        inc = np.ascontiguousarray(inc.reshape(-1, 6))
        pos, quat, vel, acc, omega, alpha = K.apply_increment(
            st.pos, st.quat, st.vel, st.acc, st.omega, st.alpha, inc, True, dt, self.beta,
            self.gamma)
        if ps is not None:
            pr = self.asm.presc
            pos[pr], quat[pr] = ps[0][pr], ps[1][pr]
            rt = np.array([rotmat(q) for q in quat[pr]])
            vel[pr], acc[pr] = ps[2][pr], ps[3][pr]
            omega[pr] = np.einsum("nji,nj->ni", rt, ps[4][pr])
            alpha[pr] = np.einsum("nji,nj->ni", rt, ps[5][pr])
        return BeamState(pos, quat, vel, acc, omega, alpha, st.time + dt)

    def frame_A(self) -> dict:
        """Frame A now: ``pos`` (G) [m], ``quat`` (A in G), ``vel_A`` [m/s] and ``omega_A``
        [rad/s] in A components, ``acc_A``, ``alpha_A`` likewise."""
        i = self.reference_node
        st = self.state
        c = rotmat(st.quat[i])
        return {"pos": st.pos[i].copy(), "quat": st.quat[i].copy(), "vel_A": c.T @ st.vel[i],
                "omega_A": st.omega[i].copy(), "acc_A": c.T @ st.acc[i],
                "alpha_A": st.alpha[i].copy()}

    def positions_in_A(self) -> np.ndarray:
        """Node positions relative to A's origin, in A components [m], (n_nodes, 3)."""
        f = self.frame_A()
        return (self.state.pos - f["pos"]) @ rotmat(f["quat"])
