"""Wind-layer speed: turbulence synthesis and field lookups (issue 2 targets).

Run: ``python benchmarks/bench_wind.py`` (about a minute). Prints a markdown table; one core.
Targets: Kaimal 32 x 32 x 3, 250 s at 0.25 s, coherence on u <= 0.5 s (TurbSim 8.5-10.7 CPU-s),
coherence on all three <= 1 s (TurbSim 32 s); >= 2 million trilinear lookups per second from
a 4D field (SHARPy's reader ~2,000).

``python benchmarks/bench_wind.py mann [8192x64x64 4096x32x32] [--repeat 3]`` (issue 18; about
10 CPU-minutes, Mann.rs' large box takes 2.5 min a run): Mann boxes 4096 x 32 x 32 <= 2 s and
8192 x 64 x 64 <= 30 s on one core within 4 GB, stencil included, >= 10x Mann.rs
single-threaded (``parallel=False``) on the same boxes (L = 5.6 m, Gamma = 3.9, 1 m spacing,
aperiodic y and z: Mann.rs' default). Medians of 3 runs each, ours and Mann.rs (stencil + one
box) alternating so both see the same load, each run printed as it ends; the process's peak
memory after our first run of a box (so a box run after a larger one reports the larger's).
On a loaded machine compare the CPU seconds. ``python benchmarks/bench_wind.py noise``: the
boxes' Box-Muller white noise against numpy's ``standard_normal`` (seconds).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, median_time, single_core, table  # noqa: E402

single_core()

import numpy as np  # noqa: E402

from gustenv.wind import GridField, kaimal, open_field, von_karman  # noqa: E402


def main():
    rows = []
    for coh in ("u", "uvw"):
        wall, cpu = median_time(lambda: kaimal("regular", coherence=coh, seed=1), repeat=5)
        rows.append([f"Kaimal 32x32x3, 250 s @ 0.25 s, coherence {coh}", f"{wall:.3f} s",
                     f"{cpu:.3f} CPU-s"])
    wall, cpu = median_time(lambda: von_karman("regular", seed=1), repeat=5)
    rows.append(["von Karman 3 comp., 250 s @ 0.05 s", f"{wall * 1e3:.2f} ms",
                 f"{cpu * 1e3:.2f} CPU-ms"])

    rng = np.random.default_rng(0)
    nt, nz, ny, nx = 4, 64, 64, 128
    data = [rng.standard_normal((nt, nz, ny, nx)).astype(np.float32) for _ in range(3)]
    x, y, z = np.arange(nx) * 2.0, np.arange(ny) * 2.0, 1.0 + np.arange(nz) * 2.0
    t = np.arange(nt) * 1.0
    with tempfile.TemporaryDirectory() as tmp:
        path = GridField(x, y, z, t, *data, periodic=(True, True, False)).save(Path(tmp) / "f.h5")
        for mode in ("memmap", "ram"):
            fld = open_field(path, mode=mode)
            for n in (1_344, 100_000):
                pts = rng.uniform([0, 0, 1], [x[-1], y[-1], z[-1]], (n, 3))
                reps = max(1, 2_000_000 // n)

                def run():
                    for k in range(reps):
                        fld.velocity(pts, 1.3 + 1e-3 * k)

                wall, _ = median_time(run, repeat=5)
                rate = reps * n / wall
                rows.append([f"4D field lookup ({mode}), batches of {n} points, trilinear in "
                             f"space + linear in time", f"{rate / 1e6:.1f} M points/s",
                             f"{wall / reps * 1e6:.0f} us/batch"])
    print(f"Machine: {machine()} (one thread)\n")
    print(table(rows, ["case", "median", "other"]))


MANN_BOXES = ((4096, 32, 32), (8192, 64, 64))


def _mann_box(shape, seed=1):
    """The public call: a GridField with the mean wind, sigma_u scaled to the case."""
    from gustenv.wind import mann

    return mann("regular", L=5.6, gamma=3.9, shape=shape, spacing=(1.0, 1.0, 1.0), seed=seed)


def _mannrs_box(shape):
    """Mann.rs single-threaded, stencil + one box: ``(wall, cpu)``, ``(stencil wall, cpu)``."""
    import mannrs

    nx, ny, nz = shape
    t0, c0 = time.perf_counter(), time.process_time()
    st = mannrs.Stencil(L=5.6, gamma=3.9, Lx=float(nx), Ly=float(ny), Lz=float(nz), Nx=nx, Ny=ny,
                        Nz=nz).build(parallel=False)
    t1, c1 = time.perf_counter(), time.process_time()
    st.turbulence(1.0, 1, parallel=False)
    t2, c2 = time.perf_counter(), time.process_time()
    return (t2 - t0, c2 - c0), (t1 - t0, c1 - c0)


def _timed(fn):
    w0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w0, time.process_time() - c0


def main_mann(repeat: int = 3, boxes=MANN_BOXES):
    """Ours and Mann.rs alternately, ``repeat`` runs each per box, so both see the same load;
    each run is printed as it ends."""
    import os
    import resource
    import statistics

    try:
        import mannrs  # noqa: F401
    except ImportError:
        mannrs = None
    rows = []
    _mann_box((512, 16, 16))                    # numba compile / cache load
    for shape in boxes:
        label = " x ".join(map(str, shape))
        _mann_box(shape)                        # warm-up (first touch of the allocator)
        ours, theirs, stencil, loads = [], [], [], [os.getloadavg()[0]]
        for i in range(repeat):
            ours.append(_timed(lambda: _mann_box(shape)))
            if i == 0:      # process peak before Mann.rs runs this box: ours (and smaller boxes)
                mem = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
            if mannrs is not None:
                total, st = _mannrs_box(shape)
                theirs.append(total)
                stencil.append(st[1])
            loads.append(os.getloadavg()[0])
            print(f"{label}: ours {ours[-1][1]:.2f} CPU-s"
                  + (f", Mann.rs {theirs[-1][1]:.1f} CPU-s" if theirs else "")
                  + f", load {loads[-1]:.1f}", flush=True)
        w, c = (statistics.median(v) for v in zip(*ours))
        load = f"load {min(loads):.1f}-{max(loads):.1f}"
        rows.append([f"Mann {label}, gustenv (stencil + box)", f"{w:.2f} s",
                     f"{c:.2f} CPU-s, process peak {mem:.2f} GB; {load}"])
        if not theirs:
            rows.append([f"Mann {label}, Mann.rs parallel=False", "not installed", ""])
            continue
        tw, tc = (statistics.median(v) for v in zip(*theirs))
        rows.append([f"Mann {label}, Mann.rs parallel=False (stencil + box)", f"{tw:.1f} s",
                     f"{tc:.1f} CPU-s (stencil {statistics.median(stencil):.1f}); "
                     f"{tc / c:.1f}x our CPU time"])
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    print(f"Machine: {machine()} (one thread); medians of {repeat} alternating runs; load "
          f"average at the end {load}\n")
    print(table(rows, ["case", "median wall", "other"]))


def main_noise(repeat: int = 6):
    """ns per float32 standard normal: the Mann boxes' Box-Muller noise against
    ``Generator.standard_normal``, one box block (2^20 cells x 3 complex numbers), alternating."""
    import statistics

    from gustenv.wind.mann import _BLOCK_CELLS, _complex_white_noise

    rng = np.random.default_rng(1)
    out = np.empty((2, 3 * _BLOCK_CELLS), dtype=np.float32)
    work = np.empty_like(out)
    ways = {"Box-Muller (gustenv.wind.mann)": lambda: _complex_white_noise(rng, out, work),
            "Generator.standard_normal(dtype=float32, out=)":
                lambda: rng.standard_normal(dtype=np.float32, out=out)}
    times = {k: [] for k in ways}
    for _ in range(repeat):
        for k, fn in ways.items():
            times[k].append(_timed(fn)[1] / out.size * 1e9)
    load = ", ".join(f"{v:.1f}" for v in __import__("os").getloadavg())
    print(f"Machine: {machine()} (one thread); medians of {repeat} alternating runs; load "
          f"average at the end {load}\n")
    print(table([[k, f"{statistics.median(v):.2f} CPU-ns per number"] for k, v in times.items()],
                ["standard normal float32", "median"]))


def _parse_mann_args(argv):
    import argparse

    ap = argparse.ArgumentParser(prog="bench_wind.py mann")
    ap.add_argument("boxes", nargs="*", default=["x".join(map(str, b)) for b in MANN_BOXES],
                    help="boxes NXxNYxNZ, in the order to run (default: both)")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each, alternating")
    args = ap.parse_args(argv)
    boxes = tuple(tuple(int(v) for v in b.split("x")) for b in args.boxes)
    return boxes, args.repeat


if __name__ == "__main__":
    if sys.argv[1:] == ["noise"]:
        main_noise()
    elif sys.argv[1:2] == ["mann"]:
        boxes, repeat = _parse_mann_args(sys.argv[2:])
        main_mann(repeat, boxes)
    else:
        main()
