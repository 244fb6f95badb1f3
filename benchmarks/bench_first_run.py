"""The first five minutes: README command 1's flight, cold (no numba cache) and warm.

``python benchmarks/bench_first_run.py [--runs 3] [--duration 5] [--top 25]``

Each run starts a fresh interpreter on an empty numba cache folder (``NUMBA_CACHE_DIR``, so
nothing beside the sources is touched) and an empty gustenv cache (``GUSTENV_CACHE_DIR``) and
runs ``gustenv fly --aircraft flexible --wind vonkarman --case regular --seed 1 --duration 5
--plot <tmp>/flight.png`` twice: cold (every kernel compiled and written to the cache), then
warm (every kernel loaded from it). The child interpreter times every numba dispatcher's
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
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, table  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FLY = ["fly", "--aircraft", "flexible", "--wind", "vonkarman", "--case", "regular",
       "--seed", "1"]


def _child(out: str, argv: list[str]) -> None:
    """Run ``gustenv <argv>`` here with every dispatcher compile timed; write JSON to out."""
    t_start = time.perf_counter()
    from numba.core import dispatcher

    records: dict = {}
    stack: list = []
    original = dispatcher.Dispatcher.compile

    def timed(self, sig):
        name = f"{self.py_func.__module__}.{self.py_func.__qualname__}"
        hits = sum(self._cache_hits.values())
        stack.append(0.0)
        t0 = time.process_time()
        try:
            return original(self, sig)
        finally:
            total = time.process_time() - t0
            nested = stack.pop()
            if stack:
                stack[-1] += total
            rec = records.setdefault(name, {"seconds": 0.0, "signatures": 0, "loaded": 0,
                                            "types": []})
            rec["seconds"] += total - nested
            rec["signatures"] += 1
            if not name.startswith("numba."):
                rec["types"].append(str(sig))
            rec["loaded"] += sum(self._cache_hits.values()) - hits

    dispatcher.Dispatcher.compile = timed
    from gustenv.cli import main

    t_import = time.perf_counter() - t_start
    rc = main(argv)
    Path(out).write_text(json.dumps({"rc": rc, "import_s": t_import,
                                     "run_s": time.perf_counter() - t_start,
                                     "cpu_s": time.process_time(),
                                     "kernels": records}))


def _run(argv, env, tmp) -> dict:
    out = Path(tmp) / "child.json"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, __file__, "--child", str(out), "--", *argv], env=env,
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    res = json.loads(out.read_text())
    res["wall_s"] = time.perf_counter() - t0
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="cold + warm pairs")
    ap.add_argument("--duration", type=float, default=5.0, help="flight duration [s]")
    ap.add_argument("--top", type=int, default=25, help="kernels listed")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("argv", nargs="*", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child, args.argv)
        return
    cold, warm = [], []
    for _ in range(args.runs):
        with tempfile.TemporaryDirectory() as tmp:
            env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba"),
                       GUSTENV_CACHE_DIR=str(Path(tmp) / "gustenv"),
                       PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
            argv = ["-q", *FLY, "--duration", f"{args.duration:g}",
                    "--plot", str(Path(tmp) / "flight.png")]
            cold.append(_run(argv, env, tmp))
            warm.append(_run(argv, env, tmp))
    print(f"Machine: {machine()}; load average {os.getloadavg()[0]:.2f} at the end")
    print(f"README command 1 (`gustenv fly ... --duration {args.duration:g} --plot flight.png`),"
          f" {args.runs} cold + warm pairs, medians\n")

    def comp(r):
        return sum(k["seconds"] for k in r["kernels"].values())

    rows = []
    for label, runs in (("cold (empty numba cache)", cold), ("warm (numba cache filled)", warm)):
        rows.append([label, f"{statistics.median(r['wall_s'] for r in runs):.1f}",
                     f"{statistics.median(r['cpu_s'] for r in runs):.1f}",
                     f"{statistics.median(r['import_s'] for r in runs):.1f}",
                     f"{statistics.median(comp(r) for r in runs):.1f}",
                     f"{statistics.median(len(r['kernels']) for r in runs):.0f}"])
    print(table(rows, ["run", "wall [s]", "CPU [s]", "import [s]", "numba compile/load [CPU s]",
                       "dispatchers"]))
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
