"""Observation history (gustenv.benchmark.history): the lagged samples an MLP policy sees."""

import numpy as np
import pytest

from gustenv.benchmark import HistoryBuffer, ObservationHistory, get_task, history_index


def test_buffer_lags_and_reset_padding():
    """Derivation: the augmented observation is [obs, obs[idx] at lags stride, ..., length *
    stride], padded with the reset observation. With obs_n = [n, 10 n], idx = [1], length 2,
    stride 2: step 5 appends obs_3[1] = 30 and obs_1[1] = 10; step 1 appends the reset
    observation's 0 twice."""
    buf = HistoryBuffer([1], length=2, stride=2)
    assert buf.size == 2
    out = [buf.reset([0.0, 0.0])] + [buf.push([n, 10.0 * n]) for n in range(1, 6)]
    assert out[0].tolist() == [0, 0, 0, 0]
    assert out[1].tolist() == [1, 10, 0, 0]
    assert out[5].tolist() == [5, 50, 30, 10]
    buf.reset([7.0, 70.0])     # a new episode forgets the old one
    assert buf.push([8.0, 80.0]).tolist() == [8, 80, 70, 70]
    with pytest.raises(ValueError, match="length and stride"):
        HistoryBuffer([0], length=0)
    with pytest.raises(RuntimeError, match="before reset"):
        HistoryBuffer([0], 1).push([1.0])


def test_wrapper_matches_buffer_on_the_env(small_overrides, cache_env):
    """The wrapper's observation is the env's followed by the lagged preview entries (the
    group expands to its 9 entries, bounds copied); the buffer driven step by step from the
    raw observations, as PolicyController does, gives the same input."""
    env = get_task("HALE-VK-regular").make_env(0.25, **small_overrides)
    idx = history_index(env, ["preview"])
    assert len(idx) == 9 and all(env.observation_entries[i].group == "preview" for i in idx)
    w = ObservationHistory(env, ["preview"], length=3)
    n = env.observation_space.shape[0]
    assert w.observation_space.shape == (n + 27,)
    assert w.observation_space.high[n:n + 9].tolist() == env.observation_space.high[idx].tolist()
    obs, _ = w.reset(seed=1000)
    raw = [env.physical_observation() / env._scales]
    buf = HistoryBuffer(idx, 3)
    ref = buf.reset(obs[:n])
    assert obs == pytest.approx(ref)
    for _ in range(4):
        obs, *_ = w.step(np.zeros(3, np.float32))
        assert obs == pytest.approx(buf.push(obs[:n]))
        raw.append(obs[:n])
    assert obs[n:n + 9] == pytest.approx(np.asarray(raw[-2])[idx])      # lag 1
    assert obs[n + 18:] == pytest.approx(np.asarray(raw[-4])[idx])     # lag 3
    with pytest.raises(ValueError, match="neither an observation entry nor a group"):
        history_index(env, ["no_such_entry"])


@pytest.mark.rl
def test_policy_controller_replays_the_training_input(tmp_path, small_overrides, cache_env):
    """A policy trained on ObservationHistory gets, flown as a benchmark controller from the
    raw observations, the same input as through the wrapper (same actions, step by step);
    meta.json with another history length is refused, the history named in the message."""
    import json

    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from gustenv.benchmark import PolicyController

    env = get_task("HALE-VK-regular").make_env(0.25, **small_overrides)
    w = ObservationHistory(env, ["preview_w_10m", "oop_left"], length=3)
    folder = tmp_path / "pol"
    folder.mkdir()
    model = sb3.PPO("MlpPolicy", w, n_steps=16, batch_size=16, seed=0, device="cpu")
    model.save(folder / "model.zip")
    norm = VecNormalize(DummyVecEnv([lambda: w]))
    norm.obs_rms.mean[:] = 0.1           # a non-trivial normalisation
    norm.save(str(folder / "vecnormalize.pkl"))
    hist = {"entries": ["preview_w_10m", "oop_left"], "length": 3}
    (folder / "meta.json").write_text(json.dumps({"algo": "ppo", "history": hist}))
    ctrl = PolicyController(folder, env)
    n = env.observation_space.shape[0]
    obs, _ = w.reset(seed=1000)
    for _ in range(4):
        a = ctrl(env, obs[:n])
        ref = np.clip(model.predict(norm.normalize_obs(obs[None])[0], deterministic=True)[0],
                      -1, 1)
        assert a == pytest.approx(ref, abs=1e-6)
        obs, *_ = w.step(a)
    (folder / "meta.json").write_text(json.dumps({"algo": "ppo",
                                                  "history": {**hist, "length": 2}}))
    with pytest.raises(ValueError, match=r"\(34,\).*\(32,\).*history"):
        PolicyController(folder, env)
