"""ERA / balanced truncation on systems with known answers (docs/verification.md item 34;
no flight solver involved)."""

import numpy as np
import pytest
import scipy.signal as ss

from gustenv.errors import ModelOrderError, UnstableModelError
from gustenv.linear import era, order_for_bound
from gustenv.linear.realisation import balanced_truncation
from gustenv.linear.identification import mirror_matrix
from gustenv.linear.model import LinearModel, augment_kinematics

DT = 0.025


def _system(seed=0, slow=0.05):
    """A stable 8-state, 2-input, 3-output system: four damped modes of 0.16-0.5 Hz and
    decay rates ``slow``-8 1/s, discretised with a zero-order hold at DT."""
    rng = np.random.default_rng(seed)
    lam = np.array([-slow, -0.3, -1.0, -2.0, -5.0, -8.0, -0.1, -0.7])
    lam = np.maximum(lam, -8.0) if slow <= 0.1 else np.minimum(lam, -slow)
    off = np.array([1.0, 0.0, 2.0, 0.0, 3.0, 0.0, 0.5])
    Ac = np.diag(lam) + np.diag(off, 1) - np.diag(off, -1)
    A, B, C, _, _ = ss.cont2discrete((Ac, rng.normal(size=(8, 2)), rng.normal(size=(3, 8)),
                                      np.zeros((3, 2))), DT)
    return A, B, C


def _markov(A, B, C, n):
    Y = np.zeros((n + 1, C.shape[0], B.shape[1]))
    x = B.copy()
    for k in range(1, n + 1):
        Y[k] = C @ x
        x = A @ x
    return Y


def test_era_recovers_a_known_system():
    """ERA is exact for noise-free Markov parameters of a finite-order system whose Hankel
    matrix has full rank n (Juang & Pappa 1985; Kung 1978): same eigenvalues, same impulse
    response; the automatic order is that rank."""
    A, B, C = _system()
    Y = _markov(A, B, C, 2400)
    r = era(Y, rtol=1e-9)
    assert r.A.shape == (8, 8)
    z_true = np.sort_complex(np.linalg.eigvals(A))
    z_era = np.sort_complex(np.linalg.eigvals(r.A))
    assert np.allclose(z_era, z_true, atol=1e-9)
    Y2 = _markov(r.A, r.B, r.C, 2400)
    assert np.abs(Y2 - Y).max() < 1e-9 * np.abs(Y).max()


def test_truncation_error_within_the_hankel_bound():
    """Balanced truncation: ||G - G_n||_inf <= 2 sum_(i>n) sigma_i (Glover 1984), checked on
    a frequency grid up to Nyquist for orders 1, 3, 5, 7 (unit input and output scales), both
    for square-root balanced truncation and for ERA on consecutive lags long enough for the
    finite-horizon Gramians to have converged (slowest decay 1 1/s, 7.5 s of lags)."""
    A, B, C = _system(1, slow=1.0)
    Y = _markov(A, B, C, 602)
    w = np.linspace(0.0, np.pi, 300)
    z = np.exp(1j * w)

    def freq(A, B, C):
        eye = np.eye(A.shape[0])
        return np.array([C @ np.linalg.solve(zi * eye - A, B) for zi in z])

    G = freq(A, B, C)
    lags = dict(row_lags=np.arange(300), col_lags=np.arange(300))
    sig = era(Y, input_scale=np.ones(2), output_scale=np.ones(3), order=8,
              **lags).hankel_singular_values
    bt_sig = balanced_truncation(A, B, C, order=8).hankel_singular_values
    assert np.allclose(sig[:8], bt_sig, rtol=1e-4)
    for n in (1, 3, 5, 7):
        for r in (era(Y, input_scale=np.ones(2), output_scale=np.ones(3), order=n,
                      check_stable=False, **lags),
                  balanced_truncation(A, B, C, order=n)):
            err = max(np.linalg.norm(g, 2) for g in G - freq(r.A, r.B, r.C))
            assert err <= 2 * sig[n:8].sum() * (1 + 1e-6)
            assert r.error_bound == pytest.approx(2 * sig[n:8].sum(), rel=1e-4, abs=1e-9)
    n = order_for_bound(sig[:8], 0.05)
    assert 2 * sig[n:8].sum() <= 0.05 * sig[0] < 2 * sig[n - 1:8].sum()


def test_order_beyond_the_full_model_raises():
    """Asking for more states than the Hankel matrix's rank (8) names the excess."""
    A, B, C = _system()
    Y = _markov(A, B, C, 600)
    with pytest.raises(ModelOrderError, match=r"outside 1\.\.8.*exceeds it by 4"):
        era(Y, order=12)
    with pytest.raises(ModelOrderError):
        era(Y, order=0)


def test_unstable_model_raises_with_its_growth():
    """A realisation with |z| > 1 raises, naming the eigenvalue and the excess over 1."""
    A, B, C = _system()
    A = A.copy()
    A[0, 0] += 0.02                      # pushes one mode outside the unit circle
    assert np.abs(np.linalg.eigvals(A)).max() > 1
    Y = _markov(A, B, C, 400)
    with pytest.raises(UnstableModelError, match="exceeds 1 by") as err:
        era(Y, dt=DT)
    assert np.all(np.abs(err.value.eigenvalues) > 1)
    r = era(Y, check_stable=False)
    assert np.abs(np.linalg.eigvals(r.A)).max() > 1


def test_kinematic_integrators_are_trapezoidal():
    """The appended integrators give z_k = dt * (v_0/2 + v_1 + ... + v_(k-1) + v_k/2) for
    the rate output v of the balanced part (the trapezoidal rule, exact for a linear v)."""
    from gustenv.linear.channels import KINEMATIC, OUTPUTS

    n = 3
    rng = np.random.default_rng(2)
    A = np.diag([0.9, 0.95, 0.99])
    B = rng.normal(size=(n, 2))
    C = rng.normal(size=(len(OUTPUTS), n))
    A2, B2, C2, names = augment_kinematics(A, B, C, OUTPUTS, DT)
    lin = LinearModel(A2, B2, C2, np.zeros((len(names), 2)), DT, ("elevator", "gust_up"),
                      names, {"aero_order": n, "airspeed": 10.0, "lead_distance": 0.0})
    u = rng.normal(size=(50, 2))
    ys = [lin.output()]
    for k in range(50):
        ys.append(lin.step({"elevator": u[k, 0]}, {"gust_up": u[k, 1]}))
    ys = np.array(ys)
    for name, rate in KINEMATIC:
        v = ys[:, names.index(rate)]
        z = ys[:, names.index(name)]
        expect = DT * (np.cumsum(v) - 0.5 * v - 0.5 * v[0])
        assert np.allclose(z, expect, atol=1e-12)


def test_mirror_matrix_swaps_wings_and_flips_lateral():
    """The mirror image of a flight swaps right and left and negates lateral quantities;
    applied twice it is the identity."""
    from gustenv.linear.channels import OUTPUTS

    M = mirror_matrix()
    assert np.allclose(M @ M, np.eye(len(OUTPUTS)))
    i = {k: j for j, k in enumerate(OUTPUTS)}
    y = np.zeros(len(OUTPUTS))
    y[i["oop_right"]], y[i["roll"]], y[i["q"]] = 1.0, 0.2, 0.3
    my = M @ y
    assert my[i["oop_left"]] == 1.0 and my[i["oop_right"]] == 0.0
    assert my[i["roll"]] == -0.2 and my[i["q"]] == 0.3


def test_save_and_load_round_trip(tmp_path):
    """A model written to .npz reads back identical."""
    A, B, C = _system()
    lin = LinearModel(A, B, C, np.zeros((3, 2)), DT, ("elevator", "gust_up"),
                      ("oop_right", "oop_left", "pitch"),
                      {"airspeed": 10.0, "lead_distance": 0.5,
                       "hankel_singular_values": np.arange(3.0)})
    lin.save(tmp_path / "m.npz")
    back = LinearModel.load(tmp_path / "m.npz")
    assert np.array_equal(back.A, lin.A) and back.inputs == lin.inputs
    assert back.outputs == lin.outputs and back.info["lead_distance"] == 0.5
    assert np.array_equal(back.info["hankel_singular_values"], np.arange(3.0))


def test_modal_form_is_a_similarity_transform():
    """``modal_form`` (real block-diagonal coordinates, scipy.linalg.cdf2rdf) is a similarity
    transform: the same eigenvalues and Markov parameters ``C A^(k-1) B`` to round-off; a
    defective A (a Jordan block) has no well-conditioned modal form and is refused."""
    from gustenv.linear import modal_form

    A, B, C = _system(seed=3)
    bands, Bm, Cm, T = modal_form(A, B, C)
    n = A.shape[0]
    Am = np.diag(bands[0]) + np.diag(bands[1, :-1], 1) + np.diag(bands[2, 1:], -1)
    assert np.allclose(np.sort_complex(np.linalg.eigvals(Am)),
                       np.sort_complex(np.linalg.eigvals(A)), atol=1e-12)
    Y, Ym = _markov(A, B, C, 200), _markov(Am, Bm, Cm, 200)
    assert np.abs(Y).max() > 0.1
    np.testing.assert_allclose(Ym, Y, rtol=0, atol=1e-10 * np.abs(Y).max())
    assert np.allclose(T @ Am, A @ T, atol=1e-12) and Am.shape == (n, n)
    with pytest.raises(ValueError, match="condition number"):
        modal_form(np.array([[0.9, 1.0], [0.0, 0.9]]), np.ones((2, 1)), np.ones((1, 2)))


def test_mode_names_follow_the_documented_rule():
    """``LinearModel.eigen`` names by the scaled output shares and the mirror test (its
    docstring): a pair that moves both wings' OOP equally is a symmetric wing bending, one
    that twists the wings oppositely an antisymmetric wing torsion, one that moves airspeed
    and forward speed a phugoid, whatever the outputs' units."""
    from gustenv.linear.channels import OUTPUTS

    def rot(r, th):
        return r * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])

    A = np.zeros((6, 6))
    A[:2, :2], A[2:4, 2:4], A[4:, 4:] = rot(0.99, 0.2), rot(0.98, 0.5), rot(0.999, 0.01)
    B = np.ones((6, 2))
    C = np.zeros((len(OUTPUTS), 6))
    i = {k: j for j, k in enumerate(OUTPUTS)}
    C[i["oop_right"], 0] = C[i["oop_left"], 0] = 300.0                 # N m
    C[i["torsion_right"], 2], C[i["torsion_left"], 2] = 20.0, -20.0
    C[i["airspeed"], 4] = C[i["forward_speed"], 4] = 1.0               # m/s
    A2, B2, C2, names = augment_kinematics(A, B, C, OUTPUTS, DT)
    lin = LinearModel(A2, B2, C2, np.zeros((len(names), 2)), DT, ("elevator", "gust_up"),
                      names, {"aero_order": 6, "airspeed": 10.0, "lead_distance": 0.0})
    by_freq = sorted(lin.eigen(), key=lambda m: m.frequency)
    assert [m.name for m in by_freq] == ["phugoid", "symmetric wing bending",
                                        "antisymmetric wing torsion"]


def test_flight_mode_names_are_unique_and_low_frequency():
    """The documented naming rule of ``LinearModel.eigen``: of two phugoid-like pairs (both
    moving only airspeed and forward speed) the one with the larger H2 weight — here ten
    times the input gain, the same damping — keeps "phugoid", the other is
    "longitudinal (secondary)"; a third such pair at 3 Hz (above FLIGHT_BAND_HZ = 2 Hz) is
    "aeroelastic". The weight is exact for a 2 x 2 block: ||R||_F / sqrt(1 - |z|^2) per
    eigenvalue, twice for the pair."""
    from gustenv.linear.channels import OUTPUTS

    def rot(r, th):
        return r * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])

    A = np.zeros((6, 6))
    A[:2, :2], A[2:4, 2:4] = rot(0.999, 0.01), rot(0.999, 0.012)
    A[4:, 4:] = rot(0.99, 2 * np.pi * 3.0 * DT)
    B = np.ones((6, 1))
    B[2:4] = 10.0
    C = np.zeros((len(OUTPUTS), 6))
    i = {k: j for j, k in enumerate(OUTPUTS)}
    for col in (0, 2, 4):
        C[i["airspeed"], col] = C[i["forward_speed"], col] = 1.0
    A2, B2, C2, names = augment_kinematics(A, B, C, OUTPUTS, DT)
    lin = LinearModel(A2, B2, C2, np.zeros((len(names), 1)), DT, ("elevator",), names,
                      {"aero_order": 6, "airspeed": 10.0, "lead_distance": 0.0})
    by_freq = sorted(lin.eigen(), key=lambda m: m.frequency)
    assert [m.name for m in by_freq] == ["longitudinal (secondary)", "phugoid", "aeroelastic"]
    assert by_freq[1].weight == pytest.approx(10.0 * by_freq[0].weight, rel=0.05)


@pytest.mark.parametrize("threads", [1, 2])
def test_stable_order_search_is_the_first_stable_leading_block(threads):
    """The stable-order search of ``era`` (exact by construction): for a diagonal A0 whose
    entries 14 and 17 (0-based) lie outside the unit circle, the leading blocks of order
    > 14 are unstable and 14 is the first stable order of the sequence 20, 19, ..., whatever
    the number of threads."""
    from gustenv.linear.realisation import _largest_stable_order

    d = np.full(20, 0.5)
    d[14], d[17] = 1.1, 1.2
    assert _largest_stable_order(np.diag(d), 20, 1e-9, threads) == 14
    assert _largest_stable_order(np.diag(np.full(20, 0.5)), 20, 1e-9, threads) == 20
