"""Grid field reader: interpolation exactness, periodicity, frozen convection, storage modes,
and clear errors (issue 2, field reader)."""

import h5py
import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from gustenv.errors import FieldBoundsError, FieldFormatError
from gustenv.wind import GridField, UniformWind, open_field, write_field

X = np.linspace(-10.0, 30.0, 9)
Y = np.linspace(-5.0, 5.0, 6)
Z = np.linspace(1.0, 21.0, 5)
T = np.array([0.0, 1.0, 2.5, 4.0])


def linear_field(coef):
    """u, v, w = linear functions of (x, y, z, t) on the test grid, (nt, nz, ny, nx) each."""
    t, z, y, x = np.meshgrid(T, Z, Y, X, indexing="ij")
    return [c[0] + c[1] * x + c[2] * y + c[3] * z + c[4] * t for c in coef]


COEF = [(1.0, 0.1, -0.2, 0.05, 0.3), (-2.0, 0.0, 0.4, -0.1, -0.5), (0.5, 0.02, 0.01, 0.3, 1.0)]


@pytest.fixture(scope="module")
def field_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("fields") / "linear.h5"
    write_field(path, X, Y, Z, T, *linear_field(COEF), source="test", case="unit")
    return path


def exact(points, t):
    p = np.atleast_2d(points)
    return np.column_stack([c[0] + c[1] * p[:, 0] + c[2] * p[:, 1] + c[3] * p[:, 2] + c[4] * t
                            for c in COEF])


def random_points(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform([X[0], Y[0], Z[0]], [X[-1], Y[-1], Z[-1]], (n, 3))


@pytest.mark.parametrize("mode", ["memmap", "ram"])
def test_trilinear_and_time_linear_are_exact_on_linear_fields(field_file, mode):
    """Trilinear in space and linear in time reproduce a field linear in (x, y, z, t) exactly
    (to float32 storage round-off)."""
    fld = open_field(field_file, mode=mode)
    p = random_points(500)
    for t in (0.0, 0.3, 1.0, 2.2, 4.0):
        np.testing.assert_allclose(fld.velocity(p, t), exact(p, t), atol=2e-5)


def test_kernel_matches_numpy_reference():
    """The numba kernel equals scipy's RegularGridInterpolator (the slow obviously-correct
    reference) on random data, trilinear and nearest."""
    rng = np.random.default_rng(3)
    data = [rng.standard_normal((1, Z.size, Y.size, X.size)).astype(np.float32) for _ in range(3)]
    p = random_points(300, seed=5)
    for method in ("linear", "nearest"):
        fld = GridField(X, Y, Z, [0.0], *data, method=method)
        ref = np.column_stack([RegularGridInterpolator((Z, Y, X), d[0].astype(float),
                                                       method=method)(p[:, ::-1]) for d in data])
        np.testing.assert_allclose(fld.velocity(p), ref, atol=1e-6)


def test_nearest_exact_at_nodes(field_file):
    """Nearest-neighbour returns the stored node value at (and near) the nodes."""
    fld = open_field(field_file, method="nearest")
    zz, yy, xx = np.meshgrid(Z, Y, X, indexing="ij")
    nodes = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
    np.testing.assert_allclose(fld.velocity(nodes, 2.5), exact(nodes, 2.5), atol=2e-5)
    h = np.array([X[1] - X[0], Y[1] - Y[0], Z[1] - Z[0]])
    mid = np.array([X.mean(), Y.mean(), Z.mean()])
    nudged = nodes + 0.3 * h * np.where(nodes < mid, 1.0, -1.0)  # 30 % of a cell, inwards
    np.testing.assert_allclose(fld.velocity(nudged, 2.5), exact(nodes, 2.5), atol=2e-5)


def test_periodic_wrap_and_uniform_axes():
    """A periodic axis wraps with period n * spacing; a length-1 axis is uniform."""
    x = np.arange(8) * 2.0
    u = np.sin(2 * np.pi * x / 16.0)[None, None, None, :] * np.ones((1, 1, 3, 1))
    fld = GridField(x, [-1.0, 0.0, 1.0], [10.0], [0.0], u, 0 * u, 0 * u,
                    periodic=(True, False, False))
    p = np.array([[3.0, 0.5, 10.0], [3.0 + 16.0, 0.5, 77.0], [3.0 - 32.0, 0.5, -4.0],
                  [15.0, 0.0, 10.0]])
    v = fld.velocity(p)[:, 0]
    assert v[0] == pytest.approx(v[1]) and v[0] == pytest.approx(v[2])
    # between the last node (x = 14) and the wrapped first (x = 16 == 0)
    assert v[3] == pytest.approx(0.5 * (u[0, 0, 0, -1] + u[0, 0, 0, 0]), abs=1e-7)
    assert fld.extent[0] == (0.0, 16.0)


def test_frozen_convection(field_file):
    """A frozen box gives velocity(p, t) = box(p - frozen_velocity t)."""
    data = [d[:1] for d in linear_field(COEF)]
    fv = np.array([2.0, -0.5, 0.1])
    fld = GridField(X, Y, Z, [0.0], *data, frozen_velocity=fv)
    p = random_points(100, seed=8) * 0.5 + np.array([5.0, 0.0, 5.0])
    np.testing.assert_allclose(fld.velocity(p, 1.5), exact(p - 1.5 * fv, 0.0), atol=2e-5)


def test_memmap_and_ram_identical_and_ram_reads_each_snapshot_once(field_file):
    """Both storage modes give bit-identical samples; marching forward in time, ram mode reads
    every snapshot exactly once (the paper's two-snapshot cache)."""
    mm = open_field(field_file, mode="memmap")
    ram = open_field(field_file, mode="ram")
    p = random_points(50, seed=2)
    for t in np.linspace(0.0, 4.0, 41):
        np.testing.assert_array_equal(mm.velocity(p, t), ram.velocity(p, t))
    assert ram.snapshot_reads == T.size
    assert isinstance(mm.snapshot(0)[0], np.ndarray)


def test_save_round_trip(tmp_path):
    """save() then open_field() returns the same field (metadata included)."""
    data = linear_field(COEF)
    fld = GridField(X, Y, Z, T, *data, periodic=(False, True, False), source="test",
                    attrs={"case": "unit", "seed": 3})
    path = fld.save(tmp_path / "f.h5")
    back = open_field(path)
    p = random_points(40)
    np.testing.assert_array_equal(back.velocity(p, 1.7), fld.velocity(p, 1.7))
    assert back.periodic == (False, True, False)
    assert back.attrs["seed"] == 3 and back.source == "test"
    uni = open_field(UniformWind((5.0, 0.0, -1.0)).save(tmp_path / "u.h5"))
    np.testing.assert_allclose(uni.velocity(p, 123.0), np.tile([5.0, 0.0, -1.0], (40, 1)))


def test_out_of_range_errors_name_point_axis_and_range(field_file):
    """A point outside a non-periodic axis, or a time outside the record, raises a clear error
    (SHARPy's reader silently returns zero wind)."""
    fld = open_field(field_file)
    p = random_points(5)
    p[3, 2] = 25.0
    with pytest.raises(FieldBoundsError, match=r"points\[3\].*along z.*\[1, 21\]"):
        fld.velocity(p, 1.0)
    with pytest.raises(FieldBoundsError, match="time t = 4.5"):
        fld.velocity(random_points(2), 4.5)
    with pytest.raises(ValueError):  # FieldBoundsError is a ValueError
        fld.velocity(np.array([[X[0] - 1.0, 0.0, 5.0]]), 0.0)


@pytest.mark.parametrize("points, match", [
    (np.zeros((4, 2)), "shape"),
    (np.array([[0.0, np.nan, 5.0]]), "not finite"),
])
def test_bad_points(field_file, points, match):
    """Wrong shapes and NaN points are rejected with the offending shape / point."""
    with pytest.raises(ValueError, match=match):
        open_field(field_file).velocity(points, 0.0)


def test_bad_files(tmp_path, field_file):
    """Wrong format tag, wrong version, missing datasets, non-HDF5 files, missing files."""
    import shutil

    for edit, match in [
        (lambda f: f.attrs.__setitem__("format", "turbsim"), "format attribute"),
        (lambda f: f.attrs.__setitem__("version", 7), "version 7"),
        (lambda f: f.__delitem__("w"), "missing datasets"),
    ]:
        bad = tmp_path / "bad.h5"
        shutil.copy(field_file, bad)
        with h5py.File(bad, "r+") as f:
            edit(f)
        with pytest.raises(FieldFormatError, match=match):
            open_field(bad)
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    with pytest.raises(FieldFormatError, match="not an HDF5"):
        open_field(junk)
    with pytest.raises(FileNotFoundError):
        open_field(tmp_path / "missing.h5")
    with pytest.raises(ValueError, match="mode"):
        open_field(field_file, mode="disk")


def test_bad_construction():
    """Grid data of the wrong shape, non-uniform axes, NaN data, unknown method."""
    good = [np.zeros((1, Z.size, Y.size, X.size))] * 3
    with pytest.raises(ValueError, match="shape"):
        GridField(X, Y, Z, [0.0], np.zeros((1, 2, 2, 2)), *good[1:])
    with pytest.raises(ValueError, match="uniformly spaced"):
        GridField(np.cumsum(np.arange(1.0, X.size + 1)), Y, Z, [0.0], *good)
    nan = np.full_like(good[0], np.nan)
    with pytest.raises(ValueError, match="non-finite"):
        GridField(X, Y, Z, [0.0], nan, *good[1:])
    with pytest.raises(ValueError, match="method"):
        GridField(X, Y, Z, [0.0], *good, method="cubic")


def test_xdmf_sidecar_describes_every_snapshot(field_file):
    """The XDMF sidecar is valid XML with one co-rectilinear grid per snapshot whose origin,
    spacing and hyperslabs match the file (so ParaView reads the right data)."""
    import xml.etree.ElementTree as ET

    from gustenv.wind import write_xdmf

    root = ET.parse(write_xdmf(field_file)).getroot()
    grids = root.findall(".//Grid[@GridType='Uniform']")
    assert [float(g.find("Time").get("Value")) for g in grids] == T.tolist()
    geo = [d.text.split() for d in grids[1].find("Geometry")]
    assert list(map(float, geo[0])) == [Z[0], Y[0], X[0]]
    np.testing.assert_allclose(list(map(float, geo[1])), [Z[1] - Z[0], Y[1] - Y[0], X[1] - X[0]])
    slab = grids[2].find("Attribute/DataItem/DataItem").text.split()
    assert slab[:4] == ["2", "0", "0", "0"] and slab[-3:] == [str(Z.size), str(Y.size), str(X.size)]


@pytest.mark.parametrize("periodic", [True, False])
def test_x_only_field_matches_numpy_interpolation(periodic):
    """A field that varies along x only (ny = nz = 1: the von Kármán and Kaimal lines, which
    take a kernel path without the y, z loops) equals ``np.interp`` along x blended linearly
    between two snapshots, at any y, z, with x wrapping when periodic; a point beyond a
    non-periodic x end is refused by name as before."""
    rng = np.random.default_rng(11)
    x = np.arange(40) * 0.5
    data = [rng.standard_normal((2, 1, 1, x.size)).astype(np.float32) for _ in range(3)]
    fld = GridField(x, [0.0], [0.0], [0.0, 1.0], *data, periodic=(periodic, False, False))
    lo, hi = (-30.0, 50.0) if periodic else (0.0, x[-1])
    p = np.column_stack([rng.uniform(lo, hi, 200), rng.uniform(-5, 5, 200),
                         rng.uniform(0, 9, 200)])
    t = 0.3
    period = x.size * 0.5
    xs = np.append(x, period) if periodic else x
    q = np.mod(p[:, 0], period) if periodic else p[:, 0]
    ref = np.column_stack([
        (1 - t) * np.interp(q, xs, np.append(d[0, 0, 0], d[0, 0, 0, 0]) if periodic
                            else d[0, 0, 0])
        + t * np.interp(q, xs, np.append(d[1, 0, 0], d[1, 0, 0, 0]) if periodic
                        else d[1, 0, 0]) for d in data])
    np.testing.assert_allclose(fld.velocity(p, t), ref, rtol=0, atol=2e-6)
    if not periodic:
        with pytest.raises(FieldBoundsError, match="along x"):
            fld.velocity(np.array([[x[-1] + 1.0, 0.0, 0.0]]), t)
