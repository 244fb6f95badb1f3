"""gustenv/HALE-v0 speed: agent steps per second per turbulence source, and reset time.

Run: ``python benchmarks/bench_env.py`` (default HALE discretisation; a few minutes while a
coupled step costs ~0.3-1 s) or ``--small`` (the test aircraft, ~1 minute). Prints a markdown
table; one core (BLAS/numba pinned to one thread). Issue 6 targets: >= 40 agent steps/s at
control_dt = dt (real time or better); reset <= 1 s with a warm cache.

Per source: "first reset" includes the turbulence synthesis for a new seed (and, for the first
source, the trim: its time is reported separately, then it comes from the cache); "warm reset"
is the median of ``--resets`` resets drawing a cached realisation (turbulence_pool = 1);
steps/s is ``--steps`` zero-action steps (open loop; ``--random-actions``: uniform random actions,
an untrained policy) divided by their wall time, median of
``--repeat`` runs. A step that fails to converge ends the run early and is reported.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, single_core, table  # noqa: E402

single_core()

import numpy as np  # noqa: E402

SMALL = dict(wing_elements=(3, 1), fuselage_elements=1, fin_elements=1, tail_elements=1)


def bench_source(name, kwargs, steps, resets, repeat, random_actions=False):
    from gustenv.envs import HALEEnv

    t0 = time.perf_counter()
    env = HALEEnv(**kwargs, turbulence_pool=1 if name in ("vonkarman", "kaimal") else 16)
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    env.reset(seed=0)
    first = time.perf_counter() - t0
    warm = []
    for _ in range(resets):
        t0 = time.perf_counter()
        env.reset(seed=0)
        warm.append(time.perf_counter() - t0)
    rates, ends = [], []
    zero = np.zeros(env.action_space.shape, np.float32)
    rng = np.random.default_rng(0)
    for r in range(repeat):
        env.reset(seed=0)
        n = 0
        t0 = time.perf_counter()
        end = ""
        while n < steps:
            action = (rng.uniform(-1, 1, zero.shape).astype(np.float32) if random_actions
                      else zero)
            *_, term, trunc, info = env.step(action)
            n += 1
            if term or trunc:
                end = info["termination_reason"] or info["truncation_reason"]
                break
        rates.append(n / (time.perf_counter() - t0))
        ends.append(f"{n} steps" + (f" ({end})" if end else ""))
    return [name, f"{build:.2f} s", f"{first:.3f} s", f"{statistics.median(warm):.3f} s",
            f"{statistics.median(rates):.1f}", f"{statistics.median(rates) * env.control_dt:.3f}",
            ends[-1]]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--small", action="store_true", help="test discretisation, 4 wake panels")
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--resets", type=int, default=3)
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--case", default="mild")
    p.add_argument("--les-field", default=None, help="also time an LES field file")
    p.add_argument("--random-actions", action="store_true",
                   help="uniform random actions every step (an untrained policy) instead of 0")
    args = p.parse_args(argv)

    from gustenv.aircraft import hale
    from gustenv.envs.cache import cache_dir

    with tempfile.TemporaryDirectory() as tmp:
        import os

        os.environ["GUSTENV_CACHE_DIR"] = tmp          # cold trim cache, measured below
        aircraft = hale("flexible", **SMALL) if args.small else "flexible"
        base = dict(aircraft=aircraft, case=args.case, duration=120.0)
        if args.small:
            base["wake_panels"] = 4
        from gustenv.envs import HALEEnv

        t0 = time.perf_counter()
        HALEEnv("none", **base)
        trim_s = time.perf_counter() - t0
        assert cache_dir() == Path(tmp)
        sources = [("none", dict(turbulence="none")), ("vonkarman", dict(turbulence="vonkarman")),
                   ("kaimal", dict(turbulence="kaimal"))]
        if args.les_field:
            sources.append(("les", dict(turbulence="les", les_field=args.les_field)))
        rows = [bench_source(n, {**base, **kw}, args.steps, args.resets, args.repeat,
                             args.random_actions)
                for n, kw in sources]
    print(f"gustenv/HALE-v0 ({'small test aircraft' if args.small else 'default HALE'}, case "
          f"{args.case}, dt = control_dt = 0.025 s), {machine()}")
    print(f"model build + trim (cold cache): {trim_s:.1f} s\n")
    print(table(rows, ["source", "env build (warm trim)", "first reset", "warm reset",
                       "agent steps/s", "x real time", "run"]))


if __name__ == "__main__":
    main()
