"""The coupled model: an :class:`~gustenv.aircraft.Aircraft` turned into solver objects.

:func:`build_model` makes the structural :class:`~gustenv.structure.Beam` from the aircraft's
discretisation and records, for every lifting surface, which beam nodes carry its spanwise
stations and the reference chord direction at each — everything :mod:`gustenv.sim.placement`
needs to put the vortex lattice on the deformed beam. The spanwise panel grid coincides with
the beam nodes (two panels per 3-node element), as in the seed paper.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gustenv.aero import control as aero_control
from gustenv.aircraft import Aircraft, hale
from gustenv.structure import Beam, LumpedMass, section_mass, section_stiffness

__all__ = ["SurfaceMap", "CoupledModel", "build_model"]


@dataclass(frozen=True, eq=False)
class SurfaceMap:
    """How one lifting surface sits on the beam.

    Attributes
    ----------
    name : str
    nodes : (N+1,) int
        Beam node of each spanwise station, root to tip.
    chord_direction : (N+1, 3)
        Unit vector from leading to trailing edge at each station in the reference
        (undeformed) state, frame A (= -y of the material frame B).
    chord : float
        [m]
    elastic_axis : float
        Chord fraction of the beam aft of the leading edge.
    m : int
        Chordwise panels.
    """

    name: str
    nodes: np.ndarray
    chord_direction: np.ndarray
    chord: float
    elastic_axis: float
    m: int


@dataclass(frozen=True, eq=False)
class CoupledModel:
    """Solver-ready aircraft: beam, surface maps and control surfaces.

    Attributes
    ----------
    aircraft : Aircraft
    beam : Beam
        Free (no clamped node); clamp the reference node for trim.
    surfaces : tuple of SurfaceMap
    controls : tuple of (input name, gustenv.aero.control.FlapStrip)
        Every flap with the aircraft control input driving it (both elevator halves are
        driven by ``"elevator"``); the UVLM flap is named ``"<input>@<surface>"``.
    control_sign : dict flap name -> +1 or -1
        Factor turning the aircraft convention (trailing edge down / rudder trailing edge to
        +y_A positive) into the UVLM's hinge-tangent convention.
    reference_node : int
        The node carrying frame A (wing root on the elastic axis).
    root_elements : (right, left)
        First element of each wing member: root loads are its section loads at the root.
    thrust_node : int
    """

    aircraft: Aircraft
    beam: Beam
    surfaces: tuple
    controls: tuple
    control_sign: dict
    reference_node: int
    root_elements: tuple
    thrust_node: int

    @property
    def control_names(self) -> tuple:
        return self.aircraft.control_names

    def control_limits(self) -> dict:
        """name -> (max |deflection| [rad], max rate [rad/s])."""
        out = {}
        for s in self.aircraft.surfaces:
            for c in s.controls:
                out[c.name] = (np.deg2rad(c.max_deflection_deg), np.deg2rad(c.max_rate_deg))
        return out


def _beam(aircraft: Aircraft, d) -> Beam:
    stiff = np.array([section_stiffness(*k) for k in d.stiffness_diagonal])
    mass = np.array([section_mass(md[0], md[3:]) for md in d.mass_diagonal])
    lumped = tuple(LumpedMass(int(n), p.mass, np.asarray(p.inertia, dtype=float),
                              np.asarray(p.position) - d.nodes[n])
                   for n, p in zip(d.point_mass_nodes, aircraft.point_masses))
    return Beam(d.nodes, d.elements, stiff, mass, d.orientation, lumped, ())


def build_model(aircraft: Aircraft | str = "flexible") -> CoupledModel:
    """Build the coupled model of an aircraft (or of a HALE preset by name)."""
    if isinstance(aircraft, str):
        aircraft = hale(aircraft)
    if not isinstance(aircraft, Aircraft):
        raise ValueError(f"aircraft must be a gustenv.aircraft.Aircraft or a HALE preset name; "
                         f"got {type(aircraft).__name__}")
    d = aircraft.discretise()
    beam = _beam(aircraft, d)
    triads = beam.reference_triads()                     # (n_elem, 3, 3, 3)
    member_index = {m.name: i for i, m in enumerate(aircraft.members)}
    surfaces, controls = [], []
    for s in aircraft.surfaces:
        mi = member_index[s.member]
        elems = np.flatnonzero(d.element_member == mi)
        chain = d.member_nodes[s.member]
        if s.panels_per_element != 2:
            raise ValueError(f"surface {s.name!r}: the coupled model needs 2 spanwise panels per "
                             f"element (stations on the beam nodes); got {s.panels_per_element}")
        dirs = np.empty((chain.size, 3))
        for j in range(chain.size):
            e = min(j // 2, elems.size - 1)
            dirs[j] = -triads[elems[e], j - 2 * e, :, 1]
        surfaces.append(SurfaceMap(s.name, chain, dirs, s.chord, s.elastic_axis,
                                   s.chordwise_panels))
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(d.nodes[chain], axis=0),
                                                              axis=1))])
        for c in s.controls:
            j0 = int(np.argmin(abs(arc - c.span[0])))
            j1 = int(np.argmin(abs(arc - c.span[1])))
            if abs(arc[j0] - c.span[0]) > 1e-6 or abs(arc[j1] - c.span[1]) > 1e-6:
                raise ValueError(f"control {c.name!r} on {s.name!r}: span {c.span} m does not "
                                 f"start and end on beam nodes (stations at {arc.round(4)} m)")
            hinge_row = int(round(c.hinge * s.chordwise_panels))
            controls.append((c.name, aero_control.FlapStrip(f"{c.name}@{s.name}", s.name,
                                                            hinge_row, (j0, j1))))
    roots = tuple(int(np.flatnonzero(d.element_member == member_index[r])[0])
                  for r in aircraft.root_members)
    ref = int(np.argmin(np.linalg.norm(d.nodes, axis=1)))
    thrust = int(np.argmin(np.linalg.norm(d.nodes - np.array(aircraft.thrust_point), axis=1)))
    model = CoupledModel(aircraft, beam, tuple(surfaces), tuple(controls), {}, ref, roots, thrust)
    from gustenv.sim.placement import control_signs

    object.__setattr__(model, "control_sign", control_signs(model))
    return model
