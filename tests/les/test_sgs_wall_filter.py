"""Mason–Thomson damping, wall-stress model, Gaitonde–Visbal filter and the test filter.

References: Mason & Thomson (1992) eq. 2.6 with (C0, n, κ) = (0.14, 3, 0.4) — the issue's
values 0.12689, 0.13805, 0.13975; Bou-Zeid et al. (2005) wall model — κ²U²/ln²(z1/z0)
= 0.84233 m²/s² for U = 10 m/s, z1 = 7.8125 m, z0 = 0.1 m (the issue rounds it to 0.8424); Gaitonde & Visbal (1998) table IV —
T(π/2) = a0 − a2 = 11/16 + 3/16 = 0.875 for α_f = 0.
"""

import numpy as np
import pytest

from les.compact import PeriodicAxis
from les.filters import SpectralTestFilter, filter_coefficients, filter_transfer, z_filter
from les.sgs import mason_thomson_cs, smagorinsky_stress
from les.wall import wall_coefficient, wall_stress


@pytest.mark.parametrize("ratio,expected", [(0.5, 0.12689), (1.0, 0.13805), (2.0, 0.13975)])
def test_mason_thomson_values(ratio, expected):
    """C_s at z/Δ = 0.5, 1, 2 for z0 = 0 equals the issue's 0.12689, 0.13805, 0.13975."""
    delta = 3.7
    assert mason_thomson_cs(ratio * delta, delta, z0=0.0) == pytest.approx(expected, abs=5e-6)


def test_mason_thomson_limits_and_errors():
    """C_s → 0 at the wall (z = z0 = 0) and → C0 = 0.14 far away; z0 shifts the argument."""
    assert mason_thomson_cs(0.0, 1.0) == 0.0
    assert mason_thomson_cs(1e4, 1.0) == pytest.approx(0.14, rel=1e-9)
    assert mason_thomson_cs(0.0, 2.0, z0=1.0) == pytest.approx(mason_thomson_cs(1.0, 2.0))
    with pytest.raises(ValueError, match="delta"):
        mason_thomson_cs(1.0, 0.0)
    with pytest.raises(ValueError, match="z0"):
        mason_thomson_cs(1.0, 1.0, z0=-1.0)


def test_smagorinsky_simple_shear():
    """Pure shear ∂u/∂z = G: |S| = G, τ13 = −(C_sΔ)² G², all other τ zero."""
    G = 0.3
    z = np.zeros((2, 2))
    grad = [[z, z, z + G], [z, z, z], [z, z, z]]
    tau = smagorinsky_stress(grad, 0.5)
    np.testing.assert_allclose(tau["nu_t"], 0.5 * G)
    np.testing.assert_allclose(tau[0, 2], -0.5 * G ** 2)
    for key in [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2)]:
        np.testing.assert_allclose(tau[key], 0.0)


def test_wall_stress_issue_value():
    """U = 10 m/s at Δz/2 = 7.8125 m over z0 = 0.1 m gives |τ| = 0.84233 m²/s² (issue: 0.8424,
    within 1e-4), opposing U."""
    t13, _ = wall_stress(np.array([10.0]), np.array([0.0]), 7.8125, 0.1)
    assert -t13[0] == pytest.approx(100 * (0.4 / np.log(78.125)) ** 2, rel=1e-14)
    t13, t23 = wall_stress(np.array([10.0]), np.array([0.0]), 7.8125, 0.1)
    assert -t13[0] == pytest.approx(0.8424, abs=1e-4)
    assert t23[0] == 0.0
    # direction: along the velocity, magnitude from |U|
    t13, t23 = wall_stress(np.array([6.0]), np.array([8.0]), 7.8125, 0.1)
    assert np.hypot(t13[0], t23[0]) == pytest.approx(0.8424, abs=1e-4)
    assert t23[0] / t13[0] == pytest.approx(8 / 6)
    with pytest.raises(ValueError, match="z0"):
        wall_coefficient(1.0, 0.0)
    with pytest.raises(ValueError, match="must exceed"):
        wall_coefficient(0.05, 0.1)


def test_wall_stress_with_test_filtered_velocity():
    """The 2Δ test filter removes modes above half the grid cut-off: U = 10 plus a mode at
    ω = 3π/4 (and one at ω_y = π/2, on the cut-off) gives back exactly the uniform-U stress
    0.8424 m²/s² everywhere, while a mode at ω = π/4 survives unchanged."""
    nx, ny = 16, 8
    x = np.arange(nx)
    y = np.arange(ny)[:, None]
    tf = SpectralTestFilter(nx, ny, ratio=2.0)
    u = 10.0 + 0.7 * np.cos(3 * np.pi / 4 * x) + 0.4 * np.sin(np.pi / 2 * y) + 0 * y
    uh = tf(u)
    np.testing.assert_allclose(uh, 10.0, atol=1e-12)
    t13, _ = wall_stress(uh, np.zeros_like(uh), 7.8125, 0.1)
    np.testing.assert_allclose(-t13, 0.8424, atol=1e-4, rtol=0)
    low = 0.5 * np.cos(np.pi / 4 * x) + 0 * y
    np.testing.assert_allclose(tf(10.0 + low), 10.0 + low, atol=1e-12)


def test_filter_transfer_issue_value():
    """α_f = 0: T(π/2) = 0.875 analytically, and applying the periodic filter (Fourier) and
    the z filter (tridiagonal with symmetric closures) to an ω = π/2 mode gives 0.875·mode."""
    assert filter_transfer(np.pi / 2, 0.0) == pytest.approx(0.875, abs=1e-15)
    n = 16
    ax = PeriodicAxis(n, 1.0)
    ax.set_filter(filter_transfer(ax.omega, 0.0))
    f = np.cos(np.pi / 2 * np.arange(n))
    np.testing.assert_allclose(ax.apply(f, "filter", 0), 0.875 * f, atol=1e-14)
    nz = 17  # M = 16 cells: cos(8πk/16) has ω = π/2
    k = np.arange(nz)
    fz = np.cos(np.pi / 2 * k)
    np.testing.assert_allclose(z_filter(nz, 1.0, 0.0, 1).apply(fz), 0.875 * fz, atol=1e-14)


@pytest.mark.parametrize("alpha_f", [0.0, 0.3, 0.49])
def test_filter_properties(alpha_f):
    """T(0) = 1, T(π) = 0 for every α_f; 1 − T = O(ω^6) (sixth order): the ratio of
    1 − T between ω and ω/2 is 64 ± 1 at ω = 0.2; the z filter keeps w = 0 on the walls."""
    assert filter_transfer(0.0, alpha_f) == pytest.approx(1.0, abs=1e-15)
    assert filter_transfer(np.pi, alpha_f) == pytest.approx(0.0, abs=1e-15)
    r = (1 - filter_transfer(0.2, alpha_f)) / (1 - filter_transfer(0.1, alpha_f))
    assert r == pytest.approx(64, abs=1)
    nz = 13
    w = np.sin(np.pi * np.arange(nz) / 12) * np.random.default_rng(0).random(nz)
    out = z_filter(nz, 1.0, alpha_f, -1).apply(w)
    assert out[0] == 0.0 and out[-1] == 0.0
    with pytest.raises(ValueError, match="alpha_f"):
        filter_coefficients(0.6)


def test_smagorinsky_kernel_equals_the_numpy_reference():
    """The fused numba kernel the solver calls gives the NumPy reference's stresses exactly
    (same operations in the same order) on random gradients, non-contiguous inputs included."""
    from les._kernels import smagorinsky_kernel
    rng = np.random.default_rng(4)
    sh = (9, 8, 16)
    g = [[rng.standard_normal(sh) for _ in range(3)] for _ in range(3)]
    g[0][2] = np.stack([g[0][2], g[0][2]], axis=1)[:, 0]  # a strided view, as uz in rhs
    cs = rng.random(9)
    tau = np.empty((6,) + sh)
    smagorinsky_kernel(*[g[i][j] for i in range(3) for j in range(3)], cs, tau)
    ref = smagorinsky_stress(g, cs[:, None, None])
    for n, key in enumerate([(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]):
        np.testing.assert_array_equal(tau[n], ref[key])
