"""Root loads and other structural outputs of the coupled model.

Root loads (DESIGN.md): internal moments of each wing's root element in its material frame B:
torsion M_x, out-of-plane bending (OOP) M_y, in-plane bending (IP) M_z [N m], taken as the
section loads at the middle of the root element (the mean of its two Gauss-point values,
which are frame-independent); the moment at the root node itself is ~14 % larger in OOP. The
right wing is the reference; the left wing's B frame is its mirror image (x_B outboard, y_B
forward, so z_B points down), and its torsion and OOP are reported with the sign flipped so
that a symmetric flight gives equal values on both wings.

SHARPy's reported element loads (xbeam ``cbeam3_loads``, used by its BeamLoads
post-processor) are a different quantity: the curvature at the element centre from the
*total* rotation vectors of the nodal triads written in SHARPy's A frame,
``K = T(psi_mid) (psi_last - psi_first) / L0``, times the stiffness. Torsion and OOP agree
with ours to ~0.5 %, but that formula's in-plane value depends on the frame the rotation
vectors are written in and grows with the out-of-plane bending: on the trimmed SHARPy HALE it
is +486 N m (SHARPy +492) where the frame-independent in-plane moment is +93 N m.
:func:`sharpy_element_loads` reproduces it, for cross-checking against SHARPy only.
"""

from __future__ import annotations

import numpy as np

from gustenv.structure import BeamState, gauss_section_loads
from gustenv.structure.rotations import (crv_from_rotmat, quat_mul, rotmat, rotmat_from_crv,
                                         tangent_crv)

__all__ = ["root_moments", "sharpy_element_loads", "MIRROR", "SHARPY_A"]

MIRROR = np.array([[1.0, 1.0, 1.0], [-1.0, -1.0, 1.0]])
"""Sign applied to (torsion, OOP, IP) of the (right, left) wing."""


def root_moments(model, state: BeamState) -> np.ndarray:
    """(torsion, OOP, IP) root moments [N m] of the (right, left) wings, shape (2, 3)
    (one row for a single-wing model)."""
    g = gauss_section_loads(model.beam, state, model.root_elements)
    out = g[:, :, 3:].mean(axis=1)
    return out * MIRROR[: len(out)]


SHARPY_A = np.diag([-1.0, -1.0, 1.0])
"""Our frame A (x forward, y left, z up) -> SHARPy's A (x aft, y right, z up)."""


def sharpy_element_loads(model, state: BeamState, element: int) -> np.ndarray:
    """SHARPy's reported loads of one element, ``[N_x, N_y, N_z, M_x, M_y, M_z]`` in B [N, N m].

    Reproduces xbeam's ``cbeam3_kmat_loads`` at the element centre (the values SHARPy's
    BeamLoads post-processor writes): strains from the nodal positions and from the total
    rotation vectors of the nodal triads in SHARPy's A frame, interpolated at xi = 0, with
    no reference curvature removed. ``state`` must be in our frame A (a trim state). Only
    for comparison with SHARPy's numbers: the in-plane moment it gives is not a physical
    load (see the module docstring); use :func:`root_moments` otherwise.
    """
    beam = model.beam
    e = int(element)
    if not 0 <= e < beam.n_elements:
        raise ValueError(f"element = {element}; valid 0..{beam.n_elements - 1}")
    idx = beam.elements[e]
    psi = np.array([crv_from_rotmat(SHARPY_A @ rotmat(quat_mul(state.quat[i], beam._q0[e, j])))
                    for j, i in enumerate(idx)])
    psi0 = np.array([crv_from_rotmat(SHARPY_A @ rotmat(beam._q0[e, j])) for j in range(3)])
    x = state.pos[idx] @ SHARPY_A.T
    x0 = beam.nodes[idx] @ SHARPY_A.T
    dn = np.array([-0.5, 0.0, 0.5])          # d(shape)/d(xi) of the 3-node element at xi = 0
    jac = float(np.linalg.norm(dn @ x0))
    gamma = (rotmat_from_crv(psi[1]).T @ (dn @ x) - rotmat_from_crv(psi0[1]).T @ (dn @ x0)) / jac
    kappa = tangent_crv(psi[1]) @ (dn @ psi) / jac
    return beam.stiffness[e] @ np.concatenate([gamma, kappa])
