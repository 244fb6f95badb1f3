"""The discrete operators of the LES on Z-pencil arrays.

Every field the solver holds is a Z pencil (full z, a chunk of y and x; the whole array in a
serial run). x and y operators transpose to the X or Y pencil, multiply by the Fourier symbol
of the compact scheme (:class:`les.compact.PeriodicAxis`) and transpose back; z operators are
the tridiagonal compact systems of :func:`les.compact.z_operator`. Several fields are stacked
along z so that one transpose serves all of them.
"""

from __future__ import annotations

import numpy as np

from les.compact import PeriodicAxis, z_operator
from les.filters import filter_transfer, z_filter
from les.grid import Grid
from les.parallel import Decomposition

__all__ = ["Operators"]


class Operators:
    """Compact derivatives, interpolations and the explicit filter on the LES grid.

    Parameters
    ----------
    grid : Grid
    decomp : Decomposition
    alpha_f : float or None
        Gaitonde–Visbal filter parameter; ``None`` disables :meth:`filter`.
    """

    def __init__(self, grid: Grid, decomp: Decomposition, alpha_f: float | None = 0.49):
        self.grid = grid
        self.decomp = decomp
        self.ax = PeriodicAxis(grid.nx, grid.lx)
        self.ay = PeriodicAxis(grid.ny, grid.ly)
        self.alpha_f = alpha_f
        if alpha_f is not None:
            self.ax.set_filter(filter_transfer(self.ax.omega, alpha_f))
            self.ay.set_filter(filter_transfer(self.ay.omega, alpha_f))
        nz, H = grid.nz, grid.lz
        self.z = {
            ("d1", 1): z_operator("d1", nz, H, 1),
            ("d1", -1): z_operator("d1", nz, H, -1),
            ("d1_nc", -1): z_operator("d1_nc", nz, H, -1),
            ("d1_cn", 1): z_operator("d1_cn", nz, H, 1),
            ("i_nc", 1): z_operator("i_nc", nz, H, 1),
            ("i_cn", 1): z_operator("i_cn", nz, H, 1),
            ("d1_onesided", 1): z_operator("d1_onesided", nz, H),
        }
        if alpha_f is not None:
            self.z["filter", 1] = z_filter(nz, H, alpha_f, 1)
            self.z["filter", -1] = z_filter(nz, H, alpha_f, -1)

    # ---- z ----------------------------------------------------------------------------
    def zop(self, kind: str, f: np.ndarray, parity: int = 1) -> np.ndarray:
        """Apply the z operator ``kind`` to a Z-pencil array of the given parity."""
        return self.z[kind, parity].apply(f)

    # ---- x and y ----------------------------------------------------------------------
    def xy(self, fields, xkinds=None, ykinds=None):
        """Apply x and/or y operators to a list of Z-pencil arrays.

        Parameters
        ----------
        fields : list of ndarray
            Z-pencil arrays (any z sizes).
        xkinds, ykinds : list (one entry per field) of str, tuple of str, or None
            Operator kinds of :class:`les.compact.PeriodicAxis` per field (``None``: identity).

        Returns
        -------
        list of ndarray
        """
        n = len(fields)
        xkinds = [None] * n if xkinds is None else list(xkinds)
        ykinds = [None] * n if ykinds is None else list(ykinds)
        d = self.decomp
        sizes = [f.shape[0] for f in fields]
        edges = np.concatenate([[0], np.cumsum(sizes)])
        stack = np.concatenate(fields, axis=0) if n > 1 else fields[0]
        owned = n > 1  # a fresh array: operate in place (no defensive copy of the input)
        nzt = int(edges[-1])
        ys = d.z_to_y(stack)
        # z is split in Y pencils: find which stacked levels are local
        zsl = d.slices("y", nz=nzt)[0]
        lo = zsl.start
        pieces = []
        for i in range(n):
            a, b = max(edges[i], zsl.start), min(edges[i + 1], zsl.stop)
            pieces.append((i, a - lo, b - lo))
        if any(k is not None for k in ykinds):
            ys = ys.copy() if ys is stack and not owned else ys
            for i, a, b in pieces:
                if ykinds[i] is not None and b > a:
                    ys[a:b] = self.ay.apply(ys[a:b], ykinds[i], axis=1)
        if any(k is not None for k in xkinds):
            xs = d.y_to_x(ys)
            xs = xs.copy() if xs is stack and not owned else xs
            for i, a, b in pieces:
                if xkinds[i] is not None and b > a:
                    xs[a:b] = self.ax.apply(xs[a:b], xkinds[i], axis=2)
            ys = d.x_to_y(xs)
        out = d.y_to_z(ys, nz=nzt)
        return [out[edges[i]:edges[i + 1]] for i in range(n)]

    # ---- filter -------------------------------------------------------------------------
    def filter(self, u, v, w):
        """Apply the explicit sixth-order filter in x, y and z to the velocity."""
        if self.alpha_f is None:
            return u, v, w
        uf, vf, wf = self.xy([u, v, w], ["filter"] * 3, ["filter"] * 3)
        return (self.zop("filter", uf, 1), self.zop("filter", vf, 1),
                self.zop("filter", wf, -1))
