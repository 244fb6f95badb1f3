"""Classical baseline controllers for ``gustenv/HALE-v0`` (no learning, no plant model).

A controller is a callable ``controller(env, obs) -> action`` on the unwrapped
:class:`~gustenv.envs.HALEEnv`; it reads physical quantities from ``env.sim`` so it does not
depend on which observation groups are enabled. Outputs saturate at the action bounds
(``numpy.clip``), as a real actuator command does; gains are per unit of the env's load scale
or per rad/s.

``"none"``
    zero action: the elevator stays exactly at trim and the ailerons at zero (the paper's open
    loop).
``"pitch_damper"``
    elevator proportional to the pitch rate q and the altitude error: a pitch damper with a weak
    altitude hold.
``"load_feedback"``
    symmetric aileron deflection proportional to the mean root out-of-plane bending deviation
    from trim (more upward bending -> trailing edges up, unloading the outer wing), plus the
    pitch damper on the elevator.
``"preview"``
    load feedback plus a feed-forward of the previewed vertical gust: symmetric ailerons
    ``-k_w w(d_lead) / (1 m/s)``, with ``w(d_lead)`` the ``preview`` observation's vertical
    wind interpolated at ``d_lead`` metres ahead (a gust ``d`` ahead reaches the aircraft
    after ``d / airspeed``, since frozen turbulence convects with the air). Needs the
    ``preview`` observation group.

Signs (checked in tests/envs/test_controllers.py): positive q is nose down (rotation about
+y_A, the left wing) and a trailing-edge-down elevator pitches the nose down, so the damper
commands ``-k_q q``; an upward gust makes the (negative, trimmed) OOP moment more negative and
a trailing-edge-down aileron adds lift, so load feedback commands ``+k_oop dOOP / s_oop``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CONTROLLERS", "make_controller", "NoControl", "PitchDamper", "LoadFeedback",
           "PreviewFeedForward"]


class NoControl:
    """Zero action (elevator exactly at trim)."""

    name = "none"

    def __call__(self, env, obs) -> np.ndarray:
        return np.zeros(env.action_space.shape, dtype=np.float32)


class PitchDamper:
    """Elevator ``a = -k_q q - k_z (z - z0) / 10 m``, saturated at +-1.

    Parameters
    ----------
    k_q : float
        Per rad/s of pitch rate.
    k_z : float
        Per 10 m of altitude error (climbing above the start commands trailing edge down).
    """

    name = "pitch_damper"

    def __init__(self, k_q: float = 2.0, k_z: float = 0.5):
        self.k_q, self.k_z = float(k_q), float(k_z)

    def elevator(self, env) -> float:
        fs = env.sim.flight_state()
        dz = (fs["position"][2] - env.altitude) / 10.0
        return float(-self.k_q * fs["omega_A"][1] + self.k_z * dz)

    def __call__(self, env, obs) -> np.ndarray:
        a = np.zeros(env.action_space.shape, dtype=np.float64)
        a[0] = self.elevator(env)
        return np.clip(a, -1.0, 1.0).astype(np.float32)


class LoadFeedback(PitchDamper):
    """Ailerons ``a = k_oop * mean_wings(dOOP) / s_oop`` plus the pitch damper.

    Parameters
    ----------
    k_oop : float
        Per unit of normalised OOP deviation (``load_scale[1]`` N m).
    """

    name = "load_feedback"

    def __init__(self, k_oop: float = 0.5, k_q: float = 2.0, k_z: float = 0.5):
        super().__init__(k_q, k_z)
        self.k_oop = float(k_oop)

    def aileron(self, env, obs) -> float:
        """The symmetric aileron command before saturation."""
        d_oop = (env.sim.root_loads()[:, 1] - env._trim_loads[:, 1]).mean() / env.load_scale[1]
        return float(self.k_oop * d_oop)

    def __call__(self, env, obs) -> np.ndarray:
        a = np.zeros(env.action_space.shape, dtype=np.float64)
        a[0] = self.elevator(env)
        a[1] = a[2] = self.aileron(env, obs)
        return np.clip(a, -1.0, 1.0).astype(np.float32)


class PreviewFeedForward(LoadFeedback):
    """Load feedback plus ailerons ``-k_w w(d_lead) / (1 m/s)`` from the preview observation.

    Parameters
    ----------
    k_w : float
        Aileron command per m/s of previewed upward gust (an upward gust is met with
        trailing edges up).
    d_lead : float
        Preview distance [m] whose vertical wind is fed forward, interpolated linearly
        between the env's ``preview_distances`` (must lie within them).
    k_oop, k_q, k_z : float
        As :class:`LoadFeedback`.
    """

    name = "preview"

    def __init__(self, k_w: float = 0.2, d_lead: float = 10.0, k_oop: float = 0.5,
                 k_q: float = 2.0, k_z: float = 0.5):
        super().__init__(k_oop, k_q, k_z)
        self.k_w, self.d_lead = float(k_w), float(d_lead)

    def previewed_w(self, env, obs) -> float:
        """Vertical wind [m/s] (G, minus the reference wind) ``d_lead`` ahead, from ``obs``."""
        if "preview" not in env.observation_groups:
            raise ValueError(f"the preview controller needs the 'preview' observation group; "
                             f"the env has {env.observation_groups}")
        dist = np.asarray(env.preview_distances, dtype=float)
        if not dist.min() <= self.d_lead <= dist.max():
            raise ValueError(f"preview d_lead = {self.d_lead} m must lie within the env's "
                             f"preview_distances [{dist.min()}, {dist.max()}] m")
        idx = [env.observation_index[f"preview_w_{d:g}m"] for d in env.preview_distances]
        w = np.asarray(obs, dtype=np.float64)[idx] * np.array(
            [env.observation_entries[i].scale for i in idx])
        order = np.argsort(dist)
        return float(np.interp(self.d_lead, dist[order], w[order]))

    def aileron(self, env, obs) -> float:
        return super().aileron(env, obs) - self.k_w * self.previewed_w(env, obs)


CONTROLLERS = {"none": NoControl, "pitch_damper": PitchDamper, "load_feedback": LoadFeedback,
               "preview": PreviewFeedForward}


def make_controller(controller, **gains):
    """A controller from its name (see :data:`CONTROLLERS`) or a callable passed through."""
    if callable(controller) and not isinstance(controller, str):
        return controller
    try:
        cls = CONTROLLERS[controller]
    except (KeyError, TypeError):
        raise ValueError(f"unknown controller {controller!r}; valid: {sorted(CONTROLLERS)} or "
                         f"a callable (env, obs) -> action") from None
    return cls(**gains)
