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

from gustenv.aero import _kernels

__all__ = ["Wake", "wake_grids", "velocity_from_grids"]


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


def _net(w: "Wake"):
    """Net spanwise (K+1, N) and chordwise (K, N+1) segment circulations of a wake."""
    g = w.gamma
    pad = np.zeros((1, w.n))
    span = np.concatenate([g, pad]) - np.concatenate([pad, g])
    z = np.zeros((g.shape[0], 1))
    chord = np.concatenate([z, g], axis=1) - np.concatenate([g, z], axis=1)
    return span, chord


def wake_grids(wakes, part: str = "all") -> tuple:
    """All wakes packed for :func:`gustenv.aero._kernels.grid_velocity_blocked`.

    Parameters
    ----------
    wakes : sequence of Wake
    part : {"all", "near", "far"}
        "near": the first ring row (vertex rows 0–1, moving with the trailing edge within a
        step: the spanwise segments of row 0 and the chordwise ones of the first row);
        "far": everything else (fixed in G during a step). near + far = all.

    Returns
    -------
    tuple
        ``(verts (3, nv), vert_off, rows, cols, g_span (nv,), g_chord (nv,))``.
    """
    vs, vo, rw, cl, gs, gc = [], [], [], [], [], []
    nv = 0
    for w in wakes:
        k = w.rows
        if k == 0:
            continue
        span, chord = _net(w)
        if part == "all":
            V, sp, ch = w.vertices, span, chord
        elif part == "near":
            sp = np.concatenate([span[:1], np.zeros_like(span[:1])])
            V, ch = w.vertices[:2], chord[:1]
        elif part == "far":
            V, sp, ch = w.vertices[1:], span[1:], chord[1:]
        else:
            raise ValueError(f"part must be 'all', 'near' or 'far'; got {part!r}")
        r = V.shape[0]
        vs.append(V.reshape(-1, 3))
        vo.append(nv)
        rw.append(r - 1)
        cl.append(w.n)
        gs.append(np.concatenate([sp, np.zeros((r, 1))], axis=1).reshape(-1))
        gc.append(np.concatenate([ch, np.zeros((1, w.n + 1))], axis=0).reshape(-1))
        nv += r * (w.n + 1)
    ints = [np.array(x, dtype=np.int64) for x in (vo, rw, cl)]
    verts = (np.ascontiguousarray(np.concatenate(vs).T) if vs else np.zeros((3, 0)))
    flt = [np.concatenate(x) if x else np.zeros(0) for x in (gs, gc)]
    return verts, ints[0], ints[1], ints[2], flt[0], flt[1]


def velocity_from_grids(targets: np.ndarray, packed: tuple, core: float,
                        out: np.ndarray | None = None, rc: float = 0.0) -> np.ndarray:
    """Velocity (nt, 3) [m/s] at ``targets`` induced by packed wake grids (:func:`wake_grids`).

    ``core`` is the hard cut-off radius [m], ``rc`` the smooth (Vatistas) core radius [m].
    Evaluated by :func:`~gustenv.aero._kernels.grid_velocity_blocked`.
    """
    if out is None:
        out = np.zeros((targets.shape[0], 3))
    verts, vo, rw, cl, gs, gc = packed
    if rw.size and targets.shape[0]:
        _kernels.grid_velocity_blocked(np.ascontiguousarray(targets), verts, vo, rw, cl, gs,
                                       gc, float(core), float(rc) ** 4, out)
    return out
