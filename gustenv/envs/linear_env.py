"""``gustenv/HALE-v0`` with ``fidelity="linear"``: the same task on the linear flight model.

:class:`LinearHALEEnv` is :class:`~gustenv.envs.hale_env.HALEEnv` — the same arguments,
action and observation spaces, actuators, rewards, limits, seeding and turbulence sources —
with the coupled nonlinear simulation replaced by the reduced linear model about the same
trim (:func:`gustenv.linear.linearise`, cached on disk: the first build flies the nonlinear
model for some minutes). Per physics step the gust input is the wind at the model's gust lead
point, on the flight path ahead of the reference point, minus the wind at the start point at
t = 0 (the air the aircraft is trimmed in, as in the nonlinear env); the aircraft's position
follows the trimmed track plus the model's along-, cross-track and altitude deviations.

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

from gustenv.envs.hale_env import HALEEnv, _wrap
from gustenv.errors import FieldBoundsError
from gustenv.linear import linearise
from gustenv.linear._kernels import advance
from gustenv.linear.channels import GUST_INPUTS, flight_axes

__all__ = ["LinearHALEEnv"]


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
        self.linear = linearise(self.model, airspeed=self.airspeed, dt=self.dt,
                                wake_panels=self.wake_panels, trim_result=self.trim,
                                cache_dir=self.cache_dir, **opts)
        lin = self.linear
        missing = [c for c in self.channels if c not in lin.input_index]
        if missing:
            raise ValueError(f"the linear model lacks the input(s) {missing}")
        self._A, self._B, self._C = lin.A, lin.B, lin.C
        self._u_rows = np.array([lin.input_index[c] for c in self.channels])
        self._g_rows = np.array([lin.input_index[g] for g in lin.gusts])
        self._g_axes = np.array([GUST_INPUTS.index(g) for g in lin.gusts])
        out = lin.output_index
        self._loads_rows = np.array([out[k] for k in ("torsion_right", "oop_right", "ip_right",
                                                      "torsion_left", "oop_left", "ip_left")])
        self._i = {k: out[k] for k in ("altitude", "vertical_speed", "pitch", "roll", "heading",
                                       "airspeed", "alpha", "sideslip", "p", "q", "r",
                                       "tip_z_right", "tip_z_left", "along_track",
                                       "cross_track", "forward_speed", "lateral_speed")}
        self._centres = np.array([self._centre[c] for c in self.channels])
        self._authorities = np.array([self.authority[c] for c in self.channels])
        self._load_scale2 = np.tile(self.load_scale, 2)
        self._limits2 = np.tile(self.structural_limits, 2)
        self._rate_rows = np.array([out[k] for k in ("p", "q", "r")])
        self._rates = np.array([self.rate[c] * self.dt for c in self.channels])
        st = self.trim.state
        self._rel_nodes = st.pos - st.pos[self.model.reference_node]
        self.x = None

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        gym.Env.reset(self, seed=seed)
        if options:
            raise ValueError(f"HALE-v0 reset takes no options; got {sorted(options)}")
        wind, offset, heading, x0 = self._draw_episode_start()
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
        self._lead = self.linear.info["lead_distance"] * self._axes[0]
        self._gust_axes = self._axes[self._g_axes]
        self.time_limit = self.source.time_limit(wind)
        self.mean_wind = self._mean_wind(wind, x0)
        self.position = {c: self._centre[c] for c in self.channels}
        self._pos = self._centres.copy()
        self.x = np.zeros(self.linear.order)
        self._x_next = np.zeros(self.linear.order)
        self.y = np.zeros(len(self.linear.outputs))
        self.t = 0.0
        self.steps = 0
        self._done = False
        self.sim = _LinearView(self)
        obs, _ = self._observe_linear()
        info = {"t": 0.0, "turbulence_seed": self.wind_seed, "offset_y": self.offset_y,
                "root_loads": self._root_loads()}
        return obs, info

    def step(self, action):
        if self._done or self.x is None:
            raise RuntimeError("the episode has ended (or never started): call reset()")
        a = self._checked_action(action)
        command = self._centres + a * self._authorities
        sq = np.zeros(3)
        done_sub, term, trunc = 0, "", ""
        u = np.zeros(self._B.shape[1])
        for _ in range(self.n_sub):
            if self.t + self.dt > self.time_limit + 1e-9 * max(1.0, self.time_limit):
                trunc = "wind_record_end"
                break
            move = np.clip((command - self._pos) * self._gain, -self._rates, self._rates)
            self._pos = self._pos + move
            try:
                g = self._gust()
            except FieldBoundsError:
                trunc = "left_wind_field"
                break
            u[self._u_rows] = self._pos - self._centres
            u[self._g_rows] = g
            advance(self._A, self._B, self._C, self.x, u, self._x_next, self.y)
            self.x, self._x_next = self._x_next, self.x
            self.t += self.dt
            d = self.y[self._loads_rows] / self._load_scale2
            sq += 0.5 * (d[:3] ** 2 + d[3:] ** 2)
            done_sub += 1
            term = self._limits_linear()
            if term:
                break
        for k, c in enumerate(self.channels):
            self.position[c] = float(self._pos[k])
        self.steps += 1
        if not term and not trunc:
            if self.steps >= self.max_steps:
                trunc = "duration"
            elif self.t + self.dt > self.time_limit + 1e-9 * max(1.0, self.time_limit):
                trunc = "wind_record_end"
        try:
            obs, clipped = self._observe_linear()
        except FieldBoundsError:
            trunc = trunc or "left_wind_field"
            obs, clipped = self._observe_linear(preview=False)
        if clipped and not term:
            term = "observation_bounds"
        if done_sub:
            mean_sq = sq / done_sub
        else:
            d = self.y[self._loads_rows] / self._load_scale2
            mean_sq = 0.5 * (d[:3] ** 2 + d[3:] ** 2)
        terms = self._reward_terms(mean_sq, self._flight(), a, bool(term))
        reward = float(sum(terms.values()))
        self._done = bool(term or trunc)
        info = {**terms, "t": float(self.t), "termination_reason": term,
                "truncation_reason": trunc if not term else "",
                "turbulence_seed": self.wind_seed, "offset_y": self.offset_y,
                "root_loads": self._root_loads(), "fsi_iterations": 0,
                "observation_clipped": tuple(clipped)}
        return obs, reward, bool(term), bool(trunc) and not term, info

    def render(self):
        return None

    def close(self):
        self.x = None
        self.sim = None
        self._done = True

    # ------------------------------------------------------------------ pieces
    def _reference_position(self) -> np.ndarray:
        y, i = self.y, self._i
        p = self._pos0 + self._ground * self.t + y[i["along_track"]] * self._axes[0] \
            + y[i["cross_track"]] * self._axes[1]
        p[2] += y[i["altitude"]]
        return p

    def _gust(self) -> np.ndarray:
        p = self._reference_position() + self._lead
        return self._gust_axes @ (self.wind.velocity(p.reshape(1, 3), self.t)[0] - self._w0)

    def _root_loads(self) -> np.ndarray:
        return self._trim_loads + self.y[self._loads_rows].reshape(2, 3)

    def _flight(self) -> dict:
        """The flight-state entries the rewards and limits read (as ``flight_state`` names)."""
        y, i = self.y, self._i
        pos = self._reference_position()
        return {"position": pos, "roll": float(y[i["roll"]]),
                "heading": self.heading0 + float(y[i["heading"]]),
                "pitch": self.trim.alpha + float(y[i["pitch"]]),
                "airspeed": self.airspeed + float(y[i["airspeed"]]),
                "omega_A": y[[i["p"], i["q"], i["r"]]]}

    def _limits_linear(self) -> str:
        y, i = self.y, self._i
        alt = self.altitude + self._w0[2] * self.t + y[i["altitude"]]
        if alt + self._low <= 0.0:
            return "ground_strike"
        if np.any(np.abs(y[self._loads_rows]) > self._limits2):
            return "structural_limit"
        if abs(self.trim.alpha + y[i["pitch"]]) > self.max_pitch or \
                abs(y[i["roll"]]) > self.max_roll:
            return "attitude_limit"
        if not self.airspeed_limits[0] <= self.airspeed + y[i["airspeed"]] <= \
                self.airspeed_limits[1]:
            return "airspeed_limit"
        if np.abs(y[self._rate_rows]).max() > self.max_angular_rate:
            return "angular_rate_limit"
        if abs(alt - self.altitude) > self.max_altitude_error:
            return "altitude_limit"
        return ""

    def physical_observation(self, fs=None, preview: bool = True) -> np.ndarray:
        """The observation before normalisation (SI units, same order), float64."""
        y, i = self.y, self._i
        parts = []
        g = self.observation_groups
        if "loads" in g:
            parts.append(y[self._loads_rows])
        if "flight" in g:
            vz = self._w0[2] + y[i["vertical_speed"]]
            alt = self._w0[2] * self.t + y[i["altitude"]]
            parts.append([alt, vz, self.trim.alpha + y[i["pitch"]], y[i["roll"]],
                          _wrap(y[i["heading"]]), y[i["airspeed"]],
                          self.trim.alpha + y[i["alpha"]], y[i["p"]], y[i["q"]], y[i["r"]]])
        if "actuators" in g:
            parts.append(self._pos - np.array([self._centre[c] if c in ("elevator", "thrust")
                                               else 0.0 for c in self.channels]))
        if "tips" in g:
            parts.append([y[i["tip_z_right"]], y[i["tip_z_left"]]])
        if "preview" in g:
            if preview:
                h = self.heading0 + y[i["heading"]]
                ahead = np.array([math.cos(h), math.sin(h), 0.0])
                pts = self._reference_position()[None, :] + \
                    np.array(self.preview_distances)[:, None] * ahead
                parts.append((self.wind.velocity(pts, self.t) - self.mean_wind).ravel())
            else:
                parts.append(np.zeros(3 * len(self.preview_distances)))
        return np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts])

    def _observe_linear(self, preview: bool = True):
        raw = self.physical_observation(None, preview) / self._scales
        out = np.abs(raw) > self._bounds
        clipped = []
        if out.any():
            clipped = [self.observation_entries[k].name for k in np.flatnonzero(out)]
            raw = np.clip(raw, -self._bounds, self._bounds)
        return raw.astype(np.float32), clipped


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


def _frame(heading: float, pitch: float) -> np.ndarray:
    """Rotation of frame A in G for a heading and a nose-up pitch (no roll)."""
    from gustenv.sim.flight import frame_quaternion
    from gustenv.structure.rotations import rotmat

    return rotmat(frame_quaternion(heading, pitch))
