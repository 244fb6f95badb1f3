"""Mann's uniform-shear spectral tensor: parameters, one-point spectra, coherence.

Mann (1994, J. Fluid Mech. 273, 141-168): rapid distortion of von Kármán isotropic turbulence
by a uniform mean shear ``dU/dz`` over an eddy lifetime ``tau(k) ~ k^(-2/3)`` gives the
spectral tensor ``Phi_ij(k)`` with three parameters: the length scale ``L`` [m], the
anisotropy ``Gamma`` [-] and the level ``alpha eps^(2/3)`` [m^(4/3)/s^2]. IEC 61400-1 ed. 3
annex C fixes ``L = 0.8 Lambda_1``, ``Lambda_1 = 0.7 min(z, 60 m)``, ``Gamma = 3.9`` and
``sigma_iso = 0.55 sigma_1`` (docs/verification.md item 22).

Spectra here follow Mann's convention: ``F_ij(k1) = integral Phi_ij dk2 dk3`` is two-sided
in ``k1`` (``integral_-inf^inf F_uu dk1 = sigma_u^2``), in m^3/s^2 per rad/m. The tensor law
itself lives in :mod:`gustenv.wind._mann_kernels` (``sheared_sqrt``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.special import beta as beta_fn
from scipy.special import hyp2f1

from gustenv.wind._mann_kernels import integrate_plane, sheared_sqrt_many

__all__ = ["MannParameters", "iec_mann_parameters", "mann_tensor", "mann_spectra",
           "mann_coherence", "mann_variances", "isotropic_variance"]

_TABLE_DECADES = (-8.0, 8.0)
_TABLE_POINTS = 3201


@lru_cache(maxsize=1)
def lifetime_table():
    """``(log(kL)_0, dlog, tau)``: the eddy lifetime tabulated uniformly in log(kL)."""
    log_kl = np.linspace(*(np.log(10.0) * np.array(_TABLE_DECADES)), _TABLE_POINTS)
    kl = np.exp(log_kl)
    tau = kl ** (-2.0 / 3.0) / np.sqrt(hyp2f1(1.0 / 3.0, 17.0 / 6.0, 4.0 / 3.0, -kl ** -2.0))
    if not np.all(np.isfinite(tau)):
        raise RuntimeError("scipy.special.hyp2f1 returned non-finite eddy lifetimes")
    return float(log_kl[0]), float(log_kl[1] - log_kl[0]), tau


@dataclass(frozen=True)
class MannParameters:
    """The three parameters of the sheared tensor, validated.

    Attributes
    ----------
    L : float
        Length scale of the energy-containing eddies [m], > 0.
    gamma : float
        Shear anisotropy Gamma [-], >= 0 (0: isotropic von Kármán turbulence).
    alpha_eps : float
        Spectral level alpha eps^(2/3) [m^(4/3)/s^2], > 0.
    """

    L: float
    gamma: float
    alpha_eps: float = 1.0

    def __post_init__(self):
        if not np.isfinite(self.L) or self.L <= 0:
            raise ValueError(f"Mann length scale L must be finite and > 0 m; got {self.L}")
        if not np.isfinite(self.gamma) or self.gamma < 0:
            raise ValueError(f"Mann anisotropy gamma must be finite and >= 0; got {self.gamma}")
        if not np.isfinite(self.alpha_eps) or self.alpha_eps <= 0:
            raise ValueError(f"alpha_eps (alpha eps^(2/3)) must be finite and > 0 "
                             f"m^(4/3)/s^2; got {self.alpha_eps}")


def iec_mann_parameters(height: float, sigma_u: float | None = None) -> MannParameters:
    """IEC 61400-1 annex C: ``L = 0.8 * 0.7 min(z, 60 m)``, Gamma = 3.9, and, if ``sigma_u``
    [m/s] is given, ``alpha eps^(2/3)`` from ``sigma_iso = 0.55 sigma_u`` (otherwise 1)."""
    if not np.isfinite(height) or height <= 0:
        raise ValueError(f"height must be finite and > 0 m; got {height}")
    L = 0.8 * 0.7 * min(float(height), 60.0)
    ae = 1.0
    if sigma_u is not None:
        if not np.isfinite(sigma_u) or sigma_u <= 0:
            raise ValueError(f"sigma_u must be finite and > 0 m/s; got {sigma_u}")
        ae = (0.55 * sigma_u) ** 2 / isotropic_variance(MannParameters(L, 0.0, 1.0))
    return MannParameters(L, 3.9, ae)


def isotropic_variance(p: MannParameters) -> float:
    """Variance of one component of the isotropic (Gamma = 0) field,
    ``(2/3) int E dk = B(5/2, 1/3) / 3 * alpha eps^(2/3) L^(2/3)`` [m^2/s^2]."""
    return float(beta_fn(2.5, 1.0 / 3.0) / 3.0 * p.alpha_eps * p.L ** (2.0 / 3.0))


def mann_tensor(k, p: MannParameters) -> np.ndarray:
    """Spectral tensor ``Phi_ij(k)`` at wavevectors ``k`` (..., 3) [rad/m] -> (..., 3, 3)
    [m^5/s^2] (``sum Phi dk^3`` over a wavenumber grid is the velocity covariance)."""
    k = np.asarray(k, dtype=float)
    flat = np.ascontiguousarray(k.reshape(-1, 3))
    a = sheared_sqrt_many(flat, p.L, p.gamma, *lifetime_table())
    phi = p.alpha_eps * np.einsum("nik,njk->nij", a, a)
    return phi.reshape(k.shape[:-1] + (3, 3))


def _transverse_grid(L: float, per_decade: int = 12):
    """Symmetric log-spaced k2 (or k3) nodes [rad/m] with weights of the trapezoid rule in
    log|k| (spectrally accurate for the smooth tensor), |k| L in [1e-4, 1e4]."""
    n = 8 * per_decade + 1
    pos = np.logspace(-4, 4, n) / L
    w = pos * (np.log(10.0) / per_decade)
    w[[0, -1]] *= 0.5
    w[0] += pos[0]                       # the core |k| < k_min, integrand ~ constant there
    return np.concatenate([-pos[::-1], pos]), np.concatenate([w[::-1], w])


def _plane_integrals(k1, p: MannParameters, weight_fn):
    """``integral Phi_ij(k1, k2, k3) g(k2) dk2 dk3`` for each k1 -> (n, 3, 3)."""
    k1 = np.atleast_1d(np.asarray(k1, dtype=float))
    if np.any(~np.isfinite(k1)):
        raise ValueError("k1 must be finite")
    nodes, w = _transverse_grid(p.L)
    return p.alpha_eps * integrate_plane(k1, nodes, w, np.asarray(weight_fn(nodes), float),
                                         p.L, p.gamma, *lifetime_table())


def mann_spectra(k1, p: MannParameters):
    """One-point spectra ``F_uu, F_vv, F_ww, F_uw`` (two-sided, per rad/m) at ``k1`` [rad/m].

    Direct quadrature of the tensor over the (k2, k3) plane (trapezoid in log|k|, 12 nodes per
    decade over 8 decades of |k| L): the isotropic closed form to 1e-5, Mann.rs'
    ``mann_spectra`` to 1.5 % (its own quadrature runs high) (tests/wind/test_mann.py).
    """
    f = _plane_integrals(k1, p, lambda k2: np.ones_like(k2))
    return f[:, 0, 0], f[:, 1, 1], f[:, 2, 2], f[:, 0, 2]


def mann_coherence(k1, dy: float, p: MannParameters, component: int = 0):
    """Co-coherence of one component between two points ``dy`` [m] apart across the span,
    ``Re S(k1, dy) / F(k1)`` (the cross-spectrum is real for lateral separations)."""
    if not np.isfinite(dy) or dy < 0:
        raise ValueError(f"separation dy must be finite and >= 0 m; got {dy}")
    c = _plane_integrals(k1, p, lambda k2: np.cos(k2 * dy))[:, component, component]
    f = _plane_integrals(k1, p, lambda k2: np.ones_like(k2))[:, component, component]
    return c / f


def mann_variances(p: MannParameters, kmax: float | None = None):
    """Model covariance of (u, v, w) of the unbounded field, (3, 3) [m^2/s^2]:
    ``integral F_ij dk1`` (quadrature in log k1 over |k1| L in [1e-4, 1e3], or up to ``kmax``)."""
    hi = 3.0 if kmax is None else np.log10(kmax * p.L)
    k1 = np.logspace(-4, hi, 8 * int(np.ceil(hi + 4)) + 1) / p.L
    f = np.stack(mann_spectra(k1, p))
    return _sym(2.0 * np.trapezoid(f, k1, axis=1))


def _sym(v):
    uu, vv, ww, uw = v
    return np.array([[uu, 0.0, uw], [0.0, vv, 0.0], [uw, 0.0, ww]])
