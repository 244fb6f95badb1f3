"""The first five minutes: README command 1's flight, cold (no numba cache) and warm.

``python benchmarks/bench_first_run.py [--runs 3] [--duration 5] [--top 25]
[--modes serial,parallel]``

Each run starts a fresh interpreter on an empty numba cache folder (``NUMBA_CACHE_DIR``, so
nothing beside the sources is touched) and an empty gustenv cache (``GUSTENV_CACHE_DIR``) and
runs ``gustenv fly --aircraft flexible --wind vonkarman --case regular --seed 1 --duration 5
--plot <tmp>/flight.png``: cold with the kernels compiled in the command's process
(``GUSTENV_PRECOMPILE=0``, "serial"), cold as a user runs it (the first-run kernels compiled
by one worker process per core, "parallel"), then warm (every kernel loaded from the cache).
CPU time is given for all processes (the child and its workers, ``RUSAGE_CHILDREN``) and
for the main process alone. The child interpreter times every numba dispatcher's
``compile`` (compiling or loading from the cache, nested compiles subtracted) in CPU seconds
(the machine is shared: CPU time does not depend on the load, wall time does) and the parent
prints the median wall and CPU times and, for the first cold run, the kernels by compile time
with their distinct signatures (more than one: the callers pass different array types).
Use ``--child OUT.json`` only internally.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, table  # noqa: E402

from gustenv.compilation import cpu_count  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FLY = ["fly", "--aircraft", "flexible", "--wind", "vonkarman", "--case", "regular",
       "--seed", "1"]


def _child(out: str, argv: list[str]) -> None:
    """Run ``gustenv <argv>`` here with every dispatcher compile timed; write JSON to out."""
    t_start = time.perf_counter()
    from gustenv.compilation import KernelTimer

    with KernelTimer() as timer:
        from gustenv.cli import main

        t_import = time.perf_counter() - t_start
        rc = main(argv)
    Path(out).write_text(json.dumps({"rc": rc, "import_s": t_import,
                                     "run_s": time.perf_counter() - t_start,
                                     "cpu_s": time.process_time(),
                                     "kernels": timer.kernels}))


def _run(argv, env, tmp) -> dict:
    out = Path(tmp) / "child.json"
    t0 = time.perf_counter()
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, __file__, "--child", str(out), "--", *argv], env=env,
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = json.loads(out.read_text())
    res["wall_s"] = time.perf_counter() - t0
    # the child and its precompile workers together
    res["all_cpu_s"] = c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="cold + warm pairs")
    ap.add_argument("--duration", type=float, default=5.0, help="flight duration [s]")
    ap.add_argument("--top", type=int, default=25, help="kernels listed")
    ap.add_argument("--modes", default="serial,parallel",
                    help="cold runs: serial (GUSTENV_PRECOMPILE=0), parallel (the default "
                         "command), or both; the warm run follows the last")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("argv", nargs="*", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child, args.argv)
        return
    modes = {"serial": "0", "parallel": "1"}
    runs: dict[str, list] = {"cold, serial": [], "cold, parallel": [], "warm": []}
    for _ in range(args.runs):
        for mode in args.modes.split(","):
            with tempfile.TemporaryDirectory() as tmp:
                env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba"),
                           GUSTENV_CACHE_DIR=str(Path(tmp) / "gustenv"),
                           GUSTENV_PRECOMPILE=modes[mode],
                           PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
                argv = ["-q", *FLY, "--duration", f"{args.duration:g}",
                        "--plot", str(Path(tmp) / "flight.png")]
                runs[f"cold, {mode}"].append(_run(argv, env, tmp))
                if mode == args.modes.split(",")[-1]:
                    runs["warm"].append(_run(argv, env, tmp))
    print(f"Machine: {machine()}; {cpu_count()} cores for the workers; load average "
          f"{os.getloadavg()[0]:.2f} at the end")
    print(f"README command 1 (`gustenv fly ... --duration {args.duration:g} --plot flight.png`),"
          f" {args.runs} run(s) of each, medians\n")

    def comp(r):
        return sum(k["seconds"] for k in r["kernels"].values())

    def med(rs, f):
        return statistics.median(f(r) for r in rs)

    rows = [[label, f"{med(rs, lambda r: r['wall_s']):.1f}",
             f"{med(rs, lambda r: r['all_cpu_s']):.1f}", f"{med(rs, lambda r: r['cpu_s']):.1f}",
             f"{med(rs, lambda r: r['import_s']):.1f}", f"{med(rs, comp):.1f}",
             f"{med(rs, lambda r: len(r['kernels'])):.0f}"]
            for label, rs in runs.items() if rs]
    print(table(rows, ["run", "wall [s]", "CPU, all processes [s]", "CPU, main process [s]",
                       "import [s]", "numba compile/load in the main process [CPU s]",
                       "dispatchers"]))
    cold = runs["cold, serial"] or runs["cold, parallel"]
    share: dict[str, float] = {}
    for name, k in cold[0]["kernels"].items():
        module = name.split(":")[0]
        part = ".".join(module.split(".")[:2]) if module.startswith("gustenv.") else "numba"
        share[part] = share.get(part, 0.0) + k["seconds"]
    print(f"\nFirst cold run ({'serial' if runs['cold, serial'] else 'parallel'}), own compile "
          f"time by package [CPU s]:\n")
    print(table([[p, f"{t:.1f}"] for p, t in sorted(share.items(), key=lambda kv: -kv[1])],
                ["package", "compile [CPU s]"]))
    kernels = sorted(cold[0]["kernels"].items(), key=lambda kv: -kv[1]["seconds"])
    print(f"\nFirst cold run, {len(kernels)} dispatchers, by own compile time "
          f"(nested compiles subtracted):\n")

    def distinct(k):
        return len(set(k["types"])) if k["types"] else "-"

    rows = [[name.replace("gustenv.", ""), f"{k['seconds']:.2f}", distinct(k)]
            for name, k in kernels[:args.top]]
    rest = kernels[args.top:]
    if rest:
        rows.append([f"({len(rest)} others)", f"{sum(k['seconds'] for _, k in rest):.2f}", ""])
    print(table(rows, ["kernel", "compile [CPU s]", "signatures"]))
    dup = [(n, distinct(k)) for n, k in kernels if k["types"] and distinct(k) > 1]
    print(f"\ngustenv kernels compiled for more than one signature: "
          f"{', '.join(f'{n} ({c})' for n, c in dup) or 'none'}")


if __name__ == "__main__":
    main()
