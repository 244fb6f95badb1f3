"""How much a shipped agent uses its inputs: fly it with parts of its observation withheld.

    python training/probe_inputs.py training/policies/HALE-VK-regular/ppo [--fidelity linear]
        [--seeds 5001,5002,5003,5004] [-o probe.json]

Variants, each flown on the same seeds as open loop and the unmodified agent:

``no_history``
    every lagged sample replaced by the current one (``HistoryBuffer.reset`` at each step):
    the policy sees no past, as a memoryless MLP would;
``no_preview``
    the preview entries (and their lagged samples) held at 0, the mean of the previewed
    deviation from the reference wind: the policy sees no gust ahead.

The printed OOP and torsion RMS changes against open loop say what the history and the preview
are worth to this policy (a policy trained with an input and flown without it is out of its
training distribution, so this measures reliance, not the best policy without the input).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np


class Withheld:
    """A PolicyController flown with ``variant`` applied to its input."""

    def __init__(self, ctrl, env, variant: str):
        self.ctrl, self.variant = ctrl, variant
        self.preview = np.array([e.group == "preview" for e in env.observation_entries])

    def __call__(self, env, obs):
        obs = np.array(obs, dtype=np.float32)
        if self.variant == "no_preview":
            obs[self.preview] = 0.0
        x = self.ctrl.policy_input(env, obs)
        if self.variant == "no_history" and self.ctrl.history is not None:
            x = self.ctrl.history.reset(obs)     # every lag = the current sample
        return self.ctrl.act(env, obs, x)


def main(argv=None) -> int:
    from gustenv.benchmark import PolicyController, fly_episode, get_task
    from gustenv.benchmark.metrics import change_pct, episode_metrics

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("policy")
    p.add_argument("--fidelity", choices=("linear", "nonlinear"), default="linear")
    p.add_argument("--seeds", default="5001,5002,5003,5004")
    p.add_argument("-o", "--output", default=None, help="JSON of the results")
    args = p.parse_args(argv)
    meta = json.loads((Path(args.policy) / "meta.json").read_text())
    task = get_task(meta["task"])
    env = task.make_env(fidelity=args.fidelity)
    seeds = [int(s) for s in args.seeds.split(",")]
    ref = [episode_metrics(fly_episode(env, lambda e, o: np.zeros(3, np.float32), s))
           for s in seeds]
    rows = {}
    for variant in ("full", "no_history", "no_preview"):
        ctrl = PolicyController(args.policy, env)
        m = [episode_metrics(fly_episode(env, Withheld(ctrl, env, variant), s)) for s in seeds]
        rows[variant] = {k: change_pct(np.mean([x[k] for x in m]), np.mean([x[k] for x in ref]))
                         for k in ("oop_rms", "torsion_rms")}
        print(f"{variant:>11}: dOOP RMS {rows[variant]['oop_rms']:+6.1f} %, dtorsion RMS "
              f"{rows[variant]['torsion_rms']:+6.1f} % (seeds {args.seeds}, {args.fidelity})")
    if args.output:
        Path(args.output).write_text(json.dumps({"policy": args.policy, "seeds": seeds,
                                                 "fidelity": args.fidelity, "changes_pct": rows},
                                                indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
