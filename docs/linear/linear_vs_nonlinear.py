"""Linear vs nonlinear flexible HALE: 1 - cos gusts and mild von Karman turbulence (issue 15).

Run from the repository root: ``python docs/linear/linear_vs_nonlinear.py`` (the linear model
from the disk cache, built by ``gustenv.linear.linearise("flexible")`` if missing; each
nonlinear flight is stored in ``docs/linear/runs/`` as soon as it is flown, so an interrupted
run resumes). Writes ``docs/linear/results.json`` and ``docs/linear/gusts.png``.

Cases (docs/verification.md item 33): vertical 1 - cos gusts of 10 m at 0.25, 0.5 and
2 m/s starting 5 m ahead of the reference point, 6 s of flight; mild von Karman turbulence
(seed 0), 20 s of flight from (0, 0, 10 m) heading into the wind. The nonlinear model
runs at the env's settings (FSI tolerance 1e-4, rate limits off). Compared: the increments of
the right wing's root OOP and torsion moments from trim.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
#: the model's inputs here: the gust cases are vertical, the von Karman box's lateral and
#: longitudinal components enter through gust_left / gust_forward when the model has them
INPUTS = ("elevator", "aileron_left", "aileron_right", "gust_forward", "gust_left", "gust_up")
if "--vertical-only" in sys.argv:
    INPUTS = ("elevator", "aileron_left", "aileron_right", "gust_up")
RUNS = HERE / "runs"
DT = 0.025


def nonlinear(name, wind, duration, tr, model, fsi_tol=1e-4):
    """Root-load increments (n, 2, 3) of a nonlinear flight, cached in RUNS."""
    from gustenv.sim import Simulation

    path = RUNS / f"{name}.npy"
    if path.exists():
        return np.load(path)
    sim = Simulation(model, wind, dt=DT, trim_result=tr, position=(0.0, 0.0, 10.0),
                     heading=np.pi, rate_limits=False, fsi_tol=fsi_tol)
    ref = tr.root_loads()
    t0, c0 = time.perf_counter(), time.process_time()
    out = np.array([sim.step().root_loads - ref for _ in range(int(round(duration / DT)))])
    print(f"{name}: {len(out)} nonlinear steps in {time.perf_counter() - t0:.0f} s wall, "
          f"{time.process_time() - c0:.0f} CPU-s", flush=True)
    RUNS.mkdir(exist_ok=True)
    np.save(path, out)
    return out


def rel_rms(a, b):
    """RMS of a - b relative to the RMS of b."""
    return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b ** 2)))


def main():
    from gustenv.envs.cache import get_model, get_trim
    from gustenv.linear import linearise
    from gustenv.wind import CASES, UniformWind, one_minus_cosine_gust, von_karman

    model = get_model("flexible")
    tr = get_trim(model, airspeed=10.0, rho=1.225, gravity=9.81, dt=DT, wake_panels=20)
    lin = linearise("flexible", inputs=INPUTS)
    i = lin.output_index
    res = {"model": {"aero_order": lin.info["aero_order"], "key": lin.info["key"],
                     "inputs": list(lin.inputs)},
           "gusts": {}, "vonkarman": {}}
    hist = {}
    for amp in (0.25, 0.5, 2.0):
        gust = one_minus_cosine_gust(10.0, amp, 5.0, axis=(-1.0, 0.0, 0.0))
        nl = nonlinear(f"gust_{amp:g}", gust, 6.0, tr, model)
        y = lin.simulate(gust, 6.0, position=(0.0, 0.0, 10.0), heading=np.pi,
                         mean_wind=np.zeros(3))["y"][1:]
        row = {}
        for comp, k in (("oop", 1), ("torsion", 0)):
            yl = y[:, i[f"{comp}_right"]]
            row[comp] = {"rel_rms_error": rel_rms(yl, nl[:, 0, k]),
                         "peak_nonlinear": float(np.abs(nl[:, 0, k]).max()),
                         "peak_linear": float(np.abs(yl).max())}
        res["gusts"][f"{amp:g}"] = row
        hist[amp] = (nl, y)
        print(amp, row, flush=True)
    for seed in (0,):
        field = von_karman("mild", seed=seed)
        nl = nonlinear(f"vk_mild_{seed}", field, 20.0, tr, model)
        y = lin.simulate(field, 20.0, position=(0.0, 0.0, 10.0), heading=np.pi)["y"][1:]
        oop_nl, oop_l = nl[:, 0, 1], y[:, i["oop_right"]]
        tor_nl, tor_l = nl[:, 0, 0], y[:, i["torsion_right"]]
        res["vonkarman"][str(seed)] = {
            "oop_rms_nonlinear": float(np.std(oop_nl)), "oop_rms_linear": float(np.std(oop_l)),
            "oop_rms_ratio": float(np.std(oop_l) / np.std(oop_nl)),
            "torsion_rms_nonlinear": float(np.std(tor_nl)),
            "torsion_rms_linear": float(np.std(tor_l)),
            "oop_history_rel_rms_error": rel_rms(oop_l, oop_nl)}
        print(seed, res["vonkarman"][str(seed)], flush=True)
    (HERE / "results.json").write_text(json.dumps(res, indent=2))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 3, figsize=(10, 5), sharex=True)
    for col, amp in enumerate(hist):
        nl, y = hist[amp]
        t = DT * np.arange(1, len(nl) + 1)
        for row, (comp, k) in enumerate((("oop", 1), ("torsion", 0))):
            a = ax[row, col]
            a.plot(t, nl[:, 0, k], "k-", lw=1.2, label="nonlinear")
            a.plot(t, y[:, i[f"{comp}_right"]], "r--", lw=1.0, label="linear ROM")
            e = res["gusts"][f"{amp:g}"][comp]["rel_rms_error"]
            a.set_title(f"{amp:g} m/s: {comp} (rel. RMS err {100 * e:.1f} %)", fontsize=9)
            if col == 0:
                a.set_ylabel(f"d{comp.upper() if comp == 'oop' else 'T'} [N m]")
            if row == 1:
                a.set_xlabel("t [s]")
    ax[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "gusts.png", dpi=80)
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    sys.exit(main())
