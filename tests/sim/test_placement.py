"""The structure-to-lattice mapping and the control-surface sign convention."""

import numpy as np
import pytest

from gustenv.sim import build_model, place_lattice
from gustenv.structure.rotations import rotmat


@pytest.fixture(scope="module")
def model():
    return build_model("flexible")


def identity(model):
    return np.tile(np.eye(3), (model.beam.n_nodes, 1, 1))


def test_reference_lattice_geometry(model):
    """Seed paper §5.1: wing chord 1 m with the beam at 30 % chord (LE 0.3 m ahead), tail and
    fin chord 0.5 m at 50 %; 224 bound panels in all."""
    lat = place_lattice(model, model.beam.nodes, identity(model))
    assert lat.n_panels == 224
    rw = lat.surface("right_wing").vertices
    np.testing.assert_allclose(rw[0, :, 0], 0.3)
    np.testing.assert_allclose(rw[-1, :, 0], -0.7)
    fin = lat.surface("fin").vertices
    np.testing.assert_allclose(fin[0, :, 0], -9.75)
    np.testing.assert_allclose(fin[-1, :, 0], -10.25)


def test_lattice_follows_a_rigid_rotation(model):
    """Rotating and translating every node rigidly moves the lattice rigidly (1e-12), and the
    vertex velocities are v + omega x r."""
    c = rotmat(np.array([np.cos(0.2), 0.1, np.sin(0.2) * 0.5, 0.3]) /
               np.linalg.norm([np.cos(0.2), 0.1, np.sin(0.2) * 0.5, 0.3]))
    shift = np.array([5.0, -2.0, 10.0])
    pos = model.beam.nodes @ c.T + shift
    w = np.array([0.1, -0.2, 0.05])
    vel = np.cross(w, pos - shift) + np.array([-10.0, 0, 0])
    lat = place_lattice(model, pos, np.tile(c, (model.beam.n_nodes, 1, 1)), vel,
                        np.tile(w, (model.beam.n_nodes, 1)))
    ref = place_lattice(model, model.beam.nodes, identity(model))
    for s, s0 in zip(lat.surfaces, ref.surfaces):
        np.testing.assert_allclose(s.vertices, s0.vertices @ c.T + shift, atol=1e-12)
        np.testing.assert_allclose(s.velocities, np.cross(w, s.vertices - shift) + [-10, 0, 0],
                                   atol=1e-12)


@pytest.mark.parametrize("name, surface, axis, sign", [
    ("elevator", "right_tail", 2, -1), ("elevator", "left_tail", 2, -1),
    ("aileron_right", "right_wing", 2, -1), ("aileron_left", "left_wing", 2, -1),
    ("rudder", "fin", 1, +1),
])
def test_positive_deflection_convention(model, name, surface, axis, sign):
    """Aircraft convention (gustenv.aircraft): positive elevator/aileron deflection moves the
    trailing edge down; positive rudder moves it toward +y_A; both elevator halves together."""
    base = place_lattice(model, model.beam.nodes, identity(model)).surface(surface)
    moved = place_lattice(model, model.beam.nodes, identity(model),
                          deflections={name: np.deg2rad(5.0)}).surface(surface)
    d = moved.vertices[-1] - base.vertices[-1]
    assert np.sign(d[:, axis].sum()) == sign
    # the trailing-edge drop of an all-moving tail hinged at its LE is c sin(5 deg)
    if name == "elevator":
        assert -d[:, 2].max() == pytest.approx(0.5 * np.sin(np.deg2rad(5.0)), rel=1e-6)


def test_unknown_control(model):
    with pytest.raises(ValueError, match="unknown control"):
        place_lattice(model, model.beam.nodes, identity(model), deflections={"flaperon": 0.1})


def test_shared_stations_stay_shared_under_deflection(model):
    """The tailplane halves meet at the fin's tip node, the wings at the centre node. With
    the tailplane bent (each half's nodes rotated about its own, different axis) and the
    elevator and rudder deflected, each half's elevator turns about its own hinge line, so
    the root vertices would part by round-off-to-micrometre amounts; two bound segments a
    micrometre apart, just outside the 1e-6 m vortex core, induce ~1e5 m/s on each other.
    The placement makes vertices placed alike and moved by the same control equal again:
    the halves' root columns coincide exactly, and the fin's tip shares only its leading
    edge with them (the rudder moves the fin's trailing edge, the elevator the tails')."""
    rot = identity(model)
    names = [s.name for s in model.surfaces]
    for name, axis in (("right_tail", [1.0, 0.2, 0.3]), ("left_tail", [1.0, -0.3, 0.1])):
        s = model.surfaces[names.index(name)]
        a = np.array(axis) / np.linalg.norm(axis)
        for k, n in enumerate(s.nodes[1:], start=1):
            ang = 0.02 * k
            q = np.r_[np.cos(ang / 2), np.sin(ang / 2) * a]
            rot[n] = rotmat(q)
    lat = place_lattice(model, model.beam.nodes, rot,
                        deflections={"elevator": 0.1, "rudder": 0.05})
    rt = lat.surface("right_tail").vertices
    lt = lat.surface("left_tail").vertices
    fin = lat.surface("fin").vertices
    np.testing.assert_array_equal(lt[:, 0], rt[:, 0])
    np.testing.assert_array_equal(fin[0, -1], rt[0, 0])
    assert np.linalg.norm(fin[-1, -1] - rt[-1, 0]) > 1e-3
    rw, lw = lat.surface("right_wing").vertices, lat.surface("left_wing").vertices
    np.testing.assert_array_equal(rw[:, 0], lw[:, 0])
