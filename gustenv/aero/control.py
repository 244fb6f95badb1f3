"""Control surfaces: hinged strips of panels rotated by a deflection (and its rate).

A :class:`FlapStrip` names a lifting surface, the vertex row of its hinge line (a
chordwise panel boundary) and the span of vertex columns it covers. ``all_moving=True``
rotates the whole chord about that line (an all-moving tailplane used as elevator, pivoting
e.g. at its quarter chord). :func:`apply_controls` returns a new
:class:`~gustenv.aero.Lattice` with the vertices aft of the hinge rotated about the *local*
hinge axis of each column (the hinge line may be curved by the beam deformation), and their
velocities given the rotation rate: for a column with hinge vertex H and unit hinge tangent a,

    P' = H + R(a, δ) (P − H),     V' = V_H + R(a, δ) (V − V_H) + δ̇ a × (P' − H).

Sign: the hinge tangent points from lower to higher column index, so a positive deflection
moves the trailing edge against the panel normal — trailing edge down on a surface whose
normal is up (rows aft along +x, columns along +y, e.g. a left wing built root to tip).
A right wing built root to tip (columns along −y) has its normal down, so there a positive
deflection *raises* the trailing edge: equal deflections on the two wings are then an
antisymmetric (rolling) aileron pair, and opposite ones a symmetric (flap) pair. Give a
control an ``up`` vector (frame G) to make its sign independent of the column order: then
a positive deflection always moves the trailing edge toward −up.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, NamedTuple, Sequence

import numpy as np

from gustenv.aero import _geometry
from gustenv.aero.lattice import Lattice, SurfaceGrid, cross

__all__ = ["FlapStrip", "apply_controls", "deflect_grids", "deflection_pair",
           "MAX_DEFLECTION"]

#: Largest deflection magnitude accepted [rad] (60°).
MAX_DEFLECTION = np.pi / 3


@dataclass(frozen=True)
class FlapStrip:
    """A hinged control surface on one lifting surface.

    Parameters
    ----------
    name : str
        Control name, e.g. ``"aileron_right"``, ``"elevator"``, ``"rudder"``.
    surface : str
        Name of the lifting surface that carries it.
    hinge_row : int
        Vertex row of the hinge line, 0 <= hinge_row <= M − 1; vertices of rows > hinge_row
        rotate (0: the whole chord about the leading edge).
    columns : (int, int) or None
        First and last vertex column (inclusive) of the moving strip; None: the whole span.
        The panels just outside the strip are stretched (the lattice stays connected).
    all_moving : bool
        Rotate every row, ahead of the hinge line too (hinge_row may then be 0..M).
    up : (3,) array_like or None
        If given (frame G), a positive deflection moves the trailing edge toward −up
        (e.g. ``(0, 0, 1)``: trailing edge down on either wing); None: against the panel
        normal.
    """

    name: str
    surface: str
    hinge_row: int
    columns: tuple | None = None
    all_moving: bool = False
    up: tuple | None = None

    def resolve(self, s: SurfaceGrid) -> tuple:
        """(hinge_row, j0, j1) checked against surface ``s``."""
        top = s.m if self.all_moving else s.m - 1
        if int(self.hinge_row) != self.hinge_row or not 0 <= self.hinge_row <= top:
            raise ValueError(f"control {self.name!r}: hinge_row must be an integer in "
                             f"[0, {top}] for surface {s.name!r} (M = {s.m}); got "
                             f"{self.hinge_row!r}")
        j0, j1 = (0, s.n) if self.columns is None else self.columns
        if not (0 <= j0 < j1 <= s.n) or int(j0) != j0 or int(j1) != j1:
            raise ValueError(f"control {self.name!r}: columns must be integers with "
                             f"0 <= first < last <= {s.n} for surface {s.name!r}; got "
                             f"{self.columns!r}")
        return int(self.hinge_row), int(j0), int(j1)


def _rotate(v, axis, angle):
    """Rodrigues rotation of vectors v (..., 3) about unit axes (..., 3) by angle [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return (v * c + cross(np.broadcast_to(axis, v.shape), v) * s
            + axis * np.sum(axis * v, axis=-1, keepdims=True) * (1 - c))


def apply_controls(lattice: Lattice, controls: Sequence[FlapStrip],
                   deflections: Mapping[str, float | tuple]) -> Lattice:
    """Lattice with the control surfaces deflected.

    Parameters
    ----------
    lattice : Lattice
        Undeflected geometry (frame G).
    controls : sequence of FlapStrip
        The control surfaces of the model.
    deflections : mapping control name -> δ or (δ, δ̇)
        Deflection [rad] and optional rate [rad/s]; controls not listed stay at 0.

    Raises
    ------
    ValueError
        Unknown control or surface, non-finite deflection or rate, |δ| > 60°, or two
        controls overlapping on the same panels.
    """
    grids = {s.name: (s.vertices.copy(), s.velocities.copy()) for s in lattice.surfaces}
    deflect_grids(grids, controls, deflections)
    return lattice.with_vertices({k: v[0] for k, v in grids.items()},
                                 {k: v[1] for k, v in grids.items()})


class _Grid(NamedTuple):
    """Name and size of a raw vertex grid, for :meth:`FlapStrip.resolve`."""

    name: str
    m: int
    n: int


def deflection_pair(value) -> tuple:
    """(δ, δ̇) as floats from a deflection given as δ or (δ, δ̇)."""
    try:
        delta, rate = value
    except TypeError:                    # a scalar (number or 0-d array)
        return float(value), 0.0
    return float(delta), float(rate)


def deflect_grids(grids: Mapping[str, tuple], controls: Sequence[FlapStrip],
                  deflections: Mapping[str, float | tuple]) -> None:
    """Deflect control surfaces on raw vertex grids, in place (the array core of
    :func:`apply_controls`, for callers that build their :class:`SurfaceGrid` objects afterwards).

    Parameters
    ----------
    grids : mapping surface name -> (vertices, velocities)
        Writable (M+1, N+1, 3) arrays in G [m], [m/s]; modified in place.
    controls, deflections
        As in :func:`apply_controls`.
    """
    by_name = {c.name: c for c in controls}
    unknown = set(deflections) - set(by_name)
    if unknown:
        raise ValueError(f"unknown control(s) {sorted(unknown)}; defined: {sorted(by_name)}")
    moved = {}                           # surface -> column ranges of its moved strips
    for cname, value in deflections.items():
        delta, rate = deflection_pair(value)
        if not (np.isfinite(delta) and np.isfinite(rate)):
            raise ValueError(f"control {cname!r}: deflection {delta!r} rad and rate {rate!r} "
                             "rad/s must be finite")
        if abs(delta) > MAX_DEFLECTION:
            raise ValueError(f"control {cname!r}: deflection {delta!r} rad is outside "
                             f"[-{MAX_DEFLECTION:.4f}, {MAX_DEFLECTION:.4f}] rad (±60°)")
        ctl = by_name[cname]
        if ctl.surface not in grids:
            raise ValueError(f"control {cname!r}: no surface {ctl.surface!r}; surfaces are "
                             f"{sorted(grids)}")
        if delta == 0.0 and rate == 0.0:
            continue
        P, V = grids[ctl.surface]
        s = _Grid(ctl.surface, P.shape[0] - 1, P.shape[1] - 1)
        h, j0, j1 = ctl.resolve(s)
        if ctl.up is not None:
            up = np.asarray(ctl.up, dtype=np.float64)
            i_panel, jp = min(h, s.m - 1), min(j0, s.n - 1)
            normal = cross(P[i_panel + 1, jp + 1] - P[i_panel, jp],
                           P[i_panel, jp + 1] - P[i_panel + 1, jp])
            normal = normal / np.sqrt(normal @ normal)
            along = float(normal @ up) if up.shape == (3,) else 0.0
            if up.shape != (3,) or not np.isfinite(up).all() or abs(along) < 1e-9:
                raise ValueError(f"control {cname!r}: up must be a finite 3-vector not "
                                 f"perpendicular to the panel normal {normal.tolist()}; got "
                                 f"{ctl.up!r}")
            if along < 0:
                delta, rate = -delta, -rate
        r0 = 0 if ctl.all_moving else h + 1
        # every strip reaches the trailing edge, so two on a surface overlap where their
        # column ranges do
        strips = moved.setdefault(s.name, [])
        if any(j0 <= b and a <= j1 for a, b in strips):
            raise ValueError(f"control {cname!r} overlaps another deflected control on "
                             f"surface {s.name!r}")
        strips.append((j0, j1))
        if (P.dtype == np.float64 and V.dtype == np.float64 and P.flags.c_contiguous
                and V.flags.c_contiguous):
            _geometry.deflect(P, V, h, r0, j0, j1, delta, rate)
        else:
            deflect_reference(P, V, h, r0, j0, j1, delta, rate)


def deflect_reference(P, V, h, r0, j0, j1, delta, rate):
    """NumPy version of :func:`gustenv.aero._geometry.deflect` (same arguments), for arrays
    the kernel does not take and for the tests."""
    n = P.shape[1] - 1
    H = P[h, j0:j1 + 1].copy()                          # (nc, 3) hinge vertices
    VH = V[h, j0:j1 + 1].copy()
    cols = np.arange(j0, j1 + 1)
    lo, hi = np.maximum(cols - 1, 0), np.minimum(cols + 1, n)
    tang = P[h, hi] - P[h, lo]
    axis = (tang / np.linalg.norm(tang, axis=1)[:, None])[None]
    new_rel = _rotate(P[r0:, j0:j1 + 1] - H[None], axis, delta)
    P[r0:, j0:j1 + 1] = H[None] + new_rel
    V[r0:, j0:j1 + 1] = (VH[None] + _rotate(V[r0:, j0:j1 + 1] - VH[None], axis, delta)
                         + rate * cross(np.broadcast_to(axis, new_rel.shape), new_rel))
