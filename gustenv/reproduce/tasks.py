"""The work of a reproduction, as keyed tasks: wind boxes, LES fields and flights.

Every output file carries a key, the SHA-256 of its task specification, the gustenv version
and the identity of the wind it was made from. A stage skips a task whose output exists with
the same key and recomputes one whose key differs (another version, other settings, another
wind field), so a folder never mixes results of different versions. Outputs are written under
a temporary name and renamed (:func:`gustenv._atomic.atomic_path`).

Layout of the output folder::

    wind/<source>_<case>.h5       Kaimal and von Kármán boxes (gustenv.wind format)
    les/<case>/                   --quick: the tiny LES runs made by the les stage (field
                                  <case>_les.h5); full runs use les.fields.field_path(case)
    runs/<aircraft>/<case>.h5     flights (gustenv.run format; attrs: key, status, ...)
    runs/<aircraft>/<case>.json   the flight's wall time and how it ended
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import h5py
import numpy as np

import gustenv
from gustenv._atomic import atomic_path
from gustenv.analysis.paper import FLIGHT, PaperCase
from gustenv.errors import ConvergenceError, GustenvError

__all__ = ["Settings", "WindTask", "FlightTask", "task_key", "file_key", "field_identity",
           "run_wind_task", "run_flight_task", "wind_tasks", "flight_tasks", "KAIMAL_DY"]

log = logging.getLogger(__name__)

KAIMAL_DY = 50.0 / 31
"""Lateral spacing of the Kaimal planes [m]: the paper's 32 points over 50 m."""


@dataclass(frozen=True)
class Settings:
    """What a reproduction flies (all defaults: the paper's full matrix).

    Attributes
    ----------
    duration, dt : float
        Flight time and step [s].
    kaimal_width : float
        Width of the Kaimal plane centred on the flight's start [m] (lateral drift room: open
        loop, the flexible HALE turns by 30–50° in Kaimal turbulence and left a 400 m plane
        at its edge, |y| = 200 m, after 52–72 s of the 120 s flights).
    box_duration : float
        Record length of the Kaimal and von Kármán boxes [s]: the periodic box is
        U10 * box_duration long, more than the 1,200 m of air a 120 s flight crosses.
    kaimal_height : float
        Top of the Kaimal plane [m] (32 rows from height/32, as the paper).
    quick : bool
        A smoke run (short flights, small LES fields): marked as such in the report.
    """

    duration: float = FLIGHT.duration
    dt: float = FLIGHT.dt
    kaimal_width: float = 1000.0
    box_duration: float = 300.0
    kaimal_height: float = 50.0
    quick: bool = False

    @classmethod
    def quick_run(cls) -> "Settings":
        return cls(duration=6.0, kaimal_width=100.0, box_duration=40.0, quick=True)


def task_key(spec: dict, wind: str = "") -> str:
    """SHA-256 of a task's specification, the gustenv version and its wind's identity."""
    blob = json.dumps({"spec": spec, "version": gustenv.__version__, "wind": wind},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def file_key(path) -> str | None:
    """The ``key`` attribute of an HDF5 output (None if missing or unreadable)."""
    try:
        with h5py.File(path, "r") as f:
            k = f.attrs.get("key")
    except (OSError, FileNotFoundError):
        return None
    return k.decode() if isinstance(k, bytes) else k


def field_identity(path) -> str:
    """Identity of a wind-field file independent of its name and location: its size, the
    SHA-256 of its first and last MiB, and its header attributes."""
    from gustenv.wind import read_header

    path = Path(path)
    head = read_header(path)
    size = path.stat().st_size
    h = hashlib.sha256(str(size).encode())
    with open(path, "rb") as f:
        h.update(f.read(1 << 20))
        f.seek(max(0, size - (1 << 20)))
        h.update(f.read())
    h.update(repr(sorted((k, str(v)) for k, v in head.attrs.items())).encode())
    return h.hexdigest()


# ---------------------------------------------------------------------------- wind boxes
@dataclass(frozen=True)
class WindTask:
    """One stochastic box: ``source`` in {kaimal, vonkarman} for one turbulence case."""

    source: str
    case: str
    seed: int
    settings: Settings

    @property
    def name(self) -> str:
        return f"{self.source}_{self.case}"

    def path(self, root) -> Path:
        return Path(root) / "wind" / f"{self.name}.h5"

    def spec(self) -> dict:
        s = self.settings
        spec = {"kind": "wind", "source": self.source, "case": self.case, "seed": self.seed,
                "duration": s.box_duration}
        if self.source == "kaimal":
            spec.update(width=s.kaimal_width, dy=KAIMAL_DY, height=s.kaimal_height, nz=32,
                        dt=0.25, coherence="u")
        else:
            spec.update(dt=0.05, height_ref=10.0)
        return spec

    @property
    def key(self) -> str:
        return task_key(self.spec())

    def grid(self):
        """(y, z) of the Kaimal plane: centred on y = 0, the paper's spacing."""
        from gustenv.wind import default_grid

        s = self.settings
        ny = int(round(s.kaimal_width / KAIMAL_DY)) + 1
        return default_grid(ny=ny, nz=32, width=(ny - 1) * KAIMAL_DY, height=s.kaimal_height)


def wind_tasks(cases, settings: Settings) -> list:
    """The boxes the selected cases need, one per (source, turbulence case)."""
    seen = {}
    for c in cases:
        if c.source in ("kaimal", "vonkarman"):
            seen.setdefault((c.source, c.case), WindTask(c.source, c.case, c.seed, settings))
    return list(seen.values())


def run_wind_task(task: WindTask, root) -> dict:
    """Synthesise and write one box (atomic); returns its record."""
    from gustenv.wind import kaimal, von_karman

    t0 = time.perf_counter()
    s = task.settings
    if task.source == "kaimal":
        y, z = task.grid()
        box = kaimal(task.case, y=y, z=z, duration=s.box_duration, dt=0.25, coherence="u",
                     seed=task.seed)
    elif task.source == "vonkarman":
        box = von_karman(task.case, duration=s.box_duration, dt=0.05, seed=task.seed)
    else:
        raise ValueError(f"wind source must be 'kaimal' or 'vonkarman'; got {task.source!r}")
    path = task.path(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    box.save(path, key=task.key)
    return {"task": task.name, "wall_s": time.perf_counter() - t0}


# ---------------------------------------------------------------------------- flights
@dataclass(frozen=True)
class FlightTask:
    """One flight of the matrix: an aircraft through the wind of a case.

    ``wind_path`` is the box or LES field file; ``wind_id`` its identity (the box's key or
    :func:`field_identity` of an LES file).
    """

    case: PaperCase
    aircraft: str
    wind_path: str
    wind_id: str
    settings: Settings = field(default_factory=Settings)

    @property
    def name(self) -> str:
        return f"{self.aircraft}/{self.case.name}"

    def path(self, root) -> Path:
        return Path(root) / "runs" / self.aircraft / f"{self.case.name}.h5"

    def spec(self) -> dict:
        s = self.settings
        return {"kind": "flight", "case": asdict(self.case), "aircraft": self.aircraft,
                "duration": s.duration, "dt": s.dt, "altitude": FLIGHT.altitude,
                "airspeed": FLIGHT.airspeed, "heading": FLIGHT.heading, "controls": "trim"}

    @property
    def key(self) -> str:
        return task_key(self.spec(), self.wind_id)


def flight_tasks(cases, aircraft, wind_files: dict, settings: Settings,
                 stiff_all: bool = False) -> list:
    """Flights of ``cases`` x ``aircraft`` (the stiff HALE only on LES cases unless
    ``stiff_all``); ``wind_files`` maps (source, case) -> (path, identity)."""
    from gustenv.analysis.paper import flies

    out = []
    for a in aircraft:
        for c in cases:
            if not flies(c, a, stiff_all):
                continue
            path, ident = wind_files[(c.source, c.case)]
            out.append(FlightTask(c, a, str(path), ident, settings))
    return out


def start_position(task: FlightTask, field) -> tuple:
    """Initial reference-point position in G [m]: x and y at the centre of an LES field's
    horizontal extent plus the case's offset Y (x = y = 0 in a box), at 10 m."""
    if task.case.source == "les":
        (x0, x1), (y0, y1), _ = field.extent
        return (0.5 * (x0 + x1), 0.5 * (y0 + y1) + task.case.y0, FLIGHT.altitude)
    return (0.0, task.case.y0, FLIGHT.altitude)


def run_flight_task(task: FlightTask, root) -> dict:
    """Fly one case open loop and write its run file (atomic), partial on failure.

    A ConvergenceError or a wind-field failure (leaving the field) ends the flight: the
    record so far is saved with ``status = "failed"`` and the error, step and residuals.
    Returns the run's record (also written beside it as JSON). BLAS is held to one thread
    for the whole flight (set-up included), so a flight in the calling process and one in a
    single-threaded worker give the same bits.
    """
    from gustenv._threads import single_threaded_blas

    with single_threaded_blas():
        return _fly(task, root)


def _fly(task: FlightTask, root) -> dict:
    from gustenv.envs.cache import get_model, get_trim
    from gustenv.sim import Recorder, Simulation
    from gustenv.wind import open_field

    s = task.settings
    t0 = time.perf_counter()
    wind = open_field(task.wind_path, mode="memmap")
    model = get_model(task.aircraft)
    trim = get_trim(model, airspeed=FLIGHT.airspeed, rho=1.225, gravity=9.81, dt=s.dt,
                    wake_panels=20)
    t_trim = time.perf_counter() - t0
    pos = start_position(task, wind)
    sim = Simulation(model, wind=wind, dt=s.dt, airspeed=FLIGHT.airspeed, position=pos,
                     heading=FLIGHT.heading, trim_result=trim)
    rec = Recorder(spanwise=True, key=task.key, case=task.case.name, aircraft=task.aircraft,
                   source=task.case.source, turbulence_case=task.case.case,
                   seed=task.case.seed, y_offset=task.case.y0, dt=s.dt, duration=s.duration,
                   start_position=np.asarray(pos), gustenv_version=gustenv.__version__,
                   trim_alpha=trim.alpha, trim_elevator=trim.elevator, trim_thrust=trim.thrust)
    n = int(round(s.duration / s.dt))
    status, error, info = "completed", "", {}
    rec.record(sim)
    t1 = time.perf_counter()
    try:
        for _ in range(n):
            sim.step()
            rec.record(sim)
    except ConvergenceError as exc:
        status, error = "failed", f"{type(exc).__name__}: {exc}"
        info = {"failed_step": exc.step, "residuals": exc.residuals[-8:]}
    except (GustenvError, ValueError) as exc:
        status, error = "failed", f"{type(exc).__name__}: {exc}"
        info = {"failed_step": len(sim.fsi_history) + 1}
    fly_wall = time.perf_counter() - t1
    rec.attrs.update(status=status, error=error, t_end=sim.t,
                     failed_step=int(info.get("failed_step", -1)),
                     residuals=np.asarray(info.get("residuals", []), dtype=float))
    path = task.path(root)
    rec.save(path)
    record = {"task": task.name, "key": task.key, "status": status, "error": error,
              "t_end": sim.t, "steps": len(sim.fsi_history), **info,
              "mean_fsi": float(np.mean(sim.fsi_history)) if sim.fsi_history else float("nan"),
              "wall_s": time.perf_counter() - t0, "trim_s": t_trim, "fly_s": fly_wall,
              "s_per_step": fly_wall / max(len(sim.fsi_history), 1), "pid": os.getpid()}
    write_json(path.with_suffix(".json"), record)
    return record


def write_json(path, data) -> Path:
    """Write ``data`` as JSON, atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w") as f:
            json.dump(data, f, indent=1, default=_jsonable)
    return path


def _jsonable(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return str(v)
