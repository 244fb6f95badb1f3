"""The LES wind of a benchmark task: which field file, whether it covers the episodes, and
where in it each episode seed flies.

An LES task flies one time-resolved field (``turbulence="les"``), so its episodes differ only
by where they enter it. :func:`find_les_field` looks for the file: the path given
(``les_field=`` / ``gustenv benchmark --les-field``), else where ``les run
les/configs/<case>_laptop.toml`` writes it (:func:`les.fields.field_path`, under
``$LES_FIELDS_ROOT`` or the working directory, the lookup of ``gustenv reproduce``). A missing
file raises :class:`~gustenv.errors.FieldNotFoundError` naming where it looked and the command
that makes it; there is no fallback wind.

:func:`les_entries` gives every seed of the task (train, validation, test) its own tile of the
field. The field is periodic in x and y (checked); the aircraft heads into the +x mean wind
and crosses ``AIRSPEED * duration`` metres of air (300 m in 30 s), so the x period holds
``n = floor(Lx / 300 m)`` disjoint stretches of air (frozen-air picture, x - U t); lanes
spaced evenly across the y period take one tile per stretch. The train seeds get stretches of
their own and the validation and test seeds the others, so a test episode never crosses air a
train episode crosses, however far it drifts sideways (open loop drifts 47-155 m across the air
in 30 s of LES flight); validation and test seeds share stretches and are apart laterally only. For the
laptop LES field (1000 m x 500 m) and the 46 seeds: 3 stretches of 333 m, train in stretches 0
and 1 of 16 lanes 31.25 m apart (the span is 32 m), test then validation in stretch 2 of lanes
0-9 and 10-13. The LES air also evolves in time, which the frozen picture leaves out.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from gustenv.errors import FieldBoundsError, FieldNotFoundError

__all__ = ["AIRSPEED", "SEMI_SPAN", "find_les_field", "check_les_coverage", "les_entries",
           "les_env_options"]

AIRSPEED = 10.0
"""Trim airspeed of every task [m/s] (the HALEEnv default)."""
SEMI_SPAN = 16.0
"""Semi-span of the HALE wing [m]: the narrowest lane an entry may have."""
Z_MARGIN = (5.0, 15.0)
"""Height the field must cover below and above the flight altitude [m]: the aircraft's own
height (tail, trimmed tip rise) and the altitude deviations of the committed leaderboards
(<= 3.2 m in 30 s)."""


def _make_command(case: str) -> str:
    return f"les run les/configs/{case}_laptop.toml"


def find_les_field(case: str, path=None) -> Path:
    """The LES field file of ``case``: ``path`` if given, else the laptop field's default
    location. FieldNotFoundError (where it looked, how to make it) when it is not there."""
    from les.fields import field_path

    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise FieldNotFoundError(
                f"LES field {str(p)!r} (given as les_field / --les-field) does not exist. Make "
                f"the {case} field with `{_make_command(case)}` (about 25 core-minutes; "
                f"les/README.md) and pass the gustenv.wind file it writes")
        return p
    p = field_path(case)
    if p.is_file():
        return p
    root = os.environ.get("LES_FIELDS_ROOT")
    where = (f"$LES_FIELDS_ROOT={root}" if root is not None else
             f"the working directory {Path.cwd()} ($LES_FIELDS_ROOT is not set)")
    raise FieldNotFoundError(
        f"no LES field of the {case} case: looked for {p.resolve()} (under {where}; no les_field / "
        f"--les-field given). Make it with `{_make_command(case)}` run from that folder "
        f"(about 25 core-minutes; les/README.md), or set LES_FIELDS_ROOT to the folder that "
        f"holds les_fields/, or pass --les-field PATH")


def _period(axis) -> tuple[float, float]:
    """(origin, period) [m] of a uniform periodic axis."""
    return float(axis[0]), float(axis.size * (axis[1] - axis[0]))


def check_les_coverage(header, duration: float, altitude: float = 10.0) -> None:
    """FieldBoundsError unless the field (a :class:`~gustenv.wind.fileformat.FieldHeader`)
    covers an episode of ``duration`` [s] at ``altitude`` [m]: periodic in x and y, snapshots
    from t <= 0 to t >= duration, heights ``Z_MARGIN`` around the altitude."""
    name = header.path
    if not (header.periodic[0] and header.periodic[1]) or header.x.size < 2 or \
            header.y.size < 2:
        raise FieldBoundsError(f"LES field {name}: an LES task needs a field periodic in x and "
                               f"y (periodic = {header.periodic}, {header.x.size} x "
                               f"{header.y.size} points)")
    t0, t1 = float(header.t[0]), float(header.t[-1])
    if header.t.size < 2 or t0 > 0.0 or t1 < duration:
        raise FieldBoundsError(f"LES field {name}: snapshots cover t in [{t0:g}, {t1:g}] s; an "
                               f"episode needs [0, {duration:g}] s")
    lo, hi = altitude - Z_MARGIN[0], altitude + Z_MARGIN[1]
    z0, z1 = float(header.z[0]), float(header.z[-1])
    if z0 > lo or z1 < hi:
        raise FieldBoundsError(f"LES field {name}: heights [{z0:g}, {z1:g}] m; a flight at "
                               f"{altitude:g} m needs [{lo:g}, {hi:g}] m")


def les_entries(train, held_out, header, duration: float) -> dict:
    """seed -> (offset_y, start_x) [m]: one tile of the field per seed, the ``train`` seeds in
    stretches of air that no ``held_out`` (validation, test) seed enters (see the module
    docstring). FieldBoundsError when the field is too small for them."""
    train, held_out = [int(s) for s in train], [int(s) for s in held_out]
    x0, lx = _period(header.x)
    y0, ly = _period(header.y)
    air = AIRSPEED * float(duration)
    n = int(lx // air)
    if n < 2:
        raise FieldBoundsError(f"LES field {header.path}: x period {lx:g} m holds {n} stretch(es)"
                               f" of the {air:g} m of air an episode crosses; train and held-out"
                               f" seeds need at least 2")
    # train stretches k, held-out n - k: the fewest lanes that hold both
    k = min(range(1, n), key=lambda k: max(math.ceil(len(train) / k),
                                           math.ceil(len(held_out) / (n - k))))
    lanes = max(math.ceil(len(train) / k), math.ceil(len(held_out) / (n - k)))
    width = ly / lanes
    if width < SEMI_SPAN:
        raise FieldBoundsError(f"LES field {header.path}: {len(train)} train and "
                               f"{len(held_out)} held-out seeds need {lanes} lanes of the "
                               f"{ly:g} m y period, {width:.3g} m apart; the lanes must be >= "
                               f"the semi-span {SEMI_SPAN:g} m apart")
    stretch = lx / n
    out = {}
    for seeds, first, count in ((train, 0, k), (held_out, k, n - k)):
        for i, s in enumerate(seeds):
            lane, slot = divmod(i, count)
            # heading -x from start_x, the aircraft crosses [start_x - air, start_x] of air
            out[s] = (y0 + (lane + 0.5) * width,
                      x0 + (first + slot + 0.5) * stretch + 0.5 * air)
    return out


def les_env_options(task, path=None, duration: float | None = None) -> dict:
    """The ``les_field`` argument of HALEEnv for ``task``: the file found by
    :func:`find_les_field`, checked by :func:`check_les_coverage`, and the entries of every
    seed of the task (fixed by the task's own duration, whatever ``duration`` is flown)."""
    from gustenv.wind import read_header

    p = find_les_field(task.case, path)
    header = read_header(p)
    check_les_coverage(header, task.duration if duration is None else float(duration))
    entries = les_entries(task.train_seeds, (*task.test_seeds, *task.validation_seeds),
                          header, task.duration)
    return {"path": str(p), "entries": entries}
