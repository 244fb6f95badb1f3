"""Tune the classical baselines' gains on a task's train seeds (coarse grid search).

    nice -n 10 python training/tune_baselines.py HALE-VK-regular [--seeds 2] [--duration 8]
        [--workers 5]

Searches ``load_feedback`` (k_oop), then ``preview`` (k_w, d_lead) on top of the tuned load
feedback (:mod:`gustenv.benchmark.tuning`: cost, grid), and merges the result into
``gustenv/benchmark/tuned_gains.json`` (with the trials, seeds, duration and commit), which
the benchmark's ``load_feedback`` and ``preview`` then use on that task.
"""

from __future__ import annotations

import argparse
import json
import sys


def main(argv=None) -> int:
    from gustenv.benchmark.leaderboard import git_commit
    from gustenv.benchmark.tasks import GAINS_FILE
    from gustenv.benchmark.tuning import tune_gains

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("task")
    p.add_argument("--seeds", type=int, default=2, help="number of train seeds")
    p.add_argument("--duration", type=float, default=10.0, help="episode length [s]")
    p.add_argument("--only", default="load_feedback,preview", help="baselines to tune")
    p.add_argument("--workers", type=int, default=1, help="processes (one per grid point)")
    args = p.parse_args(argv)
    results = {}
    for name in args.only.split(","):
        fixed = results.get("load_feedback", {}).get("gains") if name == "preview" else None
        results[name] = tune_gains(args.task, name, fixed=fixed, n_seeds=args.seeds,
                                   duration=args.duration, workers=args.workers)
        results[name]["commit"] = git_commit()
        results[name]["command"] = "python training/tune_baselines.py " + " ".join(
            sys.argv[1:] if argv is None else argv)
        print(f"{args.task} {name}: {results[name]['gains']} (J {results[name]['cost']:.3f})",
              flush=True)
        data = json.loads(GAINS_FILE.read_text()) if GAINS_FILE.exists() else {}
        data.setdefault(args.task, {})[name] = results[name]
        GAINS_FILE.write_text(json.dumps(data, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
