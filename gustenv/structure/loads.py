"""Internal section loads of a beam in the element material frames B.

Sign convention: the section force ``N`` and moment ``M`` at a cross-section are the loads
that the part of the beam beyond the section (larger arc length along the element's x_B)
exerts on the part before it, in B components; they equal ``C [Gamma; K]``. Hence a wing
bent upward has ``M_y < 0`` and ``M_x`` is the torsion (DESIGN.md root-load convention:
torsion = M_x, out-of-plane = M_y, in-plane = M_z).

Two evaluations are given:

* :func:`gauss_section_loads` -- from the constitutive law at the 2 stiffness Gauss points of
  each element (the most accurate interior values);
* :func:`element_end_loads` -- at an element's first and last node from the element's nodal
  balance (internal, inertia and distributed-load contributions of that element; moments about
  the node). These are in exact equilibrium with everything beyond the cut, which is what root
  loads need: at a clamped root they equal the support reaction.
"""

from __future__ import annotations

import numpy as np

from gustenv.structure import _kernels as K
from gustenv.structure._tangent import gauss_strains
from gustenv.structure.assembly import BeamState, Loads
from gustenv.structure.beam import Beam
from gustenv.structure.rotations import quat_mul, rotmat

__all__ = ["gauss_section_loads", "element_end_loads", "gauss_points"]


def gauss_points(beam: Beam, state: BeamState) -> np.ndarray:
    """Positions of the 2 stiffness Gauss points of each element [m], (n_elem, 2, 3)."""
    out = np.zeros((beam.n_elements, 2, 3))
    for g, xi in enumerate(K.GK):
        n, _ = K.shape(xi)
        out[:, g] = np.einsum("j,ejk->ek", n, state.pos[beam.elements])
    return out


def gauss_section_loads(beam: Beam, state: BeamState, elements=None) -> np.ndarray:
    """Section loads ``[N_x, N_y, N_z, M_x, M_y, M_z]`` in B at the stiffness Gauss points.

    Parameters
    ----------
    elements : sequence of int, optional
        Only these elements (default all), in this order.

    Returns
    -------
    (n_elem, 2, 6) array [N, N m] (n_elem = len(elements) if given).
    """
    idx = np.arange(beam.n_elements) if elements is None else \
        np.array([int(e) for e in elements], dtype=np.int64)
    eps = raw_gauss_strains(beam, state, idx) - beam._eps0[idx]
    return np.einsum("egj,eij->egi", eps, beam.stiffness[idx])


def raw_gauss_strains(beam: Beam, state: BeamState, elements: np.ndarray) -> np.ndarray:
    """Raw strain measures ``[Lambda^T x', T(phi) phi']`` in B at the 2 stiffness Gauss points
    of ``elements`` (int array), (n, 2, 6) [-, 1/m] (``beam._eps0`` not removed)."""
    el = beam.elements[elements]
    # fresh C-contiguous float64 arrays: one numba specialisation for every caller
    return gauss_strains(np.asarray(state.pos, dtype=float)[el],
                         np.asarray(state.quat, dtype=float)[el], beam._q0[elements],
                         beam._jk[elements])


def element_end_loads(beam: Beam, state: BeamState, loads: Loads | None = None,
                      inertia: bool = False) -> np.ndarray:
    """Section loads in B at each element's first and last node, from the element balance.

    Parameters
    ----------
    beam, state
        The beam and its (equilibrium or dynamic) state.
    loads : Loads, optional
        Distributed loads and gravity acting on the elements (nodal loads act at the nodes,
        not inside an element, and do not enter).
    inertia : bool
        Include the element inertia forces of the state's velocities/accelerations (dynamics).

    Returns
    -------
    (n_elem, 2, 6) array: ``[:, 0]`` at the first node, ``[:, 1]`` at the last node,
    ``[N_x, N_y, N_z, M_x, M_y, M_z]`` in that node's material frame B [N, N m], moments
    about the node.
    """
    lo = (loads or Loads()).resolved(beam)
    mode = K.STIFF | K.EXTERNAL | (K.INERTIA if inertia else 0)
    c = lambda a: np.ascontiguousarray(a, dtype=complex)  # noqa: E731
    vec = K.element_vectors(c(state.pos), c(state.quat), c(state.vel), c(state.acc),
                            c(state.omega_spatial()), c(state.alpha_spatial()), beam.elements,
                            beam._q0, beam._jk, beam._eps0, beam.stiffness, beam._jm,
                            beam._sec_m, beam._sec_c, beam._sec_j, lo.gravity,
                            lo.distributed_dead, lo.distributed_follower, mode)
    out = np.zeros((beam.n_elements, 2, 6))
    for e in range(beam.n_elements):
        for k, (j, sign) in enumerate(((0, -1.0), (2, 1.0))):
            i = beam.elements[e, j]
            lam = rotmat(quat_mul(state.quat[i], beam._q0[e, j]))
            out[e, k, :3] = sign * lam.T @ vec[e, 6 * j:6 * j + 3]
            out[e, k, 3:] = sign * lam.T @ vec[e, 6 * j + 3:6 * j + 6]
    return out
