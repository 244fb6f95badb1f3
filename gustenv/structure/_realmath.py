"""Allocation-free real small-vector algebra for :mod:`gustenv.structure._tangent` (numba).

3-vectors are 3-tuples, quaternions 4-tuples ``(w, x, y, z)``, 3x3 matrices row-major 9-tuples
(as :mod:`gustenv.structure._fastmath`, whose complex-step functions these mirror in float64
with the same small-angle branches), and (3, n) arrays hold n directions of a 3-vector (the
forward-mode columns of the tangent). ``T(phi) = I - alpha skew(phi) + beta skew(phi)^2`` is
the right tangent operator of the CRV (:func:`gustenv.structure.rotations.tangent_crv`).

After editing this module, touch ``_tangent.py`` (numba's cache does not see changes of called
functions in other modules).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gustenv.structure import _fastmath as fm

_SMALL = 1e-4   # series below this |angle|^2 (as _fastmath: the residual's branches)
_DSMALL = 1e-2  # series of the derivatives of the T coefficients below this |angle|^2


# --- real small-vector algebra (tuples on the stack; 3x3 matrices as row-major 9-tuples) ---

@njit(cache=True)
def qexp(v):
    """Unit quaternion of the CRV ``v`` (real version of :func:`_fastmath.qexp`)."""
    t2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    if t2 < _SMALL:
        t4 = t2 * t2
        c = 1.0 - t2 / 8.0 + t4 / 384.0 - t4 * t2 / 46080.0 + t4 * t4 / 10321920.0
        s = 0.5 - t2 / 48.0 + t4 / 3840.0 - t4 * t2 / 645120.0 + t4 * t4 / 185794560.0
    else:
        t = np.sqrt(t2)
        c = np.cos(0.5 * t)
        s = np.sin(0.5 * t) / t
    return (c, s * v[0], s * v[1], s * v[2])


@njit(cache=True)
def qlog(q):
    """CRV (angle in [0, pi]) of a unit quaternion (real version of :func:`_fastmath.qlog`)."""
    w, v0, v1, v2 = q[0], q[1], q[2], q[3]
    if w < 0.0:
        w, v0, v1, v2 = -w, -v0, -v1, -v2
    s2 = v0 * v0 + v1 * v1 + v2 * v2
    if w > 1e-3:
        r2 = s2 / (w * w)
        if r2 < _SMALL:
            r4 = r2 * r2
            f = (2.0 / w) * (1.0 - r2 / 3.0 + r4 / 5.0 - r4 * r2 / 7.0 + r4 * r4 / 9.0)
        else:
            s = np.sqrt(s2)
            f = 2.0 * np.arctan(s / w) / s
    else:
        s = np.sqrt(s2)
        f = 2.0 * (0.5 * np.pi - np.arctan(w / s)) / s
    return (f * v0, f * v1, f * v2)


@njit(cache=True)
def tcoef(phi):
    """``(alpha, beta)`` of ``T(phi) = I - alpha skew(phi) + beta skew(phi)^2``."""
    t2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]
    if t2 < _SMALL:
        t4 = t2 * t2
        al = 0.5 - t2 / 24.0 + t4 / 720.0 - t4 * t2 / 40320.0 + t4 * t4 / 3628800.0
        be = 1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t4 * t2 / 362880.0 + t4 * t4 / 39916800.0
    else:
        t = np.sqrt(t2)
        al = (1.0 - np.cos(t)) / t2
        be = (t - np.sin(t)) / (t2 * t)
    return al, be


@njit(cache=True)
def tcoef_deriv(phi):
    """Derivatives ``(d alpha / d t2, d beta / d t2)`` of :func:`tcoef`, ``t2 = |phi|^2``."""
    t2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]
    if t2 < _DSMALL:
        t4 = t2 * t2
        da = -1.0 / 24.0 + t2 / 360.0 - t4 / 13440.0 + t4 * t2 / 907200.0 \
            - 5.0 * t4 * t4 / 479001600.0
        db = -1.0 / 120.0 + t2 / 2520.0 - t4 / 120960.0 + t4 * t2 / 9979200.0 \
            - 5.0 * t4 * t4 / 6227020800.0
    else:
        t = np.sqrt(t2)
        s, c = np.sin(t), np.cos(t)
        da = (t * s - 2.0 * (1.0 - c)) / (2.0 * t2 * t2)
        db = ((1.0 - c) * t - 3.0 * (t - s)) / (2.0 * t2 * t2 * t)
    return da, db


@njit(cache=True)
def tapply(phi, a, al, be):
    """``T(phi) a`` (as :func:`_fastmath.tangent_apply`, coefficients given)."""
    pa = fm.vcross(phi, a)
    ppa = fm.vcross(phi, pa)
    return (a[0] - al * pa[0] + be * ppa[0], a[1] - al * pa[1] + be * ppa[1],
            a[2] - al * pa[2] + be * ppa[2])


@njit(cache=True)
def skew(v):
    return (0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0)


@njit(cache=True)
def mmul(a, b):
    """3x3 product of row-major 9-tuples."""
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
            a[3] * b[0] + a[4] * b[3] + a[5] * b[6], a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
            a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


@njit(cache=True)
def mtrans(a):
    return (a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8])


@njit(cache=True)
def madd(a, b, s):
    """``a + s b`` for 9-tuples."""
    return (a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2], a[3] + s * b[3],
            a[4] + s * b[4], a[5] + s * b[5], a[6] + s * b[6], a[7] + s * b[7],
            a[8] + s * b[8])


@njit(cache=True)
def outer(u, v):
    return (u[0] * v[0], u[0] * v[1], u[0] * v[2], u[1] * v[0], u[1] * v[1], u[1] * v[2],
            u[2] * v[0], u[2] * v[1], u[2] * v[2])


@njit(cache=True)
def tmat(phi, al, be):
    """``T(phi)`` as a 9-tuple."""
    s = skew(phi)
    return madd(madd((1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), s, -al), mmul(s, s), be)


@njit(cache=True)
def minv(a):
    """Inverse of a 3x3 matrix (adjugate; for the well-conditioned T(phi), |phi| < pi)."""
    c0 = a[4] * a[8] - a[5] * a[7]
    c1 = a[5] * a[6] - a[3] * a[8]
    c2 = a[3] * a[7] - a[4] * a[6]
    idet = 1.0 / (a[0] * c0 + a[1] * c1 + a[2] * c2)
    return (c0 * idet, (a[2] * a[7] - a[1] * a[8]) * idet, (a[1] * a[5] - a[2] * a[4]) * idet,
            c1 * idet, (a[0] * a[8] - a[2] * a[6]) * idet, (a[2] * a[3] - a[0] * a[5]) * idet,
            c2 * idet, (a[1] * a[6] - a[0] * a[7]) * idet, (a[0] * a[4] - a[1] * a[3]) * idet)


@njit(cache=True)
def dtapply(phi, a, al, be, dal, dbe):
    """Matrix ``M`` (9-tuple) of the derivative of ``T(phi) a`` w.r.t. ``phi`` (``a`` fixed):
    ``M = -2 alpha' (phi x a) phi^T + alpha skew(a) + 2 beta' (phi x (phi x a)) phi^T
    - beta (skew(phi x a) + skew(phi) skew(a))`` (``' = d/d|phi|^2``)."""
    pa = fm.vcross(phi, a)
    ppa = fm.vcross(phi, pa)
    res = skew(a)
    res = (al * res[0], al * res[1], al * res[2], al * res[3], al * res[4], al * res[5],
           al * res[6], al * res[7], al * res[8])
    res = madd(res, outer(pa, phi), -2.0 * dal)
    res = madd(res, outer(ppa, phi), 2.0 * dbe)
    res = madd(res, skew(pa), -be)
    res = madd(res, mmul(skew(phi), skew(a)), -be)
    return res


# --- (3, n) column blocks: n directions of a 3-vector at once ---

@njit(cache=True)
def cset(m, d, out):
    """``out = m @ d`` (m a 9-tuple, d and out (3, n))."""
    for k in range(d.shape[1]):
        d0, d1, d2 = d[0, k], d[1, k], d[2, k]
        out[0, k] = m[0] * d0 + m[1] * d1 + m[2] * d2
        out[1, k] = m[3] * d0 + m[4] * d1 + m[5] * d2
        out[2, k] = m[6] * d0 + m[7] * d1 + m[8] * d2


@njit(cache=True)
def cacc(m, d, out, s):
    """``out += s m @ d``."""
    for k in range(d.shape[1]):
        d0, d1, d2 = d[0, k], d[1, k], d[2, k]
        out[0, k] += s * (m[0] * d0 + m[1] * d1 + m[2] * d2)
        out[1, k] += s * (m[3] * d0 + m[4] * d1 + m[5] * d2)
        out[2, k] += s * (m[6] * d0 + m[7] * d1 + m[8] * d2)


@njit(cache=True)
def xacc(v, d, out, s):
    """``out += s v x d`` (columnwise cross product)."""
    for k in range(d.shape[1]):
        d0, d1, d2 = d[0, k], d[1, k], d[2, k]
        out[0, k] += s * (v[1] * d2 - v[2] * d1)
        out[1, k] += s * (v[2] * d0 - v[0] * d2)
        out[2, k] += s * (v[0] * d1 - v[1] * d0)
