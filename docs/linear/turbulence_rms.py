"""Linear vs nonlinear env in turbulence: root-load RMS on the same seeds (issue 15;
docs/verification.md items 33 and 39).

Run from the repository root: ``python docs/linear/turbulence_rms.py [--seeds 0 1 2 3 4]
[--duration 20] [--turbulence vonkarman --case mild] [--stations 3 1]`` (each nonlinear
episode is stored in ``docs/linear/runs/`` as soon as it is flown, so an interrupted run
resumes). Writes ``docs/linear/turbulence_rms.json`` (mild von Karman) or
``docs/linear/turbulence_rms_<turbulence>_<case>.json``; ``--stations`` adds the linear envs
of models with those numbers of spanwise gust stations (``linear_options``) beside the
default one;
``--trajectory SEED ...`` instead writes ``docs/linear/turbulence_track.json``: the linear
model driven by the gust along the nonlinear aircraft's own track (see
:func:`trajectory_check`).

Both envs: ``gym.make("gustenv/HALE-v0", turbulence=..., case=..., duration=...)``,
``fidelity="nonlinear"`` (FSI tolerance 1e-4, the env's) and ``"linear"``,
``turbulence_pool=None`` (every seed its own realisation), reset with the same seed (the
same realisation in both), zero action. Compared: the RMS of the root OOP and torsion
deviations from trim (both wings pooled), of the antisymmetric OOP (right - left) / 2 (the
rolling load a spanwise-varying field makes), and the relative RMS difference of the OOP
histories.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RUNS = HERE / "runs"


def episode(fidelity: str, seed: int, duration: float, turbulence: str = "vonkarman",
            case: str = "mild", stations: int | None = None) -> np.ndarray:
    """Root-load deviations (n, 2, 3) [N m] of a zero-action episode."""
    import gymnasium as gym

    import gustenv  # noqa: F401

    extra = {} if stations is None else {"linear_options": {"gust_stations": stations}}
    env = gym.make("gustenv/HALE-v0", turbulence=turbulence, case=case, duration=duration,
                   fidelity=fidelity, turbulence_pool=None, **extra)
    u = env.unwrapped
    env.reset(seed=seed)
    a = np.zeros(env.action_space.shape, np.float32)
    out = []
    t0, c0 = time.perf_counter(), time.process_time()
    while True:
        *_, term, trunc, info = env.step(a)
        out.append(info["root_loads"] - u._trim_loads)
        if term or trunc:
            break
    print(f"{fidelity} seed {seed} (realisation {info['turbulence_seed']}): {len(out)} steps, {time.perf_counter() - t0:.1f} s wall, "
          f"{time.process_time() - c0:.1f} CPU-s, end: {info['termination_reason'] or info['truncation_reason']}",
          flush=True)
    return np.array(out)


def analyse(seed: int, nl: np.ndarray, duration: float) -> dict:
    """Where the OOP-history difference of ``seed`` lies: the right-wing OOP of the env's
    linear model (``LinearModel.simulate`` through the episode's field) without each gust
    input, the share of the difference below 0.2 Hz, and the difference with the linear
    history shifted by -8 ... 8 steps."""
    import gymnasium as gym
    from scipy.signal import butter, filtfilt

    import gustenv  # noqa: F401
    from gustenv.linear import LinearModel

    env = gym.make("gustenv/HALE-v0", turbulence="vonkarman", case="mild", duration=duration,
                   fidelity="linear", turbulence_pool=None)
    u = env.unwrapped
    env.reset(seed=seed)
    lin = u.linear
    x = nl[:, 0, 1]

    def rms(a):
        return float(np.sqrt(np.mean(a ** 2)))

    def oop(without=()):
        B = lin.B.copy()
        for k in without:
            B[:, lin.input_index[k]] = 0.0
        m = LinearModel(lin.A, B, lin.C, lin.D, lin.dt, lin.inputs, lin.outputs, lin.info)
        y = m.simulate(u.wind, len(x) * lin.dt, position=u._pos0, heading=u.heading0)["y"]
        return y[1:, lin.output_index["oop_right"]]

    full = oop()
    out = {"rel_rms_difference": rms(full - x) / rms(x)}
    for g in lin.gusts:
        out[f"without_{g}"] = rms(oop((g,)) - x) / rms(x)
    b, a = butter(2, 0.2, fs=1.0 / lin.dt)
    out["share_below_0.2Hz"] = rms(filtfilt(b, a, full - x)) / rms(full - x)
    shifts = {}
    for lag in range(-8, 9, 2):
        d = full[lag:] - x[:len(x) - lag] if lag >= 0 else full[:lag] - x[-lag:]
        shifts[str(lag)] = rms(d) / rms(x)
    out["shifted_linear_by_steps"] = shifts
    return out


def trajectory_check(seed: int, duration: float) -> dict:
    """The OOP-history difference of ``seed`` when the linear model takes its gust along the
    *nonlinear* aircraft's track (lead point ahead of the nonlinear reference point) instead
    of its own: separates the gust seen (the track) from the model's response to it.
    Returns the relative RMS differences and the along-track offset of the two tracks [m]."""
    import gymnasium as gym

    import gustenv  # noqa: F401
    path = RUNS / f"env_vk_mild_{seed}_{duration:g}s_track.npy"
    nl_env = gym.make("gustenv/HALE-v0", turbulence="vonkarman", case="mild",
                      duration=duration, turbulence_pool=None)
    nu = nl_env.unwrapped
    nl_env.reset(seed=seed)
    if path.exists():
        track = np.load(path)
    else:
        a = np.zeros(nl_env.action_space.shape, np.float32)
        track = [np.concatenate([nu.sim.flight_state()["position"], [0.0]])]
        while True:
            *_, term, trunc, info = nl_env.step(a)
            track.append(np.concatenate([nu.sim.flight_state()["position"],
                                         [info["root_loads"][0, 1] - nu._trim_loads[0, 1]]]))
            if term or trunc:
                break
        track = np.array(track)
        np.save(path, track)
    env = gym.make("gustenv/HALE-v0", turbulence="vonkarman", case="mild", duration=duration,
                   fidelity="linear", turbulence_pool=None)
    u = env.unwrapped
    env.reset(seed=seed)
    lin = u.linear
    lin.reset()
    wind, w0, axes = u.wind, u._w0, u._axes
    line = lin.gust_line @ axes
    oop, own = [], []
    a = np.zeros(env.action_space.shape, np.float32)
    for k in range(len(track) - 1):
        g = (wind.velocity(track[k, :3] + line, k * lin.dt) - w0) @ axes.T
        oop.append(lin.step(None, g)[lin.output_index["oop_right"]])
        env.step(a)
        own.append(u._reference_position())
    oop, own, x = np.array(oop), np.array(own), track[1:, 3]

    def rms(v):
        return float(np.sqrt(np.mean(v ** 2)))

    along = (own - track[1:, :3]) @ axes[0]
    return {"rel_rms_difference_nonlinear_track": rms(oop - x) / rms(x),
            "along_track_offset_max_m": float(np.abs(along).max()),
            "along_track_offset_end_m": float(along[-1])}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    p.add_argument("--duration", type=float, default=20.0)
    p.add_argument("--trajectory", type=int, nargs="*", default=[],
                   help="seeds for the gust-along-the-nonlinear-track check")
    p.add_argument("--turbulence", default="vonkarman")
    p.add_argument("--case", default="mild")
    p.add_argument("--stations", type=int, nargs="*", default=[],
                   help="also the linear models with these numbers of gust stations")
    p.add_argument("--no-analysis", action="store_true")
    args = p.parse_args()
    default = (args.turbulence, args.case) == ("vonkarman", "mild")
    tag = "vk_mild" if default else f"{args.turbulence}_{args.case}"
    if args.trajectory:
        out = {str(s): trajectory_check(s, args.duration) for s in args.trajectory}
        (HERE / "turbulence_track.json").write_text(json.dumps(out, indent=2))
        print(json.dumps(out, indent=2))
        return 0
    res = {"duration": args.duration, "turbulence": args.turbulence, "case": args.case,
           "seeds": {}}

    def rms(x):
        return float(np.sqrt(np.mean(x ** 2)))

    for seed in args.seeds:
        path = RUNS / f"env_{tag}_{seed}_{args.duration:g}s.npy"
        if path.exists():
            nl = np.load(path)
        else:
            nl = episode("nonlinear", seed, args.duration, args.turbulence, args.case)
            RUNS.mkdir(exist_ok=True)
            np.save(path, nl)
        row = {"oop_rms_nonlinear": rms(nl[..., 1]), "torsion_rms_nonlinear": rms(nl[..., 0]),
               "antisymmetric_oop_rms_nonlinear": rms(0.5 * (nl[:, 0, 1] - nl[:, 1, 1]))}
        for k in [None] + list(args.stations):
            lin = episode("linear", seed, args.duration, args.turbulence, args.case, k)
            n = min(len(nl), len(lin))
            a, b = nl[:n], lin[:n]
            sfx = "" if k is None else f"_{k}_stations"
            row.update({f"steps{sfx}": n, f"oop_rms_linear{sfx}": rms(b[..., 1]),
                        f"torsion_rms_linear{sfx}": rms(b[..., 0]),
                        f"antisymmetric_oop_rms_linear{sfx}": rms(0.5 * (b[:, 0, 1] -
                                                                         b[:, 1, 1])),
                        f"oop_history_rel_rms_error{sfx}": rms(b[..., 1] - a[..., 1]) /
                        rms(a[..., 1])})
            row[f"oop_rms_ratio{sfx}"] = row[f"oop_rms_linear{sfx}"] / rms(a[..., 1])
            row[f"torsion_rms_ratio{sfx}"] = row[f"torsion_rms_linear{sfx}"] / rms(a[..., 0])
            row[f"antisymmetric_oop_rms_ratio{sfx}"] = \
                row[f"antisymmetric_oop_rms_linear{sfx}"] / \
                rms(0.5 * (a[:, 0, 1] - a[:, 1, 1]))
        res["seeds"][str(seed)] = row
        print(seed, json.dumps(row), flush=True)
        if not args.no_analysis:
            res["seeds"][str(seed)]["analysis"] = analyse(seed, nl, args.duration)
    ratios = [r["oop_rms_ratio"] for r in res["seeds"].values()]
    res["oop_rms_ratio_range"] = [min(ratios), max(ratios)]
    name = "turbulence_rms.json" if default else f"turbulence_rms_{tag}.json"
    (HERE / name).write_text(json.dumps(res, indent=2))
    print(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
