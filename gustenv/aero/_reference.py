"""Slow, obviously-correct NumPy references of the aerodynamic kernels, for the tests.

Rings are given by their four corners (no shared-segment bookkeeping), the segment formula
is written as in Katz & Plotkin, *Low-Speed Aerodynamics* (2001), eq. 10.115, with the same
hard cut-off as :mod:`gustenv.aero._kernels`.
"""

from __future__ import annotations

import numpy as np

from gustenv.aero.forces import AeroResult
from gustenv.aero.lattice import Lattice, cross, grid_segments

__all__ = ["segment_velocity_reference", "segments_velocity_reference", "segment_gamma",
           "ring_velocity_reference", "ring_aic_reference",
           "compute_loads_reference", "station_loads_reference", "wake_segments",
           "far_wake_segments"]


def segment_velocity_reference(targets, a, b, gamma, core, rc=0.0):
    """Velocity [m/s] at ``targets`` (n, 3) of one segment a→b (3,) of circulation gamma.

    ``rc`` > 0 applies the Vatistas (n = 2) factor h²/sqrt(h⁴ + rc⁴), h the distance to the
    segment's line.
    """
    r1 = targets - a
    r2 = targets - b
    r0 = b - a
    c = np.cross(r1, r2)
    c2 = np.einsum("ij,ij->i", c, c)
    n1 = np.linalg.norm(r1, axis=1)
    n2 = np.linalg.norm(r2, axis=1)
    ok = (c2 > core**2 * (r0 @ r0)) & (n1 > core) & (n2 > core)
    v = np.zeros_like(targets)
    k = gamma / (4 * np.pi) * (r1[ok] @ r0 / n1[ok] - r2[ok] @ r0 / n2[ok]) / c2[ok]
    v[ok] = k[:, None] * c[ok]
    if rc > 0:
        h2 = c2 / (r0 @ r0)
        v *= (h2 / np.sqrt(h2**2 + rc**4))[:, None]
    return v


def segments_velocity_reference(targets, seg_a, seg_b, gamma, core, out=None, rc=0.0):
    """Velocity [m/s] (nt, 3) at ``targets`` of segments ``seg_a → seg_b`` (ns, 3) [m] with
    circulations ``gamma`` (ns,), added to ``out``: the law of
    :func:`gustenv.aero._kernels.segment_law` (cancellation-free beside a segment), summed
    one segment at a time over all targets."""
    out = np.zeros((targets.shape[0], 3)) if out is None else out
    for a, b, g in zip(seg_a, seg_b, gamma):
        r1, r2 = targets - a, targets - b
        n1, n2 = np.linalg.norm(r1, axis=1), np.linalg.norm(r2, axis=1)
        c = np.cross(r1, r2)
        c2 = np.einsum("ij,ij->i", c, c)
        dot = np.einsum("ij,ij->i", r1, r2)
        nn = n1 * n2
        beside = dot < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.where(beside, (n1 + n2) * (nn - dot) / (nn * c2),
                         (n1 + n2) / (nn * (nn + dot))) * g / (4 * np.pi)
        l2 = (b - a) @ (b - a)
        k = np.where((c2 > core**2 * l2) & (np.minimum(n1, n2) > core), k, 0.0)
        if rc > 0:
            k = k * c2 / np.sqrt(c2 * c2 + rc**4 * l2 * l2)
        out += k[:, None] * c
    return out


def segment_gamma(ring_p: np.ndarray, ring_m: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """Net circulation ``Γ[ring_p] − Γ[ring_m]`` of every segment (−1 entries count as 0)."""
    gp = np.where(ring_p >= 0, gamma[np.maximum(ring_p, 0)], 0.0)
    gm = np.where(ring_m >= 0, gamma[np.maximum(ring_m, 0)], 0.0)
    return gp - gm


def ring_velocity_reference(targets, rings, gamma, core, rc=0.0):
    """Velocity [m/s] at ``targets`` (n, 3) of rings (nr, 4, 3) with circulations (nr,)."""
    v = np.zeros_like(targets, dtype=float)
    for r in range(rings.shape[0]):
        for k in range(4):
            v += segment_velocity_reference(targets, rings[r, k], rings[r, (k + 1) % 4],
                                            gamma[r], core, rc)
    return v


def ring_aic_reference(targets, normals, rings, core):
    """Normal-velocity influence (n, nr) [1/m] of unit-circulation rings at ``targets``."""
    aic = np.zeros((targets.shape[0], rings.shape[0]))
    for r in range(rings.shape[0]):
        v = ring_velocity_reference(targets, rings[r:r + 1], np.ones(1), core)
        aic[:, r] = np.einsum("ij,ij->i", v, normals)
    return aic


def compute_loads_reference(lattice: Lattice, t: float, gamma: np.ndarray,
                            gamma_dot: np.ndarray, v_mid: np.ndarray, rho: float) -> AeroResult:
    """NumPy version of :func:`gustenv.aero.forces.compute_loads` (same result to
    round-off)."""
    g = lattice.geometry
    dl = g.seg_b - g.seg_a
    f_unit = rho * cross(v_mid, dl)
    f_unit[g.trailing] = 0.0
    gp = np.where(g.ring_p >= 0, gamma[np.maximum(g.ring_p, 0)], 0.0)
    gm = np.where(g.ring_m >= 0, gamma[np.maximum(g.ring_m, 0)], 0.0)
    seg_force = (gp - gm)[:, None] * f_unit
    nb = gamma.shape[0]
    panel = np.zeros((nb, 3))
    okp = g.ring_p >= 0
    okm = g.ring_m >= 0
    for c in range(3):
        panel[:, c] = (np.bincount(g.ring_p[okp], gp[okp] * f_unit[okp, c], minlength=nb)
                       - np.bincount(g.ring_m[okm], gm[okm] * f_unit[okm, c], minlength=nb))
    unsteady = (rho * g.unsteady_area * gamma_dot)[:, None] * g.normals
    return AeroResult(lattice=lattice, t=float(t), gamma=gamma, gamma_dot=gamma_dot,
                      segment_force=seg_force, segment_point=0.5 * (g.seg_a + g.seg_b),
                      panel_force=panel + unsteady, panel_force_unsteady=unsteady)


def station_loads_reference(result, name: str, points=None) -> tuple:
    """NumPy version of :meth:`gustenv.aero.AeroResult.station_loads` of ``result``
    (same result to round-off)."""
    k, s, sl = result._slice(name)
    g = result.lattice.geometry
    if points is None:
        ref = 0.5 * (s.vertices[0] + s.vertices[-1])
    else:
        ref = np.asarray(points, dtype=np.float64)
    sel = g.seg_surface == k
    col = g.seg_col[sel]
    span = g.seg_spanwise[sel]
    f = result.segment_force[sel]
    x = result.segment_point[sel]
    w = np.where(span, 0.5, 1.0)[:, None]
    # each segment to its own column (half for spanwise ones), spanwise ones also half to
    # the next column; the panels' unsteady forces half to each side
    fu = 0.5 * result.panel_force_unsteady[sl].reshape(s.m, s.n, 3)
    xu = g.unsteady_point[sl].reshape(s.m, s.n, 3)
    pcol = np.broadcast_to(np.arange(s.n), (s.m, s.n)).ravel()
    idx = np.concatenate([col, col[span] + 1, pcol, pcol + 1])
    fc = np.concatenate([f * w, 0.5 * f[span], fu.reshape(-1, 3), fu.reshape(-1, 3)])
    xc = np.concatenate([x, x[span], xu.reshape(-1, 3), xu.reshape(-1, 3)])
    mc = np.cross(xc - ref[idx], fc)
    nst = s.n + 1
    forces = np.column_stack([np.bincount(idx, fc[:, i], nst) for i in range(3)])
    moments = np.column_stack([np.bincount(idx, mc[:, i], nst) for i in range(3)])
    return forces, moments


def wake_segments(wakes) -> tuple:
    """Unique segments (ns, 3), (ns, 3) [m] and net circulations (ns,) [m²/s] of all
    :class:`~gustenv.aero.wake.Wake` s: the segment form of the wake, for
    :func:`segments_velocity_reference` (the solver packs it as ring grids,
    :func:`gustenv.aero.farfield.pack_far_wake`)."""
    sa, sb, sg = [], [], []
    for w in wakes:
        if w.rows == 0:
            continue
        ia, ib, rp, rm, *_ = grid_segments(w.rows, w.n)
        V = w.vertices.reshape(-1, 3)
        sa.append(V[ia])
        sb.append(V[ib])
        sg.append(segment_gamma(rp, rm, w.gamma.reshape(-1)))
    if not sa:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
    return np.concatenate(sa), np.concatenate(sb), np.concatenate(sg)


def far_wake_segments(wakes) -> tuple:
    """:func:`wake_segments` of the far part of the wakes (ring rows ≥ 1 and the spanwise
    segment on vertex row 1, ``Γ_1 − Γ_0``): the wakes without their first row, plus that
    row's trailing side (−Γ_0) on vertex row 1."""
    from gustenv.aero.wake import Wake
    tails, sa, sb, sg = [], [], [], []
    for w in wakes:
        if w.rows == 0:
            continue
        t = Wake(w.name, w.n, None)
        t.vertices, t.gamma = w.vertices[1:], w.gamma[1:]
        tails.append(t)
        sa.append(w.vertices[1, :-1])
        sb.append(w.vertices[1, 1:])
        sg.append(-w.gamma[0])
    a, b, g = wake_segments(tails)
    if not sa:
        return a, b, g
    return (np.concatenate([a] + sa), np.concatenate([b] + sb), np.concatenate([g] + sg))
