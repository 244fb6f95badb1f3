"""Readers of wind-energy turbulence files into :class:`~gustenv.wind.GridField`.

TurbSim full-field ``.bts`` (binary, little-endian; TurbSim user's guide, appendix "full-field
binary output")::

    int16 ID (7: ordinary, 8: periodic); int32 nz, ny, n_tower, nt
    float32 dz, dy, dt, U_hub, z_hub, z_bottom
    float32 slope_u, offset_u, slope_v, offset_v, slope_w, offset_w
    int32 n; n bytes of description                      (70 + n bytes of header)
    per time step: int16 (u, v, w) per grid point, y fastest, then z; then the tower points
    value = (int16 - offset) / slope; u includes the mean wind

The records are time series on a (y, z) plane at x = 0 (y centred on 0, z from z_bottom);
they become a frozen box convected at U_hub along +x exactly as gustenv's own synthesised
boxes (:mod:`gustenv.wind.frozen`): ``velocity((0, y, z), t) = record(y, z, t)``. A
periodic file (ID 8) is periodic in x; otherwise the box covers x in [-U_hub T, 0],
T = (nt - 1) dt. Tower points are not read.

HAWC2 Mann boxes: three files (u, v, w) of little-endian float32, ``nx * ny * nz`` values
each, z fastest, then y, then x (the layout of Mann's generator and of Mann.rs), fluctuations
in Mann's frame = frame G (x along the mean wind, z up); the shape and spacing are not in the
files and must be given.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from gustenv.errors import FieldFormatError
from gustenv.wind.field import GridField

__all__ = ["read_turbsim_bts", "read_hawc2_box", "read_bts_header", "BTS_HEADER_BYTES"]

BTS_HEADER_BYTES = 70
"""Fixed part of a .bts header before the description text [bytes]."""

_HEAD = struct.Struct("<h4i6f6fi")


def read_bts_header(path) -> dict:
    """Parse and validate a TurbSim ``.bts`` header; checks the file size against it.

    Returns a dict with ``id, nz, ny, n_tower, nt, dz, dy, dt, u_hub, z_hub, z_bottom,
    slope (3,), offset (3,), description, data_offset``.

    Raises
    ------
    FieldFormatError
        Too short for a header, impossible header values, or a size that does not match.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"TurbSim file not found: {path}")
    size = path.stat().st_size
    with open(path, "rb") as f:
        raw = f.read(_HEAD.size)
        if len(raw) < _HEAD.size:
            raise FieldFormatError(f"{path}: {size} bytes is too short for a TurbSim .bts "
                                   f"header ({BTS_HEADER_BYTES} bytes + description)")
        v = _HEAD.unpack(raw)
        nchar = v[17]
        if not 0 <= nchar <= size:
            raise FieldFormatError(f"{path}: description length {nchar} bytes is impossible "
                                   f"for a {size}-byte file")
        desc = f.read(nchar).decode("ascii", errors="replace")
    h = dict(id=v[0], nz=v[1], ny=v[2], n_tower=v[3], nt=v[4], dz=v[5], dy=v[6], dt=v[7],
             u_hub=v[8], z_hub=v[9], z_bottom=v[10], slope=np.array(v[11:17:2], np.float32),
             offset=np.array(v[12:17:2], np.float32), description=desc.strip(),
             data_offset=BTS_HEADER_BYTES + nchar)
    if h["id"] not in (7, 8):
        raise FieldFormatError(f"{path}: TurbSim file ID is {h['id']}; expected 7 (ordinary) "
                               f"or 8 (periodic) full-field .bts")
    for key in ("nz", "ny", "nt"):
        if h[key] < 1:
            raise FieldFormatError(f"{path}: header {key} = {h[key]}; must be >= 1")
    if h["n_tower"] < 0:
        raise FieldFormatError(f"{path}: header n_tower = {h['n_tower']}; must be >= 0")
    for key in ("dt",) + (("dz",) if h["nz"] > 1 else ()) + (("dy",) if h["ny"] > 1 else ()):
        if not np.isfinite(h[key]) or h[key] <= 0:
            raise FieldFormatError(f"{path}: header {key} = {h[key]}; must be > 0")
    if not np.isfinite(h["u_hub"]) or h["u_hub"] <= 0:
        raise FieldFormatError(f"{path}: header U_hub = {h['u_hub']} m/s; must be > 0 (the "
                               f"Taylor convection speed)")
    if np.any(~np.isfinite(h["slope"])) or np.any(h["slope"] == 0):
        raise FieldFormatError(f"{path}: header slopes {h['slope'].tolist()} must be finite and "
                               f"non-zero")
    expected = h["data_offset"] + 6 * h["nt"] * (h["ny"] * h["nz"] + h["n_tower"])
    if size != expected:
        raise FieldFormatError(
            f"{path}: file is {size} bytes but its header (nz={h['nz']}, ny={h['ny']}, "
            f"n_tower={h['n_tower']}, nt={h['nt']}, {nchar}-byte description) needs "
            f"{expected} bytes: {h['data_offset']} + 6 * {h['nt']} * ({h['ny']} * {h['nz']} "
            f"+ {h['n_tower']}); truncated or not a full-field .bts")
    return h


def read_turbsim_bts(path, method: str = "linear") -> GridField:
    """A TurbSim full-field ``.bts`` file as a frozen :class:`GridField` (see module doc).

    Parameters
    ----------
    path : str or Path
    method : {"linear", "nearest"}
        Spatial interpolation.
    """
    h = read_bts_header(path)
    nt, nz, ny, ntw = h["nt"], h["nz"], h["ny"], h["n_tower"]
    raw = np.fromfile(path, dtype="<i2", offset=h["data_offset"]).reshape(nt, ny * nz + ntw, 3)
    grid = raw[:, : ny * nz, :].reshape(nt, nz, ny, 3)
    periodic = h["id"] == 8
    # box index j holds the record at time step (-j) mod nt (periodic) or nt - 1 - j
    order = (-np.arange(nt)) % nt if periodic else np.arange(nt)[::-1]
    comps = []
    for c in range(3):
        rec = (grid[order, :, :, c].astype(np.float32) - h["offset"][c]) / h["slope"][c]
        comps.append(np.ascontiguousarray(np.moveaxis(rec, 0, -1))[None])
    U = float(h["u_hub"])
    step = U * float(h["dt"])
    x = np.arange(nt) * step if periodic else (np.arange(nt) - (nt - 1)) * step
    y = (np.arange(ny) - 0.5 * (ny - 1)) * float(h["dy"])
    z = float(h["z_bottom"]) + np.arange(nz) * float(h["dz"])
    attrs = dict(turbsim_id=h["id"], dt=float(h["dt"]), U_hub=U, z_hub=float(h["z_hub"]),
                 description=h["description"], file=str(Path(path).name))
    return GridField(x, y, z, [0.0], *comps, periodic=(periodic, False, False),
                     frozen_velocity=(U, 0.0, 0.0), method=method, source="turbsim",
                     attrs=attrs)


def read_hawc2_box(paths, shape, spacing, *, mean_wind: float, z_bottom: float | None = None,
                   periodic=(True, False, False), method: str = "linear") -> GridField:
    """A HAWC2 / Mann turbulence box (three float32 files) as a frozen :class:`GridField`.

    Parameters
    ----------
    paths : 3 paths
        The u, v and w files.
    shape : (nx, ny, nz)
        Box points; each file must hold exactly ``nx * ny * nz`` float32 values.
    spacing : (dx, dy, dz)
        Grid spacing [m].
    mean_wind : float
        Mean wind U [m/s], > 0: added to u and the box is convected at U along +x.
    z_bottom : float, optional
        Height of the lowest plane [m]; default ``dz``. y is centred on 0.
    periodic : 3 booleans
        Axes along which the box wraps (FFT boxes are periodic in x; in y and z only when
        generated so; default x only).
    method : {"linear", "nearest"}
    """
    paths = [Path(p) for p in (paths if not isinstance(paths, (str, Path)) else [paths])]
    if len(paths) != 3:
        raise ValueError(f"a HAWC2 box is three files (u, v, w); got {len(paths)}")
    shape = tuple(shape)
    spacing = tuple(float(d) for d in spacing)
    if len(shape) != 3 or any(int(n) != n or n < 1 for n in shape):
        raise ValueError(f"shape must be 3 positive integers (nx, ny, nz); got {shape}")
    if len(spacing) != 3 or any(not np.isfinite(d) or d <= 0 for d in spacing):
        raise ValueError(f"spacing must be 3 positive lengths (dx, dy, dz) [m]; got {spacing}")
    if not np.isfinite(mean_wind) or mean_wind <= 0:
        raise ValueError(f"mean_wind must be finite and > 0 m/s; got {mean_wind}")
    nx, ny, nz = (int(n) for n in shape)
    comps = []
    for name, p in zip("uvw", paths):
        if not p.exists():
            raise FileNotFoundError(f"HAWC2 {name} file not found: {p}")
        size = p.stat().st_size
        if size != 4 * nx * ny * nz:
            raise FieldFormatError(f"{p}: {size} bytes; a {nx} x {ny} x {nz} float32 box needs "
                                   f"{4 * nx * ny * nz} bytes")
        a = np.fromfile(p, dtype="<f4").reshape(nx, ny, nz)
        a = np.ascontiguousarray(a.transpose(2, 1, 0), dtype=np.float32)
        if name == "u":
            a += np.float32(mean_wind)
        comps.append(a[None])
    dx, dy, dz = spacing
    zb = dz if z_bottom is None else float(z_bottom)
    x = np.arange(nx) * dx
    y = (np.arange(ny) - 0.5 * (ny - 1)) * dy
    z = zb + np.arange(nz) * dz
    return GridField(x, y, z, [0.0], *comps, periodic=periodic,
                     frozen_velocity=(float(mean_wind), 0.0, 0.0), method=method,
                     source="hawc2", attrs=dict(U_ref=float(mean_wind),
                                                files=",".join(p.name for p in paths)))
