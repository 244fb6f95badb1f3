"""1 rank vs 2 ranks: the pencil-decomposed LES agrees with the serial one to round-off.

Launches ``mpiexec -n 2`` (mpich wheel of the [mpi] extra) on tests/les/mpi_agree_script.py
for the 1×2 and 2×1 process grids; the script also checks that the X→Y→Z→Y→X transposes
reproduce the global array exactly on a grid whose sizes do not divide evenly.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from les.grid import Grid
from les.solver import LES

pytestmark = pytest.mark.mpi

SCRIPT = Path(__file__).with_name("mpi_agree_script.py")
NSTEPS = 4


def _serial():
    g = Grid(800.0, 400.0, 400.0, 16, 12, 13)
    m = LES(g, u_star=0.235, z0=1e-3)
    m.initialize(5)
    dt = m.cfl_dt(0.5)
    infos = [m.step(dt) for _ in range(NSTEPS)]
    return m, dt, infos


@pytest.mark.parametrize("dims", [(1, 2), (2, 1),
                                  pytest.param((2, 2), marks=pytest.mark.slow)])
def test_ranks_agree_with_serial(tmp_path, dims):
    """Velocity after 4 steps on 2 ranks (1×2 and 2×1 grids; 4 ranks 2×2 oversubscribed in
    the slow set) equals the serial run to 1e-12 m/s (round-off: the FFT and tridiagonal
    lines are the same, only the batching differs), with the same Δt and u* history,
    divergence ≤ 1e-10, and exact transposes."""
    pytest.importorskip("mpi4py")
    mpiexec = shutil.which("mpiexec")
    if mpiexec is None:
        pytest.skip("mpiexec not on PATH (install the [mpi] extra)")
    out = tmp_path / "mpi.npz"
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]) + os.pathsep
               + os.environ.get("PYTHONPATH", ""))
    nranks = dims[0] * dims[1]
    subprocess.run([mpiexec, "-n", str(nranks), sys.executable, str(SCRIPT), str(out), str(dims[0]),
                    str(dims[1]), str(NSTEPS)], check=True, timeout=300, env=env)
    r = np.load(out)
    assert int(r["transposes_ok"]) == 1
    m, dt, infos = _serial()
    assert float(r["dt"]) == pytest.approx(dt, rel=1e-14)
    np.testing.assert_allclose(r["u_star"], [i.u_star for i in infos], rtol=1e-12)
    diff = max(np.abs(r[c] - getattr(m, c)).max() for c in "uvw")
    print(f"max |velocity difference| serial vs {dims}: {diff:.3e} m/s")
    assert diff <= 1e-12
    assert float(r["div"]) <= 1e-10


def test_cli_run_on_two_ranks_writes_the_serial_file(tmp_path):
    """`mpiexec -n 2 les run cfg.toml` of a two-grid plan (coarse stage 8 × 8 × 9 refined onto
    16 × 16 × 17; plane-by-plane gather to rank 0, checkpoint by rank 0, every rank refining
    its own pencil) writes a wind-field file identical to the serial run's, and a 2-rank run
    stopped inside the coarse stage and restarted gives the same file again."""
    pytest.importorskip("mpi4py")
    mpiexec = shutil.which("mpiexec")
    if mpiexec is None:
        pytest.skip("mpiexec not on PATH (install the [mpi] extra)")
    import h5py
    from les.cli import main
    toml = tmp_path / "c.toml"
    toml.write_text(
        "[case]\nname='severe'\nu_star=0.274\nz0=1e-2\n"
        "[domain]\nlx=400.0\nly=400.0\nlz=400.0\nnx=16\nny=16\nnz=17\n"
        "[run]\nspinup=5.0\nduration=4.0\ncheckpoint_every=3\n"
        "[output]\ninterval=1.0\nz_max=60.0\nstats_interval=2.0\n"
        "[[stages]]\ncoarsen=2\nduration=3.0\n")
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]) + os.pathsep
               + os.environ.get("PYTHONPATH", ""))
    assert main(["run", str(toml), "--quiet", "--output", str(tmp_path / "serial")]) == 0
    cmd = [mpiexec, "-n", "2", sys.executable, "-m", "les.cli", "run", str(toml), "--quiet"]
    subprocess.run(cmd + ["--output", str(tmp_path / "mpi")], check=True, timeout=300, env=env)
    subprocess.run(cmd + ["--output", str(tmp_path / "mpi2"), "--stop-after-steps", "1"],
                   check=True, timeout=300, env=env)
    subprocess.run(cmd + ["--output", str(tmp_path / "mpi2"), "--restart"], check=True,
                   timeout=300, env=env)
    with h5py.File(tmp_path / "serial" / "severe_les.h5") as a:
        for other in ("mpi", "mpi2"):
            with h5py.File(tmp_path / other / "severe_les.h5") as b:
                for c in "uvw":
                    np.testing.assert_array_equal(a[c][:], b[c][:])
