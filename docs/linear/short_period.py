"""Is there one short-period mode? Low-order ERA of the nonlinear elevator-pulse response of
the flexible HALE, by output set, window and order (issue 15; docs/linear/README.md,
"Flight dynamics").

Run from the repository root: ``python docs/linear/short_period.py`` (~20 CPU-s: the two
30 s nonlinear flights of a ±1° one-step elevator pulse, FSI 1e-6, as the identification
flies them). Writes ``docs/linear/short_period.json``.

The central difference of the two flights, projected on the symmetric outputs, low-passed at
2 Hz (4th-order Butterworth, zero phase: the raw pitch rate is dominated by lightly damped
14-20 Hz content), is realised by ERA at orders 4 ... 12 from windows of 4 and 8 s, for the
outputs alpha, q, (alpha, q) and (alpha, q, pitch, vertical speed); the oscillatory modes of
0.3-2 Hz are listed. A short period would be one mode found at the same frequency and
damping whatever the order, window and outputs.
"""

from __future__ import annotations

import functools
import json
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DT = 0.025
OUTPUT_SETS = (("alpha",), ("q",), ("alpha", "q"), ("alpha", "q", "pitch", "vertical_speed"))


def main():
    from scipy.signal import butter, filtfilt

    from gustenv.envs.cache import get_model, get_trim
    from gustenv.linear import era, impulse_responses
    from gustenv.linear.build import DEFAULT_FSI_TOL, _make_sim
    from gustenv.linear.channels import OUTPUTS

    c0 = time.process_time()
    cm = get_model("flexible")
    tr = get_trim(cm, airspeed=10.0, rho=1.225, gravity=9.81, dt=DT, wake_panels=20)
    make_sim = functools.partial(_make_sim, cm, tr, DT, 20, DEFAULT_FSI_TOL)
    Y = impulse_responses(make_sim, 1200, inputs=("elevator",)).Y[:, :, 0]   # per rad
    b, a = butter(4, 2.0, fs=1.0 / DT)
    Yf = filtfilt(b, a, Y, axis=0)
    rows = []
    for names in OUTPUT_SETS:
        y = Yf[:, [OUTPUTS.index(k) for k in names]][:, :, None]
        for window in (4.0, 8.0):
            n = int(round(window / DT))
            for order in (4, 6, 8, 10, 12):
                r = era(y[:n + 1], order=order, check_stable=False, dt=DT,
                        row_lags=np.arange(n // 2), col_lags=np.arange(n // 2 - 3))
                s = np.log(np.linalg.eigvals(r.A).astype(complex)) / DT
                f = np.abs(s) / (2 * np.pi)
                keep = (s.imag > 0) & (f > 0.3) & (f < 2.0)
                rows.append({"outputs": list(names), "window_s": window, "order": order,
                             "modes": [{"frequency_hz": float(abs(x) / (2 * np.pi)),
                                        "damping": float(-x.real / abs(x))}
                                       for x in sorted(s[keep], key=abs)]})
    modes = [m for r in rows for m in r["modes"]]
    f = np.array([m["frequency_hz"] for m in modes])
    z = np.array([m["damping"] for m in modes])
    res = {"command": "python docs/linear/short_period.py", "fits": rows,
           "spread": {"frequency_hz": [float(f.min()), float(f.max())],
                      "damping": [float(z.min()), float(z.max())], "modes": len(modes)},
           "cpu_s": time.process_time() - c0}
    (HERE / "short_period.json").write_text(json.dumps(res, indent=1) + "\n")
    for r in rows:
        print(",".join(r["outputs"]), r["window_s"], r["order"],
              " ".join(f"{m['frequency_hz']:.2f} Hz/{m['damping']:.2f}" for m in r["modes"]))
    print("spread:", res["spread"], f"{res['cpu_s']:.0f} CPU-s")


if __name__ == "__main__":
    main()
