"""Learning curve of a training run: training-episode returns and validation returns.

    python training/plot_learning.py runs/HALE-VK-regular/sac [-o curve.png]

Reads ``*monitor.csv`` (SB3 Monitor, one per parallel env: one row per training episode, ``r``
return, ``l`` length, ``t`` wall time at its end)
and ``evaluations.npz`` (EvalCallback: validation returns per evaluation).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

__all__ = ["plot_learning_curve"]


def plot_learning_curve(run: Path, png: Path, title: str = "") -> Path:
    """Write the learning-curve PNG of the run folder ``run``; returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = Path(run)
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    parts = [np.genfromtxt(m, delimiter=",", names=True, skip_header=1, usecols=(0, 1, 2),
                           ndmin=1) for m in sorted(run.glob("*monitor.csv"))]
    parts = [d for d in parts if d.size]
    if parts:     # one file per parallel env: episodes in the order they ended
        data = np.concatenate(parts)
        data = data[np.argsort(data["t"], kind="stable")]
        if data.size:
            steps = np.cumsum(data["l"])
            ax.plot(steps, data["r"], ".", alpha=0.5, label="training episodes (train seeds)")
    ev = run / "evaluations.npz"
    if ev.exists():
        e = np.load(ev)
        r = e["results"]
        ax.errorbar(e["timesteps"], r.mean(axis=1), yerr=r.std(axis=1), fmt="o-",
                    label="validation seeds (deterministic)")
    ax.set_xlabel("agent steps")
    ax.set_ylabel("episode return")
    ax.set_title(title or run.name)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    return Path(png)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run")
    p.add_argument("-o", "--output", default=None)
    args = p.parse_args(argv)
    out = plot_learning_curve(Path(args.run), Path(args.output or Path(args.run) /
                                                   "learning_curve.png"))
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
