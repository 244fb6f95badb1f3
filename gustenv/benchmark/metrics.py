"""Benchmark metrics: per-episode load, actuator and flight-path statistics, and their means
with 95 % intervals over the test episodes.

An episode history (:class:`EpisodeHistory`) is sampled once at reset and once per agent
step. Loads are the root moments of both wings minus trim [N m] (torsion M_x, out-of-plane
OOP M_y, in-plane IP M_z; DESIGN.md); RMS and peaks pool both wings' samples:
``oop_rms = sqrt(mean over samples and wings of dOOP^2)``, ``oop_peak = max |dOOP|``.
Actuator use is the deflection about the trim/centre position [deg] and its rate [deg/s]
(finite differences of the agent-step samples). The interval is Student's t:
``mean +- t(0.975, n - 1) s / sqrt(n)`` (none for a single episode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["EpisodeHistory", "episode_metrics", "summarise", "change_pct", "METRICS",
           "LOWER_IS_BETTER"]

METRICS = ("oop_rms", "oop_peak", "torsion_rms", "torsion_peak", "ip_rms",
           "elevator_rms_deg", "aileron_rms_deg", "elevator_rate_rms_deg_s",
           "aileron_rate_rms_deg_s", "max_altitude_deviation", "max_heading_deviation_deg",
           "t_end", "terminated")
"""Per-episode metric names (loads [N m], altitude [m], angles [deg], rates [deg/s], t [s])."""

LOWER_IS_BETTER = ("oop_rms", "oop_peak", "torsion_rms", "torsion_peak", "ip_rms")


@dataclass
class EpisodeHistory:
    """Time histories of one episode, sampled at reset and after every agent step.

    Attributes
    ----------
    t : (n,) float
        Time [s].
    loads : (n, 2, 3) float
        Root loads minus trim [N m]: wing (right, left) x (torsion, OOP, IP).
    altitude_error : (n,) float
        Reference-point height minus the initial altitude [m].
    heading_error : (n,) float
        Heading minus the initial heading, wrapped [rad].
    actuators : (n, k) float
        Actuator positions about trim / centre [rad] for the env's channels.
    channels : tuple of str
        Names of the k actuator channels.
    termination_reason, truncation_reason : str
        How the episode ended ("" if it did not).
    """

    t: np.ndarray
    loads: np.ndarray
    altitude_error: np.ndarray
    heading_error: np.ndarray
    actuators: np.ndarray
    channels: tuple
    termination_reason: str = ""
    truncation_reason: str = ""

    def __post_init__(self):
        n = np.shape(self.t)[0]
        if n < 2:
            raise ValueError(f"an episode history needs >= 2 samples; got {n}")
        for name, shape in (("loads", (n, 2, 3)), ("altitude_error", (n,)),
                            ("heading_error", (n,)), ("actuators", (n, len(self.channels)))):
            if np.shape(getattr(self, name)) != shape:
                raise ValueError(f"EpisodeHistory.{name} must have shape {shape}; got "
                                 f"{np.shape(getattr(self, name))}")

    def arrays(self) -> dict:
        """The histories as a dict of arrays (for ``numpy.savez``)."""
        return {"t": self.t, "loads": self.loads, "altitude_error": self.altitude_error,
                "heading_error": self.heading_error, "actuators": self.actuators}


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def episode_metrics(h: EpisodeHistory) -> dict:
    """The :data:`METRICS` of one episode (``terminated`` is 1.0 or 0.0)."""
    dt = np.diff(h.t)
    if np.any(dt < 0) or not np.any(dt > 0):
        raise ValueError("EpisodeHistory.t must not decrease and must advance")
    ch = list(h.channels)
    deg = np.rad2deg(h.actuators)
    moved = dt > 0        # a step that fails in its first physics step does not advance t
    rate = np.diff(deg, axis=0)[moved] / dt[moved, None]
    ail = [ch.index(c) for c in ("aileron_left", "aileron_right") if c in ch]
    elev = [ch.index("elevator")] if "elevator" in ch else []
    out = {"oop_rms": _rms(h.loads[:, :, 1]), "oop_peak": float(np.abs(h.loads[:, :, 1]).max()),
           "torsion_rms": _rms(h.loads[:, :, 0]),
           "torsion_peak": float(np.abs(h.loads[:, :, 0]).max()),
           "ip_rms": _rms(h.loads[:, :, 2]),
           "elevator_rms_deg": _rms(deg[:, elev]) if elev else 0.0,
           "aileron_rms_deg": _rms(deg[:, ail]) if ail else 0.0,
           "elevator_rate_rms_deg_s": _rms(rate[:, elev]) if elev else 0.0,
           "aileron_rate_rms_deg_s": _rms(rate[:, ail]) if ail else 0.0,
           "max_altitude_deviation": float(np.abs(h.altitude_error).max()),
           "max_heading_deviation_deg": float(np.rad2deg(np.abs(h.heading_error).max())),
           "t_end": float(h.t[-1]),
           "terminated": 1.0 if h.termination_reason else 0.0}
    return out


def summarise(rows: list[dict], keys=METRICS) -> dict:
    """``{key: (mean, half-width of the 95 % t interval or None)}`` over episodes ``rows``."""
    from scipy.stats import t as student_t

    if not rows:
        raise ValueError("summarise needs at least one episode")
    n = len(rows)
    out = {}
    for k in keys:
        v = np.array([r[k] for r in rows], dtype=float)
        half = None
        if n > 1:
            half = float(student_t.ppf(0.975, n - 1) * v.std(ddof=1) / math.sqrt(n))
        out[k] = (float(v.mean()), half)
    return out


def change_pct(value: float, reference: float) -> float:
    """``100 (value - reference) / reference``; ValueError for a zero reference."""
    if reference == 0 or not math.isfinite(reference):
        raise ValueError(f"the open-loop reference must be finite and non-zero; got {reference}")
    return 100.0 * (value - reference) / reference
