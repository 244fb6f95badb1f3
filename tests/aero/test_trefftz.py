"""Trefftz-plane induced drag: docs/verification.md item 29."""

import numpy as np
import pytest

from gustenv.aero import UVLM, Lattice, SurfaceGrid, trefftz_loads

from aero_helpers import rectangular_wing, uniform_flow
from test_steady import FREESTREAM, LIFT_DIR, _elliptic

RHO = 1.225


@pytest.mark.parametrize("aspect_ratio", [4, 8, 16])
def test_trefftz_elliptic_wing(aspect_ratio):
    """docs/verification.md item 29: elliptic flat plate (8 × 40 panels) at α = 1°: Trefftz-plane
    induced drag CDi = CL²/(π AR) within 0.5 % (measured e = 0.9975, 0.9984, 0.9991 for AR 4, 8,
    16) and Trefftz lift = near-field lift within 0.1 %."""
    lattice, area = _elliptic(aspect_ratio, 8, 40)
    res = UVLM(lattice, dt=1.0, rho=RHO, background=uniform_flow(FREESTREAM)).steady()
    q = 0.5 * RHO * area
    cl = res.force @ LIFT_DIR / q
    drag, lift = trefftz_loads(res, FREESTREAM, RHO)
    assert drag / q == pytest.approx(cl**2 / (np.pi * aspect_ratio), rel=0.005)
    assert lift / q == pytest.approx(cl, rel=1e-3)


def test_trefftz_independent_of_frame_and_column_order():
    """Rotating the whole problem, or flipping the spanwise column order, leaves the Trefftz
    drag unchanged (1e-9 relative): it depends only on the wake's projected geometry and its
    circulation, and is positive for a lifting wing."""
    wing = rectangular_wing(8.0, 1.0, 4, 16)
    res = UVLM(Lattice([wing]), dt=1.0, background=uniform_flow(FREESTREAM)).steady()
    d0, _ = trefftz_loads(res, FREESTREAM, RHO)
    assert d0 > 0
    flipped = Lattice([SurfaceGrid("wing", wing.vertices[:, ::-1].copy())])
    res_f = UVLM(flipped, dt=1.0, background=uniform_flow(FREESTREAM)).steady()
    assert trefftz_loads(res_f, FREESTREAM, RHO)[0] == pytest.approx(d0, rel=1e-9)
    c, s = np.cos(0.3), np.sin(0.3)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.array(
        [[1.0, 0.0, 0.0], [0.0, np.cos(0.2), -np.sin(0.2)], [0.0, np.sin(0.2), np.cos(0.2)]])
    res_r = UVLM(Lattice([wing]).transformed(rot, (1.0, -2.0, 3.0)), dt=1.0,
                 background=uniform_flow(rot @ FREESTREAM)).steady()
    assert trefftz_loads(res_r, rot @ FREESTREAM, RHO)[0] == pytest.approx(d0, rel=1e-9)


def test_trefftz_bad_input():
    """A zero or non-finite free stream, or a non-positive density, raises ValueError."""
    wing = rectangular_wing(4.0, 1.0, 2, 4)
    res = UVLM(Lattice([wing]), dt=1.0, background=uniform_flow(FREESTREAM)).steady()
    with pytest.raises(ValueError, match="freestream"):
        trefftz_loads(res, [0.0, 0.0, 0.0], RHO)
    with pytest.raises(ValueError, match="freestream"):
        trefftz_loads(res, [np.nan, 0.0, 0.0], RHO)
    with pytest.raises(ValueError, match="rho"):
        trefftz_loads(res, FREESTREAM, 0.0)
