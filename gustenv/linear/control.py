"""LQG load alleviation designed on the linear flight model, with a model of the turbulence.

The regulator minimises, on the balanced aeroelastic state x of the model with its altitude
integrator (the other kinematic integrators, heading and track, left out: they neither load
the wing nor matter to the task) and the gust state g,

    J = sum_k  sum_i (y_i,k / s_i)^2 + sum_j rho (u_j,k / a_j)^2,

with the weighted outputs y_i = C_i x + D_i,g g (root OOP and torsion of both wings by default,
plus light weights on pitch rate, vertical speed and altitude so the flight path stays damped
and the aircraft holds its height: without the altitude a gust feed-forward through the
elevator let the nonlinear aircraft sink into the ground), their
scales s_i, the controls u_j (elevator, ailerons) and their authorities a_j:
``K = (R + B^T P B)^-1 B^T P A`` with P from :func:`scipy.linalg.solve_discrete_are` on the
augmented system ``[x; g]`` (the gust block is uncontrollable and stable, so K holds a gust
feed-forward). A steady-state Kalman filter (the dual Riccati equation) estimates ``[x; g]``
from the measured root loads, body rates, pitch, roll, alpha, airspeed, vertical speed and
altitude.

The gust inputs of the model (:mod:`gustenv.linear.spanwise`: forward and vertical gusts at
K spanwise stations, one lateral gust) are a :class:`GustModel`: each component a first-order
Gauss-Markov process with the turbulence's standard deviation sigma and integral length L met
at the airspeed V (the Dryden longitudinal filter ``sigma sqrt(2 L / (pi V)) / (1 + s L / V)``,
MIL-F-8785C / MIL-HDBK-1797; its PSD matches the von Kármán and Kaimal spectra at f -> 0),
``g_{k+1} = a g_k + e_k``, ``a = exp(-V dt / L)``, ``cov(e) = (1 - a^2) Sigma``, with the
stations correlated across the span as ``Sigma_ij = sigma^2 exp(-|y_i - y_j| / l)``: l = inf
for the 1D von Kármán field (one gust across the span), the zero-frequency IEC coherence
``exp(-a_c b_c r / L_u)`` (a_c = 10, b_c = 0.12; IEC 61400-1, the seed paper's eq. of the
Kaimal planes) for the Kaimal u and for every LES component (with its own L), and independent
stations (l = 0) for the Kaimal v and w, which the Kaimal planes draw without coherence.

The controller runs at the agent step ``steps * model.dt`` (the command held over ``steps``
physics steps): ``A_c = A^steps`` and ``B_c = sum_i A^i B``. Both Riccati solutions stabilise
the model by construction (A - B K and A - L C A inside the unit circle; checked).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from gustenv.linear.model import LinearModel
from gustenv.linear.realisation import check_stable
from gustenv.linear.spanwise import parse_channel

__all__ = ["LQGController", "GustModel", "DEFAULT_WEIGHTS", "MEASUREMENTS"]

#: output -> scale s_i of the regulator's cost (N m, rad/s, m/s)
DEFAULT_WEIGHTS = {"oop_right": 500.0, "oop_left": 500.0, "torsion_right": 100.0,
                   "torsion_left": 100.0, "q": 0.5, "vertical_speed": 2.0, "altitude": 10.0}

#: outputs the estimator reads, with their measurement noise (SI)
MEASUREMENTS = {"torsion_right": 1.0, "oop_right": 5.0, "ip_right": 5.0, "torsion_left": 1.0,
                "oop_left": 5.0, "ip_left": 5.0, "p": 1e-3, "q": 1e-3, "r": 1e-3,
                "pitch": 1e-3, "roll": 1e-3, "alpha": 1e-3, "airspeed": 0.01,
                "vertical_speed": 0.01, "altitude": 0.01}

_COMPONENTS = {"gust_forward": 0, "gust_left": 1, "gust_up": 2}
_IEC_COHERENCE = 10.0 * 0.12        # a_c b_c of the IEC exponential coherence at f -> 0


@dataclass(frozen=True)
class GustModel:
    """The turbulence the LQG estimator expects, per component (forward/u, lateral/v, up/w).

    Parameters
    ----------
    sigma : 3 floats
        Standard deviations [m/s].
    length : 3 floats
        Integral length scales [m].
    spanwise : 3 floats
        Spanwise correlation lengths l [m] of the stations (inf: one gust across the span,
        0: independent stations).
    airspeed : float
        Speed at which the aircraft meets the frozen turbulence [m/s].
    """

    sigma: tuple
    length: tuple
    spanwise: tuple
    airspeed: float = 10.0

    def __post_init__(self):
        for name in ("sigma", "length", "spanwise"):
            v = tuple(float(x) for x in getattr(self, name))
            object.__setattr__(self, name, v)
            if len(v) != 3 or any(math.isnan(x) or x < 0 for x in v):
                raise ValueError(f"GustModel.{name} must be 3 numbers >= 0 (u, v, w); got {v}")
        if any(s <= 0 or not math.isfinite(s) for s in self.sigma) or \
                any(L <= 0 or not math.isfinite(L) for L in self.length):
            raise ValueError(f"GustModel sigma and length must be finite and > 0; got sigma "
                             f"{self.sigma}, length {self.length}")
        if not (math.isfinite(self.airspeed) and self.airspeed > 0):
            raise ValueError(f"GustModel.airspeed must be finite and > 0; got {self.airspeed}")

    @classmethod
    def for_source(cls, source: str, case: str = "regular", height: float = 10.0,
                   airspeed: float = 10.0) -> "GustModel":
        """The model of a turbulence source of the env: ``"vonkarman"`` (MIL-HDBK-1797 scales
        and intensities at ``height``, sigma_u = TI U10, one gust across the span),
        ``"kaimal"`` (IEC 61400-1 scales and sigma ratios, u coherent across the span, v and w
        independent) or ``"les"`` (the IEC statistics, every component coherent); any other
        source (none, files, wind objects) gets the von Kármán model of ``case``."""
        from gustenv.wind import CASES
        from gustenv.wind.spectra import IEC_SIGMA_RATIOS, iec_length_scales, mil_hdbk_1797

        if case not in CASES:
            raise ValueError(f"unknown turbulence case {case!r}; valid: {sorted(CASES)}")
        su = CASES[case].sigma_u
        if source in ("kaimal", "les"):
            L = tuple(float(v) for v in iec_length_scales(height))
            sig = tuple(su * r for r in IEC_SIGMA_RATIOS)
            span = tuple(L_k / _IEC_COHERENCE for L_k in L)
            if source == "kaimal":
                span = (span[0], 0.0, 0.0)
            return cls(sig, L, span, airspeed)
        L, ratio = mil_hdbk_1797(height)
        return cls((su, su, su / ratio), L, (math.inf,) * 3, airspeed)

    def process(self, model: LinearModel, dt: float):
        """``(Phi, W)``: the gust inputs' transition (diagonal) and driving-noise covariance
        over ``dt`` [s], in ``model.gusts`` order."""
        stations = np.asarray(model.info.get("gust_stations", np.zeros(1)), dtype=float)
        comp, y = [], []
        for name in model.gusts:
            base, j = parse_channel(name)
            comp.append(_COMPONENTS[base])
            y.append(stations[j] if j is not None else 0.0)
        comp, y = np.array(comp), np.array(y)
        a = np.exp(-self.airspeed * dt / np.array(self.length))[comp]
        sig = np.array(self.sigma)[comp]
        ell = np.array(self.spanwise)[comp]
        r = np.abs(y[:, None] - y[None, :])
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = np.where(np.isinf(ell)[:, None], 1.0,
                           np.where(ell[:, None] > 0, np.exp(-r / ell[:, None]),
                                    (r == 0).astype(float)))
        cov = np.where(comp[:, None] == comp[None, :], sig[:, None] * sig[None, :] * rho, 0.0)
        return np.diag(a), (1.0 - np.outer(a, a)) * cov


class LQGController:
    """An LQG regulator usable as a ``controller(env, obs) -> action`` of HALE-v0 (either
    fidelity): it reads the physical root loads and flight state from the env (``env.sim``),
    not the observation vector.

    Parameters
    ----------
    model : LinearModel
        The linear model of the env's aircraft and trim (``env.linear`` for the linear env;
        :func:`gustenv.linear.linearise` of the same aircraft for the nonlinear one).
    authority : dict
        Control name -> authority [rad] (the env's ``authority``).
    weights : dict, optional
        Output -> cost scale, default :data:`DEFAULT_WEIGHTS`.
    effort : float
        rho, the weight of ``(u / authority)^2``.
    gust : GustModel, optional
        The turbulence the estimator expects (default: von Kármán, regular case, 10 m).
    steps : int
        Physics steps of the model per controller call (the env's ``n_sub``).
    """

    name = "lqg"

    def __init__(self, model: LinearModel, authority: dict, *, weights: dict | None = None,
                 effort: float = 1.0, gust: GustModel | None = None, steps: int = 1):
        if not (np.isfinite(effort) and effort > 0):
            raise ValueError(f"effort must be > 0; got {effort}")
        if int(steps) != steps or steps < 1:
            raise ValueError(f"steps must be an integer >= 1; got {steps}")
        self.model = model
        self.gust = GustModel.for_source("vonkarman") if gust is None else gust
        self.steps = int(steps)
        n = int(model.info.get("aero_order", model.order))
        if n < model.order and "altitude" in model.output_index:
            n += 1              # the altitude integrator, the first kinematic state
        self.controls = tuple(c for c in model.controls if c in authority)
        if not self.controls:
            raise ValueError(f"no control of the model {model.controls} has an authority in "
                             f"{sorted(authority)}")
        iu = [model.input_index[c] for c in self.controls]
        ig = [model.input_index[g] for g in model.gusts]
        A1 = model.A[:n, :n]
        A = np.linalg.matrix_power(A1, self.steps)
        hold = sum(np.linalg.matrix_power(A1, i) for i in range(self.steps))
        Bu, Bg = hold @ model.B[:n, iu], hold @ model.B[:n, ig]
        Phi, Wg = self.gust.process(model, self.steps * model.dt)
        m = len(ig)
        Aa = np.block([[A, Bg], [np.zeros((m, n)), Phi]])
        Ba = np.vstack([Bu, np.zeros((m, len(iu)))])
        w = dict(DEFAULT_WEIGHTS if weights is None else weights)
        bad = [k for k in w if k not in model.output_index]
        if bad:
            raise ValueError(f"unknown weighted output(s) {bad}; outputs: {model.outputs}")
        rows = [model.output_index[k] for k in w]
        scale = np.array([float(v) for v in w.values()])[:, None]
        Cz = np.hstack([model.C[rows, :n], model.D[rows][:, ig]]) / scale
        Q = Cz.T @ Cz
        a = np.array([float(authority[c]) for c in self.controls])
        R = effort * np.diag(1.0 / a ** 2)
        P = sla.solve_discrete_are(Aa, Ba, Q, R)
        self.K = np.linalg.solve(R + Ba.T @ P @ Ba, Ba.T @ P @ Aa)
        self.meas = tuple(k for k in MEASUREMENTS if k in model.output_index)
        mrows = [model.output_index[k] for k in self.meas]
        Cm = np.hstack([model.C[mrows, :n], model.D[mrows][:, ig]])
        V = np.diag([MEASUREMENTS[k] ** 2 for k in self.meas])
        W = np.zeros_like(Aa)
        W[n:, n:] = Wg
        W += 1e-12 * np.trace(Wg) * np.eye(n + m)
        S = sla.solve_discrete_are(Aa.T, Cm.T, W, V)
        self.L = S @ Cm.T @ np.linalg.inv(Cm @ S @ Cm.T + V)      # filter (current) gain
        self.A, self.Bu, self.Cm = Aa, Ba, Cm
        self.n_aero = n
        check_stable(A - Bu @ self.K[:, :n], 0.0, model.dt * self.steps)
        check_stable(Aa - self.L @ Cm @ Aa, 0.0, model.dt * self.steps)
        self.authority = a
        self.reset()

    def reset(self) -> None:
        self.x = np.zeros(self.A.shape[0])
        self._t = None

    def closed_loop(self) -> np.ndarray:
        """``A - B K``: the state-feedback closed loop of the balanced state (gust block
        excluded: it is the turbulence's own, stable dynamics)."""
        n = self.n_aero
        return self.A[:n, :n] - self.Bu[:n] @ self.K[:, :n]

    def command(self, y: np.ndarray, u_last: np.ndarray) -> np.ndarray:
        """Update the estimate with the measurements ``y`` (``self.meas`` order, deviations
        from trim) after a step with deflections ``u_last`` [rad]; the new deflections
        ``-K [x; g]`` [rad] about trim (``self.x`` is the estimate of ``[x; g]``)."""
        pred = self.A @ self.x + self.Bu @ u_last
        self.x = pred + self.L @ (y - self.Cm @ pred)
        return -self.K @ self.x

    def __call__(self, env, obs) -> np.ndarray:
        sim = env.sim
        if self._t is None or sim.t < self._t:        # a new episode
            self.reset()
        self._t = sim.t
        fs = sim.flight_state()
        loads = (sim.root_loads() - env._trim_loads).ravel()
        tr = env.trim
        values = {"torsion_right": loads[0], "oop_right": loads[1], "ip_right": loads[2],
                  "torsion_left": loads[3], "oop_left": loads[4], "ip_left": loads[5],
                  "p": fs["omega_A"][0], "q": fs["omega_A"][1], "r": fs["omega_A"][2],
                  "pitch": fs["pitch"] - tr.alpha, "roll": fs["roll"],
                  "alpha": fs["alpha"] - tr.alpha, "airspeed": fs["airspeed"] - env.airspeed,
                  "vertical_speed": fs["velocity_G"][2],
                  "altitude": fs["position"][2] - env.altitude}
        y = np.array([values[k] for k in self.meas])
        centre = {"elevator": tr.elevator}
        u_last = np.array([env.position[c] - centre.get(c, 0.0) for c in self.controls])
        u = self.command(y, u_last)
        a = np.zeros(env.action_space.shape, dtype=np.float64)
        for k, c in enumerate(self.controls):
            a[env.channels.index(c)] = u[k] / env.authority[c]
        return np.clip(a, -1.0, 1.0).astype(np.float32)
