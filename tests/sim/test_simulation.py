"""Coupled free flight: trimmed flight holds, free fall, a 1 - cos gust (issue 5)."""

import numpy as np
import pytest

from gustenv.errors import ConvergenceError
from gustenv.sim import Recorder, Simulation
from gustenv.structure import linear_momentum
from gustenv.wind import UniformWind, one_minus_cosine_gust


def test_trimmed_aircraft_stays_trimmed_in_still_air(sharpy_trim):
    """A trimmed aircraft in still air stays trimmed: after 0.5 s the altitude moves < 1 mm,
    pitch < 0.005 deg and root OOP < 1 N m (the gust below moves them by ~0.2 m, ~1 deg and
    ~280 N m); it flies level into the (zero) wind at the trim airspeed."""
    sim = Simulation(sharpy_trim.model, trim_result=sharpy_trim)
    rec = Recorder()
    sim.run(0.5, recorder=rec)
    a = rec.arrays()
    assert abs(a["position"][-1, 2] - 10.0) < 1e-3
    assert np.abs(np.rad2deg(a["pitch"] - a["pitch"][0])).max() < 5e-3
    assert np.abs(a["root_loads"][:, 0, 1] - a["root_loads"][0, 0, 1]).max() < 1.0
    assert a["airspeed"][-1] == pytest.approx(10.0, abs=1e-3)
    assert a["position"][-1, 0] == pytest.approx(-5.0, abs=2e-3)       # 0.5 s at 10 m/s
    assert a["heading"][0] == pytest.approx(np.pi)


def test_free_fall_through_the_coupled_path(sharpy_trim):
    """docs/verification.md item 8 through the full coupled step: with the air made ~1e-12 as dense
    the aircraft's linear momentum changes only by gravity, p(t) = p0 - M g t z (M = 78.25 kg),
    to 1e-6 of the weight impulse, and the FSI converges at once (thrust switched off): in
    two iterations with the beam converged every iteration, in three with one Newton
    correction per iteration (the default), as the structure's own Newton needs."""
    sim = Simulation(sharpy_trim.model, trim_result=sharpy_trim, rho=1.225e-12)
    beam = sim.model.beam
    sim.step({"thrust": 0.0})  # Newmark averages the loads of a step: start once thrust is off
    p0, t0 = linear_momentum(beam, sim.state), sim.t
    for _ in range(8):
        sim.step()
    p = linear_momentum(beam, sim.state)
    impulse = 78.25 * 9.81 * (sim.t - t0)
    np.testing.assert_allclose(p - p0, [0.0, 0.0, -impulse], atol=1e-6 * impulse)
    assert max(sim.fsi_history) <= 3


def test_bad_controls(sharpy_trim):
    """NaN or out-of-range commands and unknown controls are rejected, naming them."""
    sim = Simulation(sharpy_trim.model, trim_result=sharpy_trim)
    with pytest.raises(ValueError, match="not finite"):
        sim.step({"elevator": np.nan})
    with pytest.raises(ValueError, match="limit"):
        sim.step({"aileron_left": 1.0})
    with pytest.raises(ValueError, match="unknown control"):
        sim.step({"flap": 0.0})
    with pytest.raises(ValueError, match="relaxation"):
        Simulation(sharpy_trim.model, trim_result=sharpy_trim, relaxation=0.0)


def test_fsi_non_convergence_is_a_named_error(sharpy_trim):
    """A coupling that cannot converge in the allowed iterations raises ConvergenceError with
    the residual history (here: one iteration allowed while a gust hits)."""
    gust = one_minus_cosine_gust(10.0, 2.0, -10.0)
    sim = Simulation(sharpy_trim.model, wind=gust, trim_result=sharpy_trim, max_fsi=1)
    with pytest.raises(ConvergenceError) as err:
        for _ in range(20):
            sim.step()
    assert err.value.solver == "FSI coupling" and err.value.iterations == 1


@pytest.mark.slow
def test_one_minus_cosine_gust_response(sharpy_trim):
    """Issue 5 / SHARPy: a 10 m, 2 m/s vertical 1 - cos gust met at 10 m/s raises the root
    bending from -1.72 kN m (trim) to a peak of about -2.0 kN m; the aircraft climbs and stays
    flyable (pitch excursion < 10 deg, airspeed within 10 %)."""
    gust = one_minus_cosine_gust(10.0, 2.0, -15.0)
    sim = Simulation(sharpy_trim.model, wind=gust, trim_result=sharpy_trim)
    rec = Recorder()
    sim.run(3.0, recorder=rec)
    a = rec.arrays()
    oop = a["root_loads"][:, 0, 1]
    assert -2150 < oop.min() < -1900
    assert oop.argmin() * sim.dt == pytest.approx(1.0, abs=0.25)   # gust centre at 1.05 s
    assert a["position"][-1, 2] > 10.5
    assert np.abs(np.rad2deg(a["pitch"] - a["pitch"][0])).max() < 10
    assert np.abs(a["airspeed"] / 10.0 - 1).max() < 0.1


@pytest.mark.slow
def test_still_air_10_seconds(sharpy_trim):
    """Trimmed flight in still air for 10 s: altitude drift < 5 cm and pitch drift < 0.1 deg,
    far below the gust response (1.8 m climb, ~5 deg pitch)."""
    sim = Simulation(sharpy_trim.model, wind=UniformWind(), trim_result=sharpy_trim)
    rec = Recorder()
    sim.run(10.0, recorder=rec)
    a = rec.arrays()
    assert np.abs(a["position"][:, 2] - 10.0).max() < 0.05
    assert np.abs(np.rad2deg(a["pitch"] - a["pitch"][0])).max() < 0.1


def test_trim_method_restarts_from_the_trimmed_state(sharpy_trim):
    """DESIGN.md contract `Simulation(...).trim()`: re-trimming restarts the flight at t = 0
    from the trimmed state (same root loads as the trim), and a new airspeed gives a new trim
    (faster flight needs less angle of attack: alpha(12 m/s) < alpha(10 m/s))."""
    sim = Simulation(sharpy_trim.model, trim_result=sharpy_trim)
    sim.step()
    res = sim.trim()
    assert sim.t == 0.0 and res is sharpy_trim
    np.testing.assert_allclose(sim.root_loads(), sharpy_trim.root_loads(), atol=1e-6)
    fast = sim.trim(airspeed=12.0)
    assert fast.alpha < sharpy_trim.alpha
    assert sim.flight_state()["airspeed"] == pytest.approx(12.0, abs=1e-9)
    assert sim.config.airspeed == 12.0 and sim.config.wake_panels == 20   # the rest kept


def test_config_is_validated_and_rebuilds_the_simulation(sharpy_trim):
    """The settings are one frozen SimulationConfig: bad values raise naming the field and
    its range, an unknown keyword raises naming the valid ones, and ``Simulation(model,
    config=sim.config)`` starts the same flight as the keyword form (equal root loads after
    a step, to round-off)."""
    import dataclasses

    from gustenv.sim import SimulationConfig

    for bad, match in (({"dt": 0.0}, "dt must be finite and > 0"),
                       ({"wake_panels": 2.5}, "wake_panels must be an integer"),
                       ({"fsi_criterion": "energy"}, "fsi_criterion must be one of"),
                       ({"position": (0.0, np.nan, 10.0)}, "position must be 3 finite"),
                       ({"numerics": {"bound": "direct"}}, "numerics must be")):
        with pytest.raises(ValueError, match=match):
            SimulationConfig(**bad)
    with pytest.raises(TypeError, match=r"unknown simulation setting\(s\) \['fsi_tolerance'\]"
                                        r".*valid: \[.*'fsi_tol'"):
        Simulation(sharpy_trim.model, trim_result=sharpy_trim, fsi_tolerance=2e-4)
    sim = Simulation(sharpy_trim.model, trim_result=sharpy_trim, fsi_tol=2e-4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sim.config.dt = 0.01
    again = Simulation(sharpy_trim.model, config=SimulationConfig(fsi_tol=2e-4),
                       trim_result=sharpy_trim)
    assert again.config == sim.config and again.fsi_tol == 2e-4
    np.testing.assert_allclose(again.step().root_loads, sim.step().root_loads, rtol=0,
                               atol=1e-12 * abs(sharpy_trim.root_loads()).max())


def test_single_newton_correction_per_fsi_iteration_matches_the_converged_beam(sharpy_trim):
    """The default FSI scheme (one structural Newton correction per FSI iteration) solves the
    same discrete equations as the classic one (beam converged every FSI iteration): through
    1.5 s of regular-case von Kármán turbulence the root moments agree to 1e-3 of the root
    OOP moment (both stop at SHARPy's 1e-4 state tolerance, so they differ at that level)."""
    from gustenv.wind import von_karman

    wind = von_karman("regular", seed=3, duration=20.0)
    runs = {}
    for mode in ("single", "converged"):
        sim = Simulation(sharpy_trim.model, wind=wind, trim_result=sharpy_trim,
                         beam_iterations=mode)
        runs[mode] = np.array([sim.step().root_loads for _ in range(60)])
    oop = abs(runs["converged"][0, 0, 1])
    assert np.ptp(runs["converged"][:, 0, 1]) > 20.0          # the turbulence does load it
    np.testing.assert_allclose(runs["single"], runs["converged"], atol=1e-3 * oop)
    with pytest.raises(ValueError, match="beam_iterations"):
        Simulation(sharpy_trim.model, trim_result=sharpy_trim, beam_iterations="newton")


def test_default_uvlm_reuse_matches_the_exact_solves(sharpy_trim):
    """The coupled step's UVLM numerics (``UVLMNumerics.coupled()``: refined bound solves,
    far wake in float32 with distant rows merged, far wake and first wake row reused within a
    step's FSI iterations) against exact solves (``UVLMNumerics.exact()``): through 1 s of
    regular von Kármán turbulence the root moments agree to 2e-4 of the root OOP moment
    (measured 3e-5 on the flexible aircraft)."""
    from gustenv.aero import UVLMNumerics
    from gustenv.wind import von_karman

    wind = von_karman("regular", seed=5, duration=20.0)
    runs = []
    for num in (UVLMNumerics.coupled(), UVLMNumerics.exact()):
        sim = Simulation(sharpy_trim.model, wind=wind, trim_result=sharpy_trim, numerics=num)
        runs.append(np.array([sim.step().root_loads for _ in range(40)]))
    oop = abs(runs[1][0, 0, 1])
    assert np.ptp(runs[1][:, 0, 1]) > 10.0
    np.testing.assert_allclose(runs[0], runs[1], atol=2e-4 * oop)
