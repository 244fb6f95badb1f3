"""Linear flight model (issue 15): ROM build time and ``fidelity="linear"`` env steps/s.

Run: ``python benchmarks/bench_linear.py`` (default flexible HALE; the first run flies the
pulse responses, minutes, then the model comes from the disk cache: the build time printed is
the one recorded when it was built) or ``--small`` (the test aircraft, ~1 minute cold).
``--from-scratch`` builds the model in an empty cache folder (trim, pulse flights, ERA and
truncation; ``--workers`` processes, default as ``linearise``) and prints the wall and CPU
time of each stage (CPU: this process plus its finished workers), then stops.
Prints a markdown table; one core. Targets: ROM build <= 60 s for the flexible HALE; env
>= 10,000 agent steps/s at the default control rate (control_dt = dt).

Steps/s is ``--steps`` zero-action agent steps divided by their wall and CPU time
(``time.process_time``: what one free core gives), median of ``--repeat`` runs, per
turbulence source ("wind object": the same von Karman box behind a plain ``WindField``, the
env's Python path for winds its step kernel does not sample itself); "LinearModel.step" is
the model's own step alone.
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

SMALL = dict(wing_elements=(3, 1), fuselage_elements=1, fin_elements=1, tail_elements=1)
SMALL_LINEAR = dict(duration=1.5, inputs=("elevator", "aileron_left", "aileron_right",
                                          "gust_up"))


def rate(env, steps, repeat):
    walls, cpus = [], []
    a = np.zeros(env.action_space.shape, np.float32)
    for _ in range(repeat):
        env.reset(seed=0)
        w0, c0 = time.perf_counter(), time.process_time()
        done = 0
        while done < steps:
            _, _, term, trunc, _ = env.step(a)
            done += 1
            if term or trunc:
                env.reset(seed=0)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return steps / statistics.median(walls), steps / statistics.median(cpus)


def _cpu() -> float:
    """CPU seconds of this process and of its finished (joined) child processes."""
    import resource

    own, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                 resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def from_scratch(model, kw, lin_opts, workers):
    """Build the linear model in an empty cache folder; print the stages' wall and CPU."""
    import tempfile

    from gustenv.envs.cache import get_model, get_trim
    from gustenv.linear import linearise
    from gustenv.linear.build import _make_sim  # noqa: F401  (imports the solver first)

    load0 = Path("/proc/loadavg").read_text().split()[0]
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        w0, c0 = time.perf_counter(), _cpu()
        get_trim(get_model(model), airspeed=10.0, rho=1.225, gravity=9.81, dt=0.025,
                 wake_panels=kw.get("wake_panels", 20), disk=folder)
        w1, c1 = time.perf_counter(), _cpu()
        rows.append(("trim (cold)", f"{w1 - w0:.1f} s", f"{c1 - c0:.1f} CPU-s"))
        stages = {}

        def progress(msg):
            stages["flights"] = (time.perf_counter(), _cpu(), msg)

        lin = linearise(model, cache_dir=folder, workers=workers, progress=progress, **kw,
                        **lin_opts)
        w2, c2 = time.perf_counter(), _cpu()
    wf, cf, msg = stages.get("flights", (w1, c1, "(pulses found)"))
    rows.append(("pulse flights", f"{wf - w1:.1f} s", f"{cf - c1:.1f} CPU-s (workers counted "
                 f"once they finish): {msg}"))
    rows.append(("ERA + truncation + kinematics", f"{w2 - wf:.1f} s",
                 f"{c2 - cf:.1f} CPU-s; {lin.info['aero_order']} balanced + 4 states (full "
                 f"ERA model {lin.info['full_order']})"))
    rows.append(("**ROM build (pulses + ERA)**", f"**{w2 - w1:.1f} s**",
                 f"{c2 - c1:.1f} CPU-s; target <= 60 s"))
    load1 = Path("/proc/loadavg").read_text().split()[0]
    print(f"Machine: {machine()}; load average {load0} at start, {load1} at end; workers "
          f"{workers if workers is not None else 'default'}")
    print(table(rows, ("stage", "wall", "CPU and notes")))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--small", action="store_true", help="the small test aircraft")
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--workers", type=int, default=None,
                   help="processes for a cold build (default: linearise's)")
    p.add_argument("--from-scratch", action="store_true",
                   help="time a build in an empty cache folder and stop")
    p.add_argument("--quick", action="store_true",
                   help="without the Kaimal source (its box is generated on first use)")
    p.add_argument("--vertical-only", action="store_true",
                   help="the model without the forward and lateral gust inputs")
    args = p.parse_args()
    import gymnasium as gym

    import gustenv  # noqa: F401
    from gustenv.aircraft import hale
    from gustenv.linear import linearise
    from gustenv.sim import build_model

    if args.small:
        model, kw, lin_opts = build_model(hale("flexible", **SMALL)), dict(wake_panels=4), \
            SMALL_LINEAR
    else:
        model, kw, lin_opts = "flexible", {}, {}
    if args.vertical_only:
        lin_opts = {**lin_opts, "inputs": SMALL_LINEAR["inputs"]}
    if args.from_scratch:
        return from_scratch(model, kw, lin_opts, args.workers)
    t0 = time.perf_counter()
    lin = linearise(model, workers=args.workers, **kw, **lin_opts)
    load = time.perf_counter() - t0
    rows = [("ROM build (recorded at build)", f"{lin.info['build_time']:.1f} s",
             f"{lin.info['aero_order']} balanced + 4 kinematic states "
             f"(full ERA model {lin.info.get('full_order', '-')})"),
            ("ROM from cache (this run)", f"{load:.2f} s", "")]
    u = np.zeros(len(lin.controls))
    g = np.zeros(len(lin.gusts))
    n = args.steps
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(n):
        lin.step(u, g)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rows.append(("LinearModel.step", f"{n / wall:,.0f} steps/s (wall)",
                 f"{n / cpu:,.0f} steps/s (CPU)"))
    from gustenv.wind import WindField, von_karman

    class Delegate(WindField):
        def __init__(self, field):
            self.field = field

        def velocity(self, points, t=0.0):
            return self.field.velocity(points, t)

    load0 = Path("/proc/loadavg").read_text().split()[0]
    sources = ["none", "vonkarman", "kaimal", "wind object"] if not args.quick else \
        ["none", "vonkarman", "wind object"]
    for source in sources:
        turb = Delegate(von_karman("mild", seed=0)) if source == "wind object" else source
        extra = {"heading": np.pi} if source == "wind object" else {}
        env = gym.make("gustenv/HALE-v0", turbulence=turb, case="mild", fidelity="linear",
                       aircraft=model, duration=120.0, turbulence_pool=1,
                       linear_options=lin_opts, **kw, **extra)
        steps = args.steps if source != "wind object" else max(args.steps // 5, 1)
        wall, cpu = rate(env, steps, args.repeat)
        rows.append((f"env step, turbulence={source}", f"{wall:,.0f} steps/s (wall)",
                     f"{cpu:,.0f} steps/s (CPU), {1e6 / cpu:.0f} CPU-us per step"))
    load1 = Path("/proc/loadavg").read_text().split()[0]
    print(f"Machine: {machine()}; load average {load0} at start, {load1} at end")
    print(table(rows, ("what", "value", "notes")))


if __name__ == "__main__":
    main()
