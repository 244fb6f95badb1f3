"""Accuracy and cost of the coupled step's UVLM approximations against exact solves.

Run: ``python benchmarks/bench_uvlm_accuracy.py [--steps 40] [--random-steps 60]
[--numerics '{"far_field": {"opening": 0.5}}'] [--seeds 5]`` (about a minute per seed).

Flies the flexible HALE through regular-case von Kármán turbulence twice per condition —
with exact UVLM solves (``UVLMNumerics.exact()``) and with ``UVLMNumerics.coupled()``, its
strategies' fields updated by ``--numerics``
— open loop and under random elevator/aileron commands (±0.05 rad, a new draw every step),
and prints a markdown table: the largest difference of the wing-root moments from the exact
run [N m] against their range, the wall time per step (median) and per UVLM solve (mean),
FSI iterations and AIC factorisations. The scale of "small" is the FSI tolerance's own
effect: the exact run at the default tolerance 1e-4 against one converged to 1e-6
(``tolerance effect`` rows). ``--seeds N`` repeats the random-command condition for N
command sequences (seeds 3, 4, ...) and ends with the median and range over them. Timing is
secondary here (one run, no repeats); the speed figures come from ``bench_sim.py``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, single_core, table  # noqa: E402

single_core()

import numpy as np  # noqa: E402


def fly(model, tr, numerics, steps, random_commands, seed=3, fsi_tol=1e-4):
    """Root moments (steps, 2, 3), wall times per step, UVLM solve times, FSI counts and
    factorisations of one flight."""
    from gustenv.sim import Simulation
    from gustenv.wind import von_karman
    sim = Simulation(model, wind=von_karman("regular", seed=1), trim_result=tr,
                     numerics=numerics, fsi_tol=fsi_tol)
    rng = np.random.default_rng(seed)
    base = dict(sim.controls)
    solve = sim.uvlm.solve
    solve_times = []

    def timed(*a, **k):
        t0 = time.perf_counter()
        try:
            return solve(*a, **k)
        finally:
            solve_times.append(time.perf_counter() - t0)

    sim.uvlm.solve = timed
    sim.step()                                   # warm-up (numba cache load)
    solve_times.clear()
    f0 = sim.uvlm.system.factorisations
    loads, walls = [], []
    for _ in range(steps):
        cmd = None
        if random_commands:
            cmd = {k: base[k] + rng.uniform(-0.05, 0.05) for k in base}
        t0 = time.perf_counter()
        r = sim.step(cmd)
        walls.append(time.perf_counter() - t0)
        loads.append(r.root_loads)
    return (np.array(loads), walls, solve_times, np.array(sim.fsi_history[-steps:]),
            sim.uvlm.system.factorisations - f0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--random-steps", type=int, default=60)
    ap.add_argument("--seeds", type=int, default=1, help="random-command sequences")
    ap.add_argument("--numerics", default="{}",
                    help="JSON {strategy: {field: value}} updating UVLMNumerics.coupled()")
    args = ap.parse_args()
    from dataclasses import replace
    from gustenv.aero import UVLMNumerics
    from gustenv.sim import build_model, trim
    model = build_model("flexible")
    tr = trim(model)
    exact_num = UVLMNumerics.exact()
    opts = UVLMNumerics.coupled()
    for key, fields in json.loads(args.numerics).items():
        part = getattr(opts, key)
        opts = replace(opts, **{key: replace(part, **fields) if isinstance(fields, dict)
                                else fields})
    rows, errors = [], {}
    conditions = [("open loop", args.steps, False, 3)] + [
        (f"random commands, seed {seed}", args.random_steps, True, seed)
        for seed in range(3, 3 + args.seeds)]
    for label, steps, rnd, seed in conditions:
        if steps <= 0:
            continue
        exact = fly(model, tr, exact_num, steps, rnd, seed)
        converged = fly(model, tr, exact_num, steps, rnd, seed, fsi_tol=1e-6)
        approx = fly(model, tr, opts, steps, rnd, seed)
        span = np.ptp(exact[0], axis=0)
        for name, run, ref in (("exact, FSI 1e-6 (tolerance effect)", converged, exact),
                               ("exact", exact, None), ("numerics", approx, exact)):
            err = None if ref is None else np.abs(run[0] - ref[0]).max()
            if rnd and err is not None:
                errors.setdefault(name, []).append(err)
            rows.append([
                label, name, "—" if err is None else f"{err:.3f}",
                f"{span[:, 2].max():.0f} / {span[:, 1].max():.0f}",
                f"{statistics.median(run[1]) * 1e3:.1f}",
                f"{np.mean(run[2]) * 1e3:.2f}",
                f"{run[3].mean():.2f}", f"{run[4]}"])
    print(f"Machine: {machine()} (one thread); flexible HALE, regular von Karman; "
          f"numerics {opts}\n")
    print(table(rows, ["condition", "run", "max |d root moment| [N m]",
                       "range IP / OOP [N m]", "ms / step (median)", "ms / UVLM solve (mean)",
                       "FSI its", "factorisations"]))
    if len(errors.get("numerics", [])) > 1:
        print(f"\nRandom commands over {args.seeds} seeds, max |d root moment| [N m]: "
              + "; ".join(f"{name}: median {np.median(e):.3f}, range {min(e):.3f}-"
                          f"{max(e):.3f}" for name, e in errors.items()))


if __name__ == "__main__":
    main()
