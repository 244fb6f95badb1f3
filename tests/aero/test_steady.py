"""Steady vortex-lattice verification: docs/verification.md items 10, 11 and 12."""

import numpy as np
import pytest

from gustenv.aero import UVLM, Lattice, SurfaceGrid

from aero_helpers import rectangular_wing, uniform_flow

ALPHA = np.radians(1.0)
FREESTREAM = np.array([np.cos(ALPHA), 0.0, np.sin(ALPHA)])
LIFT_DIR = np.array([-np.sin(ALPHA), 0.0, np.cos(ALPHA)])


def _coefficients(lattice, area, rho=1.225):
    res = UVLM(lattice, dt=1.0, rho=rho, background=uniform_flow(FREESTREAM)).steady()
    q = 0.5 * rho * area
    return res, res.force @ LIFT_DIR / q, res.induced_drag(FREESTREAM) / q


def test_2d_limit_lift_slope_and_centre_of_pressure():
    """docs/verification.md item 10: AR 1e4 flat plate at α = 1°: CL = 2πα within 1 % (measured
    0.9999 × 2π sin α) and centre of pressure at c/4 (thin-aerofoil theory)."""
    span = 1e4
    res, cl, _ = _coefficients(Lattice([rectangular_wing(span, 1.0, 8, 1)]), span)
    assert cl / (2 * np.pi * ALPHA) == pytest.approx(1.0, abs=0.01)
    assert cl / (2 * np.pi * np.sin(ALPHA)) == pytest.approx(1.0, abs=1e-3)
    x_cp = -res.moment([0.0, 0.0, 0.0])[1] / res.force[2]
    assert x_cp == pytest.approx(0.25, abs=1e-3)


def test_bertin_cummings_example_7_2():
    """docs/verification.md item 11: Bertin & Cummings, Aerodynamics for Engineers, Ex. 7.2: AR 5,
    taper 1, 45° sweep, 1 × 4 horseshoes per semispan: CL_α = 3.443 /rad (0.5 % for rings;
    measured 3.4441)."""
    y = np.linspace(-2.5, 2.5, 9)
    le = np.stack([np.abs(y), y, np.zeros_like(y)], axis=1)
    wing = SurfaceGrid.from_le_te("wing", le, le + [1.0, 0.0, 0.0], 1)
    _, cl, _ = _coefficients(Lattice([wing]), 5.0)
    assert cl / np.sin(ALPHA) == pytest.approx(3.443, rel=0.005)


def _elliptic(aspect_ratio, m, n):
    """Elliptic flat plate, straight quarter-chord line, span 1; uniform spanwise panels with
    the tips inset by a quarter panel (Hough 1973, J. Aircraft 10(5), the standard lattice
    rule for tips). Returns the lattice and the true planform area."""
    b = 1.0
    c0 = 4 * b / (np.pi * aspect_ratio)
    y = -0.5 * b + b * (np.arange(n + 1) + 0.25) / (n + 0.5)
    c = c0 * np.sqrt(1 - (2 * y / b) ** 2)
    le = np.stack([-0.25 * c, y, np.zeros_like(y)], axis=1)
    te = le + np.stack([c, 0 * c, 0 * c], axis=1)
    return Lattice([SurfaceGrid.from_le_te("wing", le, te, m)]), np.pi * b * c0 / 4


@pytest.mark.parametrize("aspect_ratio, cl_alpha", [(4, 3.735), (8, 4.794), (16, 5.493)])
def test_elliptic_plate_lift_slope_and_oswald(aspect_ratio, cl_alpha):
    """docs/verification.md item 12: elliptic flat plate, converged lattice: CL_α = 3.735 (AR 4),
    4.794 (AR 8), 5.493 (AR 16) /rad ±1 % (measured 3.7321, 4.7861, 5.4797 with 8 × 40);
    Oswald efficiency e = CL²/(π AR CDi) from the near-field (Joukowski) induced drag
    within [0.99, 1.01]."""
    lattice, area = _elliptic(aspect_ratio, 8, 40)
    _, cl, cd = _coefficients(lattice, area)
    assert cl / np.sin(ALPHA) == pytest.approx(cl_alpha, rel=0.01)
    e = cl**2 / (np.pi * aspect_ratio * cd)
    assert 0.99 <= e <= 1.01


def test_steady_long_wake_equals_horseshoe():
    """A straight wake 1e5 chords long and the horseshoe give the same lift (Kutta condition
    folded into the AIC either way; the closing vortex contributes O((c/L)²) ≈ 1e-10)."""
    lat = Lattice([rectangular_wing(6.0, 1.0, 4, 6)])
    s = UVLM(lat, dt=1.0, background=uniform_flow(FREESTREAM))
    f_h = s.steady().force
    f_l = s.steady(wake_length=1e5).force
    np.testing.assert_allclose(f_l, f_h, rtol=1e-7, atol=1e-9 * np.linalg.norm(f_h))


def test_elliptic_plate_fine_mesh_converges():
    """docs/verification.md item 12 on a fine mesh (AR 8, 16 × 80 panels): CL_α = 4.794 within 0.3 %
    (measured 4.7904) and e within [0.999, 1.01] (measured 1.0003; "never > 1.01")."""
    lattice, area = _elliptic(8, 16, 80)
    _, cl, cd = _coefficients(lattice, area)
    assert cl / np.sin(ALPHA) == pytest.approx(4.794, rel=0.003)
    assert 0.999 <= cl**2 / (np.pi * 8 * cd) <= 1.01
