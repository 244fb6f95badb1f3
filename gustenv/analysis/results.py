"""Recorded flights of the paper's matrix as one object, and the statistics its figures use.

A :class:`RunData` is one run file (``gustenv.run`` HDF5, :class:`gustenv.sim.Recorder`); a
:class:`Results` holds every run of a reproduction keyed by (aircraft, case name). The
statistics here are those of the seed paper's section 5.2 that need more than one array:
envelopes pooled over several flights (the LES cases over their five offsets), dimensional
increment PDFs with their Gaussian, band powers and spectral peaks of load PSDs.

Root-load index convention: (torsion, OOP, IP) = 0, 1, 2, right wing (``root_loads[:, 0]``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
from scipy import signal, stats

from gustenv.analysis.statistics import LoadEnvelope, load_envelope, load_psd

__all__ = ["RunData", "Results", "load_run", "pooled_envelope", "envelope_extents",
           "dimensional_increment_pdf", "band_power", "psd_peak", "LOADS",
           "incident_speed", "spectral_slope", "mean_psd"]

LOADS = ("torsion", "OOP", "IP")
"""Names of the root-load components, in the recorder's order."""


@dataclass
class RunData:
    """One recorded flight.

    Attributes
    ----------
    aircraft, case : str
        Preset and table-3 case name.
    source, turbulence_case : str
        ``les`` / ``kaimal`` / ``vonkarman`` and ``mild`` / ``regular`` / ``severe``.
    status : str
        ``completed`` or ``failed`` (then ``error`` says why, ``arrays`` stop there).
    arrays : dict
        Every recorded channel (first axis: record).
    attrs : dict
        The run file's attributes.
    """

    aircraft: str
    case: str
    source: str
    turbulence_case: str
    status: str
    error: str
    arrays: dict
    attrs: dict = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        return self.arrays["t"]

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    def load(self, name: str) -> np.ndarray:
        """Right-wing root load history by name (``torsion``, ``OOP``, ``IP``) [N m]."""
        return self.arrays["root_loads"][:, 0, LOADS.index(name)]

    def sharpy_ip(self) -> np.ndarray:
        """Right-wing root IP by SHARPy's element-centre formula [N m]."""
        return self.arrays["root_loads_sharpy"][:, 0, 2]


def _attr(v):
    return v.decode() if isinstance(v, bytes) else v


def load_run(path) -> RunData:
    """Read a run file written by the reproduction's fly stage."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        attrs = {k: _attr(v) for k, v in f.attrs.items()}
        arrays = {k: f[k][()] for k in f.keys()}
    return RunData(str(attrs.get("aircraft")), str(attrs.get("case")), str(attrs.get("source")),
                   str(attrs.get("turbulence_case")), str(attrs.get("status", "completed")),
                   str(attrs.get("error", "")), arrays, attrs)


class Results:
    """Every run of a reproduction, keyed by (aircraft, case name)."""

    def __init__(self, runs=()):
        self.runs: dict = {(r.aircraft, r.case): r for r in runs}

    @classmethod
    def from_folder(cls, root) -> "Results":
        root = Path(root)
        return cls(load_run(p) for p in sorted((root / "runs").glob("*/*.h5")))

    def select(self, aircraft: str = "flexible", source: str | None = None,
               case: str | None = None, min_records: int = 16) -> list:
        """Runs of ``aircraft`` (optionally one source and turbulence case) with at least
        ``min_records`` records, in table order."""
        out = [r for (a, _), r in self.runs.items() if a == aircraft
               and (source is None or r.source == source)
               and (case is None or r.turbulence_case == case)
               and r.t.size >= min_records]
        from gustenv.analysis.paper import MATRIX

        order = {c.name: i for i, c in enumerate(MATRIX)}
        return sorted(out, key=lambda r: order.get(r.case, 99))

    def get(self, aircraft: str, case: str):
        return self.runs.get((aircraft, case))

    def __len__(self) -> int:
        return len(self.runs)


def pooled_envelope(runs, a: str = "torsion", b: str = "OOP") -> LoadEnvelope:
    """Convex hull of the (a, b) root-load pairs of several flights together (the paper's
    LES envelopes pool the five offsets of a case)."""
    if not runs:
        raise ValueError("pooled_envelope needs at least one run")
    xa = np.concatenate([r.load(a) for r in runs])
    xb = np.concatenate([r.load(b) for r in runs])
    return load_envelope(xa, xb)


def envelope_extents(env: LoadEnvelope) -> tuple:
    """(extent along the first axis, extent along the second) of an envelope [input units]."""
    v = env.vertices
    return float(np.ptp(v[:, 0])), float(np.ptp(v[:, 1]))


def dimensional_increment_pdf(x, lag: int = 1, bins: int = 61, threshold: float | None = None):
    """PDF of the increments ``x(t + lag dt) - x(t)`` in the units of ``x`` (the paper's
    figure 13), with the Gaussian of the same mean and std.

    ``x`` is one history or a list of histories (increments pooled, never across two).

    Returns
    -------
    dict with ``centres``, ``pdf``, ``gaussian`` (arrays), ``std``, ``kurtosis`` (Pearson,
    3 for a Gaussian) and, if ``threshold`` is given, ``tail`` = P(|dx| > threshold) and
    ``tail_gaussian`` (the Gaussian's).
    """
    series = [np.asarray(v, float) for v in (x if isinstance(x, (list, tuple)) else [x])]
    shortest = min(v.size for v in series)
    if int(lag) != lag or lag < 1 or shortest <= lag + 2:
        raise ValueError(f"lag must be an integer in [1, {shortest - 3}]; got {lag}")
    d = np.concatenate([v[lag:] - v[:-lag] for v in series])
    s = float(d.std())
    if s == 0:
        raise ValueError("the increments are all equal; no PDF to estimate")
    m = float(d.mean())
    half = max(np.abs(d - m).max(), 1e-300)
    edges = np.linspace(m - half, m + half, bins + 1)
    pdf, _ = np.histogram(d, bins=edges, density=True)
    centres = 0.5 * (edges[1:] + edges[:-1])
    out = {"centres": centres, "pdf": pdf, "gaussian": stats.norm.pdf(centres, m, s),
           "std": s, "kurtosis": float(stats.kurtosis(d, fisher=False))}
    if threshold is not None:
        out["tail"] = float(np.mean(np.abs(d) > threshold))
        out["tail_gaussian"] = float(2 * stats.norm.sf(threshold, 0.0, s))
    return out


def incident_speed(run: RunData, station: str = "mid") -> np.ndarray:
    """|U_inf| [m/s], the magnitude of the wind at the reference point (mid-wing), or at
    every wing station averaged over the span (``station="span"``)."""
    if station == "span":
        return np.linalg.norm(run.arrays["station_wind"], axis=-1).mean(axis=(1, 2))
    return np.linalg.norm(run.arrays["wind"], axis=1)


def band_power(f, p, band) -> float:
    """Integral of a PSD over ``band = (f_lo, f_hi)`` [Hz] (trapezoid) [unit^2]."""
    lo, hi = band
    m = (f >= lo) & (f <= hi)
    if m.sum() < 2:
        raise ValueError(f"band {band} Hz holds {m.sum()} PSD bins; need >= 2 (longer record)")
    return float(np.trapezoid(p[m], f[m]))


def psd_peak(f, p, band) -> tuple:
    """(frequency [Hz], prominence ratio) of the largest local maximum of the PSD in
    ``band``; the ratio is the peak over the geometric mean of the PSD at half and twice
    the peak's distance from it in log-frequency (1 = no peak). (nan, nan) without a peak."""
    lo, hi = band
    idx = np.flatnonzero((f >= lo) & (f <= hi))
    if idx.size < 3:
        return float("nan"), float("nan")
    logp = np.log(np.maximum(p, 1e-300))
    peaks, _ = signal.find_peaks(logp[idx])
    if peaks.size == 0:
        return float("nan"), float("nan")
    k = idx[peaks[np.argmax(logp[idx][peaks])]]
    fk = f[k]
    lo_n = np.interp(fk / 1.3, f, p)
    hi_n = np.interp(fk * 1.3, f, p)
    return float(fk), float(p[k] / np.sqrt(max(lo_n * hi_n, 1e-300)))


def spectral_slope(f, p, band) -> float:
    """Least-squares slope of log PSD against log f over ``band`` [Hz]."""
    lo, hi = band
    m = (f >= lo) & (f <= hi) & (p > 0)
    if m.sum() < 3:
        raise ValueError(f"band {band} Hz holds {m.sum()} positive PSD bins; need >= 3")
    return float(np.polyfit(np.log(f[m]), np.log(p[m]), 1)[0])


def mean_psd(runs, name: str, segment: float = 30.0):
    """Welch PSD of a root load averaged over several flights (same dt; each flight's own
    segments, then the mean): (f [Hz], PSD [(N m)^2/Hz])."""
    if not runs:
        raise ValueError("mean_psd needs at least one run")
    seg = min(segment, min(r.t[-1] - r.t[0] for r in runs) / 2)
    spectra = [load_psd(r.load(name), r.dt, segment=seg) for r in runs]
    n = min(s[0].size for s in spectra)
    return spectra[0][0][:n], np.mean([s[1][:n] for s in spectra], axis=0)


