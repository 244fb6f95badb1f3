"""The wrappers training and evaluation share: seed schedules and residual actions."""

import numpy as np
import pytest

from gustenv.benchmark import ResidualAction, SeedSchedule, get_task, make_baseline
from gustenv.benchmark.policies import combine


def test_seed_schedule_cycles_and_draws(small_overrides, cache_env):
    """In order, reset() flies seeds 5001, 5002, 5001 (info["turbulence_seed"] repeats with
    the seed); shuffled, every draw is one of the given seeds; an explicit seed wins."""
    env = get_task("HALE-VK-regular").make_env(0.25, **small_overrides)
    w = SeedSchedule(env, (5001, 5002))
    got = [w.reset()[1]["turbulence_seed"] for _ in range(3)]
    assert got[0] == got[2] != got[1]
    assert w.reset(seed=5002)[1]["turbulence_seed"] == got[1]
    s = SeedSchedule(env, (5001, 5002), shuffle=True, rng_seed=3)
    assert {s.reset()[1]["turbulence_seed"] for _ in range(4)} <= set(got)
    with pytest.raises(ValueError, match="at least one seed"):
        SeedSchedule(env, ())


def test_residual_action_adds_to_the_baseline(small_overrides, cache_env):
    """A zero agent action flies the baseline exactly (same actuator positions after two
    steps from the same seed); the combination is clip(base + s clip(a), -1, 1)."""
    task = get_task("HALE-VK-regular")
    base = make_baseline("load_feedback", gains={"k_oop": 2.0})
    env = task.make_env(0.25, **small_overrides)
    obs, _ = env.reset(seed=1000)
    for _ in range(2):
        obs, *_ = env.step(base(env, obs))
    ref = dict(env.position)
    res = ResidualAction(task.make_env(0.25, **small_overrides), base, 0.5)
    res.reset(seed=1000)
    for _ in range(2):
        res.step(np.zeros(3, np.float32))
    assert res.unwrapped.position == pytest.approx(ref, abs=0.0)
    assert combine([0.8, -0.2, 0.0], [1.0, -3.0, 0.5], 0.5).tolist() == \
        pytest.approx([1.0, -0.7, 0.25])
    with pytest.raises(ValueError, match="scale"):
        ResidualAction(env, base, 0.0)
