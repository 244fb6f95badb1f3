"""Kaimal–IEC boxes: coherence, height-varying spectra, mean profile, seeding (items 20-21)."""

import numpy as np
import pytest

from gustenv.wind import CASES, exp_coherence, iec_length_scales, kaimal, kaimal_psd, log_profile
from gustenv.wind.coherence import coherent_coefficients, separation_matrix
from gustenv.wind.synthesis import rfft_frequencies

DT, T = 0.25, 250.0


def spectra(field):
    """Fourier coefficients of the records on the plane, (3, nf, nz, ny).

    The box holds the time-reversed records along x; |X|^2 and Re(X_i X_j*) are unchanged
    by the reversal (a conjugation)."""
    out = []
    for comp in field.snapshot(0):
        x = comp.astype(np.float64)
        X = np.fft.rfft(x - x.mean(axis=-1, keepdims=True), axis=-1)[..., 1 : x.shape[-1] // 2]
        out.append(np.moveaxis(X, -1, 0))
    return np.array(out)


def test_co_coherence_of_u_matches_iec_model():
    """Seed paper eq. (3) (docs/verification.md items 20-21): co-coherence of u between point pairs
    (real part of the cross-spectrum) matches exp(-a sqrt((f r/U)^2 + (b r/L_u)^2)), a = 10,
    b = 0.12, at lateral and vertical separations; averaged over 8 seeds and bands of bins."""
    case = CASES["regular"]
    U = log_profile(10.0, case.z0, case.u_star)
    Lu = iec_length_scales(10.0)[0]
    f, df = rfft_frequencies(int(T / DT), DT)
    fields = [kaimal("regular", seed=s) for s in range(6)]
    y, z = fields[0].y, fields[0].z
    X = np.array([spectra(fld)[0] for fld in fields])          # (seed, nf, nz, ny)
    offsets = {"lateral 1 cell": (0, 1), "lateral 3 cells": (0, 3), "vertical 2 cells": (2, 0),
               "diagonal": (2, 2), "lateral 8 cells": (0, 8)}
    bands = [(0.004, 0.02), (0.02, 0.06), (0.06, 0.15), (0.15, 0.5)]
    for name, (dk, dj) in offsets.items():
        # every pair of points with this separation on the grid, seeds pooled (homogeneity)
        a = X[:, :, : X.shape[2] - dk, : X.shape[3] - dj]
        b = X[:, :, dk:, dj:]
        co = (np.real(a * np.conj(b)).sum((0, 2, 3))
              / np.sqrt((abs(a) ** 2).sum((0, 2, 3)) * (abs(b) ** 2).sum((0, 2, 3))))
        r = np.hypot(dj * (y[1] - y[0]), dk * (z[1] - z[0]))
        for lo, hi in bands:
            m = (f >= lo) & (f < hi)
            model = exp_coherence(f[m], r, U, Lu).mean()
            assert co[m].mean() == pytest.approx(model, abs=0.04), (name, lo, hi)


def test_v_and_w_incoherent_by_default():
    """IEC: only u is spatially coherent; neighbouring v and w points are uncorrelated."""
    X = spectra(kaimal("regular", seed=2))
    for comp in (1, 2):
        a, b = X[comp][:, :, :-1], X[comp][:, :, 1:]  # all lateral neighbours
        co = (np.real(a * np.conj(b)).sum((1, 2))
              / np.sqrt((abs(a) ** 2).sum((1, 2)) * (abs(b) ** 2).sum((1, 2))))
        assert abs(co.mean()) < 0.01
        assert np.abs(co).max() < 0.2


def test_coherent_coefficient_covariance_is_exact():
    """Veers' covariance H H* = C(f) reproduced by the circulant embedding, including the
    larger tori and the dense-Cholesky fallback at very long correlation lengths: sample
    covariance of 6000 draws per decay rate vs exp(-c r), 4 x 4 grid at 2 m spacing."""
    y = np.arange(4) * 2.0
    z = 1.0 + np.arange(4) * 2.0
    r = separation_matrix(y, z)
    for c in (0.5, 0.05, 1e-4):
        info = {}
        Z = coherent_coefficients(np.full(6000, c), y, z, np.random.default_rng(1), stats=info)
        Z = Z.reshape(6000, -1)
        cov = (Z.T @ np.conj(Z)) / 6000
        np.testing.assert_allclose(cov.real, np.exp(-c * r), atol=0.05)
        assert np.abs(cov.imag).max() < 0.05
        # circular: E[Z Z^T] = 0
        assert np.abs(Z.T @ Z / 6000).max() < 0.05
        if c == 1e-4:
            assert info["fallback_frequencies"] in (0, 6000)


def test_height_varying_sigma_honoured_at_every_row():
    """Veers' H = diag(sqrt(S_i)) L honours a spectrum that varies with height (where TurbSim
    and pyconturb scale inexactly): sigma_u(z) falling linearly from 1.2 to 0.2 m/s, with
    local-height Kaimal scales. Each row's variance equals its own band-limited integral
    sum_k S_z(f_k) df (docs/verification.md item 21), within 10 % averaged over 6 seeds and the row."""
    case = CASES["regular"]

    def sig(z):
        return 1.2 - 1.0 * (z - 1.5625) / (50 - 1.5625)

    acc = 0.0
    for s in range(6):
        fld = kaimal("regular", sigma_u=sig, spectrum_height="local", seed=s)
        u = fld.snapshot(0)[0].astype(np.float64)
        acc = acc + u.var(axis=-1).mean(axis=-1) / 6
    z = fld.z
    f, df = rfft_frequencies(int(T / DT), DT)
    Lz = iec_length_scales(z)[0]
    Uz = log_profile(z, case.z0, case.u_star)
    expected = np.array([kaimal_psd(f, sig(zk), Lz[k], Uz[k]).sum() * df
                         for k, zk in enumerate(z)])
    np.testing.assert_allclose(acc, expected, rtol=0.10)
    # a 36-fold variance range: the profile is not smeared
    assert acc[0] / acc[-1] > 20


def test_band_limited_variance_fraction_at_10m():
    """docs/verification.md item 21: a 250 s record at 0.25 s holds only 0.82 / 0.87 / 0.79 of
    sigma_u^2, sigma_v^2, sigma_w^2 (Kaimal at 10 m); generated records carry that fraction
    (pooled over 8 seeds and the 32 points of the row nearest 10 m, 6 %)."""
    case = CASES["regular"]
    got = np.zeros(3)
    for s in range(8):
        fld = kaimal("regular", seed=s, mean_profile=False)
        k = int(np.argmin(abs(fld.z - 10.0)))
        for c, comp in enumerate(fld.snapshot(0)):
            got[c] += comp[k].astype(np.float64).var(axis=-1).mean() / 8
    sig2 = (case.sigma_u * np.array([1.0, 0.8, 0.5])) ** 2
    np.testing.assert_allclose(got / sig2, [0.82, 0.87, 0.79], atol=0.06)


def test_mean_profile_and_frozen_box():
    """Log-law mean U(z) = (u*/kappa) ln(z/z0) per row (the fluctuations have zero mean) and
    Taylor convection at U(z_ref): velocity(p, t) = velocity(p - U t e_x, 0)."""
    fld = kaimal("severe", seed=4)
    case = CASES["severe"]
    u = fld.snapshot(0)[0].astype(np.float64)
    np.testing.assert_allclose(u.mean(axis=(1, 2)), log_profile(fld.z, case.z0, case.u_star),
                               rtol=1e-5)
    U = fld.frozen_velocity[0]
    assert U == pytest.approx(log_profile(10.0, case.z0, case.u_star))
    p = np.array([[10.0, 3.0, 9.0], [-200.0, -20.0, 2.0]])
    np.testing.assert_allclose(fld.velocity(p, 12.5), fld.velocity(p - [U * 12.5, 0, 0], 0.0),
                               atol=1e-5)


def test_seed_reproducibility_and_options():
    """Same seed: bit-identical (all three components coherent); different seeds differ."""
    a = kaimal(seed=9, coherence="uvw").snapshot(0)
    b = kaimal(seed=9, coherence="uvw").snapshot(0)
    c = kaimal(seed=10, coherence="uvw").snapshot(0)
    for i in range(3):
        np.testing.assert_array_equal(a[i], b[i])
        assert not np.allclose(a[i], c[i])


@pytest.mark.parametrize("kwargs, match", [
    (dict(coherence="ux"), "coherence"),
    (dict(spectrum_height="hub"), "spectrum_height"),
    (dict(y=np.linspace(-5, 5, 4), z=np.linspace(0.0, 10, 4)), "z0"),
    (dict(y=np.linspace(-5, 5, 4)), "both"),
    (dict(sigma_u=-1.0), "sigma_u"),
    (dict(duration=0.1), "duration"),
])
def test_bad_input(kwargs, match):
    """Clear ValueError naming the offending value."""
    with pytest.raises(ValueError, match=match):
        kaimal("regular", **kwargs)
