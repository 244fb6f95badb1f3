"""The ``lqg`` baseline and the benchmark on the linear env (``fidelity="linear"``)."""

import csv

import numpy as np
import pytest

import scipy.linalg as sla

from gustenv.benchmark import BASELINES, LQGBaseline, make_baseline, resolve_controller, \
    run_benchmark
from gustenv.linear import GustModel, LinearModel, LQGController


def test_lqg_is_a_baseline_with_its_parameters():
    """``lqg`` resolves to an LQGBaseline (designed lazily, at its first call) with its
    parameters as gains; ``lqg@effort=0.3`` overrides one; bad values name themselves."""
    assert "lqg" in BASELINES
    label, ctrl = resolve_controller("lqg@effort=0.3", "HALE-VK-regular", None)
    assert label == "lqg@effort=0.3" and isinstance(ctrl, LQGBaseline)
    assert ctrl.gains == {"effort": 0.3} and ctrl.effort == 0.3
    assert make_baseline("lqg", "HALE-VK-regular").gains == {"effort": 1.0}
    with pytest.raises(ValueError, match="effort -1"):
        make_baseline("lqg", gains={"effort": -1.0})
    with pytest.raises(ValueError, match="unknown controller 'lqr'.*lqg"):
        resolve_controller("lqr", "HALE-VK-regular", None)


def _station_model(stations=(-15.0, 0.0, 15.0)):
    """A 2-state LinearModel with the forward and vertical gusts at ``stations`` and one
    lateral gust: only its gust names and station offsets matter to the gust model."""
    k = len(stations)
    inputs = ("elevator", *(f"gust_forward_s{j}" for j in range(k)), "gust_left",
              *(f"gust_up_s{j}" for j in range(k)))
    m = len(inputs)
    return LinearModel(0.5 * np.eye(2), np.ones((2, m)), np.ones((1, 2)), np.zeros((1, m)),
                       0.05, inputs, ("oop_right",),
                       {"gust_stations": np.array(stations),
                        "gust_line": np.column_stack([np.zeros(7), np.linspace(-16, 16, 7),
                                                      np.zeros(7)])})


def test_gust_model_statistics():
    """The gust process of the LQG estimator (docs/verification.md item 44): its
    stationary covariance (discrete Lyapunov equation) is the modelled Sigma: sigma^2 at
    every station; von Karman (MIL-HDBK-1797 at 10 m: L_u = 67.37 m, L_w = 5 m, item 19;
    sigma_u = TI U10 = 0.1074 * 5.41 m/s) one gust across the
    span (stations fully correlated); Kaimal (IEC 61400-1: L_u = 8.1 * 0.7 * 10 m = 56.7 m,
    coherence exp(-10 * 0.12 r / L_u) at f -> 0) the u stations 15 m apart correlated by
    exp(-1.2 * 15 / 56.7) = 0.728 and w stations independent; the transition
    exp(-V dt / L) of a first-order (Dryden) filter met at V = 10 m/s."""
    model = _station_model()
    vk = GustModel.for_source("vonkarman", "regular")
    assert vk.sigma[0] == pytest.approx(0.1074 * 5.41)
    assert vk.length[0] == pytest.approx(67.37, abs=0.01) and vk.length[2] == 5.0
    phi, W = vk.process(model, 0.05)
    sigma = sla.solve_discrete_lyapunov(phi, W)
    iu, iw = [0, 1, 2], [4, 5, 6]           # model.gusts: forward s0-s2, left, up s0-s2
    assert np.allclose(sigma[np.ix_(iu, iu)], vk.sigma[0] ** 2)
    assert np.allclose(sigma[np.ix_(iw, iw)], vk.sigma[2] ** 2)
    assert np.allclose(sigma[np.ix_(iu, iw)], 0.0)
    assert np.diag(phi)[0] == pytest.approx(np.exp(-10.0 * 0.05 / 67.366), rel=1e-4)
    assert np.diag(phi)[-1] == pytest.approx(np.exp(-10.0 * 0.05 / 5.0))
    ka = GustModel.for_source("kaimal", "severe")
    phi, W = ka.process(model, 0.05)
    sigma = sla.solve_discrete_lyapunov(phi, W)
    s_u, s_w = ka.sigma[0], ka.sigma[2]
    assert s_w == pytest.approx(0.5 * s_u) and ka.length[0] == pytest.approx(56.7)
    assert sigma[0, 1] / s_u ** 2 == pytest.approx(np.exp(-1.2 * 15.0 / 56.7))
    assert np.allclose(sigma[np.ix_(iw, iw)], s_w ** 2 * np.eye(3))
    les = GustModel.for_source("les", "regular")
    assert les.spanwise[2] == pytest.approx(0.66 * 7.0 / 1.2)
    with pytest.raises(ValueError, match="sigma"):
        GustModel((-1.0, 1.0, 1.0), (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="steps"):
        LQGController(model, {"elevator": 0.1}, steps=0)


@pytest.mark.slow
def test_benchmark_on_the_linear_env(tmp_path, cache_env):
    """Open loop, load feedback and LQG on the small HALE's linear model (3 s episode of
    regular von Karman, seed 5001; the model is built once into the session cache, ~30 s
    when tests/linear has not built it yet). Physics (docs/benchmark/README.md, the nonlinear
    leaderboard: load feedback -22 % OOP, +10 % torsion): symmetric ailerons proportional to
    the root OOP deviation cut its RMS and raise root torsion. The leaderboard names the
    linear fidelity."""
    from gustenv.aircraft import hale
    from gustenv.sim import build_model

    from linear_helpers import DT, SMALL, SMALL_LINEAR

    opts = {k: v for k, v in SMALL_LINEAR.items() if k != "dt"}
    over = dict(aircraft=build_model(hale("flexible", **SMALL)), wake_panels=4, dt=DT,
                control_dt=DT, fidelity="linear", linear_options=opts)
    rows = run_benchmark("HALE-VK-regular", ["none", "load_feedback@k_oop=1", "lqg"],
                         seeds=[5001], duration=3.0, output_dir=tmp_path,
                         env_overrides=over, progress=False)
    by = {r["controller"]: r for r in rows}
    assert set(by) == {"none", "load_feedback@k_oop=1", "lqg"}
    lf = by["load_feedback@k_oop=1"]
    assert lf["oop_rms_change_pct"] < -5.0 and lf["torsion_rms_change_pct"] > 0.0
    assert np.isfinite(by["lqg"]["oop_rms"]) and by["lqg"]["aileron_rms_deg"] > 0.0
    assert all(r["terminations"] == 0 for r in rows)
    assert "'fidelity': 'linear'" in (tmp_path / "leaderboard.md").read_text()
    assert len(list(csv.DictReader(open(tmp_path / "leaderboard.csv")))) == 3


@pytest.mark.slow
def test_lqg_does_not_raise_oop_on_the_validation_seeds(cache_env):
    """The LQG with the von Karman gust model (one spanwise-correlated first-order process
    per component, gustenv/linear/control.py) on the small HALE's linear model, designed at
    the agent step of two physics steps: on the four validation seeds of HALE-VK-regular
    (10 s episodes) it lowers the root OOP RMS against open loop without raising the root
    torsion RMS (by more than 2 %), and no episode terminates. The requirement (issue 20):
    with the gust stations as independent white noise and the model stepped once per agent
    step the LQG raised OOP RMS by 25 % and torsion by 46 % on the full model's linear env
    (docs/benchmark/lqg_linear_check.md). On this small model (measured) open loop
    56.3 / 4.93 N m, LQG 43.4 / 4.80 N m; the white-noise design 44.3 / 5.94 N m (+20 %
    torsion)."""
    from gustenv.aircraft import hale
    from gustenv.benchmark import fly_episode, get_task
    from gustenv.benchmark.metrics import episode_metrics
    from gustenv.sim import build_model

    from linear_helpers import DT, SMALL, SMALL_LINEAR

    opts = {k: v for k, v in SMALL_LINEAR.items() if k != "dt"}
    task = get_task("HALE-VK-regular")
    env = task.make_env(10.0, aircraft=build_model(hale("flexible", **SMALL)), wake_panels=4,
                        dt=DT, control_dt=2 * DT, fidelity="linear", linear_options=opts)
    lqg = make_baseline("lqg", task)
    m = {name: [episode_metrics(fly_episode(env, c, s)) for s in task.validation_seeds]
         for name, c in (("none", make_baseline("none", task)), ("lqg", lqg))}
    assert lqg._ctrl.steps == 2
    mean = {k: {q: np.mean([e[q] for e in v]) for q in v[0]} for k, v in m.items()}
    assert mean["lqg"]["oop_rms"] < mean["none"]["oop_rms"]
    assert mean["lqg"]["torsion_rms"] < 1.02 * mean["none"]["torsion_rms"]
    assert mean["lqg"]["terminated"] == 0.0
