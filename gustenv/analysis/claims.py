"""Every quantitative statement of the seed paper as data: what it says, how we compute ours,
and the rule that gives the verdict (reproduced / differs / not comparable).

A :class:`Claim` holds the paper's statement (with its number and where it is), the verdict
rule in words, and a function of :class:`~gustenv.analysis.results.Results` that returns a
:class:`Finding`. A claim whose flights are missing (not flown, failed early, a smoke run too
short for the statistic) is "not comparable", with the reason; nothing is guessed.

Conventions: right-wing root loads, (torsion, OOP, IP) in the root element's frame B
(DESIGN.md); "IP" is the physical in-plane moment, "IP (SHARPy formula)" the element-centre
formula the paper's 370 N m is of (:func:`gustenv.sim.loads.sharpy_element_loads`). Envelopes
are convex hulls (:func:`gustenv.analysis.load_envelope`), the LES ones pooled over the five
offsets of a case. PSDs: Welch, 30 s Hann segments, averaged over the flights of a group.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from gustenv.analysis.results import (Results, band_power, dimensional_increment_pdf,
                                      envelope_extents, incident_speed, mean_psd,
                                      pooled_envelope, psd_peak, spectral_slope)

__all__ = ["Claim", "Finding", "CLAIMS", "evaluate", "NotComparable", "VERDICTS"]

VERDICTS = ("reproduced", "differs", "not comparable")
TI_ORDER = ("mild", "regular", "severe")
MODELS = (("les", "LES"), ("kaimal", "Kaimal"), ("vonkarman", "von Kármán"))


class NotComparable(Exception):
    """The flights a claim needs are missing or too short; the message says which."""


@dataclass(frozen=True)
class Finding:
    """Our side of a claim: the verdict, our numbers in words, the numbers, a note."""

    verdict: str
    ours: str
    values: dict = field(default_factory=dict)
    note: str = ""

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}; got {self.verdict!r}")


@dataclass(frozen=True)
class Claim:
    """One statement of the paper.

    Attributes
    ----------
    id : str
    where : str
        Section or figure of the paper.
    statement : str
        What the paper says, with its number.
    rule : str
        How the verdict follows from our numbers.
    compute : callable Results -> Finding
    """

    id: str
    where: str
    statement: str
    rule: str
    compute: Callable


def verdict(ok: bool) -> str:
    return "reproduced" if ok else "differs"


def _runs(res: Results, source=None, case=None, aircraft="flexible", min_t: float = 0.0,
          need: int = 1):
    runs = [r for r in res.select(aircraft, source, case) if r.t[-1] >= min_t]
    if len(runs) < need:
        what = " ".join(x for x in (aircraft, source or "", case or "") if x)
        raise NotComparable(f"needs {need} {what} flight(s) of >= {min_t:g} s; have "
                            f"{len(runs)}")
    return runs


def _group_label(source, case):
    return f"{dict(MODELS)[source]} {case}"


# ---------------------------------------------------------------------------- mean loads
def _mean_load(name, paper, tol, sharpy=False):
    def compute(res: Results) -> Finding:
        runs = _runs(res, need=1)
        series = [r.sharpy_ip() if sharpy else r.load(name) for r in runs]
        vals = [float(np.mean(v)) for v in series]
        trim = float(np.mean([v[0] for v in series]))
        m = float(np.mean(vals))
        ok = abs(m - paper) <= tol
        return Finding(verdict(ok), f"{m:.1f} N m (flight means {min(vals):.1f} .. "
                       f"{max(vals):.1f}, {len(vals)} flexible flights; trim value at t = 0: "
                       f"{trim:.1f})", {"mean": m, "trim": trim})
    return compute


# ---------------------------------------------------------------------------- trajectories
def _altitude(res: Results) -> Finding:
    runs = [r for r in _runs(res, min_t=10.0)
            if not (r.source == "vonkarman" and r.turbulence_case in ("regular", "severe"))]
    if not runs:
        raise NotComparable("no LES/Kaimal/VK-mild flight of >= 10 s")
    exc = [float(np.max(np.abs(r.arrays["position"][:, 2] - r.arrays["position"][0, 2])))
           for r in runs]
    med = float(np.median(exc))
    ok = 0.5 <= med <= 4.0 and max(exc) <= 6.0
    return Finding(verdict(ok), f"largest |z - 10 m| per flight: median {med:.2f} m, range "
                   f"{min(exc):.2f} .. {max(exc):.2f} m ({len(exc)} flights)",
                   {"median_excursion": med, "max_excursion": max(exc)})


def _final_climb(r):
    z = r.arrays["position"][:, 2]
    k = max(1, int(round(10.0 / r.dt)))
    return float(z[-k:].mean() - z[0])


def _vk_climb(res: Results) -> Finding:
    vals, others, parts = {}, {}, []
    for case in ("regular", "severe"):
        vk = _runs(res, "vonkarman", case, min_t=30.0)
        vals[case] = _final_climb(vk[0])
        o = [_final_climb(r) for s in ("les", "kaimal") for r in res.select("flexible", s, case)
             if r.t[-1] >= 30.0]
        others[case] = float(np.mean(o)) if o else float("nan")
        parts.append(f"VK {case} {vals[case]:+.2f} m (LES/Kaimal mean {others[case]:+.2f} m)")
    ok = all(vals[c] > 1.0 and not (others[c] >= vals[c]) for c in vals)
    return Finding(verdict(ok), "mean altitude of the last 10 s minus 10 m: " + ", ".join(parts),
                   {"vk": vals, "others": others})


def _heading_change(r):
    h = np.unwrap(r.arrays["heading"])
    return float(np.max(np.abs(h - h[0])))


def _les_lateral(res: Results) -> Finding:
    runs = _runs(res, "les", min_t=30.0, need=2)
    dy = [float(r.arrays["position"][-1, 1] - r.arrays["position"][0, 1]) for r in runs]
    turns = [r.case for r in runs if _heading_change(r) > np.pi / 2]
    both = min(dy) < 0 < max(dy)
    ok = both and bool(turns)
    return Finding(verdict(ok), f"final lateral drift {min(dy):+.0f} .. {max(dy):+.0f} m over "
                   f"{len(runs)} LES flights; turned back (> 90 deg): "
                   f"{', '.join(turns) or 'none'}", {"dy": dy, "turned": turns})


def _l23_uturn(res: Results) -> Finding:
    r = res.get("flexible", "L23")
    if r is None or r.t[-1] < 30.0:
        raise NotComparable("needs the flexible L23 flight of >= 30 s")
    dh = _heading_change(r)
    return Finding(verdict(dh > np.pi / 2), f"largest heading change {np.degrees(dh):.0f} deg",
                   {"heading_change_deg": float(np.degrees(dh))})


def _straight(res: Results) -> Finding:
    runs = _runs(res, "kaimal", min_t=30.0) + _runs(res, "vonkarman", min_t=30.0)
    dh = {r.case: float(np.degrees(_heading_change(r))) for r in runs}
    ok = max(dh.values()) < 30.0
    return Finding(verdict(ok), "largest heading change " + ", ".join(
        f"{k} {v:.0f} deg" for k, v in dh.items()), {"heading_change_deg": dh})


# ---------------------------------------------------------------------------- envelopes
def _envelopes(res, b, sources=("les", "kaimal", "vonkarman")):
    out = {}
    for s in sources:
        for c in TI_ORDER:
            runs = res.select("flexible", s, c)
            if runs:
                out[(s, c)] = pooled_envelope(runs, "torsion", b)
    return out


def _growth(res: Results) -> Finding:
    parts, ok, vals = [], True, {}
    for b in ("OOP", "IP"):
        env = _envelopes(res, b)
        for s, label in MODELS:
            areas = [env[(s, c)].area if (s, c) in env else np.nan for c in TI_ORDER]
            if np.isnan(areas).any():
                raise NotComparable(f"needs {label} flights of all three TI cases")
            vals[(b, s)] = areas
            mono = areas[0] < areas[1] < areas[2]
            ok &= mono
            parts.append(f"{b}-torsion {label}: " + " < ".join(f"{a:.3g}" for a in areas)
                         + ("" if mono else " (not monotonic)"))
    return Finding(verdict(ok), "hull areas [N^2 m^2] mild/regular/severe: " + "; ".join(parts),
                   {f"{b}/{s}": v for (b, s), v in vals.items()})


def _shape(res: Results) -> Finding:
    parts, ok, vals = [], True, {}
    env = _envelopes(res, "OOP")
    for s, label in MODELS:
        ratios = []
        for c in TI_ORDER:
            if (s, c) not in env:
                raise NotComparable(f"needs {label} flights of all three TI cases")
            et, eo = envelope_extents(env[(s, c)])
            ratios.append(eo / et)
        cv = float(np.std(ratios) / np.mean(ratios))
        vals[s] = ratios
        ok &= cv <= 0.35 and min(ratios) > 1.0
        parts.append(f"{label} " + "/".join(f"{r:.1f}" for r in ratios) + f" (cv {cv:.2f})")
    return Finding(verdict(ok), "OOP extent / torsion extent, mild/regular/severe: "
                   + "; ".join(parts), vals)


def _les_vs_kaimal(res: Results) -> Finding:
    parts, vals, ok = [], {}, True
    for b in ("OOP", "IP"):
        env = _envelopes(res, b, ("les", "kaimal"))
        ratios = []
        for c in TI_ORDER:
            if ("les", c) not in env or ("kaimal", c) not in env:
                raise NotComparable(f"needs LES and Kaimal flights of all three TI cases")
            ratios.append(envelope_extents(env[("les", c)])[1]
                          / envelope_extents(env[("kaimal", c)])[1])
        vals[b] = ratios
        ok &= all(1.5 <= r <= 2.6 for r in ratios) and ratios[0] < ratios[2]
        parts.append(f"{b} " + "/".join(f"{r:.2f}" for r in ratios))
    return Finding(verdict(ok), "LES / Kaimal envelope extent along the load axis, "
                   "mild/regular/severe: " + "; ".join(parts), vals)


def _vk_smallest(res: Results) -> Finding:
    parts, ok, vals = [], True, {}
    for b in ("OOP", "IP"):
        env = _envelopes(res, b)
        for c in TI_ORDER:
            a = {s: env[(s, c)].area for s, _ in MODELS if (s, c) in env}
            if len(a) < 3:
                raise NotComparable(f"needs all three models in the {c} case")
            smallest = min(a, key=a.get)
            ok &= smallest == "vonkarman"
            vals[f"{b}/{c}"] = a
            parts.append(f"{b} {c}: smallest {dict(MODELS)[smallest]}")
    return Finding(verdict(ok), "; ".join(parts), vals)


def _ip_negative_torsion(res: Results) -> Finding:
    out, vals = [], {}
    for s, label in MODELS:
        for c in TI_ORDER:
            runs = res.select("flexible", s, c)
            if not runs:
                continue
            tor = np.concatenate([r.load("torsion") for r in runs])
            ip = np.concatenate([r.load("IP") for r in runs])
            vals[f"{s}/{c}"] = {"torsion_at_max_ip": float(tor[np.argmax(ip)]),
                                "corr": float(np.corrcoef(tor, ip)[0, 1])}
    if not vals:
        raise NotComparable("no flexible flights")
    neg = [k for k, v in vals.items() if v["torsion_at_max_ip"] < 0]
    corr = np.array([v["corr"] for v in vals.values()])
    ok = len(neg) >= 0.75 * len(vals) and np.mean(corr) < 0
    out = (f"torsion at the largest IP is negative in {len(neg)} of {len(vals)} groups; "
           f"IP-torsion correlation {corr.min():+.2f} .. {corr.max():+.2f}")
    return Finding(verdict(ok), out, vals)


# ---------------------------------------------------------------------------- PDFs
def _tails(res: Results) -> Finding:
    parts, ok, vals = [], True, {}
    for s in ("les", "kaimal"):
        runs = _runs(res, s, "severe", min_t=10.0)
        pu = dimensional_increment_pdf([incident_speed(r) for r in runs], threshold=0.1)
        pm = dimensional_increment_pdf([r.load("OOP") for r in runs], threshold=7.5)
        vals[s] = {"du_kurtosis": pu["kurtosis"], "du_tail": pu["tail"],
                   "du_tail_gauss": pu["tail_gaussian"], "dm_kurtosis": pm["kurtosis"],
                   "dm_tail": pm["tail"], "dm_tail_gauss": pm["tail_gaussian"]}
        heavy = (pu["kurtosis"] > 3.5 and pm["kurtosis"] > 3.5 and pu["tail"] > 0
                 and pm["tail"] > 0 and pu["tail"] > pu["tail_gaussian"]
                 and pm["tail"] > pm["tail_gaussian"])
        ok &= heavy
        parts.append(f"{dict(MODELS)[s]}: kurtosis d|U| {pu['kurtosis']:.1f}, dOOP "
                     f"{pm['kurtosis']:.1f}; P(|d|U||>0.1) {pu['tail']:.2g} (Gauss "
                     f"{pu['tail_gaussian']:.2g}), P(|dOOP|>7.5) {pm['tail']:.2g} (Gauss "
                     f"{pm['tail_gaussian']:.2g})")
    return Finding(verdict(ok), "severe, increments over dt: " + "; ".join(parts), vals)


def _increment_std(res, source, case, what):
    runs = res.select("flexible", source, case)
    if not runs:
        raise NotComparable(f"needs flexible {source} {case} flights")
    d = np.concatenate([np.diff(incident_speed(r) if what == "u" else r.load("OOP"))
                        for r in runs])
    from scipy import stats as _st

    return float(d.std()), float(_st.kurtosis(d, fisher=False))


def _kaimal_intermittent(res: Results) -> Finding:
    k = _increment_std(res, "kaimal", "severe", "u")[1]
    l = _increment_std(res, "les", "severe", "u")[1]
    return Finding(verdict(k > l), f"kurtosis of d|U_inf| (severe): Kaimal {k:.1f}, LES {l:.1f}",
                   {"kaimal": k, "les": l})


def _vk_narrow(res: Results) -> Finding:
    parts, ok, vals = [], True, {}
    for c in TI_ORDER:
        try:
            s = {m: _increment_std(res, m, c, "m")[0] for m, _ in MODELS}
        except NotComparable:
            continue
        vals[c] = s
        ok &= s["vonkarman"] < min(s["les"], s["kaimal"])
        parts.append(f"{c}: " + ", ".join(f"{dict(MODELS)[m]} {v:.2f}" for m, v in s.items()))
    if not vals:
        raise NotComparable("needs all three models in at least one TI case")
    return Finding(verdict(ok), "std of dOOP over dt [N m]: " + "; ".join(parts), vals)


# ---------------------------------------------------------------------------- PSDs
def _psd(res, source, case, name, aircraft="flexible", min_t=60.0):
    runs = _runs(res, source, case, aircraft=aircraft, min_t=min_t)
    return mean_psd(runs, name)


def _torsion_plateau_peak(res: Results) -> Finding:
    vals, parts, ok = {}, [], True
    for s, label in MODELS:
        try:
            f, p = _psd(res, s, None, "torsion")
        except NotComparable:
            continue
        plateau = band_power(f, p, (0.03, 0.15)) / 0.12 / (band_power(f, p, (0.15, 0.5)) / 0.35)
        fk, prom = psd_peak(f, p, (0.8, 2.0))
        vals[s] = {"plateau_ratio": plateau, "peak_hz": fk, "prominence": prom}
        ok &= plateau < 3.0 and np.isfinite(fk) and abs(fk - 1.3) <= 0.2 and prom > 1.2
        parts.append(f"{label}: low/mid density ratio {plateau:.1f}, peak {fk:.2f} Hz "
                     f"(x{prom:.1f})")
    if not vals:
        raise NotComparable("needs flexible flights of >= 60 s")
    return Finding(verdict(ok), "; ".join(parts), vals)


def _secondary_peaks(res: Results) -> Finding:
    vals, parts = {}, []
    for s, label in MODELS:
        try:
            f, p = _psd(res, s, None, "torsion")
        except NotComparable:
            continue
        a = psd_peak(f, p, (0.25, 0.6))
        b = psd_peak(f, p, (3.2, 4.6))
        vals[s] = {"near_0.4": a, "near_3.92": b}
        parts.append(f"{label}: {a[0]:.2f} Hz (x{a[1]:.1f}), {b[0]:.2f} Hz (x{b[1]:.1f})")
    if not vals:
        raise NotComparable("needs flexible flights of >= 60 s")
    main = _torsion_plateau_peak(res).values
    ok = all(np.isfinite(v["near_0.4"][0]) and np.isfinite(v["near_3.92"][0])
             and max(v["near_0.4"][1], v["near_3.92"][1]) < main[s]["prominence"]
             for s, v in vals.items())
    return Finding(verdict(ok), "torsion PSD peaks in 0.25-0.6 and 3.2-4.6 Hz: "
                   + "; ".join(parts), vals)


def _oop_no_plateau(res: Results) -> Finding:
    vals, parts, ok = {}, [], True
    for s, label in MODELS:
        try:
            f, p = _psd(res, s, None, "OOP")
        except NotComparable:
            continue
        slope = spectral_slope(f, p, (0.03, 0.5))
        vals[s] = slope
        ok &= slope < -0.5
        parts.append(f"{label} {slope:.2f}")
    if not vals:
        raise NotComparable("needs flexible flights of >= 60 s")
    return Finding(verdict(ok), "OOP PSD log-log slope over 0.03-0.5 Hz: " + ", ".join(parts),
                   vals)


def _vk_psd_lower(res: Results) -> Finding:
    vals, parts = {}, []
    for name in ("torsion", "OOP", "IP"):
        fv, pv = _psd(res, "vonkarman", None, name)
        for s in ("les", "kaimal"):
            try:
                f, p = _psd(res, s, None, name)
            except NotComparable:
                continue
            r = band_power(f, p, (0.1, 3.0)) / band_power(fv, pv, (0.1, 3.0))
            vals[f"{s}/{name}"] = r
            parts.append(f"{name} {dict(MODELS)[s]}/VK {r:.1f}")
    if not vals:
        raise NotComparable("needs LES or Kaimal flights besides von Kármán")
    ok = all(3.0 <= v <= 30.0 for v in vals.values())
    return Finding(verdict(ok), "PSD power 0.1-3 Hz: " + ", ".join(parts), vals)


def _ti_pushes_up(res: Results) -> Finding:
    vals, parts, ok = {}, [], True
    for name in ("torsion", "OOP", "IP"):
        pw = []
        for c in TI_ORDER:
            f, p = _psd(res, "les", c, name)
            pw.append(band_power(f, p, (0.1, 1.0)))
        vals[name] = pw
        ok &= pw[0] < pw[1] < pw[2]
        parts.append(f"{name} " + " < ".join(f"{v:.3g}" for v in pw))
    return Finding(verdict(ok), "LES PSD power 0.1-1 Hz [(N m)^2], mild/regular/severe: "
                   + "; ".join(parts), vals)


# ---------------------------------------------------------------------------- stiff
def _stiff_range(res: Results) -> Finding:
    runs = _runs(res, "les", aircraft="stiff", min_t=10.0)
    oop = np.concatenate([r.load("OOP") for r in runs])
    lo, hi = float(oop.min()), float(oop.max())
    ok = -3000.0 <= lo <= -2000.0 and -1000.0 <= hi <= -300.0
    return Finding(verdict(ok), f"stiff OOP {lo:.0f} .. {hi:.0f} N m ({len(runs)} LES flights)",
                   {"min": lo, "max": hi})


def _stiff_positive_torsion(res: Results) -> Finding:
    runs = _runs(res, "les", aircraft="stiff", min_t=10.0)
    tor = np.concatenate([r.load("torsion") for r in runs])
    return Finding(verdict(tor.min() > 0), f"stiff torsion {tor.min():.2f} .. {tor.max():.2f} "
                   f"N m", {"min": float(tor.min()), "max": float(tor.max())})


def _stiff_psd(name, band, rule):
    def compute(res: Results) -> Finding:
        fs, ps = _psd(res, "les", None, name, aircraft="stiff")
        ff, pf = _psd(res, "les", None, name)
        r = band_power(fs, ps, band) / band_power(ff, pf, band)
        extra, ok = {}, rule(r)
        text = f"stiff / flexible PSD power {band[0]:g}-{band[1]:g} Hz: {r:.2f}"
        if name == "OOP":
            slope = spectral_slope(fs, ps, (1.0, 5.0))
            extra["slope_stiff"] = slope
            ok = ok and -2.3 <= slope <= -1.1
            text += f"; stiff slope 1-5 Hz {slope:.2f} (-5/3 = -1.67)"
        return Finding(verdict(ok), text, {"ratio": r, **extra})
    return compute


def _stiff_ip_smaller(res: Results) -> Finding:
    s = np.concatenate([r.load("IP") for r in _runs(res, "les", aircraft="stiff", min_t=10.0)])
    f = np.concatenate([r.load("IP") for r in _runs(res, "les", min_t=10.0)])
    return Finding(verdict(s.std() < f.std()), f"IP std stiff {s.std():.1f}, flexible "
                   f"{f.std():.1f} N m", {"stiff": float(s.std()), "flexible": float(f.std())})


# ---------------------------------------------------------------------------- Kaimal jumps
def _kaimal_jumps(res: Results) -> Finding:
    from scipy.signal import butter, sosfiltfilt

    vals, parts = {}, []
    for r in _runs(res, "kaimal", min_t=30.0):
        h = np.unwrap(r.arrays["heading"])
        off = np.abs(h - np.pi) > np.radians(2.0)
        if off.sum() < 40 or (~off).sum() < 40:
            continue
        sos = butter(2, 1.0, btype="high", fs=1.0 / r.dt, output="sos")
        hp = sosfiltfilt(sos, r.load("torsion"))
        ratio = float(np.std(hp[off]) / np.std(hp[~off]))
        vals[r.case] = ratio
        parts.append(f"{r.case} {ratio:.1f}")
    if not vals:
        raise NotComparable("no Kaimal flight both on and > 2 deg off the mean-wind heading "
                            "for >= 1 s")
    ok = np.median(list(vals.values())) > 1.5
    return Finding(verdict(ok), "torsion rms above 1 Hz off / on the mean-wind heading "
                   "(> 2 deg): " + ", ".join(parts), vals)


# ---------------------------------------------------------------------------- 58 %
def _difference_58(kind):
    def compute(res: Results) -> Finding:
        vals = {}
        for c in TI_ORDER:
            les = res.select("flexible", "les", c)
            vk = res.select("flexible", "vonkarman", c)
            if not les or not vk:
                continue
            a = np.concatenate([r.load("OOP") for r in les])
            b = np.concatenate([r.load("OOP") for r in vk])
            if kind == "std":
                vals[c] = a.std() / b.std() - 1
            elif kind == "extent":
                vals[c] = np.ptp(a) / np.ptp(b) - 1
            elif kind == "peak":          # peak |OOP|, the moment's magnitude
                vals[c] = np.abs(a).max() / np.abs(b).max() - 1
            else:                         # peak |OOP - mean|, the largest excursion
                vals[c] = np.abs(a - a.mean()).max() / np.abs(b - b.mean()).max() - 1
        if not vals:
            raise NotComparable("needs LES and von Kármán flights of one TI case")
        pooled = float(np.mean(list(vals.values())))
        ok = abs(pooled - 0.58) <= 0.15
        return Finding(verdict(ok), f"{100 * pooled:+.0f} % (mean over cases; " + ", ".join(
            f"{c} {100 * v:+.0f} %" for c, v in vals.items()) + ")",
            {k: float(v) for k, v in vals.items()} | {"mean": pooled})
    return compute


# ---------------------------------------------------------------------------- the list
CLAIMS: tuple = (
    Claim("mean-torsion", "5.2, fig. 10", "torsion fluctuates around a mean of 3.5 N m for all "
          "three models", "reproduced if the mean over flexible flights is within 3.5 +- 1.5 N m",
          _mean_load("torsion", 3.5, 1.5)),
    Claim("mean-oop", "5.2, fig. 10", "OOP root moment mean around -1700 N m",
          "reproduced if within -1700 +- 170 N m (10 %)", _mean_load("OOP", -1700.0, 170.0)),
    Claim("mean-ip-physical", "5.2, fig. 10", "IP root moment mean around 370 N m (compared "
          "with our physical, frame-independent in-plane moment)",
          "reproduced if within 370 +- 55 N m (15 %)", _mean_load("IP", 370.0, 55.0)),
    Claim("mean-ip-sharpy", "5.2, fig. 10", "IP root moment mean around 370 N m (compared with "
          "SHARPy's element-centre formula, the kind of number the paper reports)",
          "reproduced if within 370 +- 55 N m (15 %)", _mean_load("IP", 370.0, 55.0, True)),
    Claim("altitude", "5.2, fig. 8", "altitude kept around 10 m with dives and jumps of 1-3 m",
          "reproduced if the median over LES, Kaimal and VK-mild flights of the largest "
          "|z - 10 m| is 0.5-4 m and none exceeds 6 m", _altitude),
    Claim("vk-climb", "5.2, fig. 8", "von Kármán regular and severe gain altitude (inertia "
          "relief from perfect spanwise coherence)", "reproduced if VK2 and VK3 end > 1 m above "
          "10 m (mean of the last 10 s) and above the LES/Kaimal mean of their case", _vk_climb),
    Claim("les-lateral", "5.2, fig. 8", "LES trajectories deviate right and left with the "
          "initial offset, some making a full U-turn", "reproduced if the final lateral drifts "
          "of the LES flights have both signs and at least one turns by > 90 deg",
          _les_lateral),
    Claim("l23-uturn", "5.2, fig. 9", "L23 (regular, Y = 50 m) makes a U-turn",
          "reproduced if its heading changes by > 90 deg", _l23_uturn),
    Claim("k-vk-straight", "5.2, fig. 8", "Kaimal and von Kármán trajectories nearly straight",
          "reproduced if no K or VK flight turns by more than 30 deg", _straight),
    Claim("envelope-growth", "5.2, figs. 11-12", "load envelopes expand with turbulence "
          "intensity", "reproduced if the OOP- and IP-torsion hull areas grow mild < regular < "
          "severe for every model", _growth),
    Claim("envelope-shape", "5.2, fig. 11", "envelope shape consistent across TI, stretched "
          "along OOP", "reproduced if OOP/torsion extent ratio > 1 with coefficient of "
          "variation <= 0.35 over TI for every model", _shape),
    Claim("les-twice-kaimal", "5.2, figs. 11-12", "LES envelope boundaries twice those of "
          "Kaimal, the difference growing with TI", "reproduced if the LES/Kaimal extent "
          "along OOP and IP is 1.5-2.6 in every case and grows from mild to severe",
          _les_vs_kaimal),
    Claim("vk-smallest", "5.2, figs. 11-12", "von Kármán gives the smallest envelopes, for OOP "
          "and IP", "reproduced if the VK hull area is the smallest of the three in every case",
          _vk_smallest),
    Claim("ip-negative-torsion", "5.2, fig. 12", "the larger in-plane moments occur at "
          "negative root torsion", "reproduced if the torsion at the largest IP is negative in "
          ">= 75 % of the (model, case) groups and IP and torsion are anti-correlated",
          _ip_negative_torsion),
    Claim("heavy-tails", "5.2, fig. 13", "severe case: heavy-tailed increment PDFs beyond "
          "|dU| > 0.1 m/s and |dM_OOP| > 7.5 N m", "reproduced if, for LES and Kaimal severe, "
          "the kurtosis of both increments is > 3.5 and P(|d| > threshold) exceeds the "
          "Gaussian's", _tails),
    Claim("kaimal-more-intermittent", "5.2, fig. 13", "Kaimal incident-velocity increments "
          "more intermittent than LES", "reproduced if the kurtosis of d|U_inf| (severe) is "
          "larger for Kaimal", _kaimal_intermittent),
    Claim("vk-narrow-pdf", "5.2, fig. 13", "von Kármán load-increment PDF much narrower",
          "reproduced if the std of dOOP is smallest for VK in every case", _vk_narrow),
    Claim("torsion-psd", "5.2, fig. 14", "torsion PSD: low-frequency plateau, peak near 1.3 Hz "
          "(mode II)", "reproduced if the mean PSD density 0.03-0.15 Hz is < 3x that of "
          "0.15-0.5 Hz and the largest peak in 0.8-2 Hz is at 1.3 +- 0.2 Hz, > 1.2x its "
          "neighbourhood, for every model", _torsion_plateau_peak),
    Claim("torsion-psd-secondary", "5.2, fig. 14", "modes I (0.4 Hz) and V (3.92 Hz) less "
          "recognisable", "reproduced if there are peaks in 0.25-0.6 and 3.2-4.6 Hz, less "
          "prominent than the main one", _secondary_peaks),
    Claim("oop-psd", "5.2, fig. 14", "OOP PSD follows a smoother slope, no plateau",
          "reproduced if its log-log slope over 0.03-0.5 Hz is steeper than -0.5 for every "
          "model", _oop_no_plateau),
    Claim("vk-psd-lower", "5.2, fig. 14", "von Kármán load PSDs about an order of magnitude "
          "below LES and Kaimal", "reproduced if LES/VK and Kaimal/VK power 0.1-3 Hz is 3-30 for "
          "torsion, OOP and IP", _vk_psd_lower),
    Claim("psd-ti", "5.2, fig. 14", "higher TI pushes the load PSDs up (clearest 0.1-1 Hz, "
          "LES)", "reproduced if the LES power 0.1-1 Hz grows mild < regular < severe for "
          "every load", _ti_pushes_up),
    Claim("stiff-oop-range", "5.3, fig. 15", "stiff aircraft: OOP from -500 to -2500 N m",
          "reproduced if the stiff LES OOP minimum is in -3000..-2000 and maximum in "
          "-1000..-300 N m", _stiff_range),
    Claim("stiff-positive-torsion", "5.3, fig. 15", "stiff aircraft: only positive torsion",
          "reproduced if the stiff LES torsion never goes below 0", _stiff_positive_torsion),
    Claim("stiff-torsion-psd", "5.3, fig. 16", "stiff torsion PSD an order of magnitude below "
          "the flexible one, most at low frequency", "reproduced if stiff/flexible torsion power "
          "0.03-1 Hz <= 0.3", _stiff_psd("torsion", (0.03, 1.0), lambda r: r <= 0.3)),
    Claim("stiff-oop-psd", "5.3, fig. 16", "stiff OOP PSD higher over mid-range frequencies, "
          "keeping the -5/3 slope", "reproduced if stiff/flexible OOP power 1-5 Hz > 1 and the "
          "stiff slope over 1-5 Hz is -2.3..-1.1", _stiff_psd("OOP", (1.0, 5.0), lambda r: r > 1)),
    Claim("stiff-ip-smaller", "5.3, fig. 16", "stiff IP fluctuations smaller",
          "reproduced if the stiff IP std (LES) is below the flexible one", _stiff_ip_smaller),
    Claim("kaimal-jumps", "5.2 and 6", "Kaimal: load jumps once the aircraft leaves the "
          "mean-wind direction (after about 12.5 s)", "reproduced if the median ratio of the "
          "torsion rms above 1 Hz off/on heading (2 deg) exceeds 1.5", _kaimal_jumps),
    Claim("diff58-std", "abstract", "58 % LES vs von Kármán difference in wing-root bending "
          "(candidate: OOP standard deviation ratio - 1)", "reproduced if 58 +- 15 %",
          _difference_58("std")),
    Claim("diff58-extent", "abstract", "58 % LES vs von Kármán difference in wing-root bending "
          "(candidate: OOP envelope extent ratio - 1)", "reproduced if 58 +- 15 %",
          _difference_58("extent")),
    Claim("diff58-peak", "abstract", "58 % LES vs von Kármán difference in wing-root bending "
          "(candidate: peak |OOP| ratio - 1)", "reproduced if 58 +- 15 %", _difference_58("peak")),
    Claim("diff58-excursion", "abstract", "58 % LES vs von Kármán difference in wing-root "
          "bending (candidate: largest |OOP - mean| ratio - 1)", "reproduced if 58 +- 15 %",
          _difference_58("excursion")),
)


def evaluate(results: Results, claims=CLAIMS) -> list:
    """(claim, finding) for every claim; missing data gives "not comparable"."""
    out = []
    for c in claims:
        try:
            f = c.compute(results)
        except NotComparable as exc:
            f = Finding("not comparable", "-", note=str(exc))
        except ValueError as exc:               # records too short for a statistic
            f = Finding("not comparable", "-", note=f"{type(exc).__name__}: {exc}")
        out.append((c, f))
    return out
