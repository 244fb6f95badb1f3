"""Lifting surfaces as grids of vertices, and the vortex-ring geometry derived from them.

A :class:`SurfaceGrid` is an (M+1) × (N+1) grid of vertices in the inertial frame G: row 0 is the
leading edge, row M the trailing edge, columns run spanwise. The panels are the M × N quads
between them. Vertex positions and velocities are *inputs* — the coupling layer places the
lattice from the deformed beam every step — so a :class:`Lattice` is cheap to rebuild
(:meth:`Lattice.with_vertices`).

Vortex rings follow the usual quarter-chord rule (Katz & Plotkin 2001, §12.3): each ring's
leading segment lies on its panel's quarter-chord line, its trailing segment on the next
panel's quarter-chord line (a quarter panel behind the trailing edge for the last row), and
its collocation point at the panel's three-quarter chord (mid-span of the panel). The panel
normal is ``(P[i+1,j+1] − P[i,j]) × (P[i,j+1] − P[i+1,j])`` normalised: +z for a grid whose
rows run aft along +x and columns along +y. Ring circulation is positive in the order
``P[i,j] → P[i,j+1] → P[i+1,j+1] → P[i+1,j]``; with that normal, positive circulation means
positive lift. Flipping the column order flips both, so the physics never depends on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import accumulate
from typing import Mapping, Sequence

import numpy as np

from gustenv.aero import _fastpath, _geometry

__all__ = ["SurfaceGrid", "Lattice", "LatticeGeometry", "grid_segments", "cross"]

#: Smallest panel area relative to the squared lattice extent before a panel is degenerate.
_AREA_RTOL = 1e-12


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (size 3); a faster ``np.cross`` for small arrays."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    out[..., 0] = ay * bz - az * by
    out[..., 1] = az * bx - ax * bz
    out[..., 2] = ax * by - ay * bx
    return out


@lru_cache(maxsize=64)
def grid_segments(m: int, n: int):
    """Unique segments of an m × n grid of vortex rings.

    Parameters
    ----------
    m, n : int
        Rows (chordwise) and columns (spanwise) of rings.

    Returns
    -------
    ia, ib : (ns,) int64
        Flat vertex indices ``i*(n+1)+j`` of each segment's start and end.
    ring_p, ring_m : (ns,) int64
        Flat ring index ``i*n+j`` owning the segment with + / − circulation, or −1.
    spanwise : (ns,) bool
        True for segments along a row (P[i,j] → P[i,j+1]), False along a column.
    row, col : (ns,) int64
        Vertex row and column of the segment's start.

    Notes
    -----
    Spanwise segments come first, row by row (row m last: the trailing edge), then the
    chordwise ones. Segment circulation is ``Γ[ring_p] − Γ[ring_m]``.
    """
    ia, ib, rp, rm, sp, rw, cl = [], [], [], [], [], [], []
    for i in range(m + 1):
        for j in range(n):
            ia.append(i * (n + 1) + j)
            ib.append(i * (n + 1) + j + 1)
            rp.append(i * n + j if i < m else -1)
            rm.append((i - 1) * n + j if i > 0 else -1)
            sp.append(True)
            rw.append(i)
            cl.append(j)
    for i in range(m):
        for j in range(n + 1):
            ia.append(i * (n + 1) + j)
            ib.append((i + 1) * (n + 1) + j)
            rp.append(i * n + j - 1 if j > 0 else -1)
            rm.append(i * n + j if j < n else -1)
            sp.append(False)
            rw.append(i)
            cl.append(j)
    out = tuple(np.array(x, dtype=np.int64) for x in (ia, ib, rp, rm)) + (
        np.array(sp, dtype=bool), np.array(rw, dtype=np.int64), np.array(cl, dtype=np.int64))
    for arr in out:
        arr.setflags(write=False)
    return out


def _as_grid(name: str, what: str, arr, shape=None) -> np.ndarray:
    a = np.array(arr, dtype=np.float64, copy=True)
    if a.ndim != 3 or a.shape[2] != 3 or a.shape[0] < 2 or a.shape[1] < 2:
        raise ValueError(f"surface {name!r}: {what} must have shape (M+1, N+1, 3) with "
                         f"M, N >= 1; got {a.shape}")
    if shape is not None and a.shape != shape:
        raise ValueError(f"surface {name!r}: {what} shape {a.shape} does not match the "
                         f"vertices {shape}")
    if not np.isfinite(a.sum()):              # cheap test first; locate only on failure
        bad = ~np.isfinite(a).all(axis=2)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ValueError(f"surface {name!r}: {what} of vertex (row {i}, column {j}) is "
                             f"not finite: {a[i, j].tolist()}")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class SurfaceGrid:
    """One lifting surface: an (M+1) × (N+1) grid of vertices in frame G.

    Parameters
    ----------
    name : str
        Unique name within a lattice (used in error messages and results).
    vertices : (M+1, N+1, 3) array_like
        Vertex positions in G [m]; row 0 leading edge, row M trailing edge.
    velocities : (M+1, N+1, 3) array_like, optional
        Vertex velocities in G [m/s] (rigid-body motion plus deformation rate); zero if
        omitted.

    Raises
    ------
    ValueError
        Wrong shapes, non-finite values, or a degenerate panel (zero area or a zero-length
        edge), naming the surface and the panel.
    """

    name: str
    vertices: np.ndarray
    velocities: np.ndarray | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"surface name must be a non-empty string; got {self.name!r}")
        v = _as_grid(self.name, "vertices", self.vertices)
        object.__setattr__(self, "vertices", v)
        if self.velocities is None:
            vel = np.zeros_like(v)
            vel.setflags(write=False)
        else:
            vel = _as_grid(self.name, "velocities", self.velocities, v.shape)
        object.__setattr__(self, "velocities", vel)
        self._check_panels()

    @classmethod
    def _trusted(cls, name: str, vertices: np.ndarray, velocities: np.ndarray) -> "SurfaceGrid":
        """A surface from read-only float64 grids whose finiteness is already checked; only
        the panel check runs (used by :meth:`Lattice.from_stacked`)."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"surface name must be a non-empty string; got {name!r}")
        s = object.__new__(cls)
        object.__setattr__(s, "name", name)
        object.__setattr__(s, "vertices", vertices)
        object.__setattr__(s, "velocities", velocities)
        s._check_panels()
        return s

    @property
    def m(self) -> int:
        """Chordwise panel count M."""
        return self.vertices.shape[0] - 1

    @property
    def n(self) -> int:
        """Spanwise panel count N."""
        return self.vertices.shape[1] - 1

    def _check_panels(self):
        P = self.vertices
        k, area, edge, extent = _geometry.check_panels(P, _AREA_RTOL)
        if extent == 0.0:
            raise ValueError(f"surface {self.name!r}: all vertices coincide at "
                             f"{P[0, 0].tolist()}")
        if k >= 0:
            i, j = divmod(int(k), self.n)
            raise ValueError(
                f"surface {self.name!r}: panel (row {i}, column {j}) is degenerate "
                f"(area {area:.3e} m², shortest edge {edge:.3e} m; need area > "
                f"{_AREA_RTOL * extent**2:.1e} m² and edges > {_AREA_RTOL * extent:.1e} m)")

    @classmethod
    def from_le_te(cls, name: str, leading_edge, trailing_edge, m: int,
                   velocities=None, spacing: str = "uniform") -> "SurfaceGrid":
        """SurfaceGrid from leading- and trailing-edge points of each spanwise station.

        Parameters
        ----------
        name : str
            Surface name.
        leading_edge, trailing_edge : (N+1, 3) array_like
            Points in G [m].
        m : int
            Chordwise panels M >= 1.
        velocities : (M+1, N+1, 3) array_like, optional
            Vertex velocities in G [m/s].
        spacing : {"uniform", "cosine"}
            Chordwise vertex distribution.
        """
        le = np.asarray(leading_edge, dtype=np.float64)
        te = np.asarray(trailing_edge, dtype=np.float64)
        if le.ndim != 2 or le.shape[1] != 3 or le.shape != te.shape or le.shape[0] < 2:
            raise ValueError(f"surface {name!r}: leading/trailing edges must both have shape "
                             f"(N+1, 3) with N >= 1; got {le.shape} and {te.shape}")
        if int(m) != m or m < 1:
            raise ValueError(f"surface {name!r}: chordwise panels m must be an integer >= 1; "
                             f"got {m!r}")
        if spacing == "uniform":
            s = np.linspace(0.0, 1.0, int(m) + 1)
        elif spacing == "cosine":
            s = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, int(m) + 1)))
        else:
            raise ValueError(f"spacing must be 'uniform' or 'cosine'; got {spacing!r}")
        verts = le[None] + s[:, None, None] * (te - le)[None]
        return cls(name, verts, velocities)

    @classmethod
    def from_reference_line(cls, name: str, points, chord, axis_fraction, chord_direction,
                            m: int, line_velocity=None, angular_velocity=None
                            ) -> "SurfaceGrid":
        """SurfaceGrid from a reference line (e.g. the beam's elastic axis), chords and directions.

        This is the one place where beam nodes become lattice vertices: each station is a
        rigid chordwise section through its node, so vertex velocities follow from the node's
        velocity and angular velocity, ``V = v_node + ω × (P − p_node)``.

        Parameters
        ----------
        name : str
            Surface name.
        points : (N+1, 3) array_like
            Reference-line points (beam nodes) in G [m].
        chord : (N+1,) array_like
            Local chord [m] (> 0).
        axis_fraction : float or (N+1,) array_like
            Position of the reference line aft of the leading edge, as a fraction of chord.
        chord_direction : (N+1, 3) array_like
            Unit vectors from leading to trailing edge in G (twist and deformation included;
            on a beam this is −y of the material frame B).
        m : int
            Chordwise panels.
        line_velocity : (N+1, 3) array_like, optional
            Velocity of the reference-line points in G [m/s] (default zero).
        angular_velocity : (N+1, 3) array_like, optional
            Angular velocity of each section in G [rad/s] (default zero).
        """
        p = np.asarray(points, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2:
            raise ValueError(f"surface {name!r}: points must have shape (N+1, 3) with N >= 1; "
                             f"got {p.shape}")
        c = np.broadcast_to(np.asarray(chord, dtype=np.float64), p.shape[:1])
        f = np.broadcast_to(np.asarray(axis_fraction, dtype=np.float64), p.shape[:1])
        d = np.asarray(chord_direction, dtype=np.float64)
        if (c <= 0).any() or not np.isfinite(c).all():
            k = int(np.argmax(~(c > 0)))
            raise ValueError(f"surface {name!r}: chord at station {k} is {c[k]!r}; must be > 0")
        norm = np.linalg.norm(d, axis=-1) if d.shape == p.shape else None
        if norm is None or not np.allclose(norm, 1.0, atol=1e-9):
            raise ValueError(f"surface {name!r}: chord_direction must be unit vectors of shape "
                             f"{p.shape}; got shape {d.shape}")
        le = p - (f * c)[:, None] * d
        te = p + ((1.0 - f) * c)[:, None] * d
        surf = cls.from_le_te(name, le, te, m)
        if line_velocity is None and angular_velocity is None:
            return surf
        v = np.zeros_like(p) if line_velocity is None else np.asarray(line_velocity, float)
        w = np.zeros_like(p) if angular_velocity is None else np.asarray(angular_velocity, float)
        if v.shape != p.shape or w.shape != p.shape:
            raise ValueError(f"surface {name!r}: line_velocity and angular_velocity must have "
                             f"shape {p.shape}; got {v.shape} and {w.shape}")
        vel = v[None] + cross(np.broadcast_to(w[None], surf.vertices.shape),
                              surf.vertices - p[None])
        return cls(name, surf.vertices, vel)


@dataclass(frozen=True, eq=False)
class LatticeGeometry:
    """Flat vortex-ring geometry of a whole lattice (all surfaces), frame G.

    Attributes
    ----------
    offsets : (n_surf+1,) int
        Ring index ranges of the surfaces.
    rings : list of (M+1, N+1, 3)
        Ring-vertex grids per surface [m]; ``rings[k][M]`` is the trailing-edge ring line
        where the wake is attached.
    ring_vel : list of (M+1, N+1, 3)
        Ring-vertex velocities [m/s].
    colloc, normals, colloc_vel : (nb, 3)
        Collocation points [m], unit normals, body velocity there [m/s].
    centroid, area : (nb, 3), (nb,)
        Ring centroids [m] and panel areas [m²].
    unsteady_point, unsteady_area : (nb, 3), (nb,)
        Where each ring's unsteady force ρ A Γ̇ n acts [m] and the area A it is taken with
        [m²]: the ring centroid and the panel area, except on the trailing-edge row, whose
        ring ends a quarter panel behind the trailing edge: half the area, at the ring's
        leading (bound) segment (:mod:`gustenv.aero.forces`).
    seg_a, seg_b, seg_vel : (ns, 3)
        Bound segment ends [m] and midpoint body velocity [m/s].
    ring_p, ring_m : (ns,) int64
        Global owning rings (or −1).
    trailing : (ns,) bool
        Segment lies on a trailing-edge ring line (carries no force: its net vortex is shed).
    seg_surface, seg_row, seg_col : (ns,) int64
        Owning surface index, vertex row and column of the segment start.
    seg_spanwise : (ns,) bool
        Segment runs spanwise.
    te_rings : list of (N,) int64
        Global indices of each surface's trailing-edge rings.
    ring_verts : (3, nv) float64
        All ring-vertex grids packed coordinate-major for the grid kernels.
    grid_off, grid_rows, grid_cols : (n_surf,) int64
        Packed layout: first vertex, rings per column (M) and per row (N) of each surface.
    seg_off : (n_surf+1,) int64
        Segment index ranges of the surfaces (segments are stored surface by surface).
    force_seg : (nf,) int64
        The force-carrying (non-trailing) segments, whose midpoints are the force points.
    targets : (nb + nf, 3) float64
        The points where a solve needs the flow [m]: the collocation points (``colloc`` is
        a view of the first nb rows), then the force points (``force_points``, the rest).
    target_surface : (nb + nf,) int64
        Surface index of every target.
    force_vel : (nf, 3) float64
        Body velocity at the force points [m/s] (``seg_vel[force_seg]``).
    shapes : ((M, N), ...)
        Surface sizes.
    """

    offsets: np.ndarray
    rings: list
    ring_vel: list
    colloc: np.ndarray
    normals: np.ndarray
    colloc_vel: np.ndarray
    centroid: np.ndarray
    area: np.ndarray
    unsteady_point: np.ndarray
    unsteady_area: np.ndarray
    seg_a: np.ndarray
    seg_b: np.ndarray
    seg_vel: np.ndarray
    ring_p: np.ndarray
    ring_m: np.ndarray
    trailing: np.ndarray
    seg_surface: np.ndarray
    seg_row: np.ndarray
    seg_col: np.ndarray
    seg_spanwise: np.ndarray
    te_rings: list = field(default_factory=list)
    ring_verts: np.ndarray = None
    grid_off: np.ndarray = None
    grid_rows: np.ndarray = None
    grid_cols: np.ndarray = None
    seg_off: np.ndarray = None
    force_seg: np.ndarray = None
    targets: np.ndarray = None
    target_surface: np.ndarray = None
    force_vel: np.ndarray = None
    shapes: tuple = ()

    @property
    def force_points(self) -> np.ndarray:
        """Midpoints (nf, 3) of the force-carrying segments [m] (a view of ``targets``)."""
        return self.targets[self.colloc.shape[0]:]


@lru_cache(maxsize=32)
def _topology(shapes: tuple) -> dict:
    """Segment bookkeeping of a lattice with surface sizes ``shapes`` (cached), with the
    force-carrying segments and the surface of every solve target."""
    top = dict(_geometry.segment_topology(shapes))
    force = np.flatnonzero(~top["tr"])
    panels = np.repeat(np.arange(len(shapes)), [m * n for m, n in shapes])
    top["force"] = force
    ends = list(accumulate((m + 1) * (n + 1) for m, n in shapes))
    top["grids"] = [(e - (m + 1) * (n + 1), e, (m + 1, n + 1, 3))       # vertex range, shape
                    for e, (m, n) in zip(ends, shapes)]
    top["target_surface"] = np.concatenate([panels, top["ss"][force]])
    # trailing-edge rings (global) and the stacked ring vertices ending their leading segment
    top["te_all"] = np.concatenate(top["te"])
    top["te_lead"] = np.concatenate(
        [e - (m + 1) * (n + 1) + (m - 1) * (n + 1) + np.arange(n)
         for e, (m, n) in zip(ends, shapes)])
    for k in ("force", "target_surface", "te_all", "te_lead"):
        top[k].setflags(write=False)
    return top


def _ring_grid(P: np.ndarray) -> np.ndarray:
    """Quarter-chord shifted ring-vertex grid (M+1, N+1, 3) of a vertex grid P."""
    R = np.empty_like(P)
    R[:-1] = P[:-1] + 0.25 * (P[1:] - P[:-1])
    R[-1] = P[-1] + 0.25 * (P[-1] - P[-2])
    return R


class Lattice:
    """Several interacting lifting surfaces.

    Parameters
    ----------
    surfaces : sequence of SurfaceGrid
        The surfaces, with unique names. Order defines the global panel numbering
        (surface by surface, row-major ``i*N + j`` within a surface).
    """

    def __init__(self, surfaces: Sequence[SurfaceGrid]):
        surfaces = tuple(surfaces)
        if not surfaces:
            raise ValueError("a lattice needs at least one surface; got none")
        for s in surfaces:
            if not isinstance(s, SurfaceGrid):
                raise ValueError(f"lattice entries must be SurfaceGrid objects; got {type(s)!r}")
        names = tuple(s.name for s in surfaces)
        if len(set(names)) < len(names):
            dup = {n for n in names if names.count(n) > 1}
            raise ValueError(f"surface names must be unique; repeated: {sorted(dup)}")
        self.surfaces = surfaces
        self.names = names
        self._shapes = tuple((s.vertices.shape[0] - 1, s.vertices.shape[1] - 1)
                             for s in surfaces)
        self.offsets = np.array([0, *accumulate(m * n for m, n in self._shapes)],
                                dtype=np.int64)
        self._geometry = None
        self._stacked = None         # (P, V) (nv, 3) when built by from_stacked

    @classmethod
    def from_stacked(cls, layout: Sequence[tuple], vertices, velocities=None) -> "Lattice":
        """A lattice from all surfaces' vertex grids stacked in one array (one validation
        pass; the fast path for a coupling layer that places every vertex at once).

        Parameters
        ----------
        layout : sequence of (name, (M+1, N+1))
            Surface names and grid sizes, in lattice order.
        vertices : (nv, 3) array_like
            Vertex positions in G [m]: surface after surface, each grid row-major (row 0 the
            leading edge), nv = Σ (M+1)(N+1).
        velocities : (nv, 3) array_like, optional
            Vertex velocities in G [m/s] (zero if omitted).

        Raises
        ------
        ValueError
            As :class:`SurfaceGrid` and :class:`Lattice` (shapes, non-finite values naming the
            surface and vertex, degenerate panels naming the surface and panel, names).
        """
        layout = [(str(n), (int(r), int(c))) for n, (r, c) in layout]
        nv = sum(r * c for _, (r, c) in layout)
        P = np.array(vertices, dtype=np.float64, copy=True)
        V = (np.zeros_like(P) if velocities is None
             else np.array(velocities, dtype=np.float64, copy=True))
        if P.shape != (nv, 3) or V.shape != (nv, 3):
            raise ValueError(f"stacked vertices and velocities must have shape ({nv}, 3) for "
                             f"the layout {layout}; got {P.shape} and {V.shape}")
        for what, a in (("vertices", P), ("velocities", V)):
            if not math.isfinite(a.sum()):       # cheap test first; locate only on failure
                i = int(np.argmax(~np.isfinite(a).all(axis=1)))
                o = 0
                for name, (r, c) in layout:
                    if i < o + r * c:
                        raise ValueError(f"surface {name!r}: {what} of vertex (row "
                                         f"{(i - o) // c}, column {(i - o) % c}) is not "
                                         f"finite: {a[i].tolist()}")
                    o += r * c
        P.setflags(write=False)
        V.setflags(write=False)
        surfaces, o = [], 0
        for name, (r, c) in layout:
            if r < 2 or c < 2:
                raise ValueError(f"surface {name!r}: a grid needs (M+1, N+1) >= (2, 2) "
                                 f"vertices; got {(r, c)}")
            surfaces.append(SurfaceGrid._trusted(name, P[o:o + r * c].reshape(r, c, 3),
                                             V[o:o + r * c].reshape(r, c, 3)))
            o += r * c
        lat = cls(surfaces)
        lat._stacked = (P, V)
        return lat

    @property
    def n_panels(self) -> int:
        """Total number of bound panels."""
        return int(self.offsets[-1])

    @property
    def shapes(self) -> tuple:
        """((M, N), ...) of every surface."""
        return self._shapes

    def surface(self, name: str) -> SurfaceGrid:
        """The surface called ``name``."""
        try:
            return self.surfaces[self.names.index(name)]
        except ValueError:
            raise ValueError(f"no surface {name!r}; surfaces are {list(self.names)}") from None

    def with_vertices(self, vertices: Mapping[str, np.ndarray] | Sequence[np.ndarray],
                      velocities: Mapping[str, np.ndarray] | Sequence[np.ndarray] | None = None
                      ) -> "Lattice":
        """A lattice of the same surfaces (names, sizes) at new positions and velocities.

        Parameters
        ----------
        vertices : mapping name -> (M+1, N+1, 3) or sequence in surface order
            New vertex positions in G [m]. Surfaces missing from a mapping keep theirs.
        velocities : same form, optional
            New vertex velocities [m/s]; missing ones are zero.
        """
        def pick(src, k, s, default):
            if src is None:
                return default
            if isinstance(src, Mapping):
                return src.get(s.name, default)
            return src[k]
        new = []
        for k, s in enumerate(self.surfaces):
            v = pick(vertices, k, s, s.vertices)
            vel = pick(velocities, k, s, None)
            v = np.asarray(v)
            if v.shape != s.vertices.shape:
                raise ValueError(f"surface {s.name!r}: new vertices have shape {v.shape}; "
                                 f"the lattice needs {s.vertices.shape}")
            new.append(SurfaceGrid(s.name, v, vel))
        return Lattice(new)

    def transformed(self, rotation, translation=(0.0, 0.0, 0.0)) -> "Lattice":
        """Rigidly rotated (3×3 matrix applied to positions and velocities) and translated."""
        R = np.asarray(rotation, dtype=np.float64)
        t = np.asarray(translation, dtype=np.float64)
        return Lattice([SurfaceGrid(s.name, s.vertices @ R.T + t, s.velocities @ R.T)
                        for s in self.surfaces])

    @property
    def geometry(self) -> LatticeGeometry:
        """The flat vortex-ring geometry (computed once per lattice)."""
        if self._geometry is None:
            self._geometry = self._build_geometry()
        return self._geometry

    def _build_geometry(self) -> LatticeGeometry:
        top = _topology(self.shapes)
        if self._stacked is not None:
            P, V = self._stacked
        else:
            P = np.concatenate([s.vertices.reshape(-1, 3) for s in self.surfaces])
            V = np.concatenate([s.velocities.reshape(-1, 3) for s in self.surfaces])
        nb = self.n_panels
        force = top["force"]
        R = np.empty_like(P)
        RV = np.empty_like(P)
        targets = np.empty((nb + force.shape[0], 3))
        colloc = targets[:nb]
        cvel, normals, cent = (np.empty((nb, 3)) for _ in range(3))
        area = np.empty(nb)
        ia, ib = top["ia"], top["ib"]
        seg_a, seg_b, seg_vel = (np.empty((ia.shape[0], 3)) for _ in range(3))
        _geometry.ring_geometry(P, V, top["vert_off"], top["rows"], top["cols"],
                                self.offsets[:-1], R, RV, colloc, cvel, normals, area, cent,
                                ia, ib, seg_a, seg_b, seg_vel)
        force_vel = np.empty((force.shape[0], 3))
        _fastpath.force_points(seg_a, seg_b, seg_vel, force, targets[nb:], force_vel)
        rings = [R[o:e].reshape(shp) for o, e, shp in top["grids"]]
        ring_vel = [RV[o:e].reshape(shp) for o, e, shp in top["grids"]]
        u_point, u_area = cent.copy(), area.copy()
        te, lead = top["te_all"], top["te_lead"]     # midpoints of the TE row's bound segments
        u_point[te] = 0.5 * (R[lead] + R[lead + 1])
        u_area[te] *= 0.5
        return LatticeGeometry(
            offsets=self.offsets, rings=rings, ring_vel=ring_vel,
            colloc=colloc, normals=normals, colloc_vel=cvel, centroid=cent, area=area,
            unsteady_point=u_point, unsteady_area=u_area,
            seg_a=seg_a, seg_b=seg_b, seg_vel=seg_vel,
            ring_p=top["rp"], ring_m=top["rm"], trailing=top["tr"],
            seg_surface=top["ss"], seg_row=top["sr"], seg_col=top["sc"],
            seg_spanwise=top["sp"], te_rings=top["te"],
            ring_verts=np.ascontiguousarray(R.T), grid_off=top["vert_off"],
            grid_rows=top["rows"], grid_cols=top["cols"], seg_off=top["seg_off"],
            force_seg=force, targets=targets, target_surface=top["target_surface"],
            force_vel=force_vel, shapes=self.shapes)

    def locate_panel(self, index: int) -> str:
        """'surface 'name' panel (row i, column j)' for a global panel index."""
        k = int(np.searchsorted(self.offsets, index, side="right") - 1)
        s = self.surfaces[k]
        loc = index - int(self.offsets[k])
        return f"surface {s.name!r} panel (row {loc // s.n}, column {loc % s.n})"
