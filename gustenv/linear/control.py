"""LQG load alleviation designed on the linear flight model.

The regulator minimises, on the balanced aeroelastic state x of the model (kinematic
integrators left out: they neither load the wing nor are detectable from the loads),

    J = sum_k  sum_i (y_i,k / s_i)^2 + sum_j rho (u_j,k / a_j)^2,

with the weighted outputs y_i (root OOP and torsion of both wings by default, plus light
weights on pitch rate and vertical speed so the flight path stays damped), their scales s_i,
the controls u_j (elevator, ailerons) and their authorities a_j:
``K = (R + B^T P B)^-1 B^T P A`` with P from :func:`scipy.linalg.solve_discrete_are`. A
steady-state Kalman filter (the dual Riccati equation) estimates x from the measured root
loads, body rates, pitch, roll, alpha, airspeed and vertical speed, with the gust inputs as
process noise (``gust_sigma`` per component) and ``measurement_sigma`` noise. Both Riccati
solutions stabilise the model by construction (A - B K and A - L C inside the unit circle;
checked).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from gustenv.linear.model import LinearModel
from gustenv.linear.realisation import check_stable

__all__ = ["LQGController", "DEFAULT_WEIGHTS", "MEASUREMENTS"]

#: output -> scale s_i of the regulator's cost (N m, rad/s, m/s)
DEFAULT_WEIGHTS = {"oop_right": 500.0, "oop_left": 500.0, "torsion_right": 100.0,
                   "torsion_left": 100.0, "q": 0.5, "vertical_speed": 2.0}

#: outputs the estimator reads, with their measurement noise (SI)
MEASUREMENTS = {"torsion_right": 1.0, "oop_right": 5.0, "ip_right": 5.0, "torsion_left": 1.0,
                "oop_left": 5.0, "ip_left": 5.0, "p": 1e-3, "q": 1e-3, "r": 1e-3,
                "pitch": 1e-3, "roll": 1e-3, "alpha": 1e-3, "airspeed": 0.01,
                "vertical_speed": 0.01}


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
    gust_sigma : float
        Process noise of every gust input [m/s].
    """

    name = "lqg"

    def __init__(self, model: LinearModel, authority: dict, *, weights: dict | None = None,
                 effort: float = 1.0, gust_sigma: float = 0.5):
        if not (np.isfinite(effort) and effort > 0):
            raise ValueError(f"effort must be > 0; got {effort}")
        self.model = model
        n = int(model.info.get("aero_order", model.order))
        A = model.A[:n, :n]
        self.controls = tuple(c for c in model.controls if c in authority)
        if not self.controls:
            raise ValueError(f"no control of the model {model.controls} has an authority in "
                             f"{sorted(authority)}")
        iu = [model.input_index[c] for c in self.controls]
        ig = [model.input_index[g] for g in model.gusts]
        Bu, Bg = model.B[:n, iu], model.B[:n, ig]
        w = dict(DEFAULT_WEIGHTS if weights is None else weights)
        bad = [k for k in w if k not in model.output_index]
        if bad:
            raise ValueError(f"unknown weighted output(s) {bad}; outputs: {model.outputs}")
        Cz = np.array([model.C[model.output_index[k], :n] / float(s) for k, s in w.items()])
        Q = Cz.T @ Cz
        a = np.array([float(authority[c]) for c in self.controls])
        R = effort * np.diag(1.0 / a ** 2)
        P = sla.solve_discrete_are(A, Bu, Q, R)
        self.K = np.linalg.solve(R + Bu.T @ P @ Bu, Bu.T @ P @ A)
        self.meas = tuple(k for k in MEASUREMENTS if k in model.output_index)
        Cm = model.C[[model.output_index[k] for k in self.meas], :n]
        V = np.diag([MEASUREMENTS[k] ** 2 for k in self.meas])
        W = gust_sigma ** 2 * Bg @ Bg.T + 1e-12 * np.trace(Bg @ Bg.T) * np.eye(n)
        S = sla.solve_discrete_are(A.T, Cm.T, W, V)
        self.L = S @ Cm.T @ np.linalg.inv(Cm @ S @ Cm.T + V)      # filter (current) gain
        self.A, self.Bu, self.Cm = A, Bu, Cm
        check_stable(A - Bu @ self.K, 0.0, model.dt)
        check_stable(A - self.L @ Cm @ A, 0.0, model.dt)
        self.authority = a
        self.reset()

    def reset(self) -> None:
        self.x = np.zeros(self.A.shape[0])
        self._t = None

    def closed_loop(self) -> np.ndarray:
        """``A - B K``: the state-feedback closed loop of the balanced state."""
        return self.A - self.Bu @ self.K

    def command(self, y: np.ndarray, u_last: np.ndarray) -> np.ndarray:
        """Update the estimate with the measurements ``y`` (``self.meas`` order, deviations
        from trim) after a step with deflections ``u_last`` [rad]; the new deflections
        ``-K x`` [rad] about trim."""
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
                  "vertical_speed": fs["velocity_G"][2]}
        y = np.array([values[k] for k in self.meas])
        centre = {"elevator": tr.elevator}
        u_last = np.array([env.position[c] - centre.get(c, 0.0) for c in self.controls])
        u = self.command(y, u_last)
        a = np.zeros(env.action_space.shape, dtype=np.float64)
        for k, c in enumerate(self.controls):
            a[env.channels.index(c)] = u[k] / env.authority[c]
        return np.clip(a, -1.0, 1.0).astype(np.float32)
