"""Linear vs nonlinear env in mild von Karman turbulence: root-load RMS on the same seeds
(issue 15; docs/verification.md item 33).

Run from the repository root: ``python docs/linear/turbulence_rms.py [--seeds 0 1 2 3 4]
[--duration 20]`` (each nonlinear episode is stored in ``docs/linear/runs/`` as soon as it is
flown, so an interrupted run resumes). Writes ``docs/linear/turbulence_rms.json``;
``--trajectory SEED ...`` instead writes ``docs/linear/turbulence_track.json``: the linear
model driven by the gust along the nonlinear aircraft's own track (see
:func:`trajectory_check`).

Both envs: ``gym.make("gustenv/HALE-v0", turbulence="vonkarman", case="mild",
duration=...)``, ``fidelity="nonlinear"`` (FSI tolerance 1e-4, the env's) and ``"linear"``,
``turbulence_pool=None`` (every seed its own realisation), reset with the same seed (the
same realisation in both), zero action. Compared: the RMS
of the root OOP and torsion deviations from trim (both wings pooled) and the relative RMS
difference of the OOP histories.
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


def episode(fidelity: str, seed: int, duration: float) -> np.ndarray:
    """Root-load deviations (n, 2, 3) [N m] of a zero-action episode."""
    import gymnasium as gym

    import gustenv  # noqa: F401

    env = gym.make("gustenv/HALE-v0", turbulence="vonkarman", case="mild", duration=duration,
                   fidelity=fidelity, turbulence_pool=None)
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
    from gustenv.linear.channels import GUST_INPUTS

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
    rows = [GUST_INPUTS.index(g) for g in lin.gusts]
    lead = lin.info["lead_distance"] * axes[0]
    oop, own = [], []
    a = np.zeros(env.action_space.shape, np.float32)
    for k in range(len(track) - 1):
        g = axes[rows] @ (wind.velocity((track[k, :3] + lead)[None], k * lin.dt)[0] - w0)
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
    args = p.parse_args()
    if args.trajectory:
        out = {str(s): trajectory_check(s, args.duration) for s in args.trajectory}
        (HERE / "turbulence_track.json").write_text(json.dumps(out, indent=2))
        print(json.dumps(out, indent=2))
        return 0
    res = {"duration": args.duration, "seeds": {}}
    for seed in args.seeds:
        path = RUNS / f"env_vk_mild_{seed}_{args.duration:g}s.npy"
        if path.exists():
            nl = np.load(path)
        else:
            nl = episode("nonlinear", seed, args.duration)
            RUNS.mkdir(exist_ok=True)
            np.save(path, nl)
        lin = episode("linear", seed, args.duration)
        n = min(len(nl), len(lin))
        nl, lin = nl[:n], lin[:n]

        def rms(x):
            return float(np.sqrt(np.mean(x ** 2)))

        row = {"steps": n,
               "oop_rms_nonlinear": rms(nl[..., 1]), "oop_rms_linear": rms(lin[..., 1]),
               "torsion_rms_nonlinear": rms(nl[..., 0]), "torsion_rms_linear": rms(lin[..., 0]),
               "oop_history_rel_rms_error": rms(lin[..., 1] - nl[..., 1]) / rms(nl[..., 1])}
        row["oop_rms_ratio"] = row["oop_rms_linear"] / row["oop_rms_nonlinear"]
        row["torsion_rms_ratio"] = row["torsion_rms_linear"] / row["torsion_rms_nonlinear"]
        res["seeds"][str(seed)] = row
        print(seed, json.dumps(row), flush=True)
        res["seeds"][str(seed)]["analysis"] = analyse(seed, nl, args.duration)
    ratios = [r["oop_rms_ratio"] for r in res["seeds"].values()]
    res["oop_rms_ratio_range"] = [min(ratios), max(ratios)]
    (HERE / "turbulence_rms.json").write_text(json.dumps(res, indent=2))
    print(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
