"""Convergence of the HALE's gust torsion in chordwise panels M, time step and wake length.

Flies the SHARPy gust case (:mod:`gust_torsion`) for each discretisation in ``CASES`` and writes
each history to ``docs/torsion/convergence/<preset>_M<M>_dt<ms>_w<rows>.csv`` (a case whose file
exists is skipped, so an interrupted study resumes). ``--report`` then prints the table (peak
torsion increment between 0.5 and 1.1 s, its time, relative RMS and correlation against SHARPy
and against the finest case) and draws ``docs/torsion/convergence.png``.

    OMP_NUM_THREADS=1 nice -n 10 PYTHONPATH=$PWD python docs/torsion/convergence.py [--preset flexible]
    PYTHONPATH=$PWD python docs/torsion/convergence.py --report

Cost on one core: ~15 s for M = 4 at dt = 0.025 s up to ~10 min for M = 16 at dt = 6.25 ms.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import gust_torsion  # noqa: E402

OUT = HERE / "convergence"

#: (M, dt [s], wake rows): M at the paper's dt; dt halved with the wake length kept (5 m);
#: the wake lengthened at fixed dt; and M with dt matched (wake panel = bound panel).
CASES = [(4, 0.025, 20), (8, 0.025, 20), (16, 0.025, 20),
         (4, 0.0125, 40), (4, 0.00625, 80),
         (4, 0.025, 40), (4, 0.025, 80),
         (8, 0.0125, 40), (16, 0.00625, 80)]
MATCHED = [(4, 0.025, 20), (8, 0.0125, 40), (16, 0.00625, 80)]


def _path(preset, m, dt, rows):
    return OUT / f"{preset}_M{m}_dt{dt * 1e3:g}_w{rows}.csv"


def run(preset, cases):
    from gustenv.aircraft import hale
    from gustenv.sim import build_model

    OUT.mkdir(exist_ok=True)
    for m, dt, rows in cases:
        path = _path(preset, m, dt, rows)
        if path.exists():
            continue
        ours = gust_torsion.fly(build_model(hale(preset, chordwise_panels=m)), dt, 3.0, rows)
        np.savetxt(path, np.column_stack([ours["t"], ours["torsion"], ours["oop"]]),
                   delimiter=",", header="t_s,torsion_Nm,oop_Nm", comments="")
        print(f"{path.name} done", flush=True)


def load(preset, m, dt, rows):
    a = np.loadtxt(_path(preset, m, dt, rows), delimiter=",", skiprows=1)
    return {"t": a[:, 0], "torsion": a[:, 1], "oop": a[:, 2]}


def report(preset, cases, finest=(16, 0.00625, 80)):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref = gust_torsion.sharpy_run(preset)
    have = [c for c in cases if _path(preset, *c).exists()]
    fine = load(preset, *finest) if finest in have else None
    print(f"| M | dt [ms] | wake rows (length) | torsion peak [N m] | at [s] | rel RMS vs SHARPy "
          f"| r vs SHARPy | rel RMS vs M{finest[0]}/dt{finest[1] * 1e3:g} |")
    print("|---|---|---|---|---|---|---|---|")
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    ax.plot(ref["t"], ref["torsion"] - ref["torsion"][0], "k-", lw=2.2, label="SHARPy (M 4, dt 25 ms)")
    for c in have:
        ours = load(preset, *c)
        s = gust_torsion.compare(ours, ref)
        f = gust_torsion.compare(ours, fine)["rel_rms"] if fine is not None else float("nan")
        print(f"| {c[0]} | {c[1] * 1e3:g} | {c[2]} ({c[2] * c[1] * 10:g} m) | {s['peak']:+.2f} | "
              f"{s['t_peak']:.3f} | {s['rel_rms']:.3f} | {s['corr']:.3f} | {f:.3f} |")
        ax.plot(ours["t"], ours["torsion"] - ours["torsion"][0], lw=1.0,
                label=f"gustenv M {c[0]}, dt {c[1] * 1e3:g} ms, wake {c[2] * c[1] * 10:g} m")
    print(f"SHARPy peak {gust_torsion.compare(ref, ref)['ref_peak']:+.2f} N m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("root torsion increment [N m]")
    ax.set_title(f"{preset} HALE, 1 - cos gust (10 m, 2 m/s): right-wing root torsion")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6.5, ncol=2)
    fig.tight_layout()
    fig.savefig(HERE / f"convergence_{preset}.png", dpi=110)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--preset", default="flexible")
    p.add_argument("--report", action="store_true")
    p.add_argument("--matched", action="store_true",
                   help="only the matched refinement M = 4, 8, 16 with dt = c / (M U)")
    args = p.parse_args(argv)
    cases = MATCHED if args.matched else CASES
    if args.report:
        report(args.preset, cases)
    else:
        run(args.preset, cases)


if __name__ == "__main__":
    main()
