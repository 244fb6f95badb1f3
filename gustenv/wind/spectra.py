"""Turbulence spectra, length scales and coherence (seed paper section 2.1; IEC 61400-1).

All PSDs here are **one-sided, per hertz**: ``integral_0^inf S(f) df = sigma**2``.

The seed paper writes the von Kármán PSDs as functions of f but with the normalisation of a
density in angular frequency (they integrate to sigma^2 over omega = 2 pi f). The per-hertz
form used here is ``2 pi`` times the paper's expression (docs/verification.md item 19).
"""

from __future__ import annotations

import numpy as np

__all__ = ["FT_PER_M", "mil_hdbk_1797", "von_karman_psd", "kaimal_psd", "iec_length_scales",
           "exp_coherence", "IEC_SIGMA_RATIOS"]

FT_PER_M = 1.0 / 0.3048
IEC_SIGMA_RATIOS = (1.0, 0.8, 0.5)
"""IEC 61400-1 Kaimal standard deviations of v and w relative to u."""


def mil_hdbk_1797(height: float):
    """MIL-HDBK-1797 low-altitude von Kármán length scales and intensity ratio.

    ``2 L_w = h`` and ``L_u = 2 L_v = h / (0.177 + 0.000823 h)^1.2`` with h in feet;
    ``sigma_u / sigma_w = sigma_v / sigma_w = 1 / (0.177 + 0.000823 h)^0.4``.

    Parameters
    ----------
    height : float
        Altitude above ground [m], in (0, 1000 ft] where the low-altitude model applies.

    Returns
    -------
    (L_u, L_v, L_w) : tuple of float [m]
    ratio : float
        sigma_u / sigma_w (= sigma_v / sigma_w).
    """
    if not np.isfinite(height) or not 0.0 < height <= 1000.0 / FT_PER_M:
        raise ValueError(f"MIL-HDBK-1797 low-altitude scales need 0 < h <= 304.8 m; got {height}")
    h_ft = height * FT_PER_M
    base = 0.177 + 0.000823 * h_ft
    L_u = height / base**1.2
    return (L_u, 0.5 * L_u, 0.5 * height), 1.0 / base**0.4


def _check_positive(**kw):
    for k, v in kw.items():
        a = np.asarray(v, dtype=float)
        if np.any(~np.isfinite(a)) or np.any(a <= 0):
            raise ValueError(f"{k} must be finite and > 0; got {v}")


def von_karman_psd(f, sigma, length, U, component: str):
    """One-sided von Kármán PSD per hertz [(m/s)^2/Hz].

    Parameters
    ----------
    f : array
        Frequency [Hz], >= 0.
    sigma : float
        Standard deviation of the component [m/s].
    length : float
        Length scale L_u, L_v or L_w [m].
    U : float
        Convection (reference) speed [m/s].
    component : {"u", "v", "w"}
        ``u`` uses the longitudinal form, ``v``/``w`` the lateral one.
    """
    _check_positive(sigma=sigma, length=length, U=U)
    omega_l = 2.0 * np.pi * np.asarray(f, dtype=float) * length / U
    pre = 4.0 * sigma**2 * length / U  # 2 pi * (2 sigma^2 L / (pi U))
    if component == "u":
        return pre / (1.0 + (1.339 * omega_l) ** 2) ** (5.0 / 6.0)
    if component in ("v", "w"):
        x2 = (2.678 * omega_l) ** 2
        return pre * (1.0 + 8.0 / 3.0 * x2) / (1.0 + x2) ** (11.0 / 6.0)
    raise ValueError(f"component must be 'u', 'v' or 'w'; got {component!r}")


def kaimal_psd(f, sigma, length, U):
    """IEC Kaimal PSD ``4 sigma^2 (L/U) / (1 + 6 f L / U)^(5/3)`` per hertz [(m/s)^2/Hz]."""
    _check_positive(sigma=sigma, length=length, U=U)
    n = np.asarray(f, dtype=float) * length / U
    return 4.0 * sigma**2 * (length / U) / (1.0 + 6.0 * n) ** (5.0 / 3.0)


def iec_length_scales(z):
    """IEC 61400-1 Kaimal integral scales ``(8.1, 2.7, 0.66) * Lambda_1``,
    ``Lambda_1 = 0.7 min(z, 60 m)`` [m]; returns an array (3, ...) for u, v, w."""
    _check_positive(z=z)
    lam = 0.7 * np.minimum(np.asarray(z, dtype=float), 60.0)
    return np.array([8.1 * lam, 2.7 * lam, 0.66 * lam])


def exp_coherence(f, r, U, length, a: float = 10.0, b: float = 0.12):
    """IEC exponential coherence ``exp(-a sqrt((f r / U)^2 + (b r / L)^2))``.

    The seed paper uses a = 10, b = 0.12 with L = L_u; IEC 61400-1 ed. 3 uses a = 12.
    ``f`` [Hz] and ``r`` [m] broadcast against each other.
    """
    _check_positive(U=U, length=length, a=a)
    if not np.isfinite(b) or b < 0:
        raise ValueError(f"coherence offset b must be finite and >= 0; got {b}")
    f = np.asarray(f, dtype=float)
    r = np.asarray(r, dtype=float)
    return np.exp(-a * r * np.sqrt((f / U) ** 2 + (b / length) ** 2))
