"""Fixtures of the benchmark tests: the small HALE of the env tests (same discretisation) and a
session trim/wind cache folder."""

import os

import pytest

from gustenv.aircraft import hale
from gustenv.sim import build_model

SMALL = dict(wing_elements=(3, 1), fuselage_elements=1, fin_elements=1, tail_elements=1)


@pytest.fixture(scope="session")
def small_overrides():
    """``HALEEnv`` overrides of a fast aircraft (a coupled step ~20 ms)."""
    return dict(aircraft=build_model(hale("flexible", **SMALL)), wake_panels=4)


@pytest.fixture()
def cache_env(tmp_path_factory):
    """Point the trim / Kaimal disk cache at a session folder."""
    path = tmp_path_factory.getbasetemp() / "gustenv_cache"
    path.mkdir(exist_ok=True)
    old = os.environ.get("GUSTENV_CACHE_DIR")
    os.environ["GUSTENV_CACHE_DIR"] = str(path)
    yield path
    if old is None:
        os.environ.pop("GUSTENV_CACHE_DIR", None)
    else:
        os.environ["GUSTENV_CACHE_DIR"] = old
