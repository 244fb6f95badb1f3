"""3D Mann uniform-shear turbulence boxes by FFT (Mann 1994 JFM 273; Mann 1998 PEM 13).

The box is the inverse FFT of ``A(k) n(k) sqrt(dk1 dk2 dk3)``, ``A A^T = Phi(k)`` the sheared
spectral tensor (:mod:`gustenv.wind.mann_model`) and ``n`` complex white noise, so u, v and w
are 3D-coherent, u-w correlated as the model says and divergence-free (but for the few
low-wavenumber cells averaged below).

Small boxes. A periodic box carries the tensor only at the grid wavenumbers; where the cell
``dk2 x dk3`` is not small against the tensor's variation the plain sum misses most of the
low-wavenumber energy of F_u (and inflates F_w). As in Mann (1998, section 4) the tensor
there (``|k| < 6 max(dk2, dk3)``) is replaced by its average over the wavenumber cell (4 x 4
Gauss points in k2, k3; the cells on the k1 axis, where the tensor varies on the scale k1,
tiled finer), factored by Cholesky. With the box weight used here (not Mann's sinc^2, the
non-periodic variant) the expected one-point spectra of the box are the unbounded model's
up to quadrature error and the grid's Nyquist truncation (docs/verification.md item 23).

Non-periodic axes (default y and z, as Mann.rs) are synthesised on a twice-longer periodic
domain and cropped, so the box does not wrap across them. The box is frozen: it is convected
at U(height) along +x (Taylor) and the case's log-law mean wind is added to u.
"""

from __future__ import annotations

import logging

import numpy as np
import scipy.fft

from gustenv.wind._mann_kernels import fill_block
from gustenv.wind.cases import TurbulenceCase, get_case, log_profile
from gustenv.wind.field import GridField
from gustenv.wind.mann_model import MannParameters, iec_mann_parameters, lifetime_table

__all__ = ["mann", "MIN_LENGTH_X"]

log = logging.getLogger(__name__)

MIN_LENGTH_X = 8.0
"""Shortest box along x, in units of L: shorter boxes lose the low-k1 end of the spectra."""

_RADIUS = 6.0      # sub-grid correction for |k| < _RADIUS * max(dk2, dk3)
_GAUSS = 4         # Gauss-Legendre points per direction in a corrected (sub-)cell
_MAX_TILES = 8     # sub-cells per direction of the cells on the k1 axis
_BLOCK_CELLS = 1 << 20   # (k1, k2, k3) cells per block of the spectrum (8 MB per component)


def _check_grid(shape, spacing):
    shape = tuple(shape)
    spacing = tuple(spacing)
    if len(shape) != 3 or len(spacing) != 3:
        raise ValueError(f"shape and spacing are (nx, ny, nz) and (dx, dy, dz); got "
                         f"shape={shape}, spacing={spacing}")
    for name, n in zip(("nx", "ny", "nz"), shape):
        if int(n) != n or n < 4:
            raise ValueError(f"{name} must be an integer >= 4; got {n}")
    for name, d in zip(("dx", "dy", "dz"), spacing):
        if not np.isfinite(d) or d <= 0:
            raise ValueError(f"{name} must be finite and > 0 m; got {d}")
    return tuple(int(n) for n in shape), tuple(float(d) for d in spacing)


def _wavenumbers(n: int, d: float):
    """``k`` [rad/m] in FFT order with the Nyquist entry (even n) marked NaN, and ``dk``."""
    k = 2.0 * np.pi * np.fft.fftfreq(n, d)
    if n % 2 == 0:
        k[n // 2] = np.nan
    return k, 2.0 * np.pi / (n * d)


def _complex_white_noise(rng: np.random.Generator, out, work=None):
    """Fill ``out`` float32 (2, ...) with complex white noise: ``out[0]`` the real, ``out[1]``
    the imaginary parts, all independent standard normal.

    Box & Muller (1958) on float32 uniforms, ``r exp(i theta)`` with ``r = sqrt(-2 ln(1 - u1))``
    and ``theta = 2 pi u2``, is exactly a standard complex normal pair (up to the 2^-24
    resolution of the uniforms: ``r`` <= 5.77); as numpy ufuncs it costs 0.55-0.75 of
    ``Generator.standard_normal`` (``python benchmarks/bench_wind.py noise``). ``work``: a
    float32 scratch array of ``out``'s shape.
    """
    if out.dtype != np.float32 or out.shape[0] != 2 or not out.flags.c_contiguous:
        raise ValueError(f"out must be C-contiguous float32 with a leading axis of 2; got "
                         f"{out.dtype}, shape {out.shape}")
    u = np.empty_like(out) if work is None else work
    rng.random(dtype=np.float32, out=u)
    r, theta = u
    np.subtract(np.float32(1.0), r, out=r)
    np.log(r, out=r)
    r *= np.float32(-2.0)
    np.sqrt(r, out=r)
    theta *= np.float32(2.0 * np.pi)
    np.cos(theta, out=out[0])
    np.sin(theta, out=out[1])
    out[0] *= r
    out[1] *= r
    return out


def _inverse_fft_yz(block, nz: int, ny: int):
    """Inverse FFT along k3 and k2 of one component's block (kz, ky, w), in place, cropped to
    the box's (nz, ny) (``norm="forward"``: no 1/N, ``u = sum_k c_k exp(i k x)``). Each axis
    is cropped as soon as it is done, so a doubled (non-periodic) axis costs only its own
    transform."""
    b = scipy.fft.ifft(block, axis=0, norm="forward", overwrite_x=True, workers=1)[:nz]
    b = scipy.fft.ifft(b, axis=1, norm="forward", overwrite_x=True, workers=1)
    return b[:, :ny]


def synthesise_box(params: MannParameters, shape, spacing, periodic, rng: np.random.Generator,
                   stats: dict | None = None):
    """Zero-mean u, v, w float32 (nz, ny, nx) of a Mann box with ``alpha eps^(2/3) = 1``,
    and the box's expected covariance (3, 3) [m^2/s^2 per unit alpha eps^(2/3)].

    ``periodic`` (3 booleans, x, y, z): a non-periodic axis is synthesised on twice its
    length and cropped. ``stats`` gets ``spectra`` (k1 [rad/m] and the box's expected
    two-sided F_uu, F_vv, F_ww, F_uw per unit alpha eps^(2/3)).

    The spectrum is filled in blocks of k1 columns (all k2, k3), each transformed along z
    and y and cropped at once, so only the box-sized (nz, ny, nkx) half-transformed
    spectrum is ever held, never the doubled domain's.
    """
    nx, ny, nz = shape
    kx_n, ky_n, kz_n = (s if p else 2 * s for s, p in zip(shape, periodic))
    _, dk1 = _wavenumbers(kx_n, spacing[0])
    ky, dk2 = _wavenumbers(ky_n, spacing[1])
    kz, dk3 = _wavenumbers(kz_n, spacing[2])
    nkx = kx_n // 2 + 1
    nfill = kx_n // 2 if kx_n % 2 == 0 else nkx       # the Nyquist column stays zero
    table = lifetime_table()
    nodes, weights = np.polynomial.legendre.leggauss(_GAUSS)
    radius = _RADIUS * max(dk2, dk3)
    width = max(1, min(nfill, _BLOCK_CELLS // (kz_n * ky_n)))
    block_buf = np.empty(3 * kz_n * ky_n * width, dtype=np.complex64)
    noise_buf = np.empty(6 * kz_n * ky_n * width, dtype=np.float32)
    uniform_buf = np.empty(6 * kz_n * ky_n * width, dtype=np.float32)
    half = [np.zeros((nz, ny, nkx), dtype=np.complex64) for _ in range(3)]
    cov = np.zeros((nfill, 3, 3))
    for j0 in range(0, nfill, width):
        w = min(width, nfill - j0)
        block = block_buf[:3 * kz_n * ky_n * w].reshape(3, kz_n, ky_n, w)
        size = 6 * kz_n * ky_n * w
        noise = noise_buf[:size].reshape(2, kz_n, ky_n, w, 3)
        _complex_white_noise(rng, noise, uniform_buf[:size].reshape(noise.shape))
        fill_block(block, j0, kz, ky, dk1, params.L, params.gamma, *table, noise, radius,
                   nodes, weights, _MAX_TILES, dk2, dk3, cov)
        for c in range(3):
            half[c][:, :, j0:j0 + w] = _inverse_fft_yz(block[c], nz, ny)
    del block_buf, noise_buf, uniform_buf
    out = []
    for c in range(3):
        a = scipy.fft.irfft(half[c], n=kx_n, axis=2, norm="forward", workers=1)
        half[c] = None
        out.append(a if kx_n == nx else np.ascontiguousarray(a[:, :, :nx]))
    if stats is not None:
        k1 = np.arange(nfill) * dk1
        f = cov[1:] / (2.0 * dk1)
        stats["spectra"] = (k1[1:], f[:, 0, 0], f[:, 1, 1], f[:, 2, 2], f[:, 0, 2])
    return out, cov.sum(axis=0)


def mann(case: str | TurbulenceCase | None = None, *, L: float | None = None,
         gamma: float = 3.9, alpha_eps: float | None = None, shape=(4096, 32, 32),
         spacing=(1.0, 1.6, 1.6), seed: int | np.random.Generator | None = None,
         height: float = 10.0, periodic=(True, False, False), z_bottom: float | None = None,
         mean_profile: bool = True, stats: dict | None = None) -> GridField:
    """A frozen 3D Mann uniform-shear turbulence box in frame G.

    Parameters
    ----------
    case : str or TurbulenceCase, optional
        Mean wind (log law) and ``sigma_u = TI * U10``; default ``"regular"``.
    L : float, optional
        Mann length scale [m]; default IEC 61400-1 annex C ``0.8 * 0.7 min(height, 60 m)``
        (5.6 m at 10 m).
    gamma : float
        Shear anisotropy Gamma >= 0 (IEC 3.9; 0 gives isotropic von Kármán turbulence).
    alpha_eps : float, optional
        Spectral level alpha eps^(2/3) [m^(4/3)/s^2]; default: scaled so the box's expected
        ``sigma_u`` is ``TI * U10`` of the case.
    shape : (nx, ny, nz)
        Grid points along x (mean wind), y, z; default 4096 x 32 x 32.
    spacing : (dx, dy, dz)
        Grid spacing [m]; default 1 x 1.6 x 1.6 m (a 51 m x 51 m plane, as Kaimal's).
    seed : int or numpy.random.Generator, optional
        Same seed, bit-identical box.
    height : float
        Reference height [m]: IEC length scale, convection speed U(height).
    periodic : 3 booleans
        Which of x, y, z the box wraps along; default x only (Mann.rs' default).
    z_bottom : float, optional
        Height of the lowest grid plane [m], > z0; default ``dz``. y is centred on 0.
    mean_profile : bool
        Add the log-law U(z) to u (otherwise U(height) everywhere).
    stats : dict, optional
        Filled with ``cov`` (the box's expected covariance of u, v, w [m^2/s^2]),
        ``alpha_eps`` and ``spectra`` (see :func:`synthesise_box`, scaled by alpha_eps).

    Raises
    ------
    ValueError
        L <= 0, gamma < 0, alpha_eps <= 0, a bad grid, a box shorter than
        ``MIN_LENGTH_X * L`` along x, or grid heights at or below z0.
    """
    c = get_case("regular" if case is None else case)
    shape, spacing = _check_grid(shape, spacing)
    iec = iec_mann_parameters(height)
    params = MannParameters(iec.L if L is None else float(L), float(gamma),
                            1.0 if alpha_eps is None else float(alpha_eps))
    length_x = shape[0] * spacing[0]
    if length_x < MIN_LENGTH_X * params.L:
        raise ValueError(f"the box is {length_x:g} m long in x (nx * dx = {shape[0]} * "
                         f"{spacing[0]:g} m); Mann synthesis needs at least {MIN_LENGTH_X:g} L "
                         f"= {MIN_LENGTH_X * params.L:g} m (L = {params.L:g} m)")
    per = tuple(bool(b) for b in np.asarray(periodic, dtype=bool).ravel())
    if len(per) != 3:
        raise ValueError(f"periodic must be 3 booleans (x, y, z); got {periodic}")
    nx, ny, nz = shape
    dx, dy, dz = spacing
    zb = dz if z_bottom is None else float(z_bottom)
    z = zb + np.arange(nz) * dz
    if not np.isfinite(zb) or z[0] <= c.z0:
        raise ValueError(f"grid heights must be above z0 = {c.z0} m; z_bottom = {zb} m")
    y = (np.arange(ny) - 0.5 * (ny - 1)) * dy
    x = np.arange(nx) * dx
    rng = np.random.default_rng(seed)
    info: dict = {}
    unit, cov1 = synthesise_box(params, shape, spacing, per, rng, stats=info)
    ae = c.sigma_u ** 2 / cov1[0, 0] if alpha_eps is None else params.alpha_eps
    U_ref = float(log_profile(height, c.z0, c.u_star))
    mean = log_profile(z, c.z0, c.u_star) if mean_profile else np.full(nz, U_ref)
    scale = np.float32(np.sqrt(ae))
    comps = []
    for k, a in enumerate(unit):
        a *= scale
        if k == 0:
            a += mean.astype(np.float32)[:, None, None]
        comps.append(a[None])
    del unit
    cov = ae * cov1
    sig = np.sqrt(np.diag(cov))
    if stats is not None:
        k1, *f = info["spectra"]
        stats.update(cov=cov, alpha_eps=ae, spectra=(k1, *(ae * np.asarray(v) for v in f)))
    log.debug("Mann box %s, L = %.3g m, Gamma = %.3g, alpha eps^2/3 = %.4g", shape, params.L,
              params.gamma, ae)
    attrs = dict(case=c.name, seed=-1 if not isinstance(seed, (int, np.integer)) else int(seed),
                 L=params.L, gamma=params.gamma, alpha_eps=ae, height=height, U_ref=U_ref,
                 synthesis_periodic=np.array(per, dtype=np.int8), expected_sigma=sig,
                 expected_rho_uw=cov[0, 2] / (sig[0] * sig[2]), z0=c.z0, u_star=c.u_star,
                 TI=c.TI, U10=c.U10, mean_profile=int(bool(mean_profile)))
    return GridField(x, y, z, [0.0], *comps, periodic=per,
                     frozen_velocity=(U_ref, 0.0, 0.0), source="mann", attrs=attrs)
