"""Placing the vortex lattice on the deformed beam — the one structure-to-aero mapping.

A spanwise station of a surface sits on beam node n. Its chordwise vertices are

    r_i = p_n + (xi_i - a) c R_n d0,      xi_i = i / M,  i = 0 (LE) ... M (TE),

with p_n the node position, R_n its rotation (reference triad -> current), d0 the reference
chord direction (LE -> TE), a the elastic-axis chord fraction and c the chord. Vertex
velocities follow rigidly from the node: v_i = v_n + omega_n x (r_i - p_n). Control surfaces
are then deflected about their (deformed) hinge lines by :func:`gustenv.aero.control.deflect_grids`.
Everything is in the frame of the given positions (G in flight, A in trim).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from gustenv.aero import Lattice
from gustenv.aero.control import apply_controls, deflect_grids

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
        plan = _Plan(np.concatenate(nodes), np.concatenate(dirs), np.concatenate(vst),
                     np.concatenate(off)[:, None], tuple(slices),
                     tuple((name, shape[:2]) for name, _, shape in slices))
        _PLANS[model] = plan
    return plan


def _cross(a, b):
    """Row-wise a x b for (n, 3) arrays (cheaper than np.cross at these sizes)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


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
    return Lattice.from_stacked(plan.layout, verts, vels)


def lattice_grids(model, pos, rotmats, vel=None, omega=None) -> dict:
    """Undeflected vertex and velocity grids, surface name -> ((M+1, N+1, 3), (M+1, N+1, 3)),
    of ``model`` on a beam state (arguments as :func:`place_lattice`); one vectorised pass
    over all surfaces."""
    plan = _plan(model)
    return _views(plan, *_stacked(plan, pos, rotmats, vel, omega))


def _stacked(plan, pos, rotmats, vel, omega):
    """All vertices and their velocities, (V, 3) each, surface after surface, row-major."""
    n = plan.station_nodes
    d = np.einsum("nij,nj->ni", rotmats[n], plan.chord_dirs)                   # (S, 3)
    arm = plan.vertex_offset * d[plan.vertex_station]                          # (V, 3)
    vnode = n[plan.vertex_station]
    verts = pos[vnode] + arm
    if vel is None and omega is None:
        vels = np.zeros_like(verts)
    else:
        vels = np.zeros_like(verts) if vel is None else vel[vnode]
        if omega is not None:
            vels = vels + _cross(omega[vnode], arm)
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
            value = deflections[name]
            delta, rate = (value, 0.0) if np.isscalar(value) else value
            sgn = model.control_sign[flap.name]
            out[flap.name] = (sgn * float(delta), sgn * float(rate))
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
