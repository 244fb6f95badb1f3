"""Run configuration of ``les run config.toml``: frozen dataclasses validated when built.

A config file has five tables and an optional array of spin-up stages; every key is optional
except the case and the grid::

    [case]      name, u_star [m/s], z0 [m]
    [domain]    lx, ly, lz [m]; nx, ny, nz (nodes; nz includes both walls)
    [numerics]  cfl (target, or dt [s] for a fixed step), cfl_max, alpha_f,
                perturbation (initial noise std / u*), seed
    [run]       spinup [s] (total, from t = 0 to the start of sampling), duration [s]
                (sampling window), progress_every [steps], checkpoint_every [steps]
    [output]    directory, interval [s] (snapshots), z_max [m] (top of the written
                sub-volume), stats_interval [s], history_interval [s]
    [[stages]]  coarsen (power of two), duration [s] — spin-up stages on coarser grids,
                coarsest first; the rest of run.spinup adapts on the target grid

A staged plan is refused before running when a stage's coarsening does not divide the target
grid or leaves too small a grid, when the stages are not coarse-to-fine, or when they take
the whole spin-up (nothing left to adapt on the target grid). z0 must lie below the target
grid's first level Δz/2, hence below every coarser stage's.

Unknown tables or keys and out-of-range values raise ``ValueError`` naming them.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from les.grid import Grid

__all__ = ["CaseConfig", "NumericsConfig", "RunConfig", "OutputConfig", "StageConfig", "Config",
           "load_config"]


def _positive(name, value, allow_zero=False):
    ok = value >= 0 if allow_zero else value > 0
    if not ok:
        raise ValueError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value}")


@dataclass(frozen=True)
class CaseConfig:
    """Surface-layer case: name, friction velocity u* [m/s], roughness length z0 [m]."""

    u_star: float
    z0: float
    name: str = "custom"

    def __post_init__(self):
        _positive("case.u_star [m/s]", self.u_star)
        _positive("case.z0 [m]", self.z0)


@dataclass(frozen=True)
class NumericsConfig:
    """Time step (target CFL or fixed dt [s]), filter, blow-up limit, initial condition."""

    cfl: float | None = 0.5
    dt: float | None = None
    cfl_max: float = 1.0
    alpha_f: float = 0.49
    perturbation: float = 2.0
    seed: int = 1

    def __post_init__(self):
        if (self.cfl is None) == (self.dt is None):
            raise ValueError("numerics needs exactly one of cfl (target CFL) or dt [s]; "
                             f"got cfl={self.cfl}, dt={self.dt}")
        if self.cfl is not None and not 0 < self.cfl <= self.cfl_max:
            raise ValueError(f"numerics.cfl must lie in (0, cfl_max = {self.cfl_max}], "
                             f"got {self.cfl}")
        if self.dt is not None:
            _positive("numerics.dt [s]", self.dt)
        _positive("numerics.cfl_max", self.cfl_max)
        if not -0.5 < self.alpha_f <= 0.5:
            raise ValueError(f"numerics.alpha_f must lie in (-0.5, 0.5], got {self.alpha_f}")
        _positive("numerics.perturbation", self.perturbation, allow_zero=True)
        if int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"numerics.seed must be an integer >= 0, got {self.seed}")


@dataclass(frozen=True)
class RunConfig:
    """Spin-up and sampling window [s]; progress and checkpoint intervals [steps];
    ``equilibrate``: relaxation time [s] of the mean-wind equilibration while the target grid
    adapts (:mod:`les.equilibrate`; 0: off)."""

    spinup: float = 0.0
    duration: float = 10.0
    progress_every: int = 10
    checkpoint_every: int = 500
    equilibrate: float = 0.0

    def __post_init__(self):
        _positive("run.spinup [s]", self.spinup, allow_zero=True)
        _positive("run.duration [s]", self.duration)
        _positive("run.equilibrate [s]", self.equilibrate, allow_zero=True)
        for name in ("progress_every", "checkpoint_every"):
            v = getattr(self, name)
            if int(v) != v or v < 1:
                raise ValueError(f"run.{name} must be an integer >= 1, got {v}")


@dataclass(frozen=True)
class OutputConfig:
    """Output folder, snapshot interval [s], sub-volume top z_max [m], statistics interval [s],
    spin-up history interval [s] (u*, TKE and profiles against time, every stage)."""

    directory: str = "les_output"
    interval: float = 1.0
    z_max: float = 100.0
    stats_interval: float = 1.0
    history_interval: float = 10.0

    def __post_init__(self):
        _positive("output.interval [s]", self.interval)
        _positive("output.z_max [m]", self.z_max)
        _positive("output.stats_interval [s]", self.stats_interval)
        _positive("output.history_interval [s]", self.history_interval)


@dataclass(frozen=True)
class StageConfig:
    """One spin-up stage: the target grid coarsened ``coarsen`` times (a power of two >= 2)
    in x, y and z, run for ``duration`` [s]."""

    coarsen: int
    duration: float

    def __post_init__(self):
        c = self.coarsen
        if int(c) != c or c < 2 or int(c) & (int(c) - 1):
            raise ValueError(f"stages.coarsen must be a power of two >= 2, got {c}")
        _positive("stages.duration [s]", self.duration)


@dataclass(frozen=True)
class Config:
    """A complete LES run."""

    case: CaseConfig
    grid: Grid
    numerics: NumericsConfig = field(default_factory=NumericsConfig)
    run: RunConfig = field(default_factory=RunConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    stages: tuple[StageConfig, ...] = ()
    source: str = ""

    def __post_init__(self):
        if not self.case.z0 < self.grid.dz / 2:
            raise ValueError(f"case.z0 = {self.case.z0} m must be below dz/2 = "
                             f"{self.grid.dz / 2:.4g} m")
        if self.output.z_max > self.grid.lz:
            raise ValueError(f"output.z_max = {self.output.z_max} m must lie in (0, lz = "
                             f"{self.grid.lz}] m")
        factors = [s.coarsen for s in self.stages]
        if any(a <= b for a, b in zip(factors, factors[1:])):
            raise ValueError(f"stages must go from coarse to fine (strictly decreasing "
                             f"coarsen), got coarsen = {factors}")
        # every stage grid must exist (divisibility, size); its first level Δz/2 is above
        # the target's, so the target's z0 check above is the stricter one
        self.stage_grids()
        coarse_time = sum(s.duration for s in self.stages)
        if self.stages and not self.run.spinup > coarse_time:
            raise ValueError(f"run.spinup = {self.run.spinup} s is not longer than the "
                             f"coarse stages ({coarse_time} s): no time is left to adapt on "
                             f"the target grid before sampling")
        if self.run.equilibrate and self.adapt_time < 2 * self.run.equilibrate:
            raise ValueError(f"run.equilibrate = {self.run.equilibrate} s needs an adapt phase "
                             f"on the target grid of at least 2 x {self.run.equilibrate} s; "
                             f"run.spinup leaves {self.adapt_time:g} s after the coarse stages")

    def stage_grids(self) -> list[Grid]:
        """The grids of the coarse spin-up stages (coarsest first)."""
        from les.refine import coarse_grid
        out = []
        for i, s in enumerate(self.stages):
            try:
                out.append(coarse_grid(self.grid, s.coarsen))
            except ValueError as exc:
                raise ValueError(f"stage {i + 1}: {exc}") from None
        return out

    @property
    def adapt_time(self) -> float:
        """Spin-up time on the target grid [s] (after the coarse stages)."""
        return self.run.spinup - sum(s.duration for s in self.stages)

    @property
    def output_levels(self) -> int:
        """Number of node levels written (z ≤ z_max)."""
        return int(self.output.z_max / self.grid.dz + 1e-9) + 1

    def to_dict(self) -> dict:
        """Plain dict of all settings (for metadata)."""
        d = {}
        for name in ("case", "numerics", "run", "output"):
            for k, v in dataclasses.asdict(getattr(self, name)).items():
                d[f"{name}.{k}"] = v
        for k in ("lx", "ly", "lz", "nx", "ny", "nz"):
            d[f"domain.{k}"] = getattr(self.grid, k)
        for i, s in enumerate(self.stages):
            d[f"stages.{i + 1}.coarsen"] = s.coarsen
            d[f"stages.{i + 1}.duration"] = s.duration
        return d


_TABLES = {"case": CaseConfig, "numerics": NumericsConfig, "run": RunConfig,
           "output": OutputConfig}
_DOMAIN_KEYS = ("lx", "ly", "lz", "nx", "ny", "nz")


def _build(cls, table: dict, where: str):
    valid = [f.name for f in dataclasses.fields(cls)]
    for key in table:
        if key not in valid:
            raise ValueError(f"unknown key {where}.{key}; valid keys: {valid}")
    return cls(**table)


def config_from_dict(data: dict, source: str = "") -> Config:
    """Build a :class:`Config` from the parsed TOML tables."""
    valid_tables = set(_TABLES) | {"domain", "stages"}
    for key in data:
        if key not in valid_tables:
            raise ValueError(f"unknown table [{key}]; valid tables: {sorted(valid_tables)}")
    if "case" not in data or "domain" not in data:
        raise ValueError("a config needs the tables [case] and [domain]")
    dom = dict(data["domain"])
    for key in dom:
        if key not in _DOMAIN_KEYS:
            raise ValueError(f"unknown key domain.{key}; valid keys: {list(_DOMAIN_KEYS)}")
    missing = [k for k in _DOMAIN_KEYS if k not in dom]
    if missing:
        raise ValueError(f"[domain] is missing {missing}")
    for k in ("nx", "ny", "nz"):
        if int(dom[k]) != dom[k] or dom[k] <= 0:
            raise ValueError(f"domain.{k} must be a positive integer, got {dom[k]}")
    grid = Grid(float(dom["lx"]), float(dom["ly"]), float(dom["lz"]), int(dom["nx"]),
                int(dom["ny"]), int(dom["nz"]))
    num = dict(data.get("numerics", {}))
    if "dt" in num and "cfl" not in num:
        num["cfl"] = None
    parts = {"case": _build(CaseConfig, data["case"], "case"),
             "numerics": _build(NumericsConfig, num, "numerics"),
             "run": _build(RunConfig, data.get("run", {}), "run"),
             "output": _build(OutputConfig, data.get("output", {}), "output")}
    stages = data.get("stages", [])
    if not isinstance(stages, list):
        raise ValueError("stages must be an array of tables ([[stages]] in TOML)")
    for i, st in enumerate(stages):
        missing = [k for k in ("coarsen", "duration") if k not in st]
        if missing:
            raise ValueError(f"stage {i + 1} ([[stages]]) is missing {missing}")
    parts["stages"] = tuple(_build(StageConfig, st, "stages") for st in stages)
    return Config(grid=grid, source=source, **parts)


def load_config(path) -> Config:
    """Read and validate a TOML config file."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"config file not found: {path}")
    with open(path, "rb") as f:
        data = tomllib.load(f)
    return config_from_dict(data, source=str(path))
