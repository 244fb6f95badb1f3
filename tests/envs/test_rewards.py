"""Reward terms (STYLE.md item 7, issue 6): every term is in `info` under the docstring's name
and they sum to the reward; the weights scale them."""

import numpy as np
import pytest

from gustenv.envs import DEFAULT_REWARD_WEIGHTS, REWARD_TERMS, HALEEnv


def test_terms_named_in_the_docstring_sum_to_the_reward(small_kwargs):
    """Over random-action steps in the von Kármán mild case, the six reward_* entries of info
    sum to the reward exactly (float64) and each appears in the class docstring."""
    env = HALEEnv("vonkarman", "mild", **small_kwargs)
    env.reset(seed=4)
    rng = np.random.default_rng(0)
    for _ in range(6):
        obs, reward, term, trunc, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        terms = {k: v for k, v in info.items() if k.startswith("reward_")}
        assert set(terms) == set(REWARD_TERMS)
        assert sum(terms.values()) == pytest.approx(reward, abs=1e-12, rel=1e-12)
        if term or trunc:
            break
    for name in REWARD_TERMS:
        assert f"``{name} " in HALEEnv.__doc__ or f"``{name} =" in HALEEnv.__doc__


def test_effort_term_and_weights(small_kwargs):
    """With every weight 0 but effort = 2, the reward is -2 mean(a^2) exactly; the default
    weights are those documented; an unknown weight is rejected."""
    weights = {k: 0.0 for k in DEFAULT_REWARD_WEIGHTS} | {"effort": 2.0}
    env = HALEEnv("none", **small_kwargs, reward_weights=weights)
    env.reset(seed=0)
    a = np.array([0.5, -0.25, 1.0], np.float32)
    _, reward, *_ = env.step(a)
    assert reward == pytest.approx(-2.0 * float(np.mean(a.astype(np.float64) ** 2)), rel=1e-12)
    assert DEFAULT_REWARD_WEIGHTS == {"oop": 25.0, "torsion": 25.0, "altitude": 1.0,
                                      "attitude": 0.5, "effort": 0.05, "alive": 1.0}
    with pytest.raises(ValueError, match="unknown reward weight"):
        HALEEnv("none", **small_kwargs, reward_weights={"lift": 1.0})


def test_trimmed_flight_in_steady_wind_earns_the_alive_bonus(small_kwargs):
    """Trimmed, zero action, steady mean wind: load and flight-path deviations stay tiny, so
    the reward is the alive bonus (1.0) to within 1e-3 and the load penalty grows with an
    aileron deflection (load alleviation is what the reward measures)."""
    env = HALEEnv("none", **small_kwargs)
    env.reset(seed=0)
    for _ in range(4):
        _, reward, *_ , info = env.step(np.zeros(3, np.float32))
    assert reward == pytest.approx(1.0, abs=1e-3)
    quiet_oop = info["reward_oop"]
    env.reset(seed=0)
    for _ in range(4):
        *_, info = env.step(np.array([0.0, 1.0, 1.0], np.float32))
    assert info["reward_oop"] < quiet_oop - 1e-4
