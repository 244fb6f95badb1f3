"""``gustenv reproduce``: the seed paper's matrix, figures and claims report in one command.

``gustenv reproduce --quick -o q``
    smoke run: 6 s flights of L11, L23, L31, K1-K3, VK1-VK3 (flexible and stiff on the LES
    cases), tiny LES fields made on the spot; every figure, table and the report.
``gustenv reproduce -o full --les-field mild=m.h5,regular=r.h5,severe=s.h5 --jobs 2``
    the full matrix (120 s, 21 flexible + 15 stiff flights).
"""

from __future__ import annotations

import logging
import shlex
import sys

__all__ = ["add_reproduce_command", "reproduce_main"]

log = logging.getLogger(__name__)


def add_reproduce_command(sub) -> None:
    """Register ``reproduce`` on the ``gustenv`` subparsers."""
    from gustenv.reproduce.runner import STAGES

    p = sub.add_parser("reproduce", help="the paper's simulation matrix, figures and claims "
                       "report (resumable)")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: short flights of a few cases, tiny LES fields")
    p.add_argument("--aircraft", default="flexible,stiff",
                   help="comma-separated presets among flexible, stiff, sharpy")
    p.add_argument("--cases", default=None, help="comma-separated patterns, e.g. 'L2*,VK*' "
                   "(default all 21; --quick: L11,L23,L31,K*,VK*)")
    p.add_argument("--stiff-all", action="store_true",
                   help="fly the stiff HALE through the Kaimal and von Karman cases too")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (one thread each)")
    p.add_argument("--mpi", action="store_true", help="spread tasks over MPI ranks (mpi4py)")
    p.add_argument("--les-field", default=None,
                   help="LES field files: mild=F,regular=F,severe=F (else the les stage makes "
                        "them: laptop configs, or tiny fields with --quick)")
    p.add_argument("--stage", choices=STAGES, action="append",
                   help="run only this stage (repeatable); default all, in order")
    p.add_argument("--dry-run", action="store_true", help="print the plan and task status")
    p.set_defaults(func=reproduce_main)


def reproduce_main(args) -> int:
    from gustenv.reproduce.runner import STAGES, describe, make_plan, run_stages

    comm = None
    if args.mpi:
        from mpi4py import MPI

        comm = MPI.COMM_WORLD
    command = "gustenv " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    plan = make_plan(args.output, quick=args.quick, cases=args.cases, aircraft=args.aircraft,
                     les_fields=args.les_field, stiff_all=args.stiff_all, command=command)
    if args.dry_run:
        print(describe(plan))
        return 0
    stages = tuple(s for s in STAGES if s in (args.stage or STAGES))
    done = run_stages(plan, stages, jobs=args.jobs, comm=comm, progress=not args.quiet)
    if "report" in done:
        print(f"wrote {done['report']}")
    return 0
