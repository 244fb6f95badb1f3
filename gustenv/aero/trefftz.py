"""Induced drag and lift of a lattice's trailing-edge circulation in the Trefftz plane.

Far downstream the wake of a steady lifting system is a sheet of vortex lines parallel to the
free stream; its kinetic energy per unit length is the induced drag (Katz & Plotkin 2001,
§8.3; Drela, *Flight Vehicle Aerodynamics* 2014, §5.5). The sheet is the projection of the
lattice's trailing-edge ring lines onto the plane normal to the free stream û: segment j of a
trailing edge, from vertex a to vertex b, carries the circulation Γ_j of its trailing-edge
ring, and sheds two infinite line vortices along ±û from a and b. With v_T the velocity those
line vortices induce in the plane,

    D_i = (ρ / 2) Σ_j Γ_j (v_T(m_j) × Δl_j) · û,        L = ρ U Σ_j Γ_j (û × Δl_j) · n̂_L,

m_j the midpoint and Δl_j the projected segment (the lifting line sees half the far-wake
velocity, hence ρ/2). Unlike the near-field (Joukowski) drag of a solve with a finite wake, it
is the drag of an infinitely long wake and does not depend on where the wake was truncated or
on the chordwise discretisation, only on the spanwise circulation distribution.

Frame: that of the lattice (G, or A in trim). Forces [N].
"""

from __future__ import annotations

import numpy as np

from gustenv.aero.forces import AeroResult

__all__ = ["trefftz_loads"]


def trefftz_loads(result: AeroResult, freestream, rho: float, *,
                  core: float = 1e-9) -> tuple:
    """Induced drag and lift of ``result``'s trailing-edge circulation (Trefftz plane).

    Parameters
    ----------
    result : AeroResult
        A (steady) solution: its trailing-edge ring circulations and geometry are used.
    freestream : (3,) array_like
        Free-stream velocity relative to the lattice [m/s] (its magnitude scales the lift).
    rho : float
        Air density [kg/m³].
    core : float
        Points closer than this [m] to a line vortex see none of it.

    Returns
    -------
    drag, lift : float
        Induced drag along û [N] and lift [N] along the unit vector normal to û in the plane of
        û and the lattice's total-force direction (the lift direction of ``result.force``).
    """
    u = np.asarray(freestream, dtype=np.float64)
    speed = float(np.linalg.norm(u)) if u.shape == (3,) else 0.0
    if u.shape != (3,) or not np.isfinite(speed) or speed == 0.0:
        raise ValueError(f"freestream must be a finite non-zero 3-vector [m/s]; got {freestream}")
    if not (np.isfinite(rho) and rho > 0):
        raise ValueError(f"rho must be finite and > 0 [kg/m^3]; got {rho}")
    uh = u / speed
    g = result.lattice.geometry
    a, b, gam = [], [], []
    for k, te in enumerate(g.te_rings):
        line = g.rings[k][-1]
        a.append(line[:-1])
        b.append(line[1:])
        gam.append(result.gamma[te])
    a, b, gam = np.concatenate(a), np.concatenate(b), np.concatenate(gam)
    proj = np.eye(3) - np.outer(uh, uh)
    a, b = a @ proj, b @ proj                      # projected onto the Trefftz plane
    mid, dl = 0.5 * (a + b), b - a
    # line vortex along +û through every b, along −û through every a, strength Γ_j
    v = np.zeros_like(mid)
    for ends, sign in ((b, 1.0), (a, -1.0)):
        r = mid[:, None, :] - ends[None, :, :]                   # (targets, vortices, 3)
        r2 = np.einsum("ijk,ijk->ij", r, r)
        w = np.where(r2 > core * core, sign * gam[None, :] / (2 * np.pi * np.maximum(r2, 1e-300)), 0.0)
        v += np.einsum("ij,ijk->ik", w, np.cross(uh, r))
    drag = 0.5 * rho * float(np.sum(gam * (np.cross(v, dl) @ uh)))
    f = result.force
    n_l = f - (f @ uh) * uh
    norm = np.linalg.norm(n_l)
    n_l = n_l / norm if norm > 0 else np.cross(uh, [0.0, 1.0, 0.0])
    lift = rho * speed * float(np.sum(gam * (np.cross(uh, dl) @ n_l)))
    return drag, lift
