"""The structural part alone: the beam in vacuum, linearised about a (deformed) equilibrium
by the same route as the flight model — pulse responses of the nonlinear time integrator and
ERA — so its eigenvalues can be checked against :func:`gustenv.structure.modal_analysis`.

For every force input (a node and a direction in G) two Newmark flights of the clamped beam
start from the equilibrium ``state`` under its ``loads`` (held constant: in vacuum, no
aerodynamics) with a one-step dead-force pulse of ``+eps`` and ``-eps``; their central
difference is the input's column of Markov parameters of the discrete-time map (outputs: the
displacements and rotation-vector increments of ``output_nodes``). ERA
(:func:`gustenv.linear.realisation.era`) realises them.

Trapezoidal Newmark (gamma = 1/2, beta = 1/4, no numerical damping) maps a mode of angular
frequency omega to the discrete-time one ``(2 / dt) atan(omega dt / 2)``
(:func:`newmark_frequency`, docs/verification.md item 9), undamped: that is what the
identified eigenvalues are compared with.
"""

from __future__ import annotations

import numpy as np

from gustenv.linear.realisation import Realisation, era

__all__ = ["trim_structure", "vacuum_pulse_responses", "vacuum_modes", "newmark_frequency"]


def trim_structure(trim_result):
    """The trim's structural equilibrium in frame A: ``(beam clamped at the reference node,
    state, Loads)`` with the trimmed aerodynamic station loads as dead loads and gravity in A
    (the static problem :func:`gustenv.sim.trim` solves; the clamp carries the net force)."""
    from gustenv.sim.trim import gravity_A
    from gustenv.structure import Loads

    model, st = trim_result.model, trim_result.state
    beam = model.beam.with_clamped([model.reference_node])
    dead = np.zeros((beam.n_nodes, 6))
    for s in model.surfaces:
        f, mom = trim_result.aero.station_loads(s.name, st.pos[s.nodes])
        np.add.at(dead[:, :3], s.nodes, f)
        np.add.at(dead[:, 3:], s.nodes, mom)
    return beam, st, Loads(dead=dead, gravity=gravity_A(trim_result.alpha,
                                                        trim_result.gravity))


def newmark_frequency(omega, dt: float):
    """Angular frequency [rad/s] at which trapezoidal Newmark at step ``dt`` [s] rings a mode
    of angular frequency ``omega`` [rad/s]: ``(2 / dt) atan(omega dt / 2)``."""
    return 2.0 / dt * np.arctan(0.5 * np.asarray(omega, dtype=float) * dt)


def _outputs(state, base, nodes) -> np.ndarray:
    crv = state.crv()[nodes] - base.crv()[nodes]
    return np.concatenate([(state.pos[nodes] - base.pos[nodes]).ravel(), crv.ravel()])


def vacuum_pulse_responses(beam, state, loads, dt: float, n_steps: int, inputs,
                           output_nodes, eps: float = 1e-2) -> np.ndarray:
    """Markov parameters (n_steps + 1, 6 len(output_nodes), len(inputs)) of the clamped
    ``beam`` in vacuum about the equilibrium ``state`` under ``loads``
    (:class:`~gustenv.structure.Loads`, held); ``inputs`` are (node, direction (3,)) dead
    forces [N], outputs the displacements [m] then rotation-vector increments [rad] of
    ``output_nodes``, per newton of pulse."""
    from gustenv.structure import Loads, NewmarkIntegrator

    if not beam.clamped:
        raise ValueError("the beam must have a clamped node (with_clamped)")
    if int(n_steps) != n_steps or n_steps < 4:
        raise ValueError(f"n_steps must be an integer >= 4; got {n_steps}")
    if not (np.isfinite(eps) and eps > 0):
        raise ValueError(f"pulse eps must be > 0 N; got {eps}")
    nodes = np.asarray(output_nodes, dtype=int)
    base = loads.resolved(beam)
    Y = np.zeros((n_steps + 1, 6 * nodes.size, len(inputs)))
    for j, (node, direction) in enumerate(inputs):
        runs = []
        for sign in (1.0, -1.0):
            integ = NewmarkIntegrator(beam, dt, state, base, damping=0.0)
            dead = base.dead.copy()
            dead[node, :3] += sign * eps * np.asarray(direction, dtype=float)
            pulse = Loads(dead=dead, follower=base.follower, gravity=base.gravity,
                          distributed_dead=base.distributed_dead,
                          distributed_follower=base.distributed_follower)
            y = [np.zeros(6 * nodes.size)]
            for k in range(n_steps):
                y.append(_outputs(integ.step(pulse if k == 0 else base), state, nodes))
            runs.append(np.array(y))
        Y[:, :, j] = (runs[0] - runs[1]) / (2.0 * eps)
    return Y


def vacuum_modes(Y: np.ndarray, dt: float, order: int | None = None,
                 rtol: float = 1e-8) -> tuple:
    """``(angular frequencies [rad/s] ascending, damping ratios, realisation)`` of ERA on the
    pulse responses ``Y`` (one per conjugate pair, real modes left out)."""
    real: Realisation = era(Y, order=order, rtol=rtol, check_stable=False, dt=dt)
    z = np.linalg.eigvals(real.A).astype(complex)
    s = np.log(z[z.imag > 1e-12]) / dt
    w = np.abs(s)
    order_ = np.argsort(w)
    return w[order_], (-s.real / w)[order_], real
