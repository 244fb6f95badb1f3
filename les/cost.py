"""Cost estimate of a run's plan: grid points, time step, steps and core-hours per stage.

The time step of each grid is estimated from the target CFL with the log-law velocity at the
top of the domain plus three u* of fluctuation in every direction,

    Δt ≈ CFL / [ (U(H) + 3u*)/Δx + 3u*/Δy + 3u*/Δz ],   U(H) = (u*/κ) ln(H/z0),

(in the sampling window the step is clipped to hit every output time: ``ceil(interval/Δt)``
steps per output interval), and the CPU time of a step as
``points × µs per point per step + a fixed overhead per step``
(Python dispatch, small FFTs; it dominates on the coarsest spin-up grids). Both figures are
the serial speed measured by ``benchmarks/bench_les.py`` on the development machine
(:data:`US_PER_POINT_STEP`, :data:`STEP_OVERHEAD_S`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from les.config import Config
from les.grid import Grid
from les.sgs import KAPPA

__all__ = ["US_PER_POINT_STEP", "STEP_OVERHEAD_S", "StageCost", "CostEstimate",
           "estimate_cost"]

#: Serial speed measured by benchmarks/bench_les.py at 128 x 64 x 65 (µs of CPU per grid
#: point per RK3 step, one core).
US_PER_POINT_STEP = 1.5

#: Fixed CPU time per step [s] (benchmarks/bench_les.py: 32 x 16 x 17 … 128 x 64 x 65).
STEP_OVERHEAD_S = 0.013


@dataclass(frozen=True)
class StageCost:
    """One stage of the plan: name, grid, simulated duration [s], Δt [s] and steps."""

    name: str
    grid: Grid
    duration: float
    dt: float
    steps: int
    core_hours: float

    def as_dict(self) -> dict:
        g = self.grid
        return {"name": self.name, "grid": {"nx": g.nx, "ny": g.ny, "nz": g.nz},
                "points": g.npoints, "duration_s": self.duration, "dt_s": self.dt,
                "steps": self.steps, "core_hours": self.core_hours}


@dataclass(frozen=True)
class CostEstimate:
    """Estimated size and cost of a run's plan."""

    grid: Grid
    stages: tuple[StageCost, ...]
    us_per_point_step: float
    step_overhead_s: float
    snapshots: int
    levels: int
    snapshot_bytes: int

    @property
    def points(self) -> int:
        """Target-grid nodes."""
        return self.grid.npoints

    @property
    def steps(self) -> int:
        """Steps of all stages."""
        return sum(s.steps for s in self.stages)

    @property
    def core_hours(self) -> float:
        """Estimated core-hours of the whole plan."""
        return sum(s.core_hours for s in self.stages)

    def as_dict(self) -> dict:
        """The estimate as JSON-ready data (``les info --json``)."""
        g = self.grid
        return {"grid": {"nx": g.nx, "ny": g.ny, "nz": g.nz}, "points": g.npoints,
                "domain_m": {"lx": g.lx, "ly": g.ly, "lz": g.lz},
                "stages": [s.as_dict() for s in self.stages], "steps": self.steps,
                "core_hours": self.core_hours, "us_per_point_step": self.us_per_point_step,
                "step_overhead_s": self.step_overhead_s,
                "output": {"snapshots": self.snapshots, "levels": self.levels,
                           "bytes": self.snapshot_bytes,
                           "gib": self.snapshot_bytes / 2 ** 30}}

    def report(self) -> str:
        """Human-readable summary (the same content as :meth:`as_dict`)."""
        g = self.grid
        lines = [f"target grid: {g.nx} x {g.ny} x {g.nz} nodes ({g.npoints:,} points) over "
                 f"{g.lx:g} x {g.ly:g} x {g.lz:g} m",
                 f"{'stage':<14}{'grid':>16}{'duration [s]':>14}{'dt [s]':>9}{'steps':>9}"
                 f"{'core-h':>9}"]
        for s in self.stages:
            sg = f"{s.grid.nx}x{s.grid.ny}x{s.grid.nz}"
            lines.append(f"{s.name:<14}{sg:>16}{s.duration:>14,.0f}{s.dt:>9.3f}"
                         f"{s.steps:>9,}{s.core_hours:>9.3f}")
        lines += [f"total: {self.steps:,} steps, estimated {self.core_hours:,.3f} core-hours "
                  f"({self.core_hours * 60:,.1f} core-minutes)",
                  f"speed assumed: {self.us_per_point_step:.2f} µs per point per step + "
                  f"{self.step_overhead_s * 1e3:.0f} ms per step",
                  f"wind-field output: {self.snapshots} snapshots x {self.levels} levels, "
                  f"{self.snapshot_bytes / 2**30:,.2f} GiB"]
        return "\n".join(lines)


def _dt(cfg: Config, g: Grid) -> float:
    if cfg.numerics.dt is not None:
        return cfg.numerics.dt
    ust = cfg.case.u_star
    utop = ust / KAPPA * np.log(g.lz / cfg.case.z0)
    return cfg.numerics.cfl / ((utop + 3 * ust) / g.dx + 3 * ust / g.dy + 3 * ust / g.dz)


def estimate_cost(cfg: Config, us_per_point_step: float | None = None,
                  step_overhead_s: float | None = None) -> CostEstimate:
    """Estimate the cost of ``cfg``'s plan (see the module docstring)."""
    us = US_PER_POINT_STEP if us_per_point_step is None else float(us_per_point_step)
    if not us > 0:
        raise ValueError(f"us_per_point_step must be > 0, got {us}")
    ov = STEP_OVERHEAD_S if step_overhead_s is None else float(step_overhead_s)
    if not ov >= 0:
        raise ValueError(f"step_overhead_s must be >= 0, got {ov}")
    g = cfg.grid

    def stage(name, grid, duration, clip=None):
        dt = float(_dt(cfg, grid))
        steps = int(np.ceil(duration / dt))
        if clip is not None:  # the step is clipped to hit every output time
            steps = int(np.ceil(duration / clip - 1e-9)) * int(np.ceil(clip / dt - 1e-9))
        return StageCost(name, grid, float(duration), dt, steps,
                         steps * (grid.npoints * us * 1e-6 + ov) / 3600.0)

    stages = [stage(f"spinup {i + 1} ({s.coarsen}x)", sg, s.duration)
              for i, (s, sg) in enumerate(zip(cfg.stages, cfg.stage_grids()))]
    if cfg.adapt_time > 0:
        name = "adapt" if cfg.stages else "spinup"
        if cfg.run.equilibrate:
            name += f" (relax {cfg.run.equilibrate:g} s)"
        stages.append(stage(name, g, cfg.adapt_time))
    stages.append(stage("sample", g, cfg.run.duration,
                        clip=min(cfg.output.interval, cfg.output.stats_interval)))
    nsnap = int(np.floor(cfg.run.duration / cfg.output.interval + 1e-9)) + 1
    nlev = min(cfg.output_levels, g.nz)
    nbytes = 3 * 4 * nsnap * nlev * g.ny * g.nx
    return CostEstimate(g, tuple(stages), us, ov, nsnap, nlev, int(nbytes))
