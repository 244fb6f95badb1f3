"""Numba kernels of the solver's per-solve glue: the rigid fit of the AIC reuse and the force
points of a lattice.

Flat float64 arrays in, one call per solve or lattice (the arithmetic NumPy would spread over
a dozen small temporaries and LAPACK wrappers). The NumPy versions they replace are kept in
``tests/aero/test_subiteration.py``, which checks them equal to round-off.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["kabsch_rotation", "force_points", "gather_grids"]

_OPTS = dict(cache=True, fastmath=False, error_model="numpy")


@njit(**_OPTS)
def kabsch_rotation(h):
    """Proper rotation R (3, 3) minimising Σ |R x_i − y_i|² from the cross-covariance
    ``h = Σ x_i y_iᵀ`` (3, 3) of centred point sets (Kabsch 1976): with ``h = U S Vᵀ``,
    ``R = V diag(1, 1, det(V Uᵀ)) Uᵀ``."""
    u, _, vt = np.linalg.svd(h)
    v = np.ascontiguousarray(vt.T)
    if np.linalg.det(v @ u.T) < 0.0:
        for i in range(3):
            v[i, 2] = -v[i, 2]
    return v @ u.T


@njit(**_OPTS)
def force_points(seg_a, seg_b, seg_vel, force_seg, mid, vel):
    """Midpoints ``mid`` (nf, 3) [m] and body velocities ``vel`` (nf, 3) [m/s] (out) of the
    force-carrying segments ``force_seg`` (nf,) of the bound segments (ns, 3)."""
    for i in range(force_seg.shape[0]):
        s = force_seg[i]
        for c in range(3):
            mid[i, c] = 0.5 * (seg_a[s, c] + seg_b[s, c])
            vel[i, c] = seg_vel[s, c]


@njit(**_OPTS)
def gather_grids(ring_verts, wake_row1, gamma_ext, v_idx, span_p, span_m, chord_p, chord_m,
                 verts, g_span, g_chord):
    """Pack grids from the bound ring vertices and the first wake row (the index maps of
    :func:`gustenv.aero.nearfield.layout`).

    Vertex index ``i`` of ``v_idx`` (nv,) is ring vertex ``i`` of ``ring_verts`` (3, nvb) [m]
    for i < nvb, else row-1 wake vertex ``i − nvb`` of ``wake_row1`` (nw1, 3) [m]; the
    circulation indices ``span_p, span_m, chord_p, chord_m`` (nv,) index ``gamma_ext``
    = [Γ (nb); Γ_wake,0 (nw); 0]. Out: ``verts`` (3, nv) [m], ``g_span = Γ[span_p] −
    Γ[span_m]`` and ``g_chord`` alike (nv,) [m²/s].
    """
    nvb = ring_verts.shape[1]
    for v in range(v_idx.shape[0]):
        i = v_idx[v]
        for c in range(3):
            verts[c, v] = ring_verts[c, i] if i < nvb else wake_row1[i - nvb, c]
        g_span[v] = gamma_ext[span_p[v]] - gamma_ext[span_m[v]]
        g_chord[v] = gamma_ext[chord_p[v]] - gamma_ext[chord_m[v]]
