"""Far-wake kernel (:mod:`gustenv.aero.farfield`) on a HALE state: median wall time of the
far-wake and bound-lattice (bound rings alone) calls at θ = 0.25 (single, double) and θ = 0
(double), one thread. Prints a markdown table.

    python benchmarks/bench_farfield.py [--steps 40] [--save REF.npz | --check REF.npz]

The state is the flexible HALE's after ``--steps`` coupled steps through regular von Kármán
turbulence (692 targets, 5 wakes of 20 rows); ``--save``/``--check`` keep and compare the
outputs (largest deviation relative to the largest value) across kernel versions.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, median_time, single_core, table  # noqa: E402

single_core()

import numpy as np  # noqa: E402

from gustenv.aero import farfield as ff  # noqa: E402

CASES = [("θ=0.25 single", 0.25, "single"), ("θ=0.25 double", 0.25, "double"),
         ("θ=0 double", 0.0, "double")]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=40)
    p.add_argument("--save")
    p.add_argument("--check")
    p.add_argument("--repeat", type=int, default=300)
    a = p.parse_args()
    from gustenv.sim import Simulation
    from gustenv.wind import von_karman
    sim = Simulation("flexible", wind=von_karman("regular", seed=1))
    for _ in range(a.steps):
        sim.step()
    uvlm = sim.uvlm
    g = uvlm.lattice.geometry
    T = np.ascontiguousarray(g.targets)
    packs = {"far wake": ff.pack_far_wake(uvlm.wakes),
             "lattice": ff.pack_lattice(g, uvlm.result.gamma)}
    ref = dict(np.load(a.check)) if a.check else None
    rows, outs = [], {}
    for label, th, prec in CASES:
        row = [label]
        for name, pk in packs.items():
            fn = lambda: ff.far_wake_velocity(T, g.target_surface, pk, core=1e-6,  # noqa
                                              opening=th, precision=prec)
            v = fn()
            key = f"{name}|{label}"
            outs[key] = v
            wall, _ = median_time(fn, repeat=a.repeat, warmup=5)
            cell = f"{wall * 1e3:.3f}"
            if ref is not None:
                r = ref[key]
                cell += f" (dev {np.abs(v - r).max() / np.abs(r).max():.1e})"
            row.append(cell)
        rows.append(row)
    print(f"Machine: {machine()}; one thread; {T.shape[0]} targets; median of {a.repeat}\n")
    print(table(rows, ["case", "far wake [ms]", "lattice [ms]"]))
    if a.save:
        np.savez(a.save, **outs)


if __name__ == "__main__":
    main()
