"""``gustenv/HALE-v0``: gust-load alleviation on the very flexible HALE T-tail aircraft."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from gustenv.envs import spaces as layout
from gustenv.envs.cache import get_model, get_trim
from gustenv.envs.turbulence import TurbulenceSource
from gustenv.errors import ConvergenceError, FieldBoundsError
from gustenv.sim import Simulation
from gustenv.wind import CASES
from gustenv.wind.field import GridField

__all__ = ["HALEEnv", "PAPER_OFFSETS", "DEFAULT_REWARD_WEIGHTS", "REWARD_TERMS"]

PAPER_OFFSETS = (0.0, 10.0, 50.0, 200.0, -200.0)
"""Initial lateral positions Y [m] of the paper's LES cases L*1..L*5 (table 3)."""

DEFAULT_REWARD_WEIGHTS = {"oop": 25.0, "torsion": 25.0, "altitude": 1.0, "attitude": 0.5,
                          "effort": 0.05, "alive": 1.0}
"""Reward weights: with the default ``load_scale`` the load terms are ``-(dOOP / 100 N m)^2``
and ``-(dT / 10 N m)^2``, so open loop in regular von Kármán turbulence (root OOP deviation
RMS ~40-65 N m, torsion ~3-5 N m) costs ~0.2-0.5 per step against the alive bonus of 1 (v0.1
used oop 1, torsion 0.5: ~0.01 per step, invisible in the return)."""
REWARD_TERMS = tuple(f"reward_{k}" for k in DEFAULT_REWARD_WEIGHTS)

_TERMINATIONS = ("ground_strike", "structural_limit", "attitude_limit", "airspeed_limit",
                 "angular_rate_limit", "altitude_limit", "solver_nonconvergence",
                 "observation_bounds")
_TRUNCATIONS = ("duration", "wind_record_end", "left_wind_field")


def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


def _positive(name, value):
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be finite and > 0; got {value!r}")
    return v


class HALEEnv(gym.Env):
    r"""Gust-load alleviation on the very flexible HALE T-tail flying through turbulence.

    ## Description

    The HALE T-tail of Murua, Palacios & Graham (2012), as flown in Deskos, del Carre &
    Palacios (seed paper, section 5): a 32 m span, very flexible wing (geometrically-exact
    beam) coupled to an unsteady vortex lattice and free-flight rigid-body dynamics
    (:class:`gustenv.sim.Simulation`). At reset the aircraft is trimmed for level flight at
    ``airspeed`` and placed at ``altitude`` (paper: 10 m) heading into the mean wind; it then
    flies through the chosen turbulence — none, 1D von Kármán, 2D Kaimal-IEC, a 3D LES field or
    any wind field. The agent moves the elevator (about trim) and the two ailerons to keep the
    wing-root bending and torsion near their trimmed values while holding the flight path.
    With a zero action the elevator stays *exactly* at its trim deflection: the paper's open
    loop.

    ## Action Space

    ``Box(-1, 1, (n,), float32)``; n = 3, plus 1 with ``rudder=True``, plus 1 with
    ``thrust=True``. The env itself never clips: a non-finite action or one outside
    [-1, 1] is a ``ValueError``. Clipping to the Box is the documented Gymnasium/SB3 behaviour
    of the caller (``gymnasium.wrappers.ClipAction``; Stable-Baselines3 clips Box actions
    before ``step``), so wrap the env if your policy can leave the Box.

    | Num | Action | Command | Default authority |
    |-----|--------|---------|-------------------|
    | 0 | elevator | trim + a * authority [rad], trailing edge down positive | 15 deg - abs(trim) |
    | 1 | left aileron | a * authority [rad], trailing edge down positive | 20 deg |
    | 2 | right aileron | a * authority [rad], trailing edge down positive | 20 deg |
    | (3) | rudder | a * authority [rad], trailing edge to +y_A | 20 deg |
    | (last) | thrust | trim + a * authority [N] | trim thrust (0 .. 2 x trim) |

    The command passes through a first-order actuator (time constant
    ``actuator_time_constant``, exact discretisation per physics step) and a rate limit
    (default the aircraft's 60 deg/s): per physics step of ``dt``
    ``delta += clip((cmd - delta) (1 - exp(-dt / tau)), -rate dt, rate dt)``.

    ## Observation Space

    ``Box(-bound, bound, (n,), float32)``: the groups named in ``observation``, in the order
    loads, flight, actuators, tips, preview. Every entry is ``value / scale``;
    ``env.observation_entries`` lists (name, group, scale, bound, unit, meaning) and
    ``env.observation_index[name]`` the index. Default groups: loads, flight, actuators
    (19 entries).

    | Group | Entries | Scale | Bound (normalised) |
    |-------|---------|-------|--------------------|
    | loads | (torsion, oop, ip) of the right then left wing minus trim [N m] | ``load_scale`` (50, 500, 500) | 2 x ``structural_limits`` / scale |
    | flight | altitude_error [m] | 10 | 2 x ``max_altitude_error`` / 10 |
    | flight | vertical_speed [m/s] | 5 | 2 (upper airspeed limit + 15) / 5 |
    | flight | pitch [rad] | 0.2 | (pi/2) / 0.2 |
    | flight | roll [rad] | 0.5 | pi / 0.5 |
    | flight | heading_error [rad] | 0.5 | pi / 0.5 |
    | flight | airspeed_error [m/s] | 5 | 2 x widest airspeed-limit margin / 5 |
    | flight | alpha [rad] | 0.2 | pi / 0.2 |
    | flight | roll_rate, pitch_rate, yaw_rate (p, q, r in A) [rad/s] | 1 | 2 x ``max_angular_rate`` |
    | actuators | position of each action channel (elevator and thrust minus trim) | authority | 1 |
    | tips | right, left wing-tip height above the reference point in A minus trim [m] | 1 | 1.1 (wing length + trim rise) |
    | preview | wind (u, v, w) in G minus the reference wind, at each of ``preview_distances`` ahead [m/s] | 2 | 25 |

    Loads are the internal root moments of each wing (DESIGN.md: torsion M_x, out-of-plane
    bending M_y, in-plane bending M_z, left wing mirrored). The preview samples the wind at the
    reference point's height along the nose's horizontal direction, like a nose lidar; the
    reference wind is U10 of ``case`` along +x ("none", "vonkarman"), the log-law U(altitude)
    ("kaimal", "mann"), or the wind at the start point at t = 0 (files, LES, wind objects). When a
    preview point falls outside a non-periodic field the episode is truncated
    (``left_wind_field``) and that last observation's preview entries are 0. If an
    entry ever leaves its bound (a quantity not covered by a termination limit), the episode
    terminates with reason ``"observation_bounds"`` and that final observation is clipped to
    the Box, with the clipped entry names in ``info["observation_clipped"]``.

    ## Rewards

    With load deviations normalised by ``load_scale`` and averaged over the physics steps of
    the agent step (``n_sub = control_dt / dt``), and both wings averaged:

    - ``reward_oop = -w_oop * mean((dOOP / s_oop)^2)``
    - ``reward_torsion = -w_torsion * mean((dT / s_T)^2)``
    - ``reward_altitude = -w_altitude * (altitude_error / 10 m)^2``
    - ``reward_attitude = -w_attitude * ((roll / 0.5 rad)^2 + (heading_error / 0.5 rad)^2)``
    - ``reward_effort = -w_effort * mean(action^2)``
    - ``reward_alive = w_alive`` if the step did not terminate, else 0

    ``reward = sum of the six terms``; each term is in ``info`` under its name. Default
    weights ``{"oop": 25, "torsion": 25, "altitude": 1, "attitude": 0.5, "effort": 0.05,
    "alive": 1}`` (``reward_weights`` overrides any of them). The scale: with the default
    ``load_scale`` the load terms read ``-(dOOP / 100 N m)^2`` and ``-(dT / 10 N m)^2``; open
    loop in regular von Kármán turbulence (root OOP RMS ~40-65 N m, torsion RMS ~3-5 N m) costs
    ~0.2-0.5 per step, so the load terms, not the alive bonus, set the differences in return
    between controllers. The alive bonus still outweighs the regular-case load cost, so
    ending an episode early never pays.

    ## Starting State

    Trimmed symmetric level flight (angle of attack, elevator and thrust from
    :func:`gustenv.sim.trim`, cached), deformed wing, at ``(x0, y0, altitude)`` with heading
    ``heading`` (default pi: into the +x mean wind of every built-in source; a user wind object
    defaults to into its local wind). x0 = 0 for fields periodic in x, else the downwind end of
    the field less the aircraft's length and wake. y0 = 0, or the LES offset Y (with
    ``les_field`` entries: x0 and y0 of the reset seed's entry). The only
    randomness is the turbulence realisation (von Kármán, Kaimal) and, if asked, the LES
    offset Y, both drawn from ``self.np_random``: without those there is nothing random.

    ## Episode End

    ``terminated`` (reason in ``info["termination_reason"]``):
    ``ground_strike`` (any structural node at z <= 0), ``structural_limit`` (a root-load
    deviation beyond ``structural_limits``), ``attitude_limit`` (abs(pitch) > ``max_pitch_deg``
    or abs(roll) > ``max_roll_deg``), ``airspeed_limit`` (outside ``airspeed_limits``),
    ``angular_rate_limit`` (a body rate beyond ``max_angular_rate``), ``altitude_limit``
    (abs(altitude error) > ``max_altitude_error``), ``solver_nonconvergence`` (FSI or beam
    Newton failure), ``observation_bounds`` (see above).

    ``truncated`` (reason in ``info["truncation_reason"]``): ``duration`` reached,
    ``wind_record_end`` (a time-resolved field's last snapshot would be passed in the next
    step) and ``left_wind_field`` (the aircraft, its wake or the preview would leave a
    non-periodic field). The env needs no ``TimeLimit`` wrapper.

    ## Arguments

    | Argument | Default | Meaning |
    |----------|---------|---------|
    | turbulence | "vonkarman" | "none" (steady mean wind U10 of ``case``), "vonkarman", "kaimal", "mann", "les", a field-file path (gustenv.wind HDF5 or TurbSim .bts), or a ``WindField`` |
    | case | "regular" | "mild", "regular" or "severe" (paper table 1) |
    | aircraft | "flexible" | "flexible", "stiff", "sharpy", an ``Aircraft`` or a ``CoupledModel`` |
    | duration | 120.0 | episode length [s] |
    | dt | 0.025 | physics time step [s] |
    | control_dt | None | agent step [s], an integer multiple of ``dt`` (default ``dt``) |
    | airspeed | 10.0 | trim airspeed [m/s] |
    | altitude | 10.0 | initial height of the reference point [m] |
    | heading | None | initial heading [rad] (see Starting State) |
    | observation | ("loads", "flight", "actuators") | groups among loads, flight, actuators, tips, preview |
    | preview_distances | (10, 20, 40) | preview points ahead of the aircraft [m] |
    | reward_weights | None | dict overriding ``DEFAULT_REWARD_WEIGHTS`` |
    | load_scale | (50, 500, 500) | normalisation of (torsion, OOP, IP) deviations [N m] |
    | structural_limits | (500, 5000, 5000) | root-load deviation limits [N m] |
    | max_pitch_deg, max_roll_deg | 45, 60 | attitude limits [deg] |
    | airspeed_limits | None | (min, max) [m/s], default (0.5, 2) x airspeed |
    | max_angular_rate | 3.0 | body-rate limit [rad/s] |
    | max_altitude_error | 50.0 | altitude-error limit [m] |
    | rudder, thrust | False | add the rudder / thrust action channels |
    | actuator_limits_deg | None | dict channel -> authority [deg] (thrust: [N]) |
    | actuator_rates_deg | None | dict channel -> rate limit [deg/s] (default the aircraft's) |
    | actuator_time_constant | 0.05 | first-order actuator lag [s]; 0 for a pure rate limit |
    | les_field | None | field file for "les", or a dict: path, offset_y (metres, "random" = one of the paper's 0, 10, 50, 200, -200 m drawn by the seed, or a sequence to draw from), start_x, mode, method; or entries: seed -> (offset_y, start_x) [m], the entry each ``reset(seed)`` flies (other seeds are refused) |
    | turbulence_options | None | keyword arguments of ``von_karman`` / ``kaimal`` / ``mann`` / ``open_field`` |
    | turbulence_pool | 16 | number of cached stochastic realisations (None: fresh seed every reset) |
    | wake_panels | 20 | UVLM wake rows (paper / SHARPy: 20) |
    | max_fsi, fsi_tol | 40, 1e-4 | FSI iterations and tolerance per physics step |
    | cache_dir | None | disk cache folder of trims and Kaimal boxes (None: ``$GUSTENV_CACHE_DIR`` or ~/.cache/gustenv; False: memory only) |
    | render_mode | None | None or "rgb_array" |
    | fidelity | "nonlinear" | "linear": the same task on the linear model (:mod:`gustenv.envs.linear_env`) |

    ## Version History

    - v0: initial release (gustenv 0.1); reward weights rescaled so the load terms carry
      the signal (oop 1 -> 25, torsion 0.5 -> 25, altitude 0.1 -> 1, attitude 0.1 -> 0.5,
      effort 0.01 -> 0.05; issue 20).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 40}

    def __new__(cls, *args, fidelity: str = "nonlinear", **kwargs):
        # fidelity="linear" builds the same task on the linear model (gustenv.envs.linear_env)
        if fidelity not in ("nonlinear", "linear"):
            raise ValueError(f"fidelity must be 'nonlinear' or 'linear'; got {fidelity!r}")
        if fidelity == "linear" and cls is HALEEnv:
            from gustenv.envs.linear_env import LinearHALEEnv

            cls = LinearHALEEnv
        return super().__new__(cls)

    def __init__(self, turbulence="vonkarman", case: str = "regular", aircraft="flexible", *,
                 duration: float = 120.0, dt: float = 0.025, control_dt: float | None = None,
                 airspeed: float = 10.0, altitude: float = 10.0, heading: float | None = None,
                 observation=layout.DEFAULT_OBS, preview_distances=(10.0, 20.0, 40.0),
                 reward_weights: dict | None = None, load_scale=(50.0, 500.0, 500.0),
                 structural_limits=(500.0, 5000.0, 5000.0), max_pitch_deg: float = 45.0,
                 max_roll_deg: float = 60.0, airspeed_limits=None,
                 max_angular_rate: float = 3.0, max_altitude_error: float = 50.0,
                 rudder: bool = False, thrust: bool = False,
                 actuator_limits_deg: dict | None = None,
                 actuator_rates_deg: dict | None = None,
                 actuator_time_constant: float = 0.05, les_field=None,
                 turbulence_options: dict | None = None, turbulence_pool: int | None = 16,
                 wake_panels: int = 20, max_fsi: int = 40, fsi_tol: float = 1e-4,
                 cache_dir=None, render_mode: str | None = None, fidelity: str = "nonlinear"):
        super().__init__()
        if fidelity != "nonlinear" and type(self) is HALEEnv:
            raise ValueError(f"HALEEnv is the fidelity='nonlinear' env; got {fidelity!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}; got {render_mode!r}")
        self.render_mode = render_mode
        self.dt = _positive("dt", dt)
        self.duration = _positive("duration", duration)
        cdt = self.dt if control_dt is None else _positive("control_dt", control_dt)
        n_sub = round(cdt / self.dt)
        if n_sub < 1 or abs(n_sub * self.dt - cdt) > 1e-9 * cdt:
            raise ValueError(f"control_dt must be an integer multiple of dt = {self.dt} s; "
                             f"got {control_dt}")
        self.n_sub, self.control_dt = int(n_sub), n_sub * self.dt
        self.max_steps = int(round(self.duration / self.control_dt))
        if self.max_steps < 1:
            raise ValueError(f"duration {duration} s is shorter than control_dt "
                             f"{self.control_dt} s")
        self.airspeed = _positive("airspeed", airspeed)
        self.altitude = _positive("altitude", altitude)
        self.heading_arg = None if heading is None else float(heading)
        if int(wake_panels) != wake_panels or wake_panels < 1:
            raise ValueError(f"wake_panels must be an integer >= 1; got {wake_panels}")
        self.wake_panels, self.max_fsi, self.fsi_tol = int(wake_panels), int(max_fsi), fsi_tol
        if case not in CASES:
            raise ValueError(f"unknown turbulence case {case!r}; valid: {sorted(CASES)}")
        self.case = case
        # ---- wind
        les = self._les_options(les_field, turbulence)
        self.les = les
        self._entry_x = None
        self.turbulence_name = (turbulence if isinstance(turbulence, str) and
                                turbulence in ("none", "vonkarman", "kaimal", "mann", "les") else
                                ("file" if isinstance(turbulence, (str, Path)) else "wind"))
        opts = dict(turbulence_options or {})
        if les is not None:
            opts = {**{k: les[k] for k in ("mode", "method") if k in les}, **opts}
        self.source = TurbulenceSource(turbulence, case, opts, les["path"] if les else None,
                                       turbulence_pool, disk=cache_dir)
        # ---- aircraft and trim
        self.aircraft = aircraft            # as given: a preset name, Aircraft or model
        self.model = get_model(aircraft)
        self.cache_dir = cache_dir
        self.trim = get_trim(self.model, airspeed=self.airspeed, rho=1.225, gravity=9.81,
                             dt=self.dt, wake_panels=self.wake_panels, disk=cache_dir)
        self._trim_loads = self.trim.root_loads()
        # ---- actuators
        self.channels = ["elevator", "aileron_left", "aileron_right"]
        if rudder:
            self.channels.append("rudder")
        if thrust:
            self.channels.append("thrust")
        self._setup_actuators(actuator_limits_deg or {}, actuator_rates_deg or {},
                              actuator_time_constant)
        # ---- limits
        self.load_scale = self._triple("load_scale", load_scale)
        self.structural_limits = self._triple("structural_limits", structural_limits)
        self.max_pitch = np.deg2rad(_positive("max_pitch_deg", max_pitch_deg))
        self.max_roll = np.deg2rad(_positive("max_roll_deg", max_roll_deg))
        if self.max_pitch >= np.pi / 2 or self.max_roll >= np.pi:
            raise ValueError(f"max_pitch_deg must be < 90 and max_roll_deg < 180; got "
                             f"{max_pitch_deg}, {max_roll_deg}")
        lims = (0.5 * self.airspeed, 2.0 * self.airspeed) if airspeed_limits is None else \
            tuple(float(v) for v in airspeed_limits)
        if len(lims) != 2 or not 0 <= lims[0] < self.airspeed < lims[1]:
            raise ValueError(f"airspeed_limits must be (min, max) with min < airspeed "
                             f"{self.airspeed} < max; got {airspeed_limits}")
        self.airspeed_limits = lims
        self.max_angular_rate = _positive("max_angular_rate", max_angular_rate)
        self.max_altitude_error = _positive("max_altitude_error", max_altitude_error)
        # ---- reward
        unknown = set(reward_weights or {}) - set(DEFAULT_REWARD_WEIGHTS)
        if unknown:
            raise ValueError(f"unknown reward weight(s) {sorted(unknown)}; valid: "
                             f"{sorted(DEFAULT_REWARD_WEIGHTS)}")
        self.reward_weights = {**DEFAULT_REWARD_WEIGHTS, **(reward_weights or {})}
        for k, v in self.reward_weights.items():
            if not (math.isfinite(float(v)) and float(v) >= 0):
                raise ValueError(f"reward weight {k!r} must be finite and >= 0; got {v}")
        # ---- spaces
        self.observation_groups = self._groups(observation)
        self.preview_distances = tuple(float(d) for d in preview_distances)
        if "preview" in self.observation_groups and (
                not self.preview_distances or min(self.preview_distances) <= 0):
            raise ValueError(f"preview_distances must be positive distances [m]; got "
                             f"{preview_distances}")
        self.observation_entries = self._entries()
        self.observation_index = {e.name: i for i, e in enumerate(self.observation_entries)}
        self._scales = np.array([e.scale for e in self.observation_entries])
        bounds = np.array([e.bound for e in self.observation_entries], dtype=np.float32)
        self._bounds = bounds
        self.observation_space = spaces.Box(-bounds, bounds, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(self.channels),), dtype=np.float32)
        self.sim: Simulation | None = None
        self._done = True

    # ------------------------------------------------------------------ construction helpers
    @staticmethod
    def _triple(name, value) -> np.ndarray:
        v = np.asarray(value, dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise ValueError(f"{name} must be 3 positive numbers (torsion, OOP, IP) [N m]; got "
                             f"{value}")
        return v

    @staticmethod
    def _groups(observation) -> tuple:
        groups = (observation,) if isinstance(observation, str) else tuple(observation)
        bad = [g for g in groups if g not in layout.OBS_GROUPS]
        if bad or not groups or len(set(groups)) != len(groups):
            raise ValueError(f"observation must be distinct groups among {layout.OBS_GROUPS}; "
                             f"got {observation!r}")
        return tuple(g for g in layout.OBS_GROUPS if g in groups)

    @staticmethod
    def _les_options(les_field, turbulence):
        if les_field is None:
            return None
        opts = {"path": les_field} if isinstance(les_field, (str, Path)) else dict(les_field)
        unknown = set(opts) - {"path", "offset_y", "start_x", "entries", "mode", "method"}
        if unknown or "path" not in opts:
            raise ValueError(f"les_field must be a path or a dict with 'path' and optionally "
                             f"'offset_y', 'start_x', 'entries', 'mode', 'method'; got "
                             f"{les_field!r}")
        if turbulence != "les":
            raise ValueError(f"les_field is only used with turbulence='les'; got turbulence="
                             f"{turbulence!r}")
        if "entries" in opts:
            if "offset_y" in opts or "start_x" in opts:
                raise ValueError("les_field 'entries' sets offset_y and start_x per seed; give "
                                 "either 'entries' or 'offset_y' / 'start_x'")
            entries = {}
            for seed, entry in dict(opts["entries"]).items():
                yx = tuple(float(v) for v in np.ravel(entry))
                if int(seed) != seed or len(yx) != 2 or not all(map(math.isfinite, yx)):
                    raise ValueError(f"les_field entries map an integer seed to finite "
                                     f"(offset_y, start_x) [m]; got {seed!r}: {entry!r}")
                entries[int(seed)] = yx
            if not entries:
                raise ValueError("les_field entries must not be empty")
            opts["entries"] = entries
        off = opts.get("offset_y", 0.0)
        if isinstance(off, str):
            if off != "random":
                raise ValueError(f"les_field offset_y must be metres, 'random' or a sequence; "
                                 f"got {off!r}")
            opts["offset_choices"] = PAPER_OFFSETS
        elif np.ndim(off) == 1:
            choices = tuple(float(v) for v in off)
            if not choices or not all(math.isfinite(v) for v in choices):
                raise ValueError(f"les_field offset_y sequence must be finite metres; got {off}")
            opts["offset_choices"] = choices
        else:
            if not math.isfinite(float(off)):
                raise ValueError(f"les_field offset_y must be finite; got {off}")
            opts["offset_choices"] = (float(off),)
        return opts

    def _setup_actuators(self, limits_deg, rates_deg, tau):
        unknown = (set(limits_deg) | set(rates_deg)) - set(self.channels)
        if unknown:
            raise ValueError(f"actuator settings for unknown/disabled channel(s) "
                             f"{sorted(unknown)}; channels: {self.channels}")
        ac = self.model.control_limits()
        trim_e = self.trim.elevator
        self.authority, self.rate = {}, {}
        for c in self.channels:
            if c == "thrust":
                auth = float(limits_deg.get(c, abs(self.trim.thrust)))
                self.authority[c] = _positive("thrust authority [N]", auth)
                if "thrust" in rates_deg:
                    raise ValueError("thrust has no rate limit (only the first-order lag)")
                self.rate[c] = math.inf
                continue
            lim, rate = ac[c]
            centre = trim_e if c == "elevator" else 0.0
            room = lim - abs(centre)
            auth = np.deg2rad(float(limits_deg[c])) if c in limits_deg else room
            if not (math.isfinite(auth) and 0 < auth <= room + 1e-12):
                raise ValueError(f"actuator_limits_deg[{c!r}] = {np.rad2deg(auth):.4g} deg "
                                 f"must be in (0, {np.rad2deg(room):.4g}] deg (deflection "
                                 f"limit {np.rad2deg(lim):.4g} deg about {np.rad2deg(centre):.4g}"
                                 f" deg)")
            self.authority[c] = float(min(auth, room))
            r = np.deg2rad(float(rates_deg[c])) if c in rates_deg else rate
            self.rate[c] = _positive(f"actuator_rates_deg[{c!r}] (rad/s)", r)
        tau = float(tau)
        if not (math.isfinite(tau) and tau >= 0):
            raise ValueError(f"actuator_time_constant must be >= 0 s; got {tau}")
        self.actuator_time_constant = tau
        self._gain = 1.0 if tau == 0 else -math.expm1(-self.dt / tau)
        self._centre = {c: (trim_e if c == "elevator" else self.trim.thrust if c == "thrust"
                            else 0.0) for c in self.channels}

    def _entries(self) -> list:
        out = []
        if "loads" in self.observation_groups:
            out += layout.load_entries(self.load_scale, self.structural_limits)
        if "flight" in self.observation_groups:
            out += layout.flight_entries(self.max_altitude_error, self.max_angular_rate,
                                         self.airspeed_limits, self.airspeed)
        if "actuators" in self.observation_groups:
            out += layout.actuator_entries(self.channels, self.authority)
        if "tips" in self.observation_groups:
            wing = self.model.surfaces[0].nodes
            pts = self.model.beam.nodes[wing]
            length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
            rise = float(np.abs(self._trim_tip()).max())
            out += layout.tip_entries(1.1 * (length + rise))
        if "preview" in self.observation_groups:
            out += layout.preview_entries(self.preview_distances)
        return out

    def _trim_tip(self) -> np.ndarray:
        st = self.trim.state
        tips = [s.nodes[-1] for s in self.model.surfaces[:2]]
        ref = self.model.reference_node
        return np.array([st.pos[i, 2] - st.pos[ref, 2] for i in tips])

    def _draw_episode_start(self, seed: int | None = None):
        """Draw the episode's wind realisation and lateral offset (``self.wind``,
        ``wind_seed``, ``offset_y``), or look up the LES entry of the reset ``seed``; return
        ``(wind, offset_y [m], heading [rad] or None for into the wind, start x in G [m])``."""
        wind, wind_seed = self.source.draw(self.np_random)
        self._entry_x = None
        if self.les and "entries" in self.les:
            entries = self.les["entries"]
            if seed is None or int(seed) not in entries:
                raise ValueError(f"this LES env flies the entries of the seeds "
                                 f"{min(entries)}..{max(entries)} ({len(entries)} seeds, "
                                 f"les_field['entries']) only: reset(seed=...) with one of "
                                 f"them; got seed {seed!r}")
            offset, self._entry_x = entries[int(seed)]
        else:
            choices = self.les["offset_choices"] if self.les else (0.0,)
            offset = float(choices[int(self.np_random.integers(len(choices)))]) \
                if len(choices) > 1 else float(choices[0])
        self.wind, self.wind_seed, self.offset_y = wind, wind_seed, offset
        heading = self.heading_arg
        if heading is None and self.source.kind != "wind":
            heading = np.pi
        x0 = self._start_x(wind, heading)
        return wind, offset, heading, x0

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"HALE-v0 reset takes no options; got {sorted(options)}")
        wind, offset, heading, x0 = self._draw_episode_start(seed)
        self.sim = Simulation(self.model, wind, dt=self.dt, airspeed=self.airspeed,
                              position=(x0, offset, self.altitude), heading=heading,
                              wake_panels=self.wake_panels, trim_result=self.trim,
                              max_fsi=self.max_fsi, fsi_tol=self.fsi_tol, rate_limits=False)
        low = float(self.sim.state.pos[:, 2].min())
        if low <= 0.0:
            raise ValueError(f"altitude {self.altitude} m puts the trimmed aircraft's lowest "
                             f"point at z = {low:.3f} m, below the ground; raise altitude")
        self.heading0 = self.sim.heading0
        self.time_limit = self.source.time_limit(wind)
        self.mean_wind = self._mean_wind(wind, x0)
        self.position = {c: self._centre[c] for c in self.channels}
        self.steps = 0
        self._done = False
        fs = self.sim.flight_state()
        obs, _ = self._observe(fs)
        info = {"t": 0.0, "turbulence_seed": self.wind_seed, "offset_y": self.offset_y,
                "root_loads": self.sim.root_loads()}
        return obs, info

    def _checked_action(self, action) -> np.ndarray:
        """The action as a float64 vector, refused unless finite, in [-1, 1] and of the
        action space's shape."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (len(self.channels),):
            raise ValueError(f"action must have shape ({len(self.channels)},) for channels "
                             f"{self.channels}; got {np.shape(action)}")
        if not np.all(np.isfinite(a)) or np.any(np.abs(a) > 1.0):
            raise ValueError(f"action {a.tolist()} must be finite and in [-1, 1] (the action "
                             f"space {self.action_space})")
        return a

    def step(self, action):
        if self._done or self.sim is None:
            raise RuntimeError("the episode has ended (or never started): call reset()")
        a = self._checked_action(action)
        command = {c: self._centre[c] + a[k] * self.authority[c]
                   for k, c in enumerate(self.channels)}
        sq = np.zeros(3)
        done_sub, term, trunc = 0, "", ""
        fsi = 0
        for _ in range(self.n_sub):
            trunc = self._pre_step_truncation()
            if trunc:
                break
            self._actuate(command)
            try:
                res = self.sim.step(self._sim_controls())
            except ConvergenceError:
                term = "solver_nonconvergence"
                break
            except FieldBoundsError:        # the aircraft or its wake left the wind field
                trunc = "left_wind_field"
                break
            except np.linalg.LinAlgError:
                term = "solver_nonconvergence"
                break
            fsi += res.fsi_iterations
            d = (res.root_loads - self._trim_loads) / self.load_scale
            if not np.all(np.isfinite(d)):
                term = "solver_nonconvergence"
                break
            sq += (d ** 2).mean(axis=0)
            done_sub += 1
            term = self._limits(res.root_loads)
            if term:
                break
        self.steps += 1
        if not term and not trunc:
            if self.steps >= self.max_steps:
                trunc = "duration"
            elif self._pre_step_truncation():     # the next step would pass the record's end
                trunc = "wind_record_end"
        fs = self.sim.flight_state()
        clipped = []
        try:
            obs, clipped = self._observe(fs)
        except FieldBoundsError:          # the preview looks outside the field
            trunc = trunc or "left_wind_field"
            obs, clipped = self._observe(fs, preview=False)
        if clipped and not term:
            term = "observation_bounds"
        mean_sq = sq / done_sub if done_sub else \
            ((((self.sim.root_loads() - self._trim_loads) / self.load_scale) ** 2).mean(axis=0))
        terms = self._reward_terms(mean_sq, fs, a, bool(term))
        reward = float(sum(terms.values()))
        self._done = bool(term or trunc)
        info = {**terms, "t": float(self.sim.t), "termination_reason": term,
                "truncation_reason": trunc if not term else "",
                "turbulence_seed": self.wind_seed, "offset_y": self.offset_y,
                "root_loads": self.sim.root_loads(), "fsi_iterations": fsi,
                "observation_clipped": tuple(clipped)}
        return obs, reward, bool(term), bool(trunc) and not term, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        from gustenv.envs.render import render_frame

        return render_frame(self)

    def close(self):
        self.sim = None
        self._done = True

    # ------------------------------------------------------------------ pieces
    def _start_x(self, wind, heading) -> float:
        if self._entry_x is not None:
            return float(self._entry_x)
        if self.les and self.les.get("start_x") is not None:
            return float(self.les["start_x"])
        if isinstance(wind, GridField) and not wind.periodic[0] and wind.x.size > 1:
            nodes = self.model.beam.nodes
            reach = float(np.linalg.norm(nodes - nodes[self.model.reference_node], axis=1).max())
            margin = reach + self.wake_panels * self.airspeed * self.dt + 1.0
            lo, hi = wind.extent[0]
            going_minus_x = heading is None or math.cos(heading) < 0
            x0 = hi - margin if going_minus_x else lo + margin
            if not lo < x0 < hi:
                raise ValueError(f"the wind field's x extent [{lo}, {hi}] m is shorter than the "
                                 f"aircraft and its wake ({margin:.1f} m)")
            return x0
        return 0.0

    def _mean_wind(self, wind, x0) -> np.ndarray:
        if self.source.kind in ("none", "vonkarman"):
            return np.array([CASES[self.case].U10, 0.0, 0.0])
        if self.source.kind in ("kaimal", "mann"):
            return np.array([float(CASES[self.case].mean_wind(self.altitude)), 0.0, 0.0])
        return wind.velocity(np.array([[x0, self.offset_y, self.altitude]]), 0.0)[0]

    def _pre_step_truncation(self) -> str:
        if self.sim.t + self.dt > self.time_limit + 1e-9 * max(1.0, self.time_limit):
            return "wind_record_end"
        return ""

    def _actuate(self, command: dict) -> None:
        for c in self.channels:
            cur = self.position[c]
            move = (command[c] - cur) * self._gain
            if math.isfinite(self.rate[c]):
                step = self.rate[c] * self.dt
                move = min(max(move, -step), step)
            self.position[c] = cur + move

    def _sim_controls(self) -> dict:
        return {c: v for c, v in self.position.items()}

    def _limits(self, loads) -> str:
        sim = self.sim
        if float(sim.state.pos[:, 2].min()) <= 0.0:
            return "ground_strike"
        dev = np.abs(loads - self._trim_loads)
        if np.any(dev > self.structural_limits):
            return "structural_limit"
        fs = sim.flight_state()
        if abs(fs["pitch"]) > self.max_pitch or abs(fs["roll"]) > self.max_roll:
            return "attitude_limit"
        if not self.airspeed_limits[0] <= fs["airspeed"] <= self.airspeed_limits[1]:
            return "airspeed_limit"
        if np.any(np.abs(fs["omega_A"]) > self.max_angular_rate):
            return "angular_rate_limit"
        if abs(fs["position"][2] - self.altitude) > self.max_altitude_error:
            return "altitude_limit"
        return ""

    def physical_observation(self, fs=None, preview: bool = True) -> np.ndarray:
        """The observation before normalisation (SI units, same order), float64."""
        sim = self.sim
        fs = sim.flight_state() if fs is None else fs
        parts = []
        g = self.observation_groups
        if "loads" in g:
            parts.append((sim.root_loads() - self._trim_loads).ravel())
        if "flight" in g:
            om = fs["omega_A"]
            parts.append([fs["position"][2] - self.altitude, fs["velocity_G"][2], fs["pitch"],
                          fs["roll"], _wrap(fs["heading"] - self.heading0),
                          fs["airspeed"] - self.airspeed, fs["alpha"], om[0], om[1], om[2]])
        if "actuators" in g:
            parts.append([self.position[c] - (self._centre[c] if c in ("elevator", "thrust")
                                              else 0.0) for c in self.channels])
        if "tips" in g:
            parts.append(fs["tip_z"] - self._trim_tip())
        if "preview" in g:
            if preview:
                parts.append(self._preview(fs).ravel())
            else:
                parts.append(np.zeros(3 * len(self.preview_distances)))
        return np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts])

    def _preview(self, fs) -> np.ndarray:
        h = fs["heading"]
        ahead = np.array([math.cos(h), math.sin(h), 0.0])
        pts = fs["position"][None, :] + np.array(self.preview_distances)[:, None] * ahead
        return self.sim.wind.velocity(pts, self.sim.t) - self.mean_wind

    def _observe(self, fs, preview: bool = True):
        raw = self.physical_observation(fs, preview) / self._scales
        out = np.abs(raw) > self._bounds
        clipped = [self.observation_entries[i].name for i in np.flatnonzero(out)]
        if clipped:
            raw = np.clip(raw, -self._bounds, self._bounds)
        return raw.astype(np.float32), clipped

    def _reward_terms(self, mean_sq, fs, action, terminated: bool) -> dict:
        w = self.reward_weights
        dz = (fs["position"][2] - self.altitude) / 10.0
        att = (fs["roll"] / 0.5) ** 2 + (_wrap(fs["heading"] - self.heading0) / 0.5) ** 2
        return {"reward_oop": -w["oop"] * float(mean_sq[1]),
                "reward_torsion": -w["torsion"] * float(mean_sq[0]),
                "reward_altitude": -w["altitude"] * float(dz ** 2),
                "reward_attitude": -w["attitude"] * float(att),
                "reward_effort": -w["effort"] * float(np.mean(action ** 2)),
                "reward_alive": 0.0 if terminated else float(w["alive"])}
