"""Patil–Hodges–Cesnik wing flutter in the coupled solver (docs/verification.md item 17)."""

import numpy as np
import pytest

from gustenv.aircraft import patil_wing
from gustenv.analysis import growth_rate
from gustenv.sim import Simulation, build_model
from gustenv.wind import UniformWind, one_minus_cosine_gust


def tip_twist_response(U, duration=1.6, elements=8, m=8, wake_rows=80):
    """Tip twist (z of the tip chord direction) after a small convected 1 - cos gust, clamped
    wing at alpha = 0, rho = 0.0889, no gravity, dt = c / (M U)."""
    model = build_model(patil_wing(elements, m))
    dt = 1.0 / (m * U)
    wind = UniformWind((U, 0, 0)) + one_minus_cosine_gust(1.0, 1.0, -0.5,
                                                           convection_velocity=(U, 0, 0))
    sim = Simulation(model, wind=wind, dt=dt, rho=0.0889, gravity=0.0, clamped=True,
                     position=(0, 0, 0), wake_panels=wake_rows, damping=0.0)
    tip = model.surfaces[0].nodes[-1]
    d0 = model.surfaces[0].chord_direction[-1]
    n = int(duration / dt)
    twist = np.empty(n)
    for i in range(n):
        sim.step()
        twist[i] = (sim.state.rotmats()[tip] @ d0)[2]
    return dt * np.arange(1, n + 1), twist


@pytest.mark.slow
def test_patil_wing_flutter_speed():
    """docs/verification.md item 17: strip theory gives U_F = 32.21 m/s, omega_F = 22.61 rad/s; a 3D
    UVLM sits 0 to +10 % above. The flutter mode (band 2-8 Hz) must decay at 32.2 m/s and grow
    at 36 m/s, oscillating within 10 % of omega_F (measured 20.9 rad/s at 36 m/s from zero
    crossings). The 1.6 s records bracket but do not locate U_F: fits over 4 s records at FSI
    1e-6 put this discretisation's crossing (M = 8, 16 spanwise panels, 80 wake rows) at
    32.05 m/s (item 43), where 32.2 m/s is within the fits' spread of neutral."""
    t, x = tip_twist_response(32.2)
    s_lo, w_lo = growth_rate(t, x, (2.0, 8.0), t_start=0.4)
    t, x = tip_twist_response(36.0)
    s_hi, w_hi = growth_rate(t, x, (2.0, 8.0), t_start=0.4)
    assert s_lo < 0 < s_hi, (s_lo, s_hi)
    assert w_hi == pytest.approx(22.61, rel=0.10)
