"""Where the finished LES fields of the paper's cases are: the documented default location.

``les run les/configs/<case>_laptop.toml`` run from the repository root writes
``les_fields/<case>_laptop/<case>_les.h5`` (``output.directory`` of the config, relative to
the working directory). :func:`field_path` returns that path for a case, under ``root``
(default: the environment variable ``LES_FIELDS_ROOT``, else the working directory), so a
driver such as ``gustenv reproduce`` can find the fields without knowing the configs.
"""

from __future__ import annotations

import os
from pathlib import Path

from les.config import Config, load_config

__all__ = ["CASES", "CONFIG_DIR", "case_config_path", "case_field_path", "field_path"]

#: The seed paper's three turbulence cases (table 1).
CASES = ("mild", "regular", "severe")

#: The shipped configs (``les/configs``).
CONFIG_DIR = Path(__file__).resolve().parent / "configs"


def case_config_path(case: str, resolution: str = "laptop") -> Path:
    """The shipped config ``les/configs/<case>_<resolution>.toml``."""
    if case not in CASES:
        raise ValueError(f"unknown LES case {case!r}; valid cases: {list(CASES)}")
    if resolution not in ("laptop", "full"):
        raise ValueError(f"resolution must be 'laptop' or 'full', got {resolution!r}")
    return CONFIG_DIR / f"{case}_{resolution}.toml"


def case_field_path(cfg: Config, root=None) -> Path:
    """The field file a config writes: ``<root>/<output.directory>/<case>_les.h5``."""
    folder = Path(cfg.output.directory)
    if root is not None and not folder.is_absolute():
        folder = Path(root) / folder
    return folder / f"{cfg.case.name}_les.h5"


def field_path(case: str, resolution: str = "laptop", root=None) -> Path:
    """Default path of the finished field of ``case`` (it may not exist yet).

    Parameters
    ----------
    case : str
        ``"mild"``, ``"regular"`` or ``"severe"``.
    resolution : str
        ``"laptop"`` (128 × 64 × 65) or ``"full"`` (the paper's grid).
    root : path, optional
        Folder the run was started in; default ``$LES_FIELDS_ROOT`` or the working directory.
    """
    root = os.environ.get("LES_FIELDS_ROOT", ".") if root is None else root
    return case_field_path(load_config(case_config_path(case, resolution)), root=root)
