"""numba's first run: the kernel list for parallel compilation and the workers that fill the
on-disk cache (gustenv.compilation, issue 16)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core import sigutils
from numba.core.dispatcher import Dispatcher

from gustenv import compilation
from gustenv.compilation import first_run_kernels, precompile

ROOT = Path(__file__).resolve().parent.parent


def test_first_run_kernels_name_existing_kernels_and_signatures():
    """Every listed kernel is a module-level numba dispatcher, every signature parses back to
    the numba types it was written from, and the recorded compile times add up to the first
    run's (benchmarks/README.md "First run": 100-200 CPU s on the project machine)."""
    entries = first_run_kernels()
    assert len(entries) > 20
    for e in entries:
        disp = compilation._dispatcher(e["kernel"])
        assert isinstance(disp, Dispatcher), e["kernel"]
        for sig in e["signatures"]:
            assert repr(sigutils.normalize_signature(sig)[0]) == sig
    assert 50 < compilation.first_run_cpu_s(entries) < 400


def test_precompile_fills_the_cache_in_worker_processes(tmp_path, monkeypatch):
    """Split over 2 cores by recorded time, this process takes the longest entry (a kernel
    that cannot compile for its signature: reported, not raised) and one spawned worker the
    two others, which it writes to its $NUMBA_CACHE_DIR; on a single core nothing is done."""
    real = "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))"
    listed = tmp_path / "kernels.json"
    listed.write_text(json.dumps([
        {"kernel": "gustenv.structure.rotations:cross", "signatures": [real], "cpu_s": 1.0},
        {"kernel": "gustenv.structure.rotations:quat_mul", "signatures": [real], "cpu_s": 1.0},
        {"kernel": "gustenv.structure.rotations:skew", "signatures": ["(unicode_type,)"],
         "cpu_s": 5.0}]))
    monkeypatch.setattr(compilation, "_cached", lambda disp, sig: False)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    monkeypatch.setenv(compilation.PRECOMPILE_ENV, "1")
    assert precompile(workers=1, path=listed) is None
    started = []
    res = precompile(workers=2, path=listed, on_start=lambda n, s: started.append((n, s)))
    assert started == [(2, 5.0)]
    assert res.kernels == 3 and res.workers == 2
    assert len(res.cpu_s) == 2 and res.cpu_s[1] > 0.0   # this share, the worker's process
    assert res.failed == ("gustenv.structure.rotations:skew",)
    names = sorted(p.name.split("-")[0] for p in (tmp_path / "numba").rglob("*.nbi"))
    assert names == ["rotations.cross", "rotations.quat_mul"]
    code = ("import numpy as np; from gustenv.structure.rotations import cross; "
            "a = np.ones(3); cross(a, a); print(sum(cross.stats.cache_hits.values()))")
    loaded = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True, check=True).stdout
    assert loaded.strip() == "1"                 # a later process loads the worker's kernel
    monkeypatch.setenv(compilation.PRECOMPILE_ENV, "0")
    assert precompile(workers=2, path=listed) is None


def test_precompile_refuses_zero_workers():
    with pytest.raises(ValueError, match="workers = 0"):
        precompile(workers=0)


@pytest.mark.slow
def test_first_run_kernels_match_readme_command_1(tmp_path):
    """The list is what README command 1 calls from Python: every listed signature is still
    called (none stale after an argument type changed) and every kernel called is listed
    (else its first run compiles it in one process: rerun ``python -m gustenv.compilation
    record``). A listed kernel may also be called with a signature the record run compiled
    inside another kernel (then in the cache with it). A fresh interpreter flies README
    command 1 on the current numba cache with the workers off."""
    out = tmp_path / "kernels.json"
    env = dict(os.environ, GUSTENV_CACHE_DIR=str(tmp_path / "cache"),
               **{compilation.PRECOMPILE_ENV: "0"})
    code = ("import sys, json; from gustenv.compilation import KernelTimer, README_COMMAND_1; "
            "from gustenv.cli import main\n"
            "with KernelTimer() as t:\n"
            "    assert main(['-q', *README_COMMAND_1]) == 0\n"
            "json.dump(t.first_run_kernels(), open(sys.argv[1], 'w'))")
    subprocess.run([sys.executable, "-c", code, str(out)], env=env, cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    listed = {(e["kernel"], s) for e in first_run_kernels() for s in e["signatures"]}
    called = {(e["kernel"], s) for e in json.loads(out.read_text()) for s in e["signatures"]}
    assert listed <= called, sorted(listed - called)
    assert {k for k, _ in called} <= {k for k, _ in listed}, sorted(called - listed)
