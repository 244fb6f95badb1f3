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

import numpy as np

from gustenv.benchmark.leaderboard import fly_episode
from gustenv.benchmark.metrics import episode_metrics
from gustenv.benchmark.policies import make_baseline
from gustenv.benchmark.tasks import get_task

__all__ = ["tune_gains", "DEFAULT_GRIDS"]

log = logging.getLogger(__name__)

DEFAULT_GRIDS = {
    "load_feedback": {"k_oop": (0.5, 1.0, 2.0, 4.0)},
    "preview": {"k_w": (0.1, 0.25, 0.5), "d_lead": (10.0, 20.0)},
}
"""Gains searched per baseline; the others keep their class defaults (``preview`` also takes
the tuned ``load_feedback`` gains when given as ``fixed``)."""


def _cost(m: dict, ref: dict) -> float:
    return (m["oop_rms"] / ref["oop_rms"] + max(0.0, m["torsion_rms"] / ref["torsion_rms"] - 1)
            + 10.0 * m["terminated"])


def tune_gains(task, controller: str, grid: dict | None = None, *, fixed: dict | None = None,
               n_seeds: int = 2, duration: float = 10.0, env_overrides: dict | None = None,
               progress: bool = True) -> dict:
    """Grid search of ``controller``'s gains on the first ``n_seeds`` train seeds.

    Returns ``{"gains": best, "cost": J, "open_loop": metrics, "trials": [...], "seeds",
    "duration"}`` (each trial: gains, cost, mean oop_rms and torsion_rms).
    """
    from tqdm import tqdm

    task = get_task(task)
    grid = dict(DEFAULT_GRIDS[controller] if grid is None else grid)
    if not grid:
        raise ValueError(f"empty gain grid for {controller!r}")
    seeds = task.train_seeds[:int(n_seeds)]
    env = task.make_env(duration, **(env_overrides or {}))

    def mean_metrics(ctrl) -> dict:
        ms = [episode_metrics(fly_episode(env, ctrl, s)) for s in seeds]
        return {k: float(np.mean([m[k] for m in ms])) for k in ms[0]}

    ref = mean_metrics(make_baseline("none"))
    names = sorted(grid)
    combos = list(itertools.product(*(grid[n] for n in names)))
    trials = []
    for values in tqdm(combos, desc=f"tune {controller} on {task.name}", disable=not progress):
        gains = {**(fixed or {}), **dict(zip(names, map(float, values)))}
        m = mean_metrics(make_baseline(controller, gains=gains))
        trials.append({"gains": gains, "cost": _cost(m, ref), "oop_rms": m["oop_rms"],
                       "torsion_rms": m["torsion_rms"], "terminated": m["terminated"]})
        log.info("%s %s: J %.3f (OOP RMS %.1f, torsion RMS %.2f)", controller, gains,
                 trials[-1]["cost"], m["oop_rms"], m["torsion_rms"])
    env.close()
    best = min(trials, key=lambda t: t["cost"])
    return {"gains": best["gains"], "cost": best["cost"], "open_loop": ref, "trials": trials,
            "seeds": list(seeds), "duration": duration}
