"""Training configs and shipped agents (training/): configs that train.py accepts, agents that
fly their task with the input they were trained on and cut the root OOP load."""

import json
import sys
from pathlib import Path

import pytest

TRAINING = Path(__file__).resolve().parents[2] / "training"
sys.path.insert(0, str(TRAINING))

from train import load_config  # noqa: E402

CONFIGS = sorted((TRAINING / "configs").glob("*.toml"))
POLICIES = sorted(p.parent for p in (TRAINING / "policies").glob("*/*/meta.json"))


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.stem)
def test_config_names_a_task_and_its_history(path):
    """Every committed config passes train.py's section check and names a benchmark task
    (get_task raises on an unknown one), a fidelity the env knows, positive budgets and a
    history of positive length and stride."""
    from gustenv.benchmark import get_task

    cfg = load_config(path)
    get_task(cfg["task"]["name"])
    assert cfg["task"].get("fidelity", "nonlinear") in ("nonlinear", "linear")
    for key in ("total_timesteps", "max_wall_s", "max_cpu_s"):
        if key in cfg["algo"]:
            assert cfg["algo"][key] > 0, f"{path.name}: [algo] {key} must be positive"
    hist = cfg.get("history")
    if hist:
        assert int(hist["length"]) >= 1 and int(hist.get("stride", 1)) >= 1


def test_config_refuses_unknown_section(tmp_path):
    """train.load_config names an unknown section and the valid ones (bad input)."""
    bad = tmp_path / "bad.toml"
    bad.write_text('[task]\nname = "HALE-VK-regular"\n[algo]\nname = "sac"\n[optimiser]\nx = 1\n')
    with pytest.raises(ValueError, match=r"unknown section\(s\) \['optimiser'\]; valid"):
        load_config(bad)
    bad.write_text('[task]\nname = "HALE-VK-regular"\n[algo]\nname = "td3"\n')
    with pytest.raises(ValueError, match="'ppo' or 'sac'; got 'td3'"):
        load_config(bad)


@pytest.mark.parametrize("folder", POLICIES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_policy_records_its_training(folder):
    """A shipped policy folder (policies/<task>/<algo>[_variant]) holds what gustenv benchmark
    flies (model, VecNormalize statistics, meta.json) and its provenance: the config it was trained with (same algo,
    task, history and residual scale as meta.json), a commit, steps and CPU seconds."""
    meta = json.loads((folder / "meta.json").read_text())
    cfg = load_config(folder / "config.toml")
    for f in ("model.zip", "vecnormalize.pkl", "learning_curve.png"):
        assert (folder / f).stat().st_size > 0, f"{folder} lacks {f}"
    assert (meta["algo"], meta["task"]) == (folder.name.split("_")[0], folder.parent.name)
    assert (cfg["algo"]["name"], cfg["task"]["name"]) == (meta["algo"], meta["task"])
    assert meta.get("history") == cfg.get("history")
    if cfg.get("residual"):
        assert float(meta["residual"]["scale"]) == float(cfg["residual"]["scale"])
    assert meta["commit"] and meta["timesteps"] > 0 and meta["cpu_s"] > 0


@pytest.mark.rl
@pytest.mark.parametrize("folder", POLICIES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_policy_flies_its_task(folder, gustenv_cache_dir):
    """gustenv benchmark accepts every shipped policy for its task: the observation with the
    policy's history has the policy's input shape (PolicyController raises otherwise, naming
    both), and its residual commands stay inside the actuators' [-1, 1] range. Flown 5 agent
    steps on the task's env with a 3-element wing (the spaces do not depend on the mesh)."""
    pytest.importorskip("stable_baselines3")
    import numpy as np

    from gustenv.aircraft import hale
    from gustenv.benchmark import get_task, resolve_controller
    from gustenv.sim import build_model

    small = hale("flexible", wing_elements=(3, 1), fuselage_elements=1, fin_elements=1,
                 tail_elements=1)
    task = get_task(folder.parent.name)
    env = task.make_env(0.25, aircraft=build_model(small), wake_panels=4)
    _, ctrl = resolve_controller(str(folder), task.name, env)
    obs, _ = env.reset(seed=task.validation_seeds[0])
    for _ in range(5):
        a = ctrl(env, obs)
        assert a.shape == env.action_space.shape and np.all(np.abs(a) <= 1.0)
        obs, _, term, trunc, _ = env.step(a)
        assert not term
