"""``les validate``: a small neutral-ABL run and the statistical checks of issue 7.

Checks (time averages over the sampling window, z from the wall, H the domain height):

=====================================  ===========================================
check                                   pass band
=====================================  ===========================================
mean wall stress / u*²                  1 ± 0.05
total stress −(⟨u'w'⟩ + ⟨τ13⟩)/u*²      within 0.15 of 1 − z/H (0.1 H … 0.9 H)
momentum budget: total + storage        within 0.05 of 1 − z/H (wall, 0.1 H … 0.9 H);
  (:func:`momentum_storage`)            only where the file has the U(z) series
mean profile vs log law                 within 10 % between 2Δz and 0.25 H
Φ_m = (κ z/u*) ∂U/∂z                    0.6 … 1.8 in 0.05 … 0.2 H
σ_u/u*, σ_w/u* at 0.1 H                 1.6 … 2.6 and 0.8 … 1.35
streamwise spectral slope of u          −5/3 ± 0.5 for 1/z ≤ k ≤ k_c/3 at z ≈ 0.2 H
=====================================  ===========================================

u* in the normalisations is the target u* of the forcing (F = u*²/H). The checks are pure
functions of the statistics (:func:`evaluate`), tested on analytic profiles.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from les.config import config_from_dict
from les.run import Run
from les.sgs import KAPPA

__all__ = ["Check", "evaluate", "format_table", "momentum_storage", "validation_config",
           "run_validation"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Check:
    """One statistical check: name, measured value (text), pass band (text), pass flag."""

    name: str
    value: str
    band: str
    passed: bool


def _in_band(z, H, lo, hi):
    return (z >= lo * H - 1e-9) & (z <= hi * H + 1e-9)


def evaluate(stats: dict, u_star: float, z0: float, H: float, dz: float) -> list[Check]:
    """Evaluate the checks on time-averaged statistics.

    Parameters
    ----------
    stats : dict
        Arrays ``z, U, dUdz, uu, ww, uw, tau13, kx, E_u`` (as in the statistics file) and
        scalar ``wall_stress`` (mean τ13 at the wall, negative) [SI].
    u_star, z0, H, dz : float
        Target friction velocity [m/s], roughness length, height and node spacing [m].

    Returns
    -------
    list of Check
    """
    z = np.asarray(stats["z"], float)
    us2 = u_star ** 2
    checks = []
    ratio = -float(stats["wall_stress"]) / us2
    checks.append(Check("wall stress / u*^2", f"{ratio:.3f}", "1 ± 0.05", abs(ratio - 1) <= 0.05))
    total = -(np.asarray(stats["uw"]) + np.asarray(stats["tau13"])) / us2
    sel = _in_band(z, H, 0.1, 0.9)
    dev = float(np.max(np.abs(total[sel] - (1 - z[sel] / H))))
    checks.append(Check("total stress vs 1 - z/H (max dev.)", f"{dev:.3f}", "<= 0.15",
                        dev <= 0.15))
    if "U_series" in stats:
        storage = momentum_storage(z, stats["time"], stats["U_series"]) / us2
        sel_b = _in_band(z, H, 0.1, 0.9) | (z == 0)
        res = float(np.max(np.abs(total[sel_b] + storage[sel_b] - (1 - z[sel_b] / H))))
        checks.append(Check("momentum budget: total stress + storage vs 1 - z/H (wall, "
                            "0.1..0.9H; max dev.)", f"{res:.3f}", "<= 0.05", res <= 0.05))
    sel = (z >= 2 * dz - 1e-9) & (z <= 0.25 * H + 1e-9)
    loglaw = u_star / KAPPA * np.log(z[sel] / z0)
    err = float(np.max(np.abs(np.asarray(stats["U"])[sel] / loglaw - 1)))
    checks.append(Check("U vs log law, 2dz..0.25H (max rel.)", f"{err:.3f}", "<= 0.10",
                        err <= 0.10))
    sel = _in_band(z, H, 0.05, 0.2) & (z > 0)
    phi = KAPPA * z[sel] / u_star * np.asarray(stats["dUdz"])[sel]
    checks.append(Check("Phi_m in 0.05..0.2H (min..max)", f"{phi.min():.2f}..{phi.max():.2f}",
                        "0.6..1.8", bool(phi.min() >= 0.6 and phi.max() <= 1.8)))
    k = int(np.argmin(np.abs(z - 0.1 * H)))
    su = float(np.sqrt(stats["uu"][k])) / u_star
    sw = float(np.sqrt(stats["ww"][k])) / u_star
    checks.append(Check(f"sigma_u/u* at z = {z[k]:.0f} m", f"{su:.2f}", "1.6..2.6",
                        1.6 <= su <= 2.6))
    checks.append(Check(f"sigma_w/u* at z = {z[k]:.0f} m", f"{sw:.2f}", "0.8..1.35",
                        0.8 <= sw <= 1.35))
    kx = np.asarray(stats["kx"])
    E = np.atleast_2d(np.asarray(stats["E_u"]))
    zs = np.atleast_1d(np.asarray(stats["z_spectra"], float))
    i = int(np.argmin(np.abs(zs - 0.2 * H)))
    # inertial range: k z >= 1 (smaller than the height) up to a third of the grid cut-off
    # (where the filter and the SGS model have not yet steepened the spectrum)
    kc = kx[-1]
    sel = (kx * zs[i] >= 1.0) & (kx <= kc / 3)
    if sel.sum() >= 3:
        slope = float(np.polyfit(np.log(kx[sel]), np.log(E[i][sel]), 1)[0])
        txt = f"{slope:.2f} (z = {zs[i]:.0f} m, {sel.sum()} modes)"
    else:
        slope, txt = float("nan"), f"no inertial range resolved at z = {zs[i]:.0f} m"
    checks.append(Check("spectral slope of u, 1/z <= k <= k_c/3", txt, "-5/3 ± 0.5",
                        bool(abs(slope + 5 / 3) <= 0.5)))
    return checks


def momentum_storage(z, times, U_series) -> np.ndarray:
    """Momentum storage S(z) = ∫_z^H ∂U/∂t dz' [m²/s²] over a sampling window.

    ∂U/∂t is the least-squares slope of the plane-mean wind at each node over the samples
    (``U_series``, shape (n, nz), at ``times`` [s]); the integral is the trapezoid rule. In
    the periodic box with forcing F = u*²/H the plane-mean momentum budget integrated from z
    to the free-slip top is T(z) = F (H − z) − S(z), T the total (resolved + SGS) stress: a
    window whose mean wind drifts shows T ≠ u*²(1 − z/H) by exactly S.
    """
    z = np.asarray(z, float)
    t = np.asarray(times, float)
    U = np.asarray(U_series, float).reshape(t.size, z.size)
    if t.size < 2:
        raise ValueError(f"momentum storage needs >= 2 samples, got {t.size}")
    dUdt = np.polyfit(t - t.mean(), U, 1)[0]
    seg = 0.5 * (dUdt[1:] + dUdt[:-1]) * np.diff(z)
    return np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])


def format_table(checks: list[Check]) -> str:
    """Markdown table of the checks."""
    rows = ["| check | measured | pass band | pass |", "|---|---|---|---|"]
    rows += [f"| {c.name} | {c.value} | {c.band} | {'yes' if c.passed else 'NO'} |"
             for c in checks]
    return "\n".join(rows)


def validation_config(output: str, quick: bool = False):
    """The validation case: 1600 × 800 × 500 m, 64 × 32 × 33 nodes, z0 = 0.1 m, u* = 0.3 m/s,
    spin-up 8 H/u* (13,333 s), averaging 4 H/u* (``quick``: a 16 × 8 × 13 smoke run)."""
    H, ust = 500.0, 0.3
    T = H / ust
    if quick:
        dom = {"lx": 2000.0, "ly": 1000.0, "lz": H, "nx": 16, "ny": 8, "nz": 13}
        run = {"spinup": 60.0, "duration": 60.0, "progress_every": 50,
               "checkpoint_every": 100000}
        out = {"interval": 30.0, "z_max": 100.0, "stats_interval": 10.0}
    else:
        dom = {"lx": 1600.0, "ly": 800.0, "lz": H, "nx": 64, "ny": 32, "nz": 33}
        run = {"spinup": 8 * T, "duration": 4 * T, "progress_every": 500,
               "checkpoint_every": 2000}
        out = {"interval": 250.0, "z_max": 100.0, "stats_interval": 20.0}
    out["directory"] = str(output)
    return config_from_dict({"case": {"name": "validate", "u_star": ust, "z0": 0.1},
                             "domain": dom, "numerics": {"cfl": 0.5, "seed": 11, "perturbation": 2.0},
                             "run": run, "output": out})


def stats_from_file(path) -> dict:
    """Read a statistics file into the dict :func:`evaluate` takes."""
    with h5py.File(path, "r") as f:
        st = {k: f[k][()] for k in ("z", "U", "dUdz", "uu", "ww", "uw", "tau13", "kx", "E_u",
                                     "z_spectra")}
        if "U_series" in f:
            st["U_series"], st["time"] = f["U_series"][()], f["time"][()]
    st["wall_stress"] = st["tau13"][0]
    return st


def run_validation(output: str = "les_validate", quick: bool = False, restart: bool = False):
    """Run the validation case and evaluate it.

    Returns
    -------
    table : str
        Markdown table of the checks.
    ok : bool
        Whether every check passed.
    """
    cfg = validation_config(output, quick)
    res = Run(cfg).execute(restart=restart and (Path(output) / "checkpoint.h5").exists())
    st = stats_from_file(res.stats_path)
    g = cfg.grid
    checks = evaluate(st, cfg.case.u_star, cfg.case.z0, g.lz, g.dz)
    head = (f"les validate: {g.nx} x {g.ny} x {g.nz} nodes over {g.lx:g} x {g.ly:g} x "
            f"{g.lz:g} m, z0 = {cfg.case.z0} m, u* = {cfg.case.u_star} m/s, spin-up "
            f"{cfg.run.spinup:.0f} s, averaging {cfg.run.duration:.0f} s, {res.steps} steps, "
            f"{res.wall_per_step:.3f} s/step\n\n")
    table = head + format_table(checks)
    (Path(output) / "validation.md").write_text(table + "\n")
    return table, all(c.passed for c in checks)
