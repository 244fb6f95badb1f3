"""``gym.make("gustenv/HALE-v0", fidelity="linear")``: the same task as the nonlinear env on
the linear model (small HALE, its linear model cached for the session)."""

import gymnasium as gym
import numpy as np
import pytest

import gustenv  # noqa: F401
from gustenv.envs import ENV_ID, HALEEnv
from gustenv.envs.linear_env import LinearHALEEnv
from gustenv.linear.control import LQGController

from linear_helpers import DT, SMALL_LINEAR


@pytest.fixture(scope="module")
def kwargs(small_model, small_linear):
    opts = {k: v for k, v in SMALL_LINEAR.items() if k != "dt"}
    return dict(aircraft=small_model, wake_panels=4, duration=3.0, dt=DT,
                linear_options=opts)


def test_make_dispatches_and_spaces_match(kwargs):
    """fidelity="linear" builds a LinearHALEEnv with the nonlinear env's spaces."""
    env = gym.make(ENV_ID, turbulence="none", fidelity="linear", **kwargs)
    assert isinstance(env.unwrapped, LinearHALEEnv)
    ref = HALEEnv(turbulence="none", aircraft=kwargs["aircraft"], wake_panels=4, duration=3.0,
                  dt=DT)
    assert env.observation_space == ref.observation_space
    assert env.action_space == ref.action_space
    assert env.unwrapped.observation_entries == ref.observation_entries
    with pytest.raises(ValueError, match="fidelity must be"):
        HALEEnv(turbulence="none", fidelity="cfd")
    with pytest.raises(ValueError, match="no rudder input"):
        LinearHALEEnv(turbulence="none", rudder=True, **kwargs)


def test_rewards_sum_and_info_keys(kwargs):
    """Reward terms in info sum to the reward and carry the nonlinear env's info keys; the
    reset observation is the nonlinear env's (same trim) and still air with zero action
    keeps it (the linear model's state is the deviation from trim)."""
    env = gym.make(ENV_ID, turbulence="none", fidelity="linear", **kwargs)
    obs0, info = env.reset(seed=0)
    base = {k: v for k, v in kwargs.items() if k != "linear_options"}
    ref, _ = gym.make(ENV_ID, turbulence="none", **base).reset(seed=0)
    assert np.allclose(obs0, ref, atol=1e-5)
    for _ in range(5):
        obs, r, term, trunc, info = env.step(np.zeros(3, np.float32))
    assert np.allclose(obs, obs0, atol=1e-6)
    terms = [v for k, v in info.items() if k.startswith("reward_")]
    assert len(terms) == 6 and r == pytest.approx(sum(terms))
    for key in ("t", "termination_reason", "truncation_reason", "turbulence_seed",
                "offset_y", "root_loads", "fsi_iterations", "observation_clipped"):
        assert key in info


def test_same_seed_same_episode(kwargs):
    """Same seed, same von Karman realisation and bit-identical observations; the episode
    truncates at its duration."""
    def run(seed):
        env = gym.make(ENV_ID, turbulence="vonkarman", case="mild", fidelity="linear",
                       **kwargs)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        rng = np.random.default_rng(1)
        while True:
            obs, r, term, trunc, info = env.step(rng.uniform(-0.2, 0.2, 3).astype(np.float32))
            out.append(obs)
            if term or trunc:
                return np.array(out), info
    a, info = run(3)
    b, _ = run(3)
    assert np.array_equal(a, b)
    assert info["truncation_reason"] == "duration" and len(a) == 31


def test_elevator_step_matches_the_nonlinear_env(kwargs):
    """A small elevator command (0.05 of authority) for 2 s in still air: the linear and the
    nonlinear envs' root OOP and pitch-rate observations agree within 5 % relative RMS
    (linear superposition of the identified pulse responses, docs/verification.md item 35)."""
    base = {k: v for k, v in kwargs.items() if k != "linear_options"}
    lin = gym.make(ENV_ID, turbulence="none", fidelity="linear", **kwargs)
    nl = gym.make(ENV_ID, turbulence="none", **base)
    a = np.array([0.05, 0.0, 0.0], np.float32)
    out = []
    for env in (lin, nl):
        env.reset(seed=0)
        out.append(np.array([env.step(a)[0] for _ in range(20)]))
    idx = env.unwrapped.observation_index
    for name in ("oop_right", "pitch_rate"):
        y_lin, y_nl = out[0][:, idx[name]], out[1][:, idx[name]]
        err = np.sqrt(np.mean((y_lin - y_nl) ** 2) / np.mean(y_nl ** 2))
        assert err < 0.05, (name, err)


def test_lqg_controller_runs_and_is_stabilising(kwargs):
    """The LQG regulator designed on the linear model: both Riccati loops are stable
    (guaranteed by the DARE solutions) and it flies the linear env as a controller."""
    env = gym.make(ENV_ID, turbulence="vonkarman", case="mild", fidelity="linear", **kwargs)
    u = env.unwrapped
    ctl = LQGController(u.linear, u.authority)
    assert np.abs(np.linalg.eigvals(ctl.closed_loop())).max() < 1.0
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        a = ctl(u, obs)
        assert a.shape == (3,) and np.all(np.abs(a) <= 1)
        obs, r, term, trunc, info = env.step(a)
        assert not term
