"""Numba kernels of the ``les`` package (flat float64 arrays in, no Python objects).

The slow, obviously-correct references the tests compare against are dense NumPy solves.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["thomas_inplace", "banded_matvec", "smagorinsky_kernel"]


@njit(cache=True)
def thomas_inplace(lower, inv_pivot, upper_factored, r):
    """Solve a pre-factored tridiagonal system for many right-hand sides, in place.

    Parameters
    ----------
    lower : ndarray, shape (n,)
        Sub-diagonal ``l[k]`` (coefficient of ``x[k-1]`` in row ``k``; ``l[0]`` unused).
    inv_pivot : ndarray, shape (n,)
        ``1 / m[k]`` with the Thomas pivots ``m[0] = d[0]``, ``m[k] = d[k] - l[k] c'[k-1]``.
    upper_factored : ndarray, shape (n,)
        ``c'[k] = u[k] / m[k]`` (``c'[n-1]`` unused).
    r : ndarray, shape (n, m)
        Right-hand sides, one per column; overwritten with the solution.
    """
    n, m = r.shape
    ip0 = inv_pivot[0]
    for j in range(m):
        r[0, j] *= ip0
    for k in range(1, n):
        lk = lower[k]
        ik = inv_pivot[k]
        for j in range(m):
            r[k, j] = (r[k, j] - lk * r[k - 1, j]) * ik
    for k in range(n - 2, -1, -1):
        ck = upper_factored[k]
        for j in range(m):
            r[k, j] -= ck * r[k + 1, j]


@njit(cache=True)
def banded_matvec(cols, coefs, f, out):
    """``out[k, :] = sum_s coefs[k, s] * f[cols[k, s], :]`` (a banded matrix times a block).

    Parameters
    ----------
    cols : ndarray of int64, shape (n_out, w)
        Column index of each stored entry of row ``k``.
    coefs : ndarray, shape (n_out, w)
        The entries (zero-padded).
    f : ndarray, shape (n_in, m)
        Input block.
    out : ndarray, shape (n_out, m)
        Output block, overwritten.
    """
    n_out, w = cols.shape
    m = f.shape[1]
    for k in range(n_out):
        for j in range(m):
            out[k, j] = 0.0
        for s in range(w):
            c = coefs[k, s]
            if c != 0.0:
                col = cols[k, s]
                for j in range(m):
                    out[k, j] += c * f[col, j]


def factor_tridiagonal(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray):
    """Thomas factorisation of a tridiagonal matrix (no pivoting; the compact matrices are
    diagonally dominant).

    Returns
    -------
    lower, inv_pivot, upper_factored : ndarray
        The arrays :func:`thomas_inplace` takes.
    """
    n = diag.size
    inv_pivot = np.empty(n)
    cp = np.zeros(n)
    m = diag[0]
    inv_pivot[0] = 1.0 / m
    if n > 1:
        cp[0] = upper[0] / m
    for k in range(1, n):
        m = diag[k] - lower[k] * cp[k - 1]
        if m == 0.0:
            raise ValueError(f"tridiagonal matrix is singular at row {k}")
        inv_pivot[k] = 1.0 / m
        if k < n - 1:
            cp[k] = upper[k] / m
    return np.ascontiguousarray(lower, dtype=float), inv_pivot, cp


@njit(cache=True)
def smagorinsky_kernel(ux, uy, uz, vx, vy, vz, wx, wy, wz, cs_delta_sq, tau):
    """Smagorinsky stresses τ_ij = −2 (C_s Δ)² |S| S_ij in one pass (no temporaries).

    Parameters
    ----------
    ux … wz : ndarray, shape (nz, ny, nx)
        Velocity gradients ∂u_i/∂x_j [1/s] (any strides).
    cs_delta_sq : ndarray, shape (nz,)
        ``(C_s Δ)²`` per level [m²].
    tau : ndarray, shape (6, nz, ny, nx)
        Output τ_11, τ_12, τ_13, τ_22, τ_23, τ_33 [m²/s²];
        |S| = √(2 S_ij S_ij), S_ij = ½(∂_j u_i + ∂_i u_j).
    """
    nz, ny, nx = ux.shape
    for k in range(nz):
        c = cs_delta_sq[k]
        for j in range(ny):
            for i in range(nx):
                s11 = ux[k, j, i]
                s22 = vy[k, j, i]
                s33 = wz[k, j, i]
                s12 = 0.5 * (uy[k, j, i] + vx[k, j, i])
                s13 = 0.5 * (uz[k, j, i] + wx[k, j, i])
                s23 = 0.5 * (vz[k, j, i] + wy[k, j, i])
                mag2 = s11 * s11 + s22 * s22 + s33 * s33 + 2.0 * (s12 * s12 + s13 * s13
                                                                  + s23 * s23)
                f = -2.0 * c * np.sqrt(2.0 * mag2)
                tau[0, k, j, i] = f * s11
                tau[1, k, j, i] = f * s12
                tau[2, k, j, i] = f * s13
                tau[3, k, j, i] = f * s22
                tau[4, k, j, i] = f * s23
                tau[5, k, j, i] = f * s33
