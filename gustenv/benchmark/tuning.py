"""Gain search for the classical baselines on a task's train seeds.

A coarse grid: every gain combination flies the same short episodes (the first few train
seeds), and the combination with the lowest cost wins::

    J = oop_rms / oop_rms_open_loop + max(0, torsion_rms / torsion_rms_open_loop - 1)
        + 10 * terminations

(the mean over the episodes of each RMS), i.e. cut root bending without raising torsion or
losing the aircraft. The grid is small on purpose: an evaluation costs a few short episodes
of the full aircraft (tens of seconds each on a shared core).
"""

from __future__ import annotations

import itertools
import logging
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from gustenv.benchmark.leaderboard import fly_episode
from gustenv.benchmark.metrics import episode_metrics
from gustenv.benchmark.policies import make_baseline
from gustenv.benchmark.tasks import get_task

__all__ = ["tune_gains", "DEFAULT_GRIDS"]

log = logging.getLogger(__name__)

DEFAULT_GRIDS = {
    "load_feedback": {"k_oop": (0.5, 1.0, 2.0, 4.0)},
    "preview": {"k_w": (0.15, 0.4), "d_lead": (10.0, 20.0)},
}
"""Gains searched per baseline; the others keep their class defaults (``preview`` also takes
the tuned ``load_feedback`` gains when given as ``fixed``)."""


def _cost(m: dict, ref: dict) -> float:
    return (m["oop_rms"] / ref["oop_rms"] + max(0.0, m["torsion_rms"] / ref["torsion_rms"] - 1)
            + 10.0 * m["terminated"])


def _mean_metrics(task_name, controller, gains, seeds, duration, env_overrides) -> dict:
    """Mean episode metrics of one gain set (one worker's job)."""
    env = get_task(task_name).make_env(duration, **(env_overrides or {}))
    ctrl = make_baseline(controller, gains=gains)
    ms = [episode_metrics(fly_episode(env, ctrl, s)) for s in seeds]
    env.close()
    return {k: float(np.mean([m[k] for m in ms])) for k in ms[0]}


def tune_gains(task, controller: str, grid: dict | None = None, *, fixed: dict | None = None,
               n_seeds: int = 2, duration: float = 10.0, env_overrides: dict | None = None,
               workers: int = 1, progress: bool = True) -> dict:
    """Grid search of ``controller``'s gains on the first ``n_seeds`` train seeds.

    ``workers > 1`` flies the open loop and the grid points in that many processes.
    Returns ``{"gains": best, "cost": J, "open_loop": metrics, "trials": [...], "seeds",
    "duration"}`` (each trial: gains, cost, mean oop_rms and torsion_rms).
    """
    from tqdm import tqdm

    task = get_task(task)
    grid = dict(DEFAULT_GRIDS[controller] if grid is None else grid)
    if not grid:
        raise ValueError(f"empty gain grid for {controller!r}")
    if int(workers) != workers or workers < 1:
        raise ValueError(f"workers must be an integer >= 1; got {workers}")
    seeds = tuple(task.train_seeds[:int(n_seeds)])
    names = sorted(grid)
    gain_sets = [{**(fixed or {}), **dict(zip(names, map(float, values)))}
                 for values in itertools.product(*(grid[n] for n in names))]
    jobs = [("none", {})] + [(controller, g) for g in gain_sets]
    args = [(task.name, c, g, seeds, duration, env_overrides) for c, g in jobs]
    if workers == 1:
        results = [_mean_metrics(*a) for a in tqdm(args, desc=f"tune {controller}",
                                                   disable=not progress)]
    else:
        with ProcessPoolExecutor(max_workers=int(workers)) as pool:
            results = list(tqdm(pool.map(_mean_metrics, *zip(*args)), total=len(args),
                                desc=f"tune {controller}", disable=not progress))
    ref = results[0]
    trials = []
    for gains, m in zip(gain_sets, results[1:]):
        trials.append({"gains": gains, "cost": _cost(m, ref), "oop_rms": m["oop_rms"],
                       "torsion_rms": m["torsion_rms"], "terminated": m["terminated"]})
        log.info("%s %s: J %.3f (OOP RMS %.1f, torsion RMS %.2f)", controller, gains,
                 trials[-1]["cost"], m["oop_rms"], m["torsion_rms"])
    best = min(trials, key=lambda t: t["cost"])
    return {"gains": best["gains"], "cost": best["cost"], "open_loop": ref, "trials": trials,
            "seeds": list(seeds), "duration": duration}
