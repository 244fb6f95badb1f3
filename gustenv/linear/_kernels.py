"""Kernels of the linear model's time step (flat float64 arrays in, numba, cached)."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["advance"]


@njit(cache=True)
def advance(A, B, C, x, u, x_out, y_out):
    """``x_out = A x + B u`` and ``y_out = C x_out``: shapes (n, n), (n, m), (p, n), (n,),
    (m,), (n,), (p,). ``x_out`` must not be ``x``."""
    n, m = B.shape
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += A[i, j] * x[j]
        for j in range(m):
            s += B[i, j] * u[j]
        x_out[i] = s
    for i in range(C.shape[0]):
        s = 0.0
        for j in range(n):
            s += C[i, j] * x_out[j]
        y_out[i] = s


def _warm():
    """Compile (or load) the kernel on tiny arrays."""
    z = np.zeros((1, 1))
    advance(z, z, z, np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))
