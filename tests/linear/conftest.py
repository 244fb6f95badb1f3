"""Fixtures of the linear-model tests: the small HALE of the env tests and its linear model,
built once per session into a session cache folder.

The small model (3 + 1 elements per semi-wing, one element elsewhere, 4 wake rows) has the
same physics as the default aircraft at a fraction of the cost per coupled step; at
dt = 0.1 s its 20 s pulse responses (six flights) take ~1,200 coupled steps.
"""


import pytest

from gustenv.aircraft import hale
from gustenv.sim import build_model

from linear_helpers import DT, SMALL, SMALL_LINEAR


@pytest.fixture(scope="session")
def small_model():
    return build_model(hale("flexible", **SMALL))


@pytest.fixture(scope="session")
def small_trim(small_model):
    from gustenv.envs.cache import get_trim

    return get_trim(small_model, airspeed=10.0, rho=1.225, gravity=9.81, dt=DT,
                    wake_panels=4)


@pytest.fixture(scope="session")
def small_linear(small_model, small_trim):
    from gustenv.linear import linearise

    return linearise(small_model, wake_panels=4, trim_result=small_trim, **SMALL_LINEAR)
