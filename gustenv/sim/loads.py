"""Root loads and other structural outputs of the coupled model.

Root loads (DESIGN.md): internal moments of each wing's root element in its material frame B:
torsion M_x, out-of-plane bending (OOP) M_y, in-plane bending (IP) M_z [N m]. As in SHARPy's
per-element beam loads, they are the section loads at the middle of the root element (the
mean of its two Gauss-point values), which is what SHARPy's trimmed-HALE figures
(OOP -1722, torsion +2.9 N m) refer to; the moment at the root node itself is ~14 % larger
in OOP. The right wing is the reference; the left wing's B frame is its mirror image
(x_B outboard, y_B forward, so z_B points down), and its torsion and OOP are reported with the
sign flipped so that a symmetric flight gives equal values on both wings.
"""

from __future__ import annotations

import numpy as np

from gustenv.structure import BeamState, gauss_section_loads

__all__ = ["root_moments", "MIRROR"]

MIRROR = np.array([[1.0, 1.0, 1.0], [-1.0, -1.0, 1.0]])
"""Sign applied to (torsion, OOP, IP) of the (right, left) wing."""


def root_moments(model, state: BeamState) -> np.ndarray:
    """(torsion, OOP, IP) root moments [N m] of the (right, left) wings, shape (2, 3)
    (one row for a single-wing model)."""
    g = gauss_section_loads(model.beam, state, model.root_elements)
    out = g[:, :, 3:].mean(axis=1)
    return out * MIRROR[: len(out)]
