"""The LQG baseline's gust model on the linear env: open loop against four LQG designs on the
validation seeds of a task (30 s episodes), written as a Markdown table.

    PYTHONPATH=. python docs/benchmark/lqg_linear_check.py HALE-VK-regular HALE-Kaimal-severe \
        > docs/benchmark/lqg_linear_check.md

The designs (:class:`gustenv.linear.control.LQGController`, default weights, effort 1):
``white stations`` models every gust input as independent white noise of 0.5 m/s (the
earlier ``lqg``), ``gust model`` the task's :class:`~gustenv.linear.control.GustModel`
(``lqg`` now); each designed per physics step (0.025 s, the model's own step, while the
controller is called every agent step of 0.05 s) or at the agent step. ~1 CPU-min per task
after the linear model is cached.
"""

import sys
import time

import numpy as np

from gustenv.benchmark import fly_episode, get_task, make_baseline
from gustenv.benchmark.leaderboard import git_commit
from gustenv.benchmark.metrics import episode_metrics
from gustenv.linear.control import GustModel, LQGController

WHITE = GustModel((0.5,) * 3, (1e-6,) * 3, (0.0,) * 3)


def _fmt(values, digits: int = 1) -> str:
    return ", ".join(f"{v:.{digits}f}" for v in values)


def table(name: str) -> list[str]:
    task = get_task(name)
    env = task.make_env(fidelity="linear")
    gust = GustModel.for_source(env.source.kind, env.case, env.altitude, env.airspeed)
    designs = {"none": make_baseline("none", task)}
    for label, g in (("white stations", WHITE), ("gust model", gust)):
        for steps, when in ((1, "physics step"), (env.n_sub, "agent step")):
            designs[f"{label}, {when}"] = LQGController(env.linear, env.authority, gust=g,
                                                       steps=steps)
    out = {}
    for label, ctrl in designs.items():
        m = [episode_metrics(fly_episode(env, ctrl, s)) for s in task.validation_seeds]
        out[label] = {k: float(np.mean([e[k] for e in m])) for k in m[0]}
    ref = out["none"]
    lines = [f"### {name}, linear env, validation seeds {list(task.validation_seeds)}", "",
             f"Gust model (u, v, w): sigma {_fmt(gust.sigma, 2)} m/s, L {_fmt(gust.length)} m, "
             f"spanwise l {_fmt(gust.spanwise)} m, met at {gust.airspeed:g} m/s.", "",
             "| design | OOP RMS [N m] | Δ OOP | torsion RMS [N m] | Δ torsion | aileron RMS "
             "[deg] | max alt. dev. [m] | terminated |", "|---|---|---|---|---|---|---|---|"]
    for label, r in out.items():
        lines.append(f"| {label} | {r['oop_rms']:.1f} | "
                     f"{100 * (r['oop_rms'] / ref['oop_rms'] - 1):+.1f} % | "
                     f"{r['torsion_rms']:.2f} | "
                     f"{100 * (r['torsion_rms'] / ref['torsion_rms'] - 1):+.1f} % | "
                     f"{r['aileron_rms_deg']:.2f} | {r['max_altitude_deviation']:.2f} | "
                     f"{r['terminated']:.0f} |")
    return lines + [""]


def main(tasks) -> int:
    t0 = time.process_time()
    lines = ["# LQG gust model on the linear env", "",
             f"Commit `{git_commit()}`; command: `python docs/benchmark/lqg_linear_check.py "
             f"{' '.join(tasks)}`. Means over the validation seeds, 30 s episodes.", ""]
    for name in tasks:
        lines += table(name)
    lines.append(f"CPU: {time.process_time() - t0:.0f} s.")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["HALE-VK-regular", "HALE-Kaimal-severe"]))
