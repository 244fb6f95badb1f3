"""Mann uniform-shear turbulence: the tensor, its spectra and FFT boxes (gustenv.wind.mann).

References: docs/verification.md items 22-24 (Mann 1994 closed forms, IEC 61400-1 annex C,
box statistics); Mann.rs (PyPI ``mannrs``, a [dev] dependency) for the tensor, the one-point
spectra and box statistics.
"""

import numpy as np
import pytest

from gustenv.wind import CASES, GridField, open_field
from gustenv.wind.mann import MIN_LENGTH_X, _complex_white_noise, mann
from gustenv.wind.mann_model import (MannParameters, iec_mann_parameters, isotropic_variance,
                                      mann_coherence, mann_spectra, mann_tensor,
                                      mann_variances)

L_IEC = 5.6          # IEC annex C at 10 m: 0.8 * 0.7 * 10 m
P = MannParameters(L_IEC, 3.9, 1.0)


def test_tensor_matches_mannrs():
    """Phi_ij(k) equals Mann.rs' sheared tensor (float32) at wavevectors of every octant,
    including k1 = 0 and k2 = 0 (Mann 1994 eqs. 3.13-3.16; docs/verification.md item 22)."""
    mannrs = pytest.importorskip("mannrs")
    rng = np.random.default_rng(3)
    ks = np.concatenate([rng.normal(0, 0.5, (40, 3)), [[0.0, 0.3, -0.2], [0.05, 0.0, -0.3],
                                                     [2.0, -1.0, 3.0], [1e-3, 2e-3, -5e-3]]])
    for gamma in (0.0, 3.9):
        p = MannParameters(L_IEC, gamma, 1.0)
        ours = mann_tensor(ks, p)
        for k, phi in zip(ks, ours):
            ref = mannrs.mannrs.sheared_f32(k.astype(np.float32), 1.0, L_IEC, gamma)
            assert np.max(np.abs(phi - ref)) <= 1e-4 * np.max(np.abs(ref)) + 1e-12


def test_isotropic_spectra_closed_form():
    """Gamma = 0 is von Kármán isotropic turbulence: F_11 = (9/55) ae L^(5/3) / (1 + (k1 L)^2)^(5/6),
    F_22 = F_33 = (3/110) ae L^(5/3) (3 + 8 (k1 L)^2) / (1 + (k1 L)^2)^(11/6), F_13 = 0
    (Mann 1994 eq. 2.7-2.8; docs/verification.md item 22); the quadrature to 1e-4."""
    p = MannParameters(L_IEC, 0.0, 2.0)
    k1 = np.logspace(-3, 0.5, 7)
    x = (k1 * p.L) ** 2
    f11 = 9.0 / 55.0 * 2.0 * p.L ** (5 / 3) / (1 + x) ** (5 / 6)
    f22 = 3.0 / 110.0 * 2.0 * p.L ** (5 / 3) * (3 + 8 * x) / (1 + x) ** (11 / 6)
    fu, fv, fw, fuw = mann_spectra(k1, p)
    np.testing.assert_allclose(fu, f11, rtol=1e-4)
    np.testing.assert_allclose(fv, f22, rtol=1e-4)
    np.testing.assert_allclose(fw, f22, rtol=1e-4)
    assert np.all(np.abs(fuw) < 1e-6 * f11)


def test_sheared_spectra_match_mannrs():
    """F_uu, F_vv, F_ww, F_uw of the sheared tensor agree with Mann.rs' ``mann_spectra`` to 1.5 %
    (Mann.rs' own quadrature sits 0.4-1.1 % above our converged one)."""
    mannrs = pytest.importorskip("mannrs")
    k1 = np.logspace(-3, 0.5, 6)
    ours = mann_spectra(k1, P)
    ref = mannrs.mann_spectra(k1, 1.0, L_IEC, 3.9)
    for a, b in zip(ours, ref):
        np.testing.assert_allclose(a, b, rtol=1.5e-2)


def test_iec_annex_c_parameters():
    """IEC 61400-1 annex C: L = 0.8 Lambda_1 (Lambda_1 = 0.7 min(z, 60 m)), Gamma = 3.9, and
    sigma_iso = 0.55 sigma_1 of the sheared model (docs/verification.md item 22: the model gives
    0.556); alpha eps^(2/3) = 1.4526 sigma_iso^2 L^(-2/3)."""
    assert iec_mann_parameters(10.0).L == pytest.approx(5.6)
    assert iec_mann_parameters(100.0).L == pytest.approx(33.6)
    assert iec_mann_parameters(10.0).gamma == 3.9
    cov = mann_variances(P)
    ratio = np.sqrt(isotropic_variance(P) / cov[0, 0])
    assert ratio == pytest.approx(0.55, rel=0.02)
    p = iec_mann_parameters(10.0, sigma_u=1.0)
    assert p.alpha_eps == pytest.approx(55 / 18 * 0.4754 * 0.55**2 * 5.6 ** (-2 / 3), rel=1e-3)


def test_box_expected_spectra_small_box():
    """The sub-grid cell integration (Mann 1998 section 4) gives a 32 m (5.7 L) periodic
    y-z box the model's one-point spectra: expected F_uu, F_vv, F_ww, F_uw within 2 % for
    k1 L <= 0.7 (the plain midpoint sum misses 70 % of F_uu at k1 L = 0.07 and multiplies F_ww
    by 9; docs/verification.md item 23)."""
    st = {}
    mann("regular", alpha_eps=1.0, shape=(512, 32, 32), spacing=(1.0, 1.0, 1.0), seed=0,
         periodic=(True, True, True), stats=st)
    k1, *f = st["spectra"]
    sel = k1 * L_IEC <= 0.7
    ref = mann_spectra(k1[sel][::4], P)
    for a, b in zip(f, ref):
        np.testing.assert_allclose(a[sel][::4], b, rtol=0.02)


@pytest.fixture(scope="module")
def box_statistics():
    """Spectra, span-wise co-spectra and covariances of 6 seeds of a 4096 x 32 x 32 periodic
    box at 2 x 1 x 1 m spacing, L = 5.6 m, Gamma = 3.9, alpha eps^(2/3) = 1."""
    nx, ny, nz, dx = 4096, 32, 32, 2.0
    dk = 2 * np.pi / (nx * dx)
    nb = nx // 2
    spec = np.zeros((4, nb))
    co = np.zeros((2, nb))
    ratios = []
    for seed in range(6):
        st = {}
        f = mann("regular", alpha_eps=1.0, shape=(nx, ny, nz), spacing=(dx, 1.0, 1.0), seed=seed,
                 periodic=(True, True, True), mean_profile=False, stats=st)
        u, v, w = (a.astype(np.float64) for a in f.snapshot(0))
        u -= f.attrs["U_ref"]
        c = [np.fft.rfft(a, axis=-1)[..., :nb] / nx for a in (u, v, w)]
        spec[0] += np.mean(np.abs(c[0]) ** 2, axis=(0, 1)) / dk
        spec[1] += np.mean(np.abs(c[1]) ** 2, axis=(0, 1)) / dk
        spec[2] += np.mean(np.abs(c[2]) ** 2, axis=(0, 1)) / dk
        spec[3] += np.mean((c[0] * np.conj(c[2])).real, axis=(0, 1)) / dk
        for i, d in enumerate((3, 6)):
            co[i] += np.mean((c[0] * np.conj(np.roll(c[0], -d, axis=1))).real, axis=(0, 1)) / dk
        cov = np.cov(np.stack([u.ravel(), v.ravel(), w.ravel()]))
        ratios.append((np.sqrt(cov[1, 1] / cov[0, 0]), np.sqrt(cov[2, 2] / cov[0, 0]),
                       cov[0, 2] / np.sqrt(cov[0, 0] * cov[2, 2])))
    k1 = np.arange(nb) * dk
    return dict(k1=k1, spec=spec / 6, co=co / 6, ratios=np.mean(ratios, axis=0),
                expected=st["cov"])


def _bands(k1):
    edges = np.array([0.1, 0.2, 0.4, 0.8, 1.6]) / L_IEC
    return [(k1 >= lo) & (k1 < hi) for lo, hi in zip(edges[:-1], edges[1:])]


def _model_band(k1, fn):
    """Band average of a model function, evaluated at <= 12 of the band's bins."""
    step = max(1, k1.size // 12)
    return np.mean(fn(k1[step // 2::step]), axis=-1)


def test_box_one_point_spectra(box_statistics):
    """Measured F_uu, F_vv, F_ww and F_uw of the boxes (6 seeds) within 10 % of Mann's
    analytical spectra in each octave band of k1 L from 0.1 to 1.6 (docs/verification.md
    item 24)."""
    k1, spec = box_statistics["k1"], box_statistics["spec"]
    for sel in _bands(k1):
        ref = _model_band(k1[sel], lambda k: np.stack(mann_spectra(k, P)))
        for i in range(4):
            assert spec[i, sel].mean() == pytest.approx(ref[i], rel=0.10), (i, k1[sel][0])


def test_box_sigma_ratios_and_uw_correlation(box_statistics):
    """sigma_v/sigma_u, sigma_w/sigma_u and rho_uw of the boxes (6 seeds) within 4 % of the
    model's values for this box (its expected covariance from the tensor on the box's grid:
    0.684, 0.463, -0.551 for 8192 m x 32 m x 32 m at 2 x 1 x 1 m, L = 5.6 m, Gamma = 3.9;
    Mann.rs' boxes give -0.51 to -0.54). The unbounded model has 0.712, 0.518, -0.465: a box
    misses large-scale u and (at finite resolution) small-scale w, so |rho_uw| is larger
    (docs/verification.md item 24)."""
    e = box_statistics["expected"]
    model = (np.sqrt(e[1, 1] / e[0, 0]), np.sqrt(e[2, 2] / e[0, 0]),
             e[0, 2] / np.sqrt(e[0, 0] * e[2, 2]))
    np.testing.assert_allclose(box_statistics["ratios"], model, rtol=0.04)
    np.testing.assert_allclose(model, (0.684, 0.463, -0.551), atol=0.003)
    inf = mann_variances(P)
    unbounded = (np.sqrt(inf[1, 1] / inf[0, 0]), np.sqrt(inf[2, 2] / inf[0, 0]),
                 inf[0, 2] / np.sqrt(inf[0, 0] * inf[2, 2]))
    np.testing.assert_allclose(unbounded, (0.712, 0.518, -0.465), atol=0.003)


def test_box_span_coherence(box_statistics):
    """Co-coherence of u across the span at dy = 3 m and 6 m (about L/2 and L) within 0.08 of
    the model's in each octave band (docs/verification.md item 24)."""
    k1, spec, co = box_statistics["k1"], box_statistics["spec"], box_statistics["co"]
    for sel in _bands(k1):
        fu = _model_band(k1[sel], lambda k: mann_spectra(k, P)[0])
        for i, dy in enumerate((3.0, 6.0)):
            model = _model_band(k1[sel], lambda k: mann_coherence(k, dy, P)
                                * mann_spectra(k, P)[0]) / fu
            assert co[i, sel].mean() / spec[0, sel].mean() == pytest.approx(model, abs=0.08)


def test_case_scaling_frame_and_file(tmp_path):
    """alpha_eps=None scales the box's expected sigma_u to TI * U10 of the case (regular:
    0.1074 * 5.41 m/s); the box is frozen at the log-law U(10 m) along +x, periodic in x,
    bit-identical for a seed, and saves to / opens from the gustenv.wind format."""
    c = CASES["regular"]
    st = {}
    f = mann("regular", shape=(256, 8, 8), spacing=(1.0, 2.0, 2.0), seed=5, stats=st)
    assert np.sqrt(st["cov"][0, 0]) == pytest.approx(c.sigma_u, rel=1e-9)
    assert isinstance(f, GridField) and f.source == "mann"
    assert f.periodic == (True, False, False)
    np.testing.assert_allclose(f.frozen_velocity, [c.mean_wind(10.0), 0.0, 0.0])
    g = mann("regular", shape=(256, 8, 8), spacing=(1.0, 2.0, 2.0), seed=5)
    for a, b in zip(f.snapshot(0), g.snapshot(0)):
        assert np.array_equal(a, b)
    h = open_field(f.save(tmp_path / "m.h5"))
    pts = np.array([[3.3, 1.0, 5.0], [100.0, -2.0, 9.0]])
    np.testing.assert_array_equal(h.velocity(pts, 2.0), f.velocity(pts, 2.0))
    assert h.attrs["gamma"] == 3.9


def test_realised_sigma_matches_case():
    """Seed-averaged realised sigma_u of 4 default-grid-sized boxes (1024 x 16 x 16 at
    1 x 3.2 x 3.2 m, aperiodic y, z) within 5 % of TI * U10 (docs/verification.md item 24)."""
    sig = []
    for seed in range(4):
        f = mann("mild", shape=(1024, 16, 16), spacing=(1.0, 3.2, 3.2), seed=seed,
                 mean_profile=False)
        sig.append(np.std(f.snapshot(0)[0].astype(np.float64)))
    assert np.mean(sig) == pytest.approx(CASES["mild"].sigma_u, rel=0.05)


@pytest.mark.parametrize("kwargs, match", [
    (dict(L=0.0), "L must be finite and > 0 m; got 0.0"),
    (dict(L=-2.0), "L must be finite and > 0 m; got -2.0"),
    (dict(gamma=-0.1), "gamma must be finite and >= 0; got -0.1"),
    (dict(alpha_eps=0.0), "alpha_eps .* > 0 .*got 0.0"),
    (dict(shape=(64, 8, 8)), rf"32 m long in x .* at least {MIN_LENGTH_X:g} L = 44.8 m"),
    (dict(shape=(256, 2, 8)), "ny must be an integer >= 4"),
    (dict(spacing=(1.0, 0.0, 1.0)), "dy must be finite and > 0"),
    (dict(z_bottom=-1.0), "above z0"),
])
def test_bad_input(kwargs, match):
    """Bad parameters raise ValueError naming the value and the valid range; the short box:
    64 m < 8 L = 44.8 m is fine, so 64 x 0.5 m = 32 m is not."""
    base = dict(shape=(256, 8, 8), spacing=(1.0, 2.0, 2.0), seed=0)
    if "shape" in kwargs and kwargs["shape"][0] == 64:
        base["spacing"] = (0.5, 2.0, 2.0)
    base.update(kwargs)
    with pytest.raises(ValueError, match=match):
        mann("regular", **base)


@pytest.mark.slow
def test_box_statistics_match_mannrs_boxes():
    """Same box as Mann.rs' default (1024 x 32 x 32 at 1 m, aperiodic y and z, L = 5.6 m,
    Gamma = 3.9): sigma_v/sigma_u, sigma_w/sigma_u and rho_uw averaged over 4 seeds of
    Mann.rs' boxes and of ours agree within 8 % (one box's sigma_v/sigma_u scatters by 0.06,
    so two 4-seed means differ by ~0.045 at one sigma; measured: 0.706 vs 0.746, 0.499 vs
    0.518, -0.541 vs -0.527), and ours with our box's expected values (0.710, 0.496, -0.534)
    within 3 % (docs/verification.md item 24)."""
    mannrs = pytest.importorskip("mannrs")

    def ratios(u, v, w):
        cov = np.cov(np.stack([u.ravel(), v.ravel(), w.ravel()]).astype(np.float64))
        return (np.sqrt(cov[1, 1] / cov[0, 0]), np.sqrt(cov[2, 2] / cov[0, 0]),
                cov[0, 2] / np.sqrt(cov[0, 0] * cov[2, 2]))

    st = mannrs.Stencil(L=L_IEC, gamma=3.9, Lx=1024.0, Ly=32.0, Lz=32.0, Nx=1024, Ny=32,
                        Nz=32).build(parallel=False)
    theirs, ours = [], []
    for seed in range(4):
        wf = st.turbulence(1.0, seed, parallel=False)
        theirs.append(ratios(wf.U, wf.V, wf.W))
        stats = {}
        f = mann("regular", alpha_eps=1.0, shape=(1024, 32, 32), spacing=(1.0, 1.0, 1.0),
                 seed=seed, mean_profile=False, stats=stats)
        ours.append(ratios(*f.snapshot(0)))
    e = stats["cov"]
    expected = (np.sqrt(e[1, 1] / e[0, 0]), np.sqrt(e[2, 2] / e[0, 0]),
                e[0, 2] / np.sqrt(e[0, 0] * e[2, 2]))
    np.testing.assert_allclose(np.mean(ours, axis=0), np.mean(theirs, axis=0), rtol=0.08)
    np.testing.assert_allclose(np.mean(ours, axis=0), expected, rtol=0.03)


def test_complex_white_noise_is_standard_normal():
    """The Box-Muller noise of the boxes: 2 x 300,000 float32 numbers with mean 0, variance 1
    and kurtosis 3 of the standard normal (to 5 standard errors: sqrt(1/N), sqrt(2/N),
    sqrt(24/N)), real and imaginary parts uncorrelated, and the Kolmogorov-Smirnov distance
    to the normal CDF below its 1 % critical value 1.63 / sqrt(N) (Box & Muller 1958: the
    transform is exact)."""
    from scipy import stats

    out = np.empty((2, 300_000), dtype=np.float32)
    _complex_white_noise(np.random.default_rng(3), out)
    x = out.astype(float)
    n = x.size
    assert abs(x.mean()) < 5 * np.sqrt(1 / n)
    assert abs(x.var() - 1.0) < 5 * np.sqrt(2 / n)
    assert abs(stats.kurtosis(x.ravel(), fisher=False) - 3.0) < 5 * np.sqrt(24 / n)
    assert abs(np.corrcoef(x[0], x[1])[0, 1]) < 5 / np.sqrt(x.shape[1])
    assert stats.kstest(x.ravel(), "norm").statistic < 1.63 / np.sqrt(n)
    with pytest.raises(ValueError, match="float32 with a leading axis of 2; got float64"):
        _complex_white_noise(np.random.default_rng(0), np.empty((2, 10)))
