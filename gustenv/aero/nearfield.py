"""The bound lattice and the first wake row packed as vertex grids for the grid kernels.

Within a time step the first wake row moves with the trailing edge (it is attached to it),
while the bound circulation is the unknown. Two packings of the same vertices serve a solve:

- *near*: the first wake row alone (vertex rows 0–1 of each wake: its spanwise segment on
  the trailing-edge ring line and its two chordwise sides) — the known part of the right-hand
  side at the collocation points;
- *extended*: every surface's ring grid with wake vertex row 1 appended, (M+2) × (N+1)
  vertices, carrying the bound circulation and the first wake row together — the velocity
  at the force points after the solve, with the vertex distances shared between the bound
  and the near-wake segments (the trailing-edge ring line carries ``Γ_wake,0 − Γ_TE``).

The index maps depend only on the surface sizes and on which wakes have rows, so they are
built once and reused (:func:`layout`); a packing then costs a few gathers.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from gustenv.aero import _fastpath

__all__ = ["layout", "pack_near", "pack_extended"]

_ZERO = np.zeros(1)              # the appended 0 of [Γ; Γ_wake,0; 0]


@lru_cache(maxsize=32)
def layout(shapes: tuple, has_wake: tuple):
    """Index maps of the near and extended packings.

    Parameters
    ----------
    shapes : ((M, N), ...)
        Surface sizes.
    has_wake : (bool, ...)
        Whether each surface's wake has at least one row.

    Returns
    -------
    dict
        ``ext_v``: indices into ``[ring vertices (nvb); wake row-1 vertices]`` of the extended
        grid's vertices; ``ext_span``/``ext_chord``: (2, nv) indices (+, −) into
        ``[Γ (nb); Γ_wake,0 (nw); 0]``; ``ext_off, ext_rows, ext_cols``: grid layout;
        ``near_*``: the same for the near packing (vertices index ring vertices and wake row 1
        alike).
    """
    nb = sum(m * n for m, n in shapes)
    nvb = sum((m + 1) * (n + 1) for m, n in shapes)
    nw = sum(n for (m, n), h in zip(shapes, has_wake) if h)
    zero = nb + nw                                  # index of the appended 0
    ev, esp, esm, ecp, ecm, eo, er, ec = [], [], [], [], [], [], [], []
    nv_, nsp, nsm, ncp, ncm, no, nr, nc = [], [], [], [], [], [], [], []
    voff = roff = w1off = gw_off = 0
    ext_n = near_n = 0
    for (m, n), h in zip(shapes, has_wake):
        rings = (np.arange(m + 1)[:, None] * (n + 1) + np.arange(n + 1)[None]) + voff
        gam = np.arange(m * n).reshape(m, n) + roff
        w1 = nvb + w1off + np.arange(n + 1)
        gw = nb + gw_off + np.arange(n)
        rows = m + 1 if h else m
        verts = np.concatenate([rings, w1[None]]) if h else rings
        # spanwise segment (i, j) -> (i, j+1): + ring (i, j), − ring (i−1, j)
        sp = np.full((rows + 1, n + 1), zero)
        sm = np.full((rows + 1, n + 1), zero)
        sp[:m, :n] = gam
        sm[1:m + 1, :n] = gam
        if h:
            sp[m, :n] = gw
        # chordwise (i, j) -> (i+1, j): + ring (i, j−1), − ring (i, j)
        cp = np.full((rows + 1, n + 1), zero)
        cm = np.full((rows + 1, n + 1), zero)
        cp[:m, 1:] = gam
        cm[:m, :n] = gam
        if h:
            cp[m, 1:] = gw
            cm[m, :n] = gw
        ev.append(verts.ravel())
        esp.append(sp.ravel())
        esm.append(sm.ravel())
        ecp.append(cp.ravel())
        ecm.append(cm.ravel())
        eo.append(ext_n)
        er.append(rows)
        ec.append(n)
        ext_n += verts.size
        if h:
            nverts = np.stack([rings[m], w1])
            nv_.append(nverts.ravel())
            z = np.full((2, n + 1), zero)
            a = z.copy()
            a[0, :n] = gw
            nsp.append(a.ravel())
            nsm.append(z.ravel())
            c_p = z.copy()
            c_m = z.copy()
            c_p[0, 1:] = gw
            c_m[0, :n] = gw
            ncp.append(c_p.ravel())
            ncm.append(c_m.ravel())
            no.append(near_n)
            nr.append(1)
            nc.append(n)
            near_n += 2 * (n + 1)
            w1off += n + 1
            gw_off += n
        voff += (m + 1) * (n + 1)
        roff += m * n

    def cat(x):
        return np.concatenate(x).astype(np.int64) if x else np.zeros(0, np.int64)

    def ints(x):
        return np.array(x, dtype=np.int64)

    out = dict(ext_v=cat(ev), ext_span=np.stack([cat(esp), cat(esm)]),
               ext_chord=np.stack([cat(ecp), cat(ecm)]), ext_off=ints(eo), ext_rows=ints(er),
               ext_cols=ints(ec), near_v=cat(nv_), near_span=np.stack([cat(nsp), cat(nsm)]),
               near_chord=np.stack([cat(ncp), cat(ncm)]), near_off=ints(no),
               near_rows=ints(nr), near_cols=ints(nc))
    for a in out.values():
        a.setflags(write=False)
    return out


def _pack(geometry, wakes, gamma, key):
    """The ``key`` ("near" or "ext") packing of :func:`layout` for ``geometry``, the wakes and
    the bound circulation ``gamma`` (nb,)."""
    has = tuple(w.rows > 0 for w in wakes)
    live = [w for w, h in zip(wakes, has) if h]
    lay = layout(geometry.shapes, has)
    w1 = np.concatenate([w.vertices[1] for w in live]) if live else np.zeros((0, 3))
    gext = np.concatenate([gamma] + [w.gamma[0] for w in live] + [_ZERO])
    idx = lay[key + "_v"]
    verts = np.empty((3, idx.shape[0]))
    g_span, g_chord = np.empty(idx.shape[0]), np.empty(idx.shape[0])
    _fastpath.gather_grids(geometry.ring_verts, w1, gext, idx, *lay[key + "_span"],
                           *lay[key + "_chord"], verts, g_span, g_chord)
    return verts, lay[key + "_off"], lay[key + "_rows"], lay[key + "_cols"], g_span, g_chord


def pack_near(geometry, wakes) -> tuple:
    """The first wake row of every wake, packed like :func:`gustenv.aero.wake.wake_grids`
    (``part="near"``), with row 0 on the current trailing-edge ring line of ``geometry``."""
    return _pack(geometry, wakes, np.zeros(int(geometry.offsets[-1])), "near")


def pack_extended(geometry, wakes, gamma: np.ndarray) -> tuple:
    """Bound rings (circulation ``gamma`` (nb,)) and the first wake row as one set of grids."""
    return _pack(geometry, wakes, gamma, "ext")
