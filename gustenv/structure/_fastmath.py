"""Allocation-free small-vector algebra for the element kernels (numba, tuples on the stack).

3-vectors are 3-tuples, quaternions 4-tuples ``(w, x, y, z)``, 3x3 matrices row-major 9-tuples.
complex128 (the complex step) or float64 (the real residual of :mod:`_tangent`,
:func:`gustenv.structure.rotations.rotmat_rows`); small-angle branches use Taylor series;
the transcendental helpers below are complex-step only.
Same conventions as :mod:`gustenv.structure.rotations` (which the tests compare against).

Note for developers: numba's on-disk cache (``cache=True``) of a kernel is not invalidated when
a function it calls from *another* module changes; after editing this module or
``rotations``, touch ``_kernels.py`` (or clear ``__pycache__``) before trusting results.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_SMALL = 1e-4


# Complex-step versions of the transcendental functions: for z = a + i b with |b| tiny (the
# complex-step perturbation, ~1e-30), f(z) = f(a) + i b f'(a) to machine precision; much cheaper
# than the general complex functions. Only valid for such arguments -- which is all the kernels
# ever pass (real states perturbed by i * 1e-30).
@njit(cache=True)
def _csqrt(z):
    a = np.sqrt(z.real)
    return complex(a, 0.5 * z.imag / a)


@njit(cache=True)
def _ccos(z):
    return complex(np.cos(z.real), -z.imag * np.sin(z.real))


@njit(cache=True)
def _csin(z):
    return complex(np.sin(z.real), z.imag * np.cos(z.real))


@njit(cache=True)
def _catan(z):
    a = z.real
    return complex(np.arctan(a), z.imag / (1.0 + a * a))


@njit(cache=True)
def vadd(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def vsub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def vscale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@njit(cache=True)
def vdot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def vcross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def qmul(p, q):
    return (p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
            p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
            p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1],
            p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0])


@njit(cache=True)
def qconj(q):
    return (q[0], -q[1], -q[2], -q[3])


@njit(cache=True)
def qexp(v):
    t2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    if abs(t2) < _SMALL:
        t4 = t2 * t2
        c = 1.0 - t2 / 8.0 + t4 / 384.0 - t4 * t2 / 46080.0 + t4 * t4 / 10321920.0
        s = 0.5 - t2 / 48.0 + t4 / 3840.0 - t4 * t2 / 645120.0 + t4 * t4 / 185794560.0
    else:
        t = _csqrt(t2)
        c = _ccos(0.5 * t)
        s = _csin(0.5 * t) / t
    return (c, s * v[0], s * v[1], s * v[2])


@njit(cache=True)
def qlog(q):
    w, v0, v1, v2 = q[0], q[1], q[2], q[3]
    if w.real < 0.0:
        w, v0, v1, v2 = -w, -v0, -v1, -v2
    s2 = v0 * v0 + v1 * v1 + v2 * v2
    if w.real > 1e-3:
        r2 = s2 / (w * w)
        if abs(r2) < _SMALL:
            r4 = r2 * r2
            f = (2.0 / w) * (1.0 - r2 / 3.0 + r4 / 5.0 - r4 * r2 / 7.0 + r4 * r4 / 9.0)
        else:
            s = _csqrt(s2)
            f = 2.0 * _catan(s / w) / s
    else:
        s = _csqrt(s2)
        f = 2.0 * (0.5 * np.pi - _catan(w / s)) / s
    return (f * v0, f * v1, f * v2)


@njit(cache=True)
def qmat(q):
    w, x, y, z = q[0], q[1], q[2], q[3]
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


@njit(cache=True)
def mv(m, v):
    return (m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
            m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2])


@njit(cache=True)
def mtv(m, v):
    return (m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
            m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
            m[2] * v[0] + m[5] * v[1] + m[8] * v[2])


@njit(cache=True)
def tangent_apply(phi, a):
    """``T(phi) a`` with the right tangent operator of the CRV (see rotations.tangent_crv)."""
    t2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]
    if abs(t2) < _SMALL:
        t4 = t2 * t2
        al = 0.5 - t2 / 24.0 + t4 / 720.0 - t4 * t2 / 40320.0 + t4 * t4 / 3628800.0
        be = 1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t4 * t2 / 362880.0 + t4 * t4 / 39916800.0
    else:
        t = _csqrt(t2)
        al = (1.0 - _ccos(t)) / t2
        be = (t - _csin(t)) / (t2 * t)
    pa = vcross(phi, a)
    ppa = vcross(phi, pa)
    return (a[0] - al * pa[0] + be * ppa[0], a[1] - al * pa[1] + be * ppa[1],
            a[2] - al * pa[2] + be * ppa[2])

