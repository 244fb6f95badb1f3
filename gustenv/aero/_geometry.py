"""Numba kernels of the lattice geometry: panel checks and the flat vortex-ring geometry.

Flat float64 arrays in (no Python objects), one call per lattice or surface; the slow,
obviously-correct NumPy versions they replace are kept in the tests
(``tests/aero/test_geometry.py``). Layout: surface g has an (M+1) × (N+1) vertex grid stored
row-major from ``vert_off[g]`` in a stacked (nv, 3) array, and M × N panels numbered
row-major from ``ring_off[g]``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["check_panels", "ring_geometry", "segment_topology"]

_OPTS = dict(cache=True, fastmath=False, error_model="numpy")


@njit(**_OPTS)
def check_panels(P, area_rtol):
    """First degenerate panel of a vertex grid P (M+1, N+1, 3) [m].

    A panel is degenerate when its area ``|d1 × d2| / 2`` (d1, d2 its diagonals) is at most
    ``area_rtol · extent²`` or one of its four edges is at most ``area_rtol · extent`` long,
    extent being the largest coordinate range of the grid.

    Returns
    -------
    (flat panel index i*N + j or −1, its area [m²], its shortest edge [m], extent [m])
    """
    m = P.shape[0] - 1
    n = P.shape[1] - 1
    lo0 = P[0, 0, 0]
    lo1 = P[0, 0, 1]
    lo2 = P[0, 0, 2]
    hi0 = lo0
    hi1 = lo1
    hi2 = lo2
    for i in range(m + 1):
        for j in range(n + 1):
            lo0 = min(lo0, P[i, j, 0])
            hi0 = max(hi0, P[i, j, 0])
            lo1 = min(lo1, P[i, j, 1])
            hi1 = max(hi1, P[i, j, 1])
            lo2 = min(lo2, P[i, j, 2])
            hi2 = max(hi2, P[i, j, 2])
    extent = max(hi0 - lo0, max(hi1 - lo1, hi2 - lo2))
    tol = area_rtol * extent
    atol = area_rtol * extent * extent
    for i in range(m):
        for j in range(n):
            ax = P[i + 1, j + 1, 0] - P[i, j, 0]
            ay = P[i + 1, j + 1, 1] - P[i, j, 1]
            az = P[i + 1, j + 1, 2] - P[i, j, 2]
            bx = P[i, j + 1, 0] - P[i + 1, j, 0]
            by = P[i, j + 1, 1] - P[i + 1, j, 1]
            bz = P[i, j + 1, 2] - P[i + 1, j, 2]
            cx = ay * bz - az * by
            cy = az * bx - ax * bz
            cz = ax * by - ay * bx
            area = 0.5 * np.sqrt(cx * cx + cy * cy + cz * cz)
            e = np.inf
            for (i0, j0, i1, j1) in ((i, j, i, j + 1), (i + 1, j, i + 1, j + 1),
                                     (i, j, i + 1, j), (i, j + 1, i + 1, j + 1)):
                dx = P[i1, j1, 0] - P[i0, j0, 0]
                dy = P[i1, j1, 1] - P[i0, j0, 1]
                dz = P[i1, j1, 2] - P[i0, j0, 2]
                e = min(e, np.sqrt(dx * dx + dy * dy + dz * dz))
            if not (area > atol and e > tol):
                return i * n + j, area, e, extent
    return -1, 0.0, 0.0, extent


@njit(**_OPTS)
def ring_geometry(P, V, vert_off, rows, cols, ring_off, R, RV, colloc, cvel, normals, area,
                  centroid, ia, ib, seg_a, seg_b, seg_vel):
    """Quarter-chord ring grids, collocation points, normals, areas and centroids.

    Parameters
    ----------
    P, V : (nv, 3) float64
        Stacked vertex positions [m] and velocities [m/s].
    vert_off, rows, cols, ring_off : (ns,) int64
        Layout (module docstring); rows = M, cols = N.
    R, RV : (nv, 3) float64
        Out: ring vertices (row i: P[i] + (P[i+1] − P[i]) / 4; row M: P[M] + (P[M] − P[M−1]) / 4)
        and their velocities.
    colloc, cvel, normals, centroid : (nb, 3) float64, area : (nb,) float64
        Out: 3/4-chord mid-span points, their velocity, unit normals
        ``(P[i+1,j+1] − P[i,j]) × (P[i,j+1] − P[i+1,j])`` normalised, ring centroids and
        panel areas.
    ia, ib : (ns,) int64
        Start and end ring vertex of every segment.
    seg_a, seg_b, seg_vel : (ns, 3) float64
        Out: segment ends ``R[ia]``, ``R[ib]`` and the mean of their velocities.
    """
    for g in range(rows.shape[0]):
        m = rows[g]
        n = cols[g]
        st = n + 1
        v0 = vert_off[g]
        for i in range(m + 1):
            for j in range(st):
                a = v0 + i * st + j
                if i < m:
                    p, q = a + st, a
                else:
                    p, q = a, a - st
                for c in range(3):
                    R[a, c] = P[a, c] + 0.25 * (P[p, c] - P[q, c])
                    RV[a, c] = V[a, c] + 0.25 * (V[p, c] - V[q, c])
        for i in range(m):
            for j in range(n):
                a = v0 + i * st + j
                b = a + 1
                c_ = a + st
                d = c_ + 1
                r = ring_off[g] + i * n + j
                for c in range(3):
                    colloc[r, c] = 0.125 * (P[a, c] + P[b, c]) + 0.375 * (P[c_, c] + P[d, c])
                    cvel[r, c] = 0.125 * (V[a, c] + V[b, c]) + 0.375 * (V[c_, c] + V[d, c])
                    centroid[r, c] = 0.25 * (R[a, c] + R[b, c] + R[c_, c] + R[d, c])
                ax = P[d, 0] - P[a, 0]
                ay = P[d, 1] - P[a, 1]
                az = P[d, 2] - P[a, 2]
                bx = P[b, 0] - P[c_, 0]
                by = P[b, 1] - P[c_, 1]
                bz = P[b, 2] - P[c_, 2]
                nx = ay * bz - az * by
                ny = az * bx - ax * bz
                nz = ax * by - ay * bx
                nn = np.sqrt(nx * nx + ny * ny + nz * nz)
                area[r] = 0.5 * nn
                normals[r, 0] = nx / nn
                normals[r, 1] = ny / nn
                normals[r, 2] = nz / nn
    for s in range(ia.shape[0]):
        a = ia[s]
        b = ib[s]
        for c in range(3):
            seg_a[s, c] = R[a, c]
            seg_b[s, c] = R[b, c]
            seg_vel[s, c] = 0.5 * (RV[a, c] + RV[b, c])


def segment_topology(shapes: tuple) -> dict:
    """Global segment bookkeeping of a lattice of surfaces with sizes ``shapes`` ((M, N), ...):
    start/end vertex indices into the stacked grids, owning rings, flags (NumPy, built once
    per shape tuple by the caller's cache)."""
    from gustenv.aero.lattice import grid_segments
    out = {k: [] for k in ("ia", "ib", "rp", "rm", "tr", "ss", "sr", "sc", "sp", "te")}
    voff = roff = 0
    for k, (m, n) in enumerate(shapes):
        ia, ib, p_, m_, sp, rw, cl = grid_segments(m, n)
        out["ia"].append(ia + voff)
        out["ib"].append(ib + voff)
        out["rp"].append(np.where(p_ >= 0, p_ + roff, -1))
        out["rm"].append(np.where(m_ >= 0, m_ + roff, -1))
        out["tr"].append(sp & (rw == m))
        out["ss"].append(np.full(ia.shape, k, dtype=np.int64))
        out["sr"].append(rw)
        out["sc"].append(cl)
        out["sp"].append(sp)
        out["te"].append(roff + (m - 1) * n + np.arange(n, dtype=np.int64))
        voff += (m + 1) * (n + 1)
        roff += m * n
    res = {k: np.concatenate(v) for k, v in out.items() if k != "te"}
    res["te"] = out["te"]
    sizes = [(m + 1) * (n + 1) for m, n in shapes]
    res["vert_off"] = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    res["rows"] = np.array([m for m, _ in shapes], dtype=np.int64)
    res["cols"] = np.array([n for _, n in shapes], dtype=np.int64)
    nseg = [len(grid_segments(m, n)[0]) for m, n in shapes]
    res["seg_off"] = np.concatenate([[0], np.cumsum(nseg)]).astype(np.int64)
    for v in res.values():
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
    return res


@njit(**_OPTS)
def deflect(P, V, h, r0, j0, j1, delta, rate):
    """Rotate vertex rows r0..M of columns j0..j1 of one grid about its local hinge axes, in
    place (the array core of :func:`gustenv.aero.control.deflect_grids`).

    Column j's hinge vertex is H = P[h, j], its unit axis a the hinge-row tangent
    ``P[h, min(j+1, N)] − P[h, max(j−1, 0)]`` normalised; then (Rodrigues rotation R(a, δ))
    ``P' = H + R (P − H)`` and ``V' = V_H + R (V − V_H) + δ̇ a × (P' − H)``.

    Parameters
    ----------
    P, V : (M+1, N+1, 3) float64
        Vertex positions [m] and velocities [m/s], modified in place.
    h, r0, j0, j1 : int
        Hinge row, first moving row, first and last moving column (inclusive).
    delta, rate : float
        Deflection [rad] and its rate [rad/s].
    """
    n = P.shape[1] - 1
    m1 = P.shape[0]
    c = np.cos(delta)
    s = np.sin(delta)
    for j in range(j0, j1 + 1):
        lo = max(j - 1, 0)
        hi = min(j + 1, n)
        ax = P[h, hi, 0] - P[h, lo, 0]
        ay = P[h, hi, 1] - P[h, lo, 1]
        az = P[h, hi, 2] - P[h, lo, 2]
        an = np.sqrt(ax * ax + ay * ay + az * az)
        ax /= an
        ay /= an
        az /= an
        hx = P[h, j, 0]
        hy = P[h, j, 1]
        hz = P[h, j, 2]
        wx = V[h, j, 0]
        wy = V[h, j, 1]
        wz = V[h, j, 2]
        for i in range(r0, m1):
            # positions
            vx = P[i, j, 0] - hx
            vy = P[i, j, 1] - hy
            vz = P[i, j, 2] - hz
            d = (ax * vx + ay * vy + az * vz) * (1.0 - c)
            qx = vx * c + (ay * vz - az * vy) * s + ax * d
            qy = vy * c + (az * vx - ax * vz) * s + ay * d
            qz = vz * c + (ax * vy - ay * vx) * s + az * d
            P[i, j, 0] = hx + qx
            P[i, j, 1] = hy + qy
            P[i, j, 2] = hz + qz
            # velocities
            vx = V[i, j, 0] - wx
            vy = V[i, j, 1] - wy
            vz = V[i, j, 2] - wz
            d = (ax * vx + ay * vy + az * vz) * (1.0 - c)
            V[i, j, 0] = wx + vx * c + (ay * vz - az * vy) * s + ax * d + rate * (ay * qz - az * qy)
            V[i, j, 1] = wy + vy * c + (az * vx - ax * vz) * s + ay * d + rate * (az * qx - ax * qz)
            V[i, j, 2] = wz + vz * c + (ax * vy - ay * vx) * s + az * d + rate * (ax * qy - ay * qx)


@njit(**_OPTS)
def joukowski_loads(seg_a, seg_b, v_mid, trailing, ring_p, ring_m, gamma, gamma_dot, area,
                    normals, rho, seg_force, seg_point, panel, unsteady):
    """Segment and panel forces of a solved lattice (see :func:`gustenv.aero.forces.compute_loads`).

    Outputs (overwritten): ``seg_force`` (ns, 3) = ρ Γ_s (v × dl), zero on trailing segments;
    ``seg_point`` (ns, 3) the midpoints; ``unsteady`` (nb, 3) = ρ A Γ̇ n; ``panel`` (nb, 3) =
    each ring's own Joukowski forces (its circulation on its four segments) plus ``unsteady``.
    """
    ns = seg_a.shape[0]
    nb = gamma.shape[0]
    for r in range(nb):
        k = rho * area[r] * gamma_dot[r]
        for c in range(3):
            unsteady[r, c] = k * normals[r, c]
            panel[r, c] = unsteady[r, c]
    for s in range(ns):
        for c in range(3):
            seg_point[s, c] = 0.5 * (seg_a[s, c] + seg_b[s, c])
        if trailing[s]:
            seg_force[s, 0] = 0.0
            seg_force[s, 1] = 0.0
            seg_force[s, 2] = 0.0
            continue
        dx = seg_b[s, 0] - seg_a[s, 0]
        dy = seg_b[s, 1] - seg_a[s, 1]
        dz = seg_b[s, 2] - seg_a[s, 2]
        fx = rho * (v_mid[s, 1] * dz - v_mid[s, 2] * dy)
        fy = rho * (v_mid[s, 2] * dx - v_mid[s, 0] * dz)
        fz = rho * (v_mid[s, 0] * dy - v_mid[s, 1] * dx)
        gp = gamma[ring_p[s]] if ring_p[s] >= 0 else 0.0
        gm = gamma[ring_m[s]] if ring_m[s] >= 0 else 0.0
        g = gp - gm
        seg_force[s, 0] = g * fx
        seg_force[s, 1] = g * fy
        seg_force[s, 2] = g * fz
        if ring_p[s] >= 0:
            r = ring_p[s]
            panel[r, 0] += gp * fx
            panel[r, 1] += gp * fy
            panel[r, 2] += gp * fz
        if ring_m[s] >= 0:
            r = ring_m[s]
            panel[r, 0] -= gm * fx
            panel[r, 1] -= gm * fy
            panel[r, 2] -= gm * fz


@njit(**_OPTS)
def station_loads(s0, s1, seg_col, seg_spanwise, seg_force, seg_point, p0, m, n, unsteady,
                  centroid, ref, forces, moments):
    """Loads of one surface lumped on its N+1 stations (see
    :meth:`gustenv.aero.AeroResult.station_loads`), accumulated into ``forces``/``moments``
    (N+1, 3): segments s0..s1−1 and panels p0..p0+M·N−1 of the surface, moments about
    ``ref`` (N+1, 3)."""
    for s in range(s0, s1):
        j = seg_col[s]
        w = 0.5 if seg_spanwise[s] else 1.0
        _add(forces, moments, ref, j, w * seg_force[s, 0], w * seg_force[s, 1],
             w * seg_force[s, 2], seg_point[s, 0], seg_point[s, 1], seg_point[s, 2])
        if seg_spanwise[s]:
            _add(forces, moments, ref, j + 1, w * seg_force[s, 0], w * seg_force[s, 1],
                 w * seg_force[s, 2], seg_point[s, 0], seg_point[s, 1], seg_point[s, 2])
    for i in range(m):
        for j in range(n):
            r = p0 + i * n + j
            fx = 0.5 * unsteady[r, 0]
            fy = 0.5 * unsteady[r, 1]
            fz = 0.5 * unsteady[r, 2]
            _add(forces, moments, ref, j, fx, fy, fz, centroid[r, 0], centroid[r, 1],
                 centroid[r, 2])
            _add(forces, moments, ref, j + 1, fx, fy, fz, centroid[r, 0], centroid[r, 1],
                 centroid[r, 2])


@njit(inline="always", **_OPTS)
def _add(forces, moments, ref, j, fx, fy, fz, x, y, z):
    forces[j, 0] += fx
    forces[j, 1] += fy
    forces[j, 2] += fz
    rx = x - ref[j, 0]
    ry = y - ref[j, 1]
    rz = z - ref[j, 2]
    moments[j, 0] += ry * fz - rz * fy
    moments[j, 1] += rz * fx - rx * fz
    moments[j, 2] += rx * fy - ry * fx
