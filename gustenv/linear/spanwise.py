"""Spanwise gust stations of the linear model: how a gust that varies along the span enters it.

The forward and vertical gust inputs of a model with ``K`` stations (``K`` odd, >= 3) are the
coefficients of the piecewise-linear "hat" basis ``phi_j(y)`` on ``K`` lateral stations
``y_j`` evenly spaced from the right wing tip to the left one (lateral offsets from the
reference point in the trim flight frame, left positive; ``phi_0`` and ``phi_(K-1)`` are
constant beyond the tips). The basis sums to one, so a gust uniform across the span drives
every station equally, and for ``K = 3`` it spans ``{1, y}`` on each wing: the mean and first
moment of each wing's gust, which set its lift and root bending moment quasi-steadily.

A field drives the model through its velocities on the *gust line*: the trimmed wings'
leading-edge lattice vertices, moved to the gust lead point along the flight path (lateral
and vertical offsets kept). Their weighted least-squares projection on the basis (weights
the spanwise widths the vertices stand for) gives the station inputs, ``u_s = P w``
(:func:`projection`); the lateral gust input is the weighted mean of the same samples.
Identification pulses have the shape ``phi_j(y)`` across the span
(:class:`gustenv.linear.identification.ImpulseGust`), so the model's inputs and the
projection refer to the same functions. ``K = 1`` is the centreline model: one lead point.
"""

from __future__ import annotations

import numpy as np

__all__ = ["station_offsets", "hat_basis", "projection", "station_name", "parse_channel",
           "expand_inputs", "line_weights", "SPANWISE_CHANNELS"]

#: Gust channels resolved along the span (the lateral gust stays one uniform input).
SPANWISE_CHANNELS = ("gust_forward", "gust_up")


def _check_count(count: int) -> int:
    if int(count) != count or count < 1 or (count > 1 and count % 2 == 0):
        raise ValueError(f"gust_stations must be 1 or an odd integer >= 3; got {count}")
    return int(count)


def station_offsets(semispan: float, count: int) -> np.ndarray:
    """Lateral offsets [m] of ``count`` stations from ``-semispan`` (right tip) to
    ``+semispan`` (left tip), ascending; ``[0.0]`` for one station."""
    count = _check_count(count)
    if not (np.isfinite(semispan) and semispan > 0):
        raise ValueError(f"semispan must be > 0 m; got {semispan}")
    return np.linspace(-semispan, semispan, count) if count > 1 else np.zeros(1)


def hat_basis(offsets, y) -> np.ndarray:
    """``phi_j(y)`` (len(y), K): piecewise-linear hats on the ascending ``offsets``, the end
    ones constant beyond the ends (a partition of unity for every y)."""
    s = np.asarray(offsets, dtype=float)
    y = np.atleast_1d(np.asarray(y, dtype=float))
    if s.size == 1:
        return np.ones((y.size, 1))
    yc = np.clip(y, s[0], s[-1])
    return np.stack([np.interp(yc, s, np.eye(s.size)[j]) for j in range(s.size)], axis=1)


def line_weights(y) -> np.ndarray:
    """Spanwise widths [m] the sorted lateral positions ``y`` stand for (trapezoidal)."""
    y = np.asarray(y, dtype=float)
    if y.size == 1:
        return np.ones(1)
    gaps = np.diff(y)
    if np.any(gaps <= 0):
        raise ValueError("gust line points must have strictly ascending lateral offsets")
    w = np.zeros(y.size)
    w[:-1] += 0.5 * gaps
    w[1:] += 0.5 * gaps
    return w


def projection(offsets, y, weights) -> np.ndarray:
    """(K, M) weighted least-squares projection of samples at lateral positions ``y`` (M,)
    with ``weights`` (M,) on the hat basis of ``offsets`` (K,): station values ``P @ w``.
    Rows sum to one (constants are reproduced)."""
    phi = hat_basis(offsets, y)
    W = np.asarray(weights, dtype=float)
    G = phi.T @ (W[:, None] * phi)
    return np.linalg.solve(G, phi.T * W[None, :])


def station_name(channel: str, j: int) -> str:
    """Input name of station ``j`` of a spanwise channel, e.g. ``gust_up_s0``."""
    return f"{channel}_s{j}"


def parse_channel(name: str):
    """``(base channel, station index or None)`` of an input name."""
    base, sep, tail = name.rpartition("_s")
    if sep and base in SPANWISE_CHANNELS and tail.isdigit():
        return base, int(tail)
    return name, None


def expand_inputs(inputs, count: int) -> tuple:
    """The model's input names for the channels ``inputs`` with ``count`` spanwise stations:
    each of :data:`SPANWISE_CHANNELS` becomes ``count`` station inputs (for ``count > 1``)."""
    count = _check_count(count)
    out = []
    for name in inputs:
        if name in SPANWISE_CHANNELS and count > 1:
            out.extend(station_name(name, j) for j in range(count))
        else:
            out.append(name)
    return tuple(out)
