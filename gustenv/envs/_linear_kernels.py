"""Numba kernels of the linear env's agent step: actuators, gust lookup, state update,
limits, observation and reward terms in one call (flat arrays in; :mod:`gustenv.envs.linear_env`
packs them).

Packed parameters (``par``, float64), indices ``P_*``; outputs ``y`` of the model are read
through the index array ``iy`` (``Y_*``). Codes returned in ``codes`` (int64 (6,)):
``[termination, truncation, physics steps done, preview outside the field, gust outside the
field, clipped observation entries]`` with the termination and truncation codes the positions in :data:`TERMINATIONS` and
:data:`TRUNCATIONS` plus one (0: none).

Wind kinds: ``WIND_UNIFORM`` (a constant velocity ``wconst``), ``WIND_GRID`` (a steady or
frozen :class:`~gustenv.wind.GridField`, sampled here with
:func:`gustenv.wind._kernels.sample_grid`), ``WIND_GIVEN`` (any other field: the caller
samples the gust for one physics step and the preview, see :func:`substeps`, :func:`finish`).

The gust is sampled on the model's gust line (M points: the lead point, or the wings' leading
edges moved to it; :mod:`gustenv.linear.spanwise`) and projected on the gust inputs with the
model's ``gust_projection`` rows ``proj`` (n_g, M) and flight-frame directions ``gust_axes``
(n_g, 3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gustenv.wind._kernels import sample_grid

__all__ = ["agent_step", "substeps", "finish", "record_ends", "preview_points",
           "reference_position", "TERMINATIONS", "TRUNCATIONS",
           "WIND_UNIFORM", "WIND_GRID", "WIND_GIVEN", "P_NAMES", "Y_NAMES"]

TERMINATIONS = ("ground_strike", "structural_limit", "attitude_limit", "airspeed_limit",
                "angular_rate_limit", "altitude_limit", "observation_bounds")
TRUNCATIONS = ("duration", "wind_record_end", "left_wind_field")
WIND_UNIFORM, WIND_GRID, WIND_GIVEN = 0, 1, 2

#: Scalars in ``par``: time step [s], last time of the wind record [s], initial altitude
#: [m], lowest structural point below the reference point [m], attitude limits [rad],
#: airspeed limits [m/s], body-rate limit [rad/s], altitude-error limit [m], trim angle of
#: attack [rad], trim airspeed [m/s], actuator lag gain [-], initial heading [rad].
P_NAMES = ("dt", "time_limit", "altitude", "low", "max_pitch", "max_roll", "airspeed_min",
           "airspeed_max", "max_rate", "max_altitude_error", "alpha", "airspeed", "gain",
           "heading0")
(P_DT, P_TLIM, P_ALT, P_LOW, P_MAXPITCH, P_MAXROLL, P_VMIN, P_VMAX, P_MAXRATE, P_MAXALT,
 P_ALPHA, P_V, P_GAIN, P_HEADING0) = range(len(P_NAMES))

#: Outputs of the model read by the kernels (their rows in ``iy``).
Y_NAMES = ("along_track", "cross_track", "altitude", "vertical_speed", "pitch", "roll",
           "heading", "airspeed", "alpha", "p", "q", "r", "tip_z_right", "tip_z_left")
(Y_ALONG, Y_CROSS, Y_ALT, Y_VZ, Y_PITCH, Y_ROLL, Y_HEADING, Y_V, Y_ALPHA, Y_P, Y_Q, Y_R,
 Y_TIPR, Y_TIPL) = range(len(Y_NAMES))

_TWO_PI = 2.0 * np.pi


@njit(cache=True, inline="always")
def _wrap(a):
    return (a + np.pi) % _TWO_PI - np.pi


@njit(cache=True)
def reference_position(y, iy, pos0, ground, axes, t, out):
    """The reference point in G [m]: the trimmed track plus the model's deviations."""
    along, cross = y[iy[Y_ALONG]], y[iy[Y_CROSS]]
    for c in range(3):
        out[c] = pos0[c] + ground[c] * t + along * axes[0, c] + cross * axes[1, c]
    out[2] += y[iy[Y_ALT]]


@njit(cache=True, inline="always")
def _wind(kind, pts, t, wconst, frozen, origin, spacing, shape, periodic, wu, wv, ww, out):
    """Wind at ``pts`` (k, 3) into ``out``; returns sample_grid's status (-1: inside)."""
    if kind == WIND_UNIFORM:
        for i in range(pts.shape[0]):
            for c in range(3):
                out[i, c] = wconst[c]
        return -1
    shift = frozen * t
    return sample_grid(pts, shift, origin, spacing, shape, periodic, wu, wv, ww, wu, wv, ww,
                       0.0, False, out)


@njit(cache=True)
def record_ends(par, t):
    """Whether the next physics step from ``t`` would pass the wind record's last time."""
    return t + par[P_DT] > par[P_TLIM] + 1e-9 * max(1.0, par[P_TLIM])


@njit(cache=True)
def preview_points(y, iy, pos0, ground, axes, par, t, distances, out):
    """The preview points (k, 3) [m]: ``distances`` ahead of the reference point along the
    nose's horizontal direction, at the reference point's height."""
    p = np.empty(3)
    reference_position(y, iy, pos0, ground, axes, t, p)
    h = par[P_HEADING0] + y[iy[Y_HEADING]]
    ch, sh = math.cos(h), math.sin(h)
    for k in range(distances.size):
        out[k, 0] = p[0] + distances[k] * ch
        out[k, 1] = p[1] + distances[k] * sh
        out[k, 2] = p[2]


@njit(cache=True, inline="always")
def _limits(y, iy, load_rows, limits, par, t, w0z):
    """Termination code (0: none) of the current outputs."""
    alt = par[P_ALT] + w0z * t + y[iy[Y_ALT]]
    if alt + par[P_LOW] <= 0.0:
        return 1
    for k in range(load_rows.size):
        if abs(y[load_rows[k]]) > limits[k]:
            return 2
    if abs(par[P_ALPHA] + y[iy[Y_PITCH]]) > par[P_MAXPITCH] or \
            abs(y[iy[Y_ROLL]]) > par[P_MAXROLL]:
        return 3
    v = par[P_V] + y[iy[Y_V]]
    if not (par[P_VMIN] <= v <= par[P_VMAX]):
        return 4
    if max(abs(y[iy[Y_P]]), abs(y[iy[Y_Q]]), abs(y[iy[Y_R]])) > par[P_MAXRATE]:
        return 5
    if abs(alt - par[P_ALT]) > par[P_MAXALT]:
        return 6
    return 0


@njit(cache=True)
def substeps(n_sub, A, Ak, B, C, x, xn, y, u, u_rows, g_rows, act, action, authorities,
             centres, rates, par, clock, pos0, ground, axes, line, gust_axes, proj, w0, kind,
             gust_given, wconst, frozen, origin, spacing, shape, periodic, wu, wv, ww,
             load_rows, load_scale, limits, iy, sq, codes, line_points):
    """Up to ``n_sub`` physics steps (stopping at a termination or truncation).

    Per step: the actuators move toward the command ``centres + action * authorities``
    (first-order lag ``par[P_GAIN]``, rate limit ``rates`` per step), the gust inputs
    ``u[g_rows[k]] = sum_i proj[k, i] gust_axes[k] . (wind(p_i) - w0)`` on the gust line
    points ``p_i`` (``line`` (M, 3) offsets from the reference point in G [m]; for
    ``WIND_GIVEN`` the caller's ``gust_given`` (M, 3) wind less ``w0``, one step only),
    ``x <- A x + B u``, ``y = C x`` with the first ``n - nk`` states in the banded modal
    form ``A`` (3, n - nk) of :func:`gustenv.linear.modal_form` and the last ``nk`` (the
    kinematic integrators) with the dense rows ``Ak`` (nk, n), ``clock[0] += dt``,
    ``sq += mean over the wings of (load / load_scale)^2``. Updates ``codes[0:3]``,
    ``codes[4]``; ``line_points`` (M, 3) holds the next step's gust line [m].
    """
    dt = par[P_DT]
    p = np.empty(3)
    npt = line.shape[0]
    g = np.empty((npt, 3))
    nl = load_rows.size // 2
    for _ in range(n_sub):
        t = clock[0]
        if record_ends(par, t):
            codes[1] = 2
            break
        for k in range(act.size):
            move = (centres[k] + action[k] * authorities[k] - act[k]) * par[P_GAIN]
            act[k] += min(max(move, -rates[k]), rates[k])
        if kind == WIND_GIVEN:
            g[:] = gust_given
        else:
            _line(y, iy, pos0, ground, axes, t, line, p, line_points)
            if _wind(kind, line_points, t, wconst, frozen, origin, spacing, shape, periodic,
                     wu, wv, ww, g) >= 0:
                codes[1] = 3
                codes[4] = 1
                break
        for k in range(u_rows.size):
            u[u_rows[k]] = act[k] - centres[k]
        for k in range(g_rows.size):
            v = 0.0
            for i in range(npt):
                v += proj[k, i] * (gust_axes[k, 0] * (g[i, 0] - w0[0]) +
                                   gust_axes[k, 1] * (g[i, 1] - w0[1]) +
                                   gust_axes[k, 2] * (g[i, 2] - w0[2]))
            u[g_rows[k]] = v
        n = x.size
        na = A.shape[1]
        for i in range(na):
            v = A[0, i] * x[i]
            if i + 1 < na:
                v += A[1, i] * x[i + 1]
            if i > 0:
                v += A[2, i] * x[i - 1]
            for k in range(u.size):
                v += B[i, k] * u[k]
            xn[i] = v
        for r in range(n - na):
            v = 0.0
            for j in range(n):
                v += Ak[r, j] * x[j]
            for k in range(u.size):
                v += B[na + r, k] * u[k]
            xn[na + r] = v
        x[:] = xn
        y[:] = C @ x
        clock[0] = t + dt
        for k in range(nl):
            a = y[load_rows[k]] / load_scale[k]
            b = y[load_rows[k + nl]] / load_scale[k + nl]
            sq[k] += 0.5 * (a * a + b * b)
        codes[2] += 1
        codes[0] = _limits(y, iy, load_rows, limits, par, clock[0], w0[2])
        if codes[0]:
            break
    _line(y, iy, pos0, ground, axes, clock[0], line, p, line_points)


@njit(cache=True, inline="always")
def _line(y, iy, pos0, ground, axes, t, line, p, out):
    """The gust line's points (M, 3) in G [m] at ``t``: ``line`` offsets from the reference
    point (``p``, filled here)."""
    reference_position(y, iy, pos0, ground, axes, t, p)
    for i in range(line.shape[0]):
        for c in range(3):
            out[i, c] = p[c] + line[i, c]


@njit(cache=True)
def finish(y, iy, load_rows, load_scale, act, centres, par, clock, w0, pos0, ground, axes,
           kind, preview_given, preview_status, wconst, frozen, origin, spacing, shape, periodic, wu, wv, ww,
           distances, mean_wind, sel, scales, bounds, weights, action, sq, steps_left, codes,
           phys, points, obs, clipped, terms, trim_loads, root_loads):
    """End of an agent step: truncation at the episode's end, the physical observation
    ``phys`` (loads, flight, actuators, tips, preview: the full layout, ``sel`` picks the
    env's groups), ``obs = clip(phys[sel] / scales)`` (float32) with the ``clipped`` mask,
    and the reward terms ``terms`` (oop, torsion, altitude, attitude, effort, alive, sum);
    ``root_loads = trim_loads + load outputs`` (2, 3) [N m]; ``codes[5]`` counts the clipped
    entries.
    For ``WIND_GIVEN`` the caller gives the wind ``preview_given`` (k, 3) at the preview
    points (:func:`preview_points`) and ``preview_status`` (-1 inside the field, else 0).
    ``codes[3]`` = 1 if a preview point left the field (its entries are then 0)."""
    t = clock[0]
    if codes[0] == 0 and codes[1] == 0:
        if steps_left <= 0:
            codes[1] = 1
        elif record_ends(par, t):
            codes[1] = 2
    nl = load_rows.size
    na = act.size
    for k in range(nl):
        phys[k] = y[load_rows[k]]
        root_loads[k // 3, k % 3] = trim_loads[k // 3, k % 3] + phys[k]
    o = nl
    alt_err = w0[2] * t + y[iy[Y_ALT]]
    phys[o] = alt_err
    phys[o + 1] = w0[2] + y[iy[Y_VZ]]
    phys[o + 2] = par[P_ALPHA] + y[iy[Y_PITCH]]
    phys[o + 3] = y[iy[Y_ROLL]]
    phys[o + 4] = _wrap(y[iy[Y_HEADING]])
    phys[o + 5] = y[iy[Y_V]]
    phys[o + 6] = par[P_ALPHA] + y[iy[Y_ALPHA]]
    phys[o + 7] = y[iy[Y_P]]
    phys[o + 8] = y[iy[Y_Q]]
    phys[o + 9] = y[iy[Y_R]]
    o += 10
    for k in range(na):
        phys[o + k] = act[k] - centres[k]
    o += na
    phys[o] = y[iy[Y_TIPR]]
    phys[o + 1] = y[iy[Y_TIPL]]
    o += 2
    npv = distances.size
    if npv:
        preview_points(y, iy, pos0, ground, axes, par, t, distances, points)
        wind = np.empty((npv, 3))
        if kind == WIND_GIVEN:
            wind[:] = preview_given
            status = preview_status
        else:
            status = _wind(kind, points, t, wconst, frozen, origin, spacing, shape,
                           periodic, wu, wv, ww, wind)
        if status >= 0:
            codes[3] = 1
            if codes[1] == 0:
                codes[1] = 3
        for k in range(npv):
            for c in range(3):
                phys[o + 3 * k + c] = 0.0 if status >= 0 else wind[k, c] - mean_wind[c]
    for k in range(sel.size):
        v = phys[sel[k]] / scales[k]
        clipped[k] = abs(v) > bounds[k]
        if clipped[k]:
            codes[5] += 1
            v = min(max(v, -bounds[k]), bounds[k])
        obs[k] = v
    if codes[5] and codes[0] == 0:
        codes[0] = 7
    # reward terms (HALEEnv._reward_terms on the linear outputs)
    n = codes[2]
    s0, s1 = sq[0], sq[1]
    if n:
        s0, s1 = s0 / n, s1 / n
    else:
        h = load_rows.size // 2
        a0, b0 = y[load_rows[0]] / load_scale[0], y[load_rows[h]] / load_scale[h]
        a1, b1 = y[load_rows[1]] / load_scale[1], y[load_rows[h + 1]] / load_scale[h + 1]
        s0, s1 = 0.5 * (a0 * a0 + b0 * b0), 0.5 * (a1 * a1 + b1 * b1)
    dz = (pos0[2] + ground[2] * t + y[iy[Y_ALT]] - par[P_ALT]) / 10.0
    roll = y[iy[Y_ROLL]] / 0.5
    head = _wrap(y[iy[Y_HEADING]]) / 0.5
    eff = 0.0
    for k in range(action.size):
        eff += action[k] * action[k]
    eff /= max(action.size, 1)
    terms[0] = -weights[0] * s1
    terms[1] = -weights[1] * s0
    terms[2] = -weights[2] * dz * dz
    terms[3] = -weights[3] * (roll * roll + head * head)
    terms[4] = -weights[4] * eff
    terms[5] = 0.0 if codes[0] else weights[5]
    terms[6] = terms[0] + terms[1] + terms[2] + terms[3] + terms[4] + terms[5]


@njit(cache=True)
def agent_step(n_sub, A, Ak, B, C, x, xn, y, u, u_rows, g_rows, act, action, authorities,
               centres, rates, par, clock, pos0, ground, axes, line, gust_axes, proj, w0,
               kind, wconst, frozen, origin, spacing, shape, periodic, wu, wv, ww, load_rows,
               load_scale, limits, iy, distances, mean_wind, sel, scales, bounds, weights,
               steps_left, codes, phys, points, obs, clipped, terms, line_points, trim_loads,
               root_loads):
    """:func:`substeps` then :func:`finish` for the winds sampled here (``WIND_UNIFORM``,
    ``WIND_GRID``), ``codes`` zeroed first; ``codes`` and ``clock`` as there."""
    codes[:] = 0
    sq = np.zeros(load_rows.size // 2)
    substeps(n_sub, A, Ak, B, C, x, xn, y, u, u_rows, g_rows, act, action, authorities, centres,
             rates, par, clock, pos0, ground, axes, line, gust_axes, proj, w0, kind,
             line_points, wconst, frozen, origin, spacing, shape, periodic, wu, wv, ww,
             load_rows, load_scale, limits, iy, sq, codes, line_points)
    finish(y, iy, load_rows, load_scale, act, centres, par, clock, w0, pos0, ground, axes,
           kind, points, -1, wconst, frozen, origin, spacing, shape, periodic, wu, wv, ww,
           distances, mean_wind, sel, scales, bounds, weights, action, sq, steps_left, codes,
           phys, points, obs, clipped, terms, trim_loads, root_loads)
