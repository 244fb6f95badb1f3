"""Mean-wind equilibration: a spin-up strategy that removes the slow mean-momentum drift.

In the periodic box driven by the pressure gradient F = u*²/H the plane-mean momentum obeys
H dŪ/dt = u*² − ⟨τ_w⟩ exactly (the solver closes this budget to the round-off; les/README.md
"Staged spin-up"). When a coarser start leaves the mean wind too fast for the target grid's
wall-stress balance — the finer grid resolves more near-wall fluctuation, so the same mean
wind gives a larger ⟨τ_w⟩ = C⟨|û|û⟩ — the excess decays only on the box's momentum time,
H Ū₁ / (2 u*²) ≈ 10 H/u*. In a stationary state the mean profile differs from the drifting
one by a uniform shift (the log law's slope is fixed by u*, only its intercept moves), so the
spin-up adds a uniform body force that relaxes the first-level mean wind Ū₁ towards the value
at which the filtered mean wall stress equals u*²:

    f = (Ū₁ / T) (√(u*² / τ̄) − 1)          [m/s², along x]

with τ̄ the exponentially filtered plane-mean wall stress magnitude (filter time T/4) and T
the relaxation time. It acts only while the target grid adapts; the sampling window runs with
the constant pressure gradient alone, so the wall-stress check of the sampled field is an
independent test of stationarity (les/validate.py).
"""

from __future__ import annotations

import numpy as np

__all__ = ["MeanWindEquilibration"]


class MeanWindEquilibration:
    """Uniform body force relaxing the mean wall stress to u*² (see the module docstring).

    Parameters
    ----------
    u_star : float
        Target friction velocity [m/s] (> 0).
    relaxation : float
        Relaxation time T of the first-level mean wind [s] (> 0).
    tau_filtered : float, optional
        Filtered mean wall stress τ̄ [m²/s²] to resume from (a checkpoint); None: start from
        the first sample.
    """

    def __init__(self, u_star: float, relaxation: float, tau_filtered: float | None = None):
        if not u_star > 0:
            raise ValueError(f"u_star must be > 0 m/s, got {u_star}")
        if not (np.isfinite(relaxation) and relaxation > 0):
            raise ValueError(f"relaxation time must be > 0 s, got {relaxation}")
        self.u_star = float(u_star)
        self.relaxation = float(relaxation)
        self.filter_time = self.relaxation / 4
        self.tau_filtered = None if tau_filtered is None else float(tau_filtered)

    def force(self, model, dt: float) -> float:
        """Body force [m/s²] for the next step of ``dt`` [s] from the model's last wall stress
        (updates the filter; collective over the ranks)."""
        tau = model.friction_velocity() ** 2
        if not np.isfinite(tau) or tau <= 0:
            raise ValueError(f"mean-wind equilibration needs the wall model's stress; "
                             f"got mean wall stress {tau!r} m²/s²")
        if self.tau_filtered is None:
            self.tau_filtered = tau
        else:
            a = min(1.0, dt / self.filter_time)
            self.tau_filtered += a * (tau - self.tau_filtered)
        n = model.grid.nx * model.grid.ny
        u1 = model.decomp.allreduce_sum(float(model.u[1].sum())) / n
        return u1 / self.relaxation * (np.sqrt(self.u_star ** 2 / self.tau_filtered) - 1.0)
