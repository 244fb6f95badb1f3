"""Trim of the SHARPy simple-HALE preset against SHARPy's published values."""

import numpy as np
import pytest

from gustenv.sim.trim import air_velocity_A, gravity_A


def test_sharpy_hale_trim(sharpy_trim):
    """docs/verification.md item 18 (SHARPy simple HALE, U = 10 m/s, rho = 1.225, g = 9.81, M = 4,
    32 elements, 20-panel / 5 m straight static wake): alpha = 4.3039 deg (0.1 deg),
    elevator = -2.0778 deg (0.2 deg), thrust = 5.8558 N (5 %)."""
    t = sharpy_trim
    assert t.alpha_deg == pytest.approx(4.3039, abs=0.1)
    assert t.elevator_deg == pytest.approx(-2.0778, abs=0.2)
    assert t.thrust == pytest.approx(5.8558, rel=0.05)
    assert np.abs(t.residual).max() < 1e-4


def test_sharpy_hale_trimmed_shape_and_root_loads(sharpy_trim):
    """docs/verification.md item 18: trimmed tip rise 3.87 m, root OOP -1722 N m and torsion +2.9 N m
    (3 %; torsion is ~0.2 % of OOP, so 1 N m) at the root element. The frame-independent
    in-plane moment is ~+93 N m; SHARPy's +492 is its frame-dependent reporting formula
    (tested in test_sharpy_reported_root_loads)."""
    t = sharpy_trim
    assert t.tip_rise() == pytest.approx(3.87, rel=0.03)
    right, left = t.root_loads()
    assert right[1] == pytest.approx(-1722.0, rel=0.03)
    assert right[0] == pytest.approx(2.9, abs=1.0)
    assert right[2] > 0
    np.testing.assert_allclose(left, right, rtol=1e-6, atol=1e-6)  # symmetric, mirrored


def test_sharpy_reported_root_loads(sharpy_trim):
    """docs/verification.md item 18 with SHARPy's own reporting formula (xbeam cbeam3_kmat_loads at
    the root element's centre, total rotation vectors in SHARPy's A frame): IP +492 N m and
    OOP -1722 N m within 3 %, torsion +2.9 within 1 N m."""
    from gustenv.sim.loads import sharpy_element_loads

    t = sharpy_trim
    m = sharpy_element_loads(t.model, t.state, t.model.root_elements[0])[3:]
    assert m[2] == pytest.approx(492.0, rel=0.03)
    assert m[1] == pytest.approx(-1722.0, rel=0.03)
    assert m[0] == pytest.approx(2.9, abs=1.0)


def test_trim_is_an_equilibrium_of_the_free_aircraft(sharpy_trim):
    """At trim the clamp at the reference node carries nothing: lift balances weight (78.25 kg
    x 9.81) and the aerodynamic force, gravity and thrust sum to zero."""
    t = sharpy_trim
    aero = t.aero.force                                   # frame A
    weight = 78.25 * 9.81
    total = aero + 78.25 * gravity_A(t.alpha, 9.81) + np.array([t.thrust, 0, 0])
    assert np.abs(total).max() < 1e-3 * weight
    lift_dir = np.cross([0, 1, 0], air_velocity_A(t.alpha, 1.0))   # perpendicular, upward
    lift_dir /= np.linalg.norm(lift_dir)
    assert aero @ lift_dir == pytest.approx(weight, rel=0.01)
