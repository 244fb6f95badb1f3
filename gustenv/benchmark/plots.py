"""Leaderboard figures: root OOP histories, load PSDs with and without control, actuator use.

Each function takes ``{controller label: [EpisodeHistory, ...]}`` (same seeds, same order)
and writes a small PNG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_histories", "plot_psd", "plot_actuators", "load_psd"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_histories(histories: dict, png, title: str = "") -> Path:
    """Root OOP deviation from trim (mean of the wings) of the first episode, overlaid."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.2), dpi=100)
    for label, hs in histories.items():
        h = hs[0]
        ax.plot(h.t, h.loads[:, :, 1].mean(axis=1), lw=1, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("root OOP - trim [N m]")
    ax.set_title(f"{title}: first episode", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    return Path(png)


def load_psd(hs, component: int) -> tuple[np.ndarray, np.ndarray]:
    """Welch PSD [(N m)^2/Hz] of a root-load deviation (0 torsion, 1 OOP, 2 IP), both wings,
    averaged over the episodes ``hs`` (segments of at most 256 samples, Hann window)."""
    from scipy.signal import welch

    n = min(h.t.size for h in hs)
    fs = 1.0 / float(np.median(np.diff(hs[0].t)))
    nper = min(256, n)
    psd = []
    for h in hs:
        for wing in range(2):
            f, p = welch(h.loads[:n, wing, component], fs=fs, nperseg=nper)
            psd.append(p)
    return f, np.mean(psd, axis=0)


def plot_psd(histories: dict, png, title: str = "") -> Path:
    """OOP and torsion PSDs of every controller (log-log)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.2), dpi=100)
    for ax, comp, name in zip(axes, (1, 0), ("root OOP", "root torsion")):
        for label, hs in histories.items():
            f, p = load_psd(hs, comp)
            ax.loglog(f[1:], p[1:], lw=1, label=label)
        ax.set_xlabel("f [Hz]")
        ax.set_ylabel(f"{name} PSD [(N m)$^2$/Hz]")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    return Path(png)


def plot_actuators(histories: dict, png, title: str = "") -> Path:
    """Aileron (mean of the two) and elevator deflections about trim, first episode."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(7, 4.2), dpi=100, sharex=True)
    for label, hs in histories.items():
        h = hs[0]
        ch = list(h.channels)
        deg = np.rad2deg(h.actuators)
        ail = [ch.index(c) for c in ("aileron_left", "aileron_right") if c in ch]
        axes[0].plot(h.t, deg[:, ail].mean(axis=1), lw=1, label=label)
        axes[1].plot(h.t, deg[:, ch.index("elevator")], lw=1, label=label)
    axes[0].set_ylabel("aileron [deg]")
    axes[1].set_ylabel("elevator - trim [deg]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    axes[0].set_title(f"{title}: actuator use, first episode", fontsize=10)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    return Path(png)
