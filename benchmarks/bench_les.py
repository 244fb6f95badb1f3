"""Speed of the LES: microseconds per grid point per RK3 step (serial), and MPI scaling.

Usage::

    python benchmarks/bench_les.py                # 64³ (and 128³ with --large)
    python benchmarks/bench_les.py --sizes 64 96 --repeats 5
    python benchmarks/bench_les.py --grids 32x16x17 64x32x33 128x64x65   # the staged plan
    mpiexec -n 2 python benchmarks/bench_les.py --sizes 64   # strong scaling, 2 ranks

Each size runs a few warm-up steps on a spun-up-like state (log profile plus noise, all
physics on: SGS, wall model, filter, projection), then times ``repeats`` blocks of ``steps``
steps and prints the median wall time and the median CPU time of the process (rank 0; on a
shared machine the CPU time is the figure to compare). Prints a table; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np


def _comm():
    if any(k in os.environ for k in ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK")):
        from mpi4py import MPI
        return MPI.COMM_WORLD if MPI.COMM_WORLD.Get_size() > 1 else None
    return None


def cpu_name() -> str:
    """CPU model from /proc/cpuinfo (Linux), else the platform string."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def bench(shape, steps: int, repeats: int, comm=None) -> tuple[float, float]:
    """(wall, CPU) µs per point per step of an (nx, ny, nz) grid, 1000 × 1000·ny/nx × 500 m."""
    from les.grid import Grid
    from les.solver import LES
    nx, ny, nz = shape
    g = Grid(1000.0, 1000.0 * ny / nx, 500.0, nx, ny, nz)
    m = LES(g, u_star=0.235, z0=1e-3, comm=comm)
    m.initialize(1)
    dt = m.cfl_dt(0.4)
    for _ in range(2):
        m.step(dt)
    times, cpu = [], []
    for _ in range(repeats):
        if comm is not None:
            comm.Barrier()
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(steps):
            m.step(dt)
        if comm is not None:
            comm.Barrier()
        times.append((time.perf_counter() - t0) / steps)
        cpu.append((time.process_time() - c0) / steps)
    return (statistics.median(times) / g.npoints * 1e6,
            statistics.median(cpu) / g.npoints * 1e6)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=None,
                   help="cubic-ish grids n x n x (n+1) (default 64 unless --grids is given)")
    p.add_argument("--large", action="store_true", help="also 128³")
    p.add_argument("--grids", nargs="+", default=[], help="grids NXxNYxNZ, e.g. 128x64x65")
    p.add_argument("--steps", type=int, default=3)
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    comm = _comm()
    ranks = 1 if comm is None else comm.Get_size()
    sizes = list(a.sizes) if a.sizes else ([] if a.grids else [64])
    sizes += [128] if a.large and 128 not in sizes else []
    shapes = [(n, n, n + 1) for n in sizes]
    shapes += [tuple(int(v) for v in gtext.lower().split("x")) for gtext in a.grids]
    rows = [(sh, *bench(sh, a.steps, a.repeats, comm)) for sh in shapes]
    if comm is None or comm.Get_rank() == 0:
        import numba
        import scipy
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        print(f"machine: {cpu_name()}, {os.cpu_count()} cores visible (load {load:.1f}), Python {platform.python_version()}, numpy {np.__version__}, "
              f"scipy {scipy.__version__}, numba {numba.__version__}; ranks: {ranks}")
        print(f"{'grid':>14} {'points':>10} {'µs/point/step':>14} {'core-µs/point/step':>19} "
              f"{'CPU µs/point/step (rank 0)':>27} {'CPU ms/step':>12}")
        for (nx, ny, nz), us, cus in rows:
            npt = nx * ny * nz
            print(f"{f'{nx}x{ny}x{nz}':>14} {npt:>10,} {us:>14.2f} {us * ranks:>19.2f} "
                  f"{cus:>27.2f} {cus * npt * 1e-3:>12.1f}")


if __name__ == "__main__":
    main()
