"""Argument types and help formatting shared by every ``gustenv`` subcommand.

Each type checks one command-line value as argparse parses it, so a bad value stops the
command before any work, with argparse's usage line, exit code 2 and one message naming the
value and the valid range or choices::

    p.add_argument("--duration", type=positive("s"), default=120.0, help="flight time [s]")
    p.add_argument("--case", type=choice(sorted(CASES), "case"), default="regular")

A misspelt name gets the closest valid ones suggested (:mod:`difflib`). Checks that involve
several arguments (a duration shorter than the time step) raise :class:`UsageError` from the
subcommand before its expensive work; :func:`gustenv.cli.main` prints it the same way.
"""

from __future__ import annotations

import argparse
import difflib
import math
from pathlib import Path
from typing import Callable, Sequence

__all__ = ["HelpFormatter", "UsageError", "choice", "positive", "finite", "at_least",
           "seed", "suggest", "source_or_file"]


class UsageError(ValueError):
    """A combination of command-line values that cannot work (printed like an argparse
    error, exit code 2)."""


class HelpFormatter(argparse.RawDescriptionHelpFormatter,
                    argparse.ArgumentDefaultsHelpFormatter):
    """Plain-text help: descriptions and epilogs as written, each option's default appended
    (omitted where it is ``None``, ``False`` or already in the text)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default is None or action.default is False \
                or action.default is argparse.SUPPRESS or "default" in text:
            return text
        return super()._get_help_string(action)


def suggest(value: str, names: Sequence[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest of ``names`` to ``value`` ('' if none)."""
    close = difflib.get_close_matches(value, list(names), n=2, cutoff=0.6)
    if not close:
        return ""
    return "; did you mean " + " or ".join(repr(c) for c in close) + "?"


def choice(names: Sequence[str], what: str) -> Callable[[str], str]:
    """Type accepting one of ``names``; anything else names the choices and the closest."""
    names = tuple(names)

    def parse(text: str) -> str:
        if text in names:
            return text
        raise argparse.ArgumentTypeError(
            f"unknown {what} {text!r}; valid: {', '.join(names)}{suggest(text, names)}")

    parse.__name__ = what
    return parse


def source_or_file(names: Sequence[str], what: str) -> Callable[[str], str]:
    """Type accepting one of ``names`` or the path of an existing file."""
    names = tuple(names)

    def parse(text: str) -> str:
        if text in names or Path(text).is_file():
            return text
        raise argparse.ArgumentTypeError(
            f"{text!r} is neither a {what} ({', '.join(names)}) nor an existing file"
            f"{suggest(text, names)}")

    parse.__name__ = what
    return parse


def _number(text: str, kind) -> float:
    try:
        value = kind(text)
    except ValueError:
        word = "an integer" if kind is int else "a number"
        raise argparse.ArgumentTypeError(f"{text!r} is not {word}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def finite(unit: str = "") -> Callable[[str], float]:
    """Type accepting any finite float (``unit`` for the messages)."""

    def parse(text: str) -> float:
        return _number(text, float)

    parse.__name__ = f"number [{unit}]" if unit else "number"
    return parse


def positive(unit: str = "", kind=float) -> Callable[[str], float]:
    """Type accepting a finite value > 0."""

    def parse(text: str) -> float:
        value = _number(text, kind)
        if value <= 0:
            raise argparse.ArgumentTypeError(f"must be > 0{' ' + unit if unit else ''}; "
                                             f"got {text}")
        return value

    parse.__name__ = "positive number"
    return parse


def at_least(low, unit: str = "", kind=float) -> Callable[[str], float]:
    """Type accepting a finite value >= ``low``."""

    def parse(text: str) -> float:
        value = _number(text, kind)
        if value < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}{' ' + unit if unit else ''}; "
                                             f"got {text}")
        return value

    parse.__name__ = f"number >= {low}"
    return parse


#: A random-number seed: an integer >= 0 (what numpy.random.default_rng accepts).
seed = at_least(0, kind=int)
