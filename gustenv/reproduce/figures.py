"""The reproduction's figures (PNG), numbered after the seed paper's.

Each function takes what it needs (results, wind statistics, mode frequencies) and writes
one small PNG with labelled axes and units; it returns the path, or None when the flights it
needs are missing (the report says so).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gustenv.analysis.results import (LOADS, dimensional_increment_pdf, incident_speed,
                                      mean_psd, pooled_envelope)

__all__ = ["make_figures"]

TI_ORDER = ("mild", "regular", "severe")
MODELS = (("les", "LES"), ("kaimal", "Kaimal"), ("vonkarman", "von Kármán"))
COLOURS = {"les": "tab:blue", "kaimal": "tab:orange", "vonkarman": "tab:green"}
DPI = 80


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _legend(ax, **kw) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def _save(fig, path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    _plt().close(fig)
    return Path(path)


def fig02_profiles(wind_stats: dict, path):
    """Mean speed and TI profiles of the three sources per case (paper fig. 2)."""
    if not wind_stats:
        return None
    plt = _plt()
    fig, ax = plt.subplots(2, 3, figsize=(11, 6.5), sharey=True)
    for j, c in enumerate(TI_ORDER):
        for s, label in MODELS:
            st = wind_stats.get((s, c))
            if st is None:
                continue
            ax[0, j].plot(st["U"], st["z"], label=label, color=COLOURS[s])
            ax[1, j].plot(100 * st["sigma_u"] / st["U"], st["z"], color=COLOURS[s])
        from gustenv.wind import CASES

        ax[0, j].plot(CASES[c].U10, 10.0, "kx", label="paper U10, TI at 10 m")
        ax[1, j].plot(100 * CASES[c].TI, 10.0, "kx")
        ax[0, j].set(title=c, xlabel="mean U [m/s]")
        ax[1, j].set(xlabel="TI = sigma_u / U [%]")
    ax[0, 0].set_ylabel("z [m]")
    ax[1, 0].set_ylabel("z [m]")
    _legend(ax[0, 0], fontsize=8)
    return _save(fig, path)


def fig03_spectra(wind_stats: dict, path):
    """PSDs of u', v', w' at 10 m, every source, per case (paper fig. 3)."""
    if not wind_stats:
        return None
    plt = _plt()
    fig, ax = plt.subplots(3, 3, figsize=(11, 8.5), sharex=True)
    for i, c in enumerate(TI_ORDER):
        for s, label in MODELS:
            st = wind_stats.get((s, c))
            if st is None or "psd" not in st:
                continue
            f, p = st["psd"]
            for k in range(3):
                ax[i, k].loglog(f[1:], p[k][1:], label=label, color=COLOURS[s])
        for k, comp in enumerate("uvw"):
            ax[i, k].set(title=f"{c}: {comp}'", ylabel="PSD [m^2/s^2/Hz]")
    for k in range(3):
        ax[2, k].set_xlabel("f [Hz] (time series at a fixed point)")
    _legend(ax[0, 0], fontsize=8)
    return _save(fig, path)


def fig08_trajectories(res, path):
    """x-y trajectories and altitude of every flexible flight (paper fig. 8)."""
    runs = res.select("flexible")
    if not runs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(2, 3, figsize=(12, 7))
    for j, c in enumerate(TI_ORDER):
        for r in runs:
            if r.turbulence_case != c:
                continue
            p = r.arrays["position"]
            x0, y0 = p[0, 0], p[0, 1] - r.attrs.get("y_offset", 0.0)
            kw = dict(color=COLOURS[r.source], lw=1)
            ax[0, j].plot(p[:, 0] - x0, p[:, 1] - y0, label=r.case, **kw)
            ax[1, j].plot(r.t, p[:, 2], **kw)
        ax[0, j].set(title=f"{c} (start at x = 0, y = Y)", xlabel="x - x0 [m] (wind along +x)",
                     ylabel="y - y_centre [m]")
        ax[1, j].set(xlabel="t [s]", ylabel="altitude z [m]")
        _legend(ax[0, j], fontsize=6, ncol=2)
    return _save(fig, path)


def fig09_spanwise(res, path, case="L23"):
    """Time-averaged spanwise incident speed and lift along both wings (paper fig. 9)."""
    r = res.get("flexible", case)
    if r is None or "station_lift" not in r.arrays:
        return None
    plt = _plt()
    span = r.arrays["station_span"].mean(axis=0)            # (2, S)
    speed = np.linalg.norm(r.arrays["station_wind"], axis=-1)
    lift = r.arrays["station_lift"]
    # lift per unit span: lumped force over the station's tributary width
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.8))
    p = r.arrays["position"]
    ax[0].plot(p[:, 0] - p[0, 0], p[:, 1] - p[0, 1])
    ax[0].set(title=f"{case} trajectory", xlabel="x - x0 [m]", ylabel="y - y0 [m]")
    for w, (name, sign) in enumerate((("right", 1), ("left", -1))):
        y = sign * -span[w]                                   # right wing at negative y_A
        width = np.gradient(span[w])          # tributary width of each station [m]
        width[[0, -1]] *= 0.5
        for a, q, unit in ((ax[1], speed, "|U_inf| [m/s]"), (ax[2], lift / width, "lift [N/m]")):
            m, s = q[:, w].mean(axis=0), q[:, w].std(axis=0)
            a.plot(y, m, color="k" if w == 0 else "tab:red", label=f"{name} wing")
            a.fill_between(y, m - s, m + s, alpha=0.2, color="k" if w == 0 else "tab:red")
            a.set(xlabel="y_A [m] (left wing positive)", ylabel=unit)
    ax[1].set_title("time mean +- std of incident wind speed")
    ax[2].set_title("time mean +- std of sectional lift")
    _legend(ax[2], fontsize=8)
    return _save(fig, path)


def fig10_histories(res, path, case="regular"):
    """Root-load histories of the three models, regular case (paper fig. 10)."""
    plt = _plt()
    fig, ax = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True)
    any_run = False
    for s, label in MODELS:
        runs = res.select("flexible", s, case)
        if not runs:
            continue
        r = runs[0]
        any_run = True
        for k, name in enumerate(LOADS):
            ax[k].plot(r.t, r.load(name), lw=0.8, color=COLOURS[s], label=f"{label} ({r.case})")
    if not any_run:
        _plt().close(fig)
        return None
    for k, name in enumerate(LOADS):
        ax[k].set(ylabel=f"{name} [N m]")
    ax[2].set_xlabel("t [s]")
    _legend(ax[0], fontsize=8)
    return _save(fig, path)


def fig_envelopes(res, path, b="OOP", aircraft=("flexible",)):
    """Load envelopes (b vs torsion) per case and model, LES pooled (paper figs. 11-12, 15)."""
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(12, 4))
    drawn = False
    for j, c in enumerate(TI_ORDER):
        for a in aircraft:
            for s, label in MODELS:
                runs = res.select(a, s, c)
                if not runs:
                    continue
                try:
                    env = pooled_envelope(runs, "torsion", b)
                except ValueError:
                    continue
                drawn = True
                v = np.vstack([env.vertices, env.vertices[:1]])
                ls = "-" if a == "flexible" else "--"
                tag = label if len(aircraft) == 1 else f"{label} {a}"
                ax[j].plot(v[:, 0], v[:, 1], ls, color=COLOURS[s], label=tag)
        ax[j].set(title=c, xlabel="torsion [N m]", ylabel=f"{b} [N m]")
        _legend(ax[j], fontsize=7)
    if not drawn:
        _plt().close(fig)
        return None
    return _save(fig, path)


def fig13_pdfs(res, path):
    """Dimensional increment PDFs of |U_inf| and OOP with the Gaussian (paper fig. 13)."""
    plt = _plt()
    fig, ax = plt.subplots(2, 3, figsize=(12, 6.5))
    drawn = False
    for j, c in enumerate(TI_ORDER):
        for s, label in MODELS:
            runs = res.select("flexible", s, c)
            if not runs:
                continue
            drawn = True
            for i, (series, unit) in enumerate((([incident_speed(r) for r in runs],
                                                 "d|U_inf| [m/s]"),
                                                ([r.load("OOP") for r in runs], "dM_OOP [N m]"))):
                try:
                    p = dimensional_increment_pdf(series)
                except ValueError:
                    continue
                ax[i, j].semilogy(p["centres"], np.where(p["pdf"] > 0, p["pdf"], np.nan),
                                  ".", color=COLOURS[s], label=label)
                ax[i, j].semilogy(p["centres"], p["gaussian"], "-", lw=0.8, color=COLOURS[s])
                ax[i, j].set(xlabel=f"{unit} over dt", ylabel="PDF [1/unit]", title=c)
        ax[0, j].axvline(0.1, color="grey", ls=":")
        ax[0, j].axvline(-0.1, color="grey", ls=":")
        ax[1, j].axvline(7.5, color="grey", ls=":")
        ax[1, j].axvline(-7.5, color="grey", ls=":")
    if not drawn:
        _plt().close(fig)
        return None
    _legend(ax[0, 0], fontsize=7, title="dots: data, lines: Gaussian", title_fontsize=7)
    return _save(fig, path)


def fig_psds(res, path, modes_hz=(), aircraft=("flexible",), by="model"):
    """Root-load PSDs per model and case with mode frequencies marked (paper figs. 14, 16)."""
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    drawn = False
    for k, name in enumerate(LOADS):
        for a in aircraft:
            for s, label in MODELS:
                if a == "stiff" and s != "les" and by == "aircraft":
                    continue
                for c in TI_ORDER:
                    runs = res.select(a, s, c)
                    if by == "aircraft" and s != "les":
                        continue
                    if not runs or min(r.t[-1] for r in runs) < 2.0:
                        continue
                    f, p = mean_psd(runs, name)
                    drawn = True
                    ls = {"mild": ":", "regular": "--", "severe": "-"}[c]
                    colour = COLOURS[s] if by == "model" else (
                        "tab:blue" if a == "flexible" else "tab:red")
                    tag = f"{label} {c}" if by == "model" else f"{a} {c}"
                    ax[k].loglog(f[1:], p[1:], ls, color=colour, lw=0.9, label=tag)
        for fm in modes_hz:
            if fm < 20.0:            # the Nyquist frequency at dt = 0.025 s
                ax[k].axvline(fm, color="grey", lw=0.6, alpha=0.6)
        for fm in (0.4, 1.3, 3.92):
            ax[k].axvline(fm, color="k", lw=0.6, ls=":")
        ax[k].set(title=f"{name} (grey: our modes, dotted: paper's 0.4/1.3/3.92 Hz)",
                  xlabel="f [Hz]", ylabel=f"PSD [(N m)^2/Hz]")
        ax[k].title.set_fontsize(8)
    if not drawn:
        _plt().close(fig)
        return None
    _legend(ax[0], fontsize=6, ncol=2)
    return _save(fig, path)


def make_figures(res, folder, wind_stats: dict, modes_hz: dict) -> dict:
    """Every figure; returns name -> path (None where the flights are missing)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    flex_modes = modes_hz.get("flexible", ())
    return {
        "fig02_profiles": fig02_profiles(wind_stats, folder / "fig02_profiles.png"),
        "fig03_velocity_psd": fig03_spectra(wind_stats, folder / "fig03_velocity_psd.png"),
        "fig08_trajectories": fig08_trajectories(res, folder / "fig08_trajectories.png"),
        "fig09_spanwise_L23": fig09_spanwise(res, folder / "fig09_spanwise_L23.png"),
        "fig10_root_loads_regular": fig10_histories(res, folder / "fig10_root_loads_regular.png"),
        "fig11_envelopes_oop": fig_envelopes(res, folder / "fig11_envelopes_oop.png", "OOP"),
        "fig12_envelopes_ip": fig_envelopes(res, folder / "fig12_envelopes_ip.png", "IP"),
        "fig13_increment_pdfs": fig13_pdfs(res, folder / "fig13_increment_pdfs.png"),
        "fig14_load_psd": fig_psds(res, folder / "fig14_load_psd.png", flex_modes),
        "fig15_stiff_envelopes": fig_envelopes(res, folder / "fig15_stiff_envelopes.png", "OOP",
                                               ("flexible", "stiff")),
        "fig16_stiff_psd": fig_psds(res, folder / "fig16_stiff_psd.png",
                                    modes_hz.get("stiff", ()), ("flexible", "stiff"),
                                    by="aircraft"),
    }
