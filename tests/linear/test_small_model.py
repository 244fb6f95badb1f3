"""The linear model of the small HALE against its nonlinear model (docs/verification.md
item 35), and the bad-input errors of ``linearise``."""

import dataclasses

import numpy as np
import pytest

from gustenv.errors import ModelOrderError, TrimError
from gustenv.linear import linearise
from gustenv.sim import Simulation
from gustenv.wind import one_minus_cosine_gust

from linear_helpers import DT, SMALL_LINEAR


def _rel_rms(lin, ref):
    return float(np.sqrt(np.mean((lin - ref) ** 2)) / np.sqrt(np.mean(ref ** 2)))


def test_small_gust_matches_the_nonlinear_model(small_model, small_trim, small_linear):
    """A 0.25 m/s, 20 m 1 - cos vertical gust: root OOP increment of the linear model within
    3 % relative RMS of the nonlinear coupled model's (FSI tolerance 1e-6) over 5 s, torsion
    within 8 % (docs/verification.md item 35). The linear model never saw a 1 - cos gust: it
    superposes pulse responses of the gust lead point, the gust linearly interpolated between
    samples U dt = 1 m apart at this test's dt = 0.1 s; the torsion, driven by the chordwise
    distribution of the gust over the 1 m chord, feels that sampling most (5.8 % measured)."""
    lin = small_linear
    heading = np.pi                   # flying along -x: the gust starts 2 m ahead, x = -2 m
    gust = one_minus_cosine_gust(20.0, 0.25, 2.0, axis=(-1.0, 0.0, 0.0))
    sim = Simulation(small_model, gust, dt=DT, wake_panels=4, trim_result=small_trim,
                     heading=heading, position=(0.0, 0.0, 10.0), rate_limits=False,
                     fsi_tol=1e-6)
    ref = small_trim.root_loads()
    n = 50
    nl = np.array([sim.step().root_loads - ref for _ in range(n)])
    out = lin.simulate(gust, n * DT, position=(0.0, 0.0, 10.0), heading=heading,
                       mean_wind=np.zeros(3))
    i = lin.output_index
    for comp, k, tol in (("oop", 1, 0.03), ("torsion", 0, 0.08)):
        y = out["y"][1:, i[f"{comp}_right"]]
        assert np.abs(nl[:, 0, k]).max() > 0.5       # the gust loads the wing (N m)
        assert _rel_rms(y, nl[:, 0, k]) < tol, comp


def test_unconverged_trim_raises(small_model, small_trim):
    """A trim whose residual exceeds the tolerance is refused, naming the residual."""
    bad = dataclasses.replace(small_trim, residual=np.array([0.5, 0.0, 0.0]))
    with pytest.raises(TrimError, match=r"max 0\.5 > tolerance 0\.001"):
        linearise(small_model, wake_panels=4, trim_result=bad, **SMALL_LINEAR)


def test_order_larger_than_the_full_model_raises(small_model, small_trim, small_linear):
    """Asking for more states than the identified full model has names the excess (the
    pulse responses are cached: nothing is flown again)."""
    full = small_linear.info["full_order"]
    with pytest.raises(ModelOrderError, match=f"exceeds it by {1000 - full}"):
        linearise(small_model, wake_panels=4, trim_result=small_trim, order=1000,
                  **SMALL_LINEAR)


def test_modes_are_stable_and_named(small_linear):
    """The reduced model is stable (balanced truncation of a stable realisation) and its
    modes carry frequencies, damping and a name."""
    modes = small_linear.eigen()
    assert modes and all(abs(m.z) < 1 for m in modes)
    assert all(m.name for m in modes)
    assert all(np.isfinite(m.frequency) and np.isfinite(m.damping) for m in modes)
