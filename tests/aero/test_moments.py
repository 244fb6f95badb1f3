"""Pitching-moment verification in the 2D limit: docs/verification.md items 26, 27 and 28
(Theodorsen's moment for harmonic pitch and plunge, Wagner's and Küssner's centres of
pressure). The 2D limit is a wing of span 1e4 chords with one spanwise panel, chord 1, U = 1."""

import numpy as np
import pytest

from gustenv.aero import UVLM, Lattice
from gustenv.aero.theory import theodorsen_loads

from aero_helpers import harmonic_2d, rectangular_wing, uniform_flow

SPAN = 1e4
RHO = 1.225


def _theory(k, motion, about):
    """Theodorsen's lift and nose-up moment about the chord fraction ``about``, motion about
    the quarter chord (a = −1/2), per unit plunge [m] or pitch [rad]; b = 0.5, U = 1."""
    amp = {"plunge": {"plunge": 1.0}, "pitch": {"pitch": 1.0}}[motion]
    (lift, _), (mom, mom_nc) = theodorsen_loads(k, a=-0.5, about=(about - 0.5) / 0.5, b=0.5,
                                                rho=RHO, **amp)
    return lift, mom, mom_nc


@pytest.mark.parametrize("k", [0.1, 0.5, 1.0])
@pytest.mark.parametrize("motion", ["plunge", "pitch"])
def test_theodorsen_moment(motion, k):
    """docs/verification.md item 26: harmonic plunge and pitch about the quarter chord, k = 0.1,
    0.5, 1, M = 8, Δt = c/(M U): the moment about the quarter chord (all non-circulatory) and
    about 30 % chord (the HALE's elastic axis: circulatory and non-circulatory), and the lift,
    within 2.5 % in magnitude and 1.5° in phase of Theodorsen's (measured worst: 1.7 %, 0.9°)."""
    kw = {"plunge": 0.005} if motion == "plunge" else {"pitch": 0.01}
    lift, m_c4 = harmonic_2d(k, 8, 3, pitch_axis=0.25, about=0.25, **kw)
    for about in (0.25, 0.30):
        ref_lift, ref_mom, ref_nc = _theory(k, motion, about)
        if about == 0.25:
            assert ref_mom == pytest.approx(ref_nc, rel=1e-12)   # quarter chord: no C(k) part
        mom = m_c4 + lift * (about - 0.25)       # a lift ahead of the point pitches nose up
        assert abs(mom) == pytest.approx(abs(ref_mom), rel=0.025), about
        assert np.degrees(np.angle(mom / ref_mom)) == pytest.approx(0.0, abs=1.5), about
    assert abs(lift) == pytest.approx(abs(ref_lift), rel=0.025)
    assert np.degrees(np.angle(lift / ref_lift)) == pytest.approx(0.0, abs=1.5)


@pytest.mark.slow
def test_theodorsen_moment_second_order():
    """docs/verification.md item 26, converged: plunge at k = 1 with M = 16 (Δt = c/(M U)): the
    moment about 30 % chord within 0.6 % and 0.3° (measured 0.38 %, 0.21°), and the error falls
    by more than 3x from M = 8 (second order; measured 4.1x). A full-area unsteady force at the
    trailing-edge ring's centroid is first order (+10 % at M = 16, k = 0.5)."""
    _, ref, _ = _theory(1.0, "plunge", 0.30)
    err = {}
    for m in (8, 16):
        lift, m_c4 = harmonic_2d(1.0, m, 3, plunge=0.005, pitch_axis=0.25, about=0.25)
        mom = m_c4 + lift * 0.05
        err[m] = abs(mom - ref) / abs(ref)
        if m == 16:
            assert abs(mom) == pytest.approx(abs(ref), rel=0.006)
            assert np.degrees(np.angle(mom / ref)) == pytest.approx(0.0, abs=0.3)
    assert err[8] / err[16] > 3.0


def _centre_of_pressure(m, s_values, gust=False):
    w0, alpha = 1e-3, 0.01
    if gust:
        def background(p, t):  # sharp-edged gust convected at U = 1, front at the LE at t = 0
            v = np.zeros_like(p)
            v[:, 0] = 1.0
            v[:, 2] = np.where(p[:, 0] < t, w0, 0.0)
            return v
    else:
        background = uniform_flow([np.cos(alpha), 0.0, np.sin(alpha)])
    solver = UVLM(Lattice([rectangular_wing(SPAN, 1.0, m, 1)]), dt=1.0 / m,
                  background=background)
    solver.initialise(mode="impulsive")
    out = {}
    for n in range(1, int(max(s_values) * m / 2) + 1):
        res = solver.step()
        s = round(2.0 * n / m, 9)
        if s in s_values:
            out[s] = -res.moment([0.0, 0.0, 0.0])[1] / res.force[2]   # LE at x = 0
    return out


def test_wagner_centre_of_pressure():
    """docs/verification.md item 27, Wagner: after a step in α the lift (circulatory, the
    non-circulatory part being the impulse at s = 0) acts at the quarter chord: M = 8, centre
    of pressure within 0.01 c of c/4 for s = 0.5 ... 10 (measured 0.2443 at s = 0.5, 0.2497
    at s = 2)."""
    for s, x in _centre_of_pressure(8, (0.5, 1.0, 2.0, 4.0, 10.0)).items():
        assert x == pytest.approx(0.25, abs=0.01), s


def test_kussner_centre_of_pressure():
    """docs/verification.md item 28, von Kármán & Sears (1938): a sharp-edged gust's lift acts
    at the quarter chord throughout the penetration and after it: M = 16, centre of pressure
    within 0.012 c of c/4 at s = 0.25 ... 4 (measured 0.2467 at s = 0.25, 0.2595 at s = 2 when
    the front crosses the trailing edge, 0.2500 at s = 4)."""
    for s, x in _centre_of_pressure(16, (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0), gust=True).items():
        assert x == pytest.approx(0.25, abs=0.012), s


def test_theory_references():
    """docs/verification.md items 13 and 15: C(k) = 0.83192 − 0.17230i (k = 0.1), 0.59794 −
    0.15071i (0.5), 0.53943 − 0.10027i (1) to 1e-5; plunge lift per h/b = π(−k² + 2ikC):
    |CL| = 0.5283 at +81.6° (k = 0.1); Jones' φ within 0.7 % of Wagner's table for s = 2 ... 50
    (item 13; measured 0.64 % worst, 1.1 % at s = 1);
    bad k, s and pitch axis raise ValueError."""
    from gustenv.aero import theodorsen_function, wagner_jones

    c = theodorsen_function([0.1, 0.5, 1.0])
    np.testing.assert_allclose(c, [0.83192 - 0.17230j, 0.59794 - 0.15071j,
                                   0.53943 - 0.10027j], atol=1e-5)
    (lift, _), _ = theodorsen_loads(0.1, plunge=1.0, b=0.5, rho=1.0)
    cl = lift * 0.5 / (0.5 * 1.0)          # per h/b, over ½ρU²c
    assert abs(cl) == pytest.approx(0.5283, abs=1e-4)
    assert np.degrees(np.angle(cl)) == pytest.approx(81.6, abs=0.05)
    table = {2: 0.66932, 4: 0.75797, 10: 0.87504, 20: 0.93665, 50: 0.97677}
    for s, phi in table.items():
        assert wagner_jones(s) == pytest.approx(phi, rel=0.007), s
    with pytest.raises(ValueError, match="reduced frequency"):
        theodorsen_function(0.0)
    with pytest.raises(ValueError, match="s must be"):
        wagner_jones(-1.0)
    with pytest.raises(ValueError, match="pitch axis"):
        theodorsen_loads(0.5, pitch=1.0, a=1.5)
