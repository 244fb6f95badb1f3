"""Print the combined Markdown table of the committed leaderboards (README, docs/benchmark/README).

    python docs/benchmark/combined_table.py [HALE-VK-regular HALE-Kaimal-severe HALE-LES-regular]

One row per controller found in every task's ``leaderboard.csv`` (the cross-source table: an
agent trained on one source flown on the others): OOP RMS (mean ± 95 %) and the changes of the
OOP and torsion RMS against open loop per task, then the largest altitude deviation and the
terminations of each task.
"""

import csv
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def rows(task: str) -> dict:
    with open(HERE / task / "leaderboard.csv", newline="") as f:
        return {r["controller"]: r for r in csv.DictReader(f)}


def main(tasks) -> int:
    data = [rows(t) for t in tasks]
    short = [t.removeprefix("HALE-") for t in tasks]
    head = ["controller"]
    for s in short:
        head += [f"{s} OOP RMS [N m]", f"{s} Δ OOP / Δ torsion"]
    head += [f"max alt. dev. {' / '.join(short)} [m]", f"terminations {' + '.join(short)}"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for name in data[0]:
        if not all(name in d for d in data):
            continue
        cells = [name]
        for d in data:
            r = d[name]
            cells += [f"{float(r['oop_rms']):.1f} ± {float(r['oop_rms_ci95']):.1f}",
                      f"{float(r['oop_rms_change_pct']):+.1f} % / "
                      f"{float(r['torsion_rms_change_pct']):+.1f} %"]
        cells.append(" / ".join(f"{float(d[name]['max_altitude_deviation']):.1f}" for d in data))
        cells.append(" + ".join(f"{int(float(d[name]['terminations']))}/{d[name]['episodes']}"
                                for d in data))
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["HALE-VK-regular", "HALE-Kaimal-severe", "HALE-LES-regular"]))
