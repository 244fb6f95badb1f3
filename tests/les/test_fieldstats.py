"""Statistics of finished runs: integral length, 10 m interpolation and the settling time."""

import h5py
import numpy as np
import pytest

from les.fieldstats import field_statistics, integral_length, settling_time
from les.output import History


def test_integral_length_of_a_cosine():
    """R(r) = cos(2π r/λ) for u = cos(2π x/λ): first zero at λ/4, ∫₀^{λ/4} R dr = λ/(2π)
    (derivation); λ = 250 m on a 1000 m periodic line of 256 nodes, trapezoid error < 0.2 %."""
    x = np.arange(256) * 1000.0 / 256
    u = np.cos(2 * np.pi * x / 250.0)[None, :] * np.ones((5, 1))
    assert integral_length(u, 1000.0 / 256, axis=1) == pytest.approx(250.0 / (2 * np.pi),
                                                                      rel=2e-3)


def test_field_statistics_interpolates_the_log_law_exactly(tmp_path):
    """A field with U(z) = (u*/κ) ln(z/z0) on nodes 7.8 m apart and u' = a·cos(2π y/λ):
    U10 is the log law at 10 m exactly (interpolation linear in ln z), σ_u = a/√2 and the
    lateral integral length λ/(2π) (derivation)."""
    z = np.arange(4) * 7.8125
    y = np.arange(256) * 500.0 / 256
    x = np.arange(32) * 1000.0 / 32
    ust, z0, amp, lam = 0.235, 1e-3, 0.5, 125.0
    U = ust / 0.4 * np.log(np.maximum(z, 1.0) / z0)
    u = U[None, :, None, None] + amp * np.cos(2 * np.pi * y / lam)[None, None, :, None]
    u = np.broadcast_to(u, (3, 4, 256, 32)).astype(np.float32)
    path = tmp_path / "f.h5"
    with h5py.File(path, "w") as f:
        for k, v in (("x", x), ("y", y), ("z", z), ("t", np.arange(3.0))):
            f[k] = v
        f["u"] = u
        f["v"] = np.zeros_like(u)
        f["w"] = np.zeros_like(u)
    fs = field_statistics(path, 10.0)
    assert fs.U == pytest.approx(ust / 0.4 * np.log(10.0 / z0), rel=1e-6)
    assert fs.sigma_u == pytest.approx(amp / np.sqrt(2), rel=1e-5)
    assert fs.L_y == pytest.approx(lam / (2 * np.pi), rel=2e-3)
    with pytest.raises(ValueError, match="outside the field's levels"):
        field_statistics(path, 40.0)


def test_settling_time_finds_the_first_stationary_window(tmp_path):
    """u* relaxing as 1 + 0.1 exp(−(t − 100)/20) settles within 2 % once 0.1 e^{-τ/20} <= 0.02
    over a whole 20 s window, i.e. for windows starting at τ >= 20 ln 5 = 32.2 s: the first
    window start on the 20 s grid is τ = 40 s (t = 140 s)."""
    class Fake:
        def __init__(self, t, us):
            self.time, self._us = t, us
            self.decomp = type("D", (), {"allreduce_sum": staticmethod(lambda a: a)})()
            self.grid = type("G", (), {"nx": 2, "ny": 1})()
            self.u = np.ones((5, 1, 2)) + np.arange(2)[None, None, :]
            self.v = self.w = np.zeros((5, 1, 2))
            self.body_force = 0.0

        def friction_velocity(self):
            return self._us

    h = History(np.linspace(0, 100.0, 5))
    for t in np.arange(100.0, 400.0, 1.0):
        h.sample(Fake(t, 1 + 0.1 * np.exp(-(t - 100) / 20)))
    h.write(tmp_path / "h.h5")
    s = settling_time(tmp_path / "h.h5", t_ref_start=300.0, window=20.0, tol_sigma=1.0)
    assert s.t_refine == 100.0 and s.t_settled == 140.0 and s.settling_time == 40.0
    with pytest.raises(ValueError, match="window = 0.5 s must be at least"):
        settling_time(tmp_path / "h.h5", t_ref_start=300.0, window=0.5)
