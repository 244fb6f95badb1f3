"""`gustenv reproduce`: plans, bad input, keyed resumable stages, determinism (issue 19)."""

import os

import h5py
import numpy as np
import pytest

import gustenv
from gustenv.cli import main
from gustenv.reproduce import Settings, make_plan, run_stages
from gustenv.reproduce.runner import describe, task_status
from gustenv.wind import UniformWind

TINY = Settings(duration=0.1, kaimal_width=40.0, box_duration=20.0, quick=True)


def test_bad_names_and_les_fields_fail_before_anything_runs(tmp_path):
    """Unknown cases/aircraft list the valid names; a missing or unreadable LES field raises
    while planning (an unused one is only warned about), and nothing is written."""
    out = tmp_path / "out"
    with pytest.raises(ValueError, match="valid: L11, L12"):
        make_plan(out, cases="X*")
    with pytest.raises(ValueError, match="valid: flexible, stiff, sharpy"):
        make_plan(out, aircraft="flexible,glider")
    with pytest.raises(ValueError, match="not found"):
        make_plan(out, cases="L2*", les_fields=f"regular={tmp_path / 'none.h5'}")
    junk = tmp_path / "junk.h5"
    junk.write_text("not a field")
    with pytest.raises(ValueError, match="unreadable"):
        make_plan(out, cases="L2*", les_fields=f"regular={junk}")
    with pytest.raises(ValueError, match="CASE=FILE"):
        make_plan(out, cases="L2*", les_fields=f"windy={junk}")
    good = tmp_path / "uniform.h5"
    UniformWind((5.0, 0.0, 0.0)).save(good)
    assert make_plan(out, cases="K*", les_fields=f"regular={good}").les == []   # unused: warned
    assert make_plan(out, cases="L2*", les_fields=f"regular={good}").les[0].given
    assert not out.exists()
    assert main(["reproduce", "-o", str(out), "--cases", "Q1"]) == 2


def test_wind_stage_is_keyed_resumable_and_version_aware(tmp_path, monkeypatch):
    """A box is made once; a second run skips it; a different gustenv version makes it stale
    and it is remade (never mixed). The dry run names each task's status."""
    plan = make_plan(tmp_path, cases="VK1", aircraft="flexible", settings=TINY)
    (task,) = plan.winds
    assert task_status(task, tmp_path) == "missing"
    assert len(run_stages(plan, ("wind",), progress=False)["wind"]) == 1
    assert task_status(task, tmp_path) == "done"
    assert run_stages(plan, ("wind",), progress=False)["wind"] == []
    assert "vonkarman_mild       done" in describe(plan)
    monkeypatch.setattr(gustenv, "__version__", "0.0.0-other")
    assert task_status(task, tmp_path) == "stale"
    assert len(run_stages(plan, ("wind",), progress=False)["wind"]) == 1
    with h5py.File(task.path(tmp_path)) as f:
        assert f.attrs["key"] == task.key
    with pytest.raises(ValueError, match="valid: wind, les, fly, analyse, report"):
        run_stages(plan, ("plot",))


def _datasets(path):
    with h5py.File(path) as f:
        return {k: f[k][()] for k in f}, dict(f.attrs)


@pytest.mark.slow
def test_jobs_1_and_2_identical_and_a_killed_run_resumes_only_missing(tmp_path):
    """docs/verification.md item 32: four 4-step flights (K1, VK1; flexible and stiff) flown
    with --jobs 1 and --jobs 2 give identical run files (every dataset and attribute); after
    deleting one run file (a run killed before writing it) the fly stage flies only that one
    and leaves the others untouched."""
    kw = dict(cases="K1,VK1", aircraft="flexible,stiff", stiff_all=True, settings=TINY)
    runs = {}
    for jobs in (1, 2):
        plan = make_plan(tmp_path / f"j{jobs}", **kw)
        done = run_stages(plan, ("wind", "fly"), jobs=jobs, progress=False)
        assert len(done["fly"]) == 4 and all(r["status"] == "completed" for r in done["fly"])
        runs[jobs] = {t.name: t.path(plan.root) for t in plan.flights}
    for name, p1 in runs[1].items():
        d1, a1 = _datasets(p1)
        d2, a2 = _datasets(runs[2][name])
        assert d1.keys() == d2.keys() and a1.keys() == a2.keys()
        for k in d1:
            np.testing.assert_array_equal(d1[k], d2[k], err_msg=f"{name}: {k}")
        for k in a1:
            np.testing.assert_array_equal(a1[k], a2[k], err_msg=f"{name}: attr {k}")
    plan = make_plan(tmp_path / "j1", **kw)
    plan.resolve_flights()
    victim = runs[1]["stiff/K1"]
    stamps = {n: os.stat(p).st_mtime_ns for n, p in runs[1].items() if p != victim}
    victim.unlink()
    done = run_stages(plan, ("wind", "fly"), progress=False)
    assert [r["task"] for r in done["fly"]] == ["stiff/K1"] and done["wind"] == []
    assert {n: os.stat(p).st_mtime_ns for n, p in runs[1].items() if p != victim} == stamps


@pytest.mark.slow
def test_quick_command_writes_every_figure_table_and_the_report(tmp_path):
    """`gustenv reproduce --quick -o DIR` end to end: report.md marked as a smoke run with a
    verdict for every claim, every table and figure (issue 19's list)."""
    from gustenv.analysis.claims import CLAIMS

    out = tmp_path / "q"
    assert main(["-q", "reproduce", "--quick", "-o", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "QUICK SMOKE RUN" in text
    for c in CLAIMS:
        assert f"| {c.id} |" in text
    for name in ("cases", "matrix", "loads", "envelopes", "pdf_tails", "psd_peaks", "modes"):
        assert (out / "tables" / f"{name}.csv").stat().st_size > 50
    figs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert len(figs) == 11, figs


@pytest.mark.mpi
def test_mpi_ranks_write_the_serial_wind_files(tmp_path):
    """`mpiexec -n 2 gustenv reproduce --mpi --stage wind` (the three von Kármán boxes of
    --quick spread over two ranks) writes files whose data equal the serial run's."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    pytest.importorskip("mpi4py")
    mpiexec = shutil.which("mpiexec")
    if mpiexec is None:
        pytest.skip("mpiexec not on PATH (install the [mpi] extra)")
    repo = Path(__file__).resolve().parents[2]
    env = dict(os.environ, PYTHONPATH=str(repo) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    args = ["-q", "reproduce", "--quick", "--cases", "VK*", "--aircraft", "flexible",
            "--stage", "wind"]
    subprocess.run([mpiexec, "-n", "2", sys.executable, "-m", "gustenv.cli", *args, "-o",
                    str(tmp_path / "mpi"), "--mpi"], check=True, timeout=600, env=env)
    assert main([*args, "-o", str(tmp_path / "serial")]) == 0
    files = sorted((tmp_path / "serial" / "wind").glob("*.h5"))
    assert len(files) == 3
    for p in files:
        d1, a1 = _datasets(p)
        d2, a2 = _datasets(tmp_path / "mpi" / "wind" / p.name)
        for k in d1:
            np.testing.assert_array_equal(d1[k], d2[k])
        assert a1["key"] == a2["key"]


def test_stale_and_foreign_run_files_are_never_mixed_in(tmp_path):
    """A run file of another key (another version or wind) at a planned flight's path, and one
    of a case outside the plan, are left out of the analysis; the planned one is 'stale'."""
    from gustenv.reproduce.report import plan_results

    plan = make_plan(tmp_path, cases="VK1", aircraft="flexible", settings=TINY)
    run_stages(plan, ("wind",), progress=False)
    (task,) = plan.resolve_flights()
    for path, key in ((task.path(tmp_path), "another-key"),
                      (tmp_path / "runs" / "flexible" / "VK3.h5", task.key)):
        path.parent.mkdir(parents=True, exist_ok=True)
        with h5py.File(path, "w") as f:
            f.attrs["key"] = key
            f["t"] = np.arange(40) * 0.025
    assert task_status(task, tmp_path) == "stale"
    assert len(plan_results(plan)) == 0
