"""The ``les`` command: ``les run config.toml``, ``les info config.toml [--json]``,
``les report config.toml`` (a finished run's validation and spin-up history), ``les validate``.

Run in parallel with ``mpiexec -n 4 les run config.toml`` (needs the ``[mpi]`` extra); a run
started without an MPI launcher never imports mpi4py.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys

__all__ = ["main", "world_communicator"]

_MPI_ENV = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS")


def world_communicator():
    """``MPI.COMM_WORLD`` when launched by an MPI launcher with more than one rank, else None."""
    if not any(k in os.environ for k in _MPI_ENV):
        return None
    from mpi4py import MPI
    return MPI.COMM_WORLD if MPI.COMM_WORLD.Get_size() > 1 else None


def _dims(text):
    if text is None:
        return None
    try:
        a, b = (int(s) for s in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--dims must look like 2x2, got {text!r}") from None
    return a, b


def _setup_logging(rank: int, quiet: bool) -> None:
    level = logging.WARNING if (quiet or rank != 0) else logging.INFO
    logging.basicConfig(level=level, stream=sys.stdout,
                        format="%(asctime)s %(message)s", datefmt="%H:%M:%S")


def cmd_run(args) -> int:
    from les.config import load_config
    from les.run import Run
    comm = world_communicator()
    rank = 0 if comm is None else comm.Get_rank()
    _setup_logging(rank, args.quiet)
    cfg = load_config(args.config)
    if args.output is not None:
        import dataclasses
        cfg = dataclasses.replace(cfg, output=dataclasses.replace(cfg.output,
                                                                  directory=args.output))
    res = Run(cfg, comm=comm, dims=args.dims).execute(restart=args.restart,
                                                      stop_after_steps=args.stop_after_steps)
    if rank == 0:
        if res.completed:
            print(f"done: {res.steps} steps, t = {res.time:.3f} s, "
                  f"{res.wall_per_step:.3f} s/step; field {res.field_path}, "
                  f"statistics {res.stats_path}")
        else:
            print(f"stopped after step {res.steps} (t = {res.time:.3f} s); resume with "
                  f"--restart from {res.checkpoint_path}")
    return 0


def cmd_info(args) -> int:
    from les.config import load_config
    from les.cost import estimate_cost
    cfg = load_config(args.config)
    est = estimate_cost(cfg, us_per_point_step=args.us_per_point)
    if args.json:
        import json
        from les.fields import case_field_path
        data = est.as_dict()
        data["config"] = str(args.config)
        data["field_path"] = str(case_field_path(cfg))
        print(json.dumps(data, indent=2))
    else:
        print(est.report())
    return 0


def cmd_validate(args) -> int:
    from les.validate import run_validation
    _setup_logging(0, args.quiet)
    table, ok = run_validation(args.output, quick=args.quick, restart=args.restart)
    print(table)
    return 0 if ok else 1


def cmd_report(args) -> int:
    from pathlib import Path
    from les.config import load_config
    from les.fieldstats import plot_history, run_report, settling_time
    cfg = load_config(args.config)
    folder = Path(cfg.output.directory if args.output is None else args.output)
    ok = True
    if list(folder.glob("*_les.h5")):
        text, checks = run_report(folder, paper=args.paper)
        print(text)
        ok = all(c.passed for c in checks)
    else:
        print(f"{folder}: no finished field yet; spin-up histories only")
        ok = False
    # settling after each refinement: a later stage's reference is its last third, the
    # target grid's the sampling window
    ends = [0.0] + [float(sum(s.duration for s in cfg.stages[:i + 1]))
                    for i in range(len(cfg.stages))]
    hists = [(f"stage {i + 1}", folder / f"stage{i + 1}" / "history.h5", ends[i], ends[i + 1])
             for i in range(1, len(cfg.stages))]
    hists.append(("target", folder / "history.h5", ends[-1], cfg.run.spinup))
    for name, path, t0, t1 in hists:
        if not path.exists():
            continue
        ref = t1 if name == "target" else t1 - (t1 - t0) / 3
        zb = (0.02, cfg.output.z_max / cfg.grid.lz)  # the written sub-volume above 0.02 H
        try:
            s = settling_time(path, ref, window=args.window, z_band=zb)
        except ValueError as exc:
            print(f"\n{name}: {exc}")
            continue
        print(f"\n{name}: refined at t = {s.t_refine:.0f} s; reference t >= {ref:.0f} s "
              f"(u* = {s.u_star_ref:.4f} m/s); stationary (u* within 2 %, sigma_u(z) within "
              f"5 % for {zb[0] * cfg.grid.lz:.0f} <= z <= {zb[1] * cfg.grid.lz:.0f} m, "
              f"{args.window:g} s windows) from t = {s.t_settled:.0f} s, i.e. "
              f"{s.settling_time:.0f} s after the refinement")
        for w0, du, ds in zip(s.window_start, s.dev_u_star, s.dev_sigma_u):
            print(f"  window {w0:7.0f} s: |u*/ref - 1| = {100 * du:5.2f} %, "
                  f"max_z |sigma_u/ref - 1| = {100 * ds:5.2f} %")
    if args.png:
        print(f"figure: {plot_history(folder, args.png, t_sample=cfg.run.spinup)}")
    return 0 if ok else 1


def main(argv=None) -> int:
    """Entry point of the ``les`` console script."""
    p = argparse.ArgumentParser(prog="les", description="Neutral ABL large-eddy simulation "
                                "writing gustenv.wind 3D wind fields.")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run (or resume) a config")
    r.add_argument("config")
    r.add_argument("--restart", action="store_true", help="resume from the checkpoint")
    r.add_argument("--stop-after-steps", type=int, default=None,
                   help="checkpoint and stop after N steps of this session")
    r.add_argument("--dims", type=_dims, default=None, help="pencil grid, e.g. 2x2")
    r.add_argument("--output", default=None, help="override output.directory")
    r.add_argument("--quiet", action="store_true")
    r.set_defaults(func=cmd_run)
    i = sub.add_parser("info", help="grid, stages, steps per stage, estimated core-hours and "
                       "output size of a config")
    i.add_argument("config")
    i.add_argument("--us-per-point", type=float, default=None,
                   help="measured µs per point per step (default: the benchmark figure)")
    i.add_argument("--json", action="store_true", help="print the plan as JSON")
    i.set_defaults(func=cmd_info)
    rp = sub.add_parser("report", help="validation table, 10 m statistics and spin-up "
                        "settling of a finished run")
    rp.add_argument("config")
    rp.add_argument("--output", default=None, help="run folder (default: output.directory)")
    rp.add_argument("--paper", type=float, nargs=2, default=None, metavar=("U10", "TI"),
                    help="the seed paper's U10 [m/s] and TI [%%] for the comparison")
    rp.add_argument("--png", default=None, help="write the stage-history figure here")
    rp.add_argument("--window", type=float, default=50.0,
                    help="averaging window of the settling test [s] (default 50)")
    rp.set_defaults(func=cmd_report)
    v = sub.add_parser("validate", help="small ABL run with the statistical checks")
    v.add_argument("--output", default="les_validate")
    v.add_argument("--quick", action="store_true", help="very short run (smoke test)")
    v.add_argument("--restart", action="store_true", help="resume an interrupted validation")
    v.add_argument("--quiet", action="store_true")
    v.set_defaults(func=cmd_validate)
    args = p.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as exc:
        print(f"les: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
