"""Run the benchmark protocol: fly each controller on the same seeds, write the leaderboard.

:func:`run_benchmark` flies every controller (baseline name or policy folder) on the task's
test seeds (or given ones), always including open loop ``"none"`` as the reference of the
% changes, and writes to ``output_dir``:

``leaderboard.csv``  one row per controller: the mean of every metric, its 95 % half-width
                     (``<metric>_ci95``), ``<metric>_change_pct`` against open loop for the
                     loads, ``episodes``, ``terminations``, ``gains`` / policy folder;
``leaderboard.md``   the same as a Markdown table, with the task, seeds, command and commit;
``episodes.csv``     one row per (controller, seed);
``oop_histories.png``, ``load_psd.png``, ``actuator_use.png`` (:mod:`gustenv.benchmark.plots`);
``episodes/``        each episode's histories (``.npz``): a rerun with more controllers reuses
                     the episodes already flown with the same settings (resumable).
"""

from __future__ import annotations

import csv
import hashlib
import json
import logging
import math
import re
import subprocess
from pathlib import Path

import numpy as np
from tqdm import tqdm

from gustenv.benchmark.metrics import (LOWER_IS_BETTER, METRICS, EpisodeHistory, change_pct,
                                       episode_metrics, summarise)
from gustenv.benchmark.policies import resolve_controller
from gustenv.benchmark.tasks import get_task

__all__ = ["run_benchmark", "fly_episode", "git_commit"]

log = logging.getLogger(__name__)


def git_commit() -> str:
    """The commit of the gustenv checkout (``"unknown"`` outside a git work tree)."""
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, cwd=Path(__file__).resolve().parent, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True,
                               cwd=Path(__file__).resolve().parent, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if out.returncode != 0:
        return "unknown"
    return out.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def fly_episode(env, controller, seed: int) -> EpisodeHistory:
    """Fly one episode of ``env`` (a HALEEnv) with ``controller(env, obs)`` from ``seed``."""
    from gustenv.envs.hale_env import _wrap

    obs, info = env.reset(seed=int(seed))
    ch = tuple(env.channels)
    t, loads, alt, head, act = [], [], [], [], []

    def sample(info):
        fs = env.sim.flight_state()
        t.append(env.sim.t)
        loads.append(np.asarray(info["root_loads"]) - env._trim_loads)
        alt.append(fs["position"][2] - env.altitude)
        head.append(_wrap(fs["heading"] - env.heading0))
        act.append([env.position[c] - env._centre[c] for c in ch])

    sample(info)
    while True:
        obs, _, term, trunc, info = env.step(controller(env, obs))
        sample(info)
        if term or trunc:
            break
    return EpisodeHistory(np.array(t), np.array(loads), np.array(alt), np.array(head),
                          np.array(act), ch, info["termination_reason"],
                          info["truncation_reason"])


def _unique_labels(resolved: list) -> list:
    """``(entry, label, controller)`` with every label that two entries share followed by
    its entry (two policy folders of the same algorithm and task), so rows and episode files
    stay apart."""
    labels = [label for _, label, _ in resolved]
    return [(e, label if labels.count(label) == 1 else f"{label} ({e})", c)
            for e, label, c in resolved]


def _slug(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", label).strip("_")


def _episode_key(task, entry, ctrl, seed, duration, overrides, wind=None) -> str:
    desc = {"task": task.name, "entry": entry, "seed": int(seed), "duration": duration,
            "gains": getattr(ctrl, "gains", None), "overrides": repr(overrides)}
    if wind is not None:            # an LES task: the field and the seed's entry in it
        desc["wind"] = {"identity": wind["identity"],
                        "entry": list(wind["entries"].get(int(seed), ()))}
    folder = getattr(ctrl, "folder", None)
    if folder is not None:
        desc["policy"] = hashlib.sha256((Path(folder) / "model.zip").read_bytes()).hexdigest()
    return json.dumps(desc, sort_keys=True, default=str)


def _load_cached(path: Path, key: str):
    if not path.exists():
        return None
    with np.load(path, allow_pickle=False) as z:
        if str(z["key"]) != key:
            return None
        return EpisodeHistory(z["t"], z["loads"], z["altitude_error"], z["heading_error"],
                              z["actuators"], tuple(str(c) for c in z["channels"]),
                              str(z["termination_reason"]), str(z["truncation_reason"]))


def _save(path: Path, key: str, h: EpisodeHistory) -> None:
    np.savez_compressed(path, key=key, channels=np.array(h.channels),
                        termination_reason=h.termination_reason,
                        truncation_reason=h.truncation_reason, **h.arrays())


def _fly_job(task_name, entry, seed, duration, overrides, path, key) -> str:
    """One episode in a worker process: build the env and controller, fly, save."""
    task = get_task(task_name)
    env = task.make_env(duration, **overrides)
    _, ctrl = resolve_controller(entry, task, env)
    _save(Path(path), key, fly_episode(env, ctrl, seed))
    env.close()
    return str(path)


def run_benchmark(task, controllers, *, episodes: int | None = None, seeds=None,
                  duration: float | None = None, output_dir="leaderboard",
                  env_overrides: dict | None = None, progress: bool = True,
                  command: str | None = None, workers: int = 1,
                  fly_only: bool = False, les_field=None) -> list[dict]:
    """Fly the protocol and write the leaderboard (see the module docstring).

    Parameters
    ----------
    task : str or Task
        A name of :data:`~gustenv.benchmark.TASKS`.
    controllers : sequence of str
        Baseline names (``none``, ``pitch_damper``, ``load_feedback``, ``preview``) or policy
        folders; ``none`` is added first if missing.
    episodes : int, optional
        Fly the first ``episodes`` seeds (default all).
    seeds : sequence of int, optional
        Episode seeds (default the task's test seeds).
    duration : float, optional
        Episode length [s] (default the task's).
    output_dir : path
        Where the leaderboard goes (created).
    env_overrides : dict, optional
        Extra ``HALEEnv`` keyword arguments (e.g. a small aircraft in tests).
    command : str, optional
        The command line to print in ``leaderboard.md``.
    workers : int
        Fly the episodes not already in ``output_dir/episodes`` in this many processes.
    fly_only : bool
        Only fly and cache the episodes of ``controllers`` (open loop is not added) and
        write nothing else: splits one leaderboard over several runs; returns [].
    les_field : path, optional
        The field file of an LES task (default: found by
        :func:`~gustenv.benchmark.les_wind.find_les_field`); its identity is part of every
        episode's cache key.

    Returns
    -------
    list of dict
        One row per controller (the CSV's content).
    """
    from gustenv.benchmark.plots import plot_actuators, plot_histories, plot_psd

    task = get_task(task)
    seeds = tuple(int(s) for s in (task.test_seeds if seeds is None else seeds))
    if episodes is not None:
        if int(episodes) != episodes or not 1 <= episodes <= len(seeds):
            raise ValueError(f"episodes must be an integer in [1, {len(seeds)}] (the number of "
                             f"seeds); got {episodes}")
        seeds = seeds[:int(episodes)]
    if not seeds:
        raise ValueError("no seeds to fly")
    entries = [c.strip() for c in controllers if c.strip()]
    if not fly_only:
        if "none" in entries:
            entries.remove("none")
        entries.insert(0, "none")
    overrides = dict(env_overrides or {})
    if les_field is not None:
        if task.turbulence != "les":
            raise ValueError(f"les_field is only for an LES task; {task.name} flies "
                             f"{task.turbulence!r}")
        overrides["les_field"] = str(les_field)
    env = task.make_env(duration, **overrides)
    wind = None
    if task.turbulence == "les":
        from gustenv.reproduce.tasks import field_identity

        wind = {"path": env.les["path"], "identity": field_identity(env.les["path"]),
                "entries": env.les["entries"]}
    resolved = _unique_labels([(e, *resolve_controller(e, task, env)) for e in entries])
    out = Path(output_dir)
    (out / "episodes").mkdir(parents=True, exist_ok=True)
    if int(workers) != workers or workers < 1:
        raise ValueError(f"workers must be an integer >= 1; got {workers}")
    histories: dict[str, list] = {}
    per_episode = []
    bar = tqdm(total=len(resolved) * len(seeds), desc=f"{task.name}", unit="episode",
               disable=not progress)
    jobs = {}
    for entry, label, ctrl in resolved:
        for seed in seeds:
            key = _episode_key(task, entry, ctrl, seed, env.duration, overrides, wind)
            path = out / "episodes" / f"{_slug(label)}_{seed}.npz"
            if _load_cached(path, key) is None:
                jobs[(label, seed)] = (task.name, entry, seed, env.duration, overrides, path,
                                       key)
    if workers > 1 and len(jobs) > 1:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=min(int(workers), len(jobs))) as pool:
            futures = [pool.submit(_fly_job, *job) for job in jobs.values()]
            for fut in as_completed(futures):
                fut.result()
                bar.update()
        jobs = {}
    if fly_only:
        for label, seed in jobs:
            job = jobs[(label, seed)]
            _save(job[5], job[6], fly_episode(env, dict((r[1], r[2]) for r in resolved)[label],
                                              seed))
            bar.update()
        bar.close()
        env.close()
        return []
    for entry, label, ctrl in resolved:
        histories[label] = []
        for seed in seeds:
            key = _episode_key(task, entry, ctrl, seed, env.duration, overrides, wind)
            path = out / "episodes" / f"{_slug(label)}_{seed}.npz"
            if (label, seed) in jobs:
                h = fly_episode(env, ctrl, seed)
                _save(path, key, h)
                bar.update()
            else:
                h = _load_cached(path, key)
            histories[label].append(h)
            m = episode_metrics(h)
            per_episode.append({"controller": label, "seed": seed,
                                "end": h.termination_reason or h.truncation_reason, **m})
            bar.set_postfix(controller=label, oop_rms=f"{m['oop_rms']:.1f}")
    bar.close()
    env.close()
    rows = _rows(resolved, per_episode, seeds)
    _write(out, task, rows, per_episode, seeds, env.duration, command, overrides, wind)
    plot_histories(histories, out / "oop_histories.png", task.name)
    plot_psd(histories, out / "load_psd.png", task.name)
    plot_actuators(histories, out / "actuator_use.png", task.name)
    return rows


def _rows(resolved, per_episode, seeds) -> list[dict]:
    ref = summarise([r for r in per_episode if r["controller"] == "none"])
    rows = []
    for entry, label, ctrl in resolved:
        eps = [r for r in per_episode if r["controller"] == label]
        s = summarise(eps)
        row = {"controller": label}
        for k in METRICS:
            if k == "terminated":
                continue
            row[k] = s[k][0]
            row[f"{k}_ci95"] = s[k][1]
            if k in LOWER_IS_BETTER:
                row[f"{k}_change_pct"] = change_pct(s[k][0], ref[k][0])
        row["terminations"] = int(sum(r["terminated"] for r in eps))
        row["truncations"] = sum(1 for r in eps if r["end"] not in ("duration", "") and
                                 not r["terminated"])
        row["episodes"] = len(eps)
        folder = getattr(ctrl, "folder", None)
        row["source"] = str(folder) if folder is not None else json.dumps(
            getattr(ctrl, "gains", {}), sort_keys=True)
        rows.append(row)
    return rows


def _fmt(v, half=None, digits=1) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    s = f"{v:.{digits}f}"
    return s + (f" ± {half:.{digits}f}" if half is not None else "")


def _write(out: Path, task, rows, per_episode, seeds, duration, command,
           overrides=None, wind=None) -> None:
    keys = list(rows[0])
    with open(out / "leaderboard.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r[k] is None else r[k]) for k in keys})
    with open(out / "episodes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(per_episode[0]))
        w.writeheader()
        w.writerows(per_episode)
    lines = [f"# Leaderboard: {task.name}", "",
             f"{task.description}. {len(seeds)} episode(s) of {duration:g} s, seeds "
             f"{', '.join(map(str, seeds))}; agent step {task.control_dt:g} s. Mean ± 95 % "
             f"interval (Student t) over the episodes; % change against open loop (`none`) on "
             f"the same seeds. Loads are root moments minus trim, both wings pooled [N m]."
             + (f" Env overrides: {overrides}." if overrides else "")
             + (f" Wind field `{wind['path']}` (identity {wind['identity'][:12]})."
                if wind else ""), "",
             f"Commit `{git_commit()}`" + (f"; command: `{command}`" if command else ""), "",
             "| controller | OOP RMS [N m] | Δ OOP RMS | OOP peak [N m] | Δ peak | torsion RMS "
             "[N m] | Δ torsion | IP RMS [N m] | aileron RMS [deg] | aileron rate RMS [deg/s] "
             "| elevator RMS [deg] | max alt. dev. [m] | max heading dev. [deg] | "
             "terminations |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        def c(k):
            return _fmt(r[k], r.get(f"{k}_ci95"))

        lines.append(
            f"| {r['controller']} | {c('oop_rms')} | {r['oop_rms_change_pct']:+.1f} % | "
            f"{c('oop_peak')} | {r['oop_peak_change_pct']:+.1f} % | {c('torsion_rms')} | "
            f"{r['torsion_rms_change_pct']:+.1f} % | {c('ip_rms')} | "
            f"{_fmt(r['aileron_rms_deg'], r['aileron_rms_deg_ci95'], 2)} | "
            f"{_fmt(r['aileron_rate_rms_deg_s'], r['aileron_rate_rms_deg_s_ci95'], 1)} | "
            f"{_fmt(r['elevator_rms_deg'], r['elevator_rms_deg_ci95'], 2)} | "
            f"{_fmt(r['max_altitude_deviation'], r['max_altitude_deviation_ci95'], 2)} | "
            f"{_fmt(r['max_heading_deviation_deg'], r['max_heading_deviation_deg_ci95'], 1)} | "
            f"{r['terminations']}/{r['episodes']} |")
    lines += ["", "Controllers (gains or policy folder):", ""]
    lines += [f"- `{r['controller']}`: {r['source']}" for r in rows]
    lines += ["", "Figures: `oop_histories.png`, `load_psd.png`, `actuator_use.png`.", ""]
    (out / "leaderboard.md").write_text("\n".join(lines))
