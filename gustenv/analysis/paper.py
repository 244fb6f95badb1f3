"""The seed paper's simulation matrix (its table 3) and flight conditions, as data.

Deskos, del Carre & Palacios, section 5.2: every case is 120 s of open-loop flight (elevator
and thrust held at trim) at dt = 0.025 s, starting level at the reference height of 10 m,
heading into the mean wind. L11-L35 fly through the LES field of their turbulence case (first
digit 1 mild, 2 regular, 3 severe) with the mid-wing starting at the lateral offset Y of the
second digit from the centre of the LES domain; K1-K3 through a Kaimal box and VK1-VK3 through a
von Kármán box of the same case. The flexible HALE flies all 21 cases; the stiff one the 15 LES
cases (section 5.3) and, optionally, the rest.

The paper gives no seeds for its stochastic boxes; ours are fixed here (:data:`SEEDS`).
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass

import numpy as np

from gustenv.wind import CASES

__all__ = ["PaperCase", "MATRIX", "FLIGHT", "FlightConditions", "SEEDS", "AIRCRAFT",
           "Y_OFFSETS", "SOURCES", "CASES_TI", "select_cases", "select_aircraft", "paper_case",
           "flies"]

SOURCES = ("les", "kaimal", "vonkarman")
"""Turbulence sources of the matrix, in the paper's order of figures (LES, Kaimal, von Kármán)."""

Y_OFFSETS = (0.0, 10.0, 50.0, 200.0, -200.0)
"""Initial lateral offsets Y [m] of the LES cases (second digit 1..5), table 3."""

SEEDS = {"mild": 1, "regular": 2, "severe": 3}
"""Seeds of our Kaimal and von Kármán realisations per turbulence case (not in the paper)."""

AIRCRAFT = ("flexible", "stiff", "sharpy")
"""HALE presets the matrix can fly (:func:`gustenv.aircraft.hale`)."""


@dataclass(frozen=True)
class FlightConditions:
    """Conditions common to every case (section 5.2).

    Attributes
    ----------
    duration, dt : float
        Flight time and time step [s].
    altitude : float
        Initial height of the reference point [m].
    airspeed : float
        Trim airspeed [m/s] (the HALE's design point).
    heading : float
        Initial heading [rad] counter-clockwise from +x_G: pi, into a mean wind along +x.
    """

    duration: float = 120.0
    dt: float = 0.025
    altitude: float = 10.0
    airspeed: float = 10.0
    heading: float = float(np.pi)


FLIGHT = FlightConditions()


@dataclass(frozen=True)
class PaperCase:
    """One row of the paper's table 3.

    Attributes
    ----------
    name : str
        ``"L23"``, ``"K1"``, ``"VK3"`` ...
    source : {"les", "kaimal", "vonkarman"}
    case : {"mild", "regular", "severe"}
    y0 : float
        Initial lateral offset Y of the mid-wing [m] (LES: from the domain centre; 0 otherwise).
    U10, TI : float
        The paper's mean wind at 10 m [m/s] and turbulence intensity [%] (table 3).
    """

    name: str
    source: str
    case: str
    y0: float
    U10: float
    TI: float

    @property
    def seed(self) -> int:
        """Seed of the stochastic box (-1 for LES: the field file is deterministic)."""
        return -1 if self.source == "les" else SEEDS[self.case]


def _matrix() -> tuple:
    rows = []
    for digit, case in enumerate(("mild", "regular", "severe"), start=1):
        c = CASES[case]
        for k, y in enumerate(Y_OFFSETS, start=1):
            rows.append(PaperCase(f"L{digit}{k}", "les", case, y, c.U10, 100 * c.TI))
    for prefix, source in (("K", "kaimal"), ("VK", "vonkarman")):
        for digit, case in enumerate(("mild", "regular", "severe"), start=1):
            c = CASES[case]
            rows.append(PaperCase(f"{prefix}{digit}", source, case, 0.0, c.U10, 100 * c.TI))
    return tuple(rows)


MATRIX: tuple = _matrix()
"""The 21 cases of table 3, in the paper's order (L11..L35, K1..K3, VK1..VK3)."""

_BY_NAME = {c.name: c for c in MATRIX}


def paper_case(name: str) -> PaperCase:
    """The table-3 row called ``name``."""
    if name not in _BY_NAME:
        raise ValueError(f"unknown case {name!r}; valid: {', '.join(_BY_NAME)}")
    return _BY_NAME[name]


def select_cases(patterns: str | None = None) -> tuple:
    """Cases matching comma-separated shell patterns (``"L2*,VK*"``), in table order.

    ``None`` or ``"all"`` selects all 21. A pattern that matches nothing raises ValueError
    listing the valid names.
    """
    if patterns is None or patterns.strip() in ("", "all"):
        return MATRIX
    chosen = set()
    for pat in (p.strip() for p in patterns.split(",")):
        if not pat:
            continue
        hit = {c.name for c in MATRIX if fnmatch.fnmatchcase(c.name, pat)}
        if not hit:
            raise ValueError(f"case pattern {pat!r} matches no case; valid: "
                             f"{', '.join(_BY_NAME)}")
        chosen |= hit
    return tuple(c for c in MATRIX if c.name in chosen)


def select_aircraft(names: str | None = None) -> tuple:
    """Aircraft presets from a comma-separated list (default ``"flexible,stiff"``)."""
    items = tuple(n.strip() for n in (names or "flexible,stiff").split(",") if n.strip())
    bad = [n for n in items if n not in AIRCRAFT]
    if bad or not items:
        raise ValueError(f"unknown aircraft {bad or names!r}; valid: {', '.join(AIRCRAFT)}")
    return tuple(dict.fromkeys(items))


def flies(case: PaperCase, aircraft: str, stiff_all: bool = False) -> bool:
    """Whether the paper's matrix flies ``case`` with ``aircraft``: the flexible (and the
    SHARPy-data) HALE all 21 cases, the stiff one the LES cases (all with ``stiff_all``)."""
    return aircraft != "stiff" or case.source == "les" or stiff_all


CASES_TI = {name: (c.U10, 100 * c.TI) for name, c in CASES.items()}
"""case -> the paper's (U10 [m/s], TI [%]) of table 1."""
