"""Figures of docs/torsion/README.md from the committed histories (no flying).

``gust_torsion.png``: the right-wing root torsion increment in SHARPy's gust case for the three
presets — SHARPy, gustenv before the fix (``previous``), as shipped (``base``) and with SHARPy's
filtered first-order Γ̇ emulated (``sharpy_filter``); histories from ``probes.py --out docs/torsion/histories/gust``.
``theodorsen_moment.png``: the 2D moment error against Theodorsen versus M for both
trailing-edge distributions (computed here, ~1 min).

    PYTHONPATH=$PWD python docs/torsion/figure.py [--skip-2d]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1] / "tests" / "aero"))
import gust_torsion  # noqa: E402


def gust_figure(plt):
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 8.0), sharex=True)
    for ax, preset in zip(axes, ("flexible", "stiff", "sharpy")):
        ref = gust_torsion.sharpy_run(preset)
        ax.plot(ref["t"], ref["torsion"] - ref["torsion"][0], "k-", lw=2.2, label="SHARPy")
        for kind, style in (("previous", "C3--"), ("base", "C0-"), ("sharpy_filter", "C1:")):
            a = np.loadtxt(HERE / "histories" / f"gust_{kind}_{preset}.csv", delimiter=",",
                           skiprows=1)
            c = gust_torsion.compare({"t": a[:, 0], "torsion": a[:, 1]}, ref)
            label = {"previous": "gustenv before (TE row: full area at ring centroid)",
                     "base": "gustenv now (TE row: half area on its bound segment)",
                     "sharpy_filter": "gustenv now, SHARPy's filtered first-order Γ̇"}[kind]
            ax.plot(a[:, 0], a[:, 1] - a[0, 1], style, lw=1.2,
                    label=f"{label}: rel RMS {c['rel_rms']:.2f}, r {c['corr']:.2f}")
        ax.set_ylabel("torsion increment [N m]")
        ax.set_title(f"{preset}", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="upper right", framealpha=0.6)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Root torsion, 1 − cos gust (10 m, 2 m/s), M = 4, dt = 25 ms", fontsize=10)
    fig.tight_layout()
    fig.savefig(HERE / "gust_torsion.png", dpi=100)


def theodorsen_figure(plt):
    from aero_helpers import harmonic_2d
    from gustenv.aero import theodorsen_loads

    ms = (4, 8, 16, 32)
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, mark in ((0.5, "o"), (1.0, "s")):
        (_, _), (ref, _) = theodorsen_loads(k, plunge=1.0, a=-0.5, about=-0.4, b=0.5, rho=1.225)
        for name, last_row, style in (("now", None, "C0-"), ("before", "previous", "C3--")):
            err = []
            for m in ms:
                lr = None if last_row is None else (2.0, 0.5 / m)
                lift, m_c4 = harmonic_2d(k, m, 3, plunge=0.005, about=0.25, last_row=lr)
                err.append(abs(m_c4 + 0.05 * lift - ref) / abs(ref))
            ax.loglog(ms, err, style, marker=mark, label=f"{name}, k = {k}")
    ax.loglog(ms, [0.5 / m for m in ms], "k:", lw=0.8, label="1/M")
    ax.loglog(ms, [0.6 / m**2 for m in ms], "k-.", lw=0.8, label="1/M²")
    ax.set_xlabel("chordwise panels M (Δt = c/(M U))")
    ax.set_ylabel("|M − M_Theodorsen| / |M_Theodorsen|")
    ax.set_title("2D plunge, moment about 30 % chord", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "theodorsen_moment.png", dpi=100)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--skip-2d", action="store_true")
    args = p.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gust_figure(plt)
    if not args.skip_2d:
        theodorsen_figure(plt)


if __name__ == "__main__":
    main()
