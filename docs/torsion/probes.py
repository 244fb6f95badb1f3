"""Candidate causes of the gust-torsion difference against SHARPy, each switched in turn.

Every probe flies the SHARPy gust case (:mod:`gust_torsion`) with one change to how the
unsteady (apparent-mass) force reaches the beam, and prints the torsion metrics. The changes are
made by wrapping the station-load kernel (``gustenv.aero._geometry.station_loads``), so the
library itself is untouched:

* ``base``: as shipped — ρ A Γ̇ n at the ring centroid, half to each side's station;
* ``no_unsteady``: the unsteady force removed from the beam loads (SHARPy's DynamicCoupled
  default, ``include_unsteady_force_contribution = False``);
* ``sharpy_vertices``: SHARPy's distribution (UVLM ``PostProc::calculate_dynamic_forces``): a
  quarter to each ring vertex, the trailing-edge row's two trailing vertices skipped (half of
  that row's force dropped, the rest at its leading segment);
* ``panel_centroid``: at the panel (not ring) centroid, a quarter panel ahead;
* ``gdot1``: first-order backward Γ̇ instead of second order (SHARPy's inside the FSI loop:
  ``Aerogrid.compute_gamma_dot`` differences against the last converged step only);
* ``sharpy``: ``sharpy_vertices`` and ``gdot1`` together.

    PYTHONPATH=$PWD python docs/torsion/probes.py [--probes base no_unsteady ...]
        [--presets flexible stiff sharpy]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gust_torsion  # noqa: E402

PROBES = ("base", "no_unsteady", "sharpy_vertices", "panel_centroid", "gdot1", "sharpy")


def _wrap(kind):
    from gustenv.aero import _geometry, forces

    original = _geometry.station_loads

    def station_loads(s0, s1, seg_col, seg_spanwise, seg_force, seg_point, p0, m, n, unsteady,
                      centroid, ref, out_f, out_m):
        u = unsteady.copy()
        x = centroid.copy()
        sl = slice(p0, p0 + m * n)
        cu = centroid[sl].reshape(m, n, 3)
        if m > 1:
            dc = np.empty_like(cu)
            dc[:-1] = cu[1:] - cu[:-1]
            dc[-1] = dc[-2]
        else:
            dc = np.zeros_like(cu)
        uu = u[sl].reshape(m, n, 3)
        xx = x[sl].reshape(m, n, 3)
        if kind == "no_unsteady":
            uu[:] = 0.0
        elif kind in ("sharpy_vertices", "sharpy"):
            uu[-1] *= 0.5
            xx[-1] = cu[-1] - 0.5 * dc[-1]
        elif kind == "panel_centroid":
            xx[:] = cu - 0.25 * dc
        u[sl] = uu.reshape(-1, 3)
        x[sl] = xx.reshape(-1, 3)
        return original(s0, s1, seg_col, seg_spanwise, seg_force, seg_point, p0, m, n, u, x,
                        ref, out_f, out_m)

    forces._geometry = type(_geometry)("_geometry_probe")
    forces._geometry.__dict__.update(_geometry.__dict__)
    forces._geometry.station_loads = station_loads
    return lambda: setattr(forces, "_geometry", _geometry)


def run(kind, preset, dt=0.025):
    undo = (lambda: None) if kind in ("base", "gdot1") else _wrap(kind)
    try:
        opts = {"uvlm_options": {"gamma_dot_order": 1}} if kind in ("gdot1", "sharpy") else {}
        return gust_torsion.fly(preset, dt, **opts)
    finally:
        undo()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--probes", nargs="+", default=list(PROBES), choices=PROBES)
    p.add_argument("--presets", nargs="+", default=["flexible", "stiff", "sharpy"])
    p.add_argument("--out", type=Path, help="write each torsion history to OUT_<probe>_<preset>.csv")
    args = p.parse_args(argv)
    for preset in args.presets:
        ref = gust_torsion.sharpy_run(preset)
        for kind in args.probes:
            ours = run(kind, preset)
            c = gust_torsion.compare(ours, ref)
            o = gust_torsion.compare(ours, ref, "oop")
            print(f"{preset:9s} {kind:16s} torsion peak {c['peak']:+7.2f} at {c['t_peak']:.3f} s "
                  f"(SHARPy {c['ref_peak']:+7.2f} at {c['ref_t_peak']:.3f})  rel RMS "
                  f"{c['rel_rms']:.3f}  r {c['corr']:.3f} | OOP rel RMS {o['rel_rms']:.3f}",
                  flush=True)
            if args.out:
                np.savetxt(f"{args.out}_{kind}_{preset}.csv",
                           np.column_stack([ours["t"], ours["torsion"], ours["oop"]]),
                           delimiter=",", header="t_s,torsion_Nm,oop_Nm", comments="")


if __name__ == "__main__":
    main()
