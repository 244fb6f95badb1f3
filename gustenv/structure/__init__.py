"""Geometrically-exact nonlinear beam (GEBT): data, statics, section loads, modes, dynamics.

Quadratic 3-node elements, nodal positions and rotations (unit quaternions, CRV increments),
objective interpolation of rotations, exact consistent tangents (analytic, checked against
complex step), numba kernels.

Quick start (a cantilever with a tip load)::

    import numpy as np
    from gustenv.structure import Loads, section_mass, section_stiffness, solve_static, straight_beam

    beam = straight_beam(1.0, 10, section_stiffness(1e7, 1e7, 1e7, 1e2, 1e2, 1e2),
                         section_mass(1.0, [1.0, 0.5, 0.5]))       # clamped at node 0
    tip = np.zeros((beam.n_nodes, 6)); tip[-1, 2] = 1e-2          # 0.01 N up at the tip
    sol = solve_static(beam, Loads(dead=tip))
    sol.state.pos[-1, 2]                                          # ~ P L^3 / (3 EI)

Modules: ``beam`` (data), ``rotations`` (quaternion/CRV algebra), ``_tangent`` (numba
residual and analytic tangent, real arithmetic: the solvers' kernels), ``_kernels``/``_fastmath``
(complex-step element kernels: the reference, and the strain/load helpers), ``assembly`` (states, loads, sparse/banded assembly), ``statics``,
``loads`` (section loads in B), ``modal``, ``dynamics`` (Newmark, free flight),
``invariants`` (energy, momenta).
"""

from gustenv.structure.assembly import BeamState, Loads, reference_state
from gustenv.structure.beam import Beam, LumpedMass, section_mass, section_stiffness, straight_beam
from gustenv.structure.dynamics import FrameMotion, NewmarkIntegrator, initial_state
from gustenv.structure.invariants import (
    angular_momentum, kinetic_energy, linear_momentum, strain_energy,
)
from gustenv.structure.loads import element_end_loads, gauss_section_loads
from gustenv.structure.modal import ModalResult, modal_analysis
from gustenv.structure.statics import StaticSolution, solve_static

__all__ = [
    "Beam", "LumpedMass", "section_stiffness", "section_mass", "straight_beam",
    "BeamState", "Loads", "reference_state",
    "StaticSolution", "solve_static",
    "element_end_loads", "gauss_section_loads",
    "ModalResult", "modal_analysis",
    "FrameMotion", "NewmarkIntegrator", "initial_state",
    "kinetic_energy", "strain_energy", "linear_momentum", "angular_momentum",
]
