"""Test-suite setup.

Tests are imported with ``--import-mode=importlib`` (pyproject.toml) so that test modules in
different folders may share a basename (``tests/aero/test_kernels.py`` and
``tests/structure/test_kernels.py``). Each test folder is put on ``sys.path`` so its shared
helper modules (``aero_helpers``, ``structure_cases``) import by plain name.
"""

import os
import sys
from pathlib import Path

import pytest

_HERE = Path(__file__).parent
for folder in sorted(p for p in _HERE.iterdir() if p.is_dir() and not p.name.startswith(("_", "."))):
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))


@pytest.fixture(scope="session", autouse=True)
def gustenv_cache_dir(tmp_path_factory):
    """Every test's gustenv disk cache (trims, wind boxes, linear models) in one session
    folder, never the user's ``~/.cache/gustenv``; inherited by subprocesses and vector
    workers through ``$GUSTENV_CACHE_DIR``."""
    path = tmp_path_factory.mktemp("gustenv_cache")
    old = os.environ.get("GUSTENV_CACHE_DIR")
    os.environ["GUSTENV_CACHE_DIR"] = str(path)
    yield path
    if old is None:
        os.environ.pop("GUSTENV_CACHE_DIR", None)
    else:
        os.environ["GUSTENV_CACHE_DIR"] = old
