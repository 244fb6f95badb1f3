"""Candidate causes of the gust-torsion difference against SHARPy, each switched in turn.

Every probe flies the SHARPy gust case (:mod:`gust_torsion`) with one change to how the
unsteady (apparent-mass) force ρ A Γ̇ n reaches the beam, and prints the torsion metrics. The
changes are made by wrapping the station-load kernel (``gustenv.aero._geometry.station_loads``)
for the run, so the library itself is untouched:

* ``base``: as shipped — ring centroid, the trailing-edge row at half area on its leading
  segment (SHARPy's distribution, ``PostProc::calculate_dynamic_forces``);
* ``previous``: the trailing-edge row at full area at its ring centroid (before this fix);
* ``no_unsteady``: the unsteady force removed from the beam loads (SHARPy's DynamicCoupled
  default, ``include_unsteady_force_contribution = False``);
* ``gdot1``: first-order backward Γ̇ instead of second order — SHARPy's inside the FSI loop
  (``Aerogrid.compute_gamma_dot`` differences against the last converged step only), so with
  ``base`` this is SHARPy's unsteady force without its filter;
* ``sharpy_filter``: ``gdot1`` and SHARPy's ``gamma_dot_filtering`` (6, made odd: 7, the value
  of SHARPy's HALE cases): ``StepUvlm.filter_gamma_dot`` replaces every panel's Γ̇ by the last
  sample of ``scipy.signal.wiener`` over its history (the filtered Γ̇ of every earlier step,
  then the current raw one), a centred window applied at the end of the record.

    PYTHONPATH=$PWD python docs/torsion/probes.py [--probes base previous ...]
        [--presets flexible stiff sharpy] [--out PREFIX]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from gustenv.aero import UVLMNumerics

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gust_torsion  # noqa: E402

PROBES = ("base", "previous", "no_unsteady", "gdot1", "sharpy_filter")


def _wrap(kind):
    from gustenv.aero import _geometry, forces

    original = _geometry.station_loads

    def station_loads(s0, s1, seg_col, seg_spanwise, seg_force, seg_point, p0, m, n, unsteady,
                      points, ref, out_f, out_m):
        u, x = unsteady.copy(), points.copy()
        sl = slice(p0, p0 + m * n)
        uu, xx = u[sl].reshape(m, n, 3), x[sl].reshape(m, n, 3)
        if kind == "no_unsteady":
            uu[:] = 0.0
        elif kind == "previous":
            if m < 3:
                raise ValueError(f"the 'previous' probe needs M >= 3; got {m}")
            xx[-1] = 2 * xx[-2] - xx[-3]          # the trailing-edge ring's centroid
            uu[-1] *= 2.0                           # its full area
        u[sl], x[sl] = uu.reshape(-1, 3), xx.reshape(-1, 3)
        return original(s0, s1, seg_col, seg_spanwise, seg_force, seg_point, p0, m, n, u, x,
                        ref, out_f, out_m)

    probe = type(_geometry)("_geometry_probe")
    probe.__dict__.update(_geometry.__dict__)
    probe.station_loads = station_loads
    forces._geometry = probe
    return lambda: setattr(forces, "_geometry", _geometry)


def _wiener_last(series, window):
    """Last row of ``scipy.signal.wiener(series[:, i], window)`` for every column i at once
    (the same arithmetic: zero-padded centred moving mean and variance, noise = the mean of
    the local variances over the record)."""
    h = window // 2
    pad = np.zeros((h, series.shape[1]))
    x = np.vstack([pad, series, pad])
    c1 = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x, axis=0)])
    c2 = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x * x, axis=0)])
    n = series.shape[0]
    mean = (c1[window:window + n] - c1[:n]) / window
    var = (c2[window:window + n] - c2[:n]) / window - mean * mean
    noise = var.mean(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        last = (series[-1] - mean[-1]) * (1 - noise / var[-1]) + mean[-1]
    return np.where(var[-1] < noise, mean[-1], last)


def _wrap_filter(window=7):
    """SHARPy's Wiener filter of Γ̇ on UVLM._gamma_dot (first-order Γ̇ underneath)."""
    from gustenv.aero.uvlm import UVLM

    gamma_dot, advance = UVLM._gamma_dot, UVLM.advance    # restored by undo()

    def filtered(self, gamma):
        raw = (gamma - self._hist[0]) / self.dt          # SHARPy's first-order Γ̇
        hist = self.__dict__.setdefault("_probe_gd", [np.zeros_like(raw)])
        out = _wiener_last(np.vstack(hist + [raw]), window)
        bad = ~np.isfinite(out)
        out[bad] = raw[bad]                     # a constant window: 0/0 in wiener
        self._probe_last = out
        return out

    def advance_(self, t=None):
        if hasattr(self, "_probe_last"):
            self._probe_gd.append(self._probe_last)
        return advance(self, t)

    UVLM._gamma_dot, UVLM.advance = filtered, advance_

    def undo():
        UVLM._gamma_dot, UVLM.advance = gamma_dot, advance
    return undo


def run(kind, preset, dt=0.025):
    """Fly the gust case with probe ``kind``; returns :func:`gust_torsion.fly`'s dict."""
    undo = (_wrap(kind) if kind in ("previous", "no_unsteady")
            else _wrap_filter() if kind == "sharpy_filter" else (lambda: None))
    try:
        opts = ({"numerics": replace(UVLMNumerics.coupled(), gamma_dot_order=1)}
                if kind == "gdot1" else {})
        return gust_torsion.fly(preset, dt, **opts)
    finally:
        undo()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--probes", nargs="+", default=list(PROBES), choices=PROBES)
    p.add_argument("--presets", nargs="+", default=["flexible", "stiff", "sharpy"])
    p.add_argument("--out", type=Path, help="write each history to OUT_<probe>_<preset>.csv")
    args = p.parse_args(argv)
    print("| preset | probe | torsion peak [N m] | at [s] | SHARPy peak | at [s] | rel RMS | r "
          "| OOP rel RMS |\n|---|---|---|---|---|---|---|---|---|")
    for preset in args.presets:
        ref = gust_torsion.sharpy_run(preset)
        for kind in args.probes:
            ours = run(kind, preset)
            c = gust_torsion.compare(ours, ref)
            o = gust_torsion.compare(ours, ref, "oop")
            print(f"| {preset} | {kind} | {c['peak']:+.2f} | {c['t_peak']:.3f} | "
                  f"{c['ref_peak']:+.2f} | {c['ref_t_peak']:.3f} | {c['rel_rms']:.3f} | "
                  f"{c['corr']:.3f} | {o['rel_rms']:.3f} |", flush=True)
            if args.out:
                np.savetxt(f"{args.out}_{kind}_{preset}.csv",
                           np.column_stack([ours["t"], ours["torsion"], ours["oop"]]),
                           delimiter=",", header="t_s,torsion_Nm,oop_Nm", comments="")


if __name__ == "__main__":
    main()
