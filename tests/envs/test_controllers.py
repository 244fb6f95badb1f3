"""Baseline controllers: the control-sign conventions their docstring relies on, and their
output bounds."""

import numpy as np
import pytest

from gustenv.envs import HALEEnv, make_controller


def _after(env, action, n):
    env.reset(seed=0)
    for _ in range(n):
        *_, info = env.step(np.asarray(action, np.float32))
    return env.sim.flight_state(), info


def test_sign_conventions(small_kwargs):
    """Still air (steady wind): trailing-edge-down ailerons add lift on the outer wing, so the
    (negative, trimmed) root OOP moment becomes more negative; a trailing-edge-down elevator
    pitches the nose down, which is a positive pitch rate q about +y_A (the left wing)."""
    env = HALEEnv("none", **small_kwargs)
    _, info = _after(env, [0, 1, 1], 8)
    assert (info["root_loads"][:, 1] < env._trim_loads[:, 1] - 1.0).all()
    fs, _ = _after(env, [1, 0, 0], 8)
    assert fs["omega_A"][1] > 0


@pytest.mark.parametrize("name", ["none", "pitch_damper", "load_feedback", "preview"])
def test_controllers_return_valid_actions(name, small_kwargs):
    """Each baseline returns float32 actions inside the action space; "none" is all zeros;
    an unknown name is a ValueError listing the valid ones."""
    env = HALEEnv("vonkarman", "mild", **small_kwargs, turbulence_pool=None,
                  observation=("loads", "flight", "actuators", "preview"))
    ctrl = make_controller(name)
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        a = ctrl(env, obs)
        assert a.dtype == np.float32 and env.action_space.contains(a)
        if name == "none":
            assert not a.any()
        obs, r, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    with pytest.raises(ValueError, match="load_feedback"):
        make_controller("lqr")


def test_preview_feed_forward(small_kwargs):
    """The preview baseline is load feedback plus ailerons -k_w w(d_lead): in steady wind the
    previewed gust is 0 and it commands exactly what load feedback does; an observed upward
    gust of 1 m/s at every preview distance (obs = w / scale 2 m/s) lowers both aileron
    commands by k_w (trailing edges up); without the preview group, or with d_lead outside
    the preview distances, it is a ValueError."""
    env = HALEEnv("none", **small_kwargs, observation=("loads", "flight", "actuators",
                                                        "preview"))
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        obs, *_ = env.step(np.array([0.0, 0.3, 0.3], np.float32))
    pre = make_controller("preview", k_w=0.2, d_lead=15.0, k_oop=0.5)
    lf = make_controller("load_feedback", k_oop=0.5)
    assert np.array_equal(pre(env, obs), lf(env, obs))
    gust = obs.copy()
    for d in env.preview_distances:
        gust[env.observation_index[f"preview_w_{d:g}m"]] = 0.5
    diff = pre(env, gust).astype(float) - lf(env, gust).astype(float)
    assert diff[0] == 0.0 and diff[1:] == pytest.approx([-0.2, -0.2], abs=1e-6)
    with pytest.raises(ValueError, match="within"):
        make_controller("preview", d_lead=80.0)(env, obs)
    plain = HALEEnv("none", **small_kwargs)
    o, _ = plain.reset(seed=0)
    with pytest.raises(ValueError, match="preview"):
        pre(plain, o)
