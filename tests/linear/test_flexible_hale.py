"""The committed linear model of the flexible HALE (``docs/linear/hale_flexible_rom.npz``,
made by ``docs/linear/make_rom.py``) against fresh nonlinear flights (docs/verification.md
item 33). Slow: each nonlinear flight is 6-20 s of the default HALE."""

from pathlib import Path

import numpy as np
import pytest

from gustenv.linear import LinearModel

ROM = Path(__file__).resolve().parents[2] / "docs" / "linear" / "hale_flexible_rom.npz"

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def flexible():
    from gustenv.envs.cache import get_model, get_trim

    model = get_model("flexible")
    tr = get_trim(model, airspeed=10.0, rho=1.225, gravity=9.81, dt=0.025, wake_panels=20)
    return model, tr, LinearModel.load(ROM)


def _fly(model, tr, wind, duration, fsi_tol=1e-4):
    from gustenv.sim import Simulation

    sim = Simulation(model, wind, dt=0.025, trim_result=tr, position=(0.0, 0.0, 10.0),
                     heading=np.pi, rate_limits=False, fsi_tol=fsi_tol)
    ref = tr.root_loads()
    return np.array([sim.step().root_loads - ref for _ in range(int(round(duration / 0.025)))])


def _rel_rms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b ** 2)))


def test_small_gust_within_3_percent(flexible):
    """0.25 m/s, 10 m vertical 1 - cos gust, 6 s, against the converged nonlinear model (FSI
    tolerance 1e-6; at the env's 1e-4 the reference's own torsion error is 4.3 %): the root
    OOP increment of the linear model within 3 % relative RMS (item 33; measured 1.1 %), and
    within 1 % of the odd part (NL(+a) - NL(-a)) / 2 for OOP and torsion (item 38; measured
    0.19 % and 0.43 %). Torsion against the full nonlinear response is held to 3.5 %:
    measured 3.00 %, its floor the nonlinear response's even part, 3.02 %
    (docs/linear/README.md)."""
    from gustenv.wind import one_minus_cosine_gust

    model, tr, lin = flexible
    gust = one_minus_cosine_gust(10.0, 0.25, 5.0, axis=(-1.0, 0.0, 0.0))
    nl = _fly(model, tr, gust, 6.0, fsi_tol=1e-6)
    minus = _fly(model, tr, one_minus_cosine_gust(10.0, -0.25, 5.0, axis=(-1.0, 0.0, 0.0)),
                 6.0, fsi_tol=1e-6)
    odd = 0.5 * (nl - minus)
    y = lin.simulate(gust, 6.0, position=(0.0, 0.0, 10.0), heading=np.pi,
                     mean_wind=np.zeros(3))["y"][1:]
    i = lin.output_index
    assert _rel_rms(y[:, i["oop_right"]], nl[:, 0, 1]) < 0.03
    assert _rel_rms(y[:, i["torsion_right"]], nl[:, 0, 0]) < 0.035
    assert _rel_rms(y[:, i["oop_right"]], odd[:, 0, 1]) < 0.01
    assert _rel_rms(y[:, i["torsion_right"]], odd[:, 0, 0]) < 0.01


def test_mild_von_karman_oop_rms_within_10_percent(flexible):
    """Mild von Karman turbulence (seed 0), 20 s from (0, 0, 10 m) into the wind: the OOP
    RMS of the linear and nonlinear models within 10 % on the same field (item 33)."""
    from gustenv.wind import von_karman

    model, tr, lin = flexible
    field = von_karman("mild", seed=0)
    nl = _fly(model, tr, field, 20.0)
    y = lin.simulate(field, 20.0, position=(0.0, 0.0, 10.0), heading=np.pi)["y"][1:]
    ratio = np.std(y[:, lin.output_index["oop_right"]]) / np.std(nl[:, 0, 1])
    assert abs(ratio - 1.0) < 0.10


def test_antisymmetric_gust_on_the_flexible_hale(flexible):
    """The gust of test_spanwise (linear across the span, 0.25 m/s at the tips, 10 m
    1 - cos) on the flexible HALE against the nonlinear model (FSI 1e-6), 6 s: antisymmetric
    root OOP (right - left) / 2 (peak 0.63 N m: the free aircraft rolls away from it) and
    roll rate (peak 0.0147 rad/s) of the committed three-station model within 5 % relative
    RMS (item 39; measured 1.0 % and 0.07 %)."""
    from linear_helpers import RollingGust

    model, tr, lin = flexible
    wind = RollingGust(0.25, 10.0, -5.0, 15.4)
    from gustenv.sim import Simulation

    sim = Simulation(model, wind, dt=0.025, trim_result=tr, position=(0.0, 0.0, 10.0),
                     heading=np.pi, rate_limits=False, fsi_tol=1e-6)
    ref = tr.root_loads()
    loads, p = [], []
    for _ in range(240):
        loads.append(sim.step().root_loads - ref)
        p.append(sim.flight_state()["omega_A"][0])
    loads, p = np.array(loads), np.array(p)
    y = lin.simulate(wind, 6.0, position=(0.0, 0.0, 10.0), heading=np.pi,
                     mean_wind=np.zeros(3))["y"][1:]
    i = lin.output_index
    anti_nl = 0.5 * (loads[:, 0, 1] - loads[:, 1, 1])
    anti = 0.5 * (y[:, i["oop_right"]] - y[:, i["oop_left"]])
    assert np.abs(anti_nl).max() > 0.3 and np.abs(p).max() > 0.01     # N m, rad/s
    assert _rel_rms(anti, anti_nl) < 0.05
    assert _rel_rms(y[:, i["p"]], p) < 0.05
