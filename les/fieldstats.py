"""Statistics of a finished LES run: the flight-level field at 10 m and the spin-up history.

* :func:`field_statistics` — from the written field (``<case>_les.h5``): U10, σ_u,v,w and the
  turbulence intensity TI = σ_u/U10 at 10 m (linear in z between the nodes around it), and the
  lateral and longitudinal integral length scales of u at 10 m, L = ∫₀^{r₀} R_uu(r) dr with R
  the periodic autocorrelation averaged over the snapshots and r₀ its first zero (the seed
  paper's lateral scale: 150–200 m).
* :func:`settling_time` — from a run's ``history.h5``: how long after the refinement onto the
  target grid the run needs to be stationary, i.e. u* (window mean) within ``tol_ustar`` and
  the σ_u(z) profile (window mean, 0.02 H … 0.5 H) within ``tol_sigma`` of their reference
  (default: the mean over the sampling window).
* :func:`run_report` — the checks of :mod:`les.validate` on the run's statistics plus the
  field statistics, as a Markdown table (``les report RUN_DIR``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from les.output import read_history

__all__ = ["FieldStatistics", "field_statistics", "integral_length", "Settling",
           "settling_time", "run_report", "stage_histories", "plot_history"]


@dataclass(frozen=True)
class FieldStatistics:
    """Statistics of a field at height ``z`` [m]: mean wind U [m/s], σ_u,v,w [m/s],
    TI = σ_u/U, integral length scales of u, lateral L_y and longitudinal L_x [m]."""

    z: float
    U: float
    sigma_u: float
    sigma_v: float
    sigma_w: float
    L_y: float
    L_x: float

    @property
    def TI(self) -> float:
        """Turbulence intensity σ_u/U (fraction)."""
        return self.sigma_u / self.U


def integral_length(fluct: np.ndarray, spacing: float, axis: int) -> float:
    """Integral length [m] of a periodic fluctuation along ``axis``: ∫₀^{r₀} R(r) dr.

    R is the autocorrelation (averaged over the other axes) from the FFT; r₀ its first zero
    (the trapezoid rule to the zero crossing, linearly located); the whole half-period if R
    stays positive.
    """
    f = np.moveaxis(np.asarray(fluct, float), axis, -1)
    n = f.shape[-1]
    spec = np.abs(np.fft.rfft(f, axis=-1)) ** 2
    acf = np.fft.irfft(spec, n=n, axis=-1).reshape(-1, n).mean(axis=0)
    R = acf[: n // 2 + 1] / acf[0]
    neg = np.nonzero(R <= 0)[0]
    if neg.size:
        j = int(neg[0])
        frac = R[j - 1] / (R[j - 1] - R[j])  # zero between j-1 and j
        return float(spacing * (np.trapezoid(R[:j]) + 0.5 * R[j - 1] * frac))
    return float(spacing * np.trapezoid(R))


def field_statistics(path, z: float = 10.0) -> FieldStatistics:
    """Statistics of the LES field file ``path`` at height ``z`` [m] (see the module doc)."""
    with h5py.File(path, "r") as f:
        zs = f["z"][()]
        if not zs[0] <= z <= zs[-1]:
            raise ValueError(f"z = {z} m lies outside the field's levels {zs[0]}..{zs[-1]} m")
        k = int(np.clip(np.searchsorted(zs, z) - 1, 0, zs.size - 2))
        # linear in ln z (exact for the log law) above the wall node, else linear in z
        a = (np.log(z / zs[k]) / np.log(zs[k + 1] / zs[k]) if zs[k] > 0
             else (z - zs[k]) / (zs[k + 1] - zs[k]))
        comp = {c: (1 - a) * f[c][:, k].astype(float) + a * f[c][:, k + 1].astype(float)
                for c in "uvw"}
        dx = float(f["x"][1] - f["x"][0])
        dy = float(f["y"][1] - f["y"][0])
    u = comp["u"]  # (nt, ny, nx)
    U = float(u.mean())
    up = u - u.mean(axis=(1, 2), keepdims=True)
    sig = {c: float(np.sqrt(((v - v.mean(axis=(1, 2), keepdims=True)) ** 2).mean()))
           for c, v in comp.items()}
    return FieldStatistics(float(z), U, sig["u"], sig["v"], sig["w"],
                           integral_length(up, dy, axis=1), integral_length(up, dx, axis=2))


@dataclass(frozen=True)
class Settling:
    """How long the target grid took to forget the coarse start.

    Attributes
    ----------
    t_refine : float
        Time of the refinement onto the target grid (first history sample) [s].
    t_settled : float
        Start of the first window after which every window mean stays within the tolerances
        (nan if never) [s].
    u_star_ref : float
        Reference u* [m/s].
    dev_u_star, dev_sigma_u : ndarray
        Per window: |u*/u*_ref − 1| and max_z |σ_u/σ_u,ref − 1| (fractions).
    window_start : ndarray
        Start time of each window [s].
    """

    t_refine: float
    t_settled: float
    u_star_ref: float
    window_start: np.ndarray
    dev_u_star: np.ndarray
    dev_sigma_u: np.ndarray

    @property
    def settling_time(self) -> float:
        """t_settled − t_refine [s]."""
        return self.t_settled - self.t_refine


def settling_time(history_path, t_ref_start: float, window: float = 50.0,
                  tol_ustar: float = 0.02, tol_sigma: float = 0.05,
                  z_band=(0.02, 0.5)) -> Settling:
    """When the target-grid history becomes stationary (see the module docstring).

    Parameters
    ----------
    history_path : path
        ``history.h5`` of the target grid.
    t_ref_start : float
        The reference is the mean over samples with t >= t_ref_start [s] (e.g. the start of
        sampling, ``run.spinup``).
    window : float
        Length of the consecutive windows whose means are compared [s].
    tol_ustar, tol_sigma : float
        Tolerances (fractions) of u* and of the σ_u(z) profile.
    z_band : tuple of float
        Heights (fractions of H) over which the σ_u profile is compared.
    """
    h = read_history(history_path)
    t, us, su, z = h["time"], h["u_star"], h["sigma_u"], h["z"]
    ref = t >= t_ref_start - 1e-9
    if ref.sum() < 2:
        raise ValueError(f"fewer than 2 history samples after t_ref_start = {t_ref_start} s")
    gap = float(np.diff(t).max()) if t.size > 1 else 0.0
    if not window >= gap:
        raise ValueError(f"window = {window} s must be at least the history's largest sample "
                         f"spacing, {gap:.3g} s")
    H = z[-1]
    zsel = (z >= z_band[0] * H) & (z <= z_band[1] * H)
    us_ref = float(us[ref].mean())
    su_ref = su[ref][:, zsel].mean(axis=0)
    starts = np.arange(t[0], t[-1] - window + 1e-9, window)
    du, ds = [], []
    for s in starts:
        sel = (t >= s - 1e-9) & (t < s + window - 1e-9)
        du.append(abs(us[sel].mean() / us_ref - 1))
        ds.append(float(np.max(np.abs(su[sel][:, zsel].mean(axis=0) / su_ref - 1))))
    du, ds = np.array(du), np.array(ds)
    ok = (du <= tol_ustar) & (ds <= tol_sigma)
    settled = float("nan")
    for i in range(len(ok)):
        if ok[i:].all():
            settled = float(starts[i])
            break
    return Settling(float(t[0]), settled, us_ref, starts, du, ds)


def run_report(folder, paper: tuple[float, float] | None = None) -> tuple[str, list]:
    """Markdown report of a finished run folder: the :mod:`les.validate` checks on
    ``<case>_stats.h5`` and the 10 m statistics of ``<case>_les.h5``.

    Parameters
    ----------
    folder : path
        The run's ``output.directory``.
    paper : (U10 [m/s], TI [%]), optional
        The seed paper's table-1 values for the comparison rows.
    """
    from les.validate import evaluate, format_table, stats_from_file
    folder = Path(folder)
    fields = sorted(folder.glob("*_les.h5"))
    if not fields:
        raise FileNotFoundError(f"no finished field (*_les.h5) in {folder}")
    field = fields[0]
    stats_path = field.with_name(field.name.replace("_les.h5", "_stats.h5"))
    with h5py.File(field, "r") as f:
        ust, z0 = float(f.attrs["u_star"]), float(f.attrs["z0"])
        H = float(f.attrs["domain_lz"])
        dz = H / (int(f.attrs["grid_nz"]) - 1)
        cpu = float(f.attrs.get("cpu_seconds", np.nan))
    checks = evaluate(stats_from_file(stats_path), ust, z0, H, dz)
    fs = field_statistics(field, 10.0)
    U_log = ust / 0.4 * np.log(10.0 / z0)
    rows = [("U10 [m/s]", f"{fs.U:.2f}", f"{paper[0]:.2f}" if paper else "",
             f"log law {U_log:.2f}"),
            ("TI at 10 m [%]", f"{100 * fs.TI:.2f}", f"{paper[1]:.2f}" if paper else "",
             f"sigma_u/u* = {fs.sigma_u / ust:.2f}"),
            ("sigma_v/u*, sigma_w/u* at 10 m", f"{fs.sigma_v / ust:.2f}, "
             f"{fs.sigma_w / ust:.2f}", "", ""),
            ("lateral integral length of u at 10 m [m]", f"{fs.L_y:.0f}", "150-200", ""),
            ("longitudinal integral length of u at 10 m [m]", f"{fs.L_x:.0f}", "", ""),
            ("CPU time of the run [core-min]", f"{cpu / 60:.1f}", "", "all stages")]
    tab = ["| quantity | LES | paper | note |", "|---|---|---|---|"]
    tab += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    text = format_table(checks) + "\n\n" + "\n".join(tab)
    return text, checks


def stage_histories(folder) -> list[tuple[str, dict]]:
    """The histories of a run folder in order: ``stage1/history.h5`` …, then ``history.h5``."""
    folder = Path(folder)
    out = [(p.parent.name, read_history(p))
           for p in sorted(folder.glob("stage*/history.h5"), key=lambda p: p.parent.name)]
    if (folder / "history.h5").exists():
        out.append(("target", read_history(folder / "history.h5")))
    if not out:
        raise FileNotFoundError(f"no history.h5 in {folder} or its stage folders")
    return out


def plot_history(folder, png, t_sample: float | None = None) -> Path:
    """Figure of u*, resolved TKE and the U, σ_u profiles through the stages (small PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    hs = stage_histories(folder)
    fig, ax = plt.subplots(1, 4, figsize=(13, 3.4))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, h) in enumerate(hs):
        c = colors[i % len(colors)]
        grid = f"{name} ({h['attr_grid_nx']}x{h['attr_grid_ny']}x{h['attr_grid_nz']})"
        ax[0].plot(h["time"], h["u_star"], color=c, label=grid)
        ax[1].plot(h["time"], h["tke"], color=c)
        n = len(h["time"])
        last = slice(max(0, n - 5), n)  # mean of the last five samples of the stage
        H = h["z"][-1]
        ax[2].semilogy(h["U"][last].mean(axis=0), h["z"] / H, color=c)
        ax[3].plot(h["sigma_u"][last].mean(axis=0), h["z"] / H, color=c)
    if "attr_u_star_target" in hs[0][1]:
        ax[0].axhline(float(hs[0][1]["attr_u_star_target"]), color="k", lw=0.8, ls=":")
    if t_sample is not None:
        for a in ax[:2]:
            a.axvline(t_sample, color="k", lw=0.8, ls="--")
    ax[0].set(xlabel="t [s]", ylabel="u* [m/s]")
    ax[0].legend(fontsize=7)
    ax[1].set(xlabel="t [s]", ylabel="resolved TKE [m²/s²]")
    ax[2].set(xlabel="U [m/s] (end of stage)", ylabel="z/H")
    ax[3].set(xlabel="σ_u [m/s] (end of stage)", ylabel="z/H")
    fig.tight_layout()
    fig.savefig(png, dpi=80)
    plt.close(fig)
    return Path(png)
