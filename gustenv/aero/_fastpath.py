"""Numba kernels of the solver's per-solve glue: the rigid fit of the AIC and velocity-matrix
reuse, the force points of a lattice, packings and displacement checks.

Flat float64 arrays in, one call per solve or lattice (the arithmetic NumPy would spread over
a dozen small temporaries and LAPACK wrappers). The NumPy versions they replace are kept in
``tests/aero/test_subiteration.py``, which checks them equal to round-off.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["kabsch_rotation", "rigid_reference", "rigid_fit", "force_points", "dist2",
           "max_displacement", "moved_points", "rotated_sum", "known_rhs", "force_velocity"]

_OPTS = dict(cache=True, fastmath=False, error_model="numpy")


@njit(**_OPTS)
def kabsch_rotation(h):
    """Proper rotation R (3, 3) minimising Σ |R x_i − y_i|² from the cross-covariance
    ``h = Σ x_i y_iᵀ`` (3, 3) of centred point sets (Kabsch 1976): with ``h = U S Vᵀ``,
    ``R = V diag(1, 1, det(V Uᵀ)) Uᵀ``."""
    u, _, vt = np.linalg.svd(h)
    v = np.ascontiguousarray(vt.T)
    if np.linalg.det(v @ u.T) < 0.0:
        for i in range(3):
            v[i, 2] = -v[i, 2]
    return v @ u.T


@njit(inline="always", **_OPTS)
def _centroid(verts):
    """Mean (3,) of the points ``verts`` (n, 3)."""
    c = np.zeros(3)
    for i in range(verts.shape[0]):
        for x in range(3):
            c[x] += verts[i, x]
    return c / verts.shape[0]


@njit(inline="always", **_OPTS)
def dist2(verts, a, b):
    """Squared distance [m²] between vertices a and b of coordinate-major ``verts`` (3, n)."""
    d2 = 0.0
    for c in range(3):
        e = verts[c, b] - verts[c, a]
        d2 += e * e
    return d2


@njit(**_OPTS)
def rigid_reference(verts, probe):
    """(y, r, extent, d) of vertices ``verts`` (n, 3) [m] for :func:`rigid_fit`: centred
    vertices y, their distances r from the centroid, the largest |coordinate| of y, and the
    distances d between the ``probe`` vertices."""
    n = verts.shape[0]
    c = _centroid(verts)
    y = np.empty((n, 3))
    r = np.empty(n)
    extent = 0.0
    for i in range(n):
        r2 = 0.0
        for x in range(3):
            e = verts[i, x] - c[x]
            y[i, x] = e
            r2 += e * e
            extent = max(extent, abs(e))
        r[i] = np.sqrt(r2)
    k = probe.shape[0]
    d = np.empty((k, k))
    for a in range(k):
        for b in range(k):
            d[a, b] = np.sqrt(dist2(verts.T, probe[a], probe[b]))
    return y, r, extent, d


@njit(**_OPTS)
def rigid_fit(verts, probe, probe_d, ref, ref_r, tol):
    """(err, R): the best rigid motion of the centred reference vertices ``ref`` (n, 3) onto
    ``verts`` (n, 3) [m] — rotation R (Kabsch) — and its largest coordinate error [m]; err
    = inf without a fit when a necessary condition fails first: a distance between the
    ``probe`` vertices (their reference distances ``probe_d``) or from the centroid (``ref_r``)
    changed by more than ``tol``."""
    n = verts.shape[0]
    k = probe.shape[0]
    rot = np.eye(3)
    for a in range(k):
        for b in range(k):
            if abs(np.sqrt(dist2(verts.T, probe[a], probe[b])) - probe_d[a, b]) > tol:
                return np.inf, rot
    c = _centroid(verts)
    h = np.zeros((3, 3))
    for i in range(n):
        r2 = 0.0
        for x in range(3):
            e = verts[i, x] - c[x]
            r2 += e * e
        if abs(np.sqrt(r2) - ref_r[i]) > tol:
            return np.inf, rot
        for p in range(3):
            for q in range(3):
                h[p, q] += ref[i, p] * (verts[i, q] - c[q])
    rot = kabsch_rotation(h)
    err = 0.0
    for i in range(n):
        for p in range(3):
            e = (rot[p, 0] * ref[i, 0] + rot[p, 1] * ref[i, 1] + rot[p, 2] * ref[i, 2]
                 - (verts[i, p] - c[p]))
            err = max(err, abs(e))
    return err, rot


@njit(**_OPTS)
def force_points(seg_a, seg_b, seg_vel, force_seg, mid, vel):
    """Midpoints ``mid`` (nf, 3) [m] and body velocities ``vel`` (nf, 3) [m/s] (out) of the
    force-carrying segments ``force_seg`` (nf,) of the bound segments (ns, 3)."""
    for i in range(force_seg.shape[0]):
        s = force_seg[i]
        for c in range(3):
            mid[i, c] = 0.5 * (seg_a[s, c] + seg_b[s, c])
            vel[i, c] = seg_vel[s, c]


@njit(**_OPTS)
def max_displacement(a, b):
    """Largest |a − b| over all coordinates of two (n, 3) point sets [m]."""
    d = 0.0
    for i in range(a.shape[0]):
        for c in range(3):
            d = max(d, abs(a[i, c] - b[i, c]))
    return d


@njit(**_OPTS)
def moved_points(a, b, tol):
    """Indices of the points of ``a`` (n, 3) that moved by more than ``tol`` [m] (in any
    coordinate) from ``b``."""
    out = np.empty(a.shape[0], dtype=np.int64)
    k = 0
    for i in range(a.shape[0]):
        d = 0.0
        for c in range(3):
            d = max(d, abs(a[i, c] - b[i, c]))
        if d > tol:
            out[k] = i
            k += 1
    return out[:k]



@njit(**_OPTS)
def rotated_sum(v0, rot, w, m, out):
    """``out[i] = rot · v0[i] + m · (w[i], w[nf + i], w[2 nf + i])`` for i < nf: a velocity
    (nf, 3) moved to a rotated frame plus a coordinate-major (3 nf,) increment mapped by
    ``m`` (3, 3)."""
    nf = v0.shape[0]
    for i in range(nf):
        a = np.float64(w[i])
        b = np.float64(w[nf + i])
        c = np.float64(w[2 * nf + i])
        for p in range(3):
            out[i, p] = (rot[p, 0] * v0[i, 0] + rot[p, 1] * v0[i, 1] + rot[p, 2] * v0[i, 2]
                         + m[p, 0] * a + m[p, 1] * b + m[p, 2] * c)


@njit(**_OPTS)
def known_rhs(vb, v_far, v_near, colloc_vel, normals, rhs):
    """``rhs[c] = −(vb − v_body + v_far + v_near)·n`` at the collocation points c < nc (the
    first nc solve targets) [m/s]."""
    for c in range(rhs.shape[0]):
        s = 0.0
        for x in range(3):
            s += (vb[c, x] - colloc_vel[c, x] + v_far[c, x] + v_near[c, x]) * normals[c, x]
        rhs[c] = -s


@njit(**_OPTS)
def force_velocity(vb, v_far, v_near, v_bound, force_vel, force_seg, nc, v_all):
    """``v_all`` (ns, 3) [m/s]: at the segment ``force_seg[f]`` of force point f (solve target
    nc + f), ``vb − v_body + v_far + v_near + v_bound``; zero at the other segments."""
    v_all[:] = 0.0
    for f in range(force_seg.shape[0]):
        t = nc + f
        for x in range(3):
            v_all[force_seg[f], x] = (vb[t, x] - force_vel[f, x] + v_far[t, x] + v_near[t, x]
                                      + v_bound[f, x])
