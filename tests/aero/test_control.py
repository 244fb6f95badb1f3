"""Control surfaces: flap lift increment vs thin-aerofoil theory, kinematics and symmetry."""

import numpy as np
import pytest

from gustenv.aero import UVLM, Lattice, SurfaceGrid
from gustenv.aero.control import FlapStrip, apply_controls

from aero_helpers import rectangular_wing, uniform_flow

SPAN = 1e4


def _flap_slope(m, hinge_row, delta=np.radians(1.0)):
    lat = Lattice([rectangular_wing(SPAN, 1.0, m, 1)])
    flap = [FlapStrip("flap", "wing", hinge_row)]
    res = UVLM(lat, dt=1.0, background=uniform_flow([1.0, 0, 0])).steady(
        apply_controls(lat, flap, {"flap": delta}))
    return res.force[2] / (0.5 * 1.225 * SPAN) / delta


def test_flap_lift_increment_thin_aerofoil():
    """Thin-aerofoil theory (Abbott & von Doenhoff 1959, §4.3; Glauert): a plain flap of chord
    fraction E = 0.25 gives dCl/dδ = 2(π − θh + sin θh), cos θh = 1 − 2(1 − E): 3.8264 /rad.
    2D limit (AR 1e4), hinge at a panel boundary. The lattice converges at first order (hinge
    kink): M = 32 within 2 % (measured −1.41 %), Richardson extrapolation of M = 16, 32 within
    0.5 % (measured −0.04 %), and halving the panels halves the error (ratio 1.97)."""
    theta = np.arccos(1 - 2 * 0.75)
    exact = 2 * (np.pi - theta + np.sin(theta))
    c16, c32 = _flap_slope(16, 12), _flap_slope(32, 24)
    assert c32 == pytest.approx(exact, rel=0.02)
    assert 2 * c32 - c16 == pytest.approx(exact, rel=0.005)
    assert (exact - c16) / (exact - c32) == pytest.approx(2.0, rel=0.1)


def test_all_moving_surface_equals_pitched_surface():
    """hinge_row = 0 deflects the whole chord about the leading edge: identical (1e-12) to the
    surface built already pitched nose-down by δ about its leading edge."""
    w = rectangular_wing(3.0, 0.6, 4, 6, name="tail")
    lat = Lattice([w])
    delta = 0.04
    ctl = [FlapStrip("elevator", "tail", 0)]
    c, s = np.cos(delta), np.sin(delta)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])     # x -> (c, 0, -s): TE down
    pitched = Lattice([SurfaceGrid("tail", (w.vertices - w.vertices[0:1]) @ rot.T
                                   + w.vertices[0:1])])
    solver = UVLM(lat, dt=0.1, background=uniform_flow([1.0, 0, 0]))
    a = solver.steady(apply_controls(lat, ctl, {"elevator": delta}))
    b = solver.steady(pitched)
    assert a.force[2] > 0
    np.testing.assert_allclose(a.force, b.force, rtol=1e-12, atol=1e-14)


def test_all_moving_tail_about_quarter_chord():
    """all_moving=True with the hinge at row 1 of 4 (quarter chord): identical (1e-12) to the
    tailplane built already pitched nose-down about its quarter-chord line."""
    w = rectangular_wing(3.0, 0.6, 4, 6, name="tail")
    lat = Lattice([w])
    delta = 0.05
    c, s = np.cos(delta), np.sin(delta)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    pivot = w.vertices[1:2]
    pitched = Lattice([SurfaceGrid("tail", (w.vertices - pivot) @ rot.T + pivot)])
    ctl = [FlapStrip("elevator", "tail", 1, all_moving=True)]
    solver = UVLM(lat, dt=0.1, background=uniform_flow([1.0, 0, 0]))
    a = solver.steady(apply_controls(lat, ctl, {"elevator": delta}))
    b = solver.steady(pitched)
    assert a.force[2] > 0
    np.testing.assert_allclose(a.force, b.force, rtol=1e-12, atol=1e-14)


def test_deflection_rate_gives_rigid_rotation_velocities():
    """The vertex velocities for a rate δ̇ equal the time derivative of the deflected positions
    (central difference, 1e-8), on a swept, dihedral surface with a part-span aileron."""
    y = np.linspace(0, 4.0, 9)
    le = np.stack([0.3 * y, y, 0.1 * y], axis=1)
    w = SurfaceGrid.from_le_te("wing", le, le + [1.0, 0, 0], 4)
    lat = Lattice([w])
    ctl = [FlapStrip("aileron", "wing", 3, columns=(4, 6))]
    d, rate, eps = 0.1, 0.7, 1e-6
    v = apply_controls(lat, ctl, {"aileron": (d, rate)}).surfaces[0].velocities
    p_plus = apply_controls(lat, ctl, {"aileron": d + eps}).surfaces[0].vertices
    p_minus = apply_controls(lat, ctl, {"aileron": d - eps}).surfaces[0].vertices
    np.testing.assert_allclose(v, rate * (p_plus - p_minus) / (2 * eps), atol=1e-8)
    assert np.abs(v[4:, 4:7]).max() > 0 and np.abs(v[:4]).max() == 0


def test_antisymmetric_ailerons_roll_without_lift():
    """Mirror symmetry: equal and opposite ailerons on a symmetric wing at zero incidence give
    zero net lift (1e-12 relative to one aileron's) and a rolling moment."""
    w = rectangular_wing(8.0, 1.0, 4, 16)
    lat = Lattice([w])
    ctl = [FlapStrip("ail_left", "wing", 3, columns=(13, 16)),
           FlapStrip("ail_right", "wing", 3, columns=(0, 3))]
    solver = UVLM(lat, dt=0.1, background=uniform_flow([1.0, 0, 0]))
    one = solver.steady(apply_controls(lat, ctl, {"ail_left": 0.05}))
    both = solver.steady(apply_controls(lat, ctl, {"ail_left": 0.05, "ail_right": -0.05}))
    assert abs(both.force[2]) <= 1e-12 * abs(one.force[2])
    assert both.moment()[0] > 0.5 * abs(one.moment()[0]) > 0


def test_up_vector_makes_sign_independent_of_column_order():
    """With up = +z a positive deflection moves the trailing edge down (and adds lift) on a
    surface built in either column order; without it the reversed surface (normal down)
    raises its trailing edge."""
    w = rectangular_wing(4.0, 1.0, 4, 4)
    rev = SurfaceGrid("wing", w.vertices[:, ::-1])
    for surf in (w, rev):
        lat = Lattice([surf])
        up = [FlapStrip("flap", "wing", 2, up=(0.0, 0.0, 1.0))]
        plain = [FlapStrip("flap", "wing", 2)]
        te_up = apply_controls(lat, up, {"flap": 0.1}).surfaces[0].vertices[-1, :, 2]
        te_plain = apply_controls(lat, plain, {"flap": 0.1}).surfaces[0].vertices[-1, :, 2]
        assert (te_up < 0).all()
        normal_up = lat.geometry.normals[0, 2] > 0
        assert ((te_plain < 0) if normal_up else (te_plain > 0)).all()
        res = UVLM(lat, dt=0.1, background=uniform_flow([1.0, 0, 0])).steady(
            apply_controls(lat, up, {"flap": 0.1}))
        assert res.force[2] > 0
    with pytest.raises(ValueError, match="up must be"):
        apply_controls(Lattice([w]), [FlapStrip("f", "wing", 2, up=(1.0, 0, 0))],
                       {"f": 0.1})


@pytest.mark.parametrize("ctl, defl, match", [
    (FlapStrip("f", "wing", 4), {"f": 0.1}, "hinge_row"),
    (FlapStrip("f", "wing", 2, columns=(3, 3)), {"f": 0.1}, "columns"),
    (FlapStrip("f", "wing", 2), {"f": 1.2}, "60"),
    (FlapStrip("f", "wing", 2), {"f": (0.1, np.nan)}, "finite"),
    (FlapStrip("f", "nope", 2), {"f": 0.1}, "no surface"),
    (FlapStrip("f", "wing", 2), {"g": 0.1}, "unknown control"),
])
def test_control_input_errors(ctl, defl, match):
    """Bad control definitions or inputs raise ValueError naming the value and valid range."""
    lat = Lattice([rectangular_wing(2.0, 1.0, 4, 4)])
    with pytest.raises(ValueError, match=match):
        apply_controls(lat, [ctl], defl)
