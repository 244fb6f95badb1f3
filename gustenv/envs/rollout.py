"""Open-loop (and baseline-controller) rollouts of ``gustenv/HALE-v0``, recorded to HDF5.

``rollout(turbulence="les", case="regular", controller="none", episodes=3, output_dir="runs")``
flies ``episodes`` episodes of the env, episode ``i`` reset with seed ``seed + i`` (so every file
can be reproduced on its own), and writes ``<output_dir>/<turbulence>_<case>_<controller>_
ep<i>.h5`` per episode: every channel of :class:`gustenv.sim.Recorder` (one record at reset and
one per agent step, so every physics step when ``control_dt = dt``, the default) plus

``action``        (n - 1, k) the agent actions, channel names in attrs ``action_channels``;
``reward``        (n - 1,) the rewards, and ``reward_<term>`` for each reward term;
``observation``   (n, m) the observations.

With ``controller="none"`` the action is zero, so the elevator stays exactly at its trim
deflection, as in the seed paper's simulations. The ``gustenv rollout`` subcommand
(:func:`add_rollout_command`) exposes the same.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from gustenv.cliargs import at_least, choice, finite, positive, source_or_file
from gustenv.envs.controllers import CONTROLLERS, make_controller

__all__ = ["rollout", "add_rollout_command"]

log = logging.getLogger(__name__)


def rollout(turbulence="vonkarman", case: str = "regular", controller="none", episodes: int = 3,
            output_dir="runs", seed: int = 0, duration: float = 120.0, *,
            aircraft="flexible", progress: bool = False, **env_kwargs) -> list[dict]:
    """Fly and record episodes.

    Parameters
    ----------
    turbulence, case, aircraft, duration, **env_kwargs
        Passed to :class:`~gustenv.envs.HALEEnv`.
    controller : str or callable
        ``"none"``, ``"pitch_damper"``, ``"load_feedback"`` (:mod:`gustenv.envs.controllers`)
        or a callable ``(env, obs) -> action``.
    episodes : int
        Number of episodes (>= 1).
    output_dir : path or None
        Folder of the HDF5 files (created); None records without writing.
    seed : int
        Episode ``i`` is reset with ``seed + i``.
    progress : bool
        Log one line per episode.

    Returns
    -------
    list of dict
        Per episode: ``path`` (or None), ``seed``, ``steps``, ``t_end`` [s],
        ``termination_reason``, ``truncation_reason``, ``return``, ``oop_mean``,
        ``oop_std``, ``oop_min``, ``oop_max`` (right-wing root OOP [N m]), ``wall_s``,
        ``arrays`` (the recorded channels).
    """
    import h5py

    from gustenv.envs.hale_env import HALEEnv
    from gustenv.sim import Recorder

    if int(episodes) != episodes or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1; got {episodes}")
    if int(seed) != seed:
        raise ValueError(f"seed must be an integer; got {seed}")
    ctrl = make_controller(controller)
    cname = controller if isinstance(controller, str) else getattr(ctrl, "name", "custom")
    env = HALEEnv(turbulence, case, aircraft, duration=duration, **env_kwargs)
    tname = env.turbulence_name
    out = Path(output_dir) if output_dir is not None else None
    results = []
    for i in range(int(episodes)):
        t0 = time.perf_counter()
        ep_seed = int(seed) + i
        obs, info = env.reset(seed=ep_seed)
        rec = Recorder(turbulence=tname, case=case, controller=cname, seed=ep_seed,
                       turbulence_seed=info["turbulence_seed"], offset_y=info["offset_y"],
                       dt=env.dt, control_dt=env.control_dt, airspeed=env.airspeed,
                       altitude=env.altitude, duration=env.duration,
                       trim_alpha=env.trim.alpha, trim_elevator=env.trim.elevator,
                       trim_thrust=env.trim.thrust)
        rec.record(env.sim)
        actions, rewards, observations = [], [], [obs]
        terms: dict[str, list] = {}
        term = trunc = ""
        while True:
            action = ctrl(env, obs)
            obs, reward, terminated, truncated, info = env.step(action)
            rec.record(env.sim)
            actions.append(np.asarray(action, dtype=np.float32))
            rewards.append(reward)
            observations.append(obs)
            for k, v in info.items():
                if k.startswith("reward_"):
                    terms.setdefault(k, []).append(v)
            if terminated or truncated:
                term, trunc = info["termination_reason"], info["truncation_reason"]
                break
        arrays = rec.arrays()
        oop = arrays["root_loads"][:, 0, 1]
        path = None
        if out is not None:
            path = out / f"{tname}_{case}_{cname}_ep{i}.h5"
            rec.attrs.update(termination_reason=term, truncation_reason=trunc,
                             action_channels=",".join(env.channels))
            rec.save(path)
            with h5py.File(path, "a") as f:
                f.create_dataset("action", data=np.asarray(actions))
                f.create_dataset("reward", data=np.asarray(rewards))
                f.create_dataset("observation", data=np.asarray(observations))
                for k, v in terms.items():
                    f.create_dataset(k, data=np.asarray(v))
        res = {"path": path, "seed": ep_seed, "steps": len(actions), "t_end": float(env.sim.t),
               "termination_reason": term, "truncation_reason": trunc,
               "return": float(np.sum(rewards)), "oop_mean": float(oop.mean()),
               "oop_std": float(oop.std()), "oop_min": float(oop.min()),
               "oop_max": float(oop.max()), "wall_s": time.perf_counter() - t0,
               "arrays": arrays}
        if progress:
            log.info("episode %d of %d done (seed %d, %.2f s flown, wall %.1f s)", i + 1,
                     int(episodes), ep_seed, res["t_end"], res["wall_s"])
        results.append(res)
    env.close()
    return results


def _cmd_rollout(args) -> int:
    kwargs = {}
    if args.les_field:
        kwargs["les_field"] = {"path": args.les_field,
                               "offset_y": ("random" if args.offset_y == "random"
                                            else float(args.offset_y))}
    if args.control_dt:
        kwargs["control_dt"] = args.control_dt
    res = rollout(args.turbulence, args.case, args.controller, args.episodes, args.output,
                  args.seed, args.duration, aircraft=args.aircraft, progress=True, **kwargs)
    for r in res:
        end = r["termination_reason"] or r["truncation_reason"]
        print(f"episode seed {r['seed']}: {r['t_end']:.2f} s ({end}), right root OOP [N m] "
              f"mean {r['oop_mean']:.1f} std {r['oop_std']:.1f} min {r['oop_min']:.1f} "
              f"max {r['oop_max']:.1f}, wall {r['wall_s']:.1f} s -> {r['path']}")
    return 0


def _offset(text: str):
    """``--offset-y``: 'random' or finite metres."""
    return text if text == "random" else finite("m")(text)


def add_rollout_command(subparsers):
    """Register the ``rollout`` subcommand on an argparse ``subparsers`` object.

    Returns the new parser; its ``func`` default runs the rollout and returns 0.
    """
    p = subparsers.add_parser("rollout", help="fly recorded open-loop / baseline episodes of "
                              "the HALE env")
    sources = ("none", "vonkarman", "kaimal", "mann", "les")   # envs.turbulence.SOURCES
    p.add_argument("--turbulence", default="vonkarman",
                   type=source_or_file(sources, "turbulence source"),
                   help="none | vonkarman | kaimal | mann | les | path to a wind file")
    p.add_argument("--case", default="regular",
                   type=choice(("mild", "regular", "severe"), "case"),
                   help="mild | regular | severe")
    p.add_argument("--controller", default="none", type=choice(tuple(CONTROLLERS), "controller"),
                   help=" | ".join(CONTROLLERS))
    p.add_argument("--episodes", type=at_least(1, kind=int), default=3, help="episodes (>= 1)")
    p.add_argument("-o", "--output", default="runs", help="output folder")
    p.add_argument("--seed", type=at_least(0, kind=int), default=0,
                   help="episode i uses seed + i")
    p.add_argument("--duration", type=positive("s"), default=120.0,
                   help="episode length [s]")
    p.add_argument("--aircraft", default="flexible",
                   type=choice(("flexible", "stiff", "sharpy"), "aircraft"),
                   help="flexible | stiff | sharpy")
    p.add_argument("--control-dt", type=positive("s"), default=None,
                   help="agent step [s] (default: the physics step)")
    p.add_argument("--les-field", default=None, help="LES field file (turbulence les)")
    p.add_argument("--offset-y", default="0", type=_offset,
                   help="LES initial lateral offset Y [m] or 'random' (paper's 0/10/50/200/-200)")
    p.set_defaults(func=_cmd_rollout)
    return p
