"""Input and output channels of the linear flight model, read from the nonlinear simulation.

Every channel is a deviation from the trimmed level flight, in SI units:

Inputs (``INPUTS``)
    ``elevator``, ``aileron_left``, ``aileron_right`` [rad]: control deflections about trim
    (aircraft convention, trailing edge down positive); ``gust_forward``, ``gust_left``,
    ``gust_up`` [m/s]: the gust velocity at the model's *gust lead point* (one time step of
    flight ahead of the foremost lattice vertex, on the flight path), in the trim flight
    frame: horizontal along the nose (a tail wind is positive), horizontal to the left, and up.

Outputs (``OUTPUTS``)
    root loads (torsion, OOP, IP) of the right then left wing [N m] (DESIGN.md, left
    mirrored); vertical speed [m/s]; pitch, roll [rad]; heading rate [rad/s] (of the nose's
    horizontal projection); airspeed [m/s]; alpha, sideslip [rad]; body rates p, q, r in A
    [rad/s]; right and left wing-tip height above the reference point in A [m]; ground speed
    along and across the trimmed track (left positive) [m/s].

Kinematic outputs (``KINEMATIC``): altitude, heading, along-track and cross-track position
(relative to the trimmed trajectory) are the time integrals of vertical speed, heading rate
and the two ground speeds; the linear model integrates them exactly (trapezoidal rule, as the
Newmark scheme integrates positions) instead of identifying pure integrators.
"""

from __future__ import annotations

import numpy as np

from gustenv.structure.rotations import rotmat

__all__ = ["INPUTS", "CONTROL_INPUTS", "GUST_INPUTS", "OUTPUTS", "LOAD_OUTPUTS", "KINEMATIC",
           "LATERAL_OUTPUTS", "output_vector", "trim_reference", "flight_axes"]

CONTROL_INPUTS = ("elevator", "aileron_left", "aileron_right")
GUST_INPUTS = ("gust_forward", "gust_left", "gust_up")
INPUTS = CONTROL_INPUTS + GUST_INPUTS

LOAD_OUTPUTS = ("torsion_right", "oop_right", "ip_right", "torsion_left", "oop_left", "ip_left")
OUTPUTS = LOAD_OUTPUTS + (
    "vertical_speed", "pitch", "roll", "heading_rate", "airspeed", "alpha", "sideslip",
    "p", "q", "r", "tip_z_right", "tip_z_left", "forward_speed", "lateral_speed")

#: Outputs that change sign in the mirror-image flight (x_A z_A plane).
LATERAL_OUTPUTS = ("roll", "heading_rate", "sideslip", "p", "r", "lateral_speed", "heading",
                   "cross_track")

#: (integrated output, its rate among OUTPUTS)
KINEMATIC = (("altitude", "vertical_speed"), ("heading", "heading_rate"),
             ("along_track", "forward_speed"), ("cross_track", "lateral_speed"))


def flight_axes(heading: float) -> np.ndarray:
    """Rows: the trim flight frame's forward, left and up unit vectors in G, (3, 3)."""
    ch, sh = np.cos(heading), np.sin(heading)
    return np.array([[ch, sh, 0.0], [-sh, ch, 0.0], [0.0, 0.0, 1.0]])


def output_vector(sim, reference: dict) -> np.ndarray:
    """The outputs of ``sim`` now, as deviations from ``reference`` (the trim values returned
    by :func:`trim_reference`), in the order of ``OUTPUTS``."""
    fs = sim.flight_state()
    loads = sim.root_loads().ravel() - reference["loads"]
    axes = reference["axes"]
    dvel = axes[:2] @ (fs["velocity_G"] - reference["ground_velocity"])
    om = fs["omega_A"]
    flight = [fs["velocity_G"][2], fs["pitch"] - reference["pitch"], fs["roll"],
              heading_rate(fs["quaternion"], om), fs["airspeed"] - reference["airspeed"],
              fs["alpha"] - reference["alpha"], fs["sideslip"], om[0], om[1], om[2],
              fs["tip_z"][0] - reference["tip_z"][0], fs["tip_z"][1] - reference["tip_z"][1],
              dvel[0], dvel[1]]
    return np.concatenate([loads, np.asarray(flight, dtype=float)])


def heading_rate(quat, omega_A) -> float:
    """Rate of the heading (direction of the nose's horizontal projection, counter-clockwise
    from +x_G) [rad/s] of frame A with quaternion ``quat`` turning at ``omega_A`` (in A)."""
    c = rotmat(np.asarray(quat, dtype=float))
    nose = c[:, 0]
    nose_dot = np.cross(c @ np.asarray(omega_A, dtype=float), nose)
    return float((nose[0] * nose_dot[1] - nose[1] * nose_dot[0]) /
                 (nose[0] ** 2 + nose[1] ** 2))


def trim_reference(sim) -> dict:
    """The trimmed values of ``sim`` at t = 0 that :func:`output_vector` subtracts."""
    fs = sim.flight_state()
    tr = sim.trim_result
    return {"loads": tr.root_loads().ravel(), "axes": flight_axes(sim.heading0),
            "position0": fs["position"].copy(), "ground_velocity": fs["velocity_G"].copy(),
            "pitch": float(tr.alpha), "heading": sim.heading0, "airspeed": float(tr.airspeed),
            "alpha": float(tr.alpha), "tip_z": _trim_tip(sim)}


def _trim_tip(sim) -> np.ndarray:
    st = sim.trim_result.state
    tips = [s.nodes[-1] for s in sim.model.surfaces[:2]]
    ref = sim.model.reference_node
    return np.array([st.pos[i, 2] - st.pos[ref, 2] for i in tips])
