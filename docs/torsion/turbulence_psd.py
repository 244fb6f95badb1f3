"""Root-torsion spectrum of the flexible HALE in von Kármán turbulence: as shipped, with the
previous unsteady-force distribution, and with SHARPy's filtered Γ̇ emulated (:mod:`probes`).

Flies ``--duration`` s (default 40) of the regular-case von Kármán field (seed 1) open loop and
prints the torsion power in bands (Welch, 8 s segments) for each, and their ratios to the
shipped one. The SHARPy
turbulence run the issue quotes is not in the repository, so this measures only the direction
and size of the change (the issue: SHARPy's 2-5 Hz torsion power 3-13x ours, ours more above
10 Hz).

    OMP_NUM_THREADS=1 PYTHONPATH=$PWD python docs/torsion/turbulence_psd.py [--duration 40]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.signal import welch

sys.path.insert(0, str(Path(__file__).resolve().parent))
import probes  # noqa: E402

BANDS = ((0.2, 1.0), (1.0, 2.0), (2.0, 5.0), (5.0, 10.0), (10.0, 20.0))


def fly(kind, duration, dt=0.025):
    from gustenv.sim import Simulation
    from gustenv.wind import von_karman

    wind = von_karman("regular", duration=300.0, seed=1)
    undo = (probes._wrap(kind) if kind == "previous"
            else probes._wrap_filter() if kind == "sharpy_filter" else (lambda: None))
    try:
        sim = Simulation("flexible", wind, dt)
        out = []
        for _ in range(int(round(duration / dt))):
            sim.step()
            out.append(sim.root_loads()[0, 0])
    finally:
        undo()
    return np.array(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=40.0)
    args = p.parse_args(argv)
    dt = 0.025
    psd = {}
    kinds = ("base", "previous", "sharpy_filter")
    for kind in kinds:
        x = fly(kind, args.duration, dt)
        f, p_ = welch(x - x.mean(), fs=1 / dt, nperseg=int(8 / dt))
        psd[kind] = (f, p_, x.std())
    print("torsion std [N m]: " + ", ".join(f"{k} {psd[k][2]:.2f}" for k in kinds))
    print("| band [Hz] | power now [(N m)^2] | before / now | SHARPy's filtered Γ̇ / now |")
    print("|---|---|---|---|")
    f = psd["base"][0]
    for lo, hi in BANDS:
        sel = (f >= lo) & (f < hi)
        pw = {k: np.trapezoid(psd[k][1][sel], f[sel]) for k in kinds}
        print(f"| {lo:g}-{hi:g} | {pw['base']:.3g} | {pw['previous'] / pw['base']:.2f} | "
              f"{pw['sharpy_filter'] / pw['base']:.2f} |")


if __name__ == "__main__":
    main()
