"""numba's first-run compilation: noticing it, timing it, and spreading it over the cores.

The kernels are ``@njit(cache=True)``: the first run on a machine compiles them (about two
CPU minutes for README command 1, see ``benchmarks/bench_first_run.py``) and writes them
beside the sources (``__pycache__``, or ``$NUMBA_CACHE_DIR``); later runs load them in a few
seconds.

* :class:`CompileWatch` listens to numba's ``numba:compile`` event, which fires only for a
  real compilation (not for a cache load), so a command can say what is happening the moment
  compiling starts and report its total afterwards.
* :class:`KernelTimer` times every dispatcher's ``compile`` (a compilation or a cache load)
  in CPU seconds, nested compiles subtracted, and keeps the signatures called from Python.
* :func:`precompile` fills numba's on-disk cache in parallel worker processes: the kernels
  and signatures README command 1 calls from Python are listed in ``first_run_kernels.json``
  (written by ``python -m gustenv.compilation record``, with each kernel's compile time),
  split into one share of about equal compile time per core: the command's process compiles
  one share, worker processes the others into the cache, from which the command then
  loads them. A kernel the list does not name (another aircraft, another path), or one whose
  worker failed, compiles in the command's process when it is called, as without the list.
"""

from __future__ import annotations

import importlib
import json
import logging
import os
import time
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from numba.core import event

__all__ = ["CompileWatch", "KernelTimer", "Precompiled", "FIRST_RUN_KERNELS", "PRECOMPILE_ENV",
           "precompile",
           "first_run_kernels", "first_run_cpu_s", "cpu_count"]

log = logging.getLogger(__name__)

#: The kernels README command 1 calls from Python: a JSON list of
#: ``{"kernel": "module:function", "signatures": [...], "cpu_s": ...}`` (numba type reprs;
#: ``cpu_s``: compile time with its nested kernels, on the machine that recorded it).
FIRST_RUN_KERNELS = Path(__file__).with_name("first_run_kernels.json")

#: Environment variable: ``0`` turns :func:`precompile` off.
PRECOMPILE_ENV = "GUSTENV_PRECOMPILE"


class CompileWatch(event.Listener):
    """Context manager: calls ``on_first()`` when numba starts its first compilation inside
    the ``with`` block and accumulates the wall time spent compiling (:attr:`seconds`;
    nested compilations counted once)."""

    def __init__(self, on_first: Callable[[], None] | None = None):
        self.on_first = on_first
        self.seconds = 0.0
        self.compilations = 0
        self._depth = 0
        self._t0 = 0.0

    def on_start(self, ev) -> None:
        if self._depth == 0:
            if self.compilations == 0 and self.on_first is not None:
                self.on_first()
            self._t0 = time.perf_counter()
        self._depth += 1
        self.compilations += 1

    def on_end(self, ev) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._t0

    def __enter__(self) -> "CompileWatch":
        event.register("numba:compile", self)
        return self

    def __exit__(self, *exc) -> bool:
        event.unregister("numba:compile", self)
        return False


def _kernel_name(dispatcher) -> str:
    return f"{dispatcher.py_func.__module__}:{dispatcher.py_func.__qualname__}"


class KernelTimer:
    """Context manager timing every numba dispatcher ``compile`` inside it (a compilation
    or a load from the on-disk cache), in CPU seconds of this process.

    :attr:`kernels` maps ``"module:qualname"`` to a dict: ``seconds`` (own time, nested
    compiles subtracted), ``total_s`` (with nested compiles, top-level calls only),
    ``signatures`` (number of compiles), ``loaded`` (of them from the cache), ``types``
    (``str`` of each signature) and ``top`` (``repr`` of the signatures called from Python,
    not from another kernel).
    """

    def __init__(self):
        self.kernels: dict[str, dict] = {}
        self._stack: list[float] = []
        self._original = None

    def __enter__(self) -> "KernelTimer":
        from numba.core import dispatcher

        self._original = original = dispatcher.Dispatcher.compile
        stack, kernels = self._stack, self.kernels

        def timed(disp, sig):
            name = _kernel_name(disp)
            hits = sum(disp._cache_hits.values())
            top = not stack
            stack.append(0.0)
            t0 = time.process_time()
            try:
                return original(disp, sig)
            finally:
                total = time.process_time() - t0
                nested = stack.pop()
                if stack:
                    stack[-1] += total
                rec = kernels.setdefault(name, {"seconds": 0.0, "total_s": 0.0, "signatures": 0,
                                                "loaded": 0, "types": [], "top": []})
                rec["seconds"] += total - nested
                rec["signatures"] += 1
                rec["loaded"] += sum(disp._cache_hits.values()) - hits
                if not name.startswith("numba."):
                    rec["types"].append(str(sig))
                if top:
                    rec["total_s"] += total
                    if repr(sig) not in rec["top"]:
                        rec["top"].append(repr(sig))

        dispatcher.Dispatcher.compile = timed
        return self

    def __exit__(self, *exc) -> bool:
        from numba.core import dispatcher

        dispatcher.Dispatcher.compile = self._original
        return False

    def first_run_kernels(self, package: str = "gustenv") -> list[dict]:
        """The manifest entries of the module-level ``package`` kernels called from Python
        (those whose signatures parse back to themselves), longest compile first."""
        from numba.core import sigutils

        out = []
        for name, rec in self.kernels.items():
            module, func = name.split(":")
            if not rec["top"] or not module.startswith(package) or "." in func:
                continue
            sigs = [s for s in rec["top"]
                    if repr(sigutils.normalize_signature(s)[0]) == s]
            if sigs:
                out.append({"kernel": name, "signatures": sigs,
                            "cpu_s": round(rec["total_s"], 2)})
        return sorted(out, key=lambda e: -e["cpu_s"])


def first_run_kernels(path: Path = FIRST_RUN_KERNELS) -> list[dict]:
    """The entries of the first-run kernel list (see :data:`FIRST_RUN_KERNELS`)."""
    return json.loads(Path(path).read_text())


def first_run_cpu_s(entries: list[dict] | None = None) -> float:
    """Recorded compile time of the listed kernels [CPU s] (nested kernels shared by several
    entries counted in each)."""
    return sum(e["cpu_s"] for e in (first_run_kernels() if entries is None else entries))


def cpu_count() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:               # not on Linux
        return os.cpu_count() or 1


def _dispatcher(kernel: str):
    module, func = kernel.split(":")
    return getattr(importlib.import_module(module), func)


def _cached(disp, sig: str) -> bool:
    """Whether numba's on-disk cache of ``disp`` holds a fresh entry for ``sig``."""
    from numba.core import sigutils

    cache = getattr(disp, "_cache", None)
    try:
        key = cache._index_key(sigutils.normalize_signature(sig)[0], disp.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except AttributeError:               # caching off, or another numba's internals
        return True


def _compile(share: list[tuple[str, list[str]]]) -> list[tuple[str, float, str]]:
    """Compile each ``(kernel, signatures)`` of ``share`` into numba's on-disk cache (and this
    process); per kernel: its name, the CPU seconds taken, an error text ("" when it worked).
    """
    from numba.core import sigutils

    done = []
    for kernel, signatures in share:
        t0 = time.process_time()
        try:
            disp = _dispatcher(kernel)
            for sig in signatures:               # the cache is keyed by the types, not text
                disp.compile(sigutils.normalize_signature(sig)[0])
            done.append((kernel, time.process_time() - t0, ""))
        except Exception as exc:         # reported by the caller; the command compiles it
            done.append((kernel, time.process_time() - t0, f"{type(exc).__name__}: {exc}"))
    return done


def _package(entry: dict) -> str:
    return ".".join(entry["kernel"].split(":")[0].split(".")[:2])


def _shares(entries: list[dict], n: int) -> tuple[list[list[dict]], list[float]]:
    """Split ``entries`` into ``n`` shares of about equal recorded CPU time, keeping a
    subpackage's kernels together where that costs no balance (they share nested kernels,
    which a process compiles once): a subpackage is split into its kernels while there are
    fewer units than shares or it is over 10 % larger than an even share; then longest first
    onto the least loaded share. Returns the shares and their times."""
    units: dict[str, list[dict]] = {}
    for e in entries:
        units.setdefault(_package(e), []).append(e)
    groups = list(units.values())

    def cost(group):
        return sum(e["cpu_s"] for e in group)

    even = cost(entries) / n
    while True:
        big = max(groups, key=cost)
        if len(big) == 1 or (len(groups) >= n and cost(big) <= 1.1 * even):
            break
        groups.remove(big)
        groups += [[e] for e in big]
    shares: list[list[dict]] = [[] for _ in range(n)]
    loads = [0.0] * n
    for group in sorted(groups, key=lambda g: -cost(g)):
        i = loads.index(min(loads))
        shares[i] += group
        loads[i] += cost(group)
    return shares, loads


@dataclass(frozen=True)
class Precompiled:
    """What :func:`precompile` did: ``kernels`` compiled by ``workers`` processes (this one
    included) in ``wall_s`` seconds; ``failed`` the kernels left to compile when called;
    ``cpu_s`` the CPU seconds of each process (this one's share first, then each worker's
    whole process, its imports included)."""

    kernels: int
    workers: int
    wall_s: float
    failed: tuple[str, ...] = ()
    cpu_s: tuple[float, ...] = ()


def precompile(workers: int | None = None, on_start: Callable[[int, float], None] | None = None,
               path: Path = FIRST_RUN_KERNELS) -> Precompiled | None:
    """Compile the listed first-run kernels missing from numba's on-disk cache on ``workers``
    cores (default: all this process may use): the list is split into ``workers`` shares of
    about equal recorded compile time; this process compiles one, ``workers - 1`` worker
    processes (``python -m gustenv.compilation worker``) the others into the cache, and the
    call returns when all are done.

    ``on_start(workers, estimate_s)`` is called first, with the largest share's recorded
    compile time [CPU s]. Returns ``None`` when there is nothing to do (every listed kernel
    cached, a single core, or ``$GUSTENV_PRECOMPILE`` set to ``0``: the command then compiles
    as it goes).
    """
    workers = cpu_count() if workers is None else workers
    if workers < 1:
        raise ValueError(f"workers = {workers}: need at least 1")
    if os.environ.get(PRECOMPILE_ENV, "1") == "0":
        return None
    missing = []
    for e in first_run_kernels(path):
        try:
            disp = _dispatcher(e["kernel"])
        except (ImportError, AttributeError):
            log.warning("first-run kernel %s no longer exists; rerun python -m "
                        "gustenv.compilation record", e["kernel"])
            continue
        if not all(_cached(disp, s) for s in e["signatures"]):
            missing.append(e)
    workers = min(workers, len(missing))
    if workers < 2:
        return None
    shares, loads = _shares(missing, workers)
    if on_start is not None:
        on_start(workers, max(loads))
    t0 = time.perf_counter()
    jobs = [[(e["kernel"], e["signatures"]) for e in share] for share in shares]
    with tempfile.TemporaryFile() as errors:
        procs = [(subprocess.Popen([sys.executable, "-m", "gustenv.compilation", "worker",
                                    json.dumps(job)], stdout=subprocess.PIPE, stderr=errors,
                                   text=True), job) for job in jobs[1:]]
        c0 = time.process_time()
        done = _compile(jobs[0])
        proc_cpu = [time.process_time() - c0]
        for proc, job in procs:
            out = proc.communicate()[0]
            if proc.returncode == 0:
                res = json.loads(out)
                done += [tuple(d) for d in res["done"]]
                proc_cpu.append(res["cpu_s"])
            else:                        # the worker died (memory?): compile when called
                done += [(kernel, 0.0, f"worker exit code {proc.returncode}")
                         for kernel, _ in job]
    failed = []
    for kernel, cpu, error in done:
        log.debug("precompiled %s in %.1f CPU s", kernel, cpu)
        if error:
            log.warning("precompiling %s failed (%s); it compiles when called", kernel, error)
            failed.append(kernel)
    wall = time.perf_counter() - t0
    log.info("compiled %d first-run kernels on %d cores in %.0f s; CPU s per process: %s",
             len(missing), workers, wall, ", ".join(f"{c:.1f}" for c in proc_cpu))
    return Precompiled(len(missing), workers, wall, tuple(failed), tuple(proc_cpu))


#: README command 1 (``--plot`` added by the caller).
README_COMMAND_1 = ["fly", "--aircraft", "flexible", "--wind", "vonkarman", "--case",
                    "regular", "--seed", "1", "--duration", "5"]


def _record(out: Path, timings: Path | None = None) -> None:
    """Run README command 1 in this process on whatever caches are set and write the kernels
    it calls from Python to ``out`` (and every dispatcher's :class:`KernelTimer` record to
    ``timings``, if given)."""
    import tempfile

    from gustenv.cli import main

    with KernelTimer() as timer, tempfile.TemporaryDirectory() as tmp:
        if main(["-q", *README_COMMAND_1, "--plot", str(Path(tmp) / "flight.png")]) != 0:
            raise RuntimeError("README command 1 failed")
    entries = timer.first_run_kernels()
    out.write_text(json.dumps(entries, indent=1) + "\n")
    if timings is not None:
        timings.write_text(json.dumps(timer.kernels, indent=1) + "\n")
    print(f"{out}: {len(entries)} kernels, {first_run_cpu_s(entries):.0f} CPU s of compiling")


def main(argv=None) -> None:
    """``python -m gustenv.compilation record``: rewrite :data:`FIRST_RUN_KERNELS` from a
    cold run of README command 1 (empty numba and gustenv caches in a temporary folder)."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m gustenv.compilation",
                                 description=main.__doc__.split(":", 1)[1].strip())
    ap.add_argument("action", choices=["record", "worker"],
                    help="record: rewrite the list; worker: compile SHARE (used by precompile)")
    ap.add_argument("share", nargs="?", help=argparse.SUPPRESS)
    ap.add_argument("-o", "--output", type=Path, default=FIRST_RUN_KERNELS)
    ap.add_argument("--here", action="store_true", help="record in this process, on the "
                    "current caches (used by the cold run)")
    ap.add_argument("--timings", type=Path, help="also write the compile time [CPU s] of "
                    "every dispatcher of the cold run to this JSON file")
    args = ap.parse_args(argv)
    if args.action == "worker":
        done = _compile(json.loads(args.share))
        print(json.dumps({"done": done, "cpu_s": time.process_time()}))
        return
    if args.here:
        _record(args.output, args.timings)
        return
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba"),
                   GUSTENV_CACHE_DIR=str(Path(tmp) / "gustenv"), GUSTENV_PRECOMPILE="0")
        extra = ["--timings", str(args.timings.resolve())] if args.timings else []
        subprocess.run([sys.executable, "-m", "gustenv.compilation", "record", "--here",
                        "-o", str(args.output.resolve()), *extra], env=env, check=True)


if __name__ == "__main__":
    main()
