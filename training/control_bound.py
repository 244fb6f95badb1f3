"""What the actuators can do at best: the clairvoyant OOP-torsion Pareto front on the linear model.

    python training/control_bound.py HALE-VK-regular [--seeds 1000,1001] [-o bound.json]

For one episode seed of a task on the linear env (``fidelity="linear"``), every root-load and
altitude history is affine in the agent's action sequence ``u`` (600 steps x 3 channels):
``y(u) = y0 + T u``, with ``y0`` the open-loop history and ``T`` the block-Toeplitz matrix of
the env's responses to a one-step action pulse in each channel (actuator lag included; the
pulses are small, so the rate limit does not bind). The clairvoyant optimum — the whole gust
history known in advance, no causality — minimises, for a torsion weight lambda,

    J = |oop|^2 / |oop0|^2 + lambda |torsion|^2 / |torsion0|^2 + mu |altitude / 2 m|^2 / n
        + rho |Delta u / Delta u_max|^2 / n + alpha |u|^2 / n

(sums over samples and wings, RMS as in :mod:`gustenv.benchmark.metrics`; ``Delta u_max`` the
rate limit over one agent step), a linear least-squares problem. Sweeping lambda traces a front
of OOP RMS change against torsion RMS change: with the actuator limits as penalties it is an
estimate of what the actuators allow, not a strict bound (the script prints what the optimum
asks of them: peak |u| <= 1 and peak increment / rate limit <= 1 are the real limits). The
env's reward terms are not involved.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import scipy.linalg as sla


class Sequence:
    """Play a fixed action sequence (one row per agent step) as a benchmark controller."""

    def __init__(self, actions):
        self.actions = np.asarray(actions, dtype=np.float64)
        self.k = 0

    def __call__(self, env, obs):
        a = self.actions[env.steps] if env.steps < len(self.actions) else 0.0 * self.actions[0]
        return np.asarray(a, dtype=np.float32)


class OnTop(Sequence):
    """A fixed action sequence added to a baseline's command (``combine``, scale 1)."""

    def __init__(self, actions, base):
        super().__init__(actions)
        self.base = base

    def __call__(self, env, obs):
        from gustenv.benchmark.policies import combine

        return combine(self.base(env, obs), super().__call__(env, obs), 1.0)


def histories(env, seed, actions, base=None):
    """Stacked (OOP both wings, torsion both wings, altitude) histories of one flight (the
    actions added to ``base``'s when given)."""
    from gustenv.benchmark.leaderboard import fly_episode

    h = fly_episode(env, Sequence(actions) if base is None else OnTop(actions, base), seed)
    if h.termination_reason:
        raise RuntimeError(f"seed {seed}: the flight ended by {h.termination_reason}")
    return h.loads[:, :, 1], h.loads[:, :, 0], h.altitude_error


def response_matrices(env, seed, n_steps, eps=1e-3, base=None):
    """``y0`` and the Toeplitz matrices ``T`` of OOP, torsion and altitude of one seed (around
    the closed loop of ``base`` when given: linear while its command does not saturate)."""
    k = env.action_space.shape[0]
    zero = np.zeros((n_steps, k))
    y0 = histories(env, seed, zero, base)
    n = len(y0[2])
    Ts = [np.zeros((y.size, n_steps * k)) for y in y0]
    for j in range(k):
        pulse = zero.copy()
        pulse[0, j] = eps
        y = histories(env, seed, pulse, base)
        for t_mat, yj, yb in zip(Ts, y, y0):
            h = (yj - yb) / eps                      # (n,) or (n, 2) impulse response
            h = h.reshape(n, -1)
            for m in range(n_steps):                  # action at step m acts from sample m+1
                rows = slice(m * h.shape[1], None)
                t_mat[rows, m * k + j] = h[:n - m].ravel()
    return [y.ravel() for y in y0], Ts


def rows(y0, Ts, phi, step_max, lam, mu=1.0, rho=1.0, alpha=1.0):
    """The least-squares rows (A, b) of one seed's cost in the unknowns ``x``, u = Phi x.

    ``phi`` None: the unknowns are the action sequence itself (Phi = I). Terms: OOP and
    torsion RMS over their open-loop values (torsion weighted by ``lam``), altitude ``mu``,
    per-step increments over the rate limit ``rho``, deflections ``alpha`` (each over n).
    """
    (o0, t0, z0), (To, Tt, Tz) = y0, Ts
    no, nt, nz = np.linalg.norm(o0), np.linalg.norm(t0), len(z0)
    n_u = To.shape[1]
    k = len(step_max)
    n_steps = n_u // k
    diff = np.kron(np.eye(n_steps) - np.eye(n_steps, k=-1), np.diag(1.0 / np.asarray(step_max)))
    m = (lambda M: M) if phi is None else (lambda M: M @ phi)
    eye = np.eye(n_u) if phi is None else phi
    A = np.vstack([m(To) / no, np.sqrt(lam) * m(Tt) / nt, np.sqrt(mu / nz) * m(Tz) / 2.0,
                   np.sqrt(rho / n_steps) * m(diff), np.sqrt(alpha / n_steps) * eye])
    b = -np.concatenate([o0 / no, np.sqrt(lam) * t0 / nt, np.sqrt(mu / nz) * z0 / 2.0,
                         np.zeros(2 * n_u)])
    return A, b


def pareto(y0, Ts, lambdas, step_max, mu=1.0, rho=1.0, alpha=1.0):
    """The clairvoyant optimum for each torsion weight ``lambda`` (list of dict).

    The actuators' limits enter as penalties (one linear least-squares solve per lambda,
    ``scipy.linalg.lstsq``): ``rho |Delta u / step_max|^2 / n`` on the per-step increments at
    the rate limit and ``alpha |u|^2 / n`` on the deflections; what the optimum then asks of
    the actuators (peak |u| and peak increment over the rate limit) is reported, not imposed.
    """
    (o0, t0, z0), (To, Tt, Tz) = y0, Ts
    no, nt = np.linalg.norm(o0), np.linalg.norm(t0)
    out = []
    for lam in lambdas:
        A, b = rows(y0, Ts, None, step_max, lam, mu, rho, alpha)
        u = sla.lstsq(A, b, lapack_driver="gelsy")[0]
        o, t, z = o0 + To @ u, t0 + Tt @ u, z0 + Tz @ u
        out.append({"lambda": float(lam), "oop_change_pct": 100 * (np.linalg.norm(o) / no - 1),
                    "torsion_change_pct": 100 * (np.linalg.norm(t) / nt - 1),
                    "max_altitude_deviation": float(np.abs(z).max()),
                    "u_peak": float(np.abs(u).max()), "u": u})
    return out


def main(argv=None) -> int:
    from gustenv.benchmark import get_task

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("task")
    p.add_argument("--seeds", default="1000,1001,1002,1003", help="train seeds to average")
    p.add_argument("--duration", type=float, default=10.0,
                   help="episode length [s] (the unknowns grow as its square)")
    p.add_argument("-o", "--output", default=None, help="JSON of the front")
    args = p.parse_args(argv)
    task = get_task(args.task)
    env = task.make_env(args.duration, fidelity="linear")
    n_steps = env.max_steps
    rate = np.array([env.rate[c] for c in env.channels]) * task.control_dt
    auth = np.array([env.authority[c] for c in env.channels])
    step_max = rate / auth               # action units per agent step at the rate limit
    lambdas = np.geomspace(0.03, 30.0, 7)
    rows = {lam: [] for lam in lambdas}
    for seed in (int(s) for s in args.seeds.split(",")):
        y0, Ts = response_matrices(env, seed, n_steps)
        for r in pareto(y0, Ts, lambdas, step_max):
            u = r.pop("u").reshape(n_steps, -1)
            step = np.abs(np.diff(u, axis=0)) * auth
            r["rate_ratio_peak"] = float((step / rate).max())
            rows[r["lambda"]].append(r)
    front = []
    print(f"{task.name}, linear model, seeds {args.seeds}: clairvoyant optimum (mean over seeds)")
    print(f"{'lambda':>8} {'dOOP %':>8} {'dtorsion %':>11} {'max |dz| m':>11} {'|u| peak':>9} "
          f"{'rate/limit':>11}")
    for lam, rs in rows.items():
        m = {k: float(np.mean([r[k] for r in rs])) for k in rs[0]}
        m["u_peak"] = max(r["u_peak"] for r in rs)
        m["rate_ratio_peak"] = max(r["rate_ratio_peak"] for r in rs)
        front.append(m)
        print(f"{lam:8.3g} {m['oop_change_pct']:8.1f} {m['torsion_change_pct']:11.1f} "
              f"{m['max_altitude_deviation']:11.2f} {m['u_peak']:9.2f} "
              f"{m['rate_ratio_peak']:11.2f}")
    ok = [m for m in front if m["torsion_change_pct"] <= 0.0]
    best = min(ok, key=lambda m: m["oop_change_pct"]) if ok else None
    if best:
        print(f"largest OOP cut at no torsion increase: {best['oop_change_pct']:.1f} % "
              f"(lambda {best['lambda']:.3g})")
    if args.output:
        Path(args.output).write_text(json.dumps({"task": task.name, "seeds": args.seeds,
                                                 "front": front}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
