"""Spectra, length scales and coherence against their published definitions."""

import numpy as np
import pytest
from scipy.integrate import quad

from gustenv.wind import exp_coherence, iec_length_scales, kaimal_psd, mil_hdbk_1797, von_karman_psd


def test_mil_hdbk_1797_at_10m():
    """docs/verification.md item 19: at h = 10 m (32.81 ft) L_u = 2 L_v = 67.37 m, L_w = 5.00 m,
    sigma_u/sigma_w = 1/(0.177 + 0.000823 h)^0.4 = 1.8886."""
    (Lu, Lv, Lw), ratio = mil_hdbk_1797(10.0)
    assert Lu == pytest.approx(67.37, abs=0.01)
    assert Lv == pytest.approx(Lu / 2)
    assert Lw == pytest.approx(5.00, abs=1e-12)
    assert ratio == pytest.approx(1.8886, abs=1e-4)


@pytest.mark.parametrize("comp, L", [("u", 67.37), ("v", 33.68), ("w", 5.0)])
def test_von_karman_psd_integrates_to_variance(comp, L):
    """docs/verification.md item 19: the per-hertz von Kármán PSD integrates to sigma^2 over f; the
    seed paper's expression (2 pi times smaller) integrates to sigma^2 over omega."""
    sigma, U = 0.58, 5.41
    total, _ = quad(lambda f: von_karman_psd(f, sigma, L, U, comp), 0, np.inf, limit=500)
    assert total == pytest.approx(sigma**2, rel=1e-3)
    paper_over_f, _ = quad(lambda f: von_karman_psd(f, sigma, L, U, comp) / (2 * np.pi), 0,
                           np.inf, limit=500)
    assert paper_over_f == pytest.approx(sigma**2 / (2 * np.pi), rel=1e-3)


def test_von_karman_high_frequency_slope():
    """Kolmogorov inertial range: the von Kármán PSD falls as f^(-5/3) at high frequency."""
    f = np.array([50.0, 100.0])
    for comp in "uvw":
        s = von_karman_psd(f, 1.0, 10.0, 5.0, comp)
        assert np.log(s[1] / s[0]) / np.log(2) == pytest.approx(-5 / 3, abs=2e-3)


def test_kaimal_psd_and_iec_scales():
    """docs/verification.md item 20 (IEC 61400-1): Kaimal integrates to sigma^2; L_k = 8.1, 2.7, 0.66
    Lambda_1 with Lambda_1 = 0.7 min(z, 60 m) -> 56.7, 18.9, 4.62 m at z = 10 m."""
    L = iec_length_scales(10.0)
    np.testing.assert_allclose(L, [56.7, 18.9, 4.62], rtol=1e-12)
    np.testing.assert_allclose(iec_length_scales(100.0), [8.1 * 42, 2.7 * 42, 0.66 * 42])
    total, _ = quad(lambda f: kaimal_psd(f, 0.7, 56.7, 5.4), 0, np.inf, limit=500)
    assert total == pytest.approx(0.49, rel=1e-3)


def test_exp_coherence_formula():
    """Seed paper eq. (3): coh = exp(-a sqrt((f r/U)^2 + (b r/L_u)^2)), a = 10, b = 0.12."""
    f, r, U, L = 0.1, 5.0, 5.41, 56.7
    expected = np.exp(-10 * np.sqrt((f * r / U) ** 2 + (0.12 * r / L) ** 2))
    assert exp_coherence(f, r, U, L) == pytest.approx(expected, rel=1e-14)
    assert exp_coherence(0.3, 0.0, U, L) == 1.0
    assert exp_coherence(f, r, U, L, a=12.0) < exp_coherence(f, r, U, L)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan])
def test_bad_spectral_parameters(bad):
    """Bad input raises ValueError naming the parameter."""
    with pytest.raises(ValueError, match="sigma"):
        von_karman_psd(1.0, bad, 10.0, 5.0, "u")
    with pytest.raises(ValueError, match="h"):
        mil_hdbk_1797(bad)
    with pytest.raises(ValueError, match="component"):
        von_karman_psd(1.0, 1.0, 10.0, 5.0, "x")
