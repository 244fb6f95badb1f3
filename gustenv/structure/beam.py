"""Beam data definition: nodes, 3-node elements, section properties, lumped masses, boundary.

A :class:`Beam` is pure, validated data (frozen); solvers live in ``statics``, ``modal`` and
``dynamics``. Several beams joined at shared nodes (wing, fuselage, fin, tail) are one
``Beam``: list all nodes once and let elements of the different members share the joint node.

Frames and conventions (DESIGN.md)
----------------------------------
* Node coordinates are given in the frame the beam is defined in, frame **A** for an aircraft.
* Each element has its own material frame **B**: x along the element (from its first to its
  last node), y toward ``orientation[e]`` (the leading edge on a wing), z = x cross y.
* Section stiffness and mass matrices are 6x6 in B, strain order
  ``[Gamma_x (axial), Gamma_y, Gamma_z (shear), K_x (torsion), K_y, K_z (bending)]``;
  e.g. ``diag(EA, GA_y, GA_z, GJ, EI_y, EI_z)`` [N, N, N, N m^2, N m^2, N m^2].
* Section mass per unit length about the elastic axis, in B:
  ``[[m I, -m skew(c)], [m skew(c), J]]`` with ``c`` the CG offset [m] and ``J`` [kg m] the
  inertia per length about the elastic axis (:func:`section_mass` builds it).
* Element connectivity is ``(first, middle, last)`` node indices; the middle node is the
  quadratic element's interior node.
* Nodal rotations are unit quaternions (``rotations`` module) mapping the reference nodal
  triad to the current one; CRVs are used for increments and element interpolation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from gustenv.structure import _kernels as K
from gustenv.structure._tangent import gauss_strains
from gustenv.structure.rotations import quat_from_rotmat

__all__ = ["Beam", "LumpedMass", "section_stiffness", "section_mass", "straight_beam"]


def section_stiffness(EA: float, GAy: float, GAz: float, GJ: float, EIy: float,
                      EIz: float) -> np.ndarray:
    """Diagonal 6x6 section stiffness in B [N, N, N, N m^2, N m^2, N m^2]."""
    return np.diag([EA, GAy, GAz, GJ, EIy, EIz]).astype(float)


def section_mass(m: float, inertia: Sequence[float] | np.ndarray,
                 cg: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """6x6 section mass per unit length in B about the elastic axis.

    Parameters
    ----------
    m : float
        Mass per unit length [kg/m].
    inertia : (3,) or (3, 3)
        Inertia per unit length about the **CG** [kg m] (diagonal or full, in B).
    cg : (3,)
        CG offset from the elastic axis in B [m].
    """
    c = np.asarray(cg, dtype=float)
    j = np.asarray(inertia, dtype=float)
    j = np.diag(j) if j.shape == (3,) else j
    sc = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * sc
    out[3:, :3] = m * sc
    out[3:, 3:] = j + m * (c @ c * np.eye(3) - np.outer(c, c))
    return out


@dataclass(frozen=True)
class LumpedMass:
    """A rigid mass attached to a node.

    Parameters
    ----------
    node : int
        Node index.
    mass : float
        Mass [kg], >= 0.
    inertia : (3, 3)
        Inertia about its CG [kg m^2], in the nodal frame (= frame A at the reference state).
    offset : (3,)
        CG position relative to the node [m], in the nodal frame.
    """

    node: int
    mass: float
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))


def _freeze(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


def _check_spd(mat: np.ndarray, what: str, allow_semi: bool = False) -> None:
    for e, m in enumerate(mat):
        if not np.allclose(m, m.T, rtol=1e-10, atol=1e-12 * np.abs(m).max()):
            raise ValueError(f"{what} of element {e} is not symmetric")
        ev = np.linalg.eigvalsh(0.5 * (m + m.T))
        if ev.min() <= (0.0 if not allow_semi else -1e-12 * ev.max()):
            raise ValueError(f"{what} of element {e} is not positive definite "
                             f"(smallest eigenvalue {ev.min():.6g}; must be > 0)")


@dataclass(frozen=True, eq=False)
class Beam:
    """A geometrically-exact beam structure (data only, validated on construction).

    Parameters
    ----------
    nodes : (n_nodes, 3) float
        Reference node coordinates in frame A [m].
    elements : (n_elem, 3) int
        Node indices ``(first, middle, last)`` of each quadratic element.
    stiffness : (n_elem, 6, 6) or (6, 6) float
        Section stiffness in B (see module docstring); symmetric positive definite.
    mass : (n_elem, 6, 6) or (6, 6) float
        Section mass per unit length in B about the elastic axis; symmetric positive definite,
        translational block ``m I``.
    orientation : (n_elem, 3) or (3,) float
        Vector in A fixing y_B of each element (projected normal to the element axis).
    lumped_masses : sequence of LumpedMass
        Point masses at nodes.
    clamped : sequence of int
        Nodes clamped to frame A (empty for a free structure).

    Notes
    -----
    Formulation: total Lagrangian in the positions, multiplicative rotation updates, objective
    (Crisfield-Jelenic) interpolation of relative rotations in each element; see
    :mod:`gustenv.structure._kernels`.
    """

    nodes: np.ndarray
    elements: np.ndarray
    stiffness: np.ndarray
    mass: np.ndarray
    orientation: np.ndarray
    lumped_masses: tuple = ()
    clamped: tuple = ()

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3 or nodes.shape[0] < 3:
            raise ValueError(f"nodes must have shape (n_nodes >= 3, 3); got {nodes.shape}")
        if not np.all(np.isfinite(nodes)):
            bad = int(np.nonzero(~np.all(np.isfinite(nodes), axis=1))[0][0])
            raise ValueError(f"node {bad} has non-finite coordinates {nodes[bad]}")
        nn = nodes.shape[0]
        el = np.asarray(self.elements)
        if el.ndim != 2 or el.shape[1] != 3 or el.shape[0] < 1:
            raise ValueError(f"elements must have shape (n_elem >= 1, 3); got {el.shape}")
        if not np.issubdtype(el.dtype, np.integer):
            raise ValueError("elements must hold integer node indices")
        el = el.astype(np.int64)
        ne = el.shape[0]
        for e in range(ne):
            if el[e].min() < 0 or el[e].max() >= nn:
                raise ValueError(f"element {e} refers to node(s) {el[e].tolist()}; valid node "
                                 f"indices are 0..{nn - 1}")
            if len(set(el[e].tolist())) != 3:
                raise ValueError(f"element {e} repeats a node: {el[e].tolist()}")
        used = np.zeros(nn, bool)
        used[el.ravel()] = True
        if not used.all():
            raise ValueError(f"node {int(np.nonzero(~used)[0][0])} belongs to no element")
        # connectivity (union-find)
        parent = list(range(nn))

        def find(a: int) -> int:
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a
        for e in range(ne):
            for j in (1, 2):
                parent[find(int(el[e, j]))] = find(int(el[e, 0]))
        roots = {find(i) for i in range(nn)}
        if len(roots) > 1:
            comp = [i for i in range(nn) if find(i) != find(0)]
            raise ValueError(f"the structure is disconnected: node {comp[0]} is not joined to "
                             f"node 0 through elements")

        stiff = np.asarray(self.stiffness, dtype=float)
        mass = np.asarray(self.mass, dtype=float)
        orient = np.asarray(self.orientation, dtype=float)
        stiff = np.broadcast_to(stiff, (ne, 6, 6)).copy() if stiff.shape == (6, 6) else stiff
        mass = np.broadcast_to(mass, (ne, 6, 6)).copy() if mass.shape == (6, 6) else mass
        orient = np.broadcast_to(orient, (ne, 3)).copy() if orient.shape == (3,) else orient
        for name, arr, shp in (("stiffness", stiff, (ne, 6, 6)), ("mass", mass, (ne, 6, 6)),
                               ("orientation", orient, (ne, 3))):
            if arr.shape != shp:
                raise ValueError(f"{name} must have shape {shp} or a single value; got "
                                 f"{arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} has non-finite entries")
        _check_spd(stiff, "stiffness")
        _check_spd(mass, "mass")
        for e in range(ne):
            m = mass[e, 0, 0]
            if not np.allclose(mass[e, :3, :3], m * np.eye(3), rtol=1e-12, atol=0):
                raise ValueError(f"mass of element {e}: translational block must be m*I")

        lumped = tuple(self.lumped_masses)
        for k, lmass in enumerate(lumped):
            if not isinstance(lmass, LumpedMass):
                raise ValueError(f"lumped_masses[{k}] must be a LumpedMass")
            if not (0 <= int(lmass.node) < nn):
                raise ValueError(f"lumped_masses[{k}].node = {lmass.node}; valid 0..{nn - 1}")
            if not (np.isfinite(lmass.mass) and lmass.mass >= 0):
                raise ValueError(f"lumped_masses[{k}].mass = {lmass.mass}; must be >= 0")
            ji = np.asarray(lmass.inertia, float)
            if ji.shape != (3, 3) or not np.allclose(ji, ji.T) or \
                    np.linalg.eigvalsh(ji).min() < -1e-12 * max(1.0, np.abs(ji).max()):
                raise ValueError(f"lumped_masses[{k}].inertia must be a symmetric positive "
                                 f"semi-definite (3, 3) matrix")
            if np.asarray(lmass.offset, float).shape != (3,):
                raise ValueError(f"lumped_masses[{k}].offset must have shape (3,)")
        clamped = tuple(int(c) for c in self.clamped)
        for c in clamped:
            if not (0 <= c < nn):
                raise ValueError(f"clamped node {c} out of range 0..{nn - 1}")

        # reference geometry of each element
        q0 = np.zeros((ne, 3, 4))
        jk = np.zeros((ne, 2))
        jm = np.zeros((ne, 3))
        for e in range(ne):
            x = nodes[el[e]]
            chord = np.linalg.norm(x[2] - x[0])
            size = max(np.linalg.norm(x[1] - x[0]), np.linalg.norm(x[2] - x[1]))
            if chord <= 1e-9 * max(1.0, np.abs(nodes).max()):
                raise ValueError(f"element {e} has zero length (nodes {el[e].tolist()})")
            for pts, jac in ((K.GK, jk), (K.GM, jm)):
                for g, xi in enumerate(pts):
                    _, d = K.shape(xi)
                    jac[e, g] = np.linalg.norm(d @ x)
            for j, xi in enumerate((-1.0, 0.0, 1.0)):
                _, d = K.shape(xi)
                t = d @ x
                if np.linalg.norm(t) < 0.25 * chord or t @ (x[2] - x[0]) <= 0.0 or size > chord:
                    raise ValueError(f"element {e}: middle node {el[e, 1]} is not between its "
                                     f"end nodes (the element would fold back on itself)")
                t = t / np.linalg.norm(t)
                y = orient[e] - (orient[e] @ t) * t
                if np.linalg.norm(y) < 1e-6 * max(np.linalg.norm(orient[e]), 1e-300):
                    raise ValueError(f"orientation of element {e} ({orient[e].tolist()}) is "
                                     f"parallel to the element axis; it must not be")
                y /= np.linalg.norm(y)
                q0[e, j] = quat_from_rotmat(np.column_stack([t, y, np.cross(t, y)]))
        ident = np.tile(np.array([1.0, 0, 0, 0]), (ne, 3, 1))
        eps0 = gauss_strains(nodes[el], ident, q0, jk)

        lm = np.zeros(nn)
        lc = np.zeros((nn, 3))
        lj = np.zeros((nn, 3, 3))
        for lmass in lumped:
            i = int(lmass.node)
            c = np.asarray(lmass.offset, float)
            m = float(lmass.mass)
            # combine masses at a node about the node (parallel-axis theorem)
            mtot = lm[i] + m
            lj[i] += np.asarray(lmass.inertia, float) + m * (c @ c * np.eye(3) - np.outer(c, c))
            lc[i] = (lm[i] * lc[i] + m * c) / mtot if mtot > 0 else 0.0
            lm[i] = mtot
        set_ = object.__setattr__
        set_(self, "nodes", _freeze(nodes))
        set_(self, "elements", _freeze(el))
        set_(self, "stiffness", _freeze(stiff))
        set_(self, "mass", _freeze(mass))
        set_(self, "orientation", _freeze(orient))
        set_(self, "lumped_masses", lumped)
        set_(self, "clamped", clamped)
        sec_m = mass[:, 0, 0].copy()
        skc = mass[:, 3:, :3] / sec_m[:, None, None]
        sec_c = np.stack([skc[:, 2, 1], skc[:, 0, 2], skc[:, 1, 0]], axis=1)
        # lj currently about the node with lumped offsets folded in -> inertia about node
        set_(self, "_q0", _freeze(q0))
        set_(self, "_jk", _freeze(jk))
        set_(self, "_jm", _freeze(jm))
        set_(self, "_eps0", _freeze(eps0))
        set_(self, "_sec_m", _freeze(sec_m))
        set_(self, "_sec_c", _freeze(sec_c))
        set_(self, "_sec_j", _freeze(mass[:, 3:, 3:].copy()))
        set_(self, "_lm", _freeze(lm))
        set_(self, "_lc", _freeze(lc))
        set_(self, "_lj", _freeze(lj))

    # ------------------------------------------------------------------ properties
    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return self.nodes.shape[0]

    @property
    def n_elements(self) -> int:
        """Number of elements."""
        return self.elements.shape[0]

    @property
    def n_dof(self) -> int:
        """Number of nodal degrees of freedom (6 per node, constrained ones included)."""
        return 6 * self.n_nodes

    def element_lengths(self) -> np.ndarray:
        """Reference arc length of each element [m], shape (n_elem,)."""
        return (self._jm * K.WM).sum(axis=1)

    def reference_triads(self) -> np.ndarray:
        """Reference material frames B at the element nodes, (n_elem, 3, 3, 3):
        ``[e, node, :, k]`` is axis k of B in A components."""
        from gustenv.structure.rotations import rotmat
        return np.array([[rotmat(q) for q in qe] for qe in self._q0])

    def total_mass(self) -> float:
        """Total mass [kg] of the beam and lumped masses."""
        return float((self._sec_m * self.element_lengths()).sum() + self._lm.sum())

    def with_clamped(self, clamped: Sequence[int]) -> "Beam":
        """Copy of this beam with another set of clamped nodes."""
        return Beam(self.nodes, self.elements, self.stiffness, self.mass, self.orientation,
                    self.lumped_masses, tuple(clamped))


def straight_beam(length: float, n_elements: int, stiffness: np.ndarray, mass: np.ndarray,
                  direction: Sequence[float] = (1.0, 0.0, 0.0),
                  orientation: Sequence[float] = (0.0, 1.0, 0.0),
                  origin: Sequence[float] = (0.0, 0.0, 0.0),
                  clamped: str | Sequence[int] = "first") -> Beam:
    """A straight uniform beam of ``n_elements`` quadratic elements (``2 n + 1`` nodes).

    Parameters
    ----------
    length : float
        Length [m], > 0.
    n_elements : int
        Number of 3-node elements, >= 1.
    stiffness, mass : (6, 6)
        Section properties in B (see :class:`Beam`).
    direction, orientation, origin : (3,)
        Beam axis, y_B vector, and first-node position, in A.
    clamped : "first", "none" or a sequence of node indices.
    """
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"length = {length}; must be > 0")
    if int(n_elements) < 1:
        raise ValueError(f"n_elements = {n_elements}; must be >= 1")
    d = np.asarray(direction, float)
    if np.linalg.norm(d) == 0:
        raise ValueError("direction must be non-zero")
    d = d / np.linalg.norm(d)
    n = int(n_elements)
    s = np.linspace(0.0, length, 2 * n + 1)
    nodes = np.asarray(origin, float) + s[:, None] * d
    elements = np.array([[2 * e, 2 * e + 1, 2 * e + 2] for e in range(n)])
    if isinstance(clamped, str):
        if clamped not in ("first", "none"):
            raise ValueError(f"clamped = {clamped!r}; valid: 'first', 'none' or node indices")
        cl: tuple = (0,) if clamped == "first" else ()
    else:
        cl = tuple(clamped)
    return Beam(nodes, elements, stiffness, mass, orientation, (), cl)
