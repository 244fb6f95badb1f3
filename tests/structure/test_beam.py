"""Beam data validation, mesh convergence, and free-flight frame-A kinematics."""

import numpy as np
import pytest
from structure_cases import cantilever, tip_load

from gustenv.structure import (
    Beam, BeamState, Loads, LumpedMass, NewmarkIntegrator, section_mass, section_stiffness,
    solve_static,
)
from gustenv.structure.rotations import quat_from_crv, rotmat

C = section_stiffness(1e4, 1e4, 1e4, 1.0, 1.0, 1.0)
M = section_mass(1.0, [1.0, 0.5, 0.5])
NODES = np.array([[0.0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [1.5, 0, 0], [2.0, 0, 0]])
ELEM = np.array([[0, 1, 2], [2, 3, 4]])
ORI = [0.0, 1.0, 0.0]


@pytest.mark.parametrize("kwargs, match", [
    (dict(nodes=NODES[:, :2]), r"nodes must have shape"),
    (dict(elements=[[0, 1, 2], [2, 3, 7]]), r"element 1 refers to node\(s\) \[2, 3, 7\]; valid "
                                            r"node indices are 0..4"),
    (dict(elements=[[0, 1, 2]]), r"node 3 belongs to no element"),
    (dict(nodes=np.vstack([NODES, [[3, 0, 0], [3.5, 0, 0], [4, 0, 0]]]),
          elements=[[0, 1, 2], [2, 3, 4], [5, 6, 7]]), r"disconnected: node 5"),
    (dict(nodes=np.array([[0.0, 0, 0], [0, 0, 0], [0, 0, 0], [1.5, 0, 0], [2, 0, 0]])),
     r"element 0 has zero length"),
    (dict(nodes=np.array([[0.0, 0, 0], [1.5, 0, 0], [1.0, 0, 0], [1.5, 0, 0], [2, 0, 0]])),
     r"element 0: middle node 1 is not between"),
    (dict(stiffness=np.diag([1e4, 1e4, 1e4, 1.0, -1.0, 1.0])),
     r"stiffness of element 0 is not positive definite"),
    (dict(mass=np.diag([1.0, 2.0, 1.0, 1.0, 1.0, 1.0])), r"translational block must be m\*I"),
    (dict(orientation=[1.0, 0.0, 0.0]), r"orientation of element 0 .* parallel"),
    (dict(nodes=np.where(np.arange(15).reshape(5, 3) == 7, np.nan, NODES)),
     r"node 2 has non-finite coordinates"),
    (dict(clamped=(9,)), r"clamped node 9 out of range 0..4"),
    (dict(lumped_masses=(LumpedMass(5, 1.0),)), r"lumped_masses\[0\].node = 5; valid 0..4"),
    (dict(lumped_masses=(LumpedMass(1, -1.0),)), r"lumped_masses\[0\].mass = -1.0"),
])
def test_bad_beam_definitions_raise(kwargs, match):
    """Every malformed definition raises ValueError naming the node/element and valid range."""
    args = dict(nodes=NODES, elements=ELEM, stiffness=C, mass=M, orientation=ORI,
                lumped_masses=(), clamped=(0,))
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        Beam(**args)


def test_beam_is_frozen_and_loads_validated():
    """Beam arrays are read-only; NaN or mis-shaped loads raise ValueError naming the entry."""
    beam = Beam(NODES, ELEM, C, M, ORI, (), (0,))
    with pytest.raises(ValueError):
        beam.nodes[0, 0] = 1.0
    with pytest.raises(ValueError, match=r"follower must have shape \(5, 6\)"):
        solve_static(beam, Loads(follower=np.zeros((4, 6))))
    f = np.zeros((2, 6))
    f[1, 4] = np.inf
    with pytest.raises(ValueError, match=r"distributed_dead has a non-finite value at index "
                                         r"\(1, 4\)"):
        solve_static(beam, Loads(distributed_dead=f))


def test_mesh_convergence_order():
    """Quadratic elements: the tip-position error of the half-circle roll-up (exact arc,
    docs/verification.md item 2) falls as h^4 (observed order in [3.7, 4.3] for 4 -> 8 -> 16
    elements)."""
    err = []
    for n in (4, 8, 16):
        beam = cantilever(1.0, n, EA=1e7, GA=1e7)
        st = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, 0, 0, 0, np.pi])),
                          n_steps=4).state
        err.append(np.linalg.norm(st.pos[-1] - [0.0, 2 / np.pi, 0.0]))
    orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((orders > 3.7) & (orders < 4.3))


def test_free_spin_quaternion_of_frame_A():
    """Free flight, torque-free rigid spin about the beam axis (a principal axis) at
    omega0: frame A's quaternion is exp(omega0 t e_x) (material angular velocity constant, so
    the Newmark rotation update is exact, 1e-10), omega_A stays omega0, positions in A fixed."""
    beam = cantilever(2.0, 4, EA=1e4, GA=1e4, clamped="none", inertia=(0.3, 0.2, 0.2))
    w0 = 3.0
    nn = beam.n_nodes
    z = np.zeros((nn, 3))
    om = np.tile([w0, 0.0, 0.0], (nn, 1))
    q = np.tile([1.0, 0, 0, 0], (nn, 1))
    st0 = BeamState(beam.nodes.copy(), q, z, z, om, z)
    integ = NewmarkIntegrator(beam, 0.01, st0, free=True, damping=0.0)
    for _ in range(100):
        integ.step()
    fa = integ.frame_A()
    np.testing.assert_allclose(fa["quat"], quat_from_crv(np.array([w0 * 1.0, 0, 0])),
                               atol=1e-10)
    np.testing.assert_allclose(fa["omega_A"], [w0, 0, 0], atol=1e-10)
    np.testing.assert_allclose(integ.positions_in_A(), beam.nodes, atol=1e-10)
    R = rotmat(fa["quat"])
    np.testing.assert_allclose(integ.state.rotmats()[-1], R, atol=1e-10)
