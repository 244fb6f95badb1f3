"""Mean-wind equilibration (les/equilibrate.py) and the momentum-budget check
(les/validate.py ``momentum_storage``); docs/verification.md item 42."""

import h5py
import numpy as np
import pytest

from les.config import config_from_dict
from les.equilibrate import MeanWindEquilibration
from les.run import Run
from les.validate import evaluate, momentum_storage

from .test_staged import _dict


def test_momentum_storage_of_a_uniform_acceleration():
    """U(z, t) = U0(z) + a t gives ∂U/∂t = a at every node, so S(z) = ∫_z^H a dz' = a (H − z)
    exactly (the trapezoid rule integrates a constant exactly)."""
    z = np.linspace(0.0, 400.0, 17)
    t = np.linspace(100.0, 250.0, 31)
    a = -3e-6
    U = np.log1p(z / 0.01)[None, :] + a * t[:, None]
    np.testing.assert_allclose(momentum_storage(z, t, U), a * (400.0 - z), atol=1e-15)
    with pytest.raises(ValueError, match="needs >= 2 samples, got 1"):
        momentum_storage(z, t[:1], U[:1])


def test_budget_check_closes_for_a_drifting_window():
    """A window decelerating uniformly by a = 0.07 u*²/H has the stationary profile's total
    stress scaled to T = (1 − z/H) + 0.07 (1 − z/H) (T = F(H − z) − S with S = −0.07 u*²(1 −
    z/H)): the raw total-stress check sees the 0.07 excess at the wall, the budget check
    (total + storage) closes to round-off."""
    us, H = 0.3, 400.0
    z = np.linspace(0.0, H, 17)
    t = np.linspace(0.0, 150.0, 76)
    a = -0.07 * us ** 2 / H
    U = (us / 0.4 * np.log(np.maximum(z, 12.5) / 0.1))[None, :] + a * t[:, None]
    T = 1.07 * (1 - z / H) * us ** 2
    stats = {"z": z, "U": U.mean(axis=0), "dUdz": np.gradient(U.mean(axis=0), z),
             "uu": np.full_like(z, (2 * us) ** 2), "ww": np.full_like(z, us ** 2),
             "uw": -T, "tau13": np.zeros_like(z), "kx": np.arange(1.0, 9.0),
             "E_u": np.ones((3, 8)), "z_spectra": [10.0, 40.0, 80.0], "wall_stress": -T[0],
             "U_series": U, "time": t}
    checks = {c.name.split(":")[0]: c for c in evaluate(stats, us, 0.1, H, z[1])}
    assert checks["wall stress / u*^2"].value == "1.070" and not checks["wall stress / u*^2"].passed
    budget = checks["momentum budget"]
    assert budget.passed and float(budget.value) < 1e-12


class _Model:
    """The parts of les.solver.LES the equilibration reads."""

    class grid:
        nx, ny = 4, 2

    class decomp:
        @staticmethod
        def allreduce_sum(x):
            return x

    def __init__(self, u_star, u1):
        self._us = u_star
        self.u = np.zeros((3, 2, 4))
        self.u[1] = u1

    def friction_velocity(self):
        return self._us


def test_equilibration_force_relaxes_towards_the_target_stress():
    """f = (Ū₁/T)(√(u*²/τ̄) − 1): negative when the wall stress exceeds u*² (the mean wind
    must slow down), zero at balance; the filter τ̄ moves by dt/(T/4) of the difference."""
    eq = MeanWindEquilibration(u_star=0.2, relaxation=100.0)
    f = eq.force(_Model(0.2 * np.sqrt(1.08), 5.0), dt=0.5)
    assert f == pytest.approx(5.0 / 100.0 * (1 / np.sqrt(1.08) - 1), rel=1e-12)
    assert f < 0 and eq.tau_filtered == pytest.approx(0.04 * 1.08)
    eq.force(_Model(0.2, 5.0), dt=5.0)                       # τ = u*²: the filter moves 1/5
    assert eq.tau_filtered == pytest.approx(0.04 * (1.08 - 0.08 / 5))
    assert MeanWindEquilibration(0.2, 100.0).force(_Model(0.2, 5.0), 0.5) == 0.0
    with pytest.raises(ValueError, match="relaxation time must be > 0 s, got 0"):
        MeanWindEquilibration(0.2, 0.0)


def test_equilibration_only_while_adapting_and_plan_refused_by_name(tmp_path):
    """In a run the body force acts on the target grid before run.spinup and is 0 from the
    start of sampling (the sampled physics is the constant pressure gradient alone); the
    history records it; a relaxation time longer than half the adapt phase is refused."""
    d = _dict(run={"equilibrate": 4.0})
    d["output"]["directory"] = str(tmp_path / "eq")
    d["output"]["history_interval"] = 1.0
    res = Run(config_from_dict(d)).execute()
    with h5py.File(tmp_path / "eq" / "history.h5") as h:
        t, f = h["time"][:], h["body_force"][:]
    assert np.all(f[t >= 30.0 + 1e-9] == 0.0)
    adapting = (t > 20.0 + 1.5) & (t < 30.0 - 1e-9)
    assert adapting.any() and np.all(f[adapting] != 0.0) and np.all(np.isfinite(f))
    with h5py.File(res.field_path) as fa:
        assert fa.attrs["equilibrate"] == 4.0
    with pytest.raises(ValueError, match=r"run.equilibrate = 6.0 s needs an adapt phase .* "
                                         r"leaves 10 s"):
        config_from_dict(_dict(run={"equilibrate": 6.0}))
