"""Fixed-point accelerators for the partitioned FSI iteration ``x = H(x)``.

``x`` is the vector of nodal aerodynamic loads fed to the beam and ``H`` one pass of
beam step -> lattice placement -> UVLM -> nodal loads. The HALE wing is lighter than the air it
moves (apparent mass pi rho c^2 / 4 = 0.96 kg/m against 0.75 kg/m of structure), so plain
Gauss-Seidel iterations diverge and fixed relaxation converges slowly.

:class:`AitkenRelaxation`
    dynamic under-relaxation (Irons & Tuck; Küttler & Wall 2008).
:class:`InterfaceQuasiNewton`
    IQN-ILS (Degroote, Bathe & Vierendeels 2009): a least-squares model of the inverse
    Jacobian of the residual built from the iterates of this and the last ``reuse`` time steps.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["AitkenRelaxation", "InterfaceQuasiNewton", "make_accelerator"]


class AitkenRelaxation:
    """Aitken's dynamic relaxation: ``x_{k+1} = x_k + w_k r_k``."""

    def __init__(self, omega0: float = 0.5, bounds=(0.05, 1.0)):
        self.omega0 = omega0
        self.bounds = bounds

    def start_step(self):
        self.omega = self.omega0
        self.r_prev = None

    def update(self, x: np.ndarray, x_tilde: np.ndarray) -> np.ndarray:
        r = x_tilde - x
        if self.r_prev is not None:
            dr = r - self.r_prev
            den = dr @ dr
            if den > 0:
                self.omega = float(np.clip(-self.omega * (self.r_prev @ dr) / den,
                                           *self.bounds))
        self.r_prev = r
        return x + self.omega * r

    def end_step(self):
        pass

    def restart(self):
        self.omega = self.omega0


class InterfaceQuasiNewton:
    """IQN-ILS with reuse of the secant information of the last ``reuse`` time steps.

    Within a step, with residuals ``r_i = H(x_i) - x_i``: the columns ``dr_i = r_{i+1} - r_i``
    and ``dxt_i = H(x_{i+1}) - H(x_i)`` give ``c = argmin |V c + r_k|`` and
    ``x_{k+1} = H(x_k) + W c``. The first iteration of a step with no stored columns is an
    under-relaxed Gauss-Seidel step.
    """

    def __init__(self, omega0: float = 0.5, reuse: int = 8, rcond: float = 1e-8):
        self.omega0 = omega0
        self.reuse = reuse
        self.rcond = rcond
        self.old: list[tuple[np.ndarray, np.ndarray]] = []   # (V, W) of previous steps

    def start_step(self):
        self.V, self.W = [], []
        self.r_prev = None
        self.xt_prev = None
        if self.old:      # previous steps' columns, stacked once per step
            self._old_v = np.column_stack([v for V, _ in self.old for v in V])
            self._old_w = np.column_stack([w for _, W in self.old for w in W])
        else:
            self._old_v = self._old_w = None

    def update(self, x: np.ndarray, x_tilde: np.ndarray) -> np.ndarray:
        r = x_tilde - x
        if self.r_prev is not None:
            self.V.insert(0, r - self.r_prev)
            self.W.insert(0, x_tilde - self.xt_prev)
        self.r_prev, self.xt_prev = r, x_tilde
        parts_v = ([np.column_stack(self.V)] if self.V else []) + \
            ([self._old_v] if self._old_v is not None else [])
        if not parts_v:
            return x + self.omega0 * r
        parts_w = ([np.column_stack(self.W)] if self.W else []) + \
            ([self._old_w] if self._old_w is not None else [])
        V = np.hstack(parts_v) if len(parts_v) > 1 else parts_v[0]
        W = np.hstack(parts_w) if len(parts_w) > 1 else parts_w[0]
        return x_tilde + W @ _least_squares(V, -r, self.rcond)

    def end_step(self):
        if self.V:
            self.old.insert(0, (self.V, self.W))
            del self.old[self.reuse:]

    def restart(self):
        """Forget all secant information, of this step and the previous ones; the next update
        is an under-relaxed fixed-point step. For a step that is not converging: columns from
        a different state of the flight can mislead the least-squares model."""
        self.old = []
        self._old_v = self._old_w = None
        self.V, self.W = [], []
        self.r_prev = self.xt_prev = None


def _least_squares(v: np.ndarray, b: np.ndarray, rcond: float) -> np.ndarray:
    """argmin |v c - b|^2 + (rcond s_max)^2 |c|^2 for a tall ``v`` (n x m, m small; s_max its
    largest singular value, bounded by the Gram matrix's largest diagonal entry): a Cholesky
    solve of the regularised m x m normal matrix (~10x cheaper than LAPACK's SVD at the
    interface size, 390 x 40). Columns with singular values far below ``rcond s_max``
    (near-dependent secant pairs) get ~zero weight, as truncation would give them."""
    g = v.T @ v
    g.flat[::g.shape[0] + 1] += (rcond * rcond) * max(float(g.diagonal().max()), 1e-300)
    x, ok = _cholesky_solve(g, v.T @ b)
    if ok:
        return x
    w, u = np.linalg.eigh(g)                 # not positive definite in floating point
    keep = w > max(rcond * rcond, 1e-14) * w[-1]
    u = u[:, keep]
    return u @ ((u.T @ (v.T @ b)) / w[keep])


@njit(cache=True)
def _cholesky_solve(g, b):
    """Solve g x = b for a small symmetric g by Cholesky; (x, False) if g is not positive
    definite."""
    m = g.shape[0]
    low = np.zeros((m, m))
    for j in range(m):
        d = g[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if not d > 0.0:
            return np.zeros(m), False
        low[j, j] = np.sqrt(d)
        for i in range(j + 1, m):
            e = g[i, j]
            for k in range(j):
                e -= low[i, k] * low[j, k]
            low[i, j] = e / low[j, j]
    y = np.empty(m)
    for i in range(m):
        e = b[i]
        for k in range(i):
            e -= low[i, k] * y[k]
        y[i] = e / low[i, i]
    x = np.empty(m)
    for i in range(m - 1, -1, -1):
        e = y[i]
        for k in range(i + 1, m):
            e -= low[k, i] * x[k]
        x[i] = e / low[i, i]
    return x, True


def make_accelerator(name: str, omega0: float):
    """``"iqn-ils"`` or ``"aitken"``."""
    if name == "iqn-ils":
        return InterfaceQuasiNewton(omega0)
    if name == "aitken":
        return AitkenRelaxation(omega0)
    raise ValueError(f"coupling must be 'iqn-ils' or 'aitken'; got {name!r}")
