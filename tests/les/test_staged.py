"""The staged spin-up: coarse grids, refinement, plan validation, restart across stages, the
plan's cost (``les info --json``) and the default location of the finished fields."""

import json

import h5py
import numpy as np
import pytest

from les.cli import main
from les.config import config_from_dict
from les.cost import estimate_cost
from les.fields import CASES, case_config_path, field_mismatch, field_path
from les.grid import Grid
from les.refine import coarse_grid, refine_component
from les.run import Run

BASE = {
    "case": {"name": "regular", "u_star": 0.235, "z0": 1e-3},
    "domain": {"lx": 800.0, "ly": 400.0, "lz": 400.0, "nx": 32, "ny": 16, "nz": 17},
    "numerics": {"cfl": 0.5, "seed": 3},
    "run": {"spinup": 30.0, "duration": 4.0, "progress_every": 100, "checkpoint_every": 1000},
    "output": {"interval": 2.0, "z_max": 60.0, "stats_interval": 2.0, "history_interval": 5.0},
    "stages": [{"coarsen": 2, "duration": 20.0}],
}


def _dict(**over):
    d = {k: (dict(v) if isinstance(v, dict) else [dict(s) for s in v]) for k, v in BASE.items()}
    for table, vals in over.items():
        if isinstance(vals, dict):
            d[table].update(vals)
        else:
            d[table] = vals
    return d


def _field(g: Grid, parity: int) -> np.ndarray:
    """A field band-limited in x, y (modes 3 and 2, well below the coarse Nyquist) and smooth in
    z with the parity of a velocity component about the free-slip walls."""
    Z, Y, X = np.meshgrid(g.z, g.y, g.x, indexing="ij")
    zpart = np.cos(np.pi * Z / g.lz) if parity == 1 else np.sin(np.pi * Z / g.lz)
    return (np.cos(2 * np.pi * 3 * X / g.lx + 0.3) * np.sin(2 * np.pi * 2 * Y / g.ly + 1.0)
            + 0.5) * zpart


def test_coarse_grid_and_bad_factors():
    """coarse_grid keeps the domain and divides nx, ny, nz − 1; a factor that is not a power of
    two, does not divide the grid, or leaves fewer than 8 nodes is refused by name."""
    g = Grid(1000.0, 500.0, 500.0, 128, 64, 65)
    c = coarse_grid(g, 4)
    assert (c.nx, c.ny, c.nz, c.lx, c.lz) == (32, 16, 17, 1000.0, 500.0)
    np.testing.assert_allclose(c.z, g.z[::4])
    with pytest.raises(ValueError, match="power of two"):
        coarse_grid(g, 3)
    with pytest.raises(ValueError, match="does not divide the target grid's nx = 96"):
        coarse_grid(Grid(1000.0, 500.0, 500.0, 96, 64, 65), 64)
    with pytest.raises(ValueError, match="leaves too small a grid"):
        coarse_grid(g, 16)


@pytest.mark.parametrize("parity", [1, -1])
def test_refinement_is_spectral_in_xy_and_sixth_order_in_z(parity):
    """docs/verification.md item 30: zero-padding is exact for a band-limited periodic field,
    coarse nodes are kept, and the z mid-point interpolation (Lele 1992, 6th order) loses
    error by 2^6 = 64 per halving of Δz (here 52–70 on 8 → 16 coarse cells)."""
    errs = []
    for nz in (9, 17):
        fine = Grid(800.0, 400.0, 400.0, 32, 16, 2 * nz - 1)
        coarse = coarse_grid(fine, 2)
        out = refine_component(_field(coarse, parity), coarse, fine, parity)
        np.testing.assert_allclose(out[::2, ::2, ::2], _field(coarse, parity), atol=1e-13)
        np.testing.assert_allclose(out[::2], _field(fine, parity)[::2], atol=1e-13)
        errs.append(np.abs(out - _field(fine, parity)).max())
    assert 52 < errs[0] / errs[1] < 70
    # a rank's part of the plane is the same slice of the whole
    part = refine_component(_field(coarse, parity), coarse, fine, parity, slice(3, 9),
                            slice(5, 20))
    np.testing.assert_array_equal(part, out[:, 3:9, 5:20])


def test_plan_errors_are_named_before_running():
    """A plan that cannot work is refused when the config is built: a coarsening that does not
    divide the target, stages that are not coarse-to-fine, a spin-up that the stages use up
    (nothing left to adapt), a stage without a duration."""
    with pytest.raises(ValueError, match="stage 1: coarsening factor 4 does not divide the "
                                         "target grid's nz - 1 = 18"):
        config_from_dict(_dict(domain={"nz": 19}, stages=[{"coarsen": 4, "duration": 5.0}]))
    with pytest.raises(ValueError, match="strictly decreasing"):
        config_from_dict(_dict(domain={"nx": 64, "ny": 32, "nz": 33},
                               stages=[{"coarsen": 2, "duration": 5.0},
                                       {"coarsen": 4, "duration": 5.0}]))
    with pytest.raises(ValueError, match="run.spinup = 20.0 s is not longer than the coarse "
                                         r"stages \(20.0 s\)"):
        config_from_dict(_dict(run={"spinup": 20.0}))
    with pytest.raises(ValueError, match=r"stage 1 \(\[\[stages\]\]\) is missing \['duration'\]"):
        config_from_dict(_dict(stages=[{"coarsen": 2}]))
    with pytest.raises(ValueError, match="stages.coarsen must be a power of two"):
        config_from_dict(_dict(stages=[{"coarsen": 3, "duration": 5.0}]))


def test_staged_run_restarts_across_stages_bit_identical(tmp_path):
    """A run stopped inside the coarse stage, at its end, and inside the target stage resumes
    with --restart to the same field and statistics, bit for bit, as an uninterrupted run; the
    clock runs on through the stages (the sampling starts at run.spinup = 30 s) and the
    history covers both grids."""
    d = _dict()
    d["output"]["directory"] = str(tmp_path / "a")
    full = Run(config_from_dict(d)).execute()
    d["output"]["directory"] = str(tmp_path / "b")
    cfg = config_from_dict(d)
    first = Run(cfg).execute(stop_after_steps=4)
    assert not first.completed and first.checkpoint_path.parent.name == "stage1"
    for _ in range(20):
        res = Run(cfg).execute(restart=True, stop_after_steps=4)
        if res.completed:
            break
    assert res.completed and res.steps == full.steps
    import os
    mask = os.umask(0)
    os.umask(mask)
    assert (full.stats_path.stat().st_mode & 0o777) == 0o666 & ~mask  # issue 16: not 0600
    with h5py.File(full.field_path) as fa, h5py.File(res.field_path) as fb:
        np.testing.assert_allclose(fa["t"][:], [0, 2, 4])
        assert fa.attrs["time_offset"] == 30.0 and fa.attrs["stages"] == "2x:20s"
        assert fa.attrs["cpu_seconds"] > 0
        for c in "uvw":
            np.testing.assert_array_equal(fa[c][:], fb[c][:])
    with h5py.File(full.stats_path) as fa, h5py.File(res.stats_path) as fb:
        for k in ("U", "uw", "tau13", "E_u"):
            np.testing.assert_array_equal(fa[k][:], fb[k][:])
    with h5py.File(tmp_path / "a" / "stage1" / "history.h5") as h1, \
            h5py.File(tmp_path / "a" / "history.h5") as h2:
        assert h1["U"].shape[1] == 9 and h2["U"].shape[1] == 17
        assert h1["time"][0] == 0.0 and h2["time"][0] == pytest.approx(20.0)
        assert np.all(np.diff(h2["time"][:]) >= 5.0 - 1e-9)
    # the field is recognised as this config's run, whatever folder it was written to, and
    # a config that differs in its physics is told apart by name
    assert field_mismatch(full.field_path, cfg) == []
    d["numerics"]["seed"] = 4
    assert field_mismatch(full.field_path, config_from_dict(d)) == ["seed: 3 != 4"]


def test_restart_without_checkpoint_is_refused(tmp_path):
    """--restart with no checkpoint of any stage names the folder."""
    d = _dict()
    d["output"]["directory"] = str(tmp_path / "none")
    with pytest.raises(FileNotFoundError, match="no checkpoint in"):
        Run(config_from_dict(d)).execute(restart=True)


def test_info_json_lists_the_plan(tmp_path, capsys):
    """`les info --json` gives grid, stages, steps per stage (ceil(duration/Δt); in the sampling
    window ceil(interval/Δt) per output interval), core_hours = Σ steps·(points·µs + overhead)
    and the output size 3·4·snapshots·levels·ny·nx bytes; `les info` prints the same for
    people."""
    toml = tmp_path / "c.toml"
    toml.write_text(
        "[case]\nname='regular'\nu_star=0.235\nz0=1e-3\n"
        "[domain]\nlx=800.0\nly=400.0\nlz=400.0\nnx=32\nny=16\nnz=17\n"
        "[run]\nspinup=300.0\nduration=10.0\n"
        f"[output]\ndirectory='{tmp_path / 'o'}'\ninterval=0.5\nz_max=60.0\n"
        "[[stages]]\ncoarsen=2\nduration=200.0\n")
    assert main(["info", str(toml), "--json", "--us-per-point", "2.0"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["grid"] == {"nx": 32, "ny": 16, "nz": 17}
    names = [s["name"] for s in data["stages"]]
    assert names == ["spinup 1 (2x)", "adapt", "sample"]
    assert data["stages"][0]["grid"] == {"nx": 16, "ny": 8, "nz": 9}
    s0, s1, s2 = data["stages"]
    assert s0["steps"] == int(np.ceil(200.0 / s0["dt_s"]))
    assert s1["steps"] == int(np.ceil(100.0 / s1["dt_s"]))
    assert s2["steps"] == 20 * int(np.ceil(0.5 / s2["dt_s"]))
    expect = sum(s["steps"] * (s["points"] * 2.0e-6 + data["step_overhead_s"])
                 for s in data["stages"]) / 3600
    assert data["core_hours"] == pytest.approx(expect)
    assert data["us_per_point_step"] == 2.0
    levels = int(60.0 / 25.0) + 1
    assert data["output"]["bytes"] == 3 * 4 * 21 * levels * 16 * 32
    assert data["field_path"] == str(tmp_path / "o" / "regular_les.h5")
    assert main(["info", str(toml)]) == 0
    out = capsys.readouterr().out
    assert "target grid: 32 x 16 x 17" in out and "spinup 1 (2x)" in out and "16x8x9" in out


@pytest.mark.parametrize("case", CASES)
def test_laptop_plans_meet_the_cost_target(case):
    """Issue 14: each laptop plan is estimated at <= 0.75 core-hours (45 core-minutes,
    spin-up and 150 s of sampling included) at the benchmark speed, and writes its field to
    the documented default location les_fields/<case>_laptop/<case>_les.h5."""
    from les.config import load_config
    cfg = load_config(case_config_path(case))
    est = estimate_cost(cfg)
    assert est.core_hours <= 0.75
    assert cfg.run.duration == 150.0 and cfg.stages
    assert field_path(case, root="/r").as_posix() == f"/r/les_fields/{case}_laptop/{case}_les.h5"
    with pytest.raises(ValueError, match="unknown LES case 'gusty'"):
        field_path("gusty")


def test_cli_run_and_report_of_a_staged_plan(tmp_path, capsys):
    """`les run` executes a two-grid plan; `les report` prints the validation table, the 10 m
    statistics, the settling after the refinement and writes the history figure. The run is
    far too short to be turbulent, so the statistical checks fail: exit status 1."""
    toml = tmp_path / "c.toml"
    toml.write_text(
        "[case]\nname='severe'\nu_star=0.274\nz0=1e-2\n"
        "[domain]\nlx=800.0\nly=400.0\nlz=400.0\nnx=32\nny=16\nnz=17\n"
        "[run]\nspinup=24.0\nduration=4.0\nprogress_every=1000\n"
        f"[output]\ndirectory='{tmp_path / 'o'}'\ninterval=2.0\nz_max=60.0\n"
        "stats_interval=2.0\nhistory_interval=2.0\n"
        "[[stages]]\ncoarsen=2\nduration=16.0\n")
    assert main(["run", str(toml), "--quiet"]) == 0
    capsys.readouterr()
    png = tmp_path / "h.png"
    assert main(["report", str(toml), "--paper", "4.74", "12.73", "--png", str(png),
                 "--window", "4"]) == 1
    out = capsys.readouterr().out
    assert "| wall stress / u*^2 |" in out and "| U10 [m/s] |" in out and "| 4.74 |" in out
    assert "target: refined at t = 16 s" in out
    assert png.stat().st_size > 1000
