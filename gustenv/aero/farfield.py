"""Induced velocity of packed ring grids: a row hierarchy by distance, in double or single.

One packed ring-grid type (:class:`FarWake`) and one evaluator (:func:`far_wake_velocity`)
serve every grid of a solve. The far wake (every wake's vertex rows ≥ 1, fixed in G during a
time step) acts on the
collocation and force points of the lattice once per step, N_target × N_wake-segment pairs:
the costliest part of a UVLM step. Two economies, both optional:

*Rows merged by distance* (``opening`` θ > 0). A run of f consecutive wake ring rows acts on a
block of 16 targets through one ring row — its first and last vertex rows, the rows' mean
circulation (which keeps the run's vortex-dipole moment) — when the run's streamwise length L
and its distance d from the targets (bounding boxes) satisfy ``L ≤ θ d``. The error of a
merged run is of order (L/d)² of its own contribution (the quadrupole term of a far-field
expansion), so θ bounds it like the opening angle of a Barnes–Hut tree code. The run length
f is chosen per target block and per wake, doubling up to :data:`MAX_MERGE` as the rows
recede: near rows stay exact, distant ones are merged 2, 4, 8 at a time. θ = 0 evaluates
every row (the exact far wake).

*Single precision* (``precision="single"``). The target − vertex differences are formed in
double and rounded to float32 (so they carry float32's relative precision of the distance,
not of the coordinates: the aircraft flies kilometres from the origin of G, and a target at
the midpoint of its own bound segment stays on that segment's line to ~1e-8 of its length,
inside the vortex core), then every segment is evaluated in float32 (8 lanes per AVX2
register, reciprocal estimates) and each wake's sum at a block is added to float64: ~2e-6
relative error, far below the discretisation; ~1.7× faster on this project's reference core
(AMD znver1).

With θ = 0 and double precision the evaluation is exact (the Biot–Savart sum of every
segment). The same kernel evaluates every ring grid of a solve: the far wake
(:func:`pack_far_wake`), the first wake row (:func:`pack_near_row`, exact) and the bound rings
(:func:`pack_lattice`).
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit

from gustenv.aero._fastpath import dist2
from gustenv.aero._kernels import BLOCK, accumulate_segments
from gustenv.aero.numerics import PRECISIONS

__all__ = ["FarWake", "pack_far_wake", "pack_near_row", "pack_ring_grids", "pack_lattice", "lattice_layout",
           "far_wake_velocity", "MAX_MERGE"]

#: Most ring rows merged into one.
MAX_MERGE = 16


_OPTS = dict(cache=True, fastmath=True, error_model="numpy")
_ZERO = np.zeros(1)              # the appended 0 of the circulation source


class FarWake(NamedTuple):
    """Ring grids packed for :func:`far_wake_velocity` (vertex rows 0..K of each grid, G).

    Ring row 0 of a grid is not evaluated: its circulation only enters the spanwise segment
    on vertex row 1 (``Γ_1 − Γ_0``; for a wake, row 0 is the near row evaluated elsewhere).
    Likewise the grid may continue behind its last row with rings of circulation ``tail``
    evaluated elsewhere (0 for a wake's end: the last spanwise segment closes the rings)."""

    verts: np.ndarray      #: (3, nv) vertices [m], wake by wake, row-major (K+1) × (N+1)
    off: np.ndarray        #: (nw,) first vertex of each wake
    rows: np.ndarray       #: (nw,) ring rows K
    cols: np.ndarray       #: (nw,) ring columns N
    gamma: np.ndarray      #: (sum K N,) ring circulations [m²/s], wake by wake, row-major
    goff: np.ndarray       #: (nw,) first ring of each wake
    row_lo: np.ndarray     #: (n_vertex_rows, 3) bounding box of every vertex row [m]
    row_hi: np.ndarray
    row_len: np.ndarray    #: (n_vertex_rows,) longest edge to the next vertex row [m]
    row_off: np.ndarray    #: (nw,) first vertex row of each wake
    tail: np.ndarray       #: (sum N,) circulation continuing behind each grid's last row
    toff: np.ndarray       #: (nw,) first entry of each grid in ``tail``


def pack_ring_grids(verts, gammas, tails=None) -> FarWake:
    """Pack ring grids: vertices ``verts[i]`` (K+1, N+1, 3) [m], G, ring circulations
    ``gammas[i]`` (K, N) [m²/s] and optional ``tails[i]`` (N,) (default 0); see
    :class:`FarWake` for what rows 0 and the tail mean."""
    lay = _grid_layout(tuple(g.shape for g in gammas))
    rows, cols = lay["rows"], lay["cols"]
    if not verts:
        z = np.zeros((0, 3))
        return FarWake(np.zeros((3, 0)), rows, rows, cols, np.zeros(0), rows, z, z,
                       np.zeros(0), rows, np.zeros(0), rows)
    vt = np.concatenate([v.reshape(-1, 3) for v in verts]).T.copy()
    gamma = np.concatenate([g.reshape(-1) for g in gammas])
    tail = (np.zeros(int(cols.sum())) if tails is None
            else np.ascontiguousarray(np.concatenate(tails), dtype=np.float64))
    n_vrows = lay["n_vrows"]
    lo, hi, ln = np.empty((n_vrows, 3)), np.empty((n_vrows, 3)), np.zeros(n_vrows)
    _row_boxes(vt, lay["off"], rows, cols, lay["row_off"], lo, hi, ln)
    return FarWake(vt, lay["off"], rows, cols, gamma, lay["goff"], lo, hi, ln, lay["row_off"],
                   tail, lay["toff"])


@lru_cache(maxsize=64)
def _grid_layout(shapes: tuple) -> dict:
    """Offsets of ring grids of (K, N) ``shapes`` in a :class:`FarWake` (read-only)."""
    rows = np.array([k for k, _ in shapes], dtype=np.int64)
    cols = np.array([n for _, n in shapes], dtype=np.int64)

    def starts(sizes):
        return np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)

    out = dict(rows=rows, cols=cols, off=starts((rows + 1) * (cols + 1)),
               goff=starts(rows * cols), row_off=starts(rows + 1), toff=starts(cols))
    for a in out.values():
        a.setflags(write=False)
    out["n_vrows"] = int((rows + 1).sum())
    return out


def pack_far_wake(wakes) -> FarWake:
    """Pack the wakes (sequence of :class:`~gustenv.aero.wake.Wake`) for their far part (ring
    rows ≥ 1 and the spanwise segment between rows 0 and 1); those with no rows are left
    out."""
    live = [w for w in wakes if w.rows > 0]
    return pack_ring_grids([w.vertices for w in live], [w.gamma for w in live])


def pack_near_row(wakes) -> FarWake:
    """Pack the first ring row of every wake with rows (vertex rows 0–1, row 0 on the
    trailing-edge ring line): its spanwise segment on the trailing-edge line and its two
    chordwise sides, behind an unevaluated zero row and continued by its own circulation (the
    spanwise segment on vertex row 1 is :func:`pack_far_wake`'s). Near + far = the whole
    wake."""
    live = [w for w in wakes if w.rows > 0]
    return pack_ring_grids([np.concatenate([w.vertices[:1], w.vertices[:2]]) for w in live],
                           [np.concatenate([np.zeros((1, w.n)), w.gamma[:1]]) for w in live],
                           [w.gamma[0] for w in live])


@lru_cache(maxsize=64)
def lattice_layout(shapes: tuple) -> dict:
    """Index maps of :func:`pack_lattice` for surfaces of ``shapes`` ((M, N), ...), built
    once per layout: ``v`` indexes the ring vertices (nvb), ``g`` the circulation source
    [Γ (nb); 0], and ``off, rows, cols, goff, row_off, toff`` lay out the grids as in
    :class:`FarWake` (read-only int64 arrays)."""
    nb = sum(m * n for m, n in shapes)
    vs, gs = [], []
    voff = goff = 0
    for m, n in shapes:
        ring = voff + np.arange((m + 1) * (n + 1)).reshape(m + 1, n + 1)
        vs.append(np.concatenate([ring[:1], ring]))
        gs.append(np.concatenate([np.full((1, n), nb),
                                  goff + np.arange(m * n).reshape(m, n)]))
        voff += (m + 1) * (n + 1)
        goff += m * n
    out = dict(_grid_layout(tuple(g.shape for g in gs)))
    out["v"] = np.concatenate([a.ravel() for a in vs]).astype(np.int64)
    out["g"] = np.concatenate([a.ravel() for a in gs]).astype(np.int64)
    for a in (out["v"], out["g"]):
        a.setflags(write=False)
    return out


def pack_lattice(geometry, gamma) -> FarWake:
    """The bound rings of a lattice (``geometry``, circulations ``gamma`` (nb,) [m²/s]) as
    ring grids for :func:`far_wake_velocity`: per surface, its ring vertices behind an
    unevaluated zero row, closed on the trailing-edge ring line (``−Γ_TE``; the first wake
    row, :func:`pack_near_row`, carries ``+Γ_wake,0`` there). With the
    far-wake kernel the bound velocity at all solve targets costs one blocked (optionally
    merged and float32) pass. One gather with the cached :func:`lattice_layout`."""
    lay = lattice_layout(geometry.shapes)
    rows, cols = lay["rows"], lay["cols"]
    verts = np.empty((3, lay["v"].shape[0]))
    gam = np.empty(lay["g"].shape[0])
    _gather_lattice(geometry.ring_verts, np.concatenate([gamma, _ZERO]), lay["v"], lay["g"],
                    verts, gam)
    n_vrows = lay["n_vrows"]
    lo, hi, ln = np.empty((n_vrows, 3)), np.empty((n_vrows, 3)), np.zeros(n_vrows)
    _row_boxes(verts, lay["off"], rows, cols, lay["row_off"], lo, hi, ln)
    return FarWake(verts, lay["off"], rows, cols, gam, lay["goff"], lo, hi, ln,
                   lay["row_off"], np.zeros(int(cols.sum())), lay["toff"])


@njit(**_OPTS)
def _gather_lattice(ring_verts, gsrc, vi, gi, verts, gam):
    """verts[:, k] = ring_verts[:, vi[k]], gam = gsrc[gi]."""
    for k in range(vi.shape[0]):
        for c in range(3):
            verts[c, k] = ring_verts[c, vi[k]]
    for k in range(gi.shape[0]):
        gam[k] = gsrc[gi[k]]


@njit(**_OPTS)
def _row_boxes(verts, off, rows, cols, row_off, lo, hi, ln):
    """Bounding box of every vertex row, and its longest edge to the next row (0 for the
    last row)."""
    for w in range(rows.shape[0]):
        st = cols[w] + 1
        for r in range(rows[w] + 1):
            q = row_off[w] + r
            for c in range(3):
                lo[q, c] = np.inf
                hi[q, c] = -np.inf
            for j in range(st):
                v = off[w] + r * st + j
                for c in range(3):
                    x = verts[c, v]
                    lo[q, c] = min(lo[q, c], x)
                    hi[q, c] = max(hi[q, c], x)
                if r < rows[w]:
                    ln[q] = max(ln[q], np.sqrt(dist2(verts, v, v + st)))


@njit(**_OPTS)
def _run_boxes(rows, row_off, lo, hi, ln, nl, blo, bhi, bln):
    """For every vertex row q of a wake and run length f = 2^L ≤ 2^nl that fits in it: the
    bounding box ``blo/bhi[L, q]`` of vertex rows q..q+f and the run's length ``bln[L, q]``
    (the sum of ``ln`` over rows q..q+f-1) [m]."""
    for w in range(rows.shape[0]):
        for r in range(rows[w] + 1):
            q = row_off[w] + r
            for L in range(nl + 1):
                f = 1 << L
                if r + f > rows[w]:
                    break
                length = 0.0
                for i in range(q, q + f):
                    length += ln[i]
                bln[L, q] = length
                for c in range(3):
                    x = np.inf
                    y = -np.inf
                    for i in range(q, q + f + 1):
                        x = min(x, lo[i, c])
                        y = max(y, hi[i, c])
                    blo[L, q, c] = x
                    bhi[L, q, c] = y


@njit(inline="always", **_OPTS)
def _gap(tlo, thi, lo, hi):
    """Distance [m] between the boxes (tlo, thi) and (lo, hi)."""
    d2 = 0.0
    for c in range(3):
        g = max(0.0, max(lo[c] - thi[c], tlo[c] - hi[c]))
        d2 += g * g
    return np.sqrt(d2)


@njit(**_OPTS)
def _partition(k, q0, tlo, thi, blo, bhi, bln, theta, fmax, rr):
    """Vertex rows rr[0..m] (rr[0] = 1, rr[m] = k) splitting the far ring rows 1..k-1 of a
    wake into runs that each satisfy length <= theta * distance (single rows always do;
    run boxes and lengths from :func:`_run_boxes`); returns m."""
    rr[0] = 1
    m = 0
    i = 1
    f = 1
    lf = 0                                  # f = 2^lf
    while i < k:
        while f > 1:
            if i + f <= k:
                q = q0 + i
                if bln[lf, q] <= theta * _gap(tlo, thi, blo[lf, q], bhi[lf, q]):
                    break
            f //= 2
            lf -= 1
        while 2 * f <= fmax and i + 2 * f <= k:
            q = q0 + i
            if bln[lf + 1, q] > theta * _gap(tlo, thi, blo[lf + 1, q], bhi[lf + 1, q]):
                break
            f *= 2
            lf += 1
        i += f
        m += 1
        rr[m] = i
    return m


@njit(**_OPTS)
def _coarse_grid(w, m, rr, q0, off, cols, gamma, goff, tail, toff, verts, core2, rc4, mean,
                 gsp, gch, lsp, lch, rsp, rch):
    """Strengths and cut-offs of wake w's coarse grid (vertex rows rr[0..m], local vertex
    a = q (N+1) + j) into row w of the scratch arrays, from coarse row q0 on (the rows
    before it are those of the previous call): spanwise a -> a + 1 carries the difference
    of the mean circulations of the runs behind and ahead of vertex row rr[q] (ring row 0
    ahead of the first, the grid's ``tail`` behind the last), chordwise a -> a + N + 1 the
    difference of run q's mean circulation across column j. ``mean`` (K + 2, N + 2) is kept
    for wake w between calls."""
    n = cols[w]
    st = n + 1
    for q in range(q0, m + 2):      # mean row 0: ring row 0 (near wake); row m + 1: the tail
        mean[q, 0] = 0.0
        mean[q, n + 1] = 0.0
        for j in range(n):
            s = 0.0
            if q == 0:
                s = gamma[goff[w] + j]
            elif q == m + 1:
                s = tail[toff[w] + j]
            else:
                for r in range(rr[q - 1], rr[q]):
                    s += gamma[goff[w] + r * n + j]
                s /= rr[q] - rr[q - 1]
            mean[q, j + 1] = s
    for q in range(q0, m + 1):
        for j in range(st):
            v = off[w] + rr[q] * st + j
            a = q * st + j
            gsp[w, a] = 0.0
            gch[w, a] = 0.0
            if j < n:
                gsp[w, a] = mean[q + 1, j + 1] - mean[q, j + 1]
                l2 = dist2(verts, v, v + 1)
                lsp[w, a] = core2 * l2
                rsp[w, a] = rc4 * l2 * l2
            if q < m:
                gch[w, a] = mean[q + 1, j] - mean[q + 1, j + 1]
                l2 = dist2(verts, v, off[w] + rr[q + 1] * st + j)
                lch[w, a] = core2 * l2
                rch[w, a] = rc4 * l2 * l2


@njit(**_OPTS)
def _block_order(targets, groups):
    """Targets sorted by group label (small integers), then within a group along its longest
    extent (stable): returns ``order`` and ``group_off``, the start of each label's targets
    in it from the smallest label on (and the end)."""
    nt = targets.shape[0]
    g0 = groups.min()
    group_off = np.zeros(groups.max() - g0 + 2, dtype=np.int64)
    for t in range(nt):
        group_off[groups[t] - g0 + 1] += 1
    for g in range(group_off.shape[0] - 1):
        group_off[g + 1] += group_off[g]
    sel = group_off[:-1].copy()
    order = np.empty(nt, dtype=np.int64)
    for t in range(nt):                    # by label, in the order given
        order[sel[groups[t] - g0]] = t
        sel[groups[t] - g0] += 1
    key = np.empty(nt)
    run = np.empty(nt, dtype=np.int64)
    for g in range(group_off.shape[0] - 1):
        a, b = group_off[g], group_off[g + 1]
        ax, ext = 0, -1.0
        for c in range(3):
            lo, hi = np.inf, -np.inf
            for i in range(a, b):
                lo = min(lo, targets[order[i], c])
                hi = max(hi, targets[order[i], c])
            if hi - lo > ext:
                ax, ext = c, hi - lo
        for i in range(a, b):
            key[i - a] = targets[order[i], ax]
        srt = np.argsort(key[:b - a], kind="mergesort")
        run[:b - a] = order[a:b]
        for i in range(b - a):
            order[a + i] = run[srt[i]]
    return order, group_off


@njit(**_OPTS)
def _far_wake_kernel(targets, groups, verts, off, rows, cols, gamma, goff, tail, toff, row_lo,
                     row_hi, row_len, row_off, theta, fmax, core, rc4, consts, out):
    """Add the far wake's velocity at ``targets`` to ``out``, in blocks of 16 targets
    within each group of equal ``groups`` label, along the group's longest extent.

    The evaluation dtype is that of ``consts`` = (1/4π, core, 0): the target − vertex
    differences R (nloc, 4, 16) of a block (formed in double, then rounded), the coarse
    grids' strengths, cut-offs (core² l²) and smooth cores (rc⁴ l⁴). Returns the number of coarse
    ring rows evaluated over all blocks and wakes."""
    order, group_off = _block_order(targets, groups)
    dt = consts.dtype
    i4p = consts[0]
    core_t = consts[1]
    zero = consts[2]
    core2 = core * core
    nw = rows.shape[0]
    sx = np.empty(BLOCK)
    sy = np.empty(BLOCK)
    sz = np.empty(BLOCK)
    tlo = np.empty(3)
    thi = np.empty(3)
    kmax = 1
    nmax = 1
    nloc = 1
    for w in range(nw):
        kmax = max(kmax, rows[w])
        nmax = max(nmax, cols[w])
        nloc = max(nloc, (rows[w] + 1) * (cols[w] + 1))
    R = np.empty((nloc, 4, BLOCK), dtype=dt)
    gsp = np.zeros((nw, nloc), dtype=dt)
    gch = np.zeros((nw, nloc), dtype=dt)
    lsp = np.zeros((nw, nloc), dtype=dt)
    lch = np.zeros((nw, nloc), dtype=dt)
    rsp = np.zeros((nw, nloc), dtype=dt)
    rch = np.zeros((nw, nloc), dtype=dt)
    tp = np.empty((3, BLOCK))
    ux = np.empty(BLOCK, dtype=dt)
    uy = np.empty(BLOCK, dtype=dt)
    uz = np.empty(BLOCK, dtype=dt)
    rr = np.empty(kmax + 1, dtype=np.int64)
    last = np.full((nw, kmax + 1), -1, dtype=np.int64)     # partition of the coarse grids
    last_m = np.full(nw, -1, dtype=np.int64)
    mean = np.empty((nw, kmax + 2, nmax + 2))
    nl = 0
    while (2 << nl) <= fmax:
        nl += 1
    nq = row_len.shape[0]
    blo = np.empty((nl + 1, nq, 3))
    bhi = np.empty((nl + 1, nq, 3))
    bln = np.empty((nl + 1, nq))
    _run_boxes(rows, row_off, row_lo, row_hi, row_len, nl, blo, bhi, bln)
    evaluated = 0
    for grp in range(group_off.shape[0] - 1):
        for t0 in range(group_off[grp], group_off[grp + 1], BLOCK):
            nb = min(BLOCK, group_off[grp + 1] - t0)
            for c in range(3):
                tlo[c] = np.inf
                thi[c] = -np.inf
            for j in range(BLOCK):
                t = order[t0 + j] if j < nb else order[t0]
                for c in range(3):
                    tp[c, j] = targets[t, c]
                    tlo[c] = min(tlo[c], targets[t, c])
                    thi[c] = max(thi[c], targets[t, c])
            sx[:] = 0.0
            sy[:] = 0.0
            sz[:] = 0.0
            for w in range(nw):
                st = cols[w] + 1
                m = _partition(rows[w], row_off[w], tlo, thi, blo, bhi, bln, theta, fmax, rr)
                evaluated += m
                # first coarse row that differs from the last block's grid of this wake
                q_new = m + 1 if m == last_m[w] else 0
                for q in range(min(m, last_m[w]) + 1):
                    if rr[q] != last[w, q]:
                        q_new = q
                        break
                if q_new <= m:                      # rebuild from the run ending there
                    _coarse_grid(w, m, rr, max(q_new - 1, 0), off, cols, gamma, goff, tail,
                                 toff, verts, core2, rc4, mean[w], gsp, gch, lsp, lch, rsp, rch)
                    last_m[w] = m
                    last[w, :m + 1] = rr[:m + 1]
                for q in range(m + 1):
                    for j in range(st):
                        v = off[w] + rr[q] * st + j
                        a = q * st + j
                        vx = verts[0, v]
                        vy = verts[1, v]
                        vz = verts[2, v]
                        for jj in range(BLOCK):        # differences in double, then rounded
                            x = tp[0, jj] - vx
                            y = tp[1, jj] - vy
                            z = tp[2, jj] - vz
                            R[a, 0, jj] = x
                            R[a, 1, jj] = y
                            R[a, 2, jj] = z
                            xf = R[a, 0, jj]
                            yf = R[a, 1, jj]
                            zf = R[a, 2, jj]
                            R[a, 3, jj] = np.sqrt(xf * xf + yf * yf + zf * zf)
                ux[:] = zero
                uy[:] = zero
                uz[:] = zero
                # the literal step 1 compiles a specialisation of its own, with the spanwise
                # neighbour at a constant offset: 20 % faster than a run-time step
                accumulate_segments(R, 0, (m + 1) * st - 1, 1, gsp[w], lsp[w], rsp[w], rc4,
                                    zero, i4p, core_t, ux, uy, uz)
                accumulate_segments(R, 0, m * st, st, gch[w], lch[w], rch[w], rc4, zero, i4p,
                                    core_t, ux, uy, uz)
                for j in range(BLOCK):
                    sx[j] += ux[j]
                    sy[j] += uy[j]
                    sz[j] += uz[j]
            for j in range(nb):
                t = order[t0 + j]
                out[t, 0] += sx[j]
                out[t, 1] += sy[j]
                out[t, 2] += sz[j]
    return evaluated


def far_wake_velocity(targets: np.ndarray, groups: np.ndarray, pack: FarWake, *, core: float,
                      rc: float = 0.0, opening: float = 0.0, precision: str = "double",
                      out: np.ndarray | None = None) -> np.ndarray:
    """Velocity [m/s] (nt, 3), G, induced at ``targets`` (nt, 3) [m] by the far wake.

    Parameters
    ----------
    targets : (nt, 3) float64
    groups : (nt,) int
        A label per target (e.g. its surface); blocks of 16 targets are formed within a
        label, along its longest extent, so a block's bounding box — and with it the rows
        merged for it — stays local.
    pack : FarWake
        From :func:`pack_far_wake`.
    core, rc : float
        Hard cut-off and smooth (Vatistas) core radius [m], as the other kernels.
    opening : float
        θ ≥ 0: a run of ring rows is merged for a target block when its length ≤ θ × its
        distance (0: exact rows).
    precision : {"double", "single"}
        Arithmetic of the segment evaluation (sums are double either way).
    out : (nt, 3) float64, optional
        Added to (default: a new zero array).
    """
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {sorted(PRECISIONS)}; got {precision!r}")
    if not (np.isfinite(opening) and opening >= 0.0):
        raise ValueError(f"opening must be finite and >= 0; got {opening!r}")
    targets = np.ascontiguousarray(targets, dtype=np.float64)
    nt = targets.shape[0]
    if out is None:
        out = np.zeros((nt, 3))
    if nt == 0 or pack.rows.size == 0:
        return out
    dt = PRECISIONS[precision]
    groups = np.ascontiguousarray(groups, dtype=np.int64).view()
    groups.setflags(write=False)       # always read-only: one numba specialisation, not two
    _far_wake_kernel(targets, groups, pack.verts, pack.off, pack.rows, pack.cols, pack.gamma,
                     pack.goff, pack.tail, pack.toff, pack.row_lo, pack.row_hi, pack.row_len,
                     pack.row_off, float(opening), MAX_MERGE, float(core), float(rc) ** 4,
                     np.array([1.0 / (4.0 * np.pi), core, 0.0], dtype=dt), out)
    return out
