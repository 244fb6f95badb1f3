"""LES output: wind-field snapshots, statistics and checkpoints.

* Snapshots of the sub-volume z ≤ z_max are gathered to rank 0 one plane at a time and spooled
  into float32 memory-mapped files in the run folder, so memory stays bounded by a plane; at
  the end of the run they are written in the ``gustenv.wind`` format with
  :func:`gustenv.wind.write_field` (temporary name, then rename) with periodic x and y and
  ``source = "les"``.
* Statistics: time averages of plane-averaged profiles (mean velocity, variances, resolved and
  SGS fluxes), the u* time series and streamwise spectra at the nodes nearest 10 m and any
  further requested heights.
* Checkpoints: the full float64 state plus the run's counters and statistics accumulators in
  one HDF5 file written by rank 0 (temporary name, then rename); every rank reads its own
  slab back on restart, so a resumed run continues bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from gustenv._atomic import atomic_path

__all__ = ["SnapshotSpool", "Statistics", "History", "read_history", "write_checkpoint",
           "read_checkpoint", "atomic_h5"]


class atomic_h5:
    """Context manager: an h5py file written under a temporary name, renamed on success."""

    def __init__(self, path):
        self.path = Path(path)

    def __enter__(self):
        self._atomic = atomic_path(self.path)       # the file format's atomic write (0644)
        self.tmp = self._atomic.__enter__()
        self.f = h5py.File(self.tmp, "w")
        return self.f

    def __exit__(self, exc_type, exc, tb):
        self.f.close()
        return self._atomic.__exit__(exc_type, exc, tb)


class SnapshotSpool:
    """Float32 memory-mapped store of the snapshots (rank 0 only).

    Parameters
    ----------
    folder : Path
        Run folder (holds ``spool_u.f32`` etc.).
    nt, nz, ny, nx : int
        Capacity: snapshots and sub-volume size.
    resume : bool
        Reopen existing spool files instead of creating them.
    """

    def __init__(self, folder: Path, nt: int, nz: int, ny: int, nx: int, resume: bool = False):
        self.folder = Path(folder)
        self.shape = (int(nt), int(nz), int(ny), int(nx))
        mode = "r+" if resume else "w+"
        self.paths = {c: self.folder / f"spool_{c}.f32" for c in "uvw"}
        if resume:
            for p in self.paths.values():
                if not p.exists():
                    raise FileNotFoundError(f"cannot resume: snapshot spool {p} is missing")
        self.arrays = {c: np.memmap(p, dtype=np.float32, mode=mode, shape=self.shape)
                       for c, p in self.paths.items()}

    def put(self, comp: str, i: int, k: int, plane: np.ndarray) -> None:
        """Store level ``k`` of component ``comp`` of snapshot ``i``."""
        self.arrays[comp][i, k] = plane

    def finish(self, path, x, y, z, t, **attrs) -> Path:
        """Write the gustenv.wind file from the spooled snapshots and delete the spool."""
        from gustenv.wind import write_field
        n = len(t)
        for a in self.arrays.values():
            a.flush()
        out = write_field(path, x, y, z, t, self.arrays["u"][:n], self.arrays["v"][:n],
                          self.arrays["w"][:n], source="les", periodic=(True, True, False),
                          **attrs)
        self.arrays.clear()
        for p in self.paths.values():
            p.unlink()
        return out


class Statistics:
    """Running time averages of plane-averaged LES statistics.

    Parameters
    ----------
    z : ndarray
        Node heights [m].
    x_length : float
        Domain length [m] (for the spectra's wavenumbers).
    nx : int
        Nodes in x.
    z_spectra : sequence of float
        Heights of the spectra (the nearest node above the wall is used) [m].
    """

    PROFILES = ("U", "V", "W", "uu", "vv", "ww", "uw", "vw", "tau13", "tau23")

    def __init__(self, z: np.ndarray, x_length: float, nx: int, z_spectra=(10.0,)):
        self.z = np.asarray(z, float)
        # nearest nodes above the wall node (the first requested height is 10 m by default)
        zs = np.atleast_1d(np.asarray(z_spectra, float))
        self.k_spec = [1 + int(np.argmin(np.abs(self.z[1:] - h))) for h in zs]
        self.kx = 2 * np.pi * np.arange(nx // 2 + 1) / x_length
        self.nx = nx
        self.x_length = x_length
        self.n = 0
        self.sums = {p: np.zeros_like(self.z) for p in self.PROFILES}
        self.spec = {c: np.zeros((len(self.k_spec), nx // 2 + 1)) for c in "uvw"}
        self.times: list[float] = []
        self.u_star: list[float] = []
        self.U_series: list[np.ndarray] = []   # U(z) of every sample (momentum storage)

    def sample(self, model) -> None:
        """Add the model's current state (collective over the ranks)."""
        d = model.decomp
        g = model.grid
        npl = g.nx * g.ny
        model.refresh_diagnostics()

        def pmean(a):
            return d.allreduce_sum(a.sum(axis=(1, 2))) / npl

        U, V, W = pmean(model.u), pmean(model.v), pmean(model.w)
        up = model.u - U[:, None, None]
        vp = model.v - V[:, None, None]
        wp = model.w - W[:, None, None]
        vals = {"U": U, "V": V, "W": W, "uu": pmean(up * up), "vv": pmean(vp * vp),
                "ww": pmean(wp * wp), "uw": pmean(up * wp), "vw": pmean(vp * wp),
                "tau13": model.last_tau13, "tau23": model.last_tau23}
        for p in self.PROFILES:
            self.sums[p] += vals[p]
        for comp, arr, mean in (("u", model.u, U), ("v", model.v, V), ("w", model.w, W)):
            for i, (k, plane) in enumerate(d.gather_z_levels(arr, self.k_spec)):
                if plane is not None:
                    f = np.fft.rfft(plane - mean[k], axis=1) / self.nx
                    e = (np.abs(f) ** 2).mean(axis=0)
                    e[1:(self.nx + 1) // 2] *= 2  # one-sided
                    self.spec[comp][i] += e / (2 * np.pi / self.x_length)
        self.n += 1
        self.times.append(model.time)
        self.u_star.append(model.friction_velocity())
        self.U_series.append(np.array(U, float))

    def means(self) -> dict:
        """Time-averaged profiles (dict of arrays) and spectra."""
        if self.n == 0:
            raise ValueError("no statistics samples were taken")
        out = {p: s / self.n for p, s in self.sums.items()}
        for c, s in self.spec.items():
            out[f"E_{c}"] = s / self.n
        return out

    def state(self) -> dict:
        """Accumulators for a checkpoint."""
        st = {f"sum_{p}": s for p, s in self.sums.items()}
        st.update({f"spec_{c}": s for c, s in self.spec.items()})
        st["times"] = np.asarray(self.times, float)
        st["u_star"] = np.asarray(self.u_star, float)
        st["U_series"] = np.asarray(self.U_series, float).reshape(-1, self.z.size)
        st["n"] = np.asarray(self.n)
        return st

    def restore(self, st: dict) -> None:
        """Restore the accumulators from :meth:`state`."""
        for p in self.PROFILES:
            self.sums[p] = np.array(st[f"sum_{p}"])
        for c in "uvw":
            self.spec[c] = np.array(st[f"spec_{c}"])
        self.times = list(np.array(st["times"]))
        self.u_star = list(np.array(st["u_star"]))
        self.U_series = list(np.array(st["U_series"])) if "U_series" in st else []
        self.n = int(st["n"])

    def write(self, path, model, **attrs) -> Path:
        """Write the statistics file (rank 0 calls it; no collectives)."""
        m = self.means()
        zop = model.ops.z["d1", 1]
        dUdz = zop.apply(m["U"])
        with atomic_h5(path) as f:
            f.attrs["format"] = "les.statistics"
            for k, v in attrs.items():
                if v is not None:
                    f.attrs[k] = v
            f.attrs["n_samples"] = self.n
            f.create_dataset("z_spectra", data=self.z[self.k_spec])
            f.create_dataset("z", data=self.z)
            for p in self.PROFILES:
                f.create_dataset(p, data=m[p])
            f.create_dataset("dUdz", data=dUdz)
            f.create_dataset("kx", data=self.kx)
            for c in "uvw":  # E_c[i, :] at height z_spectra[i]
                f.create_dataset(f"E_{c}", data=m[f"E_{c}"])
            f.create_dataset("time", data=np.asarray(self.times))
            f.create_dataset("u_star_series", data=np.asarray(self.u_star))
            if len(self.U_series) == self.n:
                f.create_dataset("U_series", data=np.asarray(self.U_series, float))
        return Path(path)


def write_checkpoint(path, model, counters: dict, stats: Statistics | None) -> None:
    """Write the full state and the run counters (collective; rank 0 writes).

    Parameters
    ----------
    path : Path
        Checkpoint file.
    model : les.solver.LES
    counters : dict of float/int
        Run counters (snapshot index, next output times, ...).
    stats : Statistics or None
    """
    d = model.decomp
    g = model.grid
    root = d.rank == 0
    ctx = atomic_h5(path) if root else None
    f = ctx.__enter__() if root else None
    try:
        for name in ("u", "v", "w"):
            arr = getattr(model, name)
            ds = f.create_dataset(name, shape=g.shape, dtype=np.float64) if root else None
            for k, plane in d.gather_z_levels(arr, range(g.nz)):
                if root:
                    ds[k] = plane
        if root:
            f.attrs["time"] = model.time
            f.attrs["nstep"] = model.nstep
            f.attrs["shape"] = np.asarray(g.shape)
            for k, v in counters.items():
                f.attrs[k] = v
            if stats is not None:
                grp = f.create_group("stats")
                for k, v in stats.state().items():
                    grp.create_dataset(k, data=v)
    except BaseException:
        if root:
            ctx.__exit__(RuntimeError, None, None)
        raise
    if root:
        ctx.__exit__(None, None, None)


def read_checkpoint(path, model, stats: Statistics | None) -> dict:
    """Load a checkpoint into ``model`` (each rank reads its slab); returns the counters."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"checkpoint not found: {path}")
    d = model.decomp
    _, ys, xs = d.slices("z")
    with h5py.File(path, "r") as f:
        shape = tuple(int(s) for s in f.attrs["shape"])
        if shape != model.grid.shape:
            raise ValueError(f"checkpoint grid {shape} does not match the config grid "
                             f"{model.grid.shape}")
        u, v, w = (f[c][:, ys, xs] for c in "uvw")
        model.set_state(u, v, w, time=float(f.attrs["time"]), nstep=int(f.attrs["nstep"]))
        counters = {k: f.attrs[k] for k in f.attrs if k not in ("time", "nstep", "shape")}
        if stats is not None and "stats" in f:
            stats.restore({k: f["stats"][k][()] for k in f["stats"]})
    return counters


class History:
    """Plane-averaged diagnostics against time through the stages of a run.

    Every sample stores the time [s], u* [m/s] from the mean wall stress, the resolved
    turbulent kinetic energy ½⟨u'ᵢu'ᵢ⟩ averaged over the domain (trapezoid in z) [m²/s²],
    the spin-up body force [m/s²] (:mod:`les.equilibrate`; 0 without it) and the profiles
    U(z), σ_u(z), σ_w(z) [m/s] on the node heights of the grid. u* is the
    one of the last right-hand side (the last RK3 substep of the step).

    Parameters
    ----------
    z : ndarray
        Node heights of the grid [m].
    """

    SERIES = ("time", "u_star", "tke", "body_force")
    PROFILES = ("U", "sigma_u", "sigma_w")

    def __init__(self, z: np.ndarray):
        self.z = np.asarray(z, float)
        self.rows = {k: [] for k in self.SERIES + self.PROFILES}

    def sample(self, model) -> None:
        """Add the model's state (collective; call after a step so u* is current)."""
        d = model.decomp
        npl = model.grid.nx * model.grid.ny

        def pmean(a):
            return d.allreduce_sum(a.sum(axis=(1, 2))) / npl

        means = [pmean(c) for c in (model.u, model.v, model.w)]
        var = [pmean((c - m[:, None, None]) ** 2)
               for c, m in zip((model.u, model.v, model.w), means)]
        wz = np.ones_like(self.z)
        wz[0] = wz[-1] = 0.5
        tke = 0.5 * float(wz @ (var[0] + var[1] + var[2])) / wz.sum()
        vals = {"time": model.time, "u_star": model.friction_velocity(), "tke": tke,
                "body_force": model.body_force,
                "U": means[0], "sigma_u": np.sqrt(var[0]), "sigma_w": np.sqrt(var[2])}
        for k, v in vals.items():
            self.rows[k].append(np.array(v, float))

    def __len__(self) -> int:
        return len(self.rows["time"])

    def arrays(self) -> dict:
        """The samples as arrays (series 1D, profiles ``(n, nz)``)."""
        out = {k: np.array(v, float) for k, v in self.rows.items()}
        for k in self.PROFILES:
            out[k] = out[k].reshape(len(self), self.z.size)
        return out

    def write(self, path, **attrs) -> Path:
        """Write ``z`` and the samples to an HDF5 file (rank 0 only)."""
        with atomic_h5(path) as f:
            f.attrs["format"] = "les.history"
            for k, v in attrs.items():
                if v is not None:
                    f.attrs[k] = v
            f.create_dataset("z", data=self.z)
            for k, v in self.arrays().items():
                f.create_dataset(k, data=v)
        return Path(path)

    def load(self, path, until: float) -> None:
        """Read back a written history, keeping the samples at times <= ``until`` [s]."""
        with h5py.File(path, "r") as f:
            t = f["time"][()]
            keep = t <= until + 1e-9 * max(1.0, abs(until))
            for k in self.rows:  # a history written before a series existed: nan
                self.rows[k] = (list(f[k][()][keep]) if k in f
                                else [np.nan] * int(keep.sum()))


def read_history(path) -> dict:
    """A history file as a dict of arrays (``z``, ``time``, ``u_star``, ``tke``, profiles)."""
    with h5py.File(path, "r") as f:
        out = {k: f[k][()] for k in f}
        out.update({f"attr_{k}": v for k, v in f.attrs.items()})
    return out
