"""Where the finished LES fields of the paper's cases are: the documented default location.

``les run les/configs/<case>_laptop.toml`` run from the repository root writes
``les_fields/<case>_laptop/<case>_les.h5`` (``output.directory`` of the config, relative to
the working directory). :func:`field_path` returns that path for a case, under ``root``
(default: the environment variable ``LES_FIELDS_ROOT``, else the working directory), so a
driver such as ``gustenv reproduce`` can find the fields without knowing the configs.
"""

from __future__ import annotations

import os

import h5py
import numpy as np
from pathlib import Path

from les.config import Config, load_config

__all__ = ["CASES", "CONFIG_DIR", "case_config_path", "case_field_path", "config_metadata",
           "field_mismatch", "field_path"]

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


#: Metadata keys that identify the physics and numerics of a run (not where or when it ran).
IDENTITY_KEYS = ("case", "u_star", "z0", "seed", "time_offset", "domain_lx", "domain_ly",
                 "domain_lz", "grid_nx", "grid_ny", "grid_nz", "alpha_f", "stages", "equilibrate")


def config_metadata(cfg: Config) -> dict:
    """Case metadata a run of ``cfg`` writes into its field and statistics files."""
    g = cfg.grid
    return dict(case=cfg.case.name, u_star=cfg.case.u_star, z0=cfg.case.z0,
                seed=cfg.numerics.seed, time_offset=cfg.run.spinup, domain_lx=g.lx,
                domain_ly=g.ly, domain_lz=g.lz, grid_nx=g.nx, grid_ny=g.ny, grid_nz=g.nz,
                alpha_f=cfg.numerics.alpha_f, config=cfg.source,
                equilibrate=cfg.run.equilibrate,
                stages=";".join(f"{s.coarsen}x:{s.duration:g}s" for s in cfg.stages),
                generator="les (gustenv) neutral ABL LES, sixth-order compact, RK3")


def field_mismatch(path, cfg: Config) -> list[str]:
    """The identity keys (:data:`IDENTITY_KEYS`) in which the field file ``path`` differs from
    what a run of ``cfg`` writes, as ``"key: file value != config value"``; empty if it is
    that run's field. A file without a key counts as differing in it."""
    want = config_metadata(cfg)
    out = []
    with h5py.File(path, "r") as f:
        for k in IDENTITY_KEYS:
            have = f.attrs.get(k)
            if isinstance(have, bytes):
                have = have.decode()
            elif isinstance(have, np.generic):
                have = have.item()
            same = (have is not None and
                    (have == want[k] if isinstance(want[k], str)
                     else np.isclose(float(have), float(want[k]), rtol=1e-12, atol=0.0)))
            if not same:
                out.append(f"{k}: {have!r} != {want[k]!r}")
    return out
