"""The recorder's spanwise channels (issue 19): incident wind and lift at every wing station,
and the root loads by SHARPy's element-centre formula in flight."""

import numpy as np
import pytest

from gustenv.sim import Recorder, Simulation
from gustenv.sim.loads import MIRROR, sharpy_element_loads
from gustenv.sim.recorder import SPANWISE_CHANNELS, lift_direction
from gustenv.wind import von_karman


@pytest.fixture(scope="module")
def flight(sharpy_trim):
    """The trimmed `sharpy` HALE, 4 steps into regular von Kármán turbulence, recorded."""
    wind = von_karman("regular", seed=3, duration=20.0)
    sim = Simulation(sharpy_trim.model, wind=wind, trim_result=sharpy_trim,
                     position=(0.0, 0.0, 10.0), heading=np.pi)
    rec = Recorder(spanwise=True)
    rec.record(sim)
    t0 = {"sharpy": rec.arrays()["root_loads_sharpy"][0].copy()}
    for _ in range(4):
        sim.step()
        rec.record(sim)
    return sim, rec, t0


def test_station_lift_sums_to_the_wing_lift(flight):
    """docs/verification.md item 31: the lift lumped on the stations of each wing sums to that
    wing's lift from its UVLM panel forces (projected on the same lift direction) within 1 %;
    the wings together carry about the aircraft's weight (78.25 kg x 9.81, +-15 %: tail
    download and the gusts of 4 steps)."""
    sim, rec, _ = flight
    lift = rec.arrays()["station_lift"][-1]                      # (2, S) [N]
    e_L = lift_direction(sim)
    for k, s in enumerate(sim.model.surfaces[:2]):
        wing = float(sim.uvlm.result.surface_panel_forces(s.name).reshape(-1, 3).sum(0) @ e_L)
        assert lift[k].sum() == pytest.approx(wing, rel=1e-2)
        assert lift[k].shape == (s.nodes.size,)
    weight = sim.model.beam.total_mass() * 9.81
    assert lift.sum() == pytest.approx(weight, rel=0.15)


def test_station_wind_is_the_wind_at_the_wing_nodes(flight):
    """The incident-wind channel is the field sampled at each station's beam node; the
    von Kármán field is uniform across the span, so every station sees the same wind."""
    sim, rec, _ = flight
    a = rec.arrays()
    w = a["station_wind"][-1]                                     # (2, S, 3)
    pts = sim.state.pos[sim.model.surfaces[0].nodes]
    np.testing.assert_allclose(w[0], sim.wind.velocity(pts, sim.t), rtol=0, atol=1e-12)
    assert np.ptp(w[..., 0]) < 0.2        # uniform in y, z; only the chordwise offsets differ
    assert set(SPANWISE_CHANNELS) <= set(a)
    span = a["station_span"][0]
    assert span[0, 0] == pytest.approx(0.0, abs=1e-9) and span[0, -1] > 14.0


def test_in_flight_sharpy_formula_at_t0_equals_the_trim_state_value(flight, sharpy_trim):
    """docs/verification.md items 18 and 31: SHARPy's element-centre root loads of the flight
    state rewritten in frame A, at t = 0, equal the formula on the trim state (to 1e-6 N m),
    and the in-plane value is SHARPy's +492 N m within 3 %."""
    sim, _, t0 = flight
    model = sim.model
    want = np.array([sharpy_element_loads(model, sharpy_trim.state, e)[3:]
                     for e in model.root_elements]) * MIRROR
    np.testing.assert_allclose(t0["sharpy"], want, rtol=0, atol=1e-6)
    assert t0["sharpy"][0, 2] == pytest.approx(492.0, rel=0.03)
    assert t0["sharpy"][0, 1] == pytest.approx(-1722.0, rel=0.03)
