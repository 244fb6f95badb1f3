"""``gym.make("gustenv/HALE-v0", fidelity="linear")``: the same task as the nonlinear env on
the linear model (small HALE, its linear model cached for the session)."""

import gymnasium as gym
import numpy as np
import pytest

import gustenv  # noqa: F401
from gustenv.envs import ENV_ID, HALEEnv
from gustenv.envs.linear_env import LinearHALEEnv
from gustenv.linear.control import LQGController
from gustenv.wind import WindField, open_field, von_karman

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


class _Delegate(WindField):
    """A wind object the env's kernel does not recognise: the same field sampled through
    ``velocity`` in Python (the env's general path)."""

    def __init__(self, field):
        self.field = field

    def velocity(self, points, t=0.0):
        return self.field.velocity(points, t)


def test_kernel_and_python_wind_paths_agree(kwargs, tmp_path):
    """The frozen von Karman box sampled inside the step kernel (in memory, and written to
    a file and memory-mapped read-only) and the same box behind a plain WindField (sampled
    in Python, one physics step per kernel call) give the same episode: observations,
    rewards and root loads to 1e-12 (the same arithmetic, by construction), with two
    physics steps per agent step and the preview group on."""
    field = von_karman("mild", seed=2)
    mapped = open_field(field.save(tmp_path / "vk.h5"))
    opts = dict(kwargs, control_dt=2 * DT, heading=np.pi,
                observation=("loads", "flight", "actuators", "tips", "preview"))
    runs = []
    for wind in (field, mapped, _Delegate(field)):
        env = gym.make(ENV_ID, turbulence=wind, fidelity="linear", **opts)
        obs, info0 = env.reset(seed=0)
        rng = np.random.default_rng(4)
        out = [np.concatenate([obs, [0.0], info0["root_loads"].ravel()])]
        for _ in range(12):
            obs, r, term, trunc, info = env.step(rng.uniform(-0.5, 0.5, 3).astype(np.float32))
            out.append(np.concatenate([obs, [r], info["root_loads"].ravel()]))
            assert not (term or trunc)
        runs.append(np.array(out))
        assert env.unwrapped._kind == (2 if isinstance(wind, _Delegate) else 1)
    np.testing.assert_allclose(runs[0], runs[2], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(runs[1], runs[2], rtol=1e-12, atol=1e-12)


def test_env_reproduces_the_linear_model(kwargs, small_linear):
    """With zero action the env's root-load deviations are ``LinearModel.simulate`` of its
    model through the same field, start point and heading (the env steps the same system
    in modal coordinates, ``modal_form``: a similarity transform, identical outputs up to
    round-off: the modal basis of the small model has condition number ~1e4, so within
    1e-7 of the peak)."""
    field = von_karman("mild", seed=1)
    env = gym.make(ENV_ID, turbulence=field, fidelity="linear", heading=np.pi, **kwargs)
    env.reset(seed=0)
    u = env.unwrapped
    loads = []
    for _ in range(u.max_steps):
        *_, term, trunc, info = env.step(np.zeros(3, np.float32))
        loads.append(info["root_loads"].ravel() - u._trim_loads.ravel())
        if term or trunc:
            break
    sim = small_linear.simulate(field, len(loads) * DT, position=(0.0, 0.0, u.altitude),
                                heading=np.pi)
    rows = [small_linear.output_index[k] for k in ("torsion_right", "oop_right", "ip_right",
                                                   "torsion_left", "oop_left", "ip_left")]
    ref = sim["y"][1:, rows]
    assert np.abs(ref).max() > 1.0
    np.testing.assert_allclose(np.array(loads), ref, rtol=0, atol=1e-7 * np.abs(ref).max())


def test_reward_terms_are_the_nonlinear_envs(kwargs):
    """The kernel's reward terms equal ``HALEEnv._reward_terms`` on the linear env's flight
    state and the step's squared load deviations (one physics step per agent step)."""
    env = gym.make(ENV_ID, turbulence="vonkarman", case="regular", fidelity="linear",
                   reward_weights={"altitude": 3.0, "attitude": 2.0}, **kwargs)
    u = env.unwrapped
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(10):
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        d = (info["root_loads"] - u._trim_loads) / u.load_scale
        ref = HALEEnv._reward_terms(u, (d ** 2).mean(axis=0), u._flight(),
                                    a.astype(np.float64), bool(term))
        for k, v in ref.items():
            assert info[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k
        assert r == pytest.approx(sum(ref.values()), rel=1e-12, abs=1e-15)
        if term or trunc:
            break


def test_env_samples_a_spanwise_varying_field_on_the_gust_line(kwargs, small_linear):
    """A frozen Kaimal plane (varies across the span): the env's step kernel (the field
    sampled on the model's 17-point gust line and projected on its three stations) gives
    ``LinearModel.simulate``'s root loads through the same field (same arithmetic, to
    round-off as in test_env_reproduces_the_linear_model), and the field loads the wings
    unequally (antisymmetric OOP (right - left) / 2: 0.42 N m RMS)."""
    from gustenv.wind import kaimal

    field = kaimal("severe", y=np.linspace(-20.0, 20.0, 17), z=np.linspace(4.0, 20.0, 9),
                   duration=40.0, dt=0.25, seed=3)
    env = gym.make(ENV_ID, turbulence=field, fidelity="linear", heading=np.pi, **kwargs)
    env.reset(seed=0)
    u = env.unwrapped
    assert u._kind == 1 and u._line.shape == (17, 3)
    loads = []
    for _ in range(u.max_steps):
        *_, term, trunc, info = env.step(np.zeros(3, np.float32))
        loads.append(info["root_loads"].ravel() - u._trim_loads.ravel())
        if term or trunc:
            break
    loads = np.array(loads)
    sim = small_linear.simulate(field, len(loads) * DT, position=u._pos0, heading=np.pi)
    rows = [small_linear.output_index[k] for k in ("torsion_right", "oop_right", "ip_right",
                                                   "torsion_left", "oop_left", "ip_left")]
    ref = sim["y"][1:, rows]
    np.testing.assert_allclose(loads, ref, rtol=0, atol=1e-7 * np.abs(ref).max())
    anti = 0.5 * (loads[:, 1] - loads[:, 4])
    assert np.sqrt(np.mean(anti ** 2)) > 0.2
