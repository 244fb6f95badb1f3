"""The ``lqg`` baseline and the benchmark on the linear env (``fidelity="linear"``)."""

import csv

import numpy as np
import pytest

from gustenv.benchmark import BASELINES, LQGBaseline, make_baseline, resolve_controller, \
    run_benchmark


def test_lqg_is_a_baseline_with_its_parameters():
    """``lqg`` resolves to an LQGBaseline (designed lazily, at its first call) with its
    parameters as gains; ``lqg@effort=0.3`` overrides one; bad values name themselves."""
    assert "lqg" in BASELINES
    label, ctrl = resolve_controller("lqg@effort=0.3", "HALE-VK-regular", None)
    assert label == "lqg@effort=0.3" and isinstance(ctrl, LQGBaseline)
    assert ctrl.gains == {"effort": 0.3, "gust_sigma": 0.5} and ctrl.effort == 0.3
    assert make_baseline("lqg", "HALE-VK-regular").gains == {"effort": 1.0, "gust_sigma": 0.5}
    with pytest.raises(ValueError, match="effort -1"):
        make_baseline("lqg", gains={"effort": -1.0})
    with pytest.raises(ValueError, match="unknown controller 'lqr'.*lqg"):
        resolve_controller("lqr", "HALE-VK-regular", None)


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
