"""Phugoid and short period of the linear model against time-domain identification on the
nonlinear model's elevator-pulse response (issue 15).

Run from the repository root: ``python docs/linear/flight_modes.py`` (seconds: it reads the
linear model and its stored pulse responses from the disk cache, built by
``python docs/linear/make_rom.py`` if missing). Writes ``docs/linear/flight_modes.json``.

Data: the central difference of the two nonlinear flights with a +-1 deg one-step elevator
pulse (30 s, FSI tolerance 1e-6; ``gustenv.linear.identification``), the pitch rate q and
the airspeed. Two identifications independent of the model's 189-state six-input balanced
realisation:

- phugoid: a least-squares fit (:func:`scipy.optimize.curve_fit`) of one damped sinusoid
  plus one real exponential to the airspeed response over t = 8 ... 30 s (after the fast
  modes have died out);
- the modes below 4 Hz: single-input ERA (elevator -> q, airspeed, alpha, pitch) of the
  response low-passed at 4 Hz (zero-phase), at low orders 6 ... 12; a mode found at every
  order with the same frequency and damping is identified, the spread over the orders is
  the identification's uncertainty. Listed against the model's modes with a q share > 5 %.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DT = 0.025


def continuous(z):
    return np.log(np.asarray(z, dtype=complex)) / DT


def describe(s: complex) -> dict:
    wn = abs(s)
    return {"frequency_hz": wn / (2 * np.pi), "damping": -s.real / wn,
            "period_s": 2 * np.pi / abs(s.imag) if abs(s.imag) > 1e-12 else float("inf")}


def main():
    from scipy.optimize import curve_fit
    from scipy.signal import butter, filtfilt

    from gustenv.envs.cache import cache_dir
    from gustenv.linear import era, linearise
    from gustenv.linear.channels import OUTPUTS
    from gustenv.linear.identification import mirror_matrix

    lin = linearise("flexible")
    folder = cache_dir(None) / "linear" / "pulses"
    stem = sorted(folder.glob("*_elevator.npy"), key=lambda p: p.stat().st_mtime)[-1]
    Y = np.load(stem)
    Y = 0.5 * (Y + Y @ mirror_matrix().T)         # symmetric projection, as the build does
    i = {k: j for j, k in enumerate(OUTPUTS)}
    t = DT * np.arange(len(Y))
    res = {"pulse_file": stem.name, "model_key": lin.info["key"]}

    # the model's phugoid: of the modes of 15-25 s period, the one with the largest modal
    # residue elevator -> airspeed, |C_v v_i| |(V^-1 B)_(i, elevator)| (what the elevator
    # response is made of; output shares alone also pick weakly excited fit modes)
    modes = lin.eigen()
    na = int(lin.info["aero_order"])
    z, V = np.linalg.eig(lin.A[:na, :na])
    residue = np.abs(lin.C[lin.output_index["airspeed"], :na] @ V) * \
        np.abs(np.linalg.solve(V, lin.B[:na, lin.input_index["elevator"]]))
    period = 2 * np.pi / np.maximum(np.abs(continuous(z).imag), 1e-12)
    k = max((k for k in range(na) if 15.0 < period[k] < 25.0 and z[k].imag > 0),
            key=lambda k: residue[k])
    res["model"] = {"phugoid": describe(continuous(z[k])),
                    "phugoid_residue_share_among_15_25_s_modes": float(
                        residue[k] / residue[(period > 15.0) & (period < 25.0)].sum() * 2)}

    # phugoid by a damped-sinusoid fit of the airspeed response
    def model(tt, a, sig, w, ph, b, lam):
        return a * np.exp(sig * tt) * np.cos(w * tt + ph) + b * np.exp(lam * tt)

    sel = t >= 8.0
    v = Y[:, i["airspeed"]]
    p0 = (np.abs(v[sel]).max(), -0.05, 2 * np.pi / 19.0, 0.0, 0.0, -0.1)
    popt, _ = curve_fit(model, t[sel], v[sel], p0=p0, maxfev=20000)
    s_fit = complex(popt[1], abs(popt[2]))
    fit_err = float(np.sqrt(np.mean((model(t[sel], *popt) - v[sel]) ** 2) /
                            np.mean(v[sel] ** 2)))
    res["phugoid_fit"] = {**describe(s_fit), "window_s": [8.0, float(t[-1])],
                          "fit_rel_rms_error": fit_err}

    # low-order single-input ERA of the low-passed response (4 Hz zero-phase Butterworth:
    # the raw q response is dominated by lightly damped 14-20 Hz content near Nyquist)
    b, a = butter(4, 4.0, fs=1.0 / DT)
    Yf = filtfilt(b, a, Y, axis=0)
    outs = ["q", "airspeed", "alpha", "pitch"]
    Ys = Yf[:, [i[k] for k in outs]][:, :, None]
    rows = {}
    for order in (6, 8, 10, 12):
        r = era(Ys, order=order, check_stable=False, dt=DT)
        z, V = np.linalg.eig(r.A)
        s = continuous(z)
        share = np.abs(r.C @ V)
        share = share / share.sum(axis=0, keepdims=True)
        rows[str(order)] = sorted(({**describe(s[k]), "q_share": float(share[0, k])}
                                   for k in range(len(s))
                                   if s[k].imag >= 0 and abs(s[k]) / (2 * np.pi) < 4.0),
                                  key=lambda d: d["frequency_hz"])
    res["era_low_order_4hz"] = rows
    res["model_modes_below_4hz"] = [
        {"name": m.name, "frequency_hz": m.frequency, "damping": m.damping,
         "q_share": m.participation["q"]} for m in modes
        if m.frequency < 4.0 and m.participation["q"] > 0.05]
    (HERE / "flight_modes.json").write_text(json.dumps(res, indent=2))
    print(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
