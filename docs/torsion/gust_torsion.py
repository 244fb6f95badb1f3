"""Fly SHARPy's 1 - cos gust case (tests/data/sharpy/README.md) and compare the root torsion.

For each HALE preset: trimmed level flight at 10 m/s along -x_G from x = 0, a stationary vertical
1 - cos gust (10 m, 2 m/s) whose leading edge sits 5 m ahead (x_G = -5 m, reached at 0.5 s),
3 s at dt = 0.025 s, controls held at trim. Prints the right-wing root torsion increment's peak
between 0.5 and 1.1 s and its time, the relative RMS of the torsion increment history against
SHARPy's, its correlation, and the same for the OOP bending.

    PYTHONPATH=$PWD python docs/torsion/gust_torsion.py [--presets flexible stiff sharpy]
        [--dt 0.025] [--duration 3] [--wake 20] [--csv out.csv]

Takes ~20-60 s per preset on one core (trim included).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parents[2] / "tests" / "data" / "sharpy"


def sharpy_run(preset: str) -> dict:
    """SHARPy's gust history of ``preset`` as arrays (t, torsion, oop)."""
    a = np.genfromtxt(DATA / f"gust_{preset}.csv", delimiter=",", names=True)
    return {"t": a["t_s"], "torsion": a["torsion_Mx_Nm"], "oop": a["oop_My_Nm"]}


def gust_wind():
    """The SHARPy case's gust: leading edge at x_G = -5 m, occupying -15 <= x_G <= -5 m."""
    from gustenv.wind import one_minus_cosine_gust

    return one_minus_cosine_gust(10.0, 2.0, 5.0, axis=(-1.0, 0.0, 0.0))


def fly(preset_or_model, dt=0.025, duration=3.0, wake_panels=20, **kwargs) -> dict:
    """Fly the gust case; returns t, right-wing torsion and OOP (first entry: trim, t = 0)."""
    from gustenv.sim import Simulation

    sim = Simulation(preset_or_model, gust_wind(), dt, position=(0.0, 0.0, 10.0),
                     heading=np.pi, wake_panels=wake_panels, **kwargs)
    t, loads = [0.0], [sim.root_loads()[0]]
    for _ in range(int(round(duration / dt))):
        sim.step()
        t.append(sim.t)
        loads.append(sim.root_loads()[0])
    loads = np.array(loads)
    return {"t": np.array(t), "torsion": loads[:, 0], "oop": loads[:, 1], "sim": sim}


def compare(ours: dict, ref: dict, key: str = "torsion") -> dict:
    """Increment metrics of ``ours`` against ``ref`` on ref's time points.

    Increments are taken from each code's own trim value (SHARPy's first record is at
    t = dt, one step after trim, and the trim values are those of the reference README).
    """
    t = ref["t"]
    y = np.interp(t, ours["t"], ours[key]) - ours[key][0]
    r = ref[key] - ref[key][0]
    win = (t >= 0.5) & (t <= 1.1)
    iy, ir = np.argmax(np.abs(y) * win), np.argmax(np.abs(r) * win)
    return {"peak": y[iy], "t_peak": t[iy], "ref_peak": r[ir], "ref_t_peak": t[ir],
            "rel_rms": float(np.sqrt(np.mean((y - r) ** 2) / np.mean(r ** 2))),
            "corr": float(np.corrcoef(y, r)[0, 1])}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--presets", nargs="+", default=["flexible", "stiff", "sharpy"])
    p.add_argument("--dt", type=float, default=0.025)
    p.add_argument("--duration", type=float, default=3.0)
    p.add_argument("--wake", type=int, default=20)
    p.add_argument("--csv", type=Path)
    args = p.parse_args(argv)
    rows = []
    for preset in args.presets:
        ours = fly(preset, args.dt, args.duration, args.wake)
        ref = sharpy_run(preset)
        for key in ("torsion", "oop"):
            c = compare(ours, ref, key)
            rows.append((preset, key, c))
            print(f"{preset:9s} {key:7s} peak {c['peak']:+9.2f} N m at {c['t_peak']:.3f} s "
                  f"(SHARPy {c['ref_peak']:+9.2f} at {c['ref_t_peak']:.3f} s)  "
                  f"rel RMS {c['rel_rms']:.3f}  r {c['corr']:.3f}", flush=True)
        if args.csv:
            np.savetxt(args.csv.with_name(f"{args.csv.stem}_{preset}.csv"),
                       np.column_stack([ours["t"], ours["torsion"], ours["oop"]]),
                       delimiter=",", header="t_s,torsion_Nm,oop_Nm", comments="")
    return rows


if __name__ == "__main__":
    main()
