"""Train PPO or SAC (Stable-Baselines3) on a gustenv benchmark task from a TOML config.

    nice -n 10 python training/train.py training/configs/HALE-VK-regular_sac.toml [--resume]

Needs the ``[rl]`` extra. Episodes fly the task's train seeds (drawn at random); an
``EvalCallback`` flies the validation seeds every ``[eval] every`` agent steps (VecNormalize
statistics synced) and keeps the best model. The output folder gets ``config.toml``,
``monitor.csv`` (per training episode), ``progress.csv`` (SB3's logger), ``evaluations.npz``,
``checkpoints/`` (model, VecNormalize and, for SAC, the replay buffer), ``best_model.zip``,
``model.zip`` + ``vecnormalize.pkl`` (last), ``train_summary.json`` and ``learning_curve.png``.
Training stops at ``total_timesteps``, after ``max_wall_s`` seconds (or ``max_cpu_s`` CPU
seconds of this process) or on SIGTERM (``kill PID``:
it saves the model and statistics first); ``--resume`` continues from the newest checkpoint. ``package.py`` copies the best model into ``training/policies``.

Config sections: ``[task]`` name, fidelity ("nonlinear" default, or "linear": the task on the
linear model, for cheap pre-training); ``[algo]`` name ("ppo" | "sac"), total_timesteps,
max_wall_s, max_cpu_s, seed, torch_threads, n_envs; ``[residual]`` base (a baseline name) and scale, or omit for
a policy that outputs the whole action; ``[history]`` entries (observation names or groups),
length, stride: past samples appended to the policy's input (``ObservationHistory``);
``[env]`` extra ``HALEEnv`` keyword arguments of the training and validation envs (e.g.
``reward_weights``); ``[ppo]`` / ``[sac]`` SB3 keyword arguments (``net_arch`` and
``log_std_init`` go to ``policy_kwargs``); ``[eval]`` every, episodes;
``[output]`` directory, checkpoint_every.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import signal
import sys
import time
import tomllib
from pathlib import Path

SECTIONS = {"task", "algo", "residual", "history", "env", "ppo", "sac", "eval", "output"}
POLICY_KW = ("net_arch", "log_std_init")


def load_config(path) -> dict:
    """Read a TOML config and check its sections (ValueError naming an unknown one)."""
    with open(path, "rb") as f:
        cfg = tomllib.load(f)
    unknown = set(cfg) - SECTIONS
    if unknown:
        raise ValueError(f"{path}: unknown section(s) {sorted(unknown)}; valid: "
                         f"{sorted(SECTIONS)}")
    algo = cfg.get("algo", {}).get("name")
    if algo not in ("ppo", "sac"):
        raise ValueError(f"{path}: [algo] name must be 'ppo' or 'sac'; got {algo!r}")
    return cfg


def make_env(cfg: dict, split: str, out: Path | None, rng_seed: int = 0,
             n_seeds: int | None = None, append: bool = False):
    """The task's env on ``split`` seeds (the first ``n_seeds``), residual-wrapped as
    configured, Monitor-logged. Evaluation flies as many episodes as seeds, so every
    evaluation flies the same validation set."""
    from stable_baselines3.common.monitor import Monitor

    from gustenv.benchmark import (ObservationHistory, ResidualAction, SeedSchedule, get_task,
                                   make_baseline)

    task = get_task(cfg["task"]["name"])
    fidelity = cfg["task"].get("fidelity", "nonlinear")
    env = SeedSchedule(task.make_env(fidelity=fidelity, **cfg.get("env", {})),
                       task.seeds(split)[:n_seeds],
                       shuffle=split == "train", rng_seed=rng_seed)
    res = cfg.get("residual")
    if res:
        base = make_baseline(res["base"], task, res.get("gains"))
        env = ResidualAction(env, base, float(res["scale"]))
    hist = cfg.get("history")
    if hist:
        env = ObservationHistory(env, hist["entries"], int(hist["length"]),
                                 int(hist.get("stride", 1)))
    return Monitor(env, str(out) if out else None,
                   info_keywords=("termination_reason", "truncation_reason"),
                   override_existing=not append)


def _latest_checkpoint(folder: Path):
    found = []
    for p in folder.glob("model_*_steps.zip"):
        m = re.match(r"model_(\d+)_steps", p.stem)
        if m:
            found.append((int(m.group(1)), p))
    return max(found)[1] if found else None


def _env_factory(cfg, monitor: Path, rng_seed: int, append: bool):
    return lambda: make_env(cfg, "train", monitor, rng_seed, append=append)


def build(cfg: dict, out: Path, resume: bool, init_from: Path | None = None):
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    algo = cfg["algo"]
    torch.set_num_threads(int(algo.get("torch_threads", 1)))
    seed = int(algo.get("seed", 0))
    n_envs = int(algo.get("n_envs", 1))
    venv = DummyVecEnv([_env_factory(cfg, out / ("monitor.csv" if i == 0 else
                                                 f"monitor_{i}.monitor.csv"), seed + i, resume)
                        for i in range(n_envs)])
    n_eval = int(cfg.get("eval", {}).get("episodes", 2))
    eval_venv = DummyVecEnv([lambda: make_env(cfg, "validation", None, n_seeds=n_eval)])
    cls = {"ppo": PPO, "sac": SAC}[algo["name"]]
    ckpt = _latest_checkpoint(out / "checkpoints") if resume else None
    if ckpt is not None:
        steps = re.match(r"model_(\d+)_steps", ckpt.stem).group(1)
        venv = VecNormalize.load(str(out / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"),
                                 venv)
        model = cls.load(ckpt, env=venv, device="cpu")
        buf = out / "checkpoints" / f"model_replay_buffer_{steps}_steps.pkl"
        if algo["name"] == "sac" and buf.exists():
            model.load_replay_buffer(buf)
        print(f"resumed from {ckpt} ({model.num_timesteps} steps)")
    elif init_from is not None:     # fine-tune a trained policy (e.g. linear -> nonlinear)
        venv = VecNormalize.load(str(init_from / "vecnormalize.pkl"), venv)
        venv.training = True
        model = cls.load(init_from / "model.zip", env=venv, device="cpu",
                         **_overridable(cfg, algo["name"]))
        print(f"initialised from {init_from} ({model.num_timesteps} steps before)")
    else:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=float(
            cfg.get(algo["name"], {}).get("gamma", 0.99)))
        kw = dict(cfg.get(algo["name"], {}))
        pk = {k: kw.pop(k) for k in POLICY_KW if k in kw}
        model = cls("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, policy_kwargs=pk,
                    **kw)
    eval_venv = VecNormalize(eval_venv, norm_obs=True, norm_reward=False, training=False)
    return model, venv, eval_venv


def _overridable(cfg: dict, algo: str) -> dict:
    """The config's SB3 arguments that a loaded model may take anew (not the network)."""
    kw = {k: v for k, v in cfg.get(algo, {}).items() if k not in POLICY_KW}
    kw.pop("buffer_size", None)
    return kw


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("config")
    p.add_argument("-o", "--output", default=None, help="override [output] directory")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint")
    p.add_argument("--timesteps", type=int, default=None, help="override total_timesteps")
    p.add_argument("--max-wall-s", type=float, default=None, help="override max_wall_s")
    p.add_argument("--init-from", default=None,
                   help="start from the model.zip + vecnormalize.pkl of this run or policy "
                   "folder (fine-tuning, e.g. a linear-env pre-training on the nonlinear env)")
    args = p.parse_args(argv)
    try:
        from stable_baselines3.common.callbacks import (BaseCallback, CallbackList,
                                                        CheckpointCallback, EvalCallback)
        from stable_baselines3.common.logger import configure
    except ImportError as err:
        raise SystemExit(f"train.py needs the [rl] extra (stable-baselines3, torch): {err}")
    cfg = load_config(args.config)
    algo = cfg["algo"]
    out = Path(args.output or cfg.get("output", {}).get("directory",
                                                        f"runs/{cfg['task']['name']}"))
    out.mkdir(parents=True, exist_ok=True)
    if Path(args.config).resolve() != (out / "config.toml").resolve():
        shutil.copy(args.config, out / "config.toml")
    res = cfg.get("residual")
    if res and "gains" not in res:     # freeze the base's gains for the whole run
        from gustenv.benchmark import make_baseline

        frozen = out / "residual.json"
        if args.resume and frozen.exists():
            res["gains"] = json.loads(frozen.read_text())["gains"]
        else:
            res["gains"] = make_baseline(res["base"], cfg["task"]["name"]).gains
        frozen.write_text(json.dumps(res, indent=2))
    model, venv, eval_venv = build(cfg, out, args.resume,
                                   Path(args.init_from) if args.init_from else None)
    model.set_logger(configure(str(out), ["csv"]))
    total = int(args.timesteps or algo.get("total_timesteps", 50_000))
    max_wall = float(args.max_wall_s or algo.get("max_wall_s", 3600.0))
    max_cpu = float(algo.get("max_cpu_s", float("inf")))     # this run's CPU seconds
    ev = cfg.get("eval", {})
    t0, c0 = time.perf_counter(), time.process_time()

    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))   # kill PID: save, then exit

    class WallClock(BaseCallback):
        def _on_step(self) -> bool:
            return (not stop and time.perf_counter() - t0 < max_wall
                    and time.process_time() - c0 < max_cpu)

    class SaveStats(BaseCallback):
        """On a new best validation return, keep the VecNormalize statistics beside it."""

        def _on_step(self) -> bool:
            venv.save(str(out / "best_vecnormalize.pkl"))
            return True

    class Checkpoint(CheckpointCallback):
        """SB3's checkpoint, keeping only the newest SAC replay buffer (each is ~0.3 GB)."""

        def _on_step(self) -> bool:
            keep = super()._on_step()
            if self.save_replay_buffer and self.n_calls % self.save_freq == 0:
                newest = Path(self._checkpoint_path("replay_buffer_", extension="pkl"))
                for old in newest.parent.glob("model_replay_buffer_*_steps.pkl"):
                    if old != newest:
                        old.unlink()
            return keep

    every = int(cfg.get("output", {}).get("checkpoint_every", 2000))
    callbacks = CallbackList([
        Checkpoint(every, str(out / "checkpoints"), name_prefix="model",
                   save_replay_buffer=algo["name"] == "sac", save_vecnormalize=True),
        EvalCallback(eval_venv, n_eval_episodes=int(ev.get("episodes", 2)),
                     eval_freq=int(ev.get("every", 5000)), best_model_save_path=str(out),
                     log_path=str(out), deterministic=True, callback_on_new_best=SaveStats()),
        WallClock(),
    ])
    start = model.num_timesteps if args.resume else 0     # learn() restarts the count
    from gustenv.benchmark.leaderboard import git_commit

    commit = git_commit()
    model.learn(total_timesteps=max(total - start, 1), callback=callbacks,
                reset_num_timesteps=not args.resume)
    wall = time.perf_counter() - t0
    model.save(out / "model.zip")
    venv.save(str(out / "vecnormalize.pkl"))
    cpu = time.process_time() - c0
    summary = {"timesteps": int(model.num_timesteps), "wall_s_this_run": wall,
               "cpu_s_this_run": cpu, "commit": commit,
               "command": "python training/train.py " + " ".join(argv or sys.argv[1:]),
               "steps_per_s": (model.num_timesteps - start) / wall}
    old = out / "train_summary.json"
    if args.resume and old.exists():
        summary["wall_s_before"] = json.loads(old.read_text()).get("wall_s_total", 0.0)
        summary["cpu_s_before"] = json.loads(old.read_text()).get("cpu_s_total", 0.0)
    summary["wall_s_total"] = summary.get("wall_s_before", 0.0) + wall
    summary["cpu_s_total"] = summary.get("cpu_s_before", 0.0) + cpu
    old.write_text(json.dumps(summary, indent=2))
    from plot_learning import plot_learning_curve

    plot_learning_curve(out, out / "learning_curve.png", title=f"{cfg['task']['name']} "
                        f"{algo['name'].upper()}")
    print(f"trained {model.num_timesteps} steps ({wall:.0f} s this run); -> {out}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
