"""The run driver: staged spin-up, sampling, output, statistics, checkpoint/restart, progress.

A run executes its plan (:class:`les.config.Config`):

1. each coarse spin-up stage (``[[stages]]``, coarsest first) on the target grid coarsened
   ``coarsen`` times; the first starts from the log profile plus seeded noise, each later
   one from the previous stage's final state refined onto its grid (:mod:`les.refine`) and
   projected;
2. the target grid, from the last stage refined (or from the initial condition when there
   are no stages), adapting until ``run.spinup``, then sampling snapshots of the sub-volume
   every ``output.interval`` and statistics every ``output.stats_interval`` until
   ``spinup + duration``. The time step is clipped so that every output time is hit exactly.

The clock runs on through the stages (the field's t = 0 is t = ``run.spinup``). Every stage
checkpoints every ``run.checkpoint_every`` steps and at its end (``stage<i>/checkpoint.h5``;
the target grid's ``checkpoint.h5``); ``restart=True`` resumes from the furthest checkpoint
and continues bit for bit. A history of u*, resolved TKE and the profiles against time
(:class:`les.output.History`) is written per stage (``stage<i>/history.h5``, ``history.h5``),
and the CPU time of the run summed over its sessions and ranks (``cpu_seconds``).
"""

from __future__ import annotations

import logging
import resource
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from les.config import Config
from les.equilibrate import MeanWindEquilibration
from les.fields import config_metadata
import h5py

from les.grid import Grid
from les.output import History, SnapshotSpool, Statistics, read_checkpoint, write_checkpoint
from les.refine import PARITY, refine_component
from les.solver import LES

__all__ = ["Run", "RunResult"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RunResult:
    """What :meth:`Run.execute` produced.

    Attributes
    ----------
    completed : bool
        False when stopped early (``stop_after_steps``) with a checkpoint written.
    steps : int
        Total steps of the run so far.
    time : float
        Simulated time [s].
    field_path, stats_path, checkpoint_path : Path or None
        Files written (field and statistics only on completion, on rank 0).
    wall_per_step : float
        Mean wall time per step of this session [s].
    cpu_seconds : float
        CPU time of the whole run so far, all stages, sessions and ranks [s].
    """

    completed: bool
    steps: int
    time: float
    field_path: Path | None
    stats_path: Path | None
    checkpoint_path: Path
    wall_per_step: float
    cpu_seconds: float = float("nan")


class Run:
    """One LES run described by a :class:`les.config.Config` (its staged plan included).

    Parameters
    ----------
    config : Config
    comm : mpi4py communicator or None
        None for a serial run.
    dims : tuple of int, optional
        Pencil process grid.
    """

    def __init__(self, config: Config, comm=None, dims=None):
        self.cfg = config
        c = config
        self.comm, self.dims = comm, dims
        self.model = self._new_model(c.grid)
        self.decomp = self.model.decomp
        self.root = self.decomp.rank == 0
        self.folder = Path(c.output.directory)
        if self.root:
            self.folder.mkdir(parents=True, exist_ok=True)
        self.nsnap = int(np.floor(c.run.duration / c.output.interval + 1e-9)) + 1
        self.nstat = int(np.floor(c.run.duration / c.output.stats_interval + 1e-9)) + 1
        self.nlev = min(c.output_levels, c.grid.nz)
        g = c.grid
        self.stats = Statistics(g.z, g.lx, g.nx, z_spectra=(10.0, 0.1 * g.lz, 0.2 * g.lz))
        self.history = History(g.z)
        self.checkpoint_path = self.folder / "checkpoint.h5"
        self.history_path = self.folder / "history.h5"
        self.field_path = self.folder / f"{c.case.name}_les.h5"
        self.stats_path = self.folder / f"{c.case.name}_stats.h5"
        self.stage_grids = c.stage_grids()
        self.stage_ends = list(np.cumsum([s.duration for s in c.stages]))
        self._cpu_before = 0.0      # CPU seconds of earlier sessions (from a checkpoint)
        self._cpu0 = _cpu_now()
        self.equilibration: MeanWindEquilibration | None = None

    # ------------------------------------------------------------------ helpers
    def _new_model(self, grid: Grid) -> LES:
        c = self.cfg
        return LES(grid, u_star=c.case.u_star, z0=c.case.z0, alpha_f=c.numerics.alpha_f,
                   cfl_max=c.numerics.cfl_max, comm=self.comm, dims=self.dims)

    def stage_folder(self, i: int) -> Path:
        """Folder of coarse stage ``i`` (0-based): ``<directory>/stage<i+1>``."""
        return self.folder / f"stage{i + 1}"

    def cpu_seconds(self) -> float:
        """CPU time of the run so far: earlier sessions plus this one, summed over ranks [s]."""
        return self._cpu_before + self.decomp.allreduce_sum(_cpu_now() - self._cpu0)

    def _restore_cpu(self, counters: dict) -> None:
        self._cpu_before = float(counters.get("cpu_seconds", 0.0))
        self._cpu0 = _cpu_now()

    def _snap_time(self, i: int) -> float:
        return self.cfg.run.spinup + i * self.cfg.output.interval

    def _stat_time(self, j: int) -> float:
        return self.cfg.run.spinup + j * self.cfg.output.stats_interval

    def _store_snapshot(self, spool, i: int) -> None:
        m = self.model
        for comp in "uvw":
            for k, plane in self.decomp.gather_z_levels(getattr(m, comp), range(self.nlev)):
                if plane is not None:
                    spool.put(comp, i, k, plane)

    def metadata(self) -> dict:
        """Case metadata written into the output files (:func:`les.fields.config_metadata`)."""
        return config_metadata(self.cfg)

    def _refine_from(self, model: LES, checkpoint: Path, coarse: Grid) -> None:
        """Set ``model`` to the state of a coarser stage's checkpoint, refined and projected."""
        self.decomp.bcast(None)  # rank 0 has closed the checkpoint before any rank reads it
        _, ys, xs = model.decomp.slices("z")
        with h5py.File(checkpoint, "r") as f:
            comps = [refine_component(f[c][()], coarse, model.grid, PARITY[c], ys, xs)
                     for c in "uvw"]
            t, nstep = float(f.attrs["time"]), int(f.attrs["nstep"])
            self._restore_cpu(dict(f.attrs))
        u, v, w, _ = model.poisson.project(*comps)
        model.set_state(u, v, w, time=t, nstep=nstep)
        model.refresh_diagnostics()
        log.info("refined %s (%d x %d x %d, t = %.1f s) onto %d x %d x %d", checkpoint,
                 coarse.nx, coarse.ny, coarse.nz, t, model.grid.nx, model.grid.ny,
                 model.grid.nz)

    def _history_due(self, model: LES, history: History) -> bool:
        if not len(history):
            return True
        return model.time >= history.rows["time"][-1] + self.cfg.output.history_interval - 1e-9

    def _write_history(self, history: History, path: Path, stage: str, grid: Grid) -> None:
        if self.root:
            history.write(path, stage=stage, grid_nx=grid.nx, grid_ny=grid.ny, grid_nz=grid.nz,
                          case=self.cfg.case.name, u_star_target=self.cfg.case.u_star,
                          cpu_seconds=self._cpu_at_checkpoint)

    def _progress(self, m: LES, info, session_steps: int, wall0: float, t0: float,
                  t_end: float, label: str) -> None:
        if self.root and m.nstep % self.cfg.run.progress_every == 0:
            wall = _time.perf_counter() - wall0
            rate = (m.time - t0) / wall if wall > 0 else 0.0
            eta = (t_end - m.time) / rate if rate > 0 else float("inf")
            log.info("%s step %d  t = %.3f s  dt = %.4f s  CFL = %.3f  u* = %.4f m/s  "
                     "wall/step = %.3f s  stage ETA = %.0f s", label, m.nstep, m.time, info.dt,
                     info.cfl, info.u_star, wall / max(session_steps, 1), eta)

    # ------------------------------------------------------------------ coarse stages
    def _run_stage(self, i: int, resume: bool, budget: int | None) -> tuple[bool, int, LES]:
        """Run coarse stage ``i`` to its end; returns (finished, steps this session, model)."""
        c = self.cfg
        grid = self.stage_grids[i]
        folder = self.stage_folder(i)
        if self.root:
            folder.mkdir(parents=True, exist_ok=True)
        ck = folder / "checkpoint.h5"
        hist_path = folder / "history.h5"
        m = self._new_model(grid)
        hist = History(grid.z)
        if resume:
            self._restore_cpu(read_checkpoint(ck, m, None))
            m.refresh_diagnostics()
            if hist_path.exists():
                hist.load(hist_path, until=m.time)
        elif i == 0:
            m.initialize(c.numerics.seed, c.numerics.perturbation)
            m.refresh_diagnostics()
        else:
            self._refine_from(m, self.stage_folder(i - 1) / "checkpoint.h5",
                              self.stage_grids[i - 1])
        label = f"stage {i + 1}/{len(c.stages)} ({grid.nx}x{grid.ny}x{grid.nz})"
        t_end = self.stage_ends[i]
        tol = 1e-9 * max(1.0, t_end)
        steps, wall0, t0 = 0, _time.perf_counter(), m.time
        while True:
            if self._history_due(m, hist):
                hist.sample(m)
            if m.time >= t_end - tol:
                break
            dt = c.numerics.dt if c.numerics.dt is not None else m.cfl_dt(c.numerics.cfl)
            info = m.step(min(dt, t_end - m.time))
            steps += 1
            self._progress(m, info, steps, wall0, t0, t_end, label)
            stop = budget is not None and steps >= budget
            if stop or m.nstep % c.run.checkpoint_every == 0:
                self._stage_checkpoint(m, ck, hist, hist_path, label)
            if stop:
                return False, steps, m
        self._stage_checkpoint(m, ck, hist, hist_path, label)
        log.info("%s done at t = %.1f s; CPU so far %.0f s", label, m.time,
                 self._cpu_at_checkpoint)
        return True, steps, m

    def _stage_checkpoint(self, m: LES, ck: Path, hist: History, hist_path: Path,
                          label: str) -> None:
        self._cpu_at_checkpoint = self.cpu_seconds()
        write_checkpoint(ck, m, {"cpu_seconds": self._cpu_at_checkpoint}, None)
        self._write_history(hist, hist_path, label, m.grid)

    def _stage_finished(self, i: int) -> bool:
        ck = self.stage_folder(i) / "checkpoint.h5"
        if not ck.exists():
            return False
        with h5py.File(ck, "r") as f:
            t = float(f.attrs["time"])
        return t >= self.stage_ends[i] - 1e-9 * max(1.0, self.stage_ends[i])

    # ------------------------------------------------------------------ main loop
    def execute(self, restart: bool = False, stop_after_steps: int | None = None) -> RunResult:
        """Run (or resume) the plan to the end of the sampling window.

        Parameters
        ----------
        restart : bool
            Resume from the furthest checkpoint: the target grid's
            ``<directory>/checkpoint.h5``, else the latest stage's; a finished stage is not
            rerun.
        stop_after_steps : int, optional
            Checkpoint and return after this many steps of this session, over all stages (a
            controlled "kill", for tests and batch-queue limits).
        """
        c = self.cfg
        m = self.model
        if restart and not self.checkpoint_path.exists() and not any(
                (self.stage_folder(i) / "checkpoint.h5").exists()
                for i in range(len(c.stages))):
            raise FileNotFoundError(f"cannot restart: no checkpoint in {self.folder} "
                                    f"(checkpoint.h5 or stage<i>/checkpoint.h5)")
        self._cpu_at_checkpoint = 0.0
        budget = stop_after_steps
        resumed_target = restart and self.checkpoint_path.exists()
        if not resumed_target:
            for i in range(len(c.stages)):
                if restart and self._stage_finished(i):
                    continue
                resume = restart and (self.stage_folder(i) / "checkpoint.h5").exists()
                done, steps, sm = self._run_stage(i, resume, budget)
                if budget is not None:
                    budget -= steps
                if not done:
                    return RunResult(False, sm.nstep, sm.time, None, None,
                                     self.stage_folder(i) / "checkpoint.h5", float("nan"),
                                     self._cpu_at_checkpoint)
                restart = False  # later stages start from this one
        wall0 = _time.perf_counter()
        if resumed_target:
            counters = read_checkpoint(self.checkpoint_path, m, self.stats)
            self._restore_cpu(counters)
            isnap, istat = int(counters["isnap"]), int(counters["istat"])
            if self.history_path.exists():
                self.history.load(self.history_path, until=m.time)
            log.info("resumed from %s at step %d, t = %.3f s", self.checkpoint_path, m.nstep,
                     m.time)
        else:
            if c.stages:
                self._refine_from(m, self.stage_folder(len(c.stages) - 1) / "checkpoint.h5",
                                  self.stage_grids[-1])
            else:
                m.initialize(c.numerics.seed, c.numerics.perturbation)
                m.refresh_diagnostics()
            isnap = istat = 0
        eq = None
        if c.run.equilibrate:
            eq = MeanWindEquilibration(c.case.u_star, c.run.equilibrate,
                                       tau_filtered=counters.get("equilibrate_tau")
                                       if resumed_target else None)
        self.equilibration = eq
        spool = (SnapshotSpool(self.folder, self.nsnap, self.nlev, c.grid.ny, c.grid.nx,
                               resume=resumed_target) if self.root else None)
        t_end = c.run.spinup + c.run.duration
        session_steps = 0
        t_session0 = m.time
        label = f"target ({c.grid.nx}x{c.grid.ny}x{c.grid.nz})"
        while True:
            tol = 1e-9 * max(1.0, abs(m.time))
            if self._history_due(m, self.history):
                self.history.sample(m)
            while isnap < self.nsnap and m.time >= self._snap_time(isnap) - tol:
                self._store_snapshot(spool, isnap)
                isnap += 1
            while istat < self.nstat and m.time >= self._stat_time(istat) - tol:
                self.stats.sample(m)
                istat += 1
            if isnap >= self.nsnap and istat >= self.nstat:
                break
            events = []
            if isnap < self.nsnap:
                events.append(self._snap_time(isnap))
            if istat < self.nstat:
                events.append(self._stat_time(istat))
            dt = c.numerics.dt if c.numerics.dt is not None else m.cfl_dt(c.numerics.cfl)
            dt = min(dt, min(events) - m.time)
            adapting = m.time < c.run.spinup - tol
            m.body_force = eq.force(m, dt) if eq is not None and adapting else 0.0
            info = m.step(dt)
            session_steps += 1
            self._progress(m, info, session_steps, wall0, t_session0, t_end, label)
            stop = budget is not None and session_steps >= budget
            if stop or m.nstep % c.run.checkpoint_every == 0:
                if spool is not None:  # snapshots on disk before the checkpoint counts them
                    for a in spool.arrays.values():
                        a.flush()
                self._checkpoint(isnap, istat)
            if stop:
                return RunResult(False, m.nstep, m.time, None, None, self.checkpoint_path,
                                 (_time.perf_counter() - wall0) / session_steps,
                                 self._cpu_at_checkpoint)
        self._checkpoint(isnap, istat)
        meta = self.metadata()
        meta["cpu_seconds"] = self._cpu_at_checkpoint
        field_path = stats_path = None
        if self.root:
            g = c.grid
            t = np.array([i * c.output.interval for i in range(self.nsnap)])
            field_path = spool.finish(self.field_path, g.x, g.y, g.z[:self.nlev], t, **meta)
            stats_path = self.stats.write(self.stats_path, m, **meta)
            log.info("wrote %s and %s (CPU time of the run %.0f s)", field_path, stats_path,
                     self._cpu_at_checkpoint)
        wall = (_time.perf_counter() - wall0) / max(session_steps, 1)
        return RunResult(True, m.nstep, m.time, field_path, stats_path, self.checkpoint_path,
                         wall, self._cpu_at_checkpoint)

    def _checkpoint(self, isnap: int, istat: int) -> None:
        self._cpu_at_checkpoint = self.cpu_seconds()
        counters = {"isnap": isnap, "istat": istat, "cpu_seconds": self._cpu_at_checkpoint}
        eq = self.equilibration
        if eq is not None and eq.tau_filtered is not None:
            counters["equilibrate_tau"] = eq.tau_filtered
        write_checkpoint(self.checkpoint_path, self.model, counters, self.stats)
        g = self.cfg.grid
        self._write_history(self.history, self.history_path, "target", g)


def _cpu_now() -> float:
    """User + system CPU time of this process [s]."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
