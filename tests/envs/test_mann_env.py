"""The env flies Mann boxes (issue 18): turbulence="mann" draws seeded, disk-cached boxes."""

import numpy as np
from helpers_env import run_episode, same_trajectory

from gustenv.envs import HALEEnv
from gustenv.envs.turbulence import TurbulenceSource
from gustenv.wind import GridField

# a small box: 512 m x 51 m x 51 m (8 x 8 points across), L = 5.6 m at 10 m
MANN_OPTIONS = dict(shape=(512, 8, 8), spacing=(1.0, 7.3, 7.3), z_bottom=1.0)


def test_mann_source_is_seeded_and_cached(tmp_path):
    """A seed gives the same box (bit for bit, from memory or from the disk cache); another
    seed another box; the box is the case's frozen Mann field."""
    src = TurbulenceSource("mann", "mild", MANN_OPTIONS, disk=tmp_path)
    assert src.stochastic
    a = src.realisation(3)
    assert isinstance(a, GridField) and a.source == "mann" and a.attrs["case"] == "mild"
    assert len(list((tmp_path / "wind").glob("mann_*.h5"))) == 1
    b = TurbulenceSource("mann", "mild", MANN_OPTIONS, disk=False).realisation(3)
    c = src.realisation(4)
    assert np.array_equal(a.snapshot(0)[2], b.snapshot(0)[2])
    assert not np.array_equal(a.snapshot(0)[2], c.snapshot(0)[2])


def test_env_flies_mann_deterministically(small_kwargs):
    """Two envs with turbulence="mann" and the same seed fly identical episodes (6 steps)."""
    kw = dict(turbulence="mann", case="mild", turbulence_options=MANN_OPTIONS,
              turbulence_pool=None, **small_kwargs)
    env = HALEEnv(**kw)
    a = run_episode(env, 0, 6)
    b = run_episode(HALEEnv(**kw), 0, 6)
    assert env.turbulence_name == "mann"
    assert len(a[1]) >= 1 and same_trajectory(a, b)


def test_cli_fly_wind_mann():
    """`gustenv fly --wind mann` flies the default Mann box of the case: 4096 m x 51 m x 51 m,
    periodic in x, frozen at the log-law U(10 m), sigma_u = TI * U10."""
    from gustenv.cli import WIND_SOURCES
    from gustenv.wind import CASES

    f = WIND_SOURCES["mann"]("severe", 2, 120.0)
    assert f.source == "mann" and f.shape == (1, 32, 32, 4096)
    assert f.periodic == (True, False, False)
    assert f.frozen_velocity[0] == CASES["severe"].mean_wind(10.0)
    assert np.isclose(f.attrs["expected_sigma"][0], CASES["severe"].sigma_u)
