"""Numba kernels of the vortex lattice: the Biot–Savart law of a straight segment, and the
velocity matrix of vortex rings laid out as grids (the AIC is its normal component).

The segment law is written once, :func:`segment_law` (generic over float64 and float32);
the blocked grid kernels here and the far-wake kernel of :mod:`gustenv.aero.farfield` call
it. The kernels take flat arrays (no Python objects), work on blocks of :data:`BLOCK`
targets, evaluate every segment of a grid (each edge shared by two rings) once per block,
and are compiled once per machine (``cache=True``); the inner loop over a block is
branch-free, so LLVM vectorises it (``fastmath``, ``error_model="numpy"``). The slow,
obviously-correct NumPy references the tests compare them against are
:mod:`gustenv.aero._reference`.

Vortex core
-----------
A hard cut-off: a segment induces nothing at a point closer than ``core`` [m] to its line
(``|r1 × r2|² ≤ core² |r0|²``) or to either end. A point on the segment itself (a bound
segment's own midpoint) therefore sees no self-induction, which is what the Joukowski force
of the segment needs. Optionally (``rc4 = r_c⁴ > 0``) a smooth Vatistas (n = 2) core on top:
the induced velocity is multiplied by ``h² / sqrt(h⁴ + r_c⁴)``, h the distance to the line,
so a wake vortex passing close to a collocation point (a tail in the wing's wake) induces a
bounded velocity, ``Γ h / (2π sqrt(h⁴ + r_c⁴))`` near a long segment, instead of Γ/(2πh).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["segment_law", "block_segment", "accumulate_segments", "BLOCK",
           "grid_ring_velocity_blocked"]

_INV_4PI = 1.0 / (4.0 * np.pi)


_OPTS = dict(cache=True, fastmath=True, error_model="numpy")

#: Targets per SIMD block of the blocked kernels (and of :mod:`gustenv.aero.farfield`).
BLOCK = 16


@njit(**_OPTS)
def segment_law(r1x, r1y, r1z, n1, r2x, r2y, r2z, n2, g, cut, smooth, core, zero):
    """The Biot–Savart law of a straight vortex segment a → b at a point p — the one
    implementation every evaluator calls, in the dtype of its arguments (float64 or float32).

    From r1 = p − a, r2 = p − b and their norms n1, n2 [m]: ``(k, cx, cy, cz)`` with the
    induced velocity k·c [m/s], c = r1 × r2, ``k = g (n1 + n2) / (n1 n2 (n1 n2 + r1·r2))``
    and g = Γ/4π [m²/s] (Katz & Plotkin 2001, eq. 10.115, in this form). Beside the segment
    (r1·r2 < 0) ``n1 n2 + r1·r2`` cancels, so there it is taken as ``|c|² / (n1 n2 − r1·r2)``
    (the same number: ``(n1 n2)² − (r1·r2)² = |c|²``). Zero inside the hard cut-off:
    ``|c|² ≤ cut`` (cut = core² |r0|², r0 = b − a) or an end within ``core`` [m];
    ``smooth`` = r_c⁴ |r0|⁴ > 0 applies the Vatistas factor (module docstring). ``zero`` is
    0 in the evaluation dtype."""
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    c2 = cx * cx + cy * cy + cz * cz
    nn = n1 * n2
    dot = r1x * r2x + r1y * r2y + r1z * r2z
    beside = dot < zero
    num = (n1 + n2) * (nn - dot) if beside else n1 + n2
    den = nn * (c2 if beside else nn + dot)
    ok = (c2 > cut) & (min(n1, n2) > core)
    k = g * num / den if ok else zero
    if smooth > zero:
        k = k * c2 / np.sqrt(c2 * c2 + smooth) if ok else zero
    return k, cx, cy, cz


@njit(inline="always", **_OPTS)
def block_segment(R, a, b, j, g, cut, smooth, core, zero):
    """:func:`segment_law` of the segment a → b at target j of a block, whose relative
    vectors (x, y, z, |r|) from every vertex are ``R`` (nv, 4, BLOCK) in the evaluation
    dtype."""
    return segment_law(R[a, 0, j], R[a, 1, j], R[a, 2, j], R[a, 3, j], R[b, 0, j],
                       R[b, 1, j], R[b, 2, j], R[b, 3, j], g, cut, smooth, core, zero)


@njit(inline="always", **_OPTS)
def accumulate_segments(R, a0, a1, step, ga, la, lr, rc4, zero, i4p, core, ux, uy, uz):
    """Add the velocity of the segments a → a + step, a in [a0, a1) (circulation ga[a],
    cut-off la[a] = core² l², smooth core lr[a] = rc⁴ l⁴), at one block of targets to
    (ux, uy, uz) (BLOCK,); all arithmetic in R's dtype, i4p = 1/4π and ``zero`` in it. The
    smooth core takes its own loop so the plain one vectorises."""
    for a in range(a0, a1):
        g = ga[a]
        if g == zero:
            continue
        g = g * i4p
        if rc4 > 0.0:
            for j in range(BLOCK):
                k, cx, cy, cz = block_segment(R, a, a + step, j, g, la[a], lr[a], core, zero)
                ux[j] += k * cx
                uy[j] += k * cy
                uz[j] += k * cz
        else:
            for j in range(BLOCK):
                k, cx, cy, cz = block_segment(R, a, a + step, j, g, la[a], zero, core, zero)
                ux[j] += k * cx
                uy[j] += k * cy
                uz[j] += k * cz


@njit(**_OPTS)
def _crossing(R, zero, nb, t0, vert_off, rows, cols, core):
    """First target t0 + j (j < nb) of a block with a cut-off pair (``zero[j]`` > 0) that
    lies within ``core`` of a segment between its ends (relative vectors R), else −1."""
    for j in range(nb):
        if zero[j] == 0.0:
            continue
        for g in range(rows.shape[0]):
            st = cols[g] + 1
            for i in range(rows[g] + 1):
                for c in range(cols[g] + 1):
                    a = vert_off[g] + i * st + c
                    for b in (a + 1 if c < cols[g] else -1, a + st if i < rows[g] else -1):
                        if b < 0:
                            continue
                        dx = R[a, 0, j] - R[b, 0, j]
                        dy = R[a, 1, j] - R[b, 1, j]
                        dz = R[a, 2, j] - R[b, 2, j]
                        l2 = dx * dx + dy * dy + dz * dz
                        u = (R[a, 0, j] * dx + R[a, 1, j] * dy + R[a, 2, j] * dz) / l2 \
                            if l2 > 0.0 else 0.0
                        u = min(max(u, 0.0), 1.0)
                        ex = R[a, 0, j] - u * dx
                        ey = R[a, 1, j] - u * dy
                        ez = R[a, 2, j] - u * dz
                        if ex * ex + ey * ey + ez * ez <= core * core:
                            return t0 + j
    return -1


@njit(**_OPTS)
def _grid_cutoffs(verts, vert_off, rows, cols, core, rc4):
    """Cut-offs (core² l²) and smooth cores (rc⁴ l⁴) of the spanwise (a → a+1) and chordwise
    (a → a+cols+1) segments of packed grids, indexed by the start vertex (nv,) each:
    ``(cut_span, smooth_span, cut_chord, smooth_chord)``."""
    nv = verts.shape[1]
    ls = np.zeros(nv)
    lc = np.zeros(nv)
    for a in range(nv - 1):
        dx = verts[0, a + 1] - verts[0, a]
        dy = verts[1, a + 1] - verts[1, a]
        dz = verts[2, a + 1] - verts[2, a]
        ls[a] = dx * dx + dy * dy + dz * dz
    for g in range(rows.shape[0]):
        st = cols[g] + 1
        for a in range(vert_off[g], vert_off[g] + rows[g] * st):
            b = a + st
            dx = verts[0, b] - verts[0, a]
            dy = verts[1, b] - verts[1, a]
            dz = verts[2, b] - verts[2, a]
            lc[a] = dx * dx + dy * dy + dz * dz
    core2 = core * core
    return core2 * ls, rc4 * ls * ls, core2 * lc, rc4 * lc * lc


@njit(inline="always", **_OPTS)
def _block_vectors(targets, t0, vx, vy, vz, R, tp):
    """Relative vectors (x, y, z, |r|) from every vertex to the targets t0 .. t0 + 15 into R
    (nv, 4, BLOCK) (tp: (3, BLOCK) scratch); a short last block repeats target t0.
    Returns the block's size."""
    nb = min(BLOCK, targets.shape[0] - t0)
    for j in range(BLOCK):
        jj = t0 + j if j < nb else t0
        tp[0, j] = targets[jj, 0]
        tp[1, j] = targets[jj, 1]
        tp[2, j] = targets[jj, 2]
    for v in range(vx.shape[0]):
        for j in range(BLOCK):
            ax = tp[0, j] - vx[v]
            ay = tp[1, j] - vy[v]
            az = tp[2, j] - vz[v]
            R[v, 0, j] = ax
            R[v, 1, j] = ay
            R[v, 2, j] = az
            R[v, 3, j] = np.sqrt(ax * ax + ay * ay + az * az)
    return nb


@njit(inline="always", **_OPTS)     # LLVM leaves this loop as a call: 1.9x slower
def _block_segment_velocity(R, a0, a1, step, cut, smooth, core, w, zero):
    """Velocity per unit circulation of the segments a -> a + step, a in [a0, a1), at one
    block of targets, into w (nv, 3, BLOCK); counts cut-off pairs per target in ``zero``."""
    for a in range(a0, a1):
        for j in range(BLOCK):
            k, cx, cy, cz = block_segment(R, a, a + step, j, _INV_4PI, cut[a], smooth[a], core,
                                          0.0)
            w[a, 0, j] = k * cx
            w[a, 1, j] = k * cy
            w[a, 2, j] = k * cz
            zero[j] += 1.0 if k == 0.0 else 0.0


@njit(**_OPTS)
def grid_ring_velocity_blocked(targets, verts, vert_off, rows, cols, ring_off, core, rc4,
                               out_vel_t):
    """Velocity per unit circulation of vortex rings laid out as grids, overwritten into
    ``out_vel_t`` (nr, 3, nt) [1/m] (ring, component, target).

    Grid g has (rows[g]+1) × (cols[g]+1) ring vertices, flat and row-major from
    ``vert_off[g]`` in ``verts`` (3, nv) [m], and rows[g] × cols[g] rings numbered from
    ``ring_off[g]``. Per block of 16 targets each segment is evaluated once and every ring
    gathers its four sides (leading +, trailing −, outer side +, inner side −), 16
    contiguous targets at a time.

    Returns
    -------
    hit : int
        Index of the first target lying within ``core`` of a segment between its ends
        (crossing or coincident surfaces), −1 if none.
    """
    nv = verts.shape[1]
    cs, ss, cc, sc = _grid_cutoffs(verts, vert_off, rows, cols, core, rc4)
    R = np.empty((nv, 4, BLOCK))
    tp = np.empty((3, BLOCK))
    S = np.zeros((nv, 3, BLOCK))
    H = np.zeros((nv, 3, BLOCK))
    zero = np.empty(BLOCK)
    hit = -1
    for t0 in range(0, targets.shape[0], BLOCK):
        nb = _block_vectors(targets, t0, verts[0], verts[1], verts[2], R, tp)
        zero[:] = 0.0
        if nv > 1:
            _block_segment_velocity(R, 0, nv - 1, 1, cs, ss, core, S, zero)
        for g in range(rows.shape[0]):
            st = cols[g] + 1
            _block_segment_velocity(R, vert_off[g], vert_off[g] + rows[g] * st, st, cc, sc,
                                    core, H, zero)
        for g in range(rows.shape[0]):
            st = cols[g] + 1
            for i in range(rows[g]):
                a0 = vert_off[g] + i * st
                r0 = ring_off[g] + i * cols[g]
                for c in range(cols[g]):
                    a = a0 + c
                    b = a + st
                    for x in range(3):
                        if nb == BLOCK:        # constant trip count: vectorised stores
                            for j in range(BLOCK):
                                out_vel_t[r0 + c, x, t0 + j] = (S[a, x, j] - S[b, x, j]
                                                                + H[a + 1, x, j] - H[a, x, j])
                        else:
                            for j in range(nb):
                                out_vel_t[r0 + c, x, t0 + j] = (S[a, x, j] - S[b, x, j]
                                                                + H[a + 1, x, j] - H[a, x, j])
        if hit < 0:
            hit = _crossing(R, zero, nb, t0, vert_off, rows, cols, core)
    return hit
