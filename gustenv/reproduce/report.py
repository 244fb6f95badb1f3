"""The analyse and report stages: tables, wind statistics, modes, figures, claims, report.md.

``analyse`` writes ``tables/*.csv`` from the run files, the wind files and the trimmed
models; ``report`` adds ``figures/*.png`` and ``report.md`` (command, version and commit,
machine, wall and core time, the claims table with verdicts, the deviations from the paper).
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np

import gustenv
from gustenv._atomic import atomic_path
from gustenv.analysis.claims import evaluate
from gustenv.analysis.paper import CASES_TI, FLIGHT, SEEDS
from gustenv.analysis.results import (LOADS, Results, band_power, dimensional_increment_pdf,
                                      envelope_extents, incident_speed, mean_psd,
                                      pooled_envelope, psd_peak)

__all__ = ["analyse", "write_report", "wind_statistics", "mode_frequencies"]

TI_ORDER = ("mild", "regular", "severe")
SOURCES = ("les", "kaimal", "vonkarman")


def _write_csv(path, header, rows) -> Path:
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for r in rows:
                w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in r])
    return path


# ---------------------------------------------------------------------------- wind
def wind_statistics(plan, z_ref: float = 10.0, max_snapshots: int = 60) -> dict:
    """(source, case) -> mean-speed and sigma_u profiles and the 10 m velocity PSDs of every
    wind the plan flies through (LES: up to ``max_snapshots`` snapshots)."""
    from scipy import signal

    from gustenv.wind import open_field

    out = {}
    for (source, case), (path, _) in plan.wind_files().items():
        if not Path(path).exists():
            continue
        fld = open_field(path, mode="memmap")
        nt = fld.t.size
        idx = np.unique(np.linspace(0, nt - 1, min(nt, max_snapshots)).astype(int))
        snaps = [fld.snapshot(i) for i in idx]
        u = np.stack([s[0] for s in snaps]).astype(float)        # (nt, nz, ny, nx)
        z = np.asarray(fld.z, float)
        U = u.mean(axis=(0, 2, 3))
        su = u.std(axis=(0, 2, 3))
        k = int(np.argmin(np.abs(z - z_ref)))
        if fld.frozen_velocity is not None:
            # frozen box: the x record at the row nearest 10 m (y = 0) is a time series
            dt_equiv = float(fld.x[1] - fld.x[0]) / float(np.linalg.norm(fld.frozen_velocity))
            j = int(np.argmin(np.abs(fld.y))) if fld.y.size > 1 else 0
            series = [np.asarray(s[c][k, j, :], float) for s, c in zip([snaps[0]] * 3, range(3))]
            fs = 1.0 / dt_equiv
        else:
            # time-resolved field: time series at the points of the 10 m plane, averaged
            full = [np.stack([fld.snapshot(i)[c][k] for i in range(nt)]).astype(float)
                    for c in range(3)]                           # (nt, ny, nx)
            series = [f.reshape(nt, -1) for f in full]
            fs = 1.0 / float(fld.t[1] - fld.t[0])
        psd = []
        for c in range(3):
            x = series[c]
            nper = min(x.shape[0], 512) if x.ndim == 2 else min(x.size, 1024)
            if x.ndim == 2:
                f, p = signal.welch(x - x.mean(axis=0), fs=fs, nperseg=nper, axis=0)
                p = p.mean(axis=1)
            else:
                f, p = signal.welch(x - x.mean(), fs=fs, nperseg=nper)
            psd.append(p)
        uk = u[:, k]
        if z.size == 1:          # uniform in z (von Karman): the same value at every height
            z, U, su = np.array([1.0, 50.0]), np.repeat(U, 2), np.repeat(su, 2)
        out[(source, case)] = {"z": z, "U": U, "sigma_u": su, "z10": float(fld.z[k]),
                               "U10": float(uk.mean()), "TI10": float(uk.std() / uk.mean()),
                               "psd": (f, np.array(psd)), "grid": fld.shape,
                               "spinup": float(fld.attrs.get("time_offset", np.nan)),
                               "extent": fld.extent}
    return out


# ---------------------------------------------------------------------------- modes
def mode_frequencies(aircraft, n_modes: int = 16) -> dict:
    """aircraft -> in-vacuo free-free elastic frequencies [Hz] of the undeformed structure
    (the six rigid-body modes, |f| < 0.05 Hz, dropped). The deformed trim state alone is not
    an equilibrium without its loads, so its tangent is not used here."""
    from gustenv.envs.cache import get_model
    from gustenv.structure import modal_analysis

    out = {}
    for a in aircraft:
        model = get_model(a)
        res = modal_analysis(model.beam, n_modes)
        f = res.frequencies / (2 * np.pi)
        out[a] = [float(v) for v in f if v > 0.05]
    return out


# ---------------------------------------------------------------------------- analyse
def plan_results(plan) -> Results:
    """The plan's flights whose run files carry the plan's keys (this version, this wind):
    stale or foreign files in the folder are never mixed in."""
    from gustenv.analysis.results import load_run
    from gustenv.reproduce.runner import task_status

    return Results(load_run(t.path(plan.root)) for t in plan.flights
                   if task_status(t, plan.root) == "done")


def analyse(plan) -> dict:
    """Write ``tables/*.csv``; returns name -> path."""
    from gustenv.reproduce.runner import flight_records

    root = plan.root
    tables = root / "tables"
    tables.mkdir(parents=True, exist_ok=True)
    res = plan_results(plan)
    recs = flight_records(plan)
    out = {}
    ws = wind_statistics(plan)
    rows = []
    for s in SOURCES:
        for case in TI_ORDER:
            st = ws.get((s, case))
            if st is None:
                continue
            U10, TI = CASES_TI[case]
            rows.append([s, case, U10, TI, st["z10"], st["U10"], 100 * st["TI10"],
                         "x".join(str(v) for v in st["grid"])])
    out["cases"] = _write_csv(tables / "cases.csv", ["source", "case", "paper_U10_m_s",
                              "paper_TI_pct", "our_z_m", "our_U_m_s", "our_TI_pct",
                              "grid_nt_nz_ny_nx"], rows)
    rows = []
    for t in plan.flights:
        r = recs.get(t.name, {})
        rows.append([t.case.name, t.aircraft, t.case.source, t.case.case, t.case.y0,
                     t.case.seed, r.get("status", "not flown"), r.get("t_end", ""),
                     r.get("steps", ""), r.get("wall_s", ""), r.get("s_per_step", ""),
                     r.get("mean_fsi", ""), r.get("failed_step", ""),
                     (r.get("error", "") or "")[:160]])
    out["matrix"] = _write_csv(tables / "matrix.csv", [
        "case", "aircraft", "source", "turbulence_case", "y0_m", "seed", "status", "t_end_s",
        "steps", "wall_s", "s_per_step", "mean_fsi_iterations", "failed_step", "how_it_ended"],
        rows)
    rows = []
    for (a, c), r in sorted(res.runs.items()):
        row = [c, a, r.source, r.turbulence_case, r.status, float(r.t[-1])]
        for name in LOADS:
            v = r.load(name)
            row += [float(v.mean()), float(v.std()), float(v.min()), float(v.max())]
        v = r.sharpy_ip()
        row += [float(v.mean()), float(v.std()), float(v.min()), float(v.max())]
        rows.append(row)
    head = ["case", "aircraft", "source", "turbulence_case", "status", "t_end_s"]
    for name in LOADS + ("IP_sharpy_formula",):
        head += [f"{name}_{k}_Nm" for k in ("mean", "std", "min", "max")]
    out["loads"] = _write_csv(tables / "loads.csv", head, rows)
    rows = []
    for a, s, case, runs in _groups(plan, res):
        for b in ("OOP", "IP"):
            env = pooled_envelope(runs, "torsion", b)
            et, eb = envelope_extents(env)
            rows.append([a, s, case, b, len(runs), env.area, et, eb])
    out["envelopes"] = _write_csv(tables / "envelopes.csv", [
        "aircraft", "source", "case", "load_vs_torsion", "flights_pooled", "area_N2m2",
        "torsion_extent_Nm", "load_extent_Nm"], rows)
    rows = []
    for a, s, case, runs in _groups(plan, res):
        pu = dimensional_increment_pdf([incident_speed(r) for r in runs], threshold=0.1)
        pm = dimensional_increment_pdf([r.load("OOP") for r in runs], threshold=7.5)
        rows.append([a, s, case, len(runs), pu["std"], pu["kurtosis"], pu["tail"],
                     pu["tail_gaussian"], pm["std"], pm["kurtosis"], pm["tail"],
                     pm["tail_gaussian"]])
    out["pdf_tails"] = _write_csv(tables / "pdf_tails.csv", [
        "aircraft", "source", "case", "flights", "dU_std_m_s", "dU_kurtosis",
        "P_abs_dU_gt_0.1", "P_gauss_dU_gt_0.1", "dOOP_std_Nm", "dOOP_kurtosis",
        "P_abs_dOOP_gt_7.5", "P_gauss_dOOP_gt_7.5"], rows)
    rows = []
    for a, s, case, runs in _groups(plan, res, min_duration=4.0):
        for name in LOADS:
            f, p = mean_psd(runs, name)
            row = [a, s, case, name]
            for band in ((0.25, 0.6), (0.8, 2.0), (3.2, 4.6)):
                row += list(psd_peak(f, p, band))
            for band in ((0.03, 1.0), (0.1, 3.0), (1.0, 5.0)):
                try:
                    row.append(band_power(f, p, band))
                except ValueError:
                    row.append(float("nan"))
            rows.append(row)
    out["psd_peaks"] = _write_csv(tables / "psd_peaks.csv", [
        "aircraft", "source", "case", "load", "peak_0.25-0.6_Hz", "prominence_0.25-0.6",
        "peak_0.8-2_Hz", "prominence_0.8-2", "peak_3.2-4.6_Hz", "prominence_3.2-4.6",
        "power_0.03-1_Hz", "power_0.1-3_Hz", "power_1-5_Hz"], rows)
    modes = mode_frequencies(plan.aircraft)
    rows = [[a, i + 1, f] for a, fs in modes.items() for i, f in enumerate(fs)]
    rows += [["paper (flexible)", k, f] for k, f in (("I", 0.4), ("II", 1.3), ("V", 3.92))]
    out["modes"] = _write_csv(tables / "modes.csv", ["aircraft", "mode", "frequency_Hz"], rows)
    with atomic_path(tables / "analysis.json") as tmp:
        with open(tmp, "w") as f:
            json.dump({"modes_hz": modes}, f, indent=1)
    return out


# ---------------------------------------------------------------------------- report
def _cell(text) -> str:
    """Text safe inside a markdown table cell (``|`` escaped)."""
    return str(text).replace("|", "\\|")


def _groups(plan, res, min_duration: float = 0.0):
    """(aircraft, source, turbulence case, runs) for every group that has flights, the runs
    that lasted at least ``min_duration`` [s]."""
    for a in plan.aircraft:
        for s in SOURCES:
            for case in TI_ORDER:
                runs = [r for r in res.select(a, s, case) if r.t[-1] >= min_duration]
                if runs:
                    yield a, s, case, runs


def _les_resolution(st) -> str:
    """How an LES field's grid compares with the paper's 1024 x 512 horizontal nodes over
    1000 x 500 m ("" if as fine)."""
    nt, nz, ny, nx = st["grid"]
    (x0, x1), (y0, y1), _ = st["extent"]
    if nx * ny >= 1024 * 512:
        return ""
    dx = (x1 - x0) / max(nx - 1, 1)
    if nx * ny < 128 * 64:
        return f"small on-the-spot fields ({nx} x {ny} nodes, {dx:.1f} m), not the paper's LES"
    return (f"coarser than the paper's LES ({nx} x {ny} horizontal nodes, {dx:.1f} m spacing, "
            f"against 1024 x 512, about 1 m)")


def _commit() -> str:
    try:
        here = Path(gustenv.__file__).resolve().parent
        sha = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--",
                                "."], capture_output=True, text=True, timeout=10).stdout.strip()
        return f"{sha}{' (with uncommitted changes)' if dirty else ''}" if sha else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _machine() -> str:
    from gustenv._machine import machine_description

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{machine_description()}, load average {load:.1f} when the report was written"


def write_report(plan, wall: float = float("nan")) -> Path:
    """Figures and ``report.md``; returns the report's path."""
    from gustenv.reproduce.figures import make_figures
    from gustenv.reproduce.runner import flight_records

    root = plan.root
    res = plan_results(plan)
    recs = flight_records(plan)
    ws = wind_statistics(plan)
    js = root / "tables" / "analysis.json"
    modes = json.loads(js.read_text())["modes_hz"] if js.exists() else mode_frequencies(
        plan.aircraft)
    figs = make_figures(res, root / "figures", ws, modes)
    findings = evaluate(res)
    core = sum(r.get("wall_s", 0.0) for r in recs.values())
    n_ok = sum(r.get("status") == "completed" for r in recs.values())
    failed = {k: r for k, r in recs.items() if r.get("status") == "failed"}
    L = []
    title = "Reproduction of Deskos, del Carre & Palacios"
    L.append(f"# {title}{' — QUICK SMOKE RUN (not comparable with the paper)' if plan.settings.quick else ''}")
    L.append("")
    if plan.settings.quick:
        L.append(f"> **Smoke run** (`--quick`): {plan.settings.duration:g} s flights of a few "
                 "cases and tiny LES fields made on the spot. It exercises every stage, table "
                 "and figure; its verdicts say nothing about the paper.")
        L.append("")
    L += ["| | |", "|---|---|",
          f"| command | `{plan.command or 'gustenv reproduce'}` |",
          f"| gustenv | {gustenv.__version__}, commit {_commit()} |",
          f"| machine | {_machine()} |",
          f"| flights | {n_ok} completed, {len(failed)} failed, "
          f"{len(plan.flights) - len(recs)} not flown, of {len(plan.flights)} planned |",
          f"| time | this invocation {wall:.0f} s wall; flights: {core:.0f} s, the sum of their "
          f"wall times (one thread each, so about their core time on a free core) |",
          f"| flights | {plan.settings.duration:g} s at dt {plan.settings.dt:g} s, open loop "
          f"(elevator and thrust at trim), from {FLIGHT.altitude:g} m, heading into the wind |",
          f"| seeds | Kaimal and von Kármán: {SEEDS} (the paper gives none) |", ""]
    coarse = {c: _les_resolution(st) for (src, c), st in ws.items() if src == "les"}
    coarse = {c: r for c, r in coarse.items() if r}
    L += ["## Claims", ""]
    if coarse:
        L += [f"> The LES fields of {', '.join(sorted(coarse))} are "
              + "; ".join(sorted({r for r in coarse.values()}))
              + " (see Deviations): every verdict that involves LES flights compares with a "
              "field that resolves less of the turbulence at flight level than the paper's.", ""]
    L += [
          "| id | paper (where) | the paper says | ours | verdict | rule / note |",
          "|---|---|---|---|---|---|"]
    counts = {}
    for c, f in findings:
        counts[f.verdict] = counts.get(f.verdict, 0) + 1
        note = c.rule + (f"; {f.note}" if f.note else "")
        cells = [_cell(x) for x in (c.id, c.where, c.statement, f.ours)]
        L.append("| " + " | ".join(cells) + f" | **{f.verdict}** | {_cell(note)} |")
    L += ["", "Verdicts: " + ", ".join(f"{v} {n}" for v, n in counts.items()) + ".", ""]
    L += ["## Flights", ""]
    L.append("| case | aircraft | status | t_end [s] | wall [s] | s/step | mean FSI | how it "
             "ended |")
    L.append("|---|---|---|---|---|---|---|---|")
    for t in plan.flights:
        r = recs.get(t.name)
        if r is None:
            L.append(f"| {t.case.name} | {t.aircraft} | not flown | | | | | |")
            continue
        ended = "completed" if r["status"] == "completed" else (
            f"step {r.get('failed_step')}: {_cell(r.get('error', '')[:140])}")
        L.append(f"| {t.case.name} | {t.aircraft} | {r['status']} | {r['t_end']:.2f} | "
                 f"{r['wall_s']:.0f} | {r['s_per_step']:.3f} | {r['mean_fsi']:.2f} | {ended} |")
    L += ["", "## Deviations from the paper", ""]
    L += _deviations(plan, ws, modes, res)
    L += ["", "## Figures", ""]
    for name, p in figs.items():
        L.append(f"- `{name}`: " + (f"![{name}](figures/{Path(p).name})" if p else
                                    "not drawn (its flights are missing)"))
    L += ["", "## Tables", "", "`tables/`: cases.csv (U10 and TI at 10 m, paper vs ours), "
          "matrix.csv (every flight: status, seed, wall time, FSI iterations, how it ended), "
          "loads.csv, envelopes.csv (areas, extents; LES pooled over offsets), pdf_tails.csv, "
          "psd_peaks.csv, modes.csv.", ""]
    path = root / "report.md"
    with atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(L) + "\n")
    return path


def _deviations(plan, ws, modes, res) -> list:
    L = []
    L.append("- **Trim loads.** Our flexible trim has torsion ~10 N m where the paper says "
             "3.5 (SHARPy on the same table-2 model: +10.0 N m), so the mean-torsion claim is "
             "a model-data difference, not a turbulence one.")
    L.append("- **Model data.** The flexible and stiff presets are the paper's table 2 "
             "(`gustenv.aircraft.hale`); the paper's quoted trim loads (OOP -1700, IP 370 N m) "
             "match SHARPy's `sharpy` preset (OOP -1722, element-centre IP 492 N m) better "
             "than the table-2 `flexible` one (SHARPy: -1658 / 153 N m; SHARPy runs on our "
             "presets, the project's reference data).")
    L.append("- **IP under two definitions.** `IP` is our frame-independent in-plane root "
             "moment (section loads at the root element's centre); `IP (SHARPy formula)` is "
             "SHARPy's element-centre strain formula (`sharpy_element_loads`) evaluated in "
             "flight on the state rewritten in frame A — the kind of number the paper's "
             "370 N m is. Both are in loads.csv and in the mean-ip claims.")
    fm = modes.get("flexible", [])
    L.append("- **Mode frequencies.** Paper: modes I 0.4, II 1.3, V 3.92 Hz. Ours (in-vacuo "
             "free-free elastic modes of the undeformed structure, `tables/modes.csv`; SHARPy "
             "on the same model: 0.69, 2.65, 3.18, 3.90 Hz): flexible "
             + ", ".join(f"{f:.2f}" for f in fm[:8]) + " Hz; the flight PSD peaks are in "
             "psd_peaks.csv. In-vacuo modes are not the aeroelastic ones the paper names.")
    for (s, c), st in sorted(ws.items()):
        if s != "les":
            continue
        nt, nz, ny, nx = st["grid"]
        (x0, x1), (y0, y1), (z0, z1) = st["extent"]
        grid_note = _les_resolution(st)
        L.append(f"- **LES {c}{' — ' + grid_note if grid_note else ''}.** "
                 f"Field {nx} x {ny} x {nz} points over {x1 - x0:.0f} x "
                 f"{y1 - y0:.0f} m, z up to {z1:.0f} m, {nt} snapshots; at {st['z10']:.1f} m "
                 f"U = {st['U10']:.2f} m/s, TI = {100 * st['TI10']:.1f} %; spin-up "
                 f"{st['spinup']:.0f} s (paper: 1024 x 512 x 513 over 1000 x 500 x 500 m, "
                 "50 turnovers of spin-up, about 2e5 s).")
    for s in plan.les:
        L.append(f"- LES source {s.case}: {s.describe()}.")
    L.append(f"- **Seeds.** Kaimal and von Kármán realisations use seeds {SEEDS}; one "
             "realisation per case, so every K/VK statistic carries the scatter of a single "
             "120 s record.")
    L.append("- **Wind boxes.** Kaimal planes are "
             f"{plan.settings.kaimal_width:g} m wide (paper 50 m: a 120 s flight drifts out of a "
             "50 m plane) at the paper's 1.6 m spacing, 32 rows up to 50 m; boxes are "
             f"{plan.settings.box_duration:g} s long so the periodic record is not crossed twice. "
             "Von Kármán uses MIL-HDBK-1797 scales at 10 m, not scales fitted to the LES.")
    failed = [r for r in res.runs.values() if r.status == "failed"]
    for r in failed:
        L.append(f"- **Failed flight {r.aircraft}/{r.case}** at t = {r.t[-1]:.2f} s: "
                 f"{r.error[:200]}. Its record up to then is used in the statistics.")
    return L
