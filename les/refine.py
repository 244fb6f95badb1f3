"""Coarse grids of a staged spin-up and the refinement of a velocity field onto a finer grid.

A spin-up stage runs on the target grid coarsened by a power of two ``c`` in every direction
(``nx/c × ny/c × ((nz − 1)/c + 1)`` nodes over the same domain, so every coarse node is a
target node). Its final state is carried to the next, finer grid by

* **x, y**: spectral interpolation — zero-padding of the 2D real FFT of every level
  (``scipy.fft``), which is exact for the band-limited periodic field the coarse grid holds;
  the coarse Nyquist modes (not representable as a real, symmetric mode on the finer grid) are
  dropped; the explicit filter has removed them already (transfer 0 at k Δ = π for α_f = 0.49
  is 0.02 of the coarse value … 0 for α_f → 0.5).
* **z**: the LES's own sixth-order compact mid-point interpolation (``i_nc`` with the parity
  closures of the free-slip walls: u, v even, w odd), applied once per halving of Δz, so the
  new levels are interpolated exactly as the solver interpolates between nodes and the coarse
  levels are kept unchanged.

The refined field is then projected onto the discretely divergence-free fields of the finer
grid by the caller (:class:`les.solver.LES` projection); the coarse field was divergence-free
on the coarse grid, so the projection removes only the interpolation's small defect.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft

from les.compact import z_operator
from les.grid import Grid

__all__ = ["coarse_grid", "refinement_ratio", "refine_component", "PARITY"]

#: Parity of each velocity component about the free-slip walls (u, v even; w odd).
PARITY = {"u": 1, "v": 1, "w": -1}


def coarse_grid(grid: Grid, factor: int) -> Grid:
    """The grid ``factor`` times coarser than ``grid`` in x, y and z over the same domain.

    Raises
    ------
    ValueError
        If ``factor`` is not a power of two >= 2, does not divide ``nx``, ``ny`` and
        ``nz − 1``, or leaves a grid smaller than :class:`les.grid.Grid` allows.
    """
    f = int(factor)
    if f != factor or f < 2 or f & (f - 1):
        raise ValueError(f"coarsening factor must be a power of two >= 2, got {factor}")
    for name, n in (("nx", grid.nx), ("ny", grid.ny), ("nz - 1", grid.nz - 1)):
        if n % f:
            raise ValueError(f"coarsening factor {f} does not divide the target grid's "
                             f"{name} = {n}")
    try:
        return Grid(grid.lx, grid.ly, grid.lz, grid.nx // f, grid.ny // f,
                    (grid.nz - 1) // f + 1)
    except ValueError as exc:
        raise ValueError(f"coarsening factor {f} of the {grid.nx} x {grid.ny} x {grid.nz} "
                         f"grid leaves too small a grid: {exc}") from None


def refinement_ratio(coarse: Grid, fine: Grid) -> int:
    """The power-of-two ratio ``fine/coarse`` of two nested grids over the same domain."""
    if (coarse.lx, coarse.ly, coarse.lz) != (fine.lx, fine.ly, fine.lz):
        raise ValueError(f"grids span different domains: {coarse.lx, coarse.ly, coarse.lz} vs "
                         f"{fine.lx, fine.ly, fine.lz} m")
    r = fine.nx // coarse.nx
    ok = (r >= 1 and not r & (r - 1) and fine.nx == r * coarse.nx and fine.ny == r * coarse.ny
          and fine.nz - 1 == r * (coarse.nz - 1))
    if not ok:
        raise ValueError(f"grid {fine.nx} x {fine.ny} x {fine.nz} is not a power-of-two "
                         f"refinement of {coarse.nx} x {coarse.ny} x {coarse.nz}")
    return r


def _refine_z(a: np.ndarray, nz: int, height: float, parity: int, ratio: int) -> np.ndarray:
    """Halve Δz ``log2(ratio)`` times with the compact mid-point interpolation (axis 0)."""
    while ratio > 1:
        mid = z_operator("i_nc", nz, height, parity).apply(a)
        out = np.empty((2 * nz - 1,) + a.shape[1:])
        out[0::2] = a
        out[1::2] = mid
        a, nz, ratio = out, 2 * nz - 1, ratio // 2
    return a


def refine_component(a: np.ndarray, coarse: Grid, fine: Grid, parity: int,
                     ys: slice = slice(None), xs: slice = slice(None)) -> np.ndarray:
    """Interpolate one velocity component from ``coarse`` to ``fine`` nodes.

    Parameters
    ----------
    a : ndarray, shape (coarse.nz, coarse.ny, coarse.nx)
        The whole coarse field [m/s].
    coarse, fine : Grid
        Nested grids (:func:`refinement_ratio`).
    parity : int
        +1 for u, v (even about the walls), −1 for w (odd).
    ys, xs : slice
        The part of the fine (y, x) plane to return (a rank's Z pencil); the whole plane
        by default.

    Returns
    -------
    ndarray, shape (fine.nz, len(ys), len(xs))
    """
    r = refinement_ratio(coarse, fine)
    a = np.asarray(a, float)
    if a.shape != coarse.shape:
        raise ValueError(f"coarse field must have shape {coarse.shape}, got {a.shape}")
    if parity not in (1, -1):
        raise ValueError(f"parity must be +1 or -1, got {parity}")
    az = _refine_z(a, coarse.nz, coarse.lz, parity, r)
    nyc, nxc = coarse.ny, coarse.nx
    h, hx = nyc // 2, nxc // 2
    scale = (fine.nx * fine.ny) / (nxc * nyc)
    out = np.empty((fine.nz,) + np.empty((fine.ny, fine.nx))[ys, xs].shape)
    pad = np.zeros((fine.ny, fine.nx // 2 + 1), dtype=complex)
    for k in range(fine.nz):  # one plane at a time: bounded memory for large grids
        spec = sfft.rfft2(az[k]) * scale
        # the coarse Nyquist modes (row h, column hx) are dropped
        pad[:h, :hx] = spec[:h, :hx]
        pad[fine.ny - h + 1:, :hx] = spec[h + 1:, :hx]
        out[k] = sfft.irfft2(pad, s=(fine.ny, fine.nx))[ys, xs]
    return out
