"""Benchmark metrics on synthetic histories with analytic RMS, peaks and intervals."""

import math

import numpy as np
import pytest

from gustenv.benchmark import EpisodeHistory, change_pct, episode_metrics, summarise

CH = ("elevator", "aileron_left", "aileron_right")


def _history(n_periods=5, f=0.5, dt=0.05, A=(80.0, 60.0), T=(4.0, 3.0), C=np.deg2rad(2.0),
             term=""):
    t = np.arange(0.0, n_periods / f + 1e-9, dt)
    s = np.sin(2 * np.pi * f * t)
    loads = np.zeros((t.size, 2, 3))
    loads[:, 0, 1], loads[:, 1, 1] = A[0] * s, A[1] * s
    loads[:, 0, 0], loads[:, 1, 0] = T[0] * s, T[1] * s
    loads[:, :, 2] = 10.0
    act = np.zeros((t.size, 3))
    act[:, 1] = act[:, 2] = C * s
    alt = 1.5 * np.cos(2 * np.pi * f * t)
    head = np.full(t.size, np.deg2rad(-3.0))
    return EpisodeHistory(t, loads, alt, head, act, CH, term, "" if term else "duration")


def test_episode_metrics_of_sinusoids():
    """docs/verification.md item 36. A sinusoid of amplitude A sampled over whole periods (20
    samples a period, the end point repeating the start) has RMS A/sqrt(2) up to the one
    repeated sample; pooling two wings of amplitudes A1, A2 gives sqrt((A1^2 + A2^2) / 4); the
    sampled peak is max(A1, A2) (t = 0.5 s is a sample). Finite-difference rates of
    C sin(2 pi f t) at step dt have RMS C 2 sin(pi f dt) / dt / sqrt(2)."""
    h = _history()
    m = episode_metrics(h)
    n = h.t.size
    corr = math.sqrt(n / (n - 1))          # the repeated end sample is zero
    assert m["oop_rms"] == pytest.approx(math.sqrt((80**2 + 60**2) / 4) / corr, rel=1e-9)
    assert m["oop_peak"] == pytest.approx(80.0, rel=1e-12)
    assert m["torsion_rms"] == pytest.approx(math.sqrt((16 + 9) / 4) / corr, rel=1e-9)
    assert m["torsion_peak"] == pytest.approx(4.0, rel=1e-12)
    assert m["ip_rms"] == pytest.approx(10.0)
    assert m["aileron_rms_deg"] == pytest.approx(2.0 / math.sqrt(2) / corr, rel=1e-9)
    assert m["elevator_rms_deg"] == 0.0 and m["elevator_rate_rms_deg_s"] == 0.0
    rate = 2.0 * 2 * math.sin(math.pi * 0.5 * 0.05) / 0.05 / math.sqrt(2)
    assert m["aileron_rate_rms_deg_s"] == pytest.approx(rate, rel=1e-9)
    assert m["max_altitude_deviation"] == pytest.approx(1.5)
    assert m["max_heading_deviation_deg"] == pytest.approx(3.0)
    assert m["t_end"] == pytest.approx(10.0) and m["terminated"] == 0.0
    assert episode_metrics(_history(term="structural_limit"))["terminated"] == 1.0


def test_summary_interval_and_change():
    """docs/verification.md item 37. Values 1, 2, 3: mean 2, sample std 1, t(0.975, 2) =
    4.302653, so the 95 % half-width is 4.302653 / sqrt(3) = 2.48414; one episode has no
    interval; the change of 30 against 40 is -25 %."""
    rows = [{"oop_rms": v} for v in (1.0, 2.0, 3.0)]
    mean, half = summarise(rows, keys=("oop_rms",))["oop_rms"]
    assert mean == pytest.approx(2.0) and half == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6)
    assert summarise(rows[:1], keys=("oop_rms",))["oop_rms"] == (1.0, None)
    assert change_pct(30.0, 40.0) == pytest.approx(-25.0)
    with pytest.raises(ValueError, match="non-zero"):
        change_pct(1.0, 0.0)


def test_bad_histories_are_refused():
    """Wrong shapes and decreasing times are ValueErrors naming the field; a last step that
    failed before time advanced (a repeated final t) is kept, its rate left out."""
    h = _history()
    with pytest.raises(ValueError, match="loads"):
        EpisodeHistory(h.t, h.loads[:, 0], h.altitude_error, h.heading_error, h.actuators, CH)
    with pytest.raises(ValueError, match="decrease"):
        episode_metrics(EpisodeHistory(h.t[::-1], h.loads, h.altitude_error, h.heading_error,
                                       h.actuators, CH))
    t = h.t.copy()
    t[-1] = t[-2]
    m = episode_metrics(EpisodeHistory(t, h.loads, h.altitude_error, h.heading_error,
                                       h.actuators, CH, "solver_nonconvergence"))
    assert np.isfinite(m["aileron_rate_rms_deg_s"]) and m["terminated"] == 1.0
