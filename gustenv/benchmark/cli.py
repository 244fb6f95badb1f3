"""The ``gustenv benchmark`` subcommand (registered by :func:`add_benchmark_command`)."""

from __future__ import annotations

import shlex
import sys

__all__ = ["add_benchmark_command"]


def _seeds(text: str) -> tuple:
    try:
        return tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise ValueError(f"--seeds must be comma-separated integers; got {text!r}") from None


def _cmd_benchmark(args) -> int:
    from gustenv.benchmark.leaderboard import run_benchmark

    rows = run_benchmark(args.task, args.controllers.split(","), episodes=args.episodes,
                         seeds=_seeds(args.seeds) if args.seeds else None,
                         duration=args.duration, output_dir=args.output,
                         progress=not args.quiet, workers=args.workers,
                         fly_only=args.fly_only, les_field=args.les_field,
                         env_overrides={"fidelity": args.fidelity}
                         if args.fidelity != "nonlinear" else None,
                         command="gustenv " + " ".join(shlex.quote(a) for a in sys.argv[1:]))
    if args.fly_only:
        print(f"flew the episodes into {args.output}/episodes")
        return 0
    print(f"{'controller':<40} {'OOP RMS':>9} {'change':>8} {'torsion RMS':>12} "
          f"{'change':>8} {'max dz':>7} {'term.':>6}")
    for r in rows:
        print(f"{r['controller'][:40]:<40} {r['oop_rms']:9.1f} {r['oop_rms_change_pct']:+7.1f}% "
              f"{r['torsion_rms']:12.2f} {r['torsion_rms_change_pct']:+7.1f}% "
              f"{r['max_altitude_deviation']:7.2f} {r['terminations']:>3}/{r['episodes']}")
    print(f"wrote {args.output}/leaderboard.md, leaderboard.csv and plots")
    return 0


def add_benchmark_command(subparsers):
    """Register ``benchmark`` on an argparse ``subparsers`` object; returns the parser."""
    from gustenv.benchmark.policies import BASELINES
    from gustenv.benchmark.tasks import TASKS

    p = subparsers.add_parser("benchmark", help="fly the load-alleviation benchmark and write "
                              "a leaderboard")
    p.add_argument("--task", required=True, help=" | ".join(TASKS))
    p.add_argument("--controllers", default="none,load_feedback",
                   help=f"comma-separated baselines ({', '.join(BASELINES)}; gains as "
                   f"load_feedback@k_oop=2) and/or policy folders "
                   f"(training/policies/<task>/<algo>)")
    p.add_argument("--episodes", type=int, default=None, help="first N seeds (default all)")
    p.add_argument("--seeds", default=None, help="comma-separated seeds (default the task's "
                   "test seeds)")
    p.add_argument("--duration", type=float, default=None, help="episode length [s]")
    p.add_argument("--fidelity", choices=("nonlinear", "linear"), default="nonlinear",
                   help="fly the nonlinear env (the protocol) or its linear model (cheap "
                   "checks)")
    p.add_argument("--les-field", default=None, metavar="PATH",
                   help="the LES field file of an LES task (default: "
                   "$LES_FIELDS_ROOT/les_fields/<case>_laptop/<case>_les.h5, else under the "
                   "working directory)")
    p.add_argument("-o", "--output", default="leaderboard", help="output folder")
    p.add_argument("--workers", type=int, default=1,
                   help="processes flying episodes in parallel (default 1)")
    p.add_argument("--fly-only", action="store_true",
                   help="only fly and cache these controllers' episodes (no open loop, no "
                   "leaderboard): split one run over several processes")
    p.set_defaults(func=_cmd_benchmark)
    return p
