"""What a causal controller can do with the preview: the best linear preview filter (linear model).

    python training/preview_bound.py HALE-VK-regular [--fit-seeds 1000,...] [--test-seeds 5001,...]
        [--lags 1,5,20,40] [--components w] [--base load_feedback] [-o preview_bound.json]

``control_bound.py`` knows the whole gust history in advance. A policy knows only what it has
observed: the preview samples (u, v, w at 10, 20, 40 m ahead) now and, with an observation
history, in the past. On the linear env the root loads are affine in the action sequence,
``y = y0 + T u`` (``control_bound.response_matrices``), and the previewed wind does not depend on
the actions, so the best *causal linear feed-forward* ``u_j(m) = sum_l F_j[l] . p(m - l)``
(``p`` the preview entries in observation units, lags ``l = 0 .. L-1``, zero before the start)
is again a linear least-squares problem in the filter taps ``F``: fitted on train seeds,
scored on held-out seeds. Same cost as ``control_bound.py`` (OOP, torsion with weight lambda,
altitude, rate and deflection penalties). The OOP / torsion change on the held-out seeds for
each history length L says how much of the clairvoyant front a causal controller that uses
the preview can reach, and how much the preview's history is worth (L = 1: the current
preview only, what a memoryless policy sees of the gust). With ``--base`` the filter is a
residual added to a baseline's command and ``T`` is taken around that closed loop: what a
linear residual policy with the preview history can add to the tuned load feedback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import scipy.linalg as sla

sys.path.insert(0, str(Path(__file__).resolve().parent))

from control_bound import Sequence, response_matrices, rows  # noqa: E402


def preview_history(env, seed, n_steps, components="uvw") -> np.ndarray:
    """The open-loop preview entries (observation units) of each agent step, (n_steps, n_p)."""
    from gustenv.benchmark.leaderboard import fly_episode

    idx = [i for i, e in enumerate(env.observation_entries)
           if e.group == "preview" and e.name.split("_")[1] in components]
    rows = []

    class Recorder(Sequence):
        def __call__(self, env, obs):
            rows.append(np.asarray(obs, dtype=np.float64)[idx])
            return super().__call__(env, obs)

    fly_episode(env, Recorder(np.zeros((n_steps, env.action_space.shape[0]))), seed)
    return np.array(rows[:n_steps])


def filter_basis(p: np.ndarray, lags: int, k: int) -> np.ndarray:
    """``Phi`` with ``u = Phi F``: u stacked (step, channel), F stacked (channel, lag, entry)."""
    n, n_p = p.shape
    lagged = np.zeros((n, lags * n_p))
    for ell in range(lags):
        lagged[ell:, ell * n_p:(ell + 1) * n_p] = p[:n - ell]
    return np.kron(lagged, np.eye(k)).reshape(n * k, lags * n_p, k).transpose(0, 2, 1) \
        .reshape(n * k, k * lags * n_p)


def score(y0, Ts, u, ref):
    """OOP and torsion RMS change [%] of the action sequence ``u`` against the open-loop
    norms ``ref`` = (|oop|, |torsion|), and its peak |u|."""
    (o0, t0, _), (To, Tt, _) = y0, Ts
    return (100 * (np.linalg.norm(o0 + To @ u) / ref[0] - 1),
            100 * (np.linalg.norm(t0 + Tt @ u) / ref[1] - 1), float(np.abs(u).max()))


def open_loop_norms(env, seed, n_steps) -> tuple:
    """|oop| and |torsion| of the open-loop flight (the reference of the % changes)."""
    from control_bound import histories

    o, t, _ = histories(env, seed, np.zeros((n_steps, env.action_space.shape[0])))
    return np.linalg.norm(o), np.linalg.norm(t)


def main(argv=None) -> int:
    from gustenv.benchmark import get_task, make_baseline

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("task")
    p.add_argument("--fit-seeds", default="1000,1001,1002,1003,1004,1005")
    p.add_argument("--test-seeds", default="5001,5002,5003,5004")
    p.add_argument("--lags", default="1,5,20,40", help="history lengths L (agent steps)")
    p.add_argument("--lambdas", default="0.1,0.3,1,3", help="torsion weights")
    p.add_argument("--duration", type=float, default=10.0, help="episode length [s]")
    p.add_argument("--components", default="uvw", help="preview wind components used")
    p.add_argument("--base", default=None, help="a baseline the filter is added to "
                   "(tuned gains), e.g. load_feedback")
    p.add_argument("-o", "--output", default=None, help="JSON of the results")
    args = p.parse_args(argv)
    task = get_task(args.task)
    env = task.make_env(args.duration, fidelity="linear")
    n_steps, k = env.max_steps, env.action_space.shape[0]
    rate = np.array([env.rate[c] for c in env.channels]) * task.control_dt
    auth = np.array([env.authority[c] for c in env.channels])
    step_max = rate / auth
    base = make_baseline(args.base, task) if args.base else None
    data = {}
    for split, seeds in (("fit", args.fit_seeds), ("test", args.test_seeds)):
        data[split] = [(response_matrices(env, s, n_steps, base=base),
                        preview_history(env, s, n_steps, args.components),
                        open_loop_norms(env, s, n_steps))
                       for s in (int(v) for v in seeds.split(","))]
    out = []
    print(f"{task.name}, linear model, causal linear preview filter ({args.components}) on "
          f"{args.base or 'open loop'}: fit on {args.fit_seeds}, scored on {args.test_seeds} "
          f"({args.duration:g} s); changes against open loop")
    print(f"{'L':>4} {'lambda':>7} {'dOOP % fit':>11} {'dOOP % test':>12} "
          f"{'dtorsion % test':>16} {'|u| peak':>9}")
    ref = [score(*rt, np.zeros(n_steps * k), r)[:2] for rt, _, r in data["test"]]
    print(f"{args.base or 'open loop'} alone on the test seeds: dOOP {np.mean(ref, axis=0)[0]:.1f} "
          f"%, dtorsion {np.mean(ref, axis=0)[1]:.1f} %")
    for lags in (int(v) for v in args.lags.split(",")):
        for lam in (float(v) for v in args.lambdas.split(",")):
            blocks = [rows(*rt, filter_basis(pv, lags, k), step_max, lam)
                      for rt, pv, _ in data["fit"]]
            taps = sla.lstsq(np.vstack([a for a, _ in blocks]),
                             np.concatenate([b for _, b in blocks]), lapack_driver="gelsy")[0]
            res = {}
            for split in ("fit", "test"):
                s = [score(*rt, filter_basis(pv, lags, k) @ taps, ref)
                     for rt, pv, ref in data[split]]
                res[split] = np.mean(s, axis=0).tolist()
                res[split][2] = max(v[2] for v in s)
            out.append({"lags": lags, "lambda": lam, "oop_change_pct_fit": res["fit"][0],
                        "oop_change_pct": res["test"][0], "torsion_change_pct": res["test"][1],
                        "u_peak": res["test"][2]})
            print(f"{lags:4d} {lam:7.3g} {res['fit'][0]:11.1f} {res['test'][0]:12.1f} "
                  f"{res['test'][1]:16.1f} {res['test'][2]:9.2f}")
    if args.output:
        Path(args.output).write_text(json.dumps({
            "task": task.name, "base": args.base, "components": args.components,
            "fit_seeds": args.fit_seeds, "test_seeds": args.test_seeds,
            "duration": args.duration, "results": out}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
