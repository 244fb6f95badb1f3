"""Run driver, config validation, output format, checkpoint/restart and the CLI.

The output is read back with gustenv.wind.open_field (the package's own output flown through
by gustenv); restart must reproduce an uninterrupted run bit for bit (issue 7: "a long run
killed at any point resumes and gives the same result").
"""


import h5py
import numpy as np
import pytest

from les.cli import main
from les.config import config_from_dict, load_config
from les.cost import estimate_cost
from les.run import Run

BASE = {
    "case": {"name": "regular", "u_star": 0.235, "z0": 1e-3},
    "domain": {"lx": 800.0, "ly": 400.0, "lz": 400.0, "nx": 16, "ny": 8, "nz": 13},
    "numerics": {"cfl": 0.5, "seed": 3},
    "run": {"spinup": 6.0, "duration": 6.0, "progress_every": 100, "checkpoint_every": 1000},
    "output": {"interval": 2.0, "z_max": 70.0, "stats_interval": 3.0},
}


def _cfg(tmp_path, name="out", **over):
    d = {k: dict(v) for k, v in BASE.items()}
    for table, vals in over.items():
        d[table].update(vals)
    d["output"]["directory"] = str(tmp_path / name)
    return config_from_dict(d)


def test_config_errors_name_the_value():
    """Bad keys and values raise ValueError naming the key and the valid range."""
    d = {k: dict(v) for k, v in BASE.items()}
    d["domain"]["nx"] = 0
    with pytest.raises(ValueError, match="domain.nx must be a positive integer"):
        config_from_dict(d)
    d = {k: dict(v) for k, v in BASE.items()}
    d["numerics"]["cfll"] = 0.3
    with pytest.raises(ValueError, match="unknown key numerics.cfll"):
        config_from_dict(d)
    d = {k: dict(v) for k, v in BASE.items()}
    d["numerics"]["dt"] = 0.1
    with pytest.raises(ValueError, match="exactly one of cfl"):
        config_from_dict(d)
    d = {k: dict(v) for k, v in BASE.items()}
    d["case"]["z0"] = 30.0
    with pytest.raises(ValueError, match="below dz/2"):
        config_from_dict(d)
    d = {k: dict(v) for k, v in BASE.items()}
    d["bogus"] = {}
    with pytest.raises(ValueError, match=r"unknown table \[bogus\]"):
        config_from_dict(d)
    d = {k: dict(v) for k, v in BASE.items()}
    d["domain"]["ny"] = 7
    with pytest.raises(ValueError, match="grid ny must be an even integer >= 8"):
        config_from_dict(d)


def test_run_writes_gustenv_field_and_statistics(tmp_path):
    """A run writes the sub-volume z <= z_max (levels 0..2 of Δz = 33.3 m) at t = 0, 2, 4, 6
    s as a periodic-x/y 'les' field that gustenv.wind.open_field reads; the snapshot equals
    the solver state at the end (float32), and the statistics file has the profiles."""
    from gustenv.wind import open_field
    cfg = _cfg(tmp_path)
    run = Run(cfg)
    res = run.execute()
    assert res.completed
    with h5py.File(res.field_path) as f:
        assert f.attrs["source"] == "les"
        assert list(f.attrs["periodic"]) == [1, 1, 0]
        assert f.attrs["case"] == "regular"
        assert f.attrs["u_star"] == 0.235
        np.testing.assert_allclose(f["t"][:], [0, 2, 4, 6])
        np.testing.assert_allclose(f["z"][:], [0, 400 / 12, 800 / 12])
        last_u = f["u"][-1]
    np.testing.assert_array_equal(last_u, run.model.u[:3].astype(np.float32))
    field = open_field(res.field_path)
    g = cfg.grid
    p = np.array([[g.dx * 3, g.dy * 2, g.dz], [g.dx * 3 + g.lx, g.dy * 2 - g.ly, g.dz]])
    vel = field.velocity(p, 6.0)
    np.testing.assert_allclose(vel[0], [run.model.u[1, 2, 3], run.model.v[1, 2, 3],
                                        run.model.w[1, 2, 3]], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(vel[1], vel[0], rtol=1e-6)  # periodic wrap
    with h5py.File(res.stats_path) as f:
        assert f.attrs["n_samples"] == 3
        assert f["U"].shape == (g.nz,)
        assert np.all(f["U"][1:] > 0)
        assert f["E_u"].shape == (3, g.nx // 2 + 1)  # at 10 m, 0.1 H, 0.2 H
        np.testing.assert_allclose(f["z_spectra"][:], [400 / 12, 400 / 12, 800 / 12])


def test_restart_is_bit_identical(tmp_path):
    """Stopping after 5 steps (checkpoint) and resuming gives exactly the same field and
    statistics as the uninterrupted run."""
    full = Run(_cfg(tmp_path, "a")).execute()
    part = Run(_cfg(tmp_path, "b")).execute(stop_after_steps=5)
    assert not part.completed and part.steps == 5
    res = Run(_cfg(tmp_path, "b")).execute(restart=True)
    assert res.completed and res.steps == full.steps
    with h5py.File(full.field_path) as fa, h5py.File(res.field_path) as fb:
        for c in "uvw":
            np.testing.assert_array_equal(fa[c][:], fb[c][:])
    with h5py.File(full.stats_path) as fa, h5py.File(res.stats_path) as fb:
        for k in ("U", "uw", "tau13", "E_u", "u_star_series"):
            np.testing.assert_array_equal(fa[k][:], fb[k][:])


def test_cli_run_info_and_errors(tmp_path, capsys):
    """`les run cfg.toml` completes and reports; `les info` prints the cost; a bad config
    exits with status 2 and a message naming the key."""
    toml = tmp_path / "c.toml"
    toml.write_text(
        "[case]\nname='mild'\nu_star=0.174\nz0=1e-4\n"
        "[domain]\nlx=400.0\nly=200.0\nlz=200.0\nnx=16\nny=8\nnz=9\n"
        "[run]\nspinup=0.0\nduration=2.0\n"
        f"[output]\ndirectory='{tmp_path / 'o'}'\ninterval=1.0\nz_max=50.0\n"
        "stats_interval=1.0\n")
    assert main(["run", str(toml), "--quiet"]) == 0
    assert "done:" in capsys.readouterr().out
    assert (tmp_path / "o" / "mild_les.h5").exists()
    assert main(["info", str(toml)]) == 0
    assert "core-hours" in capsys.readouterr().out
    toml.write_text("[case]\nname='x'\nu_star=0.2\nz0=1e-3\nspeed=3\n"
                    "[domain]\nlx=1.0\nly=1.0\nlz=1.0\nnx=8\nny=8\nnz=9\n")
    assert main(["run", str(toml)]) == 2
    assert "unknown key case.speed" in capsys.readouterr().err


def test_cost_estimate_full_resolution_config():
    """The paper-resolution config has 1024·512·513 = 268,959,744 points (2.7e8, as the
    paper), and its estimate is cost = points × steps × µs / 3.6e9 core-hours."""
    from pathlib import Path
    import les
    cfg = load_config(Path(les.__file__).parent / "configs" / "regular_full.toml")
    est = estimate_cost(cfg, us_per_point_step=10.0, step_overhead_s=0.0)
    assert est.points == 1024 * 512 * 513
    assert est.core_hours == pytest.approx(
        sum(s.grid.npoints * s.steps for s in est.stages) * 10.0 / 3.6e9)


@pytest.mark.parametrize("case,z0,u_star", [("mild", 1e-4, 0.174), ("regular", 1e-3, 0.235),
                                            ("severe", 1e-2, 0.274)])
def test_shipped_configs(case, z0, u_star):
    """The six shipped configs load; they carry the paper's case data (DESIGN.md table:
    z0, u*), the laptop grids have 64–128 nodes per direction and the full ones the paper's
    1024 × 512 × 513 over 1000 × 500 × 500 m."""
    from pathlib import Path
    import les
    folder = Path(les.__file__).parent / "configs"
    lap = load_config(folder / f"{case}_laptop.toml")
    full = load_config(folder / f"{case}_full.toml")
    for cfg in (lap, full):
        assert cfg.case.name == case and cfg.case.z0 == z0 and cfg.case.u_star == u_star
        assert (cfg.grid.lx, cfg.grid.ly, cfg.grid.lz) == (1000.0, 500.0, 500.0)
    assert all(64 <= n <= 128 for n in (lap.grid.nx, lap.grid.ny, lap.grid.nz - 1))
    assert (full.grid.nx, full.grid.ny, full.grid.nz) == (1024, 512, 513)
