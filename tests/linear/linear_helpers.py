"""Shared settings of the linear-model tests."""

#: Discretisation of the small HALE (3 + 1 elements per semi-wing, one element elsewhere).
SMALL = dict(wing_elements=(3, 1), fuselage_elements=1, fin_elements=1, tail_elements=1)

#: Time step of the small-model tests [s]: 0.1 s keeps the 20 s pulse responses (the
#: phugoid's period is ~18 s) at 200 steps per flight.
DT = 0.1

#: linearise() options of the small model: the env's controls and the vertical gust.
SMALL_LINEAR = dict(dt=DT, duration=20.0, inputs=("elevator", "aileron_left",
                                                  "aileron_right", "gust_up"))
