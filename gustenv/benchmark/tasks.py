"""Load-alleviation benchmark tasks: which flight, which wind, which seeds.

A :class:`Task` is data: the turbulence source and case, the episode length and control rate,
the observation groups, the wind options that make the field cover every episode, and three
disjoint lists of episode seeds (train, validation, test). Episode seed ``s`` resets the env
with ``reset(seed=s)``; with ``turbulence_pool=None`` (every task) the turbulence realisation
is drawn from that seed, so the same seed always flies the same wind
(``info["turbulence_seed"]`` records the realisation). The test seeds are fixed and published
here: controllers are compared on them and on nothing else.

Built-in tasks (:data:`TASKS`), all on the flexible HALE at 10 m/s and 10 m, 30 s episodes,
agent step 0.05 s (20 Hz, two physics steps of 0.025 s), observation loads + flight +
actuators + preview (28 entries):

``HALE-VK-regular``
    1D von Kármán, regular case (U10 5.41 m/s, TI 10.7 %). Uniform in y and z, so it never
    runs out laterally; 250 s periodic record (1350 m, the aircraft crosses 300 m of air).
``HALE-VK-severe``
    The same, severe case (U10 4.74 m/s, TI 12.7 %).
``HALE-Kaimal-severe``
    2D Kaimal-IEC, severe case, on a plane widened to y in [-240, 240] m (121 points, 4 m) and
    z in [2.5, 30] m (12 points, 2.5 m), 120 s record (periodic over 570 m). The default 50 m
    plane is left after ~11 s of severe flight, and a +-70 m plane still truncated two of
    three open-loop test episodes at 17-22 s: the aircraft yaws by up to ~36 deg, so it
    crosses the air at up to 10 sin(36 deg) = 5.9 m/s sideways (176 m in 30 s), and the 40 m
    preview point and the 16 m semi-span come on top. The spacing is coarser than the paper's
    1.6 m so the box stays cheap.
``HALE-LES-regular``
    The 3D time-resolved LES field of the regular case (the laptop field of
    ``les run les/configs/regular_laptop.toml``; 1000 x 500 m periodic, 150 s of snapshots),
    found by :func:`gustenv.benchmark.les_wind.find_les_field` (``les_field=`` /
    ``--les-field``, else ``$LES_FIELDS_ROOT``); each seed enters its own tile of the field
    (:func:`~gustenv.benchmark.les_wind.les_entries`). Its baselines use the gains tuned on
    ``HALE-VK-regular`` (``gains_from``): the same case, and tuning on the one LES field would
    tune on the test air.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

__all__ = ["Task", "TASKS", "SPLITS", "get_task", "tuned_gains", "GAINS_FILE"]

log = logging.getLogger(__name__)

SPLITS = ("train", "validation", "test")
GAINS_FILE = Path(__file__).with_name("tuned_gains.json")
"""Baseline gains tuned on the train seeds (written by ``training/tune_baselines.py``)."""

TRAIN_SEEDS = tuple(range(1000, 1032))
VALIDATION_SEEDS = (5001, 5002, 5003, 5004)
TEST_SEEDS = tuple(range(7001, 7011))


@dataclass(frozen=True)
class Task:
    """One benchmark task.

    Parameters
    ----------
    name : str
        e.g. ``"HALE-VK-regular"``.
    turbulence, case : str
        ``HALEEnv`` turbulence source and case.
    duration : float
        Episode length [s], 30-60.
    control_dt : float
        Agent step [s] (a multiple of the 0.025 s physics step).
    train_seeds, validation_seeds, test_seeds : tuple of int
        Disjoint episode seeds.
    observation : tuple of str
        Observation groups.
    turbulence_options : mapping
        Keyword arguments of the wind generator (grid, record length).
    description : str
        One line.
    gains_from : str, optional
        The task whose tuned baseline gains this one uses (default its own).
    """

    name: str
    turbulence: str
    case: str
    duration: float = 30.0
    control_dt: float = 0.05
    train_seeds: tuple = TRAIN_SEEDS
    validation_seeds: tuple = VALIDATION_SEEDS
    test_seeds: tuple = TEST_SEEDS
    observation: tuple = ("loads", "flight", "actuators", "preview")
    turbulence_options: Mapping = field(default_factory=dict)
    description: str = ""
    gains_from: str | None = None

    def __post_init__(self):
        if not 30.0 <= self.duration <= 60.0:
            raise ValueError(f"task {self.name}: duration must be in [30, 60] s; got "
                             f"{self.duration}")
        splits = {s: tuple(int(v) for v in self.seeds(s)) for s in SPLITS}
        for s, seeds in splits.items():
            if not seeds or len(set(seeds)) != len(seeds):
                raise ValueError(f"task {self.name}: {s} seeds must be non-empty and distinct; "
                                 f"got {seeds}")
        for i, a in enumerate(SPLITS):
            for b in SPLITS[i + 1:]:
                common = set(splits[a]) & set(splits[b])
                if common:
                    raise ValueError(f"task {self.name}: {a} and {b} seeds overlap: "
                                     f"{sorted(common)}")
        object.__setattr__(self, "turbulence_options",
                           MappingProxyType(dict(self.turbulence_options)))

    def seeds(self, split: str) -> tuple:
        """The episode seeds of ``split`` ("train", "validation" or "test")."""
        if split not in SPLITS:
            raise ValueError(f"unknown split {split!r}; valid: {SPLITS}")
        return getattr(self, f"{split}_seeds" if split != "validation" else "validation_seeds")

    def env_kwargs(self, duration: float | None = None, **overrides) -> dict:
        """``HALEEnv`` keyword arguments of the task (``overrides`` win, e.g. a small aircraft
        in tests; ``duration`` shortens episodes for cheap searches). For an LES task the
        override ``les_field`` is the field file (default: found by
        :func:`~gustenv.benchmark.les_wind.find_les_field`), turned into the checked field and
        the entries of the task's seeds."""
        kw = dict(turbulence=self.turbulence, case=self.case, aircraft="flexible",
                  duration=self.duration if duration is None else float(duration),
                  control_dt=self.control_dt, observation=self.observation,
                  turbulence_options={k: (np.asarray(v) if isinstance(v, (list, tuple)) else v)
                                      for k, v in self.turbulence_options.items()},
                  turbulence_pool=None)
        if self.turbulence == "les":
            from gustenv.benchmark.les_wind import les_env_options

            kw["les_field"] = les_env_options(self, overrides.pop("les_field", None),
                                              kw["duration"])
        kw.update(overrides)
        return kw

    def make_env(self, duration: float | None = None, **overrides):
        """A fresh :class:`~gustenv.envs.HALEEnv` of the task."""
        from gustenv.envs.hale_env import HALEEnv

        return HALEEnv(**self.env_kwargs(duration, **overrides))


def _kaimal_plane():
    return dict(y=tuple(np.linspace(-240.0, 240.0, 121)), z=tuple(np.linspace(2.5, 30.0, 12)),
                duration=120.0)


TASKS = {t.name: t for t in (
    Task("HALE-VK-regular", "vonkarman", "regular",
         description="1D von Karman, regular case (U10 5.41 m/s, TI 10.7 %), 30 s"),
    Task("HALE-VK-severe", "vonkarman", "severe",
         description="1D von Karman, severe case (U10 4.74 m/s, TI 12.7 %), 30 s"),
    Task("HALE-Kaimal-severe", "kaimal", "severe", turbulence_options=_kaimal_plane(),
         description="2D Kaimal-IEC, severe case, 480 m x 27.5 m plane, 30 s"),
    Task("HALE-LES-regular", "les", "regular", gains_from="HALE-VK-regular",
         description="3D LES, regular case (laptop field, 1000 m x 500 m periodic), one tile "
                     "of the field per seed, 30 s"),
)}


def get_task(name) -> Task:
    """A task by name (or a :class:`Task` passed through); ValueError lists the valid names."""
    if isinstance(name, Task):
        return name
    try:
        return TASKS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown task {name!r}; valid: {sorted(TASKS)}") from None


def tuned_gains(task, controller: str) -> dict:
    """Gains of ``controller`` tuned on the train seeds of ``task`` (or of its
    ``gains_from`` task; {} when not tuned)."""
    if not GAINS_FILE.exists():
        return {}
    data = json.loads(GAINS_FILE.read_text())
    task = get_task(task)
    name = task.gains_from or task.name
    return dict(data.get(name, {}).get(controller, {}).get("gains", {}))
