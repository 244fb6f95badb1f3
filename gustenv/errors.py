"""The project's exceptions, in one place.

Every error a user can meet names the offending value and, where there is one, the valid
range. Solver failures carry their residual history so a failed run can be diagnosed.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["GustenvError", "FieldBoundsError", "FieldFormatError", "FieldNotFoundError",
           "ConvergenceError", "TrimError", "ModelOrderError", "UnstableModelError"]


class GustenvError(Exception):
    """Base class of every gustenv-specific exception."""


class FieldBoundsError(GustenvError, ValueError):
    """A point or a time lies outside a wind field's non-periodic extent."""


class FieldFormatError(GustenvError, ValueError):
    """A wind-field file is not in the ``gustenv.wind`` HDF5 format (or is damaged)."""


class FieldNotFoundError(GustenvError, FileNotFoundError):
    """A wind field a task needs is not on disk: the message lists where it was looked for and
    the command that makes it."""


class ConvergenceError(GustenvError, RuntimeError):
    """An iterative solver did not converge.

    Attributes
    ----------
    solver : str
        Which solver failed (e.g. ``"beam statics"``).
    step : int or None
        Time step (or load step) at which it failed.
    residuals : list of float
        Residual norm at every iteration, first to last.
    """

    def __init__(self, solver: str, residuals: Sequence[float], step: int | None = None,
                 tolerance: float | None = None):
        self.solver = solver
        self.step = step
        self.residuals = [float(r) for r in residuals]
        self.iterations = len(self.residuals)
        self.tolerance = tolerance
        where = f" at step {step}" if step is not None else ""
        tol = f" (tolerance {tolerance:.3g})" if tolerance is not None else ""
        hist = ", ".join(f"{r:.3e}" for r in self.residuals[-8:])
        super().__init__(
            f"{solver} did not converge{where} after {self.iterations} iterations{tol}; "
            f"last residuals: [{hist}]"
        )


class TrimError(GustenvError, ValueError):
    """A trim handed to a linearisation did not converge: its residual exceeds the tolerance.

    Attributes
    ----------
    residual : (3,)
        Fx [N], Fz [N], My [N m] left on the trimmed aircraft.
    tolerance : float
    """

    def __init__(self, residual, tolerance: float):
        self.residual = np.asarray(residual, dtype=float)
        self.tolerance = float(tolerance)
        worst = float(np.abs(self.residual).max())
        super().__init__(
            f"the trim did not converge: residual (Fx, Fz, My) = "
            f"{np.array2string(self.residual, precision=4)} [N, N, N m], max {worst:.3g} > "
            f"tolerance {self.tolerance:.3g} ({worst / self.tolerance:.3g} x)")


class ModelOrderError(GustenvError, ValueError):
    """A reduced order larger than the full model (or < 1) was asked for."""

    def __init__(self, order, full_order: int):
        self.order, self.full_order = order, int(full_order)
        super().__init__(
            f"reduced order {order} is outside 1..{full_order} (the full model's order: the "
            f"rank of its Hankel matrix); it exceeds it by {order - full_order}"
            if isinstance(order, int) and order > full_order else
            f"reduced order {order!r} must be an integer in 1..{full_order}")


class UnstableModelError(GustenvError, RuntimeError):
    """A reduced model has discrete-time eigenvalues outside the unit circle.

    Attributes
    ----------
    eigenvalues : complex array
        The offending eigenvalues z (|z| > 1 + tolerance).
    tolerance : float
    """

    def __init__(self, eigenvalues, tolerance: float, dt: float):
        self.eigenvalues = np.asarray(eigenvalues)
        self.tolerance = float(tolerance)
        worst = self.eigenvalues[np.argmax(np.abs(self.eigenvalues))]
        growth = np.log(np.abs(worst)) / dt
        super().__init__(
            f"the reduced model is unstable: {self.eigenvalues.size} eigenvalue(s) with |z| > "
            f"1 + {self.tolerance:.1e}; worst z = {worst:.6f} (|z| = {abs(worst):.6f}, exceeds 1 "
            f"by {abs(worst) - 1:.3e}: growth rate {growth:.4g} 1/s, doubling in "
            f"{np.log(2) / growth:.3g} s)")
