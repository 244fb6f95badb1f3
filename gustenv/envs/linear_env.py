"""``gustenv/HALE-v0`` with ``fidelity="linear"``: the same task on the linear flight model.

:class:`LinearHALEEnv` is :class:`~gustenv.envs.hale_env.HALEEnv` — the same arguments,
action and observation spaces, actuators, rewards, limits, seeding and turbulence sources —
with the coupled nonlinear simulation replaced by the reduced linear model about the same
trim (:func:`gustenv.linear.linearise`, cached on disk: the first build flies the nonlinear
model for some minutes). Per physics step the gust inputs are the wind on the model's gust
line (the wings' leading edges moved to the gust lead point, on the flight path ahead of the
reference point; :mod:`gustenv.linear.spanwise`) minus the wind at the start point at t = 0
(the air the aircraft is trimmed in, as in the nonlinear env), projected on the model's
spanwise gust stations, so a field that varies along the span (Kaimal planes, Mann boxes,
LES) loads the wings unevenly; the aircraft's position
follows the trimmed track plus the model's along-, cross-track and altitude deviations.

One numba kernel (:mod:`gustenv.envs._linear_kernels`) does the whole agent step for the
winds it samples itself (uniform winds, steady and frozen :class:`~gustenv.wind.GridField`:
"none", von Kármán, Kaimal, Mann); other winds (time-resolved fields, wind objects) are
sampled in Python around the same kernels. The model is stepped in its real modal
coordinates (:func:`gustenv.linear.modal_form`, O(n) per physics step; the kinematic
integrators as they are): ``env.x`` is that
modal state, ``env.y`` the model's outputs.

Differences from the nonlinear env (by construction of a linear model): the loads and
flight state are deviations superposed linearly; ``ground_strike`` tests the trimmed
aircraft's lowest point moved by the altitude deviation; ``solver_nonconvergence`` cannot
happen and ``info["fsi_iterations"]`` is 0; there is no ``render``. Only the elevator and
aileron channels exist (``rudder`` and ``thrust`` raise). ``env.sim`` is a view with the
``t``, ``wind``, ``flight_state()`` and ``root_loads()`` the baseline controllers read.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from gustenv.envs import _linear_kernels as K
from gustenv.envs.cache import get_model
from gustenv.envs.hale_env import HALEEnv
from gustenv.errors import FieldBoundsError
from gustenv.linear import linearise, modal_form
from gustenv.linear.channels import flight_axes
from gustenv.wind import GridField, UniformWind

__all__ = ["LinearHALEEnv"]

#: The observation groups in the kernels' full layout, in order.
_GROUPS = ("loads", "flight", "actuators", "tips", "preview")


class LinearHALEEnv(HALEEnv):
    """The HALE-v0 task on the linear model (see the module docstring and
    :class:`~gustenv.envs.hale_env.HALEEnv` for spaces, rewards and arguments).

    Extra arguments
    ---------------
    linear_options : dict, optional
        Keyword arguments of :func:`gustenv.linear.linearise` (e.g. ``order``, ``duration``).
    """

    metadata = {"render_modes": [], "render_fps": 40}

    def __init__(self, *args, fidelity: str = "linear", linear_options: dict | None = None,
                 **kwargs):
        if fidelity != "linear":
            raise ValueError(f"LinearHALEEnv is the fidelity='linear' env; got {fidelity!r}")
        if kwargs.get("render_mode") is not None:
            raise ValueError("the linear env does not render (render_mode must be None)")
        for ch in ("rudder", "thrust"):
            if kwargs.get(ch):
                raise ValueError(f"the linear model has no {ch} input: {ch}=True needs "
                                 f"fidelity='nonlinear'")
        super().__init__(*args, fidelity="nonlinear", **kwargs)
        self.fidelity = "linear"
        opts = dict(linear_options or {})
        # a preset aircraft goes to linearise by name (the same model and trim, so the same
        # cache key): a cold build then flies its pulse flights in linearise's default two
        # processes, which build the model and read the trim themselves
        preset = self.aircraft
        by_name = isinstance(preset, str) and get_model(preset) is self.model
        self.linear = linearise(preset if by_name else self.model, airspeed=self.airspeed,
                                dt=self.dt, wake_panels=self.wake_panels,
                                trim_result=None if by_name else self.trim,
                                cache_dir=self.cache_dir, **opts)
        lin = self.linear
        missing = [c for c in self.channels if c not in lin.input_index]
        if missing:
            raise ValueError(f"the linear model lacks the input(s) {missing}")
        # modal coordinates of the balanced part: an O(n) time step (the env's state self.x
        # is z = T^-1 x); the kinematic integrators (a Jordan block: the cross-track
        # position integrates the heading) stay as they are, with dense rows
        self._A, self._Ak, self._B, self._C = _modal_with_integrators(lin)
        out = lin.output_index
        self._u_rows = np.array([lin.input_index[c] for c in self.channels])
        self._g_rows = np.array([lin.input_index[g] for g in lin.gusts], dtype=np.int64)
        self._g_axes = np.asarray(lin.gust_direction, dtype=np.int64)
        self._g_proj = np.ascontiguousarray(lin.gust_projection)
        self._loads_rows = np.array([out[k] for k in ("torsion_right", "oop_right", "ip_right",
                                                      "torsion_left", "oop_left", "ip_left")])
        self._iy = np.array([out[k] for k in K.Y_NAMES])
        self._i = {k: out[k] for k in ("altitude", "vertical_speed", "pitch", "roll", "heading",
                                       "airspeed", "alpha", "sideslip", "p", "q", "r",
                                       "tip_z_right", "tip_z_left", "along_track",
                                       "cross_track", "forward_speed", "lateral_speed")}
        self._centres = np.array([self._centre[c] for c in self.channels])
        self._authorities = np.array([self.authority[c] for c in self.channels])
        self._load_scale2 = np.tile(self.load_scale, 2)
        self._limits2 = np.tile(self.structural_limits, 2)
        self._rates = np.array([self.rate[c] * self.dt for c in self.channels])
        self._weights = np.array([self.reward_weights[k] for k in
                                  ("oop", "torsion", "altitude", "attitude", "effort", "alive")],
                                 dtype=float)
        npv = len(self.preview_distances) if "preview" in self.observation_groups else 0
        self._distances = np.array(self.preview_distances[:npv], dtype=float)
        sizes = {"loads": 6, "flight": 10, "actuators": len(self.channels), "tips": 2,
                 "preview": 3 * npv}
        first = np.cumsum([0] + [sizes[g] for g in _GROUPS])
        self._sel = np.concatenate([np.arange(first[k], first[k + 1]) for k, g in
                                    enumerate(_GROUPS) if g in self.observation_groups])
        self._preview_slice = slice(first[4], first[5])
        self._phys = np.zeros(first[-1])
        self._bounds64 = self._bounds.astype(float)
        st = self.trim.state
        self._rel_nodes = st.pos - st.pos[self.model.reference_node]
        self.x = None

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        gym.Env.reset(self, seed=seed)
        if options:
            raise ValueError(f"HALE-v0 reset takes no options; got {sorted(options)}")
        wind, offset, heading, x0 = self._draw_episode_start(seed)
        pos0 = np.array([x0, offset, self.altitude])
        w0 = wind.velocity(pos0[None], 0.0)[0]
        if heading is None:
            horiz = math.hypot(w0[0], w0[1])
            heading = math.atan2(-w0[1], -w0[0]) if horiz > 1e-9 else math.pi
        self.heading0 = float(heading)
        self._axes = flight_axes(self.heading0)
        rot = _frame(self.heading0, self.trim.alpha)
        self._low = float((self._rel_nodes @ rot.T)[:, 2].min())
        if self.altitude + self._low <= 0.0:
            raise ValueError(f"altitude {self.altitude} m puts the trimmed aircraft's lowest "
                             f"point at z = {self.altitude + self._low:.3f} m, below the "
                             f"ground; raise altitude")
        self._pos0, self._w0 = pos0, w0
        self._ground = w0 + self.airspeed * self._axes[0]
        self._line = np.ascontiguousarray(self.linear.gust_line @ self._axes)
        self._gust_axes = np.ascontiguousarray(self._axes[self._g_axes])
        self.time_limit = self.source.time_limit(wind)
        self.mean_wind = self._mean_wind(wind, x0)
        self._par = np.array([self.dt, self.time_limit, self.altitude, self._low,
                              self.max_pitch, self.max_roll, *self.airspeed_limits,
                              self.max_angular_rate, self.max_altitude_error, self.trim.alpha,
                              self.airspeed, self._gain, self.heading0])
        self._wind_arrays(wind)
        self._act = self._centres.copy()
        n, m = self.linear.order, self._B.shape[1]
        self.x, self._xn, self._u = np.zeros(n), np.zeros(n), np.zeros(m)
        self.y = np.zeros(len(self.linear.outputs))
        self._clock = np.zeros(1)
        self._line_points = pos0 + self._line                    # gust line at t = 0
        self._points = np.zeros((len(self._distances), 3))
        self._codes = np.zeros(6, dtype=np.int64)
        self._root = np.zeros((2, 3))
        self._obs = np.zeros(len(self._sel), np.float32)
        self._clipped = np.zeros(len(self._sel), dtype=np.bool_)
        self._terms = np.zeros(7)
        self.steps = 0
        self._done = False
        self.sim = _LinearView(self)
        self._finish(np.zeros(len(self.channels)), np.zeros(3), reset=True)
        info = {"t": 0.0, "turbulence_seed": self.wind_seed, "offset_y": self.offset_y,
                "root_loads": self._root_loads()}
        return self._obs.copy(), info

    def step(self, action):
        if self._done or self.x is None:
            raise RuntimeError("the episode has ended (or never started): call reset()")
        a = self._checked_action(action)
        self.steps += 1
        codes = self._codes
        if self._kind != K.WIND_GIVEN:
            K.agent_step(self.n_sub, self._A, self._Ak, self._B, self._C, self.x, self._xn, self.y,
                         self._u, self._u_rows, self._g_rows, self._act, a,
                         self._authorities, self._centres, self._rates, self._par,
                         self._clock, self._pos0, self._ground, self._axes, self._line,
                         self._gust_axes, self._g_proj, self._w0, self._kind, *self._grid,
                         self._loads_rows, self._load_scale2, self._limits2, self._iy,
                         self._distances, self.mean_wind, self._sel, self._scales,
                         self._bounds64, self._weights, self.max_steps - self.steps, codes,
                         self._phys, self._points, self._obs, self._clipped, self._terms,
                         self._line_points, self._trim_loads, self._root)
        else:
            codes[:] = 0
            sq = np.zeros(3)
            for _ in range(self.n_sub):
                if K.record_ends(self._par, self._clock[0]):
                    codes[1] = 2
                    break
                try:
                    g = self.wind.velocity(self._line_points, self._clock[0])
                except FieldBoundsError:
                    codes[1], codes[4] = 3, 1
                    break
                self._substeps(1, a, g, sq)
                if codes[0] or codes[1]:
                    break
            self._finish(a, sq)
        term = K.TERMINATIONS[codes[0] - 1] if codes[0] else ""
        trunc = K.TRUNCATIONS[codes[1] - 1] if codes[1] else ""
        self._done = bool(term or trunc)
        terms = self._terms.tolist()
        clipped = tuple(self.observation_entries[k].name
                        for k in np.flatnonzero(self._clipped)) if codes[5] else ()
        info = {"reward_oop": terms[0], "reward_torsion": terms[1],
                "reward_altitude": terms[2], "reward_attitude": terms[3],
                "reward_effort": terms[4], "reward_alive": terms[5], "t": float(self._clock[0]),
                "termination_reason": term, "truncation_reason": trunc if not term else "",
                "turbulence_seed": self.wind_seed, "offset_y": self.offset_y,
                "root_loads": self._root.copy(), "fsi_iterations": 0,
                "observation_clipped": clipped}
        return self._obs.copy(), terms[6], bool(term), bool(trunc) and not term, info

    def _checked_action(self, action) -> np.ndarray:
        """:meth:`HALEEnv._checked_action` with a fast accept path for an in-range array of
        the action space's shape (the rest, and every refusal, goes to it)."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape == self.action_space.shape and (np.abs(a) <= 1.0).all():
            return a
        return super()._checked_action(action)

    def render(self):
        return None

    def close(self):
        self.x = None
        self.sim = None
        self._done = True

    # ------------------------------------------------------------------ pieces
    @property
    def t(self) -> float:
        """Time since reset [s]."""
        return float(self._clock[0])

    @property
    def position(self) -> dict:
        """Actuator positions by channel (absolute: elevator about 0, not trim) [rad]."""
        return {c: float(v) for c, v in zip(self.channels, self._act)}

    def _wind_arrays(self, wind):
        """Pick the kernels' wind kind for ``wind`` and the arrays they sample it with."""
        z3 = np.zeros(3)
        empty = np.zeros((1, 1, 1), np.float32)
        grid = (z3, z3, z3, np.ones(3), np.ones(3, dtype=np.int64),
                np.zeros(3, dtype=np.bool_), empty, empty, empty)
        if isinstance(wind, UniformWind):
            self._kind = K.WIND_UNIFORM
            grid = (np.asarray(wind.value, dtype=float),) + grid[1:]
        elif isinstance(wind, GridField) and wind.t.size == 1 and wind.method == "linear":
            self._kind = K.WIND_GRID
            frozen = np.zeros(3) if wind.frozen_velocity is None else \
                np.asarray(wind.frozen_velocity, dtype=float)
            grid = (z3, frozen, wind._origin, wind._spacing, wind._n, wind._periodic,
                    *wind.snapshot(0))
        else:
            self._kind = K.WIND_GIVEN
        self._grid = grid

    def _substeps(self, n_sub, action, gust, sq):
        K.substeps(n_sub, self._A, self._Ak, self._B, self._C, self.x, self._xn, self.y, self._u,
                   self._u_rows, self._g_rows, self._act, action, self._authorities,
                   self._centres, self._rates, self._par, self._clock, self._pos0,
                   self._ground, self._axes, self._line, self._gust_axes, self._g_proj,
                   self._w0, self._kind, gust, *self._grid, self._loads_rows,
                   self._load_scale2, self._limits2, self._iy, sq, self._codes,
                   self._line_points)

    def _finish(self, action, sq, reset: bool = False):
        """The end-of-step kernel; for ``WIND_GIVEN`` the preview wind is sampled here (at
        reset a preview outside the field raises :class:`FieldBoundsError`)."""
        given, status = self._points, -1
        if self._kind == K.WIND_GIVEN and len(self._distances):
            K.preview_points(self.y, self._iy, self._pos0, self._ground, self._axes,
                             self._par, self._clock[0], self._distances, self._points)
            try:
                given = self.wind.velocity(self._points, self._clock[0])
            except FieldBoundsError:
                if reset:
                    raise
                status = 0
        steps_left = 1 if reset else self.max_steps - self.steps
        K.finish(self.y, self._iy, self._loads_rows, self._load_scale2, self._act,
                 self._centres, self._par, self._clock, self._w0, self._pos0, self._ground,
                 self._axes, self._kind, given, status, *self._grid, self._distances,
                 self.mean_wind, self._sel, self._scales, self._bounds64, self._weights,
                 np.asarray(action, dtype=float), sq, steps_left, self._codes, self._phys,
                 self._points, self._obs, self._clipped, self._terms, self._trim_loads,
                 self._root)
        if reset and self._codes[3]:
            self.wind.velocity(self._points, 0.0)      # raises the field's FieldBoundsError
        if reset:
            self._codes[:] = 0

    def _reference_position(self) -> np.ndarray:
        p = np.empty(3)
        K.reference_position(self.y, self._iy, self._pos0, self._ground, self._axes,
                             self._clock[0], p)
        return p

    def _root_loads(self) -> np.ndarray:
        return self._root.copy()

    def _flight(self) -> dict:
        """The flight-state entries the rewards and limits read (as ``flight_state`` names)."""
        y, i = self.y, self._i
        pos = self._reference_position()
        return {"position": pos, "roll": float(y[i["roll"]]),
                "heading": self.heading0 + float(y[i["heading"]]),
                "pitch": self.trim.alpha + float(y[i["pitch"]]),
                "airspeed": self.airspeed + float(y[i["airspeed"]]),
                "omega_A": y[[i["p"], i["q"], i["r"]]]}

    def physical_observation(self, fs=None, preview: bool = True) -> np.ndarray:
        """The observation before normalisation (SI units, same order), float64, at the
        current state (``fs`` is not used: the linear env has no flight-state dict)."""
        phys = self._phys.copy()
        if not preview:
            phys[self._preview_slice] = 0.0
        return phys[self._sel]


class _LinearView:
    """What controllers read from ``env.sim`` of the nonlinear env — ``t``, ``wind``,
    ``flight_state()`` and ``root_loads()`` — from the linear env's outputs."""

    def __init__(self, env: LinearHALEEnv):
        self._env = env
        self.wind = env.wind

    @property
    def t(self) -> float:
        return self._env.t

    def root_loads(self) -> np.ndarray:
        return self._env._root_loads()

    def flight_state(self) -> dict:
        env = self._env
        y, i = env.y, env._i
        fs = env._flight()
        vel = env._ground + np.array([*(y[i["forward_speed"]] * env._axes[0][:2] +
                                        y[i["lateral_speed"]] * env._axes[1][:2]),
                                      y[i["vertical_speed"]]])
        fs.update({"velocity_G": vel, "alpha": env.trim.alpha + float(y[i["alpha"]]),
                   "sideslip": float(y[i["sideslip"]]), "wind": env.wind.velocity(
                       fs["position"][None], env.t)[0],
                   "tip_z": env._trim_tip() + y[[i["tip_z_right"], i["tip_z_left"]]]})
        return fs


def _modal_with_integrators(lin):
    """``(bands (3, na), Ak (nk, n), B, C)``: ``lin`` in the coordinates ``z = T^-1 x`` with
    ``T = blockdiag(T_a, I)``, ``T_a`` the real modal basis of the ``na`` balanced states
    (:func:`gustenv.linear.modal_form`) and ``Ak`` the rows of the ``nk`` kinematic
    integrators."""
    na = int(lin.info.get("aero_order", lin.order))
    bands, _, _, Ta = modal_form(lin.A[:na, :na], lin.B[:na], lin.C[:, :na])
    n = lin.order
    T = np.eye(n)
    T[:na, :na] = Ta
    Ti = np.eye(n)
    Ti[:na, :na] = np.linalg.inv(Ta)
    Ak = np.ascontiguousarray((Ti @ lin.A @ T)[na:])
    return bands, Ak, np.ascontiguousarray(Ti @ lin.B), np.ascontiguousarray(lin.C @ T)


def _frame(heading: float, pitch: float) -> np.ndarray:
    """Rotation of frame A in G for a heading and a nose-up pitch (no roll)."""
    from gustenv.sim.flight import frame_quaternion
    from gustenv.structure.rotations import rotmat

    return rotmat(frame_quaternion(heading, pitch))
