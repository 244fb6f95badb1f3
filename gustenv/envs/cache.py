"""Caches that keep :meth:`HALEEnv.reset` fast: coupled models and trims.

Building the coupled model and trimming it (seconds to tens of seconds for the default HALE)
are pure functions of the aircraft data and the flight condition, so both are cached in memory
per process and the trim also on disk (:mod:`gustenv.diskcache`: ``<cache_dir>/trim/<key>.pkl``,
the key hashing the gustenv version, the pickled aircraft data with its discretisation,
airspeed, rho, gravity, dt, wake panels and the source text of the sim, aero, structure,
aircraft and wind packages). Asynchronous vector-env workers and fresh interpreters therefore
trim once per machine, not once per process. Only load caches you wrote (pickles).
"""

from __future__ import annotations

import dataclasses
import logging
import pickle
from pathlib import Path

from gustenv._atomic import atomic_path
from gustenv.aircraft import Aircraft, hale
from gustenv.diskcache import cache_dir, cache_key, entry_path
from gustenv.sim import CoupledModel, TrimResult, build_model, trim

__all__ = ["get_model", "get_trim", "trim_key", "cache_dir", "clear_memory_caches"]

log = logging.getLogger(__name__)

_MODELS: dict = {}
_TRIMS: dict = {}


def clear_memory_caches() -> None:
    """Forget the models and trims cached in this process (the disk cache is kept)."""
    _MODELS.clear()
    _TRIMS.clear()


def get_model(aircraft) -> CoupledModel:
    """A coupled model from a preset name, an :class:`~gustenv.aircraft.Aircraft` or a model.

    Preset names are built once per process.
    """
    if isinstance(aircraft, CoupledModel):
        return aircraft
    if isinstance(aircraft, str):
        if aircraft not in _MODELS:
            _MODELS[aircraft] = build_model(hale(aircraft))
        return _MODELS[aircraft]
    if isinstance(aircraft, Aircraft):
        return build_model(aircraft)
    raise ValueError(f"aircraft must be a HALE preset name ('flexible', 'stiff', 'sharpy'), a "
                     f"gustenv.aircraft.Aircraft or a gustenv.sim.CoupledModel; got "
                     f"{type(aircraft).__name__}")


#: The subpackages whose sources a trim depends on.
TRIM_SOURCES = ("sim", "aero", "structure", "aircraft", "wind")


def trim_key(model: CoupledModel, airspeed, rho, gravity, dt, wake_panels) -> str:
    """SHA-256 of the trim's inputs (aircraft data, flight condition, solver source)."""
    return cache_key("trim", TRIM_SOURCES, pickle.dumps(model.aircraft, protocol=4),
                     repr((float(airspeed), float(rho), float(gravity), float(dt),
                           int(wake_panels))))


def get_trim(model: CoupledModel, *, airspeed: float, rho: float, gravity: float, dt: float,
             wake_panels: int, disk=None) -> TrimResult:
    """The trim of ``model``: from memory, else from disk, else computed (and stored).

    Parameters
    ----------
    disk : None, False or path
        ``False`` disables the disk cache; a path overrides ``$GUSTENV_CACHE_DIR``.
    """
    mem_key = (id(model), float(airspeed), float(rho), float(gravity), float(dt),
               int(wake_panels))
    hit = _TRIMS.get(mem_key)
    if hit is not None and hit[0] is model:
        return hit[1]
    key = trim_key(model, airspeed, rho, gravity, dt, wake_panels)
    folder = cache_dir(disk)
    path = entry_path("trim", key, folder) if folder is not None else None
    result = None
    if path is not None and path.exists():
        try:
            with open(path, "rb") as f:
                stored = pickle.load(f)
            result = dataclasses.replace(stored, model=model)
            log.info("trim read from the cache: %s (`gustenv cache clear` removes it)", path)
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, TypeError) as err:
            log.warning("ignoring unreadable trim cache %s (%s)", path, err)
    if result is None:
        result = trim(model, airspeed=airspeed, rho=rho, gravity=gravity, dt=dt,
                      wake_panels=wake_panels)
        if path is not None:
            _write_atomic(path, pickle.dumps(result, protocol=4))
    _TRIMS[mem_key] = (model, result)
    return result


def _write_atomic(path: Path, data: bytes) -> None:
    try:
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            f.write(data)
    except OSError as err:       # a read-only home must not stop an episode
        log.warning("could not write trim cache %s (%s)", path, err)
