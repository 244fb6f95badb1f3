"""UVLM speed: milliseconds per aerodynamic solve for the HALE-sized lattice, and scaling.

Run: ``python benchmarks/bench_aero.py [--repeat 7]`` (about a minute, one core). Prints tables;
asserts nothing. The HALE-sized lattice follows the aircraft issue: right and left wings
(16 m semispan, chord 1 m, 16 × 4 panels each), two tailplane halves and a fin (8 × 4 each):
224 bound panels, 20 wake rows per surface (1120 wake panels), Δt = 0.025 s, U = 10 m/s.

Columns (median of ``--repeat`` calls, BLAS pinned to one thread), all in ms:

- step rigid: ``step`` of a rigidly moved lattice (stiff aircraft): background sampled at
  every wake vertex, convect, shed, solve; LU and bound velocity matrix reused (rigid fit),
  the whole wake influence recomputed. Exact.
- step flex: ``step`` of a deformed lattice (flexible aircraft, first solve of a time step):
  everything recomputed. Exact.
- FSI iter: a further ``solve`` of a deformed lattice in the same step (an FSI
  sub-iteration): AIC and the whole wake influence recomputed, the LU refined (exact).
- FSI iter 1 mm: the same with ``StepReuse(far_wake_tol=1e-3)`` (vertices moved <= 0.13 mm):
  the far wake's velocity is kept from the step's first solve; the first wake row is
  recomputed.
- FSI iter 1 mm+AIC: in addition ``DirectSolve(aic_reuse_tol=2e-3)``: the LU and bound velocity
  matrix of the step's first solve are reused for lattices within 2 mm of a rigid motion.
- re-solve: an unchanged lattice solved again (all influence reused). Exact.
- step direct / FSI iter direct: ``UVLMNumerics.direct()`` (far wake in float32 with rows
  merged at opening θ = 0.25, reused within 5 mm in a step; LU within 20 mm / 5e-3 rad,
  bound velocity matrix
  within 5 mm of a rigid motion): ``step`` and a further ``solve`` of a deformed lattice.
- step defaults / FSI iter defaults: the same with ``UVLMNumerics.coupled()``, the coupled
  simulation's numerics (the "refined" bound solver — cached LU refined against the bound
  rings evaluated in one float32 pass, later solves as increments).

A second table times the per-sub-iteration bookkeeping of the HALE lattice: building the
Lattice from vertex grids (5 SurfaceGrid objects, validated) with three control deflections
(``deflect_grids``) and its ring geometry, and ``station_loads`` for all surfaces.
"""

from __future__ import annotations

import argparse
import time

from _common import machine, single_core

single_core()

import numpy as np  # noqa: E402  (after pinning the BLAS threads)

from gustenv.aero import (UVLM, DirectSolve, Lattice, StepReuse, SurfaceGrid,  # noqa: E402
                          UVLMNumerics)


def _surface(name, root, tip, chord, m, n):
    root = np.asarray(root, float)
    tip = np.asarray(tip, float)
    le = root + np.linspace(0, 1, n + 1)[:, None] * (tip - root)
    return SurfaceGrid.from_le_te(name, le, le + [chord, 0, 0], m)


def hale_lattice(scale: int = 1, m: int = 4) -> Lattice:
    """HALE T-tail lattice; ``scale`` multiplies the spanwise panel counts."""
    return Lattice([
        _surface("wing_right", [0, 0, 0], [0, -16, 0], 1.0, m, 16 * scale),
        _surface("wing_left", [0, 0, 0], [0, 16, 0], 1.0, m, 16 * scale),
        _surface("tail_right", [4.5, 0, 1.5], [4.5, -2.5, 1.5], 0.5, m, 8 * scale),
        _surface("tail_left", [4.5, 0, 1.5], [4.5, 2.5, 1.5], 0.5, m, 8 * scale),
        _surface("fin", [4.5, 0, 0], [4.5, 0, 1.5], 0.5, m, 8 * scale),
    ])


def _wind(p, t):
    v = np.empty_like(p)
    v[:, 0] = 10.0
    v[:, 1] = 0.0
    v[:, 2] = 0.5 + 0.2 * np.sin(0.3 * p[:, 0] + 0.1 * p[:, 1] + t)
    return v


def _median_ms(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def _bent(lat, amount):
    """Lattice with every surface bent: vertices lifted by amount * (distance from root)²."""
    new = {}
    for surf in lat.surfaces:
        v = surf.vertices.copy()
        r = np.linalg.norm(v - v[:, :1], axis=2)
        v[..., 2] += amount * r**2
        new[surf.name] = v
    return lat.with_vertices(new)


def _solver(lat, wake_rows, numerics=UVLMNumerics.exact()):
    solver = UVLM(lat, dt=0.025, background=_wind, wake_rows=wake_rows, numerics=numerics)
    solver.initialise(mode="steady")
    for _ in range(wake_rows + 2):         # fill the wake with a history
        solver.step()
    return solver


def bench(scale, wake_rows, repeat):
    lat = hale_lattice(scale)
    bent = [_bent(lat, 1e-7 * (1 + k % 5)) for k in range(4 * repeat)]   # <= 0.13 mm
    row = {"nb": lat.n_panels}
    exact = _solver(lat, wake_rows)
    row["nw"] = sum(w.rows * w.n for w in exact.wakes)
    shift = iter(range(1, repeat + 1))
    row["rigid"] = _median_ms(lambda: exact.step(
        lat.transformed(np.eye(3), [0.0, 0.0, 1e-3 * next(shift)])), repeat)
    it = iter(bent)
    row["flex"] = _median_ms(lambda: exact.step(next(it)), repeat)
    row["fsi"] = _median_ms(lambda: exact.solve(next(it)), repeat)
    last = next(it)
    exact.solve(last)
    row["same"] = _median_ms(lambda: exact.solve(last), repeat)
    mm = StepReuse(far_wake_tol=1e-3)
    for key, num in (("fsi_1mm", UVLMNumerics(reuse=mm)),
                     ("fsi_1mm_aic", UVLMNumerics(DirectSolve(aic_reuse_tol=2e-3,
                                                              lu_refinement=0), reuse=mm)),
                     ("fsi_dir", UVLMNumerics.direct()), ("fsi_def", UVLMNumerics.coupled())):
        s = _solver(lat, wake_rows, num)
        it = iter(bent)
        if key in ("fsi_dir", "fsi_def"):
            row["step_" + key] = _median_ms(lambda: s.step(next(it)), repeat)
        s.step(next(it))
        row[key] = _median_ms(lambda: s.solve(next(it)), repeat)
    return row


def bookkeeping(repeat):
    """ms to build the HALE Lattice from grids with 3 deflected controls + its geometry, and
    for station_loads of all surfaces."""
    from gustenv.aero import FlapStrip
    from gustenv.aero.control import deflect_grids
    lat = hale_lattice()
    controls = [FlapStrip("ail_r", "wing_right", 2, (12, 16)),
                FlapStrip("ail_l", "wing_left", 2, (12, 16)),
                FlapStrip("elev", "tail_right", 2)]
    defl = {"ail_r": (0.05, 0.1), "ail_l": (-0.05, -0.1), "elev": (0.02, 0.0)}

    def build():
        grids = {s.name: (s.vertices.copy(), s.velocities.copy()) for s in lat.surfaces}
        deflect_grids(grids, controls, defl)
        new = Lattice([SurfaceGrid(n, p, v) for n, (p, v) in grids.items()])
        new.geometry
        return new

    t_build = _median_ms(build, 20 * repeat)
    solver = _solver(lat, 20)
    res = solver.solve(build())
    t_loads = _median_ms(lambda: [res.station_loads(s.name) for s in lat.surfaces],
                         20 * repeat)
    return t_build, t_loads


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    print(f"machine: {machine()} (shared with other jobs while measured); one BLAS thread")
    bench(1, 5, 2)                          # compile / warm caches
    cols = [("step rigid", "rigid"), ("step flex", "flex"), ("FSI iter", "fsi"),
            ("FSI iter 1 mm", "fsi_1mm"), ("FSI iter 1 mm+AIC", "fsi_1mm_aic"),
            ("re-solve", "same"), ("step direct", "step_fsi_dir"),
            ("FSI iter direct", "fsi_dir"), ("step defaults", "step_fsi_def"),
            ("FSI iter defaults", "fsi_def")]
    print(f"{'bound':>6} {'wake':>6} " + " ".join(f"{c:>{max(len(c), 6)}}" for c, _ in cols)
          + "   [ms]")
    for scale, rows in ((1, 20), (1, 40), (2, 20), (2, 40), (4, 20)):
        r = bench(scale, rows, args.repeat)
        tag = "  <- HALE" if (scale, rows) == (1, 20) else ""
        print(f"{r['nb']:6d} {r['nw']:6d} "
              + " ".join(f"{r[k]:{max(len(c), 6)}.2f}" for c, k in cols) + tag)
    t_build, t_loads = bookkeeping(args.repeat)
    print(f"\nHALE bookkeeping per sub-iteration [ms]: Lattice from grids + 3 deflections + "
          f"geometry {t_build:.3f}; station_loads (5 surfaces) {t_loads:.3f}")


if __name__ == "__main__":
    main()
