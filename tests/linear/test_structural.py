"""The beam alone in vacuum at the trimmed, deformed state, linearised by the flight model's
route (pulse responses of the nonlinear Newmark integrator + ERA,
``gustenv.linear.structural``), against ``gustenv.structure.modal_analysis`` of the same
beam, state and loads (docs/verification.md item 41)."""

import numpy as np

from gustenv.linear.structural import (newmark_frequency, trim_structure,
                                       vacuum_modes, vacuum_pulse_responses)
from gustenv.structure import modal_analysis


def test_vacuum_eigenvalues_match_modal_analysis(small_model, small_trim):
    """Small HALE clamped at the reference node, in vacuum, pre-stressed by its trim loads
    (dead aerodynamic station loads and gravity; the trim state is their equilibrium): ERA
    (order 30) on 12 s of right-tip force pulses (vertical and fore-aft) at dt = 0.02 s finds
    the three lowest wing modes of ``modal_analysis`` (0.61, 2.16, 3.71 Hz; each doubled,
    the clamp decoupling the wings) at the discrete-time frequencies trapezoidal Newmark
    gives them, (2 / dt) atan(omega dt / 2) (item 9), within 0.2 % (measured 0.007 %,
    0.06 %, 0.001 %), and undamped (|damping ratio| < 0.3 %; no numerical damping)."""
    beam, state, loads = trim_structure(small_trim)
    ma = modal_analysis(beam, 6, state=state, loads=loads)
    wings = small_model.surfaces[:2]
    tips = [s.nodes[-1] for s in wings]
    mids = [s.nodes[len(s.nodes) // 2] for s in wings]
    dt = 0.02
    Y = vacuum_pulse_responses(beam, state, loads, dt, 600,
                               [(tips[0], [0.0, 0.0, 1.0]), (tips[0], [1.0, 0.0, 0.0])],
                               tips + mids)
    w, zeta, _ = vacuum_modes(Y, dt, order=30)
    expected = newmark_frequency(ma.frequencies[::2], dt)
    assert np.allclose(ma.frequencies[::2], ma.frequencies[1::2], rtol=1e-6)
    assert np.allclose(ma.frequencies[::2] / (2 * np.pi), [0.608, 2.163, 3.710], rtol=2e-3)
    for we in expected:
        k = np.argmin(np.abs(w - we))
        assert abs(w[k] / we - 1) < 2e-3, (we, w[k])
        assert abs(zeta[k]) < 3e-3
