"""Fixtures of the benchmark tests: the small HALE of the env tests (same discretisation) and a
session trim/wind cache folder."""


import pytest

from gustenv.aircraft import hale
from gustenv.sim import build_model

SMALL = dict(wing_elements=(3, 1), fuselage_elements=1, fin_elements=1, tail_elements=1)


@pytest.fixture(scope="session")
def small_overrides():
    """``HALEEnv`` overrides of a fast aircraft (a coupled step ~20 ms)."""
    return dict(aircraft=build_model(hale("flexible", **SMALL)), wake_panels=4)


@pytest.fixture(scope="session")
def cache_env(gustenv_cache_dir):
    """The session's trim / Kaimal disk cache folder (tests/conftest.py)."""
    return gustenv_cache_dir
