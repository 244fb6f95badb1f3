"""Spanwise gust stations of the linear model (``gustenv.linear.spanwise``): the hat basis,
its projection, and an antisymmetric gust against the nonlinear model (docs/verification.md
item 39)."""

import numpy as np
import pytest

from gustenv.linear.spanwise import (expand_inputs, hat_basis, line_weights, parse_channel,
                                     projection, station_offsets)
from gustenv.sim import Simulation

from linear_helpers import DT, RollingGust


def test_hat_basis_is_a_partition_of_unity_reproducing_linear_fields():
    """The hats sum to one everywhere (also beyond the tips), are 1 at their own station, and
    the weighted least-squares projection reproduces any field linear in y between stations
    exactly (piecewise-linear interpolation is exact for it); rows of the projection sum to
    one (a uniform gust drives every station equally)."""
    s = station_offsets(15.0, 5)
    assert np.allclose(s, [-15.0, -7.5, 0.0, 7.5, 15.0])
    y = np.linspace(-20.0, 20.0, 81)
    phi = hat_basis(s, y)
    assert np.allclose(phi.sum(axis=1), 1.0)
    assert np.allclose(hat_basis(s, s), np.eye(5))
    yl = np.linspace(-15.0, 15.0, 31)
    P = projection(s, yl, line_weights(yl))
    assert np.allclose(P.sum(axis=1), 1.0)
    field = 0.3 + 0.02 * yl - 0.01 * np.abs(yl)          # piecewise linear, kinks at 0
    assert np.allclose(P @ field, 0.3 + 0.02 * s - 0.01 * np.abs(s))
    assert expand_inputs(("elevator", "gust_up", "gust_left"), 3) == (
        "elevator", "gust_up_s0", "gust_up_s1", "gust_up_s2", "gust_left")
    assert parse_channel("gust_forward_s2") == ("gust_forward", 2)
    assert parse_channel("gust_left") == ("gust_left", None)
    with pytest.raises(ValueError, match="odd integer"):
        station_offsets(15.0, 4)


def test_antisymmetric_gust_rolls_the_aircraft_like_the_nonlinear_model(
        small_model, small_trim, small_linear):
    """A gust antisymmetric across the span (0.25 m/s at the tips, 20 m 1 - cos along the
    path): the nonlinear model (FSI tolerance 1e-6) rolls and loads the wings antisymmetrically;
    the linear model with three spanwise stations reproduces the antisymmetric root OOP
    (right - left) / 2 and the roll rate p within 5 % relative RMS over 5 s (measured 1.2 %
    and 0.75 %; the 3 % of item 35 for the symmetric gust's OOP, with margin for this
    smaller, 1.8 N m signal), while a centreline gust input would see no gust at all."""
    lin = small_linear
    assert lin.info["gust_stations"].size == 3
    wind = RollingGust(0.25, 20.0, -2.0, 15.0)
    sim = Simulation(small_model, wind, dt=DT, wake_panels=4, trim_result=small_trim,
                     heading=np.pi, position=(0.0, 0.0, 10.0), rate_limits=False,
                     fsi_tol=1e-6)
    ref = small_trim.root_loads()
    n = 50
    loads, p = [], []
    for _ in range(n):
        loads.append(sim.step().root_loads - ref)
        p.append(sim.flight_state()["omega_A"][0])
    loads, p = np.array(loads), np.array(p)
    out = lin.simulate(wind, n * DT, position=(0.0, 0.0, 10.0), heading=np.pi,
                       mean_wind=np.zeros(3))["y"][1:]
    i = lin.output_index
    anti_nl = 0.5 * (loads[:, 0, 1] - loads[:, 1, 1])
    anti_lin = 0.5 * (out[:, i["oop_right"]] - out[:, i["oop_left"]])

    def rel(a, b):
        return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b ** 2)))

    assert np.abs(anti_nl).max() > 1.0                # N m (peak 1.77 N m)
    assert np.abs(p).max() > 1e-2                     # rad/s (peak 0.0155 rad/s)
    assert rel(anti_lin, anti_nl) < 0.05
    assert rel(out[:, i["p"]], p) < 0.05
