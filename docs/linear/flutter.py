"""Patil-wing flutter from the linear model against the nonlinear solver (docs/verification.md
item 17): writes ``docs/linear/flutter.json`` and prints the table of docs/linear/README.md.

Run from the repository root: ``python docs/linear/flutter.py [--speeds 30 30.5 ...]``
(~2 CPU-min: two 3 s pulse flights per speed for the linear models, one 4 s gust flight per
speed for the nonlinear growth rates).

Linear: :func:`gustenv.linear.flutter.flutter_speed` (ERA of the pulse responses, growth
rate of the least-damped oscillatory pole interpolated to zero). Nonlinear: the clamped
wing's tip twist after a convected 1 − cos gust (1 m long, 1 m/s, as
``tests/sim/test_flutter.py``), its growth rate in the 2-8 Hz band
(:func:`gustenv.analysis.growth_rate`, the mean over fits from t = 0.4, 1, 1.5 and 2 s; their
spread says how well a single mode dominates), interpolated to zero between the bracketing
speeds.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
STARTS = (0.4, 1.0, 1.5, 2.0)
SETUP = dict(rho=0.0889, wake_panels=80)      # item 17; M = 8 and 8 elements below


def nonlinear_growth(aircraft, U, duration=4.0, fsi_tol=1e-6):
    """Growth rates [1/s] and frequencies [rad/s] of the nonlinear tip twist at ``U``."""
    from gustenv.analysis import growth_rate
    from gustenv.linear.flutter import clamped_outputs, clamped_simulation
    from gustenv.wind import one_minus_cosine_gust

    surf = aircraft.surfaces[0]
    dt = surf.chord / (surf.chordwise_panels * U)
    gust = one_minus_cosine_gust(1.0, 1.0, -0.5, convection_velocity=(U, 0, 0))
    sim = clamped_simulation(aircraft, U, dt=dt, fsi_tol=fsi_tol, gust=gust, **SETUP)
    n = int(round(duration / dt))
    twist = np.empty(n)
    for k in range(n):
        sim.step()
        twist[k] = clamped_outputs(sim)[3]
    t = dt * np.arange(1, n + 1)
    return [growth_rate(t, twist, (2.0, 8.0), t_start=ts) for ts in STARTS]


def zero_crossing(U, g, w):
    """First + crossing of ``g`` over ``U`` (linear interpolation), with ``w`` there."""
    i = int(np.flatnonzero((g[:-1] < 0) & (g[1:] >= 0))[0])
    f = -g[i] / (g[i + 1] - g[i])
    return float(U[i] + f * (U[i + 1] - U[i])), float(w[i] + f * (w[i + 1] - w[i]))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--speeds", type=float, nargs="+",
                   default=[30.0, 31.0, 31.5, 32.0, 32.5, 33.0, 34.0])
    args = p.parse_args()
    from gustenv.aircraft import patil_wing
    from gustenv.linear.flutter import flutter_speed

    wing = patil_wing(8, 8)
    U = np.array(args.speeds)
    c0, w0 = time.process_time(), time.perf_counter()
    lin = flutter_speed(wing, U, **SETUP)
    cpu_lin = time.process_time() - c0
    nl = [nonlinear_growth(wing, u) for u in U]
    g_nl = np.array([[r[0] for r in row] for row in nl])
    w_nl = np.array([[r[1] for r in row] for row in nl])
    uf_nl, wf_nl = zero_crossing(U, g_nl.mean(axis=1), w_nl.mean(axis=1))
    result = {
        "command": "python docs/linear/flutter.py --speeds " + " ".join(f"{u:g}" for u in U),
        "setup": "Patil wing, 8 elements, M = 8, 80 wake rows, rho = 0.0889, alpha = 0, no "
                 "gravity, dt = c / (M U); linear: eps = 0.1 m/s, 3 s, FSI 1e-8, ERA rtol 1e-3; "
                 "nonlinear: 1 - cos gust 1 m, 1 m/s, 4 s, FSI 1e-6",
        "speeds": U.tolist(),
        "linear": {"flutter_speed": lin.speed, "flutter_frequency": lin.frequency,
                   "damping_ratio": lin.damping.tolist(), "growth_rate": lin.growth.tolist(),
                   "frequency": lin.frequencies.tolist(), "cpu_s": cpu_lin},
        "nonlinear": {"flutter_speed": uf_nl, "flutter_frequency": wf_nl,
                      "growth_rate_mean": g_nl.mean(axis=1).tolist(),
                      "growth_rate_min": g_nl.min(axis=1).tolist(),
                      "growth_rate_max": g_nl.max(axis=1).tolist(),
                      "frequency": w_nl.mean(axis=1).tolist(), "fit_starts_s": list(STARTS)},
        "strip_theory": {"flutter_speed": 32.21, "flutter_frequency": 22.61},
        "cpu_s": time.process_time() - c0, "wall_s": time.perf_counter() - w0,
    }
    (HERE / "flutter.json").write_text(json.dumps(result, indent=1) + "\n")
    print("| U [m/s] | linear: zeta | growth [1/s] | omega [rad/s] | nonlinear: growth "
          "[1/s] (spread) | omega [rad/s] |")
    print("|---|---|---|---|---|---|")
    for k, u in enumerate(U):
        print(f"| {u:g} | {lin.damping[k]:+.5f} | {lin.growth[k]:+.3f} | "
              f"{lin.frequencies[k]:.2f} | {g_nl[k].mean():+.3f} ({g_nl[k].min():+.3f} .. "
              f"{g_nl[k].max():+.3f}) | {w_nl[k].mean():.2f} |")
    print(f"U_F linear {lin.speed:.3f} m/s at {lin.frequency:.2f} rad/s; nonlinear "
          f"{uf_nl:.3f} m/s at {wf_nl:.2f} rad/s; strip theory 32.21 / 22.61; "
          f"{result['cpu_s']:.0f} CPU-s, {result['wall_s']:.0f} s wall")


if __name__ == "__main__":
    main()
