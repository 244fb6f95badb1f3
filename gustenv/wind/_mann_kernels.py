"""numba kernels of the Mann (1994) uniform-shear spectral tensor and its FFT stencil.

One implementation of the law: :func:`sheared_sqrt` builds the 3 x 3 matrix ``A(k)`` with
``A A^T = Phi(k)`` (the sheared tensor for ``alpha eps^(2/3) = 1``); the stencil kernel
:func:`fill_block` and the NumPy-level functions of :mod:`gustenv.wind.mann_model` call it.

Conventions (Mann 1994 JFM 273, eqs. 2.4, 3.13-3.16; Mann 1998 PEM 13, eq. 7):
wavevector ``k = (k1, k2, k3)`` [rad/m] along frame G's x (mean wind), y, z; the mean shear is
``dU/dz > 0``; ``beta = Gamma * tau(|k| L)`` the non-dimensional eddy lifetime; the
"initial" wavevector is ``k0 = (k1, k2, k3 + beta k1)``; the isotropic von Kármán energy
spectrum ``E(k) = L^(5/3) (kL)^4 / (1 + (kL)^2)^(17/6)``.

The eddy lifetime needs the Gauss hypergeometric function; it is tabulated once (uniform in
``log(kL)``, 200 points per decade) by :mod:`gustenv.wind.mann_model` and interpolated here.
The tensor is evaluated non-dimensionally (``k L``, L = 1) and scaled by the callers. Its
three transcendental functions (log, pow, atan2) run in single precision on float64
arguments, a quarter of the tensor's cost: relative error below 1e-6 of ``A``, under the
boxes' float32 and the spectra quadrature's 1e-5 (tests/wind/test_mann.py).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_INV_SQRT_FOUR_PI = 1.0 / np.sqrt(4.0 * np.pi)


@njit(cache=True, inline="always")
def _log32(x):
    """``log(x)`` of a float64 evaluated in single precision (relative error ~1e-7)."""
    return np.float64(np.log(np.float32(x)))


@njit(cache=True, inline="always")
def _pow32(x, e):
    """``x ** e`` of float64s evaluated in single precision (relative error ~1e-7)."""
    return np.float64(np.float32(x) ** np.float32(e))


@njit(cache=True, inline="always")
def _atan2_32(y, x):
    """``arctan2(y, x)`` of float64s evaluated in single precision (relative error ~1e-7)."""
    return np.float64(np.arctan2(np.float32(y), np.float32(x)))


@njit(cache=True, inline="always")
def lifetime(log_kl, log_kl0, dlog, tau):
    """Non-dimensional eddy lifetime ``tau(kL) = (kL)^(-2/3) / sqrt(2F1(1/3, 17/6; 4/3;
    -(kL)^-2))`` at ``log(kL)``, interpolated linearly in log(kL) from the table ``tau``;
    outside the table its power laws ``(kL)^-1`` (below) and ``(kL)^(-2/3)`` (above)."""
    s = (log_kl - log_kl0) / dlog
    n = tau.size
    if s < 0.0:
        return tau[0] * np.exp(-s * dlog)
    if s >= n - 1:
        return tau[n - 1] * np.exp(-(2.0 / 3.0) * (s - (n - 1)) * dlog)
    i = int(s)
    f = s - i
    return tau[i] * (1.0 - f) + tau[i + 1] * f


@njit(cache=True, inline="always")
def sheared_sqrt(k1, k2, k3, gamma, log_kl0, dlog, tau, out):
    """``A`` with ``A A^T = Phi_ij(k)`` of the uniform-shear tensor for L = 1 and
    alpha eps^(2/3) = 1, at the non-dimensional wavevector ``k L``.

    ``out`` (3, 3) float64 is filled (rows: u, v, w; columns: the three white-noise inputs).
    ``k = 0`` gives zeros. Dimensional: ``A(k) = sqrt(alpha eps^(2/3)) L^(11/6) A_1(k L)``,
    ``Phi`` [m^5/s^2] such that ``sum Phi dk1 dk2 dk3`` is the velocity covariance.
    """
    ksq = k1 * k1 + k2 * k2 + k3 * k3
    if ksq == 0.0:
        for i in range(3):
            for j in range(3):
                out[i, j] = 0.0
        return
    beta = gamma * lifetime(0.5 * _log32(ksq), log_kl0, dlog, tau) if gamma > 0.0 else 0.0
    k30 = k3 + beta * k1
    k0sq = k1 * k1 + k2 * k2 + k30 * k30
    # s = sqrt(E(k0) / 4 pi) / k0^2 with E = k0^4 / (1 + k0^2)^(17/6)
    s = _INV_SQRT_FOUR_PI * _pow32(1.0 + k0sq, -17.0 / 12.0)
    khsq = k1 * k1 + k2 * k2
    if beta == 0.0 or khsq == 0.0:
        zeta1 = 0.0
        zeta2 = 0.0
    elif k1 == 0.0:
        zeta1 = -beta        # limit k1 -> 0 of C1 - (k2/k1) C2
        zeta2 = 0.0
    else:
        kh = np.sqrt(khsq)
        c1 = beta * k1 * k1 * (k0sq - 2.0 * k30 * k30 + beta * k1 * k30) / (ksq * khsq)
        # arctan(k30/kh) - arctan(k3/kh), on the right branch for any beta
        ang = _atan2_32(beta * k1 * kh, k0sq - beta * k1 * k30)
        c2 = k2 * k0sq / (khsq * kh) * ang
        t = k2 / k1
        zeta1 = c1 - t * c2
        zeta2 = t * c1 + c2
    sr = s * k0sq / ksq
    # isotropic rows s * (k0 x n): (0, k30, -k2), (-k30, 0, k1), (k2, -k1, 0), then distorted
    out[0, 0] = s * zeta1 * k2
    out[0, 1] = s * (k30 - zeta1 * k1)
    out[0, 2] = -s * k2
    out[1, 0] = s * (zeta2 * k2 - k30)
    out[1, 1] = -s * zeta2 * k1
    out[1, 2] = s * k1
    out[2, 0] = sr * k2
    out[2, 1] = -sr * k1
    out[2, 2] = 0.0


@njit(cache=True)
def sheared_sqrt_many(k, L, gamma, log_kl0, dlog, tau):
    """Dimensional ``A(k)`` (alpha eps^(2/3) = 1) at wavevectors ``k`` (n, 3) [rad/m] ->
    (n, 3, 3)."""
    n = k.shape[0]
    out = np.empty((n, 3, 3))
    scale = L ** (11.0 / 6.0)
    for i in range(n):
        sheared_sqrt(k[i, 0] * L, k[i, 1] * L, k[i, 2] * L, gamma, log_kl0, dlog, tau, out[i])
        for p in range(3):
            for q in range(3):
                out[i, p, q] *= scale
    return out


@njit(cache=True)
def _cholesky3(a, c):
    """Lower Cholesky factor ``c`` of the symmetric positive semi-definite 3 x 3 ``a``.

    A zero pivot (rank-deficient ``a``, to round-off) gives a zero column: still an exact
    factor ``c c^T = a`` of a semi-definite matrix.
    """
    tol = 1e-12 * (a[0, 0] + a[1, 1] + a[2, 2])
    for j in range(3):
        d = a[j, j]
        for m in range(j):
            d -= c[j, m] * c[j, m]
        if d > tol:
            piv = np.sqrt(d)
        else:
            piv = 0.0
        c[j, j] = piv
        for i in range(j + 1, 3):
            v = a[i, j]
            for m in range(j):
                v -= c[i, m] * c[j, m]
            c[i, j] = v / piv if piv > 0.0 else 0.0
        for i in range(j):
            c[i, j] = 0.0


@njit(cache=True)
def fill_block(block, j0, kz, ky, dk1, L, gamma, log_kl0, dlog, tau, noise, radius,
               nodes, weights, max_tiles, dk2, dk3, cov):
    """Fourier coefficients of a block of k1 columns of a Mann box, and their expected
    covariance.

    Parameters
    ----------
    block : complex64 (3, nkz, nky, w)
        Spectrum of u, v, w at the columns ``k1 = (j0 + jj) dk1``, jj < w; every entry is
        written (a reused buffer).
    j0 : int
        First k1 column of the block (rfft layout along x).
    kz, ky : float64 (nkz,), (nky,)
        k3 of every slab and k2 of every row [rad/m] (``numpy.fft.fftfreq`` order; NaN marks a
        Nyquist slab or row, set to zero).
    dk1 : float
        k1 spacing [rad/m].
    noise : float32 (2, nkz, nky, w, 3)
        Real (``noise[0]``) and imaginary (``noise[1]``) parts of three complex white noises,
        each standard normal.
    radius : float
        Cells with ``|k| < radius`` get the sub-grid correction: the tensor averaged over the
        (k2, k3) cell with the Gauss-Legendre ``nodes``, ``weights`` (on [-1, 1]), factored by
        Cholesky. The 3 x 3 cells around the k1 axis are tiled into up to ``max_tiles`` squared
        sub-cells (about ``max(dk2, dk3) / k1`` per side), each with those Gauss points.
    dk2, dk3 : float
        Cell size in k2, k3 [rad/m].
    cov : float64 (nkx_fill, 3, 3)
        Incremented, per k1 column ``j0 + jj``, by the covariance of u, v, w the block
        contributes (alpha eps^(2/3) = 1): summed over all columns, the box's expected
        covariance; column j over ``2 dk1`` (j > 0), the box's expected two-sided one-point
        spectra at k1 = j dk1.
    """
    nkz = kz.shape[0]
    ny = ky.shape[0]
    w = noise.shape[3]
    vol = dk1 * dk2 * dk3
    lscale = L ** (11.0 / 6.0)
    a = np.empty((3, 3))
    phi = np.empty((3, 3))
    c = np.empty((3, 3))
    nq = nodes.shape[0]
    for iz in range(nkz):
        k3 = kz[iz]
        # mirror symmetry y -> -y of the sheared flow: Phi(k1, -k2, k3) = R Phi(k1, k2, k3) R,
        # R = diag(1, -1, 1), so row -k2 uses R C; each factor is computed once for the pair
        for iy in range(ny // 2 + 1):
            k2 = ky[iy]
            iy_mirror = (ny - iy) % ny
            if np.isnan(k3) or np.isnan(k2):
                for p in range(3):
                    for jj in range(w):
                        block[p, iz, iy, jj] = 0.0
                        block[p, iz, iy_mirror, jj] = 0.0
                continue
            mirrored = iy_mirror != iy
            for jj in range(w):
                j = j0 + jj
                k1 = j * dk1
                if j == 0 and k2 == 0.0 and k3 == 0.0:
                    for p in range(3):         # the box mean: zero-mean fluctuations
                        block[p, iz, iy, jj] = 0.0
                    continue
                ksq = k1 * k1 + k2 * k2 + k3 * k3
                if ksq < radius * radius:
                    # cells on the k1 axis hold a feature of width ~k1: tile them finer
                    m = 1
                    if abs(k2) <= 1.01 * dk2 and abs(k3) <= 1.01 * dk3:
                        m = max_tiles
                        if k1 > 0.0:
                            m = min(max_tiles, max(1, int(np.ceil(max(dk2, dk3) / k1))))
                    for p in range(3):
                        for q in range(3):
                            phi[p, q] = 0.0
                    for ta in range(m):
                        ca = k2 + dk2 * ((ta + 0.5) / m - 0.5)
                        for tb in range(m):
                            cb = k3 + dk3 * ((tb + 0.5) / m - 0.5)
                            for qa in range(nq):
                                for qb in range(nq):
                                    wq = 0.25 * weights[qa] * weights[qb] / (m * m)
                                    sheared_sqrt(k1 * L, (ca + 0.5 * dk2 * nodes[qa] / m) * L,
                                                 (cb + 0.5 * dk3 * nodes[qb] / m) * L,
                                                 gamma, log_kl0, dlog, tau, a)
                                    for p in range(3):
                                        for q in range(p + 1):
                                            phi[p, q] += wq * (a[p, 0] * a[q, 0]
                                                               + a[p, 1] * a[q, 1]
                                                               + a[p, 2] * a[q, 2])
                    for p in range(3):
                        for q in range(p):
                            phi[q, p] = phi[p, q]
                    _cholesky3(phi, c)
                else:
                    sheared_sqrt(k1 * L, k2 * L, k3 * L, gamma, log_kl0, dlog, tau, c)
                # the k1 = 0 plane is Hermitian-projected by the real inverse FFT (half the
                # power): sqrt(2) restores it; other columns stand for k and -k (twice the power)
                amp = lscale * (np.sqrt(vol) if j == 0 else np.sqrt(0.5 * vol))
                pair = lscale * lscale * (vol if j == 0 else 2.0 * vol)
                _emit(block, c, 1.0, noise, iz, iy, jj, amp)
                if mirrored:
                    _emit(block, c, -1.0, noise, iz, iy_mirror, jj, amp)
                # covariance of the row (and its mirror: R C C^T R flips the u-v, v-w terms,
                # which cancel in the pair)
                for p in range(3):
                    for q in range(p + 1):
                        v = pair * (c[p, 0] * c[q, 0] + c[p, 1] * c[q, 1] + c[p, 2] * c[q, 2])
                        if mirrored:
                            v = 0.0 if (p == 1) != (q == 1) else 2.0 * v
                        cov[j, p, q] += v
                        if q != p:
                            cov[j, q, p] += v


@njit(cache=True, inline="always")
def _emit(block, c, sign_v, noise, iz, iy, jj, amp):
    """Write ``amp * (R C) n`` into ``block[:, iz, iy, jj]``, n from ``noise[iz, iy, jj]`` (R
    flips v when ``sign_v = -1``)."""
    r0, r1, r2 = noise[0, iz, iy, jj, 0], noise[0, iz, iy, jj, 1], noise[0, iz, iy, jj, 2]
    i0, i1, i2 = noise[1, iz, iy, jj, 0], noise[1, iz, iy, jj, 1], noise[1, iz, iy, jj, 2]
    for p in range(3):
        sp = amp * sign_v if p == 1 else amp
        re = c[p, 0] * r0 + c[p, 1] * r1 + c[p, 2] * r2
        im = c[p, 0] * i0 + c[p, 1] * i1 + c[p, 2] * i2
        block[p, iz, iy, jj] = complex(sp * re, sp * im)


@njit(cache=True)
def integrate_plane(k1s, nodes, weights, g, L, gamma, log_kl0, dlog, tau):
    """``sum_ab w_a w_b g_a Phi(k1, nodes_a, nodes_b)`` for every k1 -> (n, 3, 3): quadrature
    of the tensor (alpha eps^(2/3) = 1) over the (k2, k3) plane [rad/m], with a factor
    ``g`` (n_nodes,) depending on k2."""
    out = np.zeros((k1s.shape[0], 3, 3))
    a = np.empty((3, 3))
    m = nodes.shape[0]
    scale = L ** (11.0 / 3.0)
    for i in range(k1s.shape[0]):
        for ia in range(m):
            wa = weights[ia] * g[ia] * scale
            for ib in range(m):
                sheared_sqrt(k1s[i] * L, nodes[ia] * L, nodes[ib] * L, gamma, log_kl0, dlog,
                             tau, a)
                w = wa * weights[ib]
                for p in range(3):
                    for q in range(p + 1):
                        out[i, p, q] += w * (a[p, 0] * a[q, 0] + a[p, 1] * a[q, 1]
                                             + a[p, 2] * a[q, 2])
        for p in range(3):
            for q in range(p):
                out[i, q, p] = out[i, p, q]
    return out
