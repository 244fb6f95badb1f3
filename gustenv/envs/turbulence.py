"""Turbulence sources of the environment: which wind field an episode flies through.

A :class:`TurbulenceSource` turns the env's ``turbulence`` argument into a wind field per
episode. Stochastic sources (von Kármán, Kaimal, Mann) draw a realisation seed from the env's
``np_random`` at every reset; realisations are cached in memory by
``(source, case, seed, options)`` so a seed seen before costs nothing (a Kaimal box takes
~0.4 s to synthesise, a Mann box ~2 s); Kaimal and Mann boxes are also kept on disk
(:mod:`gustenv.diskcache`: ``<cache_dir>/wind/kaimal_<key>.h5`` or ``mann_<key>.h5``, keyed
by the gustenv version, the case, seed, options and the wind package's source) and always
flown from that file,
so every process flies bit-identical data and async workers synthesise each seed once. With ``pool_size = n`` the seed is drawn from ``range(n)`` so that after
the first ``n`` resets every reset is a cache hit; ``pool_size=None`` draws a fresh 31-bit seed
every reset.
"""

from __future__ import annotations

import logging
from collections import OrderedDict
from pathlib import Path

import numpy as np

from gustenv.diskcache import cache_dir, cache_key, entry_path
from gustenv.wind import CASES, UniformWind, WindField, kaimal, mann, open_field, von_karman
from gustenv.wind.field import GridField

__all__ = ["TurbulenceSource", "SOURCES", "LES_HELP"]

SOURCES = ("none", "vonkarman", "kaimal", "mann", "les")

LES_HELP = ("turbulence='les' needs a 3D LES wind-field file: pass les_field='path/to/field.h5'. "
            "Make one with the les package, e.g. `les run les/configs/regular_laptop.toml` "
            "(see les/README.md; `les info <config>` estimates its cost), then point les_field "
            "at the gustenv.wind HDF5 file it writes.")

log = logging.getLogger(__name__)

_FIELDS: OrderedDict = OrderedDict()
_MAX_CACHED = 32


def _cached(key, make):
    if key in _FIELDS:
        _FIELDS.move_to_end(key)
        return _FIELDS[key]
    field = make()
    _FIELDS[key] = field
    while len(_FIELDS) > _MAX_CACHED:
        _FIELDS.popitem(last=False)
    return field


def _freeze(options: dict) -> tuple:
    out = []
    for k in sorted(options):
        v = options[k]
        if isinstance(v, np.ndarray):
            v = ("array", v.shape, v.tobytes())
        elif isinstance(v, (list, tuple)):
            v = tuple(np.asarray(v, dtype=float).ravel().tolist())
        out.append((k, v))
    return tuple(out)


class TurbulenceSource:
    """The env's wind, resolved once at construction.

    Parameters
    ----------
    turbulence : str, path or WindField
        ``"none"``, ``"vonkarman"``, ``"kaimal"``, ``"mann"``, ``"les"``, a path to a wind
        file :func:`~gustenv.wind.open_field` reads, or any :class:`~gustenv.wind.WindField`.
    case : str
        ``"mild"``, ``"regular"`` or ``"severe"``.
    options : dict
        Extra keyword arguments of :func:`~gustenv.wind.von_karman` / :func:`~gustenv.wind.kaimal`
        / :func:`~gustenv.wind.mann`
        (e.g. ``duration``, ``y``, ``z``); for files, ``mode`` and ``method`` of
        :func:`~gustenv.wind.open_field`.
    les_field : path, optional
        The field file for ``turbulence="les"``.
    pool_size : int or None
        Number of distinct stochastic realisations (see the module docstring).
    disk : None, False or path
        Cache folder for Kaimal boxes (None: ``$GUSTENV_CACHE_DIR`` or ~/.cache/gustenv;
        False: memory only).
    """

    def __init__(self, turbulence, case: str = "regular", options: dict | None = None,
                 les_field=None, pool_size: int | None = 16, disk=None):
        if case not in CASES:
            raise ValueError(f"unknown turbulence case {case!r}; valid: {sorted(CASES)}")
        if pool_size is not None and (int(pool_size) != pool_size or pool_size < 1):
            raise ValueError(f"turbulence_pool must be None or an integer >= 1; got "
                             f"{pool_size!r}")
        self.case = case
        self.options = dict(options or {})
        self.pool_size = None if pool_size is None else int(pool_size)
        self.fixed: WindField | None = None
        self.disk = disk
        if isinstance(turbulence, WindField):
            self.kind = "wind"
            self.fixed = turbulence
        elif isinstance(turbulence, Path) or (isinstance(turbulence, str)
                                              and turbulence not in SOURCES):
            path = Path(turbulence)
            if not path.exists():
                raise ValueError(f"turbulence {str(turbulence)!r} is neither one of {SOURCES} "
                                 f"nor an existing wind-field file")
            self.kind = "file"
            self.fixed = open_field(path, **self.options)
        elif turbulence == "les":
            if les_field is None:
                raise ValueError(LES_HELP)
            path = Path(les_field)
            if not path.exists():
                raise ValueError(f"les_field {str(les_field)!r} does not exist. " + LES_HELP)
            self.kind = "les"
            self.fixed = open_field(path, **self.options)
        elif turbulence == "none":
            self.kind = "none"
            mean = self.options.get("mean_wind", CASES[case].U10)
            self.fixed = UniformWind((float(mean), 0.0, 0.0))
        elif turbulence in ("vonkarman", "kaimal", "mann"):
            self.kind = turbulence
        else:
            raise ValueError(f"turbulence must be one of {SOURCES}, a field-file path or a "
                             f"WindField; got {turbulence!r}")
        if les_field is not None and self.kind != "les":
            raise ValueError(f"les_field is only used with turbulence='les'; got turbulence="
                             f"{turbulence!r}")

    @property
    def stochastic(self) -> bool:
        return self.kind in ("vonkarman", "kaimal", "mann")

    def draw(self, rng: np.random.Generator) -> tuple[WindField, int]:
        """A field for a new episode and its realisation seed (-1 when deterministic)."""
        if not self.stochastic:
            return self.fixed, -1
        if self.pool_size is None:
            seed = int(rng.integers(0, 2**31 - 1))
        else:
            seed = int(rng.integers(0, self.pool_size))
        return self.realisation(seed), seed

    def realisation(self, seed: int) -> WindField:
        """The cached stochastic field of ``seed``."""
        key = (self.kind, self.case, int(seed), _freeze(self.options))
        if self.kind == "vonkarman":
            return _cached(key, lambda: von_karman(self.case, seed=int(seed), **self.options))
        return _cached(key, lambda: self._box_from_disk(key, int(seed)))

    def _box_from_disk(self, key, seed: int) -> WindField:
        make, kind = (kaimal, "wind") if self.kind == "kaimal" else (mann, "mann")
        folder = cache_dir(self.disk)
        if folder is None:
            return make(self.case, seed=seed, **self.options)
        path = entry_path(kind, cache_key(kind, ("wind",), repr(key)), folder)
        if path.exists():
            log.info("%s box (case %s, seed %d) read from the cache: %s", self.kind, self.case,
                     seed, path)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            make(self.case, seed=seed, **self.options).save(path)
        return open_field(path, mode="memmap")

    @staticmethod
    def time_limit(field: WindField) -> float:
        """Last time [s] at which ``field`` is defined (inf for frozen or steady fields)."""
        if isinstance(field, GridField) and field.t.size > 1:
            return float(field.t[-1])
        return float("inf")
