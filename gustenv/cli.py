"""The ``gustenv`` command.

``gustenv wind generate --source kaimal --case regular --seed 1 -o f.h5``
    synthesise a turbulence box and write it in the gustenv.wind format;
``gustenv wind info f.h5``
    print a field's grid, extent and velocity statistics;
``gustenv trim --aircraft sharpy``
    trim the HALE for level flight;
``gustenv fly --aircraft flexible --wind vonkarman --case regular --duration 120 -o run.h5``
    trim, then fly open loop through turbulence, recording time histories;
``gustenv rollout --turbulence les --case regular --controller none --episodes 3 -o runs/``
    episodes of the Gymnasium env (open loop or a baseline controller), recorded;
``gustenv reproduce --quick -o q``
    the seed paper's matrix, figures and claims report (``--quick``: a smoke run).
"""

from __future__ import annotations

import argparse
import logging
import sys
import time

import numpy as np

from gustenv.errors import GustenvError

__all__ = ["main"]

log = logging.getLogger("gustenv")


def _generate(args) -> int:
    from gustenv.wind import CASES, kaimal, von_karman

    if args.case not in CASES:
        raise SystemExit(f"unknown case {args.case!r}; valid: {sorted(CASES)}")
    t0 = time.perf_counter()
    log.info("synthesising %s turbulence, case %s, seed %s ...", args.source, args.case,
             args.seed)
    if args.source == "kaimal":
        stats: dict = {}
        field = kaimal(args.case, duration=args.duration, dt=args.dt or 0.25,
                       coherence=args.coherence, seed=args.seed, stats=stats,
                       spectrum_height=args.spectrum_height)
        extra = f", {stats['fallback_frequencies']} dense-coherence frequencies"
    else:
        field = von_karman(args.case, duration=args.duration, dt=args.dt or 0.05,
                           height=args.height, seed=args.seed)
        extra = ""
    t1 = time.perf_counter()
    log.info("synthesised in %.2f s%s; writing %s", t1 - t0, extra, args.output)
    field.save(args.output)
    if args.xdmf:
        from gustenv.wind import write_xdmf

        log.info("wrote ParaView sidecar %s", write_xdmf(args.output))
    log.info("wrote %s in %.2f s", args.output, time.perf_counter() - t1)
    return 0


def field_summary(path, z_ref: float = 10.0) -> str:
    """A human-readable summary of a field file: grid, extent, statistics per component."""
    from gustenv.wind import open_field

    field = open_field(path, mode="memmap")
    nt, nz, ny, nx = field.shape
    lines = [f"{path}: source {field.source}, grid nx={nx} ny={ny} nz={nz}, {nt} snapshot(s)"]
    for name, (lo, hi), per in zip("xyz", field.extent, field.periodic):
        lines.append(f"  {name}: [{lo:.4g}, {hi:.4g}] m{' (periodic)' if per else ''}")
    if nt > 1:
        lines.append(f"  t: [{field.t[0]:.4g}, {field.t[-1]:.4g}] s")
    if field.frozen_velocity is not None:
        lines.append(f"  frozen box convected at {field.frozen_velocity.tolist()} m/s")
    for key in ("case", "seed", "z0", "u_star", "U_ref", "coherence"):
        if key in field.attrs:
            val = field.attrs[key]
            lines.append(f"  {key}: {val.decode() if isinstance(val, bytes) else val}")
    acc = np.zeros((3, 3))  # per component: sum, sum of squares, count
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for i in range(nt):
        for c, comp in enumerate(field.snapshot(i)):
            a = comp.astype(np.float64)
            acc[c] += (a.sum(), (a * a).sum(), a.size)
            lo[c] = min(lo[c], a.min())
            hi[c] = max(hi[c], a.max())
    mean = acc[:, 0] / acc[:, 2]
    std = np.sqrt(np.maximum(acc[:, 1] / acc[:, 2] - mean**2, 0.0))
    lines.append("  component   mean [m/s]   std [m/s]   min [m/s]   max [m/s]")
    for c, name in enumerate("uvw"):
        lines.append(f"  {name:>9} {mean[c]:12.4f} {std[c]:11.4f} {lo[c]:11.4f} {hi[c]:11.4f}")
    k = int(np.argmin(np.abs(field.z - z_ref)))
    row = [field.snapshot(i)[0][k].astype(np.float64) for i in range(nt)]
    row = np.concatenate([r.ravel() for r in row])
    lines.append(f"  at z = {field.z[k]:.3g} m: U = {row.mean():.3f} m/s, "
                 f"sigma_u = {row.std():.3f} m/s, TI = {100 * row.std() / row.mean():.2f} %")
    return "\n".join(lines)


def _info(args) -> int:
    print(field_summary(args.file))
    return 0


def _wind_for(source: str, case: str, seed, duration: float):
    """A wind object by name: none | vonkarman | kaimal | a gustenv.wind file path."""
    from gustenv.wind import UniformWind, kaimal, open_field, von_karman

    if source == "none":
        return UniformWind()
    if source == "vonkarman":
        return von_karman(case, seed=seed, duration=max(250.0, duration))
    if source == "kaimal":
        return kaimal(case, seed=seed, duration=max(250.0, duration))
    return open_field(source)


def _trim(args) -> int:
    from gustenv.sim import trim

    t0 = time.perf_counter()
    res = trim(args.aircraft, airspeed=args.airspeed, rho=args.rho, gravity=args.gravity)
    loads = res.root_loads()[0]
    print(f"trim of the HALE ({args.aircraft}) at {args.airspeed:g} m/s, rho {args.rho:g}, "
          f"g {args.gravity:g} ({time.perf_counter() - t0:.1f} s)")
    print(f"  angle of attack  {res.alpha_deg:9.4f} deg")
    print(f"  elevator         {res.elevator_deg:9.4f} deg (trailing edge down positive)")
    print(f"  thrust           {res.thrust:9.4f} N")
    print(f"  wing-tip rise    {res.tip_rise():9.4f} m")
    print(f"  root loads       torsion {loads[0]:.2f} N m, OOP {loads[1]:.1f} N m, "
          f"IP {loads[2]:.1f} N m")
    return 0


def _fly(args) -> int:
    from gustenv.sim import Recorder, Simulation

    wind = _wind_for(args.wind, args.case, args.seed, args.duration)
    log.info("trimming the HALE (%s) ...", args.aircraft)
    sim = Simulation(args.aircraft, wind=wind, dt=args.dt, airspeed=args.airspeed,
                     position=(args.x, args.y, args.altitude))
    rec = Recorder(aircraft=args.aircraft, wind=args.wind, case=args.case,
                   seed=-1 if args.seed is None else args.seed, dt=args.dt,
                   airspeed=args.airspeed, duration=args.duration)
    stamps = []                      # wall clock at the start of steps 1 and 2

    def hold(_sim):                  # controls callback: hold the trim, note the time
        if len(stamps) < 2:
            stamps.append(time.perf_counter())
        return None

    t0 = time.perf_counter()
    sim.run(args.duration, controls=hold, recorder=rec, progress=not args.quiet)
    wall = time.perf_counter() - t0
    a = rec.arrays()
    first = stamps[1] - stamps[0] if len(stamps) == 2 else wall
    rest = max(wall - first, 1e-9)
    print(f"flew {sim.t:.2f} s in {wall:.1f} s (first step {first:.1f} s, incl. any one-time "
          f"numba compilation; then {(sim.t - sim.dt) / rest:.2f} simulated s per wall s; "
          f"{np.mean(sim.fsi_history):.1f} FSI iterations per step)")
    from gustenv.analysis import plot_run, summary

    print("  right-wing root loads [N m]      mean       std       min       max")
    for name, st in summary(a["root_loads"]).items():
        print(f"  {name:>28} {st['mean']:9.1f} {st['std']:9.2f} {st['min']:9.1f} {st['max']:9.1f}")
    print(f"  altitude [m]: {a['position'][:, 2].min():.2f} .. {a['position'][:, 2].max():.2f}")
    if args.output:
        print(f"  wrote {rec.save(args.output)}")
    if args.plot:
        title = f"HALE ({args.aircraft}) in {args.wind} ({args.case}), {sim.t:.1f} s"
        print(f"  wrote {plot_run(a, args.plot, title)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gustenv", description=__doc__.splitlines()[0])
    parser.add_argument("-q", "--quiet", action="store_true", help="only warnings and errors")
    sub = parser.add_subparsers(dest="command", required=True)
    wind = sub.add_parser("wind", help="turbulence fields").add_subparsers(dest="wind_command",
                                                                           required=True)
    gen = wind.add_parser("generate", help="synthesise a turbulence box")
    gen.add_argument("--source", choices=("vonkarman", "kaimal"), required=True)
    gen.add_argument("--case", default="regular", help="mild | regular | severe")
    gen.add_argument("--seed", type=int, default=None)
    gen.add_argument("--duration", type=float, default=250.0, help="record length [s]")
    gen.add_argument("--dt", type=float, default=None,
                     help="sample interval [s] (default 0.25 Kaimal, 0.05 von Karman)")
    gen.add_argument("--coherence", default="u", help="Kaimal: coherent components (u, uvw)")
    gen.add_argument("--spectrum-height", default="reference", choices=("reference", "local"))
    gen.add_argument("--height", type=float, default=10.0, help="von Karman altitude [m]")
    gen.add_argument("--xdmf", action="store_true", help="also write a ParaView .xdmf sidecar")
    gen.add_argument("-o", "--output", required=True)
    gen.set_defaults(func=_generate)
    info = wind.add_parser("info", help="grid, extent and statistics of a field file")
    info.add_argument("file")
    info.set_defaults(func=_info)

    tr = sub.add_parser("trim", help="trim the HALE for level flight and print the result")
    tr.add_argument("--aircraft", default="flexible", choices=("flexible", "stiff", "sharpy"))
    tr.add_argument("--airspeed", type=float, default=10.0)
    tr.add_argument("--rho", type=float, default=1.225)
    tr.add_argument("--gravity", type=float, default=9.81)
    tr.set_defaults(func=_trim)

    fly = sub.add_parser("fly", help="trim, then fly open loop through a wind field")
    fly.add_argument("--aircraft", default="flexible", choices=("flexible", "stiff", "sharpy"))
    fly.add_argument("--wind", default="vonkarman",
                     help="none | vonkarman | kaimal | path to a gustenv.wind file")
    fly.add_argument("--case", default="regular", help="mild | regular | severe")
    fly.add_argument("--seed", type=int, default=None)
    fly.add_argument("--duration", type=float, default=120.0, help="[s]")
    fly.add_argument("--dt", type=float, default=0.025, help="[s]")
    fly.add_argument("--airspeed", type=float, default=10.0, help="[m/s]")
    fly.add_argument("--altitude", type=float, default=10.0, help="[m]")
    fly.add_argument("--x", type=float, default=0.0, help="initial x in G [m]")
    fly.add_argument("--y", type=float, default=0.0, help="initial lateral offset Y in G [m]")
    fly.add_argument("-o", "--output", help="HDF5 file for the time histories")
    fly.add_argument("--plot", help="figure of the flight (PNG or PDF by extension)")
    fly.set_defaults(func=_fly)

    from gustenv.envs.rollout import add_rollout_command

    add_rollout_command(sub)
    from gustenv.reproduce.command import add_reproduce_command

    add_reproduce_command(sub)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO,
                        format="%(message)s", stream=sys.stderr)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, GustenvError) as exc:
        print(f"gustenv: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
