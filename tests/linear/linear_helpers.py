"""Shared settings and winds of the linear-model tests."""

import numpy as np

from gustenv.wind import WindField

#: Discretisation of the small HALE (3 + 1 elements per semi-wing, one element elsewhere).
SMALL = dict(wing_elements=(3, 1), fuselage_elements=1, fin_elements=1, tail_elements=1)

#: Time step of the small-model tests [s]: 0.1 s keeps the 20 s pulse responses (the
#: phugoid's period is ~18 s) at 200 steps per flight.
DT = 0.1

#: linearise() options of the small model: the env's controls and the vertical gust at three
#: spanwise stations (the default five would add four flights); a tighter truncation bound than the default 5e-3 (chosen
#: for the flexible HALE): at 5e-3 the small model's antisymmetric-gust error is 6.7 %,
#: at 1e-4 1.2 % (tests/linear/test_spanwise.py).
SMALL_LINEAR = dict(dt=DT, duration=20.0, rtol=1e-4, gust_stations=3,
                    inputs=("elevator", "aileron_left", "aileron_right", "gust_up"))


class RollingGust(WindField):
    """A frozen vertical 1 - cos gust of length ``length`` [m] starting at x = ``x0`` (met
    flying along -x), linear across the span: ``w = amplitude * y / semispan`` (clipped to
    +-amplitude), so the two wings meet opposite gusts."""

    def __init__(self, amplitude, length, x0, semispan):
        self.amplitude, self.length, self.x0, self.semispan = amplitude, length, x0, semispan

    def velocity(self, points, t=0.0):
        p = np.atleast_2d(np.asarray(points, dtype=float))
        s = self.x0 - p[:, 0]
        shape = np.where((s > 0) & (s < self.length),
                         0.5 * (1 - np.cos(2 * np.pi * s / self.length)), 0.0)
        out = np.zeros((p.shape[0], 3))
        out[:, 2] = self.amplitude * shape * np.clip(p[:, 1] / self.semispan, -1.0, 1.0)
        return out
