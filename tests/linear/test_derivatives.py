"""The structural part of the linearisation at the trim: the beam's analytic tangent
(``gustenv.structure.assembly.Assembler.evaluate``, the kernels of
``gustenv.structure._tangent``) at the trimmed, deformed state of the small HALE under its
trim loads, against central finite differences and the complex step of the nonlinear
residual (docs/verification.md item 40)."""

import numpy as np
import pytest
from scipy.differentiate import jacobian

from gustenv.linear.structural import trim_structure
from gustenv.structure import _kernels as K
from gustenv.structure.assembly import Assembler

from linear_helpers import DT


@pytest.mark.parametrize("kind", ["static", "newmark"])
def test_beam_tangent_at_trim_matches_finite_differences(small_trim, kind):
    """At the trimmed state in frame A (reference node clamped; the trim's aerodynamic station
    loads as dead loads and gravity, ``trim_structure``): the analytic tangent of the static residual
    (elastic + external: the stiffness ``modal_analysis`` uses) and of the Newmark step's
    residual (+ inertia, dt = 0.1 s) equals the central finite difference of the residual,
    h = 1e-6, within 1e-6 of its largest entry (the O(h^2) truncation and the round-off
    ~1e-10 / h of the residual's scale), and the complex-step tangent (exact to round-off)
    within 1e-9; the static residual itself vanishes there (the trim's structural
    equilibrium)."""
    beam, state, loads = trim_structure(small_trim)
    loads = loads.resolved(beam)
    asm = Assembler(beam, beam.clamped)
    flags = K.STIFF | K.EXTERNAL | ((K.INERTIA | K.DYNAMIC) if kind == "newmark" else 0)
    kw = dict(dt=DT, beta=0.25, gamma=0.5,
              prescribed_state=(state.pos, state.quat) + (np.zeros((beam.n_nodes, 3)),) * 4)
    inc = np.zeros(beam.n_dof)
    r0, J = asm.evaluate(state, inc, loads, flags, **kw)
    J = J.toarray()
    _, Jcs = asm.evaluate(state, inc, loads, flags, reference=True, **kw)

    def residual(x):              # free increments (n_free, ...) -> free residual (n_free, ...)
        cols = np.asarray(x).reshape(asm.n_free, -1)
        out = []
        for c in cols.T:
            full = inc.copy()
            full[asm.free_dofs] = c
            out.append(asm.evaluate(state, full, loads, flags, want_jac=False, **kw)[0][asm.free])
        return np.stack(out, axis=-1).reshape(np.shape(x))

    # central difference, step 1e-6 (order 2, one iteration: no Richardson extrapolation)
    Jfd = jacobian(residual, np.zeros(asm.n_free), order=2, maxiter=1, initial_step=1e-6).df
    scale = np.abs(J).max()
    assert np.abs(loads.dead).max() > 10.0            # N: a loaded, deformed state
    if kind == "static":            # the trim is an equilibrium of the static residual
        assert np.abs(r0[asm.free]).max() < 1e-6 * np.abs(loads.dead).max()
    assert np.abs(J - Jfd).max() < 1e-6 * scale
    assert np.abs(J - Jcs.toarray()).max() < 1e-9 * scale
