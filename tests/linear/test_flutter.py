"""Flutter of the clamped Patil wing from its identified linear model
(docs/verification.md items 17 and 43)."""

import numpy as np
import pytest

from gustenv.aircraft import patil_wing
from gustenv.linear import WingModel, flutter_speed, linearise_clamped
from gustenv.linear.identification import ImpulseGust


def test_convected_pulse_moves_with_the_free_stream():
    """A pulse convected at V along -axis is at distance ``centre - |V| t`` ahead of the
    origin at time t (exact: s = (p - origin - V t) . axis), with its peak amplitude there
    and zero one half-width away."""
    axis = np.array([-1.0, 0.0, 0.0])
    g = ImpulseGust(0.3, (0, 0, 1), axis, (0, 0, 0), centre=2.0, width=0.125,
                    convection_velocity=(32.0, 0.0, 0.0))
    t = 0.05                                   # the pulse has moved 1.6 m: 0.4 m ahead
    peak, edge = np.array([[-0.4, 3.0, 0.0]]), np.array([[-0.4 - 0.125, 3.0, 0.0]])
    assert g.velocity(peak, t)[0] == pytest.approx([0.0, 0.0, 0.3], abs=1e-12)
    assert g.velocity(edge, t)[0] == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    assert g.velocity(peak, 0.0)[0, 2] == 0.0


def test_critical_pole_is_the_least_damped_oscillatory_one():
    """Exact poles of a known discrete system (derivation: z = exp(s dt)): a slow real pole
    (-0.1 1/s) and two oscillatory ones; the flutter mode is the oscillatory pole with the
    larger real part, returned as log(z) / dt."""
    dt = 0.004
    s_real, s1, s2 = -0.1, complex(-0.3, 23.0), complex(-2.0, 60.0)
    blocks = [np.array([[np.exp(s_real * dt)]])]
    for s in (s1, s2):
        z = np.exp(s * dt)
        blocks.append(np.array([[z.real, -z.imag], [z.imag, z.real]]))
    A = np.zeros((5, 5))
    A[0, 0] = blocks[0][0, 0]
    A[1:3, 1:3], A[3:5, 3:5] = blocks[1], blocks[2]
    model = WingModel(A, np.ones((5, 1)), np.ones((4, 5)), dt, 30.0, np.zeros((3, 4, 1)),
                      np.ones(5))
    assert model.critical() == pytest.approx(s1, rel=1e-10)
    assert model.poles()[0] == pytest.approx(s_real, rel=1e-10)


def test_bad_inputs_raise():
    wing = patil_wing(2, 2)
    with pytest.raises(ValueError, match="airspeed"):
        linearise_clamped(wing, -5.0)
    with pytest.raises(ValueError, match="fsi_tol"):
        linearise_clamped(wing, 30.0, fsi_tol=0.0)
    with pytest.raises(ValueError, match="ascending"):
        flutter_speed(wing, [33.0, 31.0])
    with pytest.raises(ValueError, match="ascending"):
        flutter_speed(wing, [32.0])


def test_patil_wing_flutter_speed_from_the_linear_model():
    """docs/verification.md item 43: the linear models of the clamped Patil wing (M = 8,
    8 elements, 80 wake rows, rho = 0.0889) at 31.5 and 32.5 m/s bracket the flutter speed;
    the growth rate of the flutter mode interpolated to zero gives U_F = 32.12 m/s,
    omega_F = 23.05 rad/s (measured), against the nonlinear solver's own growth-rate crossing
    32.05 m/s at 22.92 rad/s (docs/linear/flutter.py: the spread of its growth-rate fits,
    +-0.06 1/s at a slope of ~0.25 1/s per m/s, puts it within +-0.25 m/s) and strip
    theory's 32.21 m/s, 22.61 rad/s (item 17). Tolerances: U_F within 1 % of the nonlinear
    crossing and 2 % of strip theory, omega_F within 2 % of the nonlinear one; the flutter
    mode decays below and grows above. (Four 3 s clamped-wing flights, ~14 CPU-s.)"""
    res = flutter_speed(patil_wing(8, 8), [31.5, 32.5], rho=0.0889, wake_panels=80)
    assert res.growth[0] < 0 < res.growth[1]
    assert res.speed == pytest.approx(32.05, rel=0.01)
    assert res.frequency == pytest.approx(22.92, rel=0.02)
    assert res.speed == pytest.approx(32.21, rel=0.02)
