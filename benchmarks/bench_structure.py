"""Speed of the GEBT beam solver: ms per Newton iteration and per dynamic step.

Structures: a HALE-sized T-tail (wing 2 x 16 m with dihedral, fuselage, fin, tail: 32
three-node elements, 65 nodes, free-flying in dynamics, clamped at the wing root in statics)
and a 128-element straight beam. Prints a table of medians over several runs; never asserts.

A second table times what the coupled step asks of the structure per time step: an FSI-like
sequence of 4 sub-iterations whose loads change slightly (1e-3, then 2e-4, ... of a random
pattern), the old way (checkpoint, then restore + full ``step`` per sub-iteration, as
``Simulation._step`` does) and the new way (``begin_step``, 4 ``iterate``, ``commit``) with the
tangent policies "refresh" (one full-Newton correction per sub-iteration) and "auto". It also
times the pieces: residual, tangent (kernel), factorisation, back-substitution, state update.
Takes ~30-60 s (numba compilation is cached after the first run).

Run:  python benchmarks/bench_structure.py
"""

from __future__ import annotations

import inspect
import os
import platform
import time

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import single_core  # noqa: E402

single_core()

import numpy as np  # noqa: E402

from gustenv.structure import (  # noqa: E402
    Beam, Loads, LumpedMass, NewmarkIntegrator, section_mass, section_stiffness, solve_static,
    straight_beam,
)


def hale_like(clamped: tuple = ()) -> Beam:
    """32 elements / 65 nodes T-tail with the flexible-HALE-like wing properties."""
    nodes, elements, orient = [np.zeros(3)], [], []

    def member(start: int, end_pt, n_el: int, y_b):
        p0 = nodes[start]
        prev = start
        for k in range(n_el):
            a = p0 + (np.asarray(end_pt) - p0) * (2 * k + 1) / (2 * n_el)
            b = p0 + (np.asarray(end_pt) - p0) * (2 * k + 2) / (2 * n_el)
            nodes.extend([a, b])
            i = len(nodes)
            elements.append([prev, i - 2, i - 1])
            orient.append(y_b)
            prev = i - 1
        return prev

    dih = np.tan(np.radians(2.0))
    member(0, [0.0, 16.0, 16.0 * dih], 8, [1.0, 0, 0])          # right wing (y_B forward)
    member(0, [0.0, -16.0, 16.0 * dih], 8, [-1.0, 0, 0])        # left wing (x_B outboard)
    member(0, [2.0, 0.0, 0.0], 2, [0, 1.0, 0])                   # nose
    tail = member(0, [-10.0, 0.0, 0.0], 6, [0, -1.0, 0])         # aft fuselage
    top = member(tail, [-10.0, 0.0, 2.5], 4, [1.0, 0, 0])        # fin
    member(top, [-10.0, 2.5, 2.5], 2, [1.0, 0, 0])               # tail, right
    member(top, [-10.0, -2.5, 2.5], 2, [-1.0, 0, 0])             # tail, left
    ne = len(elements)
    C = np.array([section_stiffness(1e7, 1e6, 1e6, 1e4, 2e4, 4e6)] * 16 +
                 [section_stiffness(1e8, 1e7, 1e7, 1e6, 2e6, 2e6)] * (ne - 16))
    M = np.array([section_mass(0.75, [0.1, 1e-3, 0.1])] * ne)
    lm = (LumpedMass(0, 10.0, np.diag([1.0, 1.0, 1.0])),)
    return Beam(np.array(nodes), np.array(elements), C, M, np.array(orient), lm, clamped)


def _median_ms(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times)), out


def bench_static(beam: Beam, lo: Loads, repeat: int = 5):
    sol = solve_static(beam, lo, n_steps=2)  # warm-up (compilation)
    ms, sol = _median_ms(lambda: solve_static(beam, lo, n_steps=2), repeat)
    n_it = sum(sol.iterations)
    return ms / n_it, n_it


def bench_dynamic(beam: Beam, lo_fn, dt: float, n_steps: int = 40, repeat: int = 3):
    def run():
        integ = NewmarkIntegrator(beam, dt, loads=lo_fn(0), free=True)
        t0 = time.perf_counter()
        for n in range(n_steps):
            integ.step(lo_fn(n + 1))
        return (time.perf_counter() - t0) / n_steps, integ
    run()  # warm-up
    per, its = [], []
    for _ in range(repeat):
        t, integ = run()
        per.append(t)
        its.append(np.mean(integ.iterations))
    return 1e3 * float(np.median(per)), float(np.mean(its))


def _fsi_loads(f, n_steps, n_sub=4, seed=0):
    """Loads of each sub-iteration of each step: the 1 Hz lift gust of ``lo_hale`` times
    (1 + eps_k * pattern), eps_k = 1e-3 * 0.2^k (what converging FSI loads look like)."""
    rng = np.random.default_rng(seed)
    out = []
    for n in range(n_steps):
        base = 0.1 * f * np.sin(2 * np.pi * 0.025 * (n + 1)) + 0.02 * f
        out.append([Loads(dead=base * (1 + 1e-3 * 0.2 ** k * rng.standard_normal(f.shape)))
                    for k in range(n_sub)])
    return out


def bench_fsi(beam: Beam, f: np.ndarray, dt: float = 0.025, n_steps: int = 40,
              repeat: int = 5) -> dict:
    """ms per time step of the FSI-like sequence, old way and new way (medians over steps and
    repeats), and the new way's mean tangent refreshes per step."""
    seq = _fsi_loads(f, n_steps)
    lo0 = Loads(dead=0.02 * f)
    out = {}

    def old(reuse):
        integ = NewmarkIntegrator(beam, dt, loads=lo0, free=True, reuse_tangent=reuse)
        times = []
        for loads in seq:
            t0 = time.perf_counter()
            cp = integ.checkpoint()
            for k, lo in enumerate(loads):
                if k:
                    integ.restore(cp)
                integ.step(lo, warm_start=k > 0)
            times.append(time.perf_counter() - t0)
        return times, 0.0

    def new(policy):
        integ = NewmarkIntegrator(beam, dt, loads=lo0, free=True)
        times, refresh = [], 0
        for loads in seq:
            t0 = time.perf_counter()
            integ.begin_step()
            for lo in loads:
                _, info = integ.iterate(lo, tangent=policy)
                refresh += info["refreshed"]
            integ.commit()
            times.append(time.perf_counter() - t0)
        return times, refresh / len(seq)

    cases = [("old: restore + step, full Newton", old, False),
             ("old: restore + step, reuse_tangent", old, True)]
    if hasattr(NewmarkIntegrator, "begin_step"):
        cases += [("new: iterate, tangent='refresh'", new, "refresh"),
                  ("new: iterate, tangent='auto'", new, "auto")]
    for name, fn, arg in cases:
        fn(arg)  # warm-up / compilation
        ts, ref = [], 0.0
        for _ in range(repeat):
            t, ref = fn(arg)
            ts += t
        out[name] = (1e3 * float(np.median(ts)), ref)
    return out


def bench_pieces(beam: Beam, f: np.ndarray, dt: float = 0.025, repeat: int = 400) -> dict:
    """Median ms of the pieces of one correction at a mid-step state of the free HALE."""
    from gustenv.structure import _kernels as K
    integ = NewmarkIntegrator(beam, dt, loads=Loads(dead=0.02 * f), free=True)
    lo = Loads(dead=0.1 * f, gravity=[0, 0, -9.81])
    for _ in range(5):
        integ.step(lo)
    st, asm = integ.state, integ.asm
    lo = lo.resolved(beam)
    inc = np.concatenate([dt * st.vel, dt * st.omega], axis=1).ravel()
    mode = K.STIFF | K.INERTIA | K.EXTERNAL | K.DYNAMIC
    args = (st, inc, lo, mode, dt, integ.beta, integ.gamma, None)
    _, lu = asm.evaluate(*args, want_jac="lu")
    rhs = np.ones(asm.n_free)
    has_ref = "reference" in inspect.signature(asm.evaluate).parameters

    def med(fn):
        fn()
        ts = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
        return 1e3 * float(np.median(ts))
    out = {"residual (evaluate)": med(lambda: asm.evaluate(*args, want_jac=False)),
           "residual + tangent + factorisation (evaluate 'lu')":
               med(lambda: asm.evaluate(*args, want_jac="lu")),
           "residual (evaluate, complex-step reference kernels)":
               med(lambda: asm.evaluate(*args, want_jac=False, reference=True))
           if has_ref else float("nan"),
           "residual + tangent + factorisation (complex-step reference)":
               med(lambda: asm.evaluate(*args, want_jac="lu", reference=True))
           if has_ref else float("nan"),
           "back-substitution": med(lambda: lu.solve(rhs)),
           "state update (increment -> BeamState)":
               med(lambda: integ._state_from_increment(st, inc, dt, None))
           if hasattr(integ, "_state_from_increment") else float("nan"),
           "Loads.resolved": med(lambda: Loads(dead=lo.dead).resolved(beam))}
    if hasattr(NewmarkIntegrator, "begin_step"):
        def one(policy):
            integ.begin_step()
            integ.iterate(lo)
            t0 = time.perf_counter()
            integ.iterate(lo, tangent=policy)
            t = time.perf_counter() - t0
            integ.abandon()
            return t
        for policy in ("reuse", "refresh"):
            one(policy)
            out[f"iterate (a later correction), tangent='{policy}'"] = \
                1e3 * float(np.median([one(policy) for _ in range(repeat // 4)]))
    return out


def main() -> None:
    try:  # small LUs are faster single-threaded (and far faster when cores are shared)
        from threadpoolctl import threadpool_limits
        with threadpool_limits(limits=1, user_api="blas"):
            _main("BLAS limited to 1 thread")
    except ImportError:
        _main("BLAS threads: default")


def _main(blas_note: str) -> None:
    rows = []
    g = [0.0, 0.0, -9.81]
    hale_c = hale_like(clamped=(0,))
    f = np.zeros((hale_c.n_nodes, 6))
    wing = (np.abs(hale_c.nodes[:, 1]) > 0.1) & (hale_c.nodes[:, 0] == 0.0)
    f[wing, 2] = 9.81 * hale_c.total_mass() / wing.sum()  # "lift" balancing the weight [N]
    ms_it, n_it = bench_static(hale_c, Loads(dead=f, gravity=g))
    hale_f = hale_like()
    def lo_hale(n):  # free flight without aero: a 1 Hz lift "gust" of 10 % of the weight
        return Loads(dead=0.1 * f * np.sin(2 * np.pi * 0.025 * n))
    ms_step, it_step = bench_dynamic(hale_f, lo_hale, 0.025)
    rows.append(("HALE T-tail, 32 el / 65 nodes", ms_it, n_it, ms_step, it_step))

    beam = straight_beam(16.0, 128, section_stiffness(1e7, 1e6, 1e6, 1e4, 2e4, 4e6),
                         section_mass(0.75, [0.1, 1e-3, 0.1]))
    f2 = np.zeros((beam.n_nodes, 6))
    f2[:, 2] = 0.2  # ~3.2 N/m, tip deflection ~8 % of the length
    ms_it2, n_it2 = bench_static(beam, Loads(dead=f2))
    free = beam.with_clamped(())
    ms_step2, it_step2 = bench_dynamic(free, lambda n: Loads(dead=f2 * (n > 0)), 0.025)
    rows.append(("straight beam, 128 el / 257 nodes", ms_it2, n_it2, ms_step2, it_step2))

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; {blas_note}; medians")
    print(f"{'structure':<36}{'ms/Newton it (static)':>22}{'its':>6}"
          f"{'ms/dyn step (free)':>20}{'its/step':>10}")
    for name, a, b, c, d in rows:
        print(f"{name:<36}{a:>22.2f}{b:>6d}{c:>20.2f}{d:>10.2f}")

    print("\nFSI-like sequence, free HALE T-tail (4 sub-iterations per step, loads changing "
          "1e-3, 2e-4, ...):")
    print(f"{'way':<44}{'ms / step':>10}{'refreshes / step':>18}")
    for name, (ms, ref) in bench_fsi(hale_f, f).items():
        print(f"{name:<44}{ms:>10.2f}{ref:>18.2f}")
    print("\npieces (median ms):")
    for name, ms in bench_pieces(hale_f, f).items():
        print(f"  {name:<58}{ms:>8.3f}")


if __name__ == "__main__":
    main()
