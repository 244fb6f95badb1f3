"""Coupled aeroelastic step of the HALE (issue 5 target: <= 20 ms per step, one core).

Run: ``python benchmarks/bench_sim.py [--steps 40] [--aircraft flexible]`` (a few minutes).
Flies the trimmed aircraft through a regular-case von Kármán field at the default
discretisation (32 elements, 224 bound + 1120 wake panels, dt = 0.025 s, FSI tolerance 1e-4)
and prints a markdown table: median wall and CPU time per step, FSI iterations per step, the
split between structure, aerodynamics and wind sampling, trim time, numba compile time, and
the projected cost of the paper's 120 s flight. Anchor: SHARPy takes 0.5-0.8 CPU-s per step here.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, single_core, table  # noqa: E402

single_core()

import numpy as np  # noqa: E402


class Timer:
    """Accumulates wall time of wrapped callables."""

    def __init__(self):
        self.total = {}

    def wrap(self, name, fn):
        def timed(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                self.total[name] = self.total.get(name, 0.0) + time.perf_counter() - t0
        return timed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--aircraft", default="flexible")
    args = ap.parse_args()

    t0 = time.perf_counter()
    from gustenv.sim import Simulation, build_model, trim
    from gustenv.wind import von_karman
    t_import = time.perf_counter() - t0

    model = build_model(args.aircraft)
    t0 = time.perf_counter()
    tr = trim(model)
    t_trim = time.perf_counter() - t0
    wind = von_karman("regular", seed=1)
    t0 = time.perf_counter()
    sim = Simulation(model, wind=wind, trim_result=tr)
    sim.step()
    t_first = time.perf_counter() - t0

    timer = Timer()
    solves = {"first": [], "later": []}            # UVLM solve wall times by place in a step
    uvlm_solve, uvlm_advance = sim.uvlm.solve, sim.uvlm.advance
    state = {"first": True}

    def advance(*a, **k):
        state["first"] = True
        return uvlm_advance(*a, **k)

    def solve(*a, **k):
        t0 = time.perf_counter()
        try:
            return uvlm_solve(*a, **k)
        finally:
            solves["first" if state["first"] else "later"].append(time.perf_counter() - t0)
            state["first"] = False

    sim.uvlm.solve, sim.uvlm.advance = solve, advance
    sim.integrator.step = timer.wrap("structure (Newmark steps)", sim.integrator.step)
    sim.integrator.iterate = timer.wrap("structure (Newton corrections)", sim.integrator.iterate)
    sim.uvlm.solve = timer.wrap("aerodynamics (UVLM solves)", sim.uvlm.solve)
    sim.uvlm.advance = timer.wrap("wake convection (incl. wind at wake)", sim.uvlm.advance)
    sim._lattice = timer.wrap("lattice placement + controls", sim._lattice)
    sim._nodal_loads = timer.wrap("aero loads -> beam nodes", sim._nodal_loads)
    sim.wind.velocity = timer.wrap("wind sampling (all calls)", sim.wind.velocity)
    walls, cpus = [], []
    for _ in range(args.steps):
        w0, c0 = time.perf_counter(), time.process_time()
        sim.step()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    total = sum(walls)
    med = statistics.median(walls)
    fsi = np.array(sim.fsi_history[1:])
    rows = [
        ["median wall time per coupled step", f"{med * 1e3:.1f} ms", "target <= 20 ms; SHARPy 500-800 ms"],
        ["median CPU time per coupled step", f"{statistics.median(cpus) * 1e3:.1f} ms",
         "the figure to compare on a shared machine"],
        ["FSI iterations per step (mean / max)", f"{fsi.mean():.2f} / {fsi.max()}", "tolerance 1e-4"],
        ["simulated seconds per wall second", f"{sim.dt / med:.3f}", "real time = 1"],
        ["projected 120 s flight (4,800 steps)", f"{4800 * med / 60:.1f} min", "SHARPy ~1 h"],
        ["trim (static aeroelastic, 3 unknowns)", f"{t_trim:.1f} s", ""],
        ["import + first step (numba compile or cache load)", f"{t_import + t_first:.1f} s", "cached after first run"],
    ]
    first, later = np.array(solves["first"]), np.array(solves["later"])
    per_iter = (first.sum() + later.sum()) / (first.size + later.size)
    rows += [
        ["UVLM: first solve of a step (median)", f"{np.median(first) * 1e3:.2f} ms",
         "far wake evaluated, AIC refactored when needed"],
        ["UVLM: later solves, FSI sub-iterations (median)", f"{np.median(later) * 1e3:.2f} ms", ""],
        ["UVLM: mean per aerodynamic iteration", f"{per_iter * 1e3:.2f} ms",
         "issue 4 target ~1 ms; SHARPy ~100 ms"],
    ]
    for name, v in sorted(timer.total.items(), key=lambda kv: -kv[1]):
        rows.append([f"  {name}", f"{v / args.steps * 1e3:.1f} ms/step", f"{100 * v / total:.0f} %"])
    print(f"Machine: {machine()} (one thread); aircraft {args.aircraft}, "
          f"{args.steps} steps through von Karman (regular)\n")
    print(table(rows, ["quantity", "value", "note"]))


if __name__ == "__main__":
    main()
