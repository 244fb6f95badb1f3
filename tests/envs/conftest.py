"""Shared fixtures of the env tests: a small HALE and its trim, computed once per session.

The small aircraft (3 + 1 elements per semi-wing so the 8-12 m ailerons sit on beam nodes,
1 element on fuselage, fin and each tail half, 4 wake rows) keeps a coupled step at ~20 ms;
the default discretisation costs ~0.5-1 s per step and is left to the benchmarks.
"""


import numpy as np
import pytest

from gustenv.aircraft import hale
from gustenv.sim import build_model
from gustenv.wind import default_grid
from gustenv.wind.field import GridField

SMALL = dict(wing_elements=(3, 1), fuselage_elements=1, fin_elements=1, tail_elements=1)


@pytest.fixture(scope="session")
def trim_cache_dir(gustenv_cache_dir):
    """The session's disk cache folder (tests/conftest.py), for subprocess environments."""
    return gustenv_cache_dir


@pytest.fixture(scope="session")
def small_aircraft():
    return hale("flexible", **SMALL)


@pytest.fixture(scope="session")
def small_model(small_aircraft):
    return build_model(small_aircraft)


@pytest.fixture(scope="session")
def small_kwargs(small_model):
    """Constructor kwargs of a fast env (the trim is cached after the first env)."""
    return dict(aircraft=small_model, wake_panels=4, duration=5.0)


@pytest.fixture(scope="session")
def kaimal_options():
    """An 8 x 8 Kaimal plane over the default 50 m x 50 m, 60 s record (fast synthesis)."""
    y, z = default_grid(8, 8)
    return dict(y=y, z=z, duration=60.0)


@pytest.fixture(scope="session")
def les_like_file(tmp_path_factory):
    """A small time-resolved, non-periodic gustenv.wind file standing in for an LES output.

    Analytic smooth field (mean 5.41 m/s along +x, the regular case's U10, plus a travelling
    0.3 m/s vertical wave), x in [-40, 40] m, y in [-30, 30] m, z in [0, 30] m, snapshots at
    t = 0, 0.25, 0.5 s: the record ends after 20 steps of 0.025 s.
    """
    x = np.linspace(-40.0, 40.0, 41)
    y = np.linspace(-30.0, 30.0, 31)
    z = np.linspace(0.0, 30.0, 16)
    t = np.array([0.0, 0.25, 0.5])
    T, Z, Y, X = np.meshgrid(t, z, y, x, indexing="ij")
    u = 5.41 + 0.1 * np.sin(2 * np.pi * Y / 60.0)
    v = 0.05 * np.cos(2 * np.pi * X / 40.0)
    w = 0.3 * np.sin(2 * np.pi * (X - 5.41 * T) / 20.0) * np.minimum(Z / 10.0, 1.0)
    field = GridField(x, y, z, t, u, v, w, source="les", attrs={"case": "test"})
    path = tmp_path_factory.mktemp("les") / "les_like.h5"
    field.save(path)
    return path
