"""Numba kernels for sampling gridded wind fields.

Flat arrays in, no Python objects. The NumPy-level API (bounds messages, snapshot selection)
lives in :mod:`gustenv.wind.field`; ``tests/wind`` compares these kernels with a plain NumPy
reference.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["sample_grid"]

_EPS = 1e-9  # tolerance in grid units for points exactly on a non-periodic boundary


@njit(cache=True)
def _locate(q, n, periodic):
    """Lower index, upper index and fraction of grid coordinate ``q``; i0 < 0 if outside."""
    if n == 1:
        return 0, 0, 0.0
    if periodic:
        q = q - np.floor(q / n) * n
        i0 = int(np.floor(q))
        if i0 >= n:  # q rounded up to n
            i0 = n - 1
        frac = q - i0
        i1 = i0 + 1
        if i1 == n:
            i1 = 0
        return i0, i1, frac
    if q < -_EPS or q > n - 1 + _EPS:
        return -1, -1, 0.0
    if q < 0.0:
        q = 0.0
    if q > n - 1:
        q = n - 1.0
    i0 = int(np.floor(q))
    if i0 > n - 2:
        i0 = n - 2
    return i0, i0 + 1, q - i0


@njit(cache=True)
def _sample_line(points, x0, dx, nx, periodic, u0, v0, w0, u1, v1, w1, w0t, weight1, two,
                 out):
    """:func:`sample_grid` for a field that varies along x only (ny = nz = 1, linear): the
    same arithmetic without the y, z loops (von Kármán and Kaimal lines)."""
    for i in range(points.shape[0]):
        a0, a1, fx = _locate((points[i, 0] - x0) / dx, nx, periodic)
        if a0 < 0:
            return 3 * i
        g0 = 1.0 - fx
        a = g0 * (u0[0, 0, a0] * w0t) + fx * (u0[0, 0, a1] * w0t)
        b = g0 * (v0[0, 0, a0] * w0t) + fx * (v0[0, 0, a1] * w0t)
        c = g0 * (w0[0, 0, a0] * w0t) + fx * (w0[0, 0, a1] * w0t)
        if two:
            a += g0 * (u1[0, 0, a0] * weight1) + fx * (u1[0, 0, a1] * weight1)
            b += g0 * (v1[0, 0, a0] * weight1) + fx * (v1[0, 0, a1] * weight1)
            c += g0 * (w1[0, 0, a0] * weight1) + fx * (w1[0, 0, a1] * weight1)
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
    return -1


@njit(cache=True)
def sample_grid(points, shift, origin, spacing, shape, periodic, u0, v0, w0, u1, v1, w1,
                weight1, nearest, out):
    """Interpolate a gridded field at points, blending two snapshots linearly in time.

    Parameters
    ----------
    points : float64 (n, 3)
        Sample points in frame G [m].
    shift : float64 (3,)
        Subtracted from every point first (frozen convection: ``frozen_velocity * t``) [m].
    origin, spacing : float64 (3,)
        First coordinate and spacing of the x, y, z axes [m] (spacing 1 on length-1 axes).
    shape : int64 (3,)
        nx, ny, nz.
    periodic : bool (3,)
        Whether each axis wraps with period ``n * spacing``.
    u0, v0, w0, u1, v1, w1 : float32 (nz, ny, nx)
        The two snapshots around the requested time.
    weight1 : float
        Weight of the second snapshot (0 uses the first only).
    nearest : bool
        Nearest-neighbour instead of trilinear interpolation in space.
    out : float64 (n, 3)
        Result [m/s].

    Returns
    -------
    int
        ``-1`` on success, otherwise ``3 * i + axis`` for the first point ``i`` outside a
        non-periodic axis (``axis`` 0, 1, 2 = x, y, z); ``out`` is then incomplete.
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
    w0t = 1.0 - weight1
    two = weight1 != 0.0
    if ny == 1 and nz == 1 and not nearest:
        return _sample_line(points, shift[0] + origin[0], spacing[0], nx, periodic[0], u0, v0,
                            w0, u1, v1, w1, w0t, weight1, two, out)
    for i in range(points.shape[0]):
        qx = (points[i, 0] - shift[0] - origin[0]) / spacing[0]
        qy = (points[i, 1] - shift[1] - origin[1]) / spacing[1]
        qz = (points[i, 2] - shift[2] - origin[2]) / spacing[2]
        x0, x1, fx = _locate(qx, nx, periodic[0])
        if x0 < 0:
            return 3 * i
        y0, y1, fy = _locate(qy, ny, periodic[1])
        if y0 < 0:
            return 3 * i + 1
        z0, z1, fz = _locate(qz, nz, periodic[2])
        if z0 < 0:
            return 3 * i + 2
        if nearest:
            if fx >= 0.5:
                x0 = x1
            if fy >= 0.5:
                y0 = y1
            if fz >= 0.5:
                z0 = z1
            a = u0[z0, y0, x0] * w0t
            b = v0[z0, y0, x0] * w0t
            c = w0[z0, y0, x0] * w0t
            if two:
                a += u1[z0, y0, x0] * weight1
                b += v1[z0, y0, x0] * weight1
                c += w1[z0, y0, x0] * weight1
            out[i, 0] = a
            out[i, 1] = b
            out[i, 2] = c
            continue
        su = 0.0
        sv = 0.0
        sw = 0.0
        for cz in range(2):
            kz = z1 if cz else z0
            wz = fz if cz else 1.0 - fz
            if wz == 0.0:
                continue
            for cy in range(2):
                ky = y1 if cy else y0
                wy = wz * (fy if cy else 1.0 - fy)
                if wy == 0.0:
                    continue
                for cx in range(2):
                    kx = x1 if cx else x0
                    wgt = wy * (fx if cx else 1.0 - fx)
                    if wgt == 0.0:
                        continue
                    a = u0[kz, ky, kx] * w0t
                    b = v0[kz, ky, kx] * w0t
                    c = w0[kz, ky, kx] * w0t
                    if two:
                        a += u1[kz, ky, kx] * weight1
                        b += v1[kz, ky, kx] * weight1
                        c += w1[kz, ky, kx] * weight1
                    su += wgt * a
                    sv += wgt * b
                    sw += wgt * c
        out[i, 0] = su
        out[i, 1] = sv
        out[i, 2] = sw
    return -1
