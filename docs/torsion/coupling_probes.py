"""The flexible HALE's gust torsion against SHARPy under changes of the coupling numerics.

Beam steps solved to convergence at every FSI iteration, no Newmark damping, exact UVLM solves
with an FSI tolerance of 1e-6, and Aitken relaxation instead of IQN-ILS: prints the table row
of each (as in ``probes.py``).

    PYTHONPATH=$PWD python docs/torsion/coupling_probes.py
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gust_torsion  # noqa: E402


def main():
    from gustenv.aero import UVLMNumerics

    ref = gust_torsion.sharpy_run("flexible")
    variants = (("beam converged", {"beam_iterations": "converged"}),
                ("damping 0", {"damping": 0.0}),
                ("exact UVLM, FSI tol 1e-6", {"numerics": UVLMNumerics.exact(),
                                              "fsi_tol": 1e-6}),
                ("Aitken coupling", {"coupling": "aitken"}))
    print("| preset | variant | torsion peak [N m] | at [s] | rel RMS | r |\n|---|---|---|---|---|---|")
    for name, kw in variants:
        c = gust_torsion.compare(gust_torsion.fly("flexible", **kw), ref)
        print(f"| flexible | {name} | {c['peak']:+.2f} | {c['t_peak']:.3f} | {c['rel_rms']:.3f} | "
              f"{c['corr']:.3f} |", flush=True)


if __name__ == "__main__":
    main()
