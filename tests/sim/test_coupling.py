"""The FSI accelerators on problems with known answers."""

import numpy as np

from gustenv.sim.coupling import AitkenRelaxation, InterfaceQuasiNewton, _least_squares


def test_least_squares_matches_lapack_and_damps_dependent_columns():
    """Full-rank 390 x 40 (the HALE interface size): the regularised normal-equation solve
    equals LAPACK's least squares to 1e-10; with a duplicated column the fit is the same
    (the twins' weights sum to the minimum-norm solution's) instead of blowing up."""
    rng = np.random.default_rng(0)
    v = rng.standard_normal((390, 40))
    b = rng.standard_normal(390)
    np.testing.assert_allclose(_least_squares(v, b, 1e-6),
                               np.linalg.lstsq(v, b, rcond=None)[0], atol=1e-10)
    d = np.column_stack([v[:, :5], v[:, :1]])
    c = _least_squares(d, b, 1e-6)
    ref = np.linalg.lstsq(d, b, rcond=None)[0]                 # minimum norm
    np.testing.assert_allclose(c[1:5], ref[1:5], atol=1e-9)
    assert abs((c[0] + c[5]) - (ref[0] + ref[5])) < 1e-9
    assert abs(c[0]) < 1.0 and abs(c[5]) < 1.0


def _linear_fixed_point(n=30, seed=1):
    """H(x) = A x + f with spectral radius 1.5 (plain iteration diverges, like the HALE
    wing's added-mass coupling); fixed point x* = (I - A)^-1 f."""
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    a = q @ np.diag(np.linspace(-1.5, 0.5, n)) @ q.T
    f = rng.standard_normal(n)
    return a, f, np.linalg.solve(np.eye(n) - a, f)


def test_iqn_ils_converges_on_a_divergent_linear_fixed_point():
    """IQN-ILS (Degroote et al. 2009) solves a linear n-dimensional fixed point in about n + 1
    iterations (here n = 30; 1e-9 reached in < 40 with the 1e-8 regularisation) where plain
    iteration diverges; after restart() it still converges."""
    a, f, xs = _linear_fixed_point()
    for restart_at in (None, 5):
        acc = InterfaceQuasiNewton(0.5)
        acc.start_step()
        x = np.zeros_like(f)
        for k in range(60):
            xt = a @ x + f
            if np.linalg.norm(xt - x) < 1e-9 * np.linalg.norm(xs):
                break
            if k == restart_at:
                acc.restart()
            x = acc.update(x, xt)
        assert np.linalg.norm(x - xs) < 1e-8 * np.linalg.norm(xs)
        assert k < (40 if restart_at is None else 50)


def test_aitken_converges_on_a_scalar_divergent_fixed_point():
    """Aitken relaxation (Küttler & Wall 2008) on x = -1.5 x + 1 (fixed point 0.4)."""
    acc = AitkenRelaxation(0.5)
    acc.start_step()
    x = 0.0
    for _ in range(30):
        x = float(acc.update(np.array([x]), np.array([-1.5 * x + 1.0]))[0])
    assert abs(x - 0.4) < 1e-10
