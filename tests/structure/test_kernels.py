"""Element kernels: rotation algebra, numba vs NumPy reference, tangent vs finite differences."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gustenv.structure import Beam, LumpedMass, Loads, reference_state, section_mass
from gustenv.structure import _kernels as K
from gustenv.structure._reference import element_residual_reference
from gustenv.structure.assembly import Assembler, BeamState
from gustenv.structure.rotations import (
    crv_from_quat, quat_from_crv, quat_mul, rotmat, tangent_crv,
)


def test_rotations_against_scipy():
    """Exponential/log maps and quaternion product agree with scipy's Rotation (1e-14), and
    the tangent operator satisfies R^T dR = skew(T dpsi) (central differences, 1e-8)."""
    rng = np.random.default_rng(1)
    for psi in [rng.normal(size=3) * s for s in (1e-5, 0.01, 1.0, 3.0)]:
        q = quat_from_crv(psi)
        np.testing.assert_allclose(rotmat(q), Rotation.from_rotvec(psi).as_matrix(), atol=1e-14)
        np.testing.assert_allclose(crv_from_quat(q), psi, atol=1e-13)
        p = quat_from_crv(rng.normal(size=3))
        np.testing.assert_allclose(rotmat(quat_mul(p, q)), rotmat(p) @ rotmat(q), atol=1e-14)
        T, h = tangent_crv(psi), 1e-6
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            dR = (rotmat(quat_from_crv(psi + e)) - rotmat(quat_from_crv(psi - e))) / (2 * h)
            W = rotmat(q).T @ dR
            np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], T[:, k], atol=1e-8)


def _curved_beam(clamped=(0,), curved=True):
    """A 2-element curved, twisted beam with CG offset, anisotropic inertia and a lumped mass
    (``curved=False``: the same straight)."""
    s = np.linspace(0, 1, 5)
    nodes = np.column_stack([np.sin(s), 1 - np.cos(s), 0.2 * s**2]) if curved else \
        np.column_stack([s, 0 * s, 0 * s])
    C = np.diag([50.0, 40.0, 30.0, 2.0, 3.0, 4.0])
    C[1, 3] = C[3, 1] = 1.0
    M = section_mass(1.3, [0.2, 0.1, 0.15], cg=[0.0, 0.05, -0.02])
    lm = (LumpedMass(4, 0.7, np.diag([0.1, 0.2, 0.3]), np.array([0.1, 0.0, 0.05])),)
    return Beam(nodes, [[0, 1, 2], [2, 3, 4]], C, M, [0.0, 0.3, 1.0], lm, clamped)


def _random_state(beam, rng, amp=0.3):
    nn = beam.n_nodes
    q = np.array([quat_from_crv(rng.normal(size=3) * amp) for _ in range(nn)])
    z = lambda: rng.normal(size=(nn, 3))  # noqa: E731
    return BeamState(beam.nodes + amp * 0.3 * z(), q, z(), z(), z(), z())


def test_kernel_matches_numpy_reference():
    """numba element residual == slow NumPy/scipy reference (internal + inertia + gravity,
    CG offset, coupled stiffness) at a random large-rotation state, 1e-11 relative."""
    beam = _curved_beam()
    rng = np.random.default_rng(2)
    st = _random_state(beam, rng)
    g = np.array([0.0, -1.0, -9.81])
    asm = Assembler(beam, ())
    w_s, a_s = st.omega_spatial(), st.alpha_spatial()
    # trial state equal to the base state: dynamics with prescribed everything
    ps = (st.pos, st.quat, st.vel, st.acc, w_s, a_s)
    asm_p = Assembler(beam, tuple(range(beam.n_nodes)))
    lo = Loads(gravity=g).resolved(beam)
    r, _ = asm_p.evaluate(st, np.zeros(beam.n_dof), lo, K.STIFF | K.INERTIA | K.EXTERNAL,
                          prescribed_state=ps, want_jac=False)
    ref = np.zeros(beam.n_dof)
    for e in range(beam.n_elements):
        dofs = (6 * beam.elements[e][:, None] + np.arange(6)).ravel()
        ref[dofs] += element_residual_reference(beam, e, st.pos, st.quat, st.vel, st.acc, w_s,
                                                a_s, g)
    # lumped mass (node 4) by hand: inertia about the node, gravity at its CG
    R = rotmat(st.quat[4])
    lmass = beam.lumped_masses[0]
    c = R @ lmass.offset
    J = R @ (lmass.inertia + lmass.mass * (c @ c * np.eye(3) - np.outer(c, c)) * 0) @ R.T
    J = R @ lmass.inertia @ R.T + lmass.mass * (c @ c * np.eye(3) - np.outer(c, c))
    a, w, al = st.acc[4], w_s[4], a_s[4]
    ref[24:27] += lmass.mass * (a + np.cross(al, c) + np.cross(w, np.cross(w, c)) - g)
    ref[27:30] += J @ al + np.cross(w, J @ w) + lmass.mass * np.cross(c, a - g)
    np.testing.assert_allclose(r, ref, rtol=1e-11, atol=1e-11 * np.abs(ref).max())
    _ = asm


@pytest.mark.parametrize("mode", ["static", "dynamic"])
def test_tangent_matches_finite_differences(mode):
    """Complex-step tangent == central finite differences of the residual (1e-6 relative to
    the largest entry), at a random large-rotation state with follower nodal and distributed
    loads, gravity on an offset CG, lumped mass; dynamic mode includes the Newmark terms."""
    beam = _curved_beam()
    rng = np.random.default_rng(3)
    st = _random_state(beam, rng)
    nn, ne = beam.n_nodes, beam.n_elements
    lo = Loads(dead=rng.normal(size=(nn, 6)), follower=rng.normal(size=(nn, 6)),
               distributed_dead=rng.normal(size=(ne, 6)),
               distributed_follower=rng.normal(size=(ne, 6)),
               gravity=[0.0, 0.0, -9.81]).resolved(beam)
    asm = Assembler(beam, beam.clamped)
    flags = K.STIFF | K.EXTERNAL | ((K.INERTIA | K.DYNAMIC) if mode == "dynamic" else 0)
    inc = rng.normal(size=6 * nn) * 0.2
    kw = dict(dt=0.1, beta=0.3, gamma=0.6)
    _, J = asm.evaluate(st, inc, lo, flags, **kw)
    J = J.toarray()
    Jfd = np.zeros_like(J)
    h = 1e-6
    for c, d in enumerate(asm.free_dofs):
        e = np.zeros_like(inc)
        e[d] = h
        rp, _ = asm.evaluate(st, inc + e, lo, flags, want_jac=False, **kw)
        rm, _ = asm.evaluate(st, inc - e, lo, flags, want_jac=False, **kw)
        Jfd[:, c] = ((rp - rm) / (2 * h))[asm.free]
    assert np.abs(J - Jfd).max() < 1e-6 * np.abs(J).max()
    assert np.abs(J - J.T).max() > 1e-3 * np.abs(J).max()  # not trivially symmetric: real test


def test_internal_forces_balanced():
    """Internal forces of any state have zero resultant force and moment about the origin
    (exact property of the formulation, hence momentum conservation), 1e-12 relative."""
    beam = _curved_beam(())
    st = _random_state(beam, np.random.default_rng(4), amp=0.8)
    asm = Assembler(beam, tuple(range(beam.n_nodes)))
    r, _ = asm.evaluate(st, np.zeros(beam.n_dof), Loads().resolved(beam), K.STIFF,
                        prescribed_state=(st.pos, st.quat) + (np.zeros((beam.n_nodes, 3)),) * 4,
                        want_jac=False)
    r = r.reshape(-1, 6)
    scale = np.abs(r).max()
    assert scale > 1.0
    assert np.abs(r[:, :3].sum(0)).max() < 1e-12 * scale
    mom = r[:, 3:].sum(0) + np.cross(st.pos, r[:, :3]).sum(0)
    assert np.abs(mom).max() < 1e-12 * scale * 3


def test_reference_state_is_stress_free():
    """The undeformed curved, twisted beam has zero internal forces (to round-off)."""
    beam = _curved_beam()
    asm = Assembler(beam, beam.clamped)
    r, _ = asm.evaluate(reference_state(beam), np.zeros(beam.n_dof), Loads().resolved(beam),
                        K.STIFF, want_jac=False)
    assert np.abs(r).max() < 1e-12


def test_banded_and_sparse_factorisations_agree():
    """The reordered banded LU (LAPACK gbtrf) and SuperLU give the same Newton correction
    (1e-12 relative) on the tangent of a curved beam with a lumped mass (dynamic mode)."""
    from scipy.sparse.linalg import spsolve

    from gustenv.structure.assembly import SparseLU
    beam = _curved_beam(())
    st = _random_state(beam, np.random.default_rng(5))
    asm = Assembler(beam, ())
    lo = Loads(gravity=[0, 0, -9.81]).resolved(beam)
    args = (st, np.zeros(beam.n_dof), lo, K.STIFF | K.INERTIA | K.EXTERNAL | K.DYNAMIC, 0.01)
    _, jac = asm.evaluate(*args)
    _, lu = asm.evaluate(*args, want_jac="lu")
    assert asm.kl <= 24  # took the banded path
    rhs = np.random.default_rng(6).normal(size=asm.n_free)
    ref = spsolve(jac.tocsc(), rhs)
    np.testing.assert_allclose(lu.solve(rhs), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(SparseLU(jac.tocsc()).solve(rhs), ref, rtol=1e-12,
                               atol=1e-12 * np.abs(ref).max())


def test_apply_increment_matches_numpy_reference():
    """The fused state update (numba) equals the NumPy reference: x + dx, q exp(theta) via
    the row-wise quaternion product and exponential map, and the Newmark relations for
    accelerations and velocities (to 1e-14 relative), including tiny rotations (< 1e-8)."""
    from gustenv.structure import _kernels as K
    from gustenv.structure.assembly import _qexp_rows, _qmul_rows
    rng = np.random.default_rng(5)
    nn = 9
    xb, vb, ab, omb, alb = (rng.standard_normal((nn, 3)) for _ in range(5))
    qb = rng.standard_normal((nn, 4))
    qb /= np.linalg.norm(qb, axis=1)[:, None]
    inc = 0.3 * rng.standard_normal((nn, 6))
    inc[0, 3:] = 1e-10
    dt, be, ga = 0.025, 0.2525, 0.505
    pos, quat, vel, acc, om, al = K.apply_increment(xb, qb, vb, ab, omb, alb, inc, True, dt,
                                                    be, ga)
    q = _qmul_rows(qb, _qexp_rows(inc[:, 3:]))
    q /= np.linalg.norm(q, axis=1)[:, None]
    c1 = 1.0 / (be * dt * dt)
    a = c1 * (inc[:, :3] - dt * vb - dt * dt * (0.5 - be) * ab)
    b = c1 * (inc[:, 3:] - dt * omb - dt * dt * (0.5 - be) * alb)
    np.testing.assert_allclose(pos, xb + inc[:, :3], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(quat, q, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(acc, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())
    np.testing.assert_allclose(vel, vb + dt * ((1 - ga) * ab + ga * a), rtol=1e-12,
                               atol=1e-12 * np.abs(vel).max())
    np.testing.assert_allclose(al, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    np.testing.assert_allclose(om, omb + dt * ((1 - ga) * alb + ga * b), rtol=1e-12,
                               atol=1e-12 * np.abs(om).max())


def _both(asm, *args, **kw):
    """Residual and dense free-DOF tangent from the real/analytic kernels and from the
    complex-step reference kernels."""
    r, jac = asm.evaluate(*args, **kw)
    r_ref, jac_ref = asm.evaluate(*args, reference=True, **kw)
    return r, jac.toarray(), r_ref, jac_ref.toarray()


@pytest.mark.parametrize("case", ["dynamic-free", "dynamic-prescribed", "static", "mass"])
@pytest.mark.parametrize("amp", [0.003, 0.3, 1.0])
def test_analytic_tangent_matches_complex_step(case, amp):
    """The analytic consistent tangent (``_tangent``) equals the complex-step tangent of the
    reference kernels (exact to round-off there) to 1e-11 of the largest entry, and the
    real-arithmetic residual equals the complex one to 1e-12 relative, at strongly deformed
    states (nodal rotations ~amp rad, large increments), rotating and accelerating (random
    velocities, angular velocities and accelerations, Newmark dt = 0.1, beta = 0.3), with
    every load type: dead and follower nodal loads, dead and follower distributed loads,
    gravity on an offset CG, a lumped mass with offset and inertia; free beam, a beam with
    a prescribed moving node, a static evaluation and the mass-matrix mode. ``amp = 0.003``
    uses a straight beam, so that the small-angle series branches are taken."""
    beam = _curved_beam((), curved=amp > 0.01)
    rng = np.random.default_rng(11)
    st = _random_state(beam, rng, amp=amp)
    nn, ne = beam.n_nodes, beam.n_elements
    lo = Loads(dead=rng.normal(size=(nn, 6)), follower=rng.normal(size=(nn, 6)),
               distributed_dead=rng.normal(size=(ne, 6)),
               distributed_follower=rng.normal(size=(ne, 6)),
               gravity=[0.3, -1.0, -9.81]).resolved(beam)
    presc = (0,) if case == "dynamic-prescribed" else ()
    asm = Assembler(beam, presc)
    inc = rng.normal(size=6 * nn) * 0.2 * amp
    flags = {"dynamic-free": K.STIFF | K.INERTIA | K.EXTERNAL | K.DYNAMIC,
             "dynamic-prescribed": K.STIFF | K.INERTIA | K.EXTERNAL | K.DYNAMIC,
             "static": K.STIFF | K.EXTERNAL | K.INERTIA,
             "mass": K.INERTIA | K.MASSMODE}[case]
    kw = dict(dt=0.1, beta=0.3, gamma=0.6)
    if presc:
        q = np.array([quat_from_crv(rng.normal(size=3)) for _ in range(nn)])
        kw["prescribed_state"] = (st.pos + 0.1, q, rng.normal(size=(nn, 3)),
                                  rng.normal(size=(nn, 3)), rng.normal(size=(nn, 3)),
                                  rng.normal(size=(nn, 3)))
    r, J, r_ref, J_ref = _both(asm, st, inc, lo, flags, **kw)
    np.testing.assert_allclose(r, r_ref, rtol=1e-12, atol=1e-12 * np.abs(r_ref).max())
    scale = np.abs(J_ref).max()
    assert scale > 0.1
    assert np.abs(J - J_ref).max() < 1e-11 * scale
    if case != "mass":
        assert np.abs(J_ref - J_ref.T).max() > 1e-3 * scale  # non-symmetric terms present


def test_row_rotations_match_rotmat():
    """BeamState.rotmats / omega_spatial / alpha_spatial (one numba call for all nodes) equal
    the per-node ``rotmat(q) @ v`` (1e-15 relative)."""
    beam = _curved_beam(())
    st = _random_state(beam, np.random.default_rng(12), amp=1.0)
    R = np.array([rotmat(q) for q in st.quat])
    np.testing.assert_array_equal(st.rotmats(), R)
    for got, v in ((st.omega_spatial(), st.omega), (st.alpha_spatial(), st.alpha)):
        ref = np.einsum("nij,nj->ni", R, v)
        np.testing.assert_allclose(got, ref, rtol=1e-15, atol=1e-15 * np.abs(ref).max())


@pytest.mark.parametrize("amp", [0.003, 1.0])
def test_real_strains_match_complex_reference(amp):
    """The real-arithmetic Gauss-point strains (``_tangent.gauss_strains``, used for the
    reference strains and the section loads) equal the complex-arithmetic reference kernel
    ``_kernels.raw_strains`` to round-off (1e-13 of the largest strain) at a strongly deformed
    state (``amp = 1``) and a nearly straight one (``amp = 0.003``: the small-angle series
    branches)."""
    from gustenv.structure._tangent import gauss_strains

    beam = _curved_beam((), curved=amp > 0.01)
    st = _random_state(beam, np.random.default_rng(13), amp=amp)
    el = beam.elements
    got = gauss_strains(st.pos[el], st.quat[el], np.array(beam._q0), np.array(beam._jk))
    ref = np.array([K.raw_strains(st.pos[el[e]].astype(complex),
                                  st.quat[el[e]].astype(complex), beam._q0[e],
                                  beam._jk[e]).real for e in range(beam.n_elements)])
    assert np.abs(ref).max() > 1e-3
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13 * np.abs(ref).max())
