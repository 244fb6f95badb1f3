"""The LES task: the field is found or refused by name, covers the episodes, and every seed
flies its own tile of it (docs/benchmark/README.md, "HALE-LES-regular")."""

import numpy as np
import pytest

from gustenv.benchmark import TASKS, get_task, run_benchmark, tuned_gains
from gustenv.benchmark.les_wind import les_entries
from gustenv.errors import FieldBoundsError, FieldNotFoundError
from gustenv.wind import GridField, read_header

TASK = "HALE-LES-regular"


def _field(path, lx=1000.0, ly=500.0, periodic=(True, True, False), t_end=2.0):
    """A tiny time-resolved field in the gustenv.wind format with the laptop LES field's
    periods (1000 m x 500 m) on 8 x 8 x 4 points: 5.4 m/s mean wind plus a sinusoidal w."""
    x = np.arange(8) * lx / 8
    y = np.arange(8) * ly / 8
    z = np.array([0.0, 10.0, 20.0, 30.0])
    t = np.linspace(0.0, t_end, 3)
    X = np.broadcast_to(x, (t.size, z.size, y.size, x.size))
    u = np.full(X.shape, 5.4)
    w = 0.3 * np.sin(2 * np.pi * X / lx)
    GridField(x, y, z, t, u, 0 * u, w, periodic=periodic, source="les",
              attrs={"case": "regular"}).save(path)
    return path


def test_missing_field_is_refused_by_name(tmp_path, monkeypatch):
    """No field at the default place: FieldNotFoundError naming the path looked at, the
    LES_FIELDS_ROOT folder and the command that makes the field; a given path that does not
    exist is refused the same way. Nothing falls back to another wind."""
    monkeypatch.setenv("LES_FIELDS_ROOT", str(tmp_path))
    with pytest.raises(FieldNotFoundError) as err:
        get_task(TASK).env_kwargs()
    msg = str(err.value)
    assert str(tmp_path / "les_fields/regular_laptop/regular_les.h5") in msg
    assert f"LES_FIELDS_ROOT={tmp_path}" in msg
    assert "les run les/configs/regular_laptop.toml" in msg
    with pytest.raises(FieldNotFoundError, match="nowhere.h5.*les run"):
        get_task(TASK).env_kwargs(les_field=tmp_path / "nowhere.h5")
    with pytest.raises(ValueError, match="only for an LES task"):
        run_benchmark("HALE-VK-regular", ["none"], les_field=tmp_path / "f.h5",
                      output_dir=tmp_path, progress=False)


def test_field_found_under_les_fields_root(tmp_path, monkeypatch):
    """The default lookup is the one of ``gustenv reproduce`` (les.fields.field_path):
    $LES_FIELDS_ROOT/les_fields/regular_laptop/regular_les.h5."""
    p = tmp_path / "les_fields" / "regular_laptop"
    p.mkdir(parents=True)
    _field(p / "regular_les.h5", t_end=40.0)
    monkeypatch.setenv("LES_FIELDS_ROOT", str(tmp_path))
    kw = get_task(TASK).env_kwargs()
    assert kw["turbulence"] == "les" and kw["les_field"]["path"] == str(p / "regular_les.h5")


def test_coverage_is_checked(tmp_path):
    """A field that is not periodic in y, or whose snapshots end before the episode does, is
    refused with the extents it has and the ones the episode needs."""
    task = get_task(TASK)
    with pytest.raises(FieldBoundsError, match="periodic in x and y"):
        task.env_kwargs(1.0, les_field=_field(tmp_path / "a.h5", periodic=(True, False, False)))
    with pytest.raises(FieldBoundsError, match=r"\[0, 2\] s.*\[0, 30\] s"):
        task.env_kwargs(les_field=_field(tmp_path / "b.h5"))
    task.env_kwargs(1.0, les_field=tmp_path / "b.h5")          # a 1 s episode fits


def test_seeds_fly_disjoint_tiles(tmp_path):
    """Every seed of the task gets its own entry, the same on every call. With the laptop
    field's periods (1000 m x 500 m) and 30 s at 10 m/s (300 m of air per episode, heading
    -x from start_x) the x period holds 3 stretches of 333 m; the 32 train seeds take
    stretches 0 and 1 of 16 lanes 31.25 m apart (>= the 16 m semi-span), the 10 test and 4
    validation seeds stretch 2: no test episode crosses air that a train episode crosses,
    whatever its lateral drift. Derivation: les_wind module docstring."""
    task = TASKS[TASK]
    head = read_header(_field(tmp_path / "f.h5"))
    held = (*task.test_seeds, *task.validation_seeds)
    entries = les_entries(task.train_seeds, held, head, task.duration)
    assert entries == get_task(TASK).env_kwargs(les_field=_field(tmp_path / "long.h5",
                                                                 t_end=40.0))["les_field"][
        "entries"]
    seeds = [*task.train_seeds, *held]
    ys = {s: entries[s][0] for s in seeds}
    xs = {s: entries[s][1] for s in seeds}
    assert len({(ys[s], xs[s]) for s in seeds}) == len(seeds) == 46
    lanes = sorted(set(ys.values()))
    assert len(lanes) == 16 and np.allclose(np.diff(lanes), 31.25)
    air = 10.0 * task.duration

    def stretch(s):              # the air crossed, [start_x - 300 m, start_x], in x periods
        return (xs[s] - air) / 1000.0, xs[s] / 1000.0

    for s in task.train_seeds:
        lo, hi = stretch(s)
        assert 0.0 <= lo and hi <= 2 / 3 + 1e-12
    for s in held:
        lo, hi = stretch(s)
        assert 2 / 3 - 1e-12 <= lo and hi <= 1.0
    for lane in lanes:            # the stretches of one lane do not overlap
        starts = sorted(xs[s] for s in seeds if ys[s] == lane)
        assert np.all(np.diff(starts) >= air)
    with pytest.raises(FieldBoundsError, match="semi-span"):
        les_entries(range(100), range(100, 150), head, task.duration)
    with pytest.raises(FieldBoundsError, match="at least 2"):
        les_entries(task.train_seeds, held, read_header(_field(tmp_path / "g.h5", lx=500.0)),
                    task.duration)


def test_env_flies_the_seed_entry(tmp_path, small_overrides, cache_env):
    """reset(seed) starts the aircraft at its seed's entry (x0, y0) of the field; a seed
    outside the task is refused by name; the baselines take the VK-regular gains."""
    task = get_task(TASK)
    f = _field(tmp_path / "f.h5")
    env = task.make_env(0.1, les_field=f, **small_overrides)
    want = env.les["entries"][7003]
    _, info = env.reset(seed=7003)
    assert info["offset_y"] == pytest.approx(want[0])
    assert env.sim.flight_state()["position"][:2] == pytest.approx(want[::-1], abs=1e-6)
    with pytest.raises(ValueError, match="seed 42"):
        env.reset(seed=42)
    assert tuned_gains(task, "load_feedback") == tuned_gains("HALE-VK-regular",
                                                             "load_feedback") != {}


def test_benchmark_on_the_tiny_field(tmp_path, small_overrides, cache_env):
    """The CLI path on a 0.2 s episode of the tiny field: the leaderboard names the field and
    the cache key holds its identity (a different file re-flies)."""
    f = _field(tmp_path / "f.h5")
    out = tmp_path / "lb"
    rows = run_benchmark(TASK, ["none", "pitch_damper"], seeds=[7001], duration=0.2,
                         output_dir=out, env_overrides=small_overrides, progress=False,
                         les_field=f)
    assert [r["controller"] for r in rows] == ["none", "pitch_damper"]
    assert all(r["terminations"] == 0 and np.isfinite(r["oop_rms"]) for r in rows)
    assert "f.h5` (identity" in (out / "leaderboard.md").read_text()


def test_cli_les_field(tmp_path, capsys, cache_env):
    """`gustenv benchmark --task HALE-LES-regular --les-field F` flies the given field (full
    aircraft, 0.1 s); a missing file exits 2 with the command that makes the field."""
    from gustenv.cli import main

    out = tmp_path / "lb"
    args = ["-q", "benchmark", "--task", TASK, "--controllers", "none", "--episodes", "1",
            "--duration", "0.1", "-o", str(out)]
    assert main([*args, "--les-field", str(tmp_path / "missing.h5")]) == 2
    assert "les run les/configs/regular_laptop.toml" in capsys.readouterr().err
    assert main([*args, "--les-field", str(_field(tmp_path / "f.h5"))]) == 0
    assert "HALE-LES-regular" in (out / "leaderboard.md").read_text()
