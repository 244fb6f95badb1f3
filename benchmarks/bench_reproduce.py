"""Flight throughput of a reproduction (issue 19): reads the per-flight records a
`gustenv reproduce` run wrote (``DIR/runs/<aircraft>/<case>.json``) and prints a markdown
table: flights, median wall seconds per coupled step, median FSI iterations, the wall time of
one 120 s flight (4,800 steps) at that rate, and the whole matrix (21 flexible + 15 stiff
flights) on 1 and 2 processes. State the machine load with the figures: the records hold the
time each flight really took, whatever else ran beside it.

    python benchmarks/bench_reproduce.py DIR [DIR ...]
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np

STEPS_120S = 4800
MATRIX_FLIGHTS = 36


def records(folders) -> list:
    out = []
    for folder in folders:
        for p in sorted(Path(folder).glob("runs/*/*.json")):
            with open(p) as f:
                r = json.load(f)
            if r.get("steps", 0) >= 40:
                out.append(r)
    return out


def main(argv) -> int:
    if not argv:
        print(__doc__)
        return 2
    recs = records(argv)
    if not recs:
        print(f"no flight records of >= 40 steps under {argv}")
        return 1
    groups: dict = {}
    for r in recs:
        aircraft, case = r["task"].split("/")
        source = "LES" if case.startswith("L") else ("von Kármán" if case.startswith("VK")
                                                     else "Kaimal")
        groups.setdefault((aircraft, source), []).append(r)
    print(f"machine: {os.cpu_count()} logical cores; load average now "
          f"{os.getloadavg()[0]:.1f}\n")
    print("| aircraft | wind | flights | median s per step | median FSI iterations | "
          "120 s flight [min] |")
    print("|---|---|---|---|---|---|")
    for (a, s), rs in sorted(groups.items()):
        sps = float(np.median([r["s_per_step"] for r in rs]))
        fsi = float(np.median([r["mean_fsi"] for r in rs]))
        print(f"| {a} | {s} | {len(rs)} | {sps:.4f} | {fsi:.2f} | {sps * STEPS_120S / 60:.1f} |")
    sps = float(np.median([r["s_per_step"] for r in recs]))
    total = sps * STEPS_120S * MATRIX_FLIGHTS
    print(f"\nall flights: median {sps:.4f} s per step; the matrix ({MATRIX_FLIGHTS} x "
          f"{STEPS_120S} steps) at that rate: {total / 3600:.2f} h on one process, "
          f"{total / 7200:.2f} h on two (target <= 0.5 h on 2 cores)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
