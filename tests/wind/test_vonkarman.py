"""1D von Kármán boxes: spectra, variance, Gaussianity, frozen convection, seeding."""

import numpy as np
import pytest
from scipy import signal, stats

from gustenv.wind import CASES, mil_hdbk_1797, von_karman, von_karman_psd
from gustenv.wind.synthesis import rfft_frequencies


def record(field, comp, dt):
    """The record seen at the fixed point (0, 0, 10) m, sampled every dt."""
    U = field.frozen_velocity[0]
    n = field.shape[-1]
    x = -U * dt * np.arange(n)
    pts = np.column_stack([x, np.zeros(n), np.full(n, 10.0)])
    return field.velocity(pts, 0.0)[:, "uvw".index(comp)]


def test_variance_equals_band_limited_integral():
    """docs/verification.md item 21: a random-phase record holds exactly the band-limited integral
    sum_k S(f_k) df of the target spectrum (regular case, MIL-HDBK-1797 at 10 m)."""
    dt, T = 0.05, 250.0
    field = von_karman("regular", duration=T, dt=dt, seed=3)
    (Lu, Lv, Lw), ratio = mil_hdbk_1797(10.0)
    su = CASES["regular"].sigma_u
    U = CASES["regular"].U10
    f, df = rfft_frequencies(int(T / dt), dt)
    for comp, sig, L in (("u", su, Lu), ("v", su, Lv), ("w", su / ratio, Lw)):
        expected = np.sum(von_karman_psd(f, sig, L, U, comp)) * df
        assert record(field, comp, dt).var() == pytest.approx(expected, rel=1e-5)
    assert record(field, "u", dt).mean() == pytest.approx(U, abs=1e-5)


def test_welch_psd_matches_analytic_per_octave():
    """Welch PSD of generated records vs the von Kármán spectra (seed paper eqs. 1-2 per hertz),
    band powers per octave within 6 %, averaged over 6 seeds."""
    dt, T = 0.05, 250.0
    (Lu, Lv, Lw), ratio = mil_hdbk_1797(10.0)
    su, U = 0.6, 5.0
    sig = {"u": su, "v": su, "w": su / ratio}
    L = {"u": Lu, "v": Lv, "w": Lw}
    acc = {c: 0.0 for c in "uvw"}
    for seed in range(6):
        field = von_karman("regular", sigma_u=su, mean_wind=U, duration=T, dt=dt, seed=seed)
        for c in "uvw":
            f, p = signal.welch(record(field, c, dt), fs=1 / dt, nperseg=1000)
            acc[c] = acc[c] + p / 6
    edges = 0.08 * 2.0 ** np.arange(7)  # 0.08 ... 5.12 Hz
    for c in "uvw":
        target = von_karman_psd(f, sig[c], L[c], U, c)
        for lo, hi in zip(edges[:-1], edges[1:]):
            band = (f >= lo) & (f < hi)
            assert acc[c][band].sum() == pytest.approx(target[band].sum(), rel=0.06), (c, lo)


def test_gaussian_statistics():
    """Synthesised turbulence is Gaussian: skewness ~ 0 and kurtosis ~ 3 (pooled seeds)."""
    w = np.concatenate([record(von_karman("severe", dt=0.05, seed=s), "w", 0.05)
                        for s in range(4)])
    assert abs(stats.skew(w)) < 0.1
    assert stats.kurtosis(w, fisher=False) == pytest.approx(3.0, abs=0.15)


def test_uniform_across_span_and_frozen():
    """Perfect spanwise coherence (uniform in y, z) and Taylor convection at U_ref:
    velocity(p, t) = velocity(p - U t e_x, 0)."""
    field = von_karman("mild", seed=11)
    U = field.frozen_velocity[0]
    assert U == pytest.approx(CASES["mild"].U10)
    rng = np.random.default_rng(0)
    p = rng.uniform([-500, -30, 1], [500, 30, 40], (200, 3))
    q = p.copy()
    q[:, 1:] = rng.uniform([-30, 1], [30, 40], (200, 2))
    np.testing.assert_array_equal(field.velocity(p, 0.0), field.velocity(q, 0.0))
    t = 7.3
    shifted = p - np.array([U * t, 0, 0])
    np.testing.assert_allclose(field.velocity(p, t), field.velocity(shifted, 0.0), atol=1e-5)


def test_seed_reproducibility():
    """Same seed: bit-identical field; different seeds: different fields."""
    pts = np.array([[3.0, 0.0, 10.0], [-40.0, 2.0, 9.0]])
    a = von_karman(seed=5).velocity(pts, 1.0)
    b = von_karman(seed=5).velocity(pts, 1.0)
    c = von_karman(seed=6).velocity(pts, 1.0)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    g = von_karman(seed=np.random.default_rng(5)).velocity(pts, 1.0)
    np.testing.assert_array_equal(a, g)


def test_bad_input():
    """Clear errors naming the value."""
    with pytest.raises(ValueError, match="case"):
        von_karman("stormy")
    with pytest.raises(ValueError, match="duration"):
        von_karman(duration=-1.0)
    with pytest.raises(ValueError, match="dt"):
        von_karman(dt=0.0)
