"""The background-convected wake: rows of vortex rings shed from each trailing edge.

Each surface has a wake of K rows × N rings: vertices (K+1, N+1, 3) in G, row 0 attached to
the surface's trailing-edge ring line (a quarter panel behind the trailing edge), and ring
circulations (K, N). Following the seed paper (section 4) and del Carre & Palacios (2019),
wake vertices move with the *background* velocity sampled at them — no wake-on-wake
induction — so the wake costs one wind sample per vertex per step and no Biot–Savart.

Shedding (Katz & Plotkin 2001, §13.8): at each step every wake vertex is convected
``x += V_bg(x, t_n) Δt``, a new row is inserted at the trailing edge carrying the previous
trailing-edge ring circulations, and the oldest row is dropped once the wake has ``max_rows``
rows (truncation). The net vortex left on the trailing-edge line, ``Γ_TE(t_{n+1}) −
Γ_TE(t_n)``, is the newly shed vorticity (Kelvin's theorem).
"""

from __future__ import annotations

import numpy as np

__all__ = ["Wake"]


class Wake:
    """Wake of one surface.

    Parameters
    ----------
    name : str
        Surface name (for messages).
    n : int
        Spanwise rings N of the surface.
    max_rows : int or None
        Truncation: at most this many rows (None: unlimited).
    """

    def __init__(self, name: str, n: int, max_rows: int | None):
        if max_rows is not None and (int(max_rows) != max_rows or max_rows < 1):
            raise ValueError(f"wake rows must be an integer >= 1 or None; got {max_rows!r}")
        self.name = name
        self.n = n
        self.max_rows = None if max_rows is None else int(max_rows)
        self.vertices = np.zeros((1, n + 1, 3))
        self.gamma = np.zeros((0, n))

    @property
    def rows(self) -> int:
        """Current number of wake rows K."""
        return self.gamma.shape[0]

    def copy(self) -> "Wake":
        """Independent copy."""
        w = Wake(self.name, self.n, self.max_rows)
        w.vertices = self.vertices.copy()
        w.gamma = self.gamma.copy()
        return w

    def attach(self, te_line: np.ndarray) -> None:
        """Put row 0 on the surface's trailing-edge ring line (N+1, 3) [m]."""
        self.vertices[0] = te_line

    def set_straight(self, te_line: np.ndarray, step: np.ndarray, rows: int,
                     gamma_te: np.ndarray) -> None:
        """A straight wake of ``rows`` rows, each ``step`` (N+1, 3) [m] long, all ``gamma_te``."""
        k = np.arange(rows + 1, dtype=np.float64)[:, None, None]
        self.vertices = te_line[None] + k * step[None]
        self.gamma = np.repeat(np.asarray(gamma_te, dtype=np.float64)[None], rows, axis=0)

    def convect_and_shed(self, velocity: np.ndarray, dt: float, gamma_te: np.ndarray) -> None:
        """Convect all vertices by ``velocity`` (K+1, N+1, 3) [m/s] over ``dt`` [s], then shed.

        A new row 0 (placed on the trailing edge at the next :meth:`attach`) is inserted with
        circulation ``gamma_te`` (N,); rows beyond ``max_rows`` are dropped.
        """
        moved = self.vertices + velocity * dt
        verts = np.concatenate([moved[:1], moved], axis=0)
        gam = np.concatenate([np.asarray(gamma_te, dtype=np.float64)[None], self.gamma], axis=0)
        if self.max_rows is not None and gam.shape[0] > self.max_rows:
            gam = gam[:self.max_rows]
            verts = verts[:self.max_rows + 1]
        self.vertices = verts
        self.gamma = gam

    def describe_vertex(self, i: int) -> str:
        """Error-message name of flat vertex ``i``."""
        return (f"wake vertex (row {i // (self.n + 1)}, column {i % (self.n + 1)}) of "
                f"surface {self.name!r}")
