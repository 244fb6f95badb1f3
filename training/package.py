"""Copy a finished (or checkpointed) training run into ``training/policies/<task>/<algo>/``.

    python training/package.py runs/HALE-VK-regular/sac [--commit 7a6ece9] [--last]
        [--checkpoint N] [--dest DIR] [--label LABEL]

Ships ``model.zip`` (the best validation model, or the last one with ``--last``), its
``vecnormalize.pkl``, ``config.toml``, ``meta.json`` (algo, task, residual base and gains,
training commit, steps, wall time), ``learning_curve.png``, ``monitor.csv`` (training episodes)
and ``evaluations.csv`` (validation returns): what ``gustenv benchmark`` needs to fly it.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from plot_learning import plot_learning_curve  # noqa: E402
from train import load_config  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run")
    p.add_argument("--last", action="store_true", help="ship the last model, not the best")
    p.add_argument("--checkpoint", type=int, default=None,
                   help="ship checkpoints/model_<N>_steps (a run stopped before its end)")
    p.add_argument("--commit", default=None, help="commit the run was trained at")
    p.add_argument("--dest", default=None, help="default training/policies/<task>/<algo>")
    p.add_argument("--label", default=None,
                   help="leaderboard row label (default <algo>[-residual]:<task>)")
    args = p.parse_args(argv)
    run = Path(args.run)
    cfg = load_config(run / "config.toml")
    task, algo = cfg["task"]["name"], cfg["algo"]["name"]
    dest = Path(args.dest or Path(__file__).resolve().parent / "policies" / task / algo)
    dest.mkdir(parents=True, exist_ok=True)
    best = run / "best_model.zip"
    if args.checkpoint is not None:
        ck = run / "checkpoints"
        shutil.copy(ck / f"model_{args.checkpoint}_steps.zip", dest / "model.zip")
        shutil.copy(ck / f"model_vecnormalize_{args.checkpoint}_steps.pkl",
                    dest / "vecnormalize.pkl")
        which = f"checkpoint at {args.checkpoint} steps"
    elif best.exists() and (run / "best_vecnormalize.pkl").exists() and not args.last:
        shutil.copy(best, dest / "model.zip")
        shutil.copy(run / "best_vecnormalize.pkl", dest / "vecnormalize.pkl")
        which = "best validation return"
    else:
        shutil.copy(run / "model.zip", dest / "model.zip")
        shutil.copy(run / "vecnormalize.pkl", dest / "vecnormalize.pkl")
        which = "last"
    shutil.copy(run / "config.toml", dest / "config.toml")
    for f in run.glob("*monitor.csv"):     # one per parallel training env
        shutil.copy(f, dest / f.name)
    ev = run / "evaluations.npz"
    best_at = None
    if ev.exists():
        e = np.load(ev)
        best_at = int(e["timesteps"][int(np.argmax(e["results"].mean(axis=1)))])
        rows = ["timesteps,mean_return,std_return"] + [
            f"{t},{r.mean():.4f},{r.std():.4f}" for t, r in zip(e["timesteps"], e["results"])]
        (dest / "evaluations.csv").write_text("\n".join(rows) + "\n")
    summary = json.loads((run / "train_summary.json").read_text()) \
        if (run / "train_summary.json").exists() else {}
    residual = json.loads((run / "residual.json").read_text()) \
        if (run / "residual.json").exists() else cfg.get("residual")
    fidelity = cfg["task"].get("fidelity", "nonlinear")
    label = args.label or f"{algo}" + ("-residual" if residual else "") + f":{task}"
    meta = {"algo": algo, "task": task, "label": label,
            "residual": residual, "history": cfg.get("history"), "model": which,
            "commit": args.commit or summary.get("commit"),
            "timesteps": args.checkpoint or summary.get("timesteps"),
            "best_at_timesteps": best_at if which == "best validation return" else None,
            "fidelity": fidelity,
            "wall_s": summary.get("wall_s_total"), "cpu_s": summary.get("cpu_s_total"),
            "command": summary.get("command", f"python training/train.py "
                                              f"training/configs/{task}_{algo}.toml")}
    (dest / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    plot_learning_curve(run, dest / "learning_curve.png", title=f"{task} {algo.upper()}")
    print(f"{run} ({which} model) -> {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
