"""Where the linear model's torsion error in the 0.25 m/s 1 - cos gust comes from (issue 15).

Run from the repository root: ``python docs/linear/torsion_error.py`` (nonlinear flights are
stored in ``docs/linear/runs/`` as soon as they are flown, so an interrupted run resumes;
the linear model and its stored pulse responses come from the disk cache, built by
``python docs/linear/make_rom.py`` if missing). Writes ``docs/linear/torsion_error.json``.

The case of ``linear_vs_nonlinear.py`` (docs/verification.md item 33: vertical 10 m gust
starting 5 m ahead of the reference point, 6 s), right-wing root torsion and OOP increments,
relative RMS differences between:

- the nonlinear model at FSI tolerances 1e-4 (the env's), 1e-6 and 1e-8: the reference's own
  coupling error (the floor any linear model is measured against at 1e-4);
- the odd part ``(NL(+a) - NL(-a)) / 2`` of the nonlinear response and NL(+a): the even
  (quadratic) part of the amplitude dependence, i.e. the linearisation error at amplitude a;
- the identified Markov parameters convolved with the sampled gust at the lead point (no
  realisation) and the balanced-truncated model: identification error vs realisation and
  truncation error;
- the same gust as a frozen box convected with a 5.05 m/s mean wind (the lead-point gust
  input of a convected field).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from linear_vs_nonlinear import DT, rel_rms  # noqa: E402
from linear_vs_nonlinear import nonlinear as _flight  # noqa: E402

DURATION = 6.0


def nonlinear(name, wind, tr, model, fsi_tol):
    """Root-load increments (n, 2, 3) of a 6 s nonlinear flight (stored in runs/)."""
    return _flight(name, wind, DURATION, tr, model, fsi_tol)


def main():
    from gustenv.envs.cache import get_model, get_trim
    from gustenv.envs.cache import cache_dir
    from gustenv.linear import linearise
    from gustenv.linear.channels import OUTPUTS
    from gustenv.linear.identification import DEFAULT_AMPLITUDES, mirror_matrix
    from gustenv.wind import one_minus_cosine_gust

    model = get_model("flexible")
    tr = get_trim(model, airspeed=10.0, rho=1.225, gravity=9.81, dt=DT, wake_panels=20)
    lin = linearise("flexible")
    n = int(round(DURATION / DT))
    amp = 0.25
    gust = one_minus_cosine_gust(10.0, amp, 5.0, axis=(-1.0, 0.0, 0.0))
    neg = one_minus_cosine_gust(10.0, -amp, 5.0, axis=(-1.0, 0.0, 0.0))
    runs = {}
    for tol in ("1e-4", "1e-6", "1e-8"):
        runs[tol] = nonlinear(f"gust_0.25_tol{tol}", gust, tr, model, float(tol))
    minus = nonlinear("gust_-0.25_tol1e-6", neg, tr, model, 1e-6)
    odd = 0.5 * (runs["1e-6"] - minus)
    # gust at the lead point on the nominal track (what the hat pulses of the identification
    # superpose to): lead point at x = -lead - U t (heading pi, no mean wind)
    lead = lin.info["lead_distance"]
    t = DT * np.arange(n)
    pts = np.column_stack([-(lead + 10.0 * t), np.zeros(n), np.full(n, 10.0)])
    g = np.array([gust.velocity(p[None], tk)[0, 2] for p, tk in zip(pts, t)])
    # stored Markov parameters of the model's pulse flights (cache folder of linearise)
    folder = cache_dir(None) / "linear" / "pulses"
    stems = sorted(folder.glob("*_gust_up.npy"), key=lambda p: p.stat().st_mtime)
    Yg = np.load(stems[-1])                       # (n_steps + 1, n_outputs), per m/s
    Yg = 0.5 * (Yg + Yg @ mirror_matrix().T)            # symmetric projection, as the build does
    conv = np.array([sum(Yg[k - j] * g[j] for j in range(k)) for k in range(1, n + 1)])
    i = {k: j for j, k in enumerate(OUTPUTS)}
    res = {"amplitude": amp, "pulse_amplitude_gust_up": DEFAULT_AMPLITUDES["gust_up"],
           "model_key": lin.info["key"], "aero_order": lin.info["aero_order"],
           "full_order": lin.info["full_order"], "pulse_file": stems[-1].name, "pairs": {}}

    def pair(name, a, b):
        """a, b: (n, 2, 3) load increments or (n, p) outputs (right wing torsion, OOP)."""
        def comp(x, c):
            return x[:, 0, c] if x.ndim == 3 else x[:, i[("torsion_right", "oop_right")[c]]]
        res["pairs"][name] = {"torsion": rel_rms(comp(a, 0), comp(b, 0)),
                              "oop": rel_rms(comp(a, 1), comp(b, 1))}
        print(f"{name:40s} torsion {100 * res['pairs'][name]['torsion']:6.3f} %  "
              f"oop {100 * res['pairs'][name]['oop']:6.3f} %", flush=True)

    pair("NL 1e-4 vs NL 1e-8", runs["1e-4"], runs["1e-8"])
    pair("NL 1e-6 vs NL 1e-8", runs["1e-6"], runs["1e-8"])
    pair("NL odd part (1e-6) vs NL 1e-6", odd, runs["1e-6"])
    rom = lin.simulate(gust, DURATION, position=(0.0, 0.0, 10.0), heading=np.pi,
                       mean_wind=np.zeros(3))["y"][1:]
    pair("Markov convolution vs NL 1e-8", conv, runs["1e-8"])
    pair("Markov convolution vs NL odd part", conv, odd)
    pair("ROM (balanced) vs NL 1e-4", rom, runs["1e-4"])
    pair("ROM (balanced) vs NL 1e-8", rom, runs["1e-8"])
    pair("ROM (balanced) vs NL odd part", rom, odd)
    pair("ROM (balanced) vs Markov convolution", rom, conv)
    # growth with amplitude against the converged (1e-6) reference and its odd part
    for a in (0.5, 2.0):
        plus = nonlinear(f"gust_{a:g}_tol1e-6",
                         one_minus_cosine_gust(10.0, a, 5.0, axis=(-1.0, 0.0, 0.0)),
                         tr, model, 1e-6)
        mn = nonlinear(f"gust_-{a:g}_tol1e-6",
                       one_minus_cosine_gust(10.0, -a, 5.0, axis=(-1.0, 0.0, 0.0)),
                       tr, model, 1e-6)
        y = lin.simulate(one_minus_cosine_gust(10.0, a, 5.0, axis=(-1.0, 0.0, 0.0)),
                         DURATION, position=(0.0, 0.0, 10.0), heading=np.pi,
                         mean_wind=np.zeros(3))["y"][1:]
        pair(f"{a:g} m/s: ROM vs NL 1e-6", y, plus)
        pair(f"{a:g} m/s: NL odd part vs NL 1e-6", 0.5 * (plus - mn), plus)
        pair(f"{a:g} m/s: ROM vs NL odd part", y, 0.5 * (plus - mn))
    # the same 0.25 m/s gust as a frozen box convected with a 5.05 m/s mean wind (mild
    # case U10): the lead-point input for a convected field
    from gustenv.wind import GridField

    U = 5.05
    x = np.arange(-200.0, 200.0, 0.25)
    wv = gust.velocity(np.column_stack([x, 0 * x, 0 * x + 10.0]), 0.0)
    box = GridField(x, [0.0], [10.0], [0.0], *[c.reshape(1, 1, 1, -1) for c in
                                                 (U + wv[:, 0], wv[:, 1], wv[:, 2])],
                    frozen_velocity=(U, 0.0, 0.0))
    conv_nl = nonlinear("gust_0.25_convected_tol1e-6", box, tr, model, 1e-6)
    conv_lin = lin.simulate(box, DURATION, position=(0.0, 0.0, 10.0), heading=np.pi)["y"][1:]
    pair("convected in 5.05 m/s: ROM vs NL 1e-6", conv_lin, conv_nl)
    (HERE / "torsion_error.json").write_text(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
