"""Gridded 3D/4D wind fields: the paper's LES reader, also used for the stochastic boxes.

A :class:`GridField` holds velocity on a regular (x, y, z) grid at one or more snapshot times.
Sampling is trilinear (default) or nearest-neighbour in space and linear in time between the
two snapshots around ``t``. Periodic axes wrap (period ``n * spacing``); a length-1 axis means
"uniform along that axis"; a frozen box (Taylor's hypothesis) gives
``velocity(p, t) = box(p - frozen_velocity * t)``.

Storage modes of :func:`open_field`:

``"memmap"``
    the file's contiguous datasets are memory-mapped; nothing is read until sampled.
``"ram"``
    only the snapshots needed are read into memory (a two-snapshot cache, so a simulation
    marching forward in time reads each snapshot once).
"""

from __future__ import annotations

from collections import OrderedDict
from pathlib import Path

import h5py
import numpy as np

from gustenv.errors import FieldBoundsError, FieldFormatError
from gustenv.wind._kernels import sample_grid
from gustenv.wind.base import WindField, as_points, as_time, as_vector3
from gustenv.wind.fileformat import COMPONENTS, check_axis, read_header, write_field

__all__ = ["GridField", "open_field"]

_METHODS = ("linear", "nearest")


class _ArraySnapshots:
    """Snapshots held as arrays (in memory or memory-mapped), shape (nt, nz, ny, nx) each."""

    def __init__(self, u, v, w):
        self.data = (u, v, w)
        self.reads = 0
        self._views: OrderedDict[int, tuple] = OrderedDict()   # the two last asked for

    def get(self, i: int):
        views = self._views.get(i)
        if views is None:
            views = tuple(np.ascontiguousarray(np.asarray(c[i]), dtype=np.float32)
                          for c in self.data)
            self._views[i] = views
            if len(self._views) > 2:
                self._views.popitem(last=False)
        return views


class _FileSnapshots:
    """Snapshots read from an HDF5 file on demand, keeping the most recent ``keep`` in RAM."""

    def __init__(self, path: Path, keep: int = 2):
        self.path = path
        self.keep = keep
        self.cache: OrderedDict[int, tuple] = OrderedDict()
        self.reads = 0

    def get(self, i: int):
        if i in self.cache:
            self.cache.move_to_end(i)
            return self.cache[i]
        with h5py.File(self.path, "r") as f:
            snap = tuple(np.ascontiguousarray(f[c][i], dtype=np.float32) for c in COMPONENTS)
        self.reads += 1
        self.cache[i] = snap
        while len(self.cache) > self.keep:
            self.cache.popitem(last=False)
        return snap


class GridField(WindField):
    """Velocity on a regular grid in frame G, optionally time-resolved and/or frozen.

    Parameters
    ----------
    x, y, z : array (nx,), (ny,), (nz,)
        Uniform coordinates in G [m]; length 1 means uniform along that axis.
    t : array (nt,)
        Snapshot times [s] (length 1: steady or frozen box).
    u, v, w : array (nt, nz, ny, nx)
        Total velocity components in G [m/s] (stored as float32).
    periodic : 3 booleans
        Which of x, y, z wrap around.
    frozen_velocity : 3 floats, optional
        Taylor convection velocity of the box [m/s].
    method : {"linear", "nearest"}
        Spatial interpolation.
    source : str
        Generator name, written to files.
    attrs : dict, optional
        Free metadata (case, seed, generator parameters).
    """

    def __init__(self, x, y, z, t, u, v, w, *, periodic=(False, False, False),
                 frozen_velocity=None, method: str = "linear", source: str = "grid",
                 attrs: dict | None = None, _snapshots=None):
        self.x, self.y, self.z, self.t = (check_axis(n, a) for n, a in zip("xyzt", (x, y, z, t)))
        shape = (self.t.size, self.z.size, self.y.size, self.x.size)
        if _snapshots is None:
            arrays = []
            for name, arr in zip(COMPONENTS, (u, v, w)):
                arr = np.asarray(arr, dtype=np.float32)
                if arr.shape != shape:
                    raise ValueError(f"component {name} has shape {arr.shape}; expected "
                                     f"(nt, nz, ny, nx) = {shape}")
                if not np.all(np.isfinite(arr)):
                    raise ValueError(f"component {name} contains non-finite values")
                arrays.append(arr)
            _snapshots = _ArraySnapshots(*arrays)
        self._snapshots = _snapshots
        self.shape = shape
        p = tuple(bool(b) for b in np.asarray(periodic, dtype=bool).ravel())
        if len(p) != 3:
            raise ValueError(f"periodic must be 3 booleans (x, y, z); got {periodic}")
        self.periodic = p
        if frozen_velocity is not None:
            frozen_velocity = as_vector3(frozen_velocity, "frozen_velocity [m/s]")
        self.frozen_velocity = frozen_velocity
        if method not in _METHODS:
            raise ValueError(f"method must be one of {_METHODS}; got {method!r}")
        self.method = method
        self.source = source
        self.attrs = dict(attrs or {})
        axes = (self.x, self.y, self.z)
        self._origin = np.array([a[0] for a in axes])
        self._spacing = np.array([a[1] - a[0] if a.size > 1 else 1.0 for a in axes])
        self._n = np.array([a.size for a in axes], dtype=np.int64)
        self._periodic = np.array(self.periodic, dtype=np.bool_)
        self._pair = (None, None)

    # -- geometry -------------------------------------------------------------------------
    @property
    def extent(self) -> list[tuple[float, float]]:
        """Covered interval of x, y, z [m] (a periodic axis covers one period)."""
        out = []
        for a, h, per in zip((self.x, self.y, self.z), self._spacing, self.periodic):
            hi = a[-1] + h if per and a.size > 1 else a[-1]
            out.append((float(a[0]), float(hi)))
        return out

    @property
    def time_range(self) -> tuple[float, float]:
        """First and last snapshot time [s]; a single snapshot is valid at every time."""
        return float(self.t[0]), float(self.t[-1])

    @property
    def snapshot_reads(self) -> int:
        """How many snapshots were read from disk so far (``ram`` mode)."""
        return self._snapshots.reads

    def snapshot(self, i: int):
        """Velocity components (u, v, w) of snapshot ``i``, each float32 (nz, ny, nx)."""
        if not 0 <= i < self.t.size:
            raise ValueError(f"snapshot index {i} outside [0, {self.t.size - 1}]")
        return self._snapshots.get(i)

    # -- sampling -------------------------------------------------------------------------
    def _time_weights(self, t: float):
        nt = self.t.size
        if nt == 1:
            return 0, 0, 0.0
        t0, t1 = self.t[0], self.t[-1]
        tol = 1e-9 * max(1.0, abs(t1))
        if t < t0 - tol or t > t1 + tol:
            raise FieldBoundsError(f"time t = {t} s is outside the field's record "
                                   f"[{t0}, {t1}] s")
        i = int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, nt - 2))
        wgt = float(np.clip((t - self.t[i]) / (self.t[i + 1] - self.t[i]), 0.0, 1.0))
        return i, i + 1, wgt

    def velocity(self, points, t: float = 0.0) -> np.ndarray:
        p = as_points(points)
        t = as_time(t)
        i0, i1, wgt = self._time_weights(t)
        a = self.snapshot(i0)
        b = self.snapshot(i1) if wgt != 0.0 else a
        shift = self.frozen_velocity * t if self.frozen_velocity is not None else np.zeros(3)
        out = np.empty_like(p)
        status = sample_grid(p, shift, self._origin, self._spacing, self._n, self._periodic,
                             a[0], a[1], a[2], b[0], b[1], b[2], wgt,
                             self.method == "nearest", out)
        if status >= 0:
            self._raise_outside(p, int(status), shift, t)
        return out

    def _raise_outside(self, p, status: int, shift, t: float):
        i, axis = divmod(status, 3)
        name = "xyz"[axis]
        lo, hi = self.extent[axis]
        where = f"points[{i}] = {p[i].tolist()} m"
        if self.frozen_velocity is not None and shift[axis] != 0.0:
            where += (f" (convected to {name} = {p[i, axis] - shift[axis]:.6g} m in the frozen "
                      f"box at t = {t} s)")
        raise FieldBoundsError(f"{where} lies outside the wind field along {name}: valid range "
                               f"[{lo:.6g}, {hi:.6g}] m ({name} is not periodic)")

    # -- output ---------------------------------------------------------------------------
    def save(self, path, **attrs) -> Path:
        """Write this field in the gustenv.wind HDF5 format (DESIGN.md)."""
        data = [np.empty(self.shape, dtype=np.float32) for _ in COMPONENTS]
        for i in range(self.t.size):
            snap = self.snapshot(i)
            for c in range(3):
                data[c][i] = snap[c]
        meta = {**self.attrs, **attrs}
        return write_field(path, self.x, self.y, self.z, self.t, *data, source=self.source,
                           periodic=self.periodic, frozen_velocity=self.frozen_velocity, **meta)

    def with_method(self, method: str) -> "GridField":
        """The same data sampled with another interpolation method (no copy)."""
        return GridField(self.x, self.y, self.z, self.t, None, None, None,
                         periodic=self.periodic, frozen_velocity=self.frozen_velocity,
                         method=method, source=self.source, attrs=self.attrs,
                         _snapshots=self._snapshots)

    def __repr__(self):
        nt, nz, ny, nx = self.shape
        kind = "frozen box" if self.frozen_velocity is not None else "field"
        return (f"GridField({self.source} {kind}, nx={nx}, ny={ny}, nz={nz}, nt={nt}, "
                f"extent={self.extent}, periodic={self.periodic})")


def _memmap_dataset(path: Path, ds) -> np.ndarray:
    if ds.chunks is not None or ds.compression is not None:
        raise FieldFormatError(f"{path}: dataset {ds.name} is chunked or compressed and cannot "
                               f"be memory-mapped; open it with mode='ram'")
    offset = ds.id.get_offset()
    if offset is None:
        raise FieldFormatError(f"{path}: dataset {ds.name} has no data")
    return np.memmap(path, dtype=ds.dtype, mode="r", offset=offset, shape=ds.shape)


def open_field(path, mode: str = "memmap", method: str = "linear", **reader_args) -> GridField:
    """Open a wind field file as a :class:`GridField`, the reader picked by the file's form.

    A gustenv.wind HDF5 file (DESIGN.md); a TurbSim full-field ``.bts`` (recognised by not
    being HDF5; its header is validated); or, when ``path`` is a sequence of three files, a
    HAWC2 Mann box (``reader_args``: ``shape``, ``spacing``, ``mean_wind``, ... of
    :func:`gustenv.wind.readers.read_hawc2_box`). TurbSim and HAWC2 data are converted into
    memory whatever ``mode``.

    Parameters
    ----------
    path : str or Path, or 3 paths
    mode : {"memmap", "ram"}
        ``memmap`` maps the data from disk; ``ram`` reads only the snapshots needed
        (two kept in memory).
    method : {"linear", "nearest"}
        Spatial interpolation.
    """
    if mode not in ("memmap", "ram"):
        raise ValueError(f"mode must be 'memmap' or 'ram'; got {mode!r}")
    if not isinstance(path, (str, Path)):
        from gustenv.wind.readers import read_hawc2_box

        return read_hawc2_box(path, method=method, **reader_args)
    if reader_args:
        raise ValueError(f"open_field takes {sorted(reader_args)} only for HAWC2 boxes (a "
                         f"sequence of three files); got the single file {path}")
    if Path(path).is_file() and not h5py.is_hdf5(path):
        from gustenv.wind.readers import read_turbsim_bts

        try:
            return read_turbsim_bts(path, method=method)
        except FieldFormatError as exc:
            raise FieldFormatError(f"{path} is not an HDF5 file (gustenv.wind) and not a "
                                   f"readable TurbSim .bts: {exc}") from None
    head = read_header(path)
    if mode == "memmap":
        with h5py.File(head.path, "r") as f:
            arrays = [_memmap_dataset(head.path, f[c]) for c in COMPONENTS]
        snaps = _ArraySnapshots(*arrays)
    else:
        snaps = _FileSnapshots(head.path)
    return GridField(head.x, head.y, head.z, head.t, None, None, None,
                     periodic=head.periodic, frozen_velocity=head.frozen_velocity,
                     method=method, source=head.source, attrs=head.attrs, _snapshots=snaps)
