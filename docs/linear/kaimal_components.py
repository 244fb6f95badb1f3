"""Which gust components and motions make the root loads in Kaimal turbulence: nonlinear vs
linear flexible HALE (issue 15; docs/linear/README.md "Kaimal").

Run from the repository root: ``python docs/linear/kaimal_components.py [--seeds 0]
[--duration 10]`` (~5 CPU-s per nonlinear flight, four per seed). Writes
``docs/linear/kaimal_components.json``.

The episode's field, start and heading of ``gym.make("gustenv/HALE-v0", turbulence="kaimal",
case="severe", fidelity="linear")`` reset with the seed; the nonlinear ``Simulation`` (FSI
tolerance 1e-4, the env's) and ``LinearModel.simulate`` fly it with the turbulent part of
some components kept (the mean wind at the start point always): all, without v, u only, and
w only. Compared: RMS of the root OOP (both wings) and of its antisymmetric part
(right - left) / 2, roll angle RMS and the largest cross-track deviation.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

KEEP = {"all": (1, 1, 1), "no_v": (1, 0, 1), "u_only": (1, 0, 0), "w_only": (0, 0, 1)}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    p.add_argument("--duration", type=float, default=10.0)
    args = p.parse_args()
    import gymnasium as gym

    import gustenv  # noqa: F401
    from gustenv.sim import Simulation
    from gustenv.wind import WindField

    class Masked(WindField):
        """``w0 + keep * (field - w0)``: the field with some turbulent components removed."""

        def __init__(self, field, keep, w0):
            self.field, self.keep, self.w0 = field, np.asarray(keep, float), w0

        def velocity(self, points, t=0.0):
            return self.w0 + (self.field.velocity(points, t) - self.w0) * self.keep

    def rms(a):
        return float(np.sqrt(np.mean(np.asarray(a) ** 2)))

    out = {"duration": args.duration, "seeds": {}}
    for seed in args.seeds:
        env = gym.make("gustenv/HALE-v0", turbulence="kaimal", case="severe",
                       duration=args.duration, fidelity="linear", turbulence_pool=None)
        u = env.unwrapped
        env.reset(seed=seed)
        lin, n = u.linear, int(round(args.duration / u.dt))
        i = lin.output_index
        rows = {}
        for name, keep in KEEP.items():
            field = Masked(u.wind, keep, u._w0)
            c0 = time.process_time()
            sim = Simulation(u.model, field, dt=u.dt, airspeed=u.airspeed,
                             position=tuple(u._pos0), heading=u.heading0,
                             wake_panels=u.wake_panels, trim_result=u.trim, fsi_tol=1e-4,
                             rate_limits=False)
            ref = u.trim.root_loads()
            loads, roll, cross = [], [], []
            for _ in range(n):
                loads.append(sim.step().root_loads - ref)
                fs = sim.flight_state()
                roll.append(fs["roll"])
                cross.append((fs["position"] - u._pos0) @ u._axes[1])
            loads = np.array(loads)
            y = lin.simulate(field, n * u.dt, position=u._pos0, heading=u.heading0)["y"][1:]
            rows[name] = {
                "oop_rms_nonlinear": rms(loads[:, :, 1]),
                "oop_rms_linear": rms(y[:, [i["oop_right"], i["oop_left"]]]),
                "antisymmetric_oop_rms_nonlinear": rms(0.5 * (loads[:, 0, 1] - loads[:, 1, 1])),
                "antisymmetric_oop_rms_linear": rms(0.5 * (y[:, i["oop_right"]] -
                                                           y[:, i["oop_left"]])),
                "roll_rms_nonlinear": rms(roll), "roll_rms_linear": rms(y[:, i["roll"]]),
                "cross_track_max_nonlinear": float(np.abs(cross).max()),
                "cross_track_max_linear": float(np.abs(y[:, i["cross_track"]]).max()),
                "nonlinear_cpu_s": time.process_time() - c0}
            print(seed, name, json.dumps({k: round(v, 3) for k, v in rows[name].items()}),
                  flush=True)
        out["seeds"][str(seed)] = rows
    (HERE / "kaimal_components.json").write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
