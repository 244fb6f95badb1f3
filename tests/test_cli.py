"""The `gustenv` command line: outputs, validation before any work, help, the disk cache.

Bad input must stop the command before the wind synthesis and the trim, with one line naming
the value and the valid range or choices and argparse's exit code 2 (issue 16). The
validation tests replace the trim with a function that fails the test if it is reached.
"""

import logging
import os
import re
import stat
import warnings

import numpy as np
import pytest

import gustenv
from gustenv import diskcache
from gustenv.cli import build_parser, main
from gustenv.wind import CASES, open_field


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    """Every test on its own disk cache ($GUSTENV_CACHE_DIR)."""
    path = tmp_path / "cache"
    monkeypatch.setenv("GUSTENV_CACHE_DIR", str(path))
    return path


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if a command gets as far as synthesising wind or trimming."""
    import gustenv.envs.cache
    import gustenv.sim
    import gustenv.wind

    def reached(*args, **kwargs):
        raise AssertionError("validation let the command reach its expensive work")

    for mod, name in ((gustenv.sim, "Simulation"), (gustenv.sim, "trim"),
                      (gustenv.envs.cache, "get_trim"),
                      (gustenv.wind, "von_karman"), (gustenv.wind, "kaimal")):
        monkeypatch.setattr(mod, name, reached)


def run(capsys, *argv):
    """Exit code and stderr of ``gustenv argv`` (argparse errors exit through SystemExit)."""
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


def last_line(err: str) -> str:
    return err.strip().splitlines()[-1]


@pytest.mark.parametrize("source", ["kaimal", "vonkarman"])
def test_wind_generate_and_info(tmp_path, capsys, source):
    """`gustenv wind generate` writes a readable field whose mean at 10 m is the case's U10
    (seed paper table 1, log law with kappa = 0.4 to 1 %); `wind info` prints its statistics;
    the file has the permissions of a plain open() (0644 under umask 022)."""
    old = os.umask(0o022)
    try:
        out = tmp_path / f"{source}.h5"
        assert main(["-q", "wind", "generate", "--source", source, "--case", "severe", "--seed",
                     "2", "--duration", "40", "-o", str(out)]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o644
    fld = open_field(out)
    assert fld.attrs["case"] == "severe" and fld.attrs["seed"] == 2
    u10 = fld.velocity(np.array([[0.0, 0.0, 10.0]]), 0.0)
    assert u10.shape == (1, 3)
    assert fld.frozen_velocity[0] == pytest.approx(CASES["severe"].U10, rel=0.01)
    assert main(["wind", "info", str(out)]) == 0
    text = capsys.readouterr().out
    assert f"source {source}" in text and "sigma_u" in text and "periodic" in text


@pytest.mark.parametrize("argv, message", [
    (["fly", "--duration", "-5"], "argument --duration: must be > 0 s; got -5"),
    (["fly", "--duration", "0"], "argument --duration: must be > 0 s; got 0"),
    (["fly", "--dt", "-0.1"], "argument --dt: must be > 0 s; got -0.1"),
    (["fly", "--dt", "0.1", "--duration", "0.05"],
     "--duration 0.05 s is shorter than one time step (--dt 0.1 s)"),
    (["fly", "--wind", "vonkarmen"],
     "'vonkarmen' is neither a wind source (none, vonkarman, kaimal, mann) nor an existing file; "
     "did you mean 'vonkarman'?"),
    (["fly", "--case", "reguler"],
     "unknown case 'reguler'; valid: mild, regular, severe; did you mean 'regular'?"),
    (["fly", "--case", "stormy"], "unknown case 'stormy'; valid: mild, regular, severe"),
    (["fly", "--aircraft", "flexibel"], "unknown aircraft 'flexibel'; valid: flexible, stiff, "
                                        "sharpy; did you mean 'flexible'?"),
    (["fly", "--seed", "-1"], "argument --seed: must be >= 0; got -1"),
    (["fly", "--seed", "1.5"], "argument --seed: '1.5' is not an integer"),
    (["fly", "--airspeed", "0"], "argument --airspeed: must be > 0 m/s; got 0"),
    (["fly", "--airspeed", "nan"], "argument --airspeed: 'nan' is not a finite number"),
    (["fly", "--rho", "-1.2"], "argument --rho: must be > 0 kg/m^3; got -1.2"),
    (["fly", "--gravity", "0"], "argument --gravity: must be > 0 m/s^2; got 0"),
    (["fly", "--altitude", "-10"], "argument --altitude: must be > 0 m; got -10"),
    (["fly", "--y", "inf"], "argument --y: 'inf' is not a finite number"),
    (["fly", "--plot", "flight.xyz"], "--plot flight.xyz: unknown figure type 'xyz'"),
    (["fly", "-o", "no/such/folder/run.h5"], "does not exist"),
    (["trim", "--rho", "0"], "argument --rho: must be > 0 kg/m^3; got 0"),
    (["trim", "--aircraft", "sharp"], "unknown aircraft 'sharp'"),
    (["wind", "generate", "--source", "kaimal", "--case", "stormy", "-o", "x.h5"],
     "unknown case 'stormy'; valid: mild, regular, severe"),
    (["wind", "generate", "--source", "kaimall", "-o", "x.h5"],
     "unknown source 'kaimall'; valid: vonkarman, kaimal; did you mean 'kaimal'?"),
    (["wind", "generate", "--source", "kaimal", "--duration", "-1", "-o", "x.h5"],
     "argument --duration: must be > 0 s; got -1"),
    (["rollout", "--episodes", "0"], "argument --episodes: must be >= 1; got 0"),
    (["rollout", "--turbulence", "kaimel"], "did you mean 'kaimal'?"),
    (["rollout", "--controller", "pid"], "unknown controller 'pid'; valid: none, pitch_damper, "
                                         "load_feedback"),
    (["rollout", "--offset-y", "left"], "argument --offset-y: 'left' is not a number"),
])
def test_bad_input_stops_before_any_work(capsys, no_work, argv, message):
    """Each bad value: exit code 2, one error line naming the value and what is valid, and
    neither wind synthesis nor trim reached."""
    code, err = run(capsys, *argv)
    assert code == 2
    line = last_line(err)
    assert line.startswith(f"gustenv {' '.join(argv[:2] if argv[0] == 'wind' else argv[:1])}: "
                           f"error: ")
    assert message in line


def test_bad_field_file_is_refused_before_the_trim(tmp_path, capsys, no_work):
    """A --wind file that is not in the gustenv.wind format: exit 2 naming the file."""
    bad = tmp_path / "notes.h5"
    bad.write_text("not HDF5")
    code, err = run(capsys, "fly", "--wind", str(bad))
    assert code == 2 and str(bad) in last_line(err)


def test_missing_field_file(tmp_path, capsys):
    """`wind info` of a missing file: exit 2 and 'not found', not a traceback."""
    code, err = run(capsys, "wind", "info", str(tmp_path / "nope.h5"))
    assert code == 2 and "not found" in err


def test_help_is_plain_text_with_defaults_and_units(capsys):
    """No reST markup; every fly option with a default shows it, physical ones their unit."""
    for argv in (["--help"], ["fly", "--help"], ["trim", "--help"], ["cache", "--help"],
                 ["wind", "generate", "--help"], ["rollout", "--help"]):
        with pytest.raises(SystemExit) as exc:
            build_parser().parse_args(argv)
        assert exc.value.code == 0
        text = capsys.readouterr().out
        assert "``" not in text and ":func:" not in text, argv
    with pytest.raises(SystemExit):
        build_parser().parse_args(["fly", "--help"])
    text = re.sub(r"\s+", " ", capsys.readouterr().out)
    for option, shown in (("--duration", "[s] (seed paper: 120) (default: 120.0)"),
                          ("--dt", "[s] (default: 0.025)"), ("--airspeed", "[m/s] (default: 10.0)"),
                          ("--rho", "[kg/m^3] (default: 1.225)"),
                          ("--gravity", "[m/s^2] (default: 9.81)"),
                          ("--altitude", "[m] (default: 10.0)"),
                          ("--case", "(default: regular)"), ("--wind", "(default: vonkarman)"),
                          ("--seed", "default: a fresh random one")):
        assert re.search(re.escape(option) + r" \S+ [^-]*" + re.escape(shown), text), option


@pytest.fixture(scope="module")
def flight_cache(tmp_path_factory):
    """One disk cache for the end-to-end tests: the fly's trim serves the rollout."""
    return tmp_path_factory.mktemp("flight_cache")


def test_fly_end_to_end(tmp_path, capsys, caplog, monkeypatch, flight_cache):
    """Two steps of README command 1: one 'simulated s per wall s' figure, no numpy
    RuntimeWarning, the run file and figure written with mode 0644 (umask 022), and the trim
    stored in $GUSTENV_CACHE_DIR and read back by the next run."""
    from gustenv.envs.cache import clear_memory_caches

    monkeypatch.setenv("GUSTENV_CACHE_DIR", str(flight_cache))
    clear_memory_caches()  # a trim made by an earlier test in this process would skip the disk
    run_file, png = tmp_path / "run.h5", tmp_path / "flight.png"
    old = os.umask(0o022)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            argv = ["fly", "--wind", "vonkarman", "--case", "regular", "--seed", "1",
                    "--duration", "0.05", "-o", str(run_file), "--plot", str(png)]
            assert main(["-q", *argv]) == 0
    finally:
        os.umask(old)
    out = capsys.readouterr().out
    assert out.count("simulated s per wall s") == 1
    assert "flew 0.05 s" in out
    for f in (run_file, png):
        assert stat.S_IMODE(f.stat().st_mode) == 0o644, f
    assert [e.kind for e in diskcache.cache_entries()] == ["trim"]
    clear_memory_caches()
    caplog.set_level(logging.INFO, logger="gustenv")
    assert main(argv) == 0
    assert "trim read from the cache" in caplog.text


def test_rollout_prints_its_summary_once(tmp_path, capsys, caplog, monkeypatch, flight_cache):
    """`gustenv rollout`: one summary line per episode on stdout, a progress note (without
    the load statistics) in the log."""
    monkeypatch.setenv("GUSTENV_CACHE_DIR", str(flight_cache))
    caplog.set_level(logging.INFO, logger="gustenv")
    assert main(["rollout", "--turbulence", "none", "--duration", "0.05", "--episodes", "1",
                 "-o", str(tmp_path)]) == 0
    cap = capsys.readouterr()
    assert cap.out.count("episode seed 0:") == 1 and cap.out.count("OOP") == 1
    assert "episode 1 of 1 done" in caplog.text and "OOP" not in caplog.text


def test_compile_watch_says_when_numba_compiles():
    """CompileWatch calls its notice once, at the first real compilation, and times it; a
    function already compiled raises no event."""
    from numba import njit

    from gustenv.compilation import CompileWatch

    @njit(cache=False)
    def twice(x):
        return 2.0 * x

    calls = []
    with CompileWatch(lambda: calls.append(1)) as watch:
        assert twice(1.5) == 3.0
        assert twice(2.5) == 5.0
    assert calls == [1] and watch.compilations >= 1 and watch.seconds > 0
    with CompileWatch(lambda: calls.append(2)) as again:
        twice(3.5)
    assert calls == [1] and again.compilations == 0


def test_fly_says_once_that_it_compiles(capsys, caplog, monkeypatch):
    """On a first run the notice comes before the trim, names the expected time and the
    cores from gustenv.compilation.precompile, and is not repeated when numba later compiles
    in the command's own process."""
    import gustenv.compilation
    import gustenv.envs.cache
    from gustenv.errors import GustenvError

    def precompile(on_start=None, **kwargs):
        on_start(2, 41.6)
        return gustenv.compilation.Precompiled(kernels=10, workers=2, wall_s=40.0)

    def trim(*args, **kwargs):
        from numba import njit

        njit(cache=False)(lambda x: x + 1)(1)       # a compilation in this process
        raise GustenvError("stopped after the notice")

    monkeypatch.setattr(gustenv.compilation, "precompile", precompile)
    monkeypatch.setattr(gustenv.envs.cache, "get_trim", trim)
    caplog.set_level(logging.INFO, logger="gustenv")       # what main() sets without -q
    code, err = run(capsys, "fly", "--wind", "none", "--duration", "1")
    assert code == 2 and "stopped after the notice" in err
    assert err.count("compiling numerical kernels") == 1
    assert "compiling numerical kernels, first run only, ~42 s on 2 cores" in err


def _fake_entries(folder):
    (folder / "trim").mkdir(parents=True)
    (folder / "wind").mkdir()
    (folder / "trim" / ("a" * 64 + ".pkl")).write_bytes(b"x" * 1000)
    (folder / "wind" / ("kaimal_" + "b" * 64 + ".h5")).write_bytes(b"y" * 3000)
    (folder / "notes.txt").write_text("the user's own file")


def test_cache_info_and_clear(cache_dir, capsys):
    """`cache info` names the folder ($GUSTENV_CACHE_DIR) and counts the entries by kind;
    `cache clear` removes exactly those entries and keeps other files."""
    _fake_entries(cache_dir)
    assert main(["cache", "info"]) == 0
    out = capsys.readouterr().out
    assert str(cache_dir) in out and "$GUSTENV_CACHE_DIR" in out
    assert re.search(r"trim\s+1 entries", out) and re.search(r"wind\s+1 entries", out)
    assert main(["cache", "clear"]) == 0
    assert "removed 2 entries" in capsys.readouterr().out
    assert diskcache.cache_entries() == []
    assert (cache_dir / "notes.txt").exists() and not (cache_dir / "trim").exists()


def test_cache_key_changes_with_version_model_and_discretisation(monkeypatch):
    """An entry is never shared across gustenv versions, aircraft or discretisations."""
    import pickle

    from gustenv.aircraft import hale

    def key(aircraft):
        return diskcache.cache_key("trim", ("sim",), pickle.dumps(aircraft), "10.0")

    base = key(hale("flexible"))
    assert key(hale("flexible")) == base
    assert key(hale("stiff")) != base
    assert key(hale("flexible", wing_elements=(8, 2))) != base
    assert key(hale("flexible", chordwise_panels=8)) != base
    monkeypatch.setattr(gustenv, "__version__", "0.0.0-other")
    assert key(hale("flexible")) != base
