"""Placing the vortex lattice on the deformed beam — the one structure-to-aero mapping.

A spanwise station of a surface sits on beam node n. Its chordwise vertices are

    r_i = p_n + (xi_i - a) c R_n d0,      xi_i = i / M,  i = 0 (LE) ... M (TE),

with p_n the node position, R_n its rotation (reference triad -> current), d0 the reference
chord direction (LE -> TE), a the elastic-axis chord fraction and c the chord. Vertex
velocities follow rigidly from the node: v_i = v_n + omega_n x (r_i - p_n). Control surfaces
are then deflected about their (deformed) hinge lines by :func:`gustenv.aero.control.deflect_grids`.

Surfaces that share a beam node with the same chord line (the tailplane halves at the fin's
tip, the wings at the centre) share that station's vertices: after the deflections, vertices
placed alike and moved by the same control input (or by none) are made equal again. Each
half's flap turns about its own hinge line, and on a bent tailplane the two hinge lines are
not exactly collinear, so the deflected root vertices would part by ~1e-6 m — and two bound
segments a micrometre apart, just outside the hard vortex core, induce 1e5 m/s on each
other's midpoints.

Everything is in the frame of the given positions (G in flight, A in trim).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Mapping

import numpy as np
from numba import njit

from gustenv.aero import Lattice
from gustenv.aero.control import apply_controls, deflect_grids, deflection_pair

__all__ = ["place_lattice", "lattice_grids", "control_signs"]


@dataclass(frozen=True, eq=False)
class _Plan:
    """Every lattice vertex of a model as (station, chord offset), stacked over surfaces."""

    station_nodes: np.ndarray      # (S,) beam node of each spanwise station
    chord_dirs: np.ndarray         # (S, 3) reference LE -> TE direction per station
    vertex_station: np.ndarray     # (V,) station of each vertex, surface-major, chord-major
    vertex_offset: np.ndarray      # (V, 1) signed distance from the beam along the chord [m]
    slices: tuple                  # per surface: (name, slice into V, (M+1, N+1, 3))
    layout: tuple                  # per surface: (name, (M+1, N+1)), for Lattice.from_stacked
    shared: np.ndarray             # (2, k) vertex pairs (copy, first) on a shared station


_PLANS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _plan(model) -> _Plan:
    plan = _PLANS.get(model)
    if plan is None:
        nodes, dirs, vst, off, slices = [], [], [], [], []
        s0 = v0 = 0
        for s in model.surfaces:
            ns = s.nodes.size
            xi = (np.arange(s.m + 1) / s.m - s.elastic_axis) * s.chord          # (M+1,)
            vst.append(np.broadcast_to(s0 + np.arange(ns), (s.m + 1, ns)).ravel())
            off.append(np.repeat(xi, ns))
            nodes.append(s.nodes)
            dirs.append(np.broadcast_to(s.chord_direction, (ns, 3)))
            nv = (s.m + 1) * ns
            slices.append((s.name, slice(v0, v0 + nv), (s.m + 1, ns, 3)))
            s0, v0 = s0 + ns, v0 + nv
        nodes, dirs, vst, off = (np.concatenate(x) for x in (nodes, dirs, vst, off))
        plan = _Plan(nodes, dirs, vst, off[:, None], tuple(slices),
                     tuple((name, shape[:2]) for name, _, shape in slices),
                     _shared_vertices(nodes, dirs, vst, off, _vertex_controls(model)))
        _PLANS[model] = plan
    return plan


def _vertex_controls(model) -> list:
    """The control input moving each vertex ("" for none), in the plan's vertex order."""
    out = []
    for s in model.surfaces:
        names = np.full((s.m + 1, s.nodes.size), "", dtype=object)
        for name, flap in model.controls:
            if flap.surface != s.name:
                continue
            c0, c1 = (0, s.nodes.size - 1) if flap.columns is None else flap.columns
            r0 = 0 if flap.all_moving else flap.hinge_row + 1
            names[r0:, c0:c1 + 1] = name
        out.extend(names.ravel().tolist())
    return out


def _shared_vertices(station_nodes, chord_dirs, vertex_station, vertex_offset,
                     controls) -> np.ndarray:
    """(2, k) pairs (copy, first) of vertices placed identically — same node, chord
    direction and chord offset (to 1e-12) — on different stations and moved by the same
    control input ``controls[v]`` (or by none)."""
    first = {}
    pairs = []
    dirs = np.round(chord_dirs, 12) + 0.0          # + 0.0: -0.0 and 0.0 alike
    offs = np.round(vertex_offset, 12) + 0.0
    for v, s in enumerate(vertex_station):
        key = (int(station_nodes[s]), *dirs[s].tolist(), float(offs[v]), controls[v])
        if key in first:
            pairs.append((v, first[key]))
        else:
            first[key] = v
    return np.array(pairs, dtype=np.int64).reshape(-1, 2).T.copy()


def place_lattice(model, pos, rotmats, vel=None, omega=None,
                  deflections: Mapping[str, float | tuple] | None = None) -> Lattice:
    """The lattice of ``model`` on a beam state.

    Parameters
    ----------
    model : CoupledModel
    pos : (n_nodes, 3)
        Node positions [m].
    rotmats : (n_nodes, 3, 3)
        Nodal rotation matrices (reference triad -> current).
    vel, omega : (n_nodes, 3), optional
        Node velocities [m/s] and spatial angular velocities [rad/s] (zero if omitted).
    deflections : mapping control name -> delta [rad] or (delta, rate [rad/s])
        Aircraft convention (trailing edge down positive; rudder trailing edge to +y_A).
    """
    plan = _plan(model)
    verts, vels = _stacked(plan, pos, rotmats, vel, omega)
    if deflections:
        deflect_grids(_views(plan, verts, vels), [flap for _, flap in model.controls],
                      _uvlm_deflections(model, deflections))
        copy, first = plan.shared
        verts[copy] = verts[first]
        vels[copy] = vels[first]
    return Lattice.from_stacked(plan.layout, verts, vels)


def lattice_grids(model, pos, rotmats, vel=None, omega=None) -> dict:
    """Undeflected vertex and velocity grids, surface name -> ((M+1, N+1, 3), (M+1, N+1, 3)),
    of ``model`` on a beam state (arguments as :func:`place_lattice`); one vectorised pass
    over all surfaces."""
    plan = _plan(model)
    return _views(plan, *_stacked(plan, pos, rotmats, vel, omega))


def _stacked(plan, pos, rotmats, vel, omega):
    """All vertices and their velocities, (V, 3) each, surface after surface, row-major."""
    z = np.zeros((pos.shape[0], 3))
    return _place(plan.station_nodes, plan.chord_dirs, plan.vertex_station,
                  plan.vertex_offset[:, 0], _readonly(pos), _readonly(rotmats),
                  _readonly(z if vel is None else vel), _readonly(z if omega is None else omega))


def _readonly(a) -> np.ndarray:
    """A read-only C-contiguous float64 view (a copy only where needed): whether the caller's
    array is writable or not, numba sees one type and compiles one specialisation."""
    v = np.ascontiguousarray(a, dtype=np.float64).view()
    v.setflags(write=False)
    return v


@njit(cache=True)
def _place(station_nodes, chord_dirs, vertex_station, vertex_offset, pos, rotmats, vel, omega):
    """r = p_n + xi R_n d0 and v = v_n + omega_n x (r - p_n) for every vertex (module doc)."""
    nv = vertex_station.shape[0]
    verts = np.empty((nv, 3))
    vels = np.empty((nv, 3))
    for v in range(nv):
        s = vertex_station[v]
        n = station_nodes[s]
        xi = vertex_offset[v]
        a0 = xi * (rotmats[n, 0, 0] * chord_dirs[s, 0] + rotmats[n, 0, 1] * chord_dirs[s, 1]
                   + rotmats[n, 0, 2] * chord_dirs[s, 2])
        a1 = xi * (rotmats[n, 1, 0] * chord_dirs[s, 0] + rotmats[n, 1, 1] * chord_dirs[s, 1]
                   + rotmats[n, 1, 2] * chord_dirs[s, 2])
        a2 = xi * (rotmats[n, 2, 0] * chord_dirs[s, 0] + rotmats[n, 2, 1] * chord_dirs[s, 1]
                   + rotmats[n, 2, 2] * chord_dirs[s, 2])
        verts[v, 0] = pos[n, 0] + a0
        verts[v, 1] = pos[n, 1] + a1
        verts[v, 2] = pos[n, 2] + a2
        vels[v, 0] = vel[n, 0] + omega[n, 1] * a2 - omega[n, 2] * a1
        vels[v, 1] = vel[n, 1] + omega[n, 2] * a0 - omega[n, 0] * a2
        vels[v, 2] = vel[n, 2] + omega[n, 0] * a1 - omega[n, 1] * a0
    return verts, vels


def _views(plan, verts, vels) -> dict:
    """Per-surface (M+1, N+1, 3) views of the stacked arrays (writable: deflections write
    through)."""
    return {name: (verts[sl].reshape(shape), vels[sl].reshape(shape))
            for name, sl, shape in plan.slices}


def _uvlm_deflections(model, deflections):
    """Aircraft-convention deflections per input -> UVLM deflections per flap."""
    known = set(model.control_names)
    unknown = set(deflections) - known
    if unknown:
        raise ValueError(f"unknown control(s) {sorted(unknown)}; this aircraft has "
                         f"{sorted(known)}")
    out = {}
    for name, flap in model.controls:
        if name in deflections:
            delta, rate = deflection_pair(deflections[name])
            sgn = model.control_sign[flap.name]
            out[flap.name] = (sgn * delta, sgn * rate)
    return out


def control_signs(model) -> dict:
    """+1/-1 per (surface, control) so that a positive aircraft deflection moves the trailing
    edge down (-z_A) on a horizontal surface and toward +y_A on a vertical one."""
    d = model.beam.nodes
    q = np.tile(np.eye(3), (d.shape[0], 1, 1))
    base = place_lattice(model, d, q)
    signs = {}
    for _, c in model.controls:
        k = base.names.index(c.surface)
        s0 = base.surfaces[k]
        moved = apply_controls(base, [c], {c.name: 0.1}).surfaces[k]
        dte = (moved.vertices[-1] - s0.vertices[-1]).sum(axis=0)
        span = s0.vertices[0, -1] - s0.vertices[0, 0]
        chord = s0.vertices[-1, 0] - s0.vertices[0, 0]
        normal = np.cross(chord, span)
        horizontal = abs(normal[2]) >= abs(normal[1])
        want = -dte[2] if horizontal else dte[1]
        signs[c.name] = 1.0 if want > 0 else -1.0
    return signs
