"""`gustenv benchmark` on short episodes: the leaderboard files, resumable episodes, policy
folders and the errors for unknown tasks, controllers and mismatched policies."""

import csv
import json

import numpy as np
import pytest

from gustenv.benchmark import run_benchmark
from gustenv.cli import main

REQUIRED = {"controller", "oop_rms", "oop_rms_change_pct", "oop_peak", "torsion_rms",
            "torsion_rms_change_pct", "max_altitude_deviation", "terminations"}


def test_cli_writes_the_leaderboard(tmp_path, capsys, cache_env):
    """One 0.25 s episode of open loop and load feedback (full aircraft): leaderboard.csv has
    the issue's columns, one row per controller, open loop at 0 % change against itself;
    leaderboard.md and the three plots exist; a rerun reuses the flown episodes."""
    out = tmp_path / "lb"
    args = ["-q", "benchmark", "--task", "HALE-VK-regular", "--controllers",
            "none,load_feedback", "--episodes", "1", "--duration", "0.25", "-o", str(out)]
    assert main(args) == 0
    rows = list(csv.DictReader(open(out / "leaderboard.csv")))
    assert REQUIRED <= set(rows[0]) and [r["controller"] for r in rows] == ["none",
                                                                          "load_feedback"]
    assert float(rows[0]["oop_rms_change_pct"]) == 0.0 and float(rows[0]["oop_rms"]) > 0
    assert rows[0]["terminations"] == "0"
    for f in ("leaderboard.md", "oop_histories.png", "load_psd.png", "actuator_use.png"):
        assert (out / f).stat().st_size > 0
    assert "HALE-VK-regular" in (out / "leaderboard.md").read_text()
    stamp = {p.name: p.stat().st_mtime_ns for p in (out / "episodes").iterdir()}
    assert len(stamp) == 2
    assert main(args) == 0
    assert stamp == {p.name: p.stat().st_mtime_ns for p in (out / "episodes").iterdir()}


def test_cli_errors_list_the_valid_choices(tmp_path, capsys, cache_env):
    """An unknown task lists the tasks; an unknown controller lists the baselines."""
    assert main(["benchmark", "--task", "HALE-X", "-o", str(tmp_path)]) == 2
    assert "HALE-Kaimal-severe" in capsys.readouterr().err
    assert main(["benchmark", "--task", "HALE-VK-regular", "--controllers", "none,lqr",
                 "--duration", "0.25", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "lqr" in err and "load_feedback" in err and "preview" in err


def _save_policy(folder, env, meta):
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    folder.mkdir(parents=True)
    sb3.PPO("MlpPolicy", env, n_steps=16, batch_size=16, seed=0, device="cpu").save(
        folder / "model.zip")
    VecNormalize(DummyVecEnv([lambda: env])).save(str(folder / "vecnormalize.pkl"))
    (folder / "meta.json").write_text(json.dumps(meta))


@pytest.mark.rl
def test_policy_folders(tmp_path, small_overrides, cache_env):
    """A residual PPO policy folder on the task's spaces is flown and gets a row; a policy
    trained on other spaces (Pendulum: observation (3,), action (1,)) is refused with both
    shapes named."""
    import gymnasium as gym

    from gustenv.benchmark import get_task

    env = get_task("HALE-VK-regular").make_env(0.25, **small_overrides)
    good = tmp_path / "good"
    _save_policy(good, env, {"algo": "ppo", "task": "HALE-VK-regular", "label": "ppo-test",
                             "residual": {"base": "load_feedback", "scale": 0.5,
                                          "gains": {"k_oop": 1.0}}})
    rows = run_benchmark("HALE-VK-regular", ["none", str(good)], episodes=1, duration=0.25,
                         output_dir=tmp_path / "lb", env_overrides=small_overrides,
                         progress=False)
    assert [r["controller"] for r in rows] == ["none", "ppo-test"]
    assert np.isfinite(rows[1]["oop_rms"]) and rows[1]["episodes"] == 1
    bad = tmp_path / "bad"
    _save_policy(bad, gym.make("Pendulum-v1"), {"algo": "ppo"})
    with pytest.raises(ValueError, match=r"\(3,\).*\(1,\).*\(28,\).*\(3,\)"):
        run_benchmark("HALE-VK-regular", [str(bad)], episodes=1, duration=0.25,
                      output_dir=tmp_path / "lb2", env_overrides=small_overrides,
                      progress=False)


def test_baseline_entries_with_gains():
    """`load_feedback@k_oop=2` is load feedback with k_oop = 2 and the other gains as tuned;
    malformed or unknown gains are ValueErrors naming the entry."""
    from gustenv.benchmark import make_baseline, resolve_controller

    label, ctrl = resolve_controller("load_feedback@k_oop=2", "HALE-VK-regular", None)
    tuned = make_baseline("load_feedback", "HALE-VK-regular").gains
    assert label == "load_feedback@k_oop=2"
    assert ctrl.gains == {**tuned, "k_oop": 2.0} and ctrl.k_oop == 2.0
    with pytest.raises(ValueError, match="name@gain=value"):
        resolve_controller("load_feedback@k_oop", "HALE-VK-regular", None)
    with pytest.raises(ValueError, match="k_x"):
        resolve_controller("load_feedback@k_x=1", "HALE-VK-regular", None)


def test_shared_labels_are_told_apart():
    """Two policy folders with the same meta label (same algorithm and task) get their
    entries appended, so their rows and episode files stay apart; unique labels stay."""
    from gustenv.benchmark.leaderboard import _unique_labels

    got = _unique_labels([("none", "none", None), ("a/ppo", "ppo", None),
                          ("b/ppo", "ppo", None)])
    assert [label for _, label, _ in got] == ["none", "ppo (a/ppo)", "ppo (b/ppo)"]
