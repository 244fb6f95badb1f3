"""TurbSim .bts and HAWC2 Mann-box readers (gustenv.wind.readers) and open_field's dispatch.

The files are written here by the published layouts (TurbSim user's guide, full-field binary
format; HAWC2 / Mann box: float32, z fastest, then y, then x), docs/verification.md item 25;
the .bts reader is also checked against openfast-io's TurbSimFile (a [dev] dependency).
"""

import struct

import numpy as np
import pytest

from gustenv.errors import FieldFormatError
from gustenv.wind import GridField, open_field, read_hawc2_box, read_turbsim_bts

NT, NY, NZ, NTWR = 40, 5, 4, 2
DT, DY, DZ, U_HUB, Z_HUB, Z_BOT = 0.05, 2.0, 3.0, 8.0, 9.0, 4.5


def _records(seed=0):
    """u, v, w time series (nt, nz, ny) [m/s], u with the mean wind."""
    rng = np.random.default_rng(seed)
    u = U_HUB + rng.normal(0, 1.0, (NT, NZ, NY))
    v = rng.normal(0, 0.8, (NT, NZ, NY))
    w = rng.normal(0, 0.5, (NT, NZ, NY))
    return u, v, w


def write_bts(path, recs, ident=7, desc=b"gustenv test file", n_tower=NTWR, truncate=0):
    """Write a full-field .bts by the published layout; returns the int16 data and the
    (slope, offset) pairs used."""
    ints, scales = [], []
    for r in recs:
        lo, hi = r.min(), r.max()
        slope = np.float32(65535.0 / (hi - lo))
        offset = np.float32(-32768.0 - slope * lo)
        q = np.clip(np.round(r * slope + offset), -32768, 32767).astype("<i2")
        ints.append(q)
        scales.append((slope, offset))
    head = struct.pack("<h4i6f6fi", ident, NZ, NY, n_tower, NT, DZ, DY, DT, U_HUB, Z_HUB, Z_BOT,
                       scales[0][0], scales[0][1], scales[1][0], scales[1][1], scales[2][0],
                       scales[2][1], len(desc)) + desc
    body = bytearray()
    tower = np.zeros((n_tower, 3), "<i2")
    for it in range(NT):
        grid = np.stack([q[it] for q in ints], axis=-1)      # (nz, ny, 3): y fastest per z
        body += grid.astype("<i2").tobytes() + tower.tobytes()
    data = head + bytes(body)
    path.write_bytes(data[: len(data) - truncate] if truncate else data)
    return ints, scales


def _dequantised(ints, scales):
    return [(q.astype(np.float32) - off) / sl for q, (sl, off) in zip(ints, scales)]


def test_bts_reads_back_exactly(tmp_path):
    """Every grid value comes back as (int16 - offset) / slope, at its (y, z) and time:
    velocity((0, y_j, z_k), t_i) = record_i (y centred on 0, z from z_bottom); the box is
    frozen at U_hub and open_field picks the reader by the file's form."""
    path = tmp_path / "turb.bts"
    ints, scales = write_bts(path, _records())
    ref = _dequantised(ints, scales)
    for f in (read_turbsim_bts(path), open_field(path)):
        assert isinstance(f, GridField) and f.source == "turbsim"
        np.testing.assert_allclose(f.y, (np.arange(NY) - 2) * DY)
        np.testing.assert_allclose(f.z, Z_BOT + np.arange(NZ) * DZ)
        np.testing.assert_allclose(f.frozen_velocity, [U_HUB, 0, 0], rtol=1e-6)
        assert f.periodic == (False, False, False)
        yy, zz = np.meshgrid(f.y, f.z)
        pts = np.column_stack([np.zeros(yy.size), yy.ravel(), zz.ravel()])
        for it in (0, 7, NT - 1):
            vel = f.velocity(pts, it * float(np.float32(DT)))
            for c in range(3):
                np.testing.assert_allclose(vel[:, c], ref[c][it].ravel(), rtol=0, atol=2e-5)
    ints_err = max(1.0 / s for s, _ in scales)
    for c, r in enumerate(_records()):            # and the original to the quantisation
        assert np.max(np.abs(ref[c] - r)) <= ints_err


def test_bts_periodic_id8(tmp_path):
    """ID 8 (periodic): the box wraps along x with period nt U_hub dt."""
    path = tmp_path / "per.bts"
    ints, scales = write_bts(path, _records(1), ident=8)
    ref = _dequantised(ints, scales)
    f = read_turbsim_bts(path)
    assert f.periodic == (True, False, False)
    period = NT * float(np.float32(DT))
    p = np.array([[0.0, f.y[1], f.z[2]]])
    t = 3 * float(np.float32(DT))
    np.testing.assert_allclose(f.velocity(p, t), f.velocity(p, t + period), atol=1e-5)
    np.testing.assert_allclose(f.velocity(p, t)[0, 0], ref[0][3, 2, 1], atol=2e-5)


def test_bts_against_openfast_io(tmp_path):
    """Our reader and openfast-io's TurbSimFile agree on a file each of them wrote."""
    tsf = pytest.importorskip("openfast_io.turbsim_file")
    path = tmp_path / "a.bts"
    write_bts(path, _records(2))
    ts = tsf.TurbSimFile(str(path))
    ours = read_turbsim_bts(path)
    np.testing.assert_allclose(ours.y, ts["y"], atol=1e-6)
    np.testing.assert_allclose(ours.z, ts["z"], atol=1e-6)
    box = ours.snapshot(0)                                 # (nz, ny, nx), x reversed in time
    for c in range(3):
        theirs = np.transpose(ts["u"][c], (2, 1, 0))[:, :, ::-1]   # (nz, ny, nt) reversed
        np.testing.assert_allclose(box[c], theirs, atol=1e-5)
    # a file written by openfast-io reads back with ours
    ts2 = tsf.TurbSimFile()
    rng = np.random.default_rng(4)
    ts2["u"] = np.stack([U_HUB + rng.normal(0, 1, (NT, NY, NZ)), rng.normal(0, 1, (NT, NY, NZ)),
                         rng.normal(0, 1, (NT, NY, NZ))])
    ts2["t"] = np.arange(NT) * DT
    ts2["y"] = (np.arange(NY) - 2) * DY
    ts2["z"] = Z_BOT + np.arange(NZ) * DZ
    ts2["zRef"], ts2["uRef"] = Z_HUB, U_HUB
    ts2.write(str(tmp_path / "b.bts"))
    back = read_turbsim_bts(tmp_path / "b.bts").snapshot(0)
    ts3 = tsf.TurbSimFile(str(tmp_path / "b.bts"))
    for c in range(3):
        np.testing.assert_allclose(back[c], np.transpose(ts3["u"][c], (2, 1, 0))[:, :, ::-1],
                                   atol=1e-5)


def test_bts_truncated_and_bad(tmp_path):
    """A truncated .bts (size != header) raises FieldFormatError with both sizes; a wrong ID
    and a non-HDF5, non-TurbSim file are named."""
    path = tmp_path / "t.bts"
    write_bts(path, _records(), truncate=10)
    need = 70 + len(b"gustenv test file") + 6 * NT * (NY * NZ + NTWR)
    with pytest.raises(FieldFormatError, match=rf"{need - 10} bytes but its header .* needs "
                                               rf"{need} bytes"):
        read_turbsim_bts(path)
    with pytest.raises(FieldFormatError, match="truncated"):
        open_field(path)
    write_bts(path, _records(), ident=3)
    with pytest.raises(FieldFormatError, match="file ID is 3"):
        read_turbsim_bts(path)
    junk = tmp_path / "junk.dat"
    junk.write_bytes(b"abc")
    with pytest.raises(FieldFormatError, match="not an HDF5 file"):
        open_field(junk)


def _hawc2_files(tmp_path, shape, seed=0):
    rng = np.random.default_rng(seed)
    data = [rng.normal(0, s, shape).astype(np.float32) for s in (1.0, 0.8, 0.5)]
    paths = []
    for name, a in zip("uvw", data):
        p = tmp_path / f"box_{name}.bin"
        a.astype("<f4").tofile(p)          # C order of (nx, ny, nz): z fastest, then y, then x
        paths.append(p)
    return paths, data


def test_hawc2_box_reads_back_exactly(tmp_path):
    """Each value of the three float32 files lands at its (x, y, z) grid point, u plus the
    mean wind; open_field reads the same box from the three paths."""
    shape, spacing = (16, 6, 5), (2.0, 1.5, 1.0)
    paths, data = _hawc2_files(tmp_path, shape)
    for f in (read_hawc2_box(paths, shape, spacing, mean_wind=6.0, z_bottom=2.0),
              open_field(paths, shape=shape, spacing=spacing, mean_wind=6.0, z_bottom=2.0)):
        assert f.source == "hawc2"
        np.testing.assert_allclose(f.frozen_velocity, [6.0, 0, 0])
        ix, iy, iz = 5, 4, 3
        p = np.array([[f.x[ix], f.y[iy], f.z[iz]]])
        vel = f.velocity(p, 0.0)[0]
        np.testing.assert_array_equal(vel, [data[0][ix, iy, iz] + np.float32(6.0),
                                            data[1][ix, iy, iz], data[2][ix, iy, iz]])
        np.testing.assert_allclose(f.z, 2.0 + np.arange(5))
        np.testing.assert_allclose(f.y, (np.arange(6) - 2.5) * 1.5)


def test_hawc2_box_from_mannrs(tmp_path):
    """A box Mann.rs writes in HAWC2 form reads back equal to Mann.rs' arrays."""
    mannrs = pytest.importorskip("mannrs")
    st = mannrs.Stencil(L=5.6, gamma=3.9, Lx=64.0, Ly=16.0, Lz=16.0, Nx=32, Ny=8, Nz=8,
                        aperiodic_y=False, aperiodic_z=False).build(parallel=False)
    wf = st.turbulence(1.0, 3, parallel=False)
    wf.write(tmp_path / "m.bin", format="HAWC2")
    paths = [tmp_path / f"m_{c}.bin" for c in "uvw"]
    f = read_hawc2_box(paths, (32, 8, 8), (2.0, 2.0, 2.0), mean_wind=5.0)
    for c, a in enumerate((wf.U, wf.V, wf.W)):
        expect = np.transpose(a, (2, 1, 0)) + (5.0 if c == 0 else 0.0)
        np.testing.assert_allclose(f.snapshot(0)[c], expect, rtol=1e-6, atol=1e-6)


def test_hawc2_bad_input(tmp_path):
    """A file of the wrong size names both sizes; bad shape, spacing, wind raise ValueError."""
    shape = (16, 6, 5)
    paths, _ = _hawc2_files(tmp_path, shape)
    with pytest.raises(FieldFormatError, match=r"1920 bytes; a 16 x 6 x 6 float32 box needs "
                                               r"2304 bytes"):
        read_hawc2_box(paths, (16, 6, 6), (1, 1, 1), mean_wind=5.0)
    with pytest.raises(ValueError, match="mean_wind"):
        read_hawc2_box(paths, shape, (1, 1, 1), mean_wind=0.0)
    with pytest.raises(ValueError, match="spacing"):
        read_hawc2_box(paths, shape, (1, -1, 1), mean_wind=5.0)
    with pytest.raises(ValueError, match="three files"):
        read_hawc2_box(paths[:2], shape, (1, 1, 1), mean_wind=5.0)
