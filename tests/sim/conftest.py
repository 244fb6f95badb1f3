"""Shared, expensive fixtures of the coupled-simulation tests (computed once per session)."""

import pytest

from gustenv.sim import build_model, trim


@pytest.fixture(scope="session")
def sharpy_trim():
    """The `sharpy` preset trimmed at 10 m/s, rho = 1.225, g = 9.81 (docs/verification.md item 18)."""
    return trim(build_model("sharpy"), airspeed=10.0, rho=1.225, gravity=9.81)
