"""Cold numba compile of the UVLM: CPU seconds per ``gustenv.aero`` dispatcher.

``python benchmarks/bench_aero_compile.py [--runs 1] [--source DIR]``

A fresh interpreter on an empty numba cache folder (``NUMBA_CACHE_DIR``) runs the aerodynamic
work of the first flight on the HALE-sized lattice of ``bench_aero.py``: three control
deflections, a steady solve (the trim's), a steady start and three time steps of two bent
lattices each with ``UVLMNumerics.coupled()`` (the coupled simulation's numerics), and the
station loads. :class:`gustenv.compilation.KernelTimer` times every dispatcher's compile in
CPU seconds, nested compiles subtracted; numba's own library functions (``np.unique``, sorts,
linear algebra) compiled on the way are listed by their numba names. Prints the table (median over
``--runs`` fresh interpreters) and the total. ``--source`` imports gustenv from another
checkout (e.g. ``git archive REV | tar -x -C DIR``) for a before/after comparison.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, single_core, table  # noqa: E402


def _workload() -> None:
    """The first flight's aerodynamic calls (module docstring)."""
    import numpy as np

    from bench_aero import _bent, _wind, hale_lattice
    from gustenv.aero import UVLM, FlapStrip, Lattice, SurfaceGrid, UVLMNumerics
    from gustenv.aero.control import deflect_grids

    lat = hale_lattice()
    controls = [FlapStrip("ail_r", "wing_right", 2, (12, 16)),
                FlapStrip("ail_l", "wing_left", 2, (12, 16)),
                FlapStrip("elev", "tail_right", 2)]
    grids = {s.name: (s.vertices.copy(), s.velocities.copy()) for s in lat.surfaces}
    deflect_grids(grids, controls, {"ail_r": (0.05, 0.1), "ail_l": (-0.05, -0.1),
                                    "elev": (0.02, 0.0)})
    lat = Lattice([SurfaceGrid(n, p, v) for n, (p, v) in grids.items()])
    UVLM(lat, dt=0.025, background=_wind, wake_rows=20).steady()
    solver = UVLM(lat, dt=0.025, background=_wind, wake_rows=20,
                  numerics=UVLMNumerics.coupled())
    solver.initialise(mode="steady")
    for k in range(3):
        solver.advance()
        for amount in (1e-3, 1.1e-3):
            res = solver.solve(_bent(lat, amount * (1 + 0.1 * k)))
    for s in lat.surfaces:
        res.station_loads(s.name)
    assert np.isfinite(res.gamma).all()


def _child(out: str) -> None:
    from gustenv.compilation import KernelTimer

    with KernelTimer() as timer:
        _workload()
    Path(out).write_text(json.dumps(timer.kernels))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1, help="fresh interpreters on empty caches")
    ap.add_argument("--source", help="checkout to import gustenv from (default: this one)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child)
        return
    single_core()
    root = Path(args.source or Path(__file__).resolve().parent.parent).resolve()
    runs = []
    for _ in range(args.runs):
        with tempfile.TemporaryDirectory() as tmp:
            env = dict(os.environ, NUMBA_CACHE_DIR=tmp,
                       PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
            out = str(Path(tmp) / "kernels.json")
            subprocess.run([sys.executable, __file__, "--child", out], env=env, check=True)
            runs.append(json.loads(Path(out).read_text()))
    own: dict[str, list[float]] = {}
    for kernels in runs:
        shares: dict[str, float] = {}
        for name, k in kernels.items():
            key = name.replace("gustenv.", "")
            if name.startswith("gustenv.") and not name.startswith("gustenv.aero"):
                key = "other gustenv"
            shares[key] = shares.get(key, 0.0) + k["seconds"]
            if key.startswith("aero"):
                shares[key + " #sig"] = len(set(k["types"]))
        for key, v in shares.items():
            own.setdefault(key, []).append(v)
    rows = sorted(((k, statistics.median(v)) for k, v in own.items() if not k.endswith("#sig")),
                  key=lambda kv: -kv[1])
    print(f"Machine: {machine()}; load average {os.getloadavg()[0]:.2f} at the end; "
          f"{args.runs} cold run(s), median; gustenv from {root}\n")
    print(table([[k, f"{v:.2f}", int(statistics.median(own.get(k + ' #sig', [0]))) or ""]
                 for k, v in rows], ["dispatcher", "own compile [CPU s]", "signatures"]))
    print(f"\ntotal {sum(v for _, v in rows):.1f} CPU s "
          f"(gustenv.aero {sum(v for k, v in rows if k.startswith('aero')):.1f}, numba's "
          f"library {sum(v for k, v in rows if k.startswith('numba')):.1f})")


if __name__ == "__main__":
    main()
