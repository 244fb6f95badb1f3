"""The on-disk cache of expensive pure results: trims and Kaimal boxes.

Where: ``$GUSTENV_CACHE_DIR`` if set, else ``~/.cache/gustenv``; inside it ``trim/<key>.pkl``
(pickled :class:`~gustenv.sim.TrimResult`, written by :mod:`gustenv.envs.cache`) and
``wind/kaimal_<key>.h5``, ``wind/mann_<key>.h5`` (gustenv.wind files,
:mod:`gustenv.envs.turbulence`). Only load a cache folder you (or code you trust) wrote: trims
are pickles.

Keys: an entry's name is the SHA-256 of its kind, the gustenv version, the Python and NumPy
versions, the source text of every gustenv subpackage the result depends on, and the
caller's inputs (model data with its discretisation, flight condition, seeds, options). A
different version, model, discretisation or edited solver therefore never meets an old entry;
stale entries are simply never read again (``gustenv cache clear`` removes them).

``gustenv cache info`` lists the folder and its entries, ``gustenv cache clear`` deletes them
(only the files this module names; anything else in the folder is left alone).
"""

from __future__ import annotations

import hashlib
import os
import platform
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["CACHE_ENV", "KINDS", "CacheEntry", "cache_dir", "cache_key", "entry_path",
           "cache_entries", "clear_cache", "add_cache_command"]

#: Environment variable naming the cache folder.
CACHE_ENV = "GUSTENV_CACHE_DIR"

#: Entry kinds: subfolder and file pattern.
KINDS = {"trim": ("trim", "*.pkl"), "wind": ("wind", "kaimal_*.h5"),
         "mann": ("wind", "mann_*.h5")}

_PACKAGE = Path(__file__).resolve().parent
_DIGESTS: dict = {}


def cache_dir(override=None) -> Path | None:
    """The cache folder: ``override`` if a path, ``None`` (disabled) if ``False``, else
    ``$GUSTENV_CACHE_DIR`` or ``~/.cache/gustenv``."""
    if override is False:
        return None
    if override not in (None, True):
        return Path(override)
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "gustenv"


def _source_digest(packages: tuple[str, ...]) -> bytes:
    """SHA-256 of the ``.py`` sources of the named gustenv subpackages (memoised)."""
    if packages not in _DIGESTS:
        h = hashlib.sha256()
        for pkg in sorted(packages):
            for f in sorted((_PACKAGE / pkg).glob("*.py")):
                h.update(f"{pkg}/{f.name}".encode())
                h.update(f.read_bytes())
        _DIGESTS[packages] = h.digest()
    return _DIGESTS[packages]


def cache_key(kind: str, packages: tuple[str, ...], *parts: bytes | str) -> str:
    """The hex SHA-256 naming an entry of ``kind`` computed by the sources of ``packages``
    (e.g. ``("sim", "aero", "structure", "aircraft")``) from the inputs ``parts``."""
    import gustenv

    if kind not in KINDS:
        raise ValueError(f"unknown cache kind {kind!r}; valid: {sorted(KINDS)}")
    h = hashlib.sha256()
    h.update(f"{kind}|gustenv {gustenv.__version__}|python {platform.python_version()}|"
             f"numpy {np.__version__}".encode())
    h.update(_source_digest(tuple(packages)))
    for part in parts:
        h.update(part if isinstance(part, bytes) else str(part).encode())
        h.update(b"\0")
    return h.hexdigest()


def entry_path(kind: str, key: str, folder: Path) -> Path:
    """Where the entry ``key`` of ``kind`` lives under ``folder``."""
    sub, pattern = KINDS[kind]
    return folder / sub / pattern.replace("*", key)


@dataclass(frozen=True)
class CacheEntry:
    """One cached file: its kind, path, size [bytes] and modification time [s since epoch]."""

    kind: str
    path: Path
    size: int
    mtime: float


def cache_entries(folder=None) -> list[CacheEntry]:
    """The entries under ``folder`` (default :func:`cache_dir`), oldest first."""
    folder = cache_dir(folder)
    out = []
    for kind, (sub, pattern) in KINDS.items():
        for p in (folder / sub).glob(pattern):
            try:
                st = p.stat()
            except OSError:          # removed meanwhile
                continue
            out.append(CacheEntry(kind, p, st.st_size, st.st_mtime))
    return sorted(out, key=lambda e: e.mtime)


def clear_cache(folder=None) -> tuple[int, int]:
    """Delete every entry under ``folder`` (default :func:`cache_dir`) and the emptied
    subfolders; other files are kept. Returns (files removed, bytes freed)."""
    folder = cache_dir(folder)
    n = size = 0
    for e in cache_entries(folder):
        e.path.unlink(missing_ok=True)
        n, size = n + 1, size + e.size
    for sub, _ in KINDS.values():
        try:
            (folder / sub).rmdir()
        except OSError:              # absent, or holds other files
            pass
    return n, size


def _mb(nbytes: int) -> str:
    return f"{nbytes / 1e6:.1f} MB"


def _cmd_info(args) -> int:
    folder = cache_dir()
    how = f"from ${CACHE_ENV}" if os.environ.get(CACHE_ENV) else f"default; set ${CACHE_ENV} " \
                                                                    f"to move it"
    entries = cache_entries(folder)
    print(f"gustenv cache: {folder} ({how})")
    for kind, (sub, pattern) in KINDS.items():
        mine = [e for e in entries if e.kind == kind]
        print(f"  {kind:<5} {len(mine):4d} entries {_mb(sum(e.size for e in mine)):>10}  "
              f"{sub}/{pattern}")
    if entries:
        last = time.strftime("%Y-%m-%d %H:%M", time.localtime(entries[-1].mtime))
        print(f"  newest entry written {last}; `gustenv cache clear` deletes them all")
    return 0


def _cmd_clear(args) -> int:
    folder = cache_dir()
    n, size = clear_cache(folder)
    print(f"removed {n} entries ({_mb(size)}) from {folder}")
    return 0


def add_cache_command(subparsers, formatter_class=None):
    """Register ``gustenv cache info|clear`` on an argparse ``subparsers`` object."""
    kw = {"formatter_class": formatter_class} if formatter_class else {}
    p = subparsers.add_parser("cache", help=f"the disk cache of trims and Kaimal boxes "
                              f"(${CACHE_ENV} or ~/.cache/gustenv)", **kw)
    sub = p.add_subparsers(dest="cache_command", required=True)
    sub.add_parser("info", help="where the cache is and what it holds", **kw).set_defaults(
        func=_cmd_info)
    sub.add_parser("clear", help="delete every cached trim and Kaimal box", **kw).set_defaults(
        func=_cmd_clear)
    return p
