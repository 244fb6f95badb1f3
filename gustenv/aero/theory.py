"""Two-dimensional unsteady thin-aerofoil theory: the references the UVLM is verified against.

Flat plate of semichord b in a stream U, density ρ; positions along the chord in semichords from
mid-chord (−1 leading edge, +1 trailing edge); plunge h positive *down*, pitch α positive nose
up, lift positive up, pitching moment positive nose up; k = ω b / U, s = U t / b.

* Theodorsen (1935, NACA Report 496): lift and moment for harmonic plunge and pitch about an
  axis at ``a``, circulatory part with C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k)), non-circulatory
  (apparent-mass) part in closed form (Bisplinghoff, Ashley & Halfman 1955, eqs. 5-308/5-309).
* Wagner (1925): the circulatory lift after a step in α acts at the quarter chord; the
  non-circulatory impulse at mid-chord (R. T. Jones' approximation
  φ(s) ≈ 1 − 0.165 e^(−0.0455 s) − 0.335 e^(−0.3 s)).
* Küssner / von Kármán & Sears (1938): the lift of a sharp-edged gust acts at the quarter chord
  throughout the penetration.
"""

from __future__ import annotations

import numpy as np
from scipy.special import hankel2

__all__ = ["theodorsen_function", "theodorsen_loads", "wagner_jones"]


def theodorsen_function(k) -> np.ndarray:
    """Theodorsen's C(k) for reduced frequencies ``k`` > 0 (scalar or array), complex."""
    k = np.asarray(k, dtype=float)
    if np.any(~np.isfinite(k)) or np.any(k <= 0):
        raise ValueError(f"reduced frequency k must be finite and > 0; got {k}")
    h1, h0 = hankel2(1, k), hankel2(0, k)
    return h1 / (h1 + 1j * h0)


def theodorsen_loads(k: float, *, plunge: complex = 0.0, pitch: complex = 0.0, a: float = 0.0,
                     about: float | None = None, b: float = 1.0, U: float = 1.0,
                     rho: float = 1.0) -> tuple:
    """Complex amplitudes of lift and pitching moment per unit span for harmonic motion.

    Motion ``h = Re(plunge e^{iωt})`` [m] (down) and ``α = Re(pitch e^{iωt})`` [rad] (nose up)
    about the axis at ``a`` [semichords from mid-chord], ω = k U / b.

    Returns
    -------
    lift, moment : complex
        Lift [N/m] (up) and moment [N m/m] (nose up) about the point ``about`` (semichords from
        mid-chord; default the pitch axis ``a``), each as ``(total, non-circulatory)``.
    """
    if not np.isfinite(a) or abs(a) > 1:
        raise ValueError(f"pitch axis a must be in [-1, 1] semichords; got {a}")
    if about is not None and (not np.isfinite(about) or abs(about) > 1):
        raise ValueError(f"moment point must be in [-1, 1] semichords; got {about}")
    for name, v in (("b", b), ("U", U), ("rho", rho)):
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be finite and > 0; got {v}")
    c = complex(theodorsen_function(k))
    w = k * U / b
    hd, hdd = 1j * w * plunge, -w * w * plunge
    al, ad, add = pitch, 1j * w * pitch, -w * w * pitch
    q = hd + U * al + b * (0.5 - a) * ad                  # downwash at the 3/4 chord
    lift_nc = np.pi * rho * b * b * (hdd + U * ad - b * a * add)
    lift = lift_nc + 2 * np.pi * rho * U * b * c * q
    mom_nc = np.pi * rho * b * b * (b * a * hdd - U * b * (0.5 - a) * ad
                                    - b * b * (0.125 + a * a) * add)
    mom = mom_nc + 2 * np.pi * rho * U * b * b * (a + 0.5) * c * q
    e = a if about is None else float(about)
    # a lift ahead of the moment point pitches the nose up
    mom = mom + lift * b * (e - a)
    mom_nc = mom_nc + lift_nc * b * (e - a)
    return (complex(lift), complex(lift_nc)), (complex(mom), complex(mom_nc))


def wagner_jones(s) -> np.ndarray:
    """R. T. Jones' approximation of Wagner's function φ(s), s ≥ 0 semichords travelled."""
    s = np.asarray(s, dtype=float)
    if np.any(~np.isfinite(s)) or np.any(s < 0):
        raise ValueError(f"s must be finite and >= 0; got {s}")
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)
