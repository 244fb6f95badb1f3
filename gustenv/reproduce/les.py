"""The LES fields of a reproduction: given files, or fields made with the ``les`` package.

``--les-field mild=F,regular=F,severe=F`` names existing gustenv.wind files (checked before
anything runs). Without it a full run flies the laptop fields where ``les run
les/configs/<case>_laptop.toml`` writes them (:func:`les.fields.field_path`:
``les_fields/<case>_laptop/<case>_les.h5`` under ``$LES_FIELDS_ROOT`` or the working
directory), and its les stage makes any that are missing there (about 35 core-minutes a case);
``--quick`` makes a tiny 32 x 16 x 17 field per case inside the output folder (seconds; a smoke
test of the pipeline, not turbulence to compare with the paper).
"""

from __future__ import annotations

import dataclasses
import json
import logging
from dataclasses import dataclass
from pathlib import Path

from gustenv.reproduce.tasks import field_identity, task_key, write_json

__all__ = ["LesSource", "les_sources", "parse_les_fields", "quick_config"]

CASE_NAMES = ("mild", "regular", "severe")

log = logging.getLogger(__name__)


def parse_les_fields(text: str | None) -> dict:
    """``"mild=a.h5,regular=b.h5"`` -> {case: Path}; every file must open as a field."""
    from gustenv.wind import read_header

    if not text:
        return {}
    out = {}
    for item in (s.strip() for s in text.split(",")):
        if not item:
            continue
        case, sep, path = item.partition("=")
        case = case.strip()
        if not sep or case not in CASE_NAMES or not path.strip():
            raise ValueError(f"--les-field entries are CASE=FILE with CASE in "
                             f"{', '.join(CASE_NAMES)}; got {item!r}")
        p = Path(path.strip())
        if not p.exists():
            raise ValueError(f"LES field for {case!r} not found: {p}")
        try:
            read_header(p)
        except (OSError, ValueError) as exc:
            raise ValueError(f"LES field for {case!r} ({p}) is unreadable: {exc}") from None
        out[case] = p
    return out


def quick_config(case: str, directory):
    """A tiny LES of ``case`` for ``--quick``: 32 x 16 x 17 nodes over 500 x 250 x 100 m,
    400 s of spin-up (about one eddy turnover H/u*), 10 s of snapshots every 0.5 s."""
    from les.config import config_from_dict

    from gustenv.wind import CASES

    c = CASES[case]
    data = {"case": {"name": case, "u_star": c.u_star, "z0": c.z0},
            "domain": {"lx": 500.0, "ly": 250.0, "lz": 100.0, "nx": 32, "ny": 16, "nz": 17},
            "numerics": {"cfl": 0.5, "cfl_max": 1.0, "alpha_f": 0.49, "perturbation": 2.0,
                         "seed": 1},
            "run": {"spinup": 400.0, "duration": 10.0, "progress_every": 100,
                    "checkpoint_every": 100000},
            "output": {"directory": str(directory), "interval": 0.5, "z_max": 30.0,
                       "stats_interval": 5.0}}
    return config_from_dict(data, source="gustenv reproduce --quick")


def laptop_config(case: str, root=None):
    """The les package's laptop config of ``case``, its output folder made absolute under
    ``root`` (default ``$LES_FIELDS_ROOT`` or the working directory)."""
    import os

    from les.config import load_config
    from les.fields import case_config_path

    cfg = load_config(case_config_path(case, "laptop"))
    root = Path(os.environ.get("LES_FIELDS_ROOT", ".") if root is None else root)
    folder = (root / cfg.output.directory).resolve()
    return dataclasses.replace(cfg, output=dataclasses.replace(cfg.output,
                                                               directory=str(folder)))


@dataclass
class LesSource:
    """The LES field of one turbulence case: ``given`` (a file) or made from ``config``."""

    case: str
    field_path: Path
    given: bool
    config: object = None

    @property
    def key_path(self) -> Path:
        return self.field_path.parent / "gustenv_reproduce.json"

    def config_key(self) -> str:
        cfg = {k: v for k, v in self.config.to_dict().items() if k != "output.directory"}
        return task_key({"kind": "les", "config": cfg})

    def ready(self) -> bool:
        """Given, or made with this config: by this stage (its key beside the field) or by
        ``les run`` of the same config (the field's metadata match it)."""
        from les.fields import field_mismatch

        if self.given:
            return True
        if not self.field_path.exists():
            return False
        if self.key_path.exists():
            with open(self.key_path) as f:
                if json.load(f).get("key") == self.config_key():
                    return True
        return not field_mismatch(self.field_path, self.config)

    def identity(self) -> str:
        return field_identity(self.field_path)

    def describe(self) -> str:
        if self.given:
            return f"given: {self.field_path}"
        g = self.config.grid
        state = "done" if self.ready() else "to make"
        return (f"{state}: {g.nx} x {g.ny} x {g.nz} over {g.lx:g} x {g.ly:g} x {g.lz:g} m, "
                f"spin-up {self.config.run.spinup:g} s -> {self.field_path}")

    def make(self) -> dict:
        """Run the LES (resuming from its checkpoint if one is there)."""
        from les import Run

        out = Path(self.config.output.directory)
        restart = (out / "checkpoint.h5").exists()
        res = Run(self.config).execute(restart=restart)
        if res.field_path is None or Path(res.field_path) != self.field_path:
            raise RuntimeError(f"LES of {self.case!r} wrote {res.field_path}, expected "
                               f"{self.field_path}")
        write_json(self.key_path, {"key": self.config_key(), "steps": res.steps,
                                   "wall_per_step": res.wall_per_step})
        return {"task": f"les/{self.case}", "steps": res.steps,
                "wall_s": res.steps * res.wall_per_step}


def les_sources(cases, root, les_fields: str | None, quick: bool) -> list:
    """The LES sources the selected cases need (one per turbulence case)."""
    from les.fields import case_field_path

    given = parse_les_fields(les_fields)
    needed = [c for c in CASE_NAMES if any(k.source == "les" and k.case == c for k in cases)]
    unused = sorted(set(given) - set(needed))
    if unused:
        log.warning("--les-field given for %s, but no selected LES case uses it", unused)
    out = []
    for case in needed:
        if case in given:
            out.append(LesSource(case, given[case], True))
            continue
        if quick:
            cfg = quick_config(case, (Path(root) / "les" / case).resolve())
        else:
            cfg = laptop_config(case)
        out.append(LesSource(case, case_field_path(cfg), False, cfg))
    return out
