"""Benchmark tasks: disjoint seed splits, the wind covering every episode, clear errors."""

import numpy as np
import pytest
from gymnasium.utils import seeding

from gustenv.benchmark import SPLITS, TASKS, Task, get_task
from gustenv.wind import CASES, log_profile


def _realisation(seed):
    """The turbulence seed HALEEnv draws at reset(seed) with turbulence_pool=None:
    np_random(seed).integers(0, 2**31 - 1) (gustenv/envs/turbulence.py, TurbulenceSource.draw)."""
    return int(seeding.np_random(seed)[0].integers(0, 2**31 - 1))


@pytest.mark.parametrize("name", sorted(TASKS))
def test_seed_splits_are_disjoint(name):
    """Train, validation and test episode seeds are pairwise disjoint, and so are the
    turbulence realisations they draw (a test episode never flies training wind)."""
    task = TASKS[name]
    seeds = {s: set(task.seeds(s)) for s in SPLITS}
    real = {s: {_realisation(v) for v in seeds[s]} for s in SPLITS}
    for i, a in enumerate(SPLITS):
        assert len(real[a]) == len(seeds[a])
        for b in SPLITS[i + 1:]:
            assert not seeds[a] & seeds[b]
            assert not real[a] & real[b]
    assert task.test_seeds == tuple(range(7001, 7011))      # fixed and published
    assert 30.0 <= task.duration <= 60.0


def test_env_draws_the_published_realisation(small_overrides, cache_env):
    """The env's info["turbulence_seed"] after reset(seed=7001) is the realisation the split
    check above assumes."""
    env = get_task("HALE-VK-regular").make_env(1.0, **small_overrides)
    _, info = env.reset(seed=7001)
    assert info["turbulence_seed"] == _realisation(7001)
    assert env.observation_space.shape == (28,) and env.control_dt == pytest.approx(0.05)


def test_kaimal_plane_covers_the_episode():
    """The severe Kaimal plane is wider than the lateral reach of a 30 s episode: the open-loop
    test flights yaw by up to ~36 deg (measured on a +-70 m plane, which they left after
    17-22 s), so the aircraft crosses the air sideways at up to 10 m/s sin(36 deg), plus the
    40 m preview point ahead and the 16 m semi-span; the x period U(z_ref) * record exceeds
    the 300 m of air crossed at 10 m/s in 30 s, so no episode repeats its wind."""
    task = TASKS["HALE-Kaimal-severe"]
    y, z = np.asarray(task.turbulence_options["y"]), np.asarray(task.turbulence_options["z"])
    reach = 10.0 * np.sin(np.deg2rad(36.0)) * task.duration + 40.0 + 16.0
    assert y.min() <= -reach and y.max() >= reach
    assert z.min() < 10.0 - 3.0 and z.max() > 10.0 + 10.0
    c = CASES["severe"]
    period = float(log_profile(10.0, c.z0, c.u_star)) * task.turbulence_options["duration"]
    assert period > 10.0 * task.duration * 1.5


def test_bad_tasks_are_refused():
    """Unknown names list the valid tasks; overlapping seeds and out-of-range durations are
    ValueErrors naming the problem."""
    with pytest.raises(ValueError, match="HALE-VK-regular"):
        get_task("HALE-VK-stormy")
    with pytest.raises(ValueError, match="overlap"):
        Task("x", "vonkarman", "regular", train_seeds=(1, 2), test_seeds=(2, 3))
    with pytest.raises(ValueError, match=r"\[30, 60\]"):
        Task("x", "vonkarman", "regular", duration=10.0)
    with pytest.raises(ValueError, match="split"):
        TASKS["HALE-VK-regular"].seeds("holdout")
