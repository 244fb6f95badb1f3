"""Rotation algebra of the beam: unit quaternions and the Cartesian rotation vector (CRV).

Conventions (DESIGN.md)
-----------------------
* Quaternions are scalar-first, ``q = [w, x, y, z]``, unit norm, and act *actively*:
  ``rotmat(q) @ v`` rotates the vector ``v``; ``quat_mul(p, q)`` is the rotation ``q``
  followed by ``p`` (``rotmat(p q) = rotmat(p) rotmat(q)``).
* A CRV ``psi`` (rad) is the axis times the angle; ``quat_from_crv(psi)`` is the exponential map.
* ``tangent_crv(psi)`` is the right (material) tangent operator ``T``:
  ``R(psi)^T dR(psi) = skew(T(psi) dpsi)``.

Every function here is a numba ``@njit(cache=True)`` kernel written so that it works for both
float64 and complex128 input (small-angle branches use Taylor series, never ``abs`` of a
perturbed quantity), which is what lets the element kernels be differentiated by complex step.
They can be called from Python on 1-D arrays too.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gustenv.structure._fastmath import qmat

__all__ = [
    "skew", "cross", "matvec", "matTvec", "matmul", "quat_mul", "quat_conj", "quat_from_crv",
    "crv_from_quat", "rotmat", "rotmat_rows", "spatial_rows",
    "tangent_crv", "quat_from_rotmat", "rotmat_from_crv", "crv_from_rotmat",
]

_SMALL = 1e-4  # |theta|^2 below which series are used (series error < 1e-20 there)


@njit(cache=True)
def skew(v):
    """Skew-symmetric matrix of a 3-vector: ``skew(a) @ b == cross(a, b)``."""
    s = np.zeros((3, 3), dtype=v.dtype)
    s[0, 1] = -v[2]
    s[0, 2] = v[1]
    s[1, 0] = v[2]
    s[1, 2] = -v[0]
    s[2, 0] = -v[1]
    s[2, 1] = v[0]
    return s


@njit(cache=True)
def cross(a, b):
    """Cross product of two 3-vectors of the same dtype."""
    c = np.empty(3, dtype=a.dtype)
    c[0] = a[1] * b[2] - a[2] * b[1]
    c[1] = a[2] * b[0] - a[0] * b[2]
    c[2] = a[0] * b[1] - a[1] * b[0]
    return c


@njit(cache=True)
def matvec(a, x):
    """``a @ x`` for a 3x3 matrix and a 3-vector of the same dtype (no BLAS call)."""
    y = np.empty(3, dtype=x.dtype)
    for i in range(3):
        y[i] = a[i, 0] * x[0] + a[i, 1] * x[1] + a[i, 2] * x[2]
    return y


@njit(cache=True)
def matTvec(a, x):
    """``a.T @ x`` for a 3x3 matrix and a 3-vector of the same dtype."""
    y = np.empty(3, dtype=x.dtype)
    for i in range(3):
        y[i] = a[0, i] * x[0] + a[1, i] * x[1] + a[2, i] * x[2]
    return y


@njit(cache=True)
def matmul(a, b):
    """``a @ b`` for 3x3 matrices of the same dtype."""
    c = np.empty((3, 3), dtype=a.dtype)
    for i in range(3):
        for j in range(3):
            c[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
    return c


@njit(cache=True)
def quat_mul(p, q):
    """Hamilton product ``p q`` (rotation ``q`` first, then ``p``); same dtype."""
    r = np.empty(4, dtype=p.dtype)
    r[0] = p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3]
    r[1] = p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2]
    r[2] = p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1]
    r[3] = p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0]
    return r


@njit(cache=True)
def quat_conj(q):
    """Conjugate (inverse of a unit quaternion)."""
    r = q.copy()
    r[1] = -q[1]
    r[2] = -q[2]
    r[3] = -q[3]
    return r


@njit(cache=True)
def quat_from_crv(psi):
    """Exponential map: unit quaternion of the CRV ``psi`` [rad], any angle."""
    t2 = psi[0] * psi[0] + psi[1] * psi[1] + psi[2] * psi[2]
    q = np.empty(4, dtype=psi.dtype)
    if abs(t2) < _SMALL:
        c = 1.0 - t2 / 8.0 + t2 * t2 / 384.0 - t2 ** 3 / 46080.0 + t2 ** 4 / 10321920.0
        s = 0.5 - t2 / 48.0 + t2 * t2 / 3840.0 - t2 ** 3 / 645120.0 + t2 ** 4 / 185794560.0
    else:
        t = np.sqrt(t2)
        c = np.cos(0.5 * t)
        s = np.sin(0.5 * t) / t
    q[0] = c
    q[1] = s * psi[0]
    q[2] = s * psi[1]
    q[3] = s * psi[2]
    return q


@njit(cache=True)
def crv_from_quat(q):
    """Logarithmic map: CRV [rad] of a unit quaternion, angle in [0, pi]."""
    w = q[0]
    v0, v1, v2 = q[1], q[2], q[3]
    if w.real < 0.0:
        w, v0, v1, v2 = -w, -v0, -v1, -v2
    s2 = v0 * v0 + v1 * v1 + v2 * v2
    r2 = s2 / (w * w) if w.real > 1e-3 else s2 * 0.0 + 1e30
    psi = np.empty(3, dtype=q.dtype)
    if abs(r2) < _SMALL:
        f = (2.0 / w) * (1.0 - r2 / 3.0 + r2 * r2 / 5.0 - r2 ** 3 / 7.0 + r2 ** 4 / 9.0)
    else:
        s = np.sqrt(s2)
        if w.real > 1e-3:
            f = 2.0 * np.arctan(s / w) / s
        else:
            f = 2.0 * (np.pi / 2 - np.arctan(w / s)) / s
    psi[0] = f * v0
    psi[1] = f * v1
    psi[2] = f * v2
    return psi


@njit(cache=True)
def rotmat(q):
    """Rotation matrix of a unit quaternion (active)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    r = np.empty((3, 3), dtype=q.dtype)
    r[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    r[0, 1] = 2.0 * (x * y - w * z)
    r[0, 2] = 2.0 * (x * z + w * y)
    r[1, 0] = 2.0 * (x * y + w * z)
    r[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    r[1, 2] = 2.0 * (y * z - w * x)
    r[2, 0] = 2.0 * (x * z - w * y)
    r[2, 1] = 2.0 * (y * z + w * x)
    r[2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return r


@njit(cache=True)
def rotmat_rows(quats):
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4), one call for all (float64;
    the arithmetic of :func:`rotmat`, on the stack)."""
    n = quats.shape[0]
    out = np.empty((n, 3, 3))
    for i in range(n):
        r = qmat((quats[i, 0], quats[i, 1], quats[i, 2], quats[i, 3]))
        for a in range(3):
            for b in range(3):
                out[i, a, b] = r[3 * a + b]
    return out


@njit(cache=True)
def spatial_rows(quats, v):
    """``rotmat(quats[i]) @ v[i]`` for (n, 4) quaternions and (n, 3) vectors (float64)."""
    n = quats.shape[0]
    out = np.empty((n, 3))
    for i in range(n):
        r = qmat((quats[i, 0], quats[i, 1], quats[i, 2], quats[i, 3]))
        for a in range(3):
            out[i, a] = r[3 * a] * v[i, 0] + r[3 * a + 1] * v[i, 1] + r[3 * a + 2] * v[i, 2]
    return out


@njit(cache=True)
def tangent_crv(psi):
    """Right tangent operator ``T(psi)`` with ``R^T dR = skew(T dpsi)``.

    ``T = I - (1 - cos t)/t^2 skew(psi) + (t - sin t)/t^3 skew(psi)^2``, ``t = |psi|``.
    """
    t2 = psi[0] * psi[0] + psi[1] * psi[1] + psi[2] * psi[2]
    if abs(t2) < _SMALL:
        a = 0.5 - t2 / 24.0 + t2 * t2 / 720.0 - t2 ** 3 / 40320.0 + t2 ** 4 / 3628800.0
        b = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 - t2 ** 3 / 362880.0 + t2 ** 4 / 39916800.0
    else:
        t = np.sqrt(t2)
        a = (1.0 - np.cos(t)) / t2
        b = (t - np.sin(t)) / (t2 * t)
    s = skew(psi)
    tm = -a * s + b * matmul(s, s)
    for i in range(3):
        tm[i, i] += 1.0
    return tm


def quat_from_rotmat(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w >= 0) of a proper rotation matrix (NumPy, float64, Shepperd)."""
    r = np.asarray(r, dtype=float)
    tr = np.trace(r)
    cands = np.array([tr, r[0, 0], r[1, 1], r[2, 2]])
    k = int(np.argmax(cands))
    if k == 0:
        w = 0.5 * np.sqrt(1.0 + tr)
        q = np.array([w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w),
                      (r[1, 0] - r[0, 1]) / (4 * w)])
    else:
        i = k - 1
        j, m = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[m, m])
        q = np.empty(4)
        q[0] = (r[m, j] - r[j, m]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + m] = (r[m, i] + r[i, m]) / s
    if q[0] < 0:
        q = -q
    return q / np.linalg.norm(q)


def rotmat_from_crv(psi: np.ndarray) -> np.ndarray:
    """Rotation matrix of a CRV [rad] (NumPy convenience)."""
    return rotmat(quat_from_crv(np.asarray(psi, dtype=float)))


def crv_from_rotmat(r: np.ndarray) -> np.ndarray:
    """CRV [rad], angle in [0, pi], of a rotation matrix (NumPy convenience)."""
    return crv_from_quat(quat_from_rotmat(r))
