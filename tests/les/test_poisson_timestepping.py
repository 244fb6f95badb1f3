"""Projection, RK3 and the energy conservation of the skew-symmetric advection.

References: the projection is exact by construction (the spectral eigenvalues are those of
the compact D·G), so the divergence after projection is round-off (issue 7 asks ≤ 1e-10);
Williamson (1980) / Wray low-storage RK3 is third order (error ratio 2^3 = 8 per halving of
Δt); the skew-symmetric form with skew-adjoint derivative operators conserves the discrete
kinetic energy exactly in semi-discrete form (Blaisdell et al. 1996; Kravchenko & Moin 1997),
so with RK3 the energy drift over a fixed time falls as Δt³.
"""

import numpy as np
import pytest

from les.grid import Grid
from les.operators import Operators
from les.parallel import Decomposition
from les.poisson import PressureSolver
from les.solver import LES
from les.timestepping import RK3_C, RK3_GAMMA, RK3_ZETA, cfl_timestep, rk3_step


@pytest.fixture(scope="module")
def setup():
    g = Grid(2.0, 1.5, 1.0, 16, 12, 13)
    ops = Operators(g, Decomposition(g.shape), 0.49)
    return g, ops, PressureSolver(ops)


def _random_velocity(g, seed=1, amplitude=5.0):
    rng = np.random.default_rng(seed)
    u, v, w = (rng.standard_normal(g.shape) * amplitude for _ in range(3))
    w[0] = w[-1] = 0
    return u, v, w


def test_projection_divergence_free(setup):
    """A random field (divergence ~ 1e2 1/s) projects to max|D(u)| ≤ 1e-10 (measured ~1e-12);
    a second projection changes nothing (idempotent to 1e-13)."""
    g, ops, ps = setup
    u, v, w = _random_velocity(g)
    assert np.abs(ps.divergence(u, v, w)).max() > 10
    u2, v2, w2, _ = ps.project(u, v, w)
    assert np.abs(ps.divergence(u2, v2, w2)).max() <= 1e-10
    u3, v3, w3, _ = ps.project(u2, v2, w2)
    assert max(np.abs(u3 - u2).max(), np.abs(w3 - w2).max()) < 1e-12
    assert np.all(w2[0] == 0) and np.all(w2[-1] == 0)


def test_filter_keeps_divergence_free(setup):
    """The filter is diagonal in the same basis as the projection: the filtered projected
    field keeps max|D(u)| ≤ 1e-10."""
    g, ops, ps = setup
    u, v, w, _ = ps.project(*_random_velocity(g, 3))
    uf, vf, wf = ops.filter(u, v, w)
    assert np.abs(ps.divergence(uf, vf, wf)).max() <= 1e-10


def test_poisson_solves_discrete_problem(setup):
    """D(G p) = rhs for a right-hand side in the range of D (relative residual < 1e-12) and
    G of a constant is 0."""
    g, ops, ps = setup
    rhs = ps.divergence(*_random_velocity(g, 5))
    p = ps.solve(rhs)
    res = ps.divergence(*ps.gradient(p)) - rhs
    assert np.abs(res).max() < 1e-12 * np.abs(rhs).max()
    gx, gy, gz = ps.gradient(np.full((g.nz - 1, g.ny, g.nx), 3.0))
    assert max(np.abs(gx).max(), np.abs(gy).max(), np.abs(gz).max()) < 1e-12


def test_rk3_coefficients_and_third_order():
    """Wray/Williamson coefficients sum to one step (Σγ+Σζ = 1, substep times 0, 8/15, 2/3);
    on y' = −y² + cos t, y(0) = 1, the error at t = 1 falls by 8 ± 0.5 per halving of Δt."""
    assert sum(RK3_GAMMA) + sum(RK3_ZETA) == pytest.approx(1.0)
    assert RK3_C[1] == pytest.approx(RK3_GAMMA[0])
    assert RK3_C[2] == pytest.approx(RK3_GAMMA[0] + RK3_GAMMA[1] + RK3_ZETA[1])
    from scipy.integrate import solve_ivp
    ref = solve_ivp(lambda t, y: -y ** 2 + np.cos(t), (0, 1), [1.0], rtol=1e-13,
                    atol=1e-14).y[0, -1]
    errs = []
    for n in (20, 40, 80):
        y = np.array([1.0])
        for i in range(n):
            y = rk3_step(y, i / n, 1 / n, lambda t, y: -y ** 2 + np.cos(t))
        errs.append(abs(y[0] - ref))
    assert errs[0] / errs[1] == pytest.approx(8, abs=0.5)
    assert errs[1] / errs[2] == pytest.approx(8, abs=0.5)


def test_cfl_timestep():
    """Δt = CFL / max(|u|/Δx + ...); a zero velocity scale is an error."""
    assert cfl_timestep(0.5, 2.0) == 0.25
    with pytest.raises(ValueError, match="velocity scale"):
        cfl_timestep(0.5, 0.0)
    with pytest.raises(ValueError, match="CFL"):
        cfl_timestep(0.0, 1.0)


def _taylor_green(g):
    Z, Y, X = np.meshgrid(g.z, g.y, g.x, indexing="ij")
    return (np.sin(X) * np.cos(Y) * np.cos(Z), -np.cos(X) * np.sin(Y) * np.cos(Z),
            np.zeros_like(X))


def test_skew_symmetric_energy_conservation_taylor_green():
    """Inviscid Taylor–Green (no filter, no SGS, no wall model): the semi-discrete energy
    rate Σ u·N is zero to round-off (|rate| / Σ|u·N| < 1e-13, also for a random
    non-solenoidal field), and with RK3 the energy drift over t = 0.4 is < 1e-4 and falls by
    8 ± 1 when Δt halves (measured 6.4e-5 → 8.0e-6 on a random field)."""
    g = Grid(2 * np.pi, 2 * np.pi, np.pi, 16, 16, 9)
    m = LES(g, u_star=0.3, z0=1e-3, alpha_f=None, sgs=False, wall_model=False, forcing=False)
    wz = np.ones(g.nz)
    wz[0] = wz[-1] = 0.5
    wz = wz[:, None, None]
    for u, v, w in (_taylor_green(g), _random_velocity(g, 7, 1.0)):
        ru, rv, rw = m.rhs(u, v, w)
        rate = (wz * (u * ru + v * rv + w * rw)).sum()
        scale = (wz * (np.abs(u * ru) + np.abs(v * rv) + np.abs(w * rw))).sum()
        assert abs(rate) / scale < 1e-13
    drifts = []
    u0, v0, w0, _ = m.poisson.project(*_random_velocity(g, 2, 1.0))
    for dt in (0.02, 0.01):
        m.set_state(u0, v0, w0)
        e0 = m.kinetic_energy()
        for _ in range(int(round(0.4 / dt))):
            m.step(dt)
        drifts.append(abs(m.kinetic_energy() - e0) / e0)
    assert drifts[0] < 1e-4
    assert drifts[0] / drifts[1] == pytest.approx(8, abs=1)
    # the Taylor-Green field itself keeps its energy to 1e-6 over a few steps
    m.set_state(*_taylor_green(g))
    e0 = m.kinetic_energy()
    for _ in range(10):
        m.step(0.05)
    assert abs(m.kinetic_energy() - e0) / e0 < 1e-6
    assert m.max_divergence() < 1e-10


def test_fused_serial_projection_equals_the_pencil_path():
    """The serial projection (x–y operators fused in one 2D Fourier space) is the same discrete
    operator as divergence → solve → gradient of the pencil path: equal to round-off
    (1e-13 m/s on unit random fields), divergence-free to 1e-12 (derivation: both are
    I − G (DG)⁻¹ D with the same symbols)."""
    g = Grid(800.0, 400.0, 400.0, 32, 16, 17)
    ps = LES(g, u_star=0.235, z0=1e-3).poisson
    u, v, w = _random_velocity(g, 9, 1.0)
    fused = ps.project(u, v, w)
    phi = ps.solve(ps.divergence(u, v, w))
    pencil = (u, v, w) - np.stack(ps.gradient(phi))
    for a, b in zip(fused[:3], pencil):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13)
    np.testing.assert_allclose(fused[3], phi, rtol=0, atol=1e-12)
    assert np.abs(ps.divergence(*fused[:3])).max() <= 1e-12
