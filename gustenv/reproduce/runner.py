"""Stages of a reproduction and how their tasks are spread over processes or MPI ranks.

``wind`` (Kaimal and von Kármán boxes) -> ``les`` (LES fields: given files, or small ones
made by the les package) -> ``fly`` (the matrix) -> ``analyse`` (tables) -> ``report``
(figures, claims, report.md). Tasks whose output already carries their key are skipped; a
failed flight is recorded in its run file and the report, never fatal to the run.

Parallelism: ``jobs > 1`` runs tasks in a pool of spawned processes with one BLAS/numba
thread each, after the numba cache has been warmed once in the parent; ``comm`` (an mpi4py
communicator) spreads them round-robin over ranks instead. Every task is deterministic and
written by exactly one process, so the run files do not depend on either choice.
"""

from __future__ import annotations

import logging
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from gustenv.analysis.paper import select_aircraft, select_cases
from gustenv.reproduce.les import LesSource, les_sources
from gustenv.reproduce.tasks import (FlightTask, Settings, WindTask, file_key, flight_tasks,
                                     run_flight_task, run_wind_task, wind_tasks)

__all__ = ["Plan", "make_plan", "run_stages", "STAGES"]

log = logging.getLogger(__name__)

STAGES = ("wind", "les", "fly", "analyse", "report")

THREAD_VARIABLES = ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                    "MKL_NUM_THREADS")


@dataclass
class Plan:
    """Everything a reproduction will do, resolved before any of it runs."""

    root: Path
    settings: Settings
    cases: tuple
    aircraft: tuple
    winds: list
    les: list
    stiff_all: bool = False
    command: str = ""
    flights: list = field(default_factory=list)

    def wind_files(self) -> dict:
        """(source, case) -> (path, identity) of every wind the flights use."""
        out = {(w.source, w.case): (w.path(self.root), w.key) for w in self.winds}
        for s in self.les:
            out[("les", s.case)] = (s.field_path, s.identity())
        return out

    def resolve_flights(self) -> list:
        self.flights = flight_tasks(self.cases, self.aircraft, self.wind_files(),
                                    self.settings, self.stiff_all)
        return self.flights


def make_plan(root, *, quick: bool = False, cases: str | None = None,
              aircraft: str | None = None, les_fields: str | None = None,
              stiff_all: bool = False, command: str = "",
              settings: Settings | None = None) -> Plan:
    """Check every input and resolve the tasks (unknown names, missing or unreadable LES
    files raise ValueError here, before anything runs). ``settings`` overrides the full or
    quick defaults (e.g. shorter flights)."""
    if settings is None:
        settings = Settings.quick_run() if quick else Settings()
    if quick and cases is None:
        cases = "L11,L23,L31,K*,VK*"
    chosen = select_cases(cases)
    planes = select_aircraft(aircraft)
    root = Path(root)
    les = les_sources(chosen, root, les_fields, quick)
    return Plan(root, settings, chosen, planes, wind_tasks(chosen, settings), les, stiff_all,
                command)


# ---------------------------------------------------------------------------- status
def task_status(task, root) -> str:
    """``"done"`` (output with this key), ``"stale"`` (another key) or ``"missing"``."""
    path = task.path(root)
    if not path.exists():
        return "missing"
    return "done" if file_key(path) == task.key else "stale"


def describe(plan: Plan) -> str:
    """The plan as text, with each task's status (``--dry-run``)."""
    lines = [f"output folder {plan.root} ({'quick smoke run' if plan.settings.quick else 'full'}"
             f": {plan.settings.duration:g} s flights at dt {plan.settings.dt:g} s)"]
    lines.append(f"wind boxes ({len(plan.winds)}):")
    for w in plan.winds:
        lines.append(f"  {w.name:<20} {task_status(w, plan.root)}")
    lines.append(f"LES fields ({len(plan.les)}):")
    for s in plan.les:
        lines.append(f"  {s.case:<20} {s.describe()}")
    try:
        flights = plan.resolve_flights()
    except (OSError, ValueError) as exc:     # LES fields not made yet: identities unknown
        lines.append(f"flights: resolved once the LES fields exist ({exc})")
        return "\n".join(lines)
    lines.append(f"flights ({len(flights)}):")
    for t in flights:
        lines.append(f"  {t.name:<20} {task_status(t, plan.root)}")
    return "\n".join(lines)


# ---------------------------------------------------------------------------- execution
def _worker_init() -> None:
    for k in THREAD_VARIABLES:
        os.environ[k] = "1"
    logging.getLogger("gustenv").setLevel(logging.WARNING)


def _call(fn, task, root):
    return fn(task, root)


def warm_numba(plan: Plan) -> float:
    """Compile (or load) every numba kernel a flight uses, once, before the workers start:
    a few steps of each aircraft through a short box. Returns the seconds it took."""
    import numpy as np

    from gustenv.envs.cache import get_model, get_trim
    from gustenv.sim import Recorder, Simulation
    from gustenv.wind import von_karman

    t0 = time.perf_counter()
    box = von_karman("regular", duration=10.0, seed=0)
    for a in plan.aircraft:
        model = get_model(a)
        trim = get_trim(model, airspeed=10.0, rho=1.225, gravity=9.81, dt=plan.settings.dt,
                        wake_panels=20)
        sim = Simulation(model, wind=box, dt=plan.settings.dt, heading=np.pi, trim_result=trim)
        rec = Recorder(spanwise=True)
        sim.run(2 * plan.settings.dt, recorder=rec)
    return time.perf_counter() - t0


def run_tasks(fn, tasks: list, root, *, jobs: int = 1, comm=None, desc: str = "tasks",
              progress: bool = True) -> list:
    """Run ``fn(task, root)`` for every task; returns the records (of this rank, with MPI).

    Exceptions other than those the task functions record themselves propagate.
    """
    from tqdm import tqdm

    if comm is not None:
        mine = tasks[comm.Get_rank()::comm.Get_size()]
        bar = tqdm(total=len(mine), desc=f"{desc} (rank {comm.Get_rank()})", unit="task",
                   disable=not progress)
        out = []
        for t in mine:
            out.append(fn(t, root))
            bar.update(1)
        bar.close()
        comm.Barrier()
        return out
    bar = tqdm(total=len(tasks), desc=desc, unit="task", disable=not progress or not tasks)
    out = []
    if jobs <= 1 or len(tasks) <= 1:
        for t in tasks:
            out.append(fn(t, root))
            bar.update(1)
    else:
        saved = {k: os.environ.get(k) for k in THREAD_VARIABLES}
        os.environ.update({k: "1" for k in THREAD_VARIABLES})   # spawned children inherit
        try:
            with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn"),
                                     initializer=_worker_init) as pool:
                futures = [pool.submit(_call, fn, t, root) for t in tasks]
                for fut in as_completed(futures):
                    out.append(fut.result())
                    bar.update(1)
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    bar.close()
    return out


def _pending(items: list, is_done, comm) -> list:
    """The items not done yet, decided once on rank 0 and shared with every rank, so that the
    round-robin split of :func:`run_tasks` is the same on all of them (a rank that looked
    after another had written an output would split a shorter list)."""
    if comm is None:
        return [it for it in items if not is_done(it)]
    idx = [i for i, it in enumerate(items) if not is_done(it)] if comm.Get_rank() == 0 else None
    return [items[i] for i in comm.bcast(idx, root=0)]


def run_stages(plan: Plan, stages=STAGES, *, jobs: int = 1, comm=None,
               progress: bool = True) -> dict:
    """Run the given stages in order; returns what each did."""
    bad = [s for s in stages if s not in STAGES]
    if bad:
        raise ValueError(f"unknown stage(s) {bad}; valid: {', '.join(STAGES)}")
    if int(jobs) != jobs or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1; got {jobs}")
    rank0 = comm is None or comm.Get_rank() == 0
    done: dict = {}
    root = plan.root
    root.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    if "wind" in stages:
        todo = _pending(plan.winds, lambda w: task_status(w, root) == "done", comm)
        log.info("wind: %d of %d boxes to make", len(todo), len(plan.winds))
        done["wind"] = run_tasks(run_wind_task, todo, root, jobs=jobs, comm=comm,
                                 desc="wind boxes", progress=progress)
    if "les" in stages:
        todo = _pending(plan.les, lambda s: s.ready(), comm)
        log.info("les: %d of %d LES fields to make", len(todo), len(plan.les))
        done["les"] = run_tasks(_make_les, todo, root, jobs=1, comm=comm, desc="LES fields",
                                progress=progress)
    if "fly" in stages:
        missing = [w.name for w in plan.winds if task_status(w, root) != "done"]
        missing += [s.case for s in plan.les if not s.ready()]
        if missing:
            raise ValueError(f"the fly stage needs the wind of {missing}: run the wind and les "
                             f"stages first")
        flights = plan.resolve_flights()
        todo = _pending(flights, lambda f: task_status(f, root) == "done", comm)
        log.info("fly: %d of %d flights to fly", len(todo), len(flights))
        if todo and (comm is None or comm.Get_size() == 1) and jobs > 1:
            log.info("warming the numba cache (%.1f s)", warm_numba(plan))
        elif todo and comm is not None:
            if rank0:
                warm_numba(plan)
            comm.Barrier()
        done["fly"] = run_tasks(run_flight_task, todo, root, jobs=jobs, comm=comm,
                                desc="flights", progress=progress)
    if rank0 and ("analyse" in stages or "report" in stages):
        from gustenv.reproduce.report import analyse, write_report

        if not plan.flights:
            plan.resolve_flights()
        if "analyse" in stages:
            done["analyse"] = analyse(plan)
        if "report" in stages:
            done["report"] = write_report(plan, wall=time.perf_counter() - t_start)
    return done


def _make_les(source: LesSource, root):
    return source.make()


def flight_records(plan: Plan) -> dict:
    """task name -> the JSON record written beside each run file (those of this plan's
    keys)."""
    import json

    out = {}
    for t in plan.flights:
        p = t.path(plan.root).with_suffix(".json")
        if p.exists() and task_status(t, plan.root) == "done":
            with open(p) as f:
                rec = json.load(f)
            if rec.get("key") == t.key:
                out[t.name] = rec
    return out


__all__ += ["describe", "task_status", "run_tasks", "warm_numba", "flight_records",
            "FlightTask", "WindTask"]
