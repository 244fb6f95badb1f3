"""Build the flexible HALE's linear model and commit it as a product.

Run from the repository root: ``python docs/linear/make_rom.py [--workers N]`` (minutes: ten
nonlinear flights of 30 s, parallel over N processes; resumes from the pulse responses already
flown, kept in the disk cache). Writes ``docs/linear/hale_flexible_rom.npz`` and
``docs/linear/modes.md`` (the model's modes) and prints the build summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def write_modes(lin) -> str:
    """Write ``modes.md`` (the modes below 5 Hz) of the model ``lin``; returns its text."""
    info = lin.info
    lines = ["# Modes of the linear flexible-HALE model", "",
             f"Made by `python docs/linear/make_rom.py` (model key `{info['key'][:16]}`): "
             f"inputs {', '.join(lin.inputs)}; {info['aero_order']} balanced states (full ERA model {info['full_order']}) "
             f"+ 4 kinematic integrators, Hankel bound {info['error_bound']:.3g} "
             f"(scaled), built in {info['build_time']:.0f} s. Names: `LinearModel.eigen`'s "
             f"rule (flight-mode names below 2 Hz, each kept by its largest-weight mode); "
             f"weight: the mode's H2 share.", "",
             "| mode | frequency [Hz] | damping ratio | period [s] | time constant [s] | weight |",
             "|---|---|---|---|---|---|"]
    for m in lin.eigen():
        if m.frequency > 5.0:
            continue
        lines.append(f"| {m.name} | {m.frequency:.4f} | {m.damping:.4f} | {m.period:.3g} | "
                     f"{m.time_constant:.3g} | {m.weight:.3g} |")
    text = "\n".join(lines) + "\n"
    (HERE / "modes.md").write_text(text)
    return text


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--vertical-only", action="store_true",
                   help="controls and the vertical gust only (4 of the 6 inputs)")
    p.add_argument("--modes-only", action="store_true",
                   help="rewrite modes.md from the committed model, build nothing")
    args = p.parse_args()
    from gustenv.linear import INPUTS, LinearModel, linearise

    if args.modes_only:
        print(write_modes(LinearModel.load(HERE / "hale_flexible_rom.npz")))
        return
    inputs = ("elevator", "aileron_left", "aileron_right", "gust_up") \
        if args.vertical_only else INPUTS
    lin = linearise("flexible", workers=args.workers, progress=print, inputs=inputs)
    lin.save(HERE / "hale_flexible_rom.npz")
    print(write_modes(lin))
    sig = lin.info["hankel_singular_values"]
    print("Hankel singular values (first 12):", np.array2string(sig[:12], precision=3))


if __name__ == "__main__":
    main()
