"""The gustenv command: fly the HALE through turbulence, trim it, make and inspect wind fields.

examples:
  gustenv fly --aircraft flexible --wind vonkarman --case regular --seed 1 --duration 5 --plot flight.png
  gustenv trim --aircraft sharpy
  gustenv wind generate --source kaimal --case regular --seed 1 -o regular.h5
  gustenv wind info regular.h5
  gustenv rollout --turbulence vonkarman --case regular --episodes 3 -o runs
  gustenv cache info
  gustenv reproduce --quick -o q

The first run compiles the numerical kernels once (about 140 CPU-seconds, shared by every
core); later runs start in seconds. Trims and Kaimal boxes are cached on disk
($GUSTENV_CACHE_DIR, default ~/.cache/gustenv; see `gustenv cache info`). Each subcommand
has its own --help.
"""

from __future__ import annotations

import argparse
import logging
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

from gustenv.cliargs import (
    HelpFormatter, UsageError, choice, finite, positive, seed, source_or_file,
)
from gustenv.errors import GustenvError

__all__ = ["main", "build_parser", "WIND_SOURCES", "field_summary"]

log = logging.getLogger("gustenv")

AIRCRAFT = ("flexible", "stiff", "sharpy")
WAKE_PANELS = 20                           # wake rows of fly (SHARPy's, Simulation's default)
CASES = ("mild", "regular", "severe")      # gustenv.wind.CASES (not imported: --help stays fast)


def _none(case, seed, duration):
    from gustenv.wind import UniformWind

    return UniformWind()                   # still air


def _vonkarman(case, seed, duration):
    from gustenv.wind import von_karman

    return von_karman(case, seed=seed, duration=max(250.0, duration))


def _kaimal(case, seed, duration):
    from gustenv.wind import kaimal

    return kaimal(case, seed=seed, duration=max(250.0, duration))


def _mann(case, seed, duration):
    from gustenv.wind import mann

    return mann(case, seed=seed)           # 4096 m long, periodic in x: any duration


#: Named wind sources of ``gustenv fly --wind``: name -> factory(case, seed, duration [s]).
#: Register a new source with one line here.
WIND_SOURCES = {"none": _none, "vonkarman": _vonkarman, "kaimal": _kaimal, "mann": _mann}


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose help shows defaults and wraps the description (every subparser
    inherits it); the epilog is printed as written."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        if kwargs.get("description"):
            kwargs["description"] = textwrap.fill(kwargs["description"], 79)
        super().__init__(*args, **kwargs)


# ---------------------------------------------------------------------------- wind
def _generate(args) -> int:
    from gustenv.wind import kaimal, von_karman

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


def add_wind_commands(sub) -> None:
    """``gustenv wind generate|info``."""
    wind = sub.add_parser("wind", help="make and inspect turbulence fields")
    wsub = wind.add_subparsers(dest="wind_command", required=True, metavar="{generate,info}")
    gen = wsub.add_parser("generate", help="synthesise a turbulence box and write it "
                          "(gustenv.wind HDF5 format)")
    gen.add_argument("--source", type=choice(("vonkarman", "kaimal"), "source"), required=True,
                     help="vonkarman | kaimal")
    gen.add_argument("--case", type=choice(CASES, "case"), default="regular",
                     help="turbulence case: mild | regular | severe (seed paper, table 1)")
    gen.add_argument("--seed", type=seed, default=None,
                     help="random seed, an integer >= 0 (default: a fresh random one)")
    gen.add_argument("--duration", type=positive("s"), default=250.0, help="record length [s]")
    gen.add_argument("--dt", type=positive("s"), default=None,
                     help="sample interval [s] (default 0.25 for kaimal, 0.05 for vonkarman)")
    gen.add_argument("--coherence", default="u", help="kaimal: coherent components (u or uvw)")
    gen.add_argument("--spectrum-height", default="reference",
                     type=choice(("reference", "local"), "spectrum height"),
                     help="kaimal: spectra at the reference height or at each height "
                          "(reference | local)")
    gen.add_argument("--height", type=positive("m"), default=10.0,
                     help="vonkarman: altitude of the length scales [m]")
    gen.add_argument("--xdmf", action="store_true", help="also write a ParaView .xdmf sidecar")
    gen.add_argument("-o", "--output", required=True, help="output file (.h5)")
    gen.set_defaults(func=_generate, check=lambda a: _writable(a.output, "--output"))
    info = wsub.add_parser("info", help="grid, extent and statistics of a field file")
    info.add_argument("file", help="a gustenv.wind HDF5 file")
    info.set_defaults(func=_info)


# ---------------------------------------------------------------------------- trim and fly
class _CompileNotice:
    """The first-run notice, said once per command: when the kernels are compiled in parallel
    worker processes (:func:`gustenv.compilation.precompile`) or, failing that, when numba
    starts compiling in this process."""

    def __init__(self):
        self.said = False

    def _say(self, text: str) -> None:
        if not self.said and log.isEnabledFor(logging.INFO):
            print(f"compiling numerical kernels, first run only, {text} ...", file=sys.stderr,
                  flush=True)
        self.said = True

    def parallel(self, workers: int, estimate_s: float) -> None:
        self._say(f"~{estimate_s:.0f} s on {workers} cores (longer on a busy machine)")

    def serial(self) -> None:
        from gustenv.compilation import first_run_cpu_s

        self._say(f"~{first_run_cpu_s():.0f} s on a free core (longer on a busy machine)")


def _compile_first(notice: _CompileNotice):
    """Fill numba's cache with the first-run kernels in parallel (if any is missing)."""
    from gustenv.compilation import precompile

    return precompile(on_start=notice.parallel)


def _trim(args) -> int:
    from gustenv.compilation import CompileWatch
    from gustenv.sim import trim

    t0 = time.perf_counter()
    notice = _CompileNotice()
    with CompileWatch(notice.serial):
        _compile_first(notice)
        res = trim(args.aircraft, airspeed=args.airspeed, rho=args.rho, gravity=args.gravity)
    loads = res.root_loads()[0]
    print(f"trim of the HALE ({args.aircraft}) at {args.airspeed:g} m/s, rho {args.rho:g} "
          f"kg/m^3, g {args.gravity:g} m/s^2 ({time.perf_counter() - t0:.1f} s)")
    print(f"  angle of attack  {res.alpha_deg:9.4f} deg")
    print(f"  elevator         {res.elevator_deg:9.4f} deg (trailing edge down positive)")
    print(f"  thrust           {res.thrust:9.4f} N")
    print(f"  wing-tip rise    {res.tip_rise():9.4f} m")
    print(f"  root loads       torsion {loads[0]:.2f} N m, OOP {loads[1]:.1f} N m, "
          f"IP {loads[2]:.1f} N m")
    return 0


def _writable(path, option: str) -> None:
    """A usage error unless ``path`` can be created (its folder exists)."""
    if path is None:
        return
    folder = Path(path).resolve().parent
    if not folder.is_dir():
        raise UsageError(f"{option} {path}: folder {folder} does not exist")


def _check_fly(args) -> None:
    """Every fly setting that can be judged without work (before wind and trim)."""
    n = int(round(args.duration / args.dt))
    if n < 1:
        raise UsageError(f"--duration {args.duration:g} s is shorter than one time step "
                         f"(--dt {args.dt:g} s)")
    _writable(args.output, "--output")
    if args.plot is not None:
        from matplotlib.backend_bases import FigureCanvasBase

        ext = Path(args.plot).suffix.lstrip(".").lower()
        kinds = FigureCanvasBase.get_supported_filetypes()
        if ext not in kinds:
            raise UsageError(f"--plot {args.plot}: unknown figure type {ext!r}; valid: "
                             f"{', '.join(sorted(kinds))}")
        _writable(args.plot, "--plot")
    if args.wind not in WIND_SOURCES:            # a file: cheap format and time-range check
        from gustenv.wind import open_field

        field = open_field(args.wind, mode="memmap")
        if field.t.size > 1 and args.duration > field.t[-1]:
            raise UsageError(f"--duration {args.duration:g} s exceeds the time record of "
                             f"{args.wind} ([{field.t[0]:g}, {field.t[-1]:g}] s)")


def _fly(args) -> int:
    from gustenv.analysis import plot_run, summary
    from gustenv.compilation import CompileWatch
    from gustenv.envs.cache import get_model, get_trim
    from gustenv.sim import Recorder, Simulation

    if args.seed is None:
        args.seed = int(np.random.SeedSequence().entropy % 2**31)
        log.info("seed %d (pass --seed %d to fly the same turbulence again)", args.seed,
                 args.seed)
    if args.wind in WIND_SOURCES:
        wind = WIND_SOURCES[args.wind](args.case, args.seed, args.duration)
    else:
        from gustenv.wind import open_field

        wind = open_field(args.wind)
    notice = _CompileNotice()
    watch = CompileWatch(notice.serial)
    with watch:
        pre = _compile_first(notice)
        in_precompile = watch.seconds           # this process's share, inside pre.wall_s
        log.info("trimming the HALE (%s) at %g m/s ...", args.aircraft, args.airspeed)
        t0 = time.perf_counter()
        model = get_model(args.aircraft)
        tr = get_trim(model, airspeed=args.airspeed, rho=args.rho, gravity=args.gravity,
                      dt=args.dt, wake_panels=WAKE_PANELS)
        log.info("trimmed in %.1f s: alpha %.3f deg, elevator %.3f deg, thrust %.2f N",
                 time.perf_counter() - t0, tr.alpha_deg, tr.elevator_deg, tr.thrust)
        sim = Simulation(model, wind=wind, dt=args.dt, airspeed=args.airspeed, rho=args.rho,
                         gravity=args.gravity, position=(args.x, args.y, args.altitude),
                         wake_panels=WAKE_PANELS, trim_result=tr)
        rec = Recorder(aircraft=args.aircraft, wind=args.wind, case=args.case, seed=args.seed,
                       dt=args.dt, airspeed=args.airspeed, duration=args.duration)
        t0 = time.perf_counter()
        sim.run(args.duration, recorder=rec, progress=not args.quiet)
        wall = time.perf_counter() - t0
    a = rec.arrays()
    first = sim.step_walls[0]
    rest = wall - first
    rate = (f"then {(sim.t - sim.dt) / rest:.2f} simulated s per wall s"
            if len(sim.step_walls) > 1 and rest > 0 else "a single step")
    compiling = watch.seconds + (pre.wall_s - in_precompile if pre else 0.0)
    compiled = (f"; numba compiled kernels for {compiling:.0f} s in all, cached for later "
                f"runs" if watch.compilations or pre else "")
    print(f"flew {sim.t:.2f} s in {wall:.1f} s: first step {first:.1f} s, {rate}; "
          f"{np.mean(sim.fsi_history):.1f} FSI iterations per step{compiled}")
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


def _flight_condition(p) -> None:
    p.add_argument("--aircraft", type=choice(AIRCRAFT, "aircraft"), default="flexible",
                   help="HALE preset: flexible | stiff | sharpy")
    p.add_argument("--airspeed", type=positive("m/s"), default=10.0, help="trim airspeed [m/s]")
    p.add_argument("--rho", type=positive("kg/m^3"), default=1.225, help="air density [kg/m^3]")
    p.add_argument("--gravity", type=positive("m/s^2"), default=9.81,
                   help="gravitational acceleration [m/s^2]")


def add_trim_command(sub) -> None:
    """``gustenv trim``."""
    text = "trim the HALE for level flight and print the result"
    tr = sub.add_parser("trim", help=text, description=text[0].upper() + text[1:] + (
        ": angle of attack, elevator and thrust of the deformed free aircraft, its wing-tip "
        "rise and root loads."))
    _flight_condition(tr)
    tr.set_defaults(func=_trim)


def add_fly_command(sub) -> None:
    """``gustenv fly``."""
    text = "trim, then fly open loop through a wind field"
    fly = sub.add_parser("fly", help=text, description=text[0].upper() + text[1:] + (
        ": the HALE is trimmed for level flight in still air at --airspeed, then flies into "
        "the mean wind with the elevator fixed at trim, recording root loads and flight "
        "state; prints their statistics."))
    _flight_condition(fly)
    fly.add_argument("--wind", type=source_or_file(tuple(WIND_SOURCES), "wind source"),
                     default="vonkarman",
                     help=f"{' | '.join(WIND_SOURCES)} | path to a gustenv.wind file "
                          f"(none: still air)")
    fly.add_argument("--case", type=choice(CASES, "case"), default="regular",
                     help="turbulence case: mild | regular | severe (seed paper, table 1)")
    fly.add_argument("--seed", type=seed, default=None,
                     help="turbulence seed, an integer >= 0 (default: a fresh random one, "
                          "printed)")
    fly.add_argument("--duration", type=positive("s"), default=120.0,
                     help="flight time [s] (seed paper: 120)")
    fly.add_argument("--dt", type=positive("s"), default=0.025, help="time step [s]")
    fly.add_argument("--altitude", type=positive("m"), default=10.0,
                     help="initial height of the wing root above the ground [m]")
    fly.add_argument("--x", type=finite("m"), default=0.0, help="initial x in G [m]")
    fly.add_argument("--y", type=finite("m"), default=0.0,
                     help="initial lateral offset y in G [m]")
    fly.add_argument("-o", "--output", help="HDF5 file for the time histories")
    fly.add_argument("--plot", help="figure of the flight (PNG, PDF, SVG by extension)")
    fly.set_defaults(func=_fly, check=_check_fly)


# ---------------------------------------------------------------------------- the command
def build_parser() -> argparse.ArgumentParser:
    """The ``gustenv`` parser. A subcommand registers with ``add_<name>_command(sub)``,
    setting ``func`` (runs it, returns the exit code) and optionally ``check`` (validates the
    parsed arguments before any expensive work, raising :class:`~gustenv.cliargs.UsageError`).
    """
    from gustenv.diskcache import add_cache_command
    from gustenv.envs.rollout import add_rollout_command
    from gustenv.reproduce.command import add_reproduce_command

    doc = __doc__.split("\n", 1)
    parser = _Parser(prog="gustenv", description=doc[0], epilog=doc[1].strip())
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="only warnings and errors (no progress bar)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_fly_command(sub)
    add_trim_command(sub)
    add_wind_commands(sub)
    add_rollout_command(sub)
    add_cache_command(sub)
    add_reproduce_command(sub)
    from gustenv.benchmark.cli import add_benchmark_command

    add_benchmark_command(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO,
                        format="%(message)s", stream=sys.stderr)
    sub = args.command if not hasattr(args, "wind_command") else f"wind {args.wind_command}"
    try:
        if getattr(args, "check", None) is not None:
            args.check(args)
        return args.func(args)
    except UsageError as exc:
        print(f"gustenv {sub}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError, GustenvError) as exc:
        print(f"gustenv: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
