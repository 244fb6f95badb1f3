"""Controllers of the benchmark: baselines by name, trained policies by folder, and the
wrappers that training and evaluation share (seed schedules, residual actions).

A controller is a callable ``controller(env, obs) -> action`` on the unwrapped
:class:`~gustenv.envs.HALEEnv` (as in :mod:`gustenv.envs.controllers`). Baselines
(:data:`BASELINES`): the classical laws of :mod:`gustenv.envs.controllers` and ``"lqg"``
(:class:`LQGBaseline`, designed on the linear model).

A policy folder (``training/policies/<task>/<algo>/``) holds ``model.zip`` (Stable-Baselines3),
``vecnormalize.pkl`` (the observation statistics it was trained with), ``config.toml`` and
``meta.json``: ``algo`` ("ppo" or "sac"), ``task``, ``residual`` (``{"base": name, "scale": s}``
or null), ``history`` (``{"entries": [...], "length": n, "stride": k}`` or absent: the
policy's input carries past observations, :mod:`gustenv.benchmark.history`) and the training
commit. A residual policy's action is
``clip(base(env, obs) + s * policy(obs), -1, 1)``: the agent learns a correction to a tuned
baseline rather than the whole control law.
"""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np

from gustenv.benchmark.history import HistoryBuffer, history_index
from gustenv.benchmark.tasks import get_task, tuned_gains

__all__ = ["SeedSchedule", "ResidualAction", "PolicyController", "LQGBaseline", "make_baseline",
           "resolve_controller", "BASELINES", "POLICY_FILES"]

BASELINES = ("none", "pitch_damper", "load_feedback", "preview", "lqg")
POLICY_FILES = ("model.zip", "vecnormalize.pkl", "meta.json")


class SeedSchedule(gym.Wrapper):
    """Reset with episode seeds from a list: in order (cycling) or drawn at random.

    A ``reset(seed=s)`` from outside still resets with ``s``; ``reset()`` takes the next seed
    of the schedule, so vectorised training and SB3's evaluation flies exactly ``seeds``.
    """

    def __init__(self, env, seeds, shuffle: bool = False, rng_seed: int = 0):
        super().__init__(env)
        self.seeds = tuple(int(s) for s in seeds)
        if not self.seeds:
            raise ValueError("SeedSchedule needs at least one seed")
        self.shuffle = bool(shuffle)
        self._rng = np.random.default_rng(rng_seed)
        self._next = 0

    def reset(self, *, seed=None, options=None):
        if seed is None:
            if self.shuffle:
                seed = self.seeds[int(self._rng.integers(len(self.seeds)))]
            else:
                seed = self.seeds[self._next % len(self.seeds)]
                self._next += 1
        return self.env.reset(seed=int(seed), options=options)


class ResidualAction(gym.Wrapper):
    """The agent's action scaled by ``scale`` and added to a baseline's, clipped to [-1, 1]."""

    def __init__(self, env, base, scale: float):
        super().__init__(env)
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"residual scale must be finite and > 0; got {scale}")
        self.base, self.scale = base, float(scale)
        self._obs = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def step(self, action):
        a = combine(self.base(self.env.unwrapped, self._obs), action, self.scale)
        obs, r, term, trunc, info = self.env.step(a)
        self._obs = obs
        return obs, r, term, trunc, info


def combine(base_action, agent_action, scale: float) -> np.ndarray:
    """``clip(base + scale * clip(agent, -1, 1), -1, 1)`` as float32."""
    agent = np.clip(np.asarray(agent_action, dtype=np.float64), -1.0, 1.0)
    return np.clip(np.asarray(base_action, dtype=np.float64) + scale * agent,
                   -1.0, 1.0).astype(np.float32)


class LQGBaseline:
    """The LQG regulator :class:`gustenv.linear.control.LQGController` as a baseline: designed
    at its first call on the linear model of the env's aircraft and trim (``env.linear`` on
    the linear env, else :func:`gustenv.linear.linearise` with the env's flight condition,
    from the disk cache when built before), at the env's agent step, with the gust model of
    the env's turbulence source and case (:meth:`~gustenv.linear.control.GustModel.for_source`);
    redesigned when the env changes.

    Parameters
    ----------
    effort : float
        rho, the weight of ``(u / authority)^2`` in the regulator's cost.
    """

    name = "lqg"

    def __init__(self, effort: float = 1.0):
        if not (np.isfinite(effort) and effort > 0):
            raise ValueError(f"lqg effort must be finite and > 0; got effort {effort}")
        self.effort = float(effort)
        self._env = self._ctrl = None

    def __call__(self, env, obs) -> np.ndarray:
        if self._ctrl is None or self._env is not env:
            from gustenv.linear import linearise
            from gustenv.linear.control import GustModel, LQGController

            model = getattr(env, "linear", None) or linearise(
                env.model, airspeed=env.airspeed, dt=env.dt, wake_panels=env.wake_panels,
                trim_result=env.trim, cache_dir=env.cache_dir)
            gust = GustModel.for_source(env.source.kind, env.case, env.altitude, env.airspeed)
            self._ctrl = LQGController(model, env.authority, effort=self.effort, gust=gust,
                                       steps=env.n_sub)
            self._env = env
        return self._ctrl(env, obs)


def make_baseline(name: str, task=None, gains: dict | None = None):
    """A baseline controller by name with ``gains``, else ``task``'s tuned gains, else the
    class defaults; the gains used are in its ``gains`` attribute."""
    import inspect

    from gustenv.envs.controllers import CONTROLLERS, make_controller

    if name not in BASELINES:
        raise ValueError(f"unknown baseline {name!r}; valid: {list(BASELINES)}")
    if gains is None:
        gains = tuned_gains(task, name) if task is not None and name != "none" else {}
    cls = LQGBaseline if name == "lqg" else CONTROLLERS[name]
    ctrl = LQGBaseline(**gains) if name == "lqg" else make_controller(name, **gains)
    defaults = {k: p.default for k, p in inspect.signature(cls.__init__).parameters.items()
                if p.default is not inspect.Parameter.empty}
    ctrl.gains = {**defaults, **gains}
    return ctrl


class PolicyController:
    """A trained SB3 policy from its folder, as a ``(env, obs) -> action`` controller.

    Parameters
    ----------
    folder : path
        Holds ``model.zip``, ``vecnormalize.pkl`` and ``meta.json``.
    env : HALEEnv
        The task's env; its observation and action shapes must match the policy's
        (ValueError naming both).
    """

    def __init__(self, folder, env):
        folder = Path(folder)
        missing = [f for f in POLICY_FILES if not (folder / f).exists()]
        if missing:
            raise ValueError(f"policy folder {str(folder)!r} lacks {missing} (needs "
                             f"{list(POLICY_FILES)})")
        self.folder = folder
        self.meta = json.loads((folder / "meta.json").read_text())
        algo = self.meta.get("algo")
        try:
            from stable_baselines3 import PPO, SAC
        except ImportError as err:     # pragma: no cover - the [rl] extra
            raise ValueError(f"policy {folder} needs the [rl] extra: {err}") from err
        classes = {"ppo": PPO, "sac": SAC}
        if algo not in classes:
            raise ValueError(f"{folder}/meta.json: algo must be one of {sorted(classes)}; "
                             f"got {algo!r}")
        self.model = classes[algo].load(folder / "model.zip", device="cpu")
        with open(folder / "vecnormalize.pkl", "rb") as f:
            self.normalizer = pickle.load(f)
        hist = self.meta.get("history")
        self.history = HistoryBuffer(history_index(env, hist["entries"]), hist["length"],
                                     hist.get("stride", 1)) if hist else None
        env_obs = (env.observation_space.shape[0] + (self.history.size if hist else 0),)
        pol_obs = tuple(self.model.observation_space.shape)
        pol_act = tuple(self.model.action_space.shape)
        if pol_obs != env_obs or pol_act != tuple(env.action_space.shape):
            raise ValueError(f"policy {folder} has observation shape {pol_obs} and action "
                             f"shape {pol_act}; the task's env has observation shape "
                             f"{env_obs}" + (f" (with the policy's history {hist})" if hist
                                            else "") + f" and action shape "
                             f"{tuple(env.action_space.shape)}")
        res = self.meta.get("residual")
        self.base = make_baseline(res["base"], self.meta.get("task"), res.get("gains")) \
            if res else None
        self.scale = float(res["scale"]) if res else 1.0
        self.name = self.meta.get("name", f"{algo}")

    def __call__(self, env, obs) -> np.ndarray:
        return self.act(env, obs, self.policy_input(env, obs))

    def policy_input(self, env, obs) -> np.ndarray:
        """The policy's input before normalisation: ``obs`` with the history appended."""
        x = np.asarray(obs, dtype=np.float32)
        if self.history is not None:     # a new episode starts at env.steps == 0
            x = self.history.reset(x) if env.steps == 0 else self.history.push(x)
        return x

    def act(self, env, obs, x) -> np.ndarray:
        """The action for the policy input ``x`` (the base's command from ``env``, ``obs``)."""
        o = self.normalizer.normalize_obs(np.asarray(x, dtype=np.float32)[None])[0]
        act = self.model.predict(o, deterministic=True)[0]
        if self.base is None:
            return np.clip(act, -1.0, 1.0).astype(np.float32)
        return combine(self.base(env, obs), act, self.scale)


def _parse_gains(entry: str) -> tuple[str, dict]:
    name, *parts = entry.split("@")
    gains = {}
    for part in parts:
        key, sep, value = part.partition("=")
        try:
            gains[key.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not key.strip():
            raise ValueError(f"controller {entry!r}: gains are written name@gain=value[@...], "
                             f"e.g. load_feedback@k_oop=2; got {part!r}")
    return name, gains


def resolve_controller(entry: str, task, env):
    """``(label, controller)`` of a benchmark entry: a baseline name (optionally with gains,
    ``load_feedback@k_oop=2@k_q=1``: the named gains replace the task's tuned ones) or a
    policy folder. ValueError lists the baselines when ``entry`` is neither.
    """
    name, gains = _parse_gains(entry) if "@" in entry else (entry, None)
    if name in BASELINES:
        base = make_baseline(name, get_task(task))
        if gains:
            try:
                base = make_baseline(name, gains={**base.gains, **gains})
            except TypeError as err:
                raise ValueError(f"controller {entry!r}: {err}") from None
        return entry, base
    path = Path(entry)
    if path.is_dir():
        ctrl = PolicyController(path, env)
        return ctrl.meta.get("label", f"{ctrl.meta.get('algo', 'policy')} ({path})"), ctrl
    raise ValueError(f"unknown controller {entry!r}: neither a baseline ({', '.join(BASELINES)})"
                     f" nor a policy folder (with {', '.join(POLICY_FILES)})")
