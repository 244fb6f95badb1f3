"""Nonlinear dynamics: Newmark accuracy, flying-spaghetti invariants, free fall, moving frames."""

import numpy as np
import pytest
from structure_cases import cantilever, tip_load

from gustenv.structure import (
    Beam, BeamState, FrameMotion, Loads, LumpedMass, NewmarkIntegrator, angular_momentum,
    kinetic_energy, linear_momentum, modal_analysis, section_mass, section_stiffness,
    strain_energy, straight_beam,
)
from gustenv.structure.rotations import quat_from_crv


def _spaghetti(damping, dt=0.05, t_end=10.0):
    """Flying spaghetti (docs/verification.md item 7): free beam L = 10 from (6, 0) to (0, 8),
    EA = GA = 1e4, EI = GJ = 500, rho A = 1, inertia (20, 10, 10); at the (6, 0) end a dead
    force 8 along x and moment 80 about z for t < 2.5 s. Returns times, P, H, E, impulse."""
    beam = straight_beam(10.0, 10, section_stiffness(1e4, 1e4, 1e4, 500, 500, 500),
                         section_mass(1.0, [20, 10, 10]), direction=(-0.6, 0.8, 0),
                         orientation=(0.8, 0.6, 0), origin=(6, 0, 0), clamped="none")

    def loads(t):
        f = np.zeros((beam.n_nodes, 6))
        if t < 2.5 - 1e-9:
            f[0, 0], f[0, 5] = 8.0, 80.0
        return Loads(dead=f)
    integ = NewmarkIntegrator(beam, dt, loads=loads(0.0), free=True, damping=damping)
    out = {"t": [], "P": [], "H": [], "E": [], "impulse": []}
    imp, f_prev = 0.0, 8.0
    for n in range(int(round(t_end / dt))):
        t = (n + 1) * dt
        st = integ.step(loads(t))
        f = 8.0 if t < 2.5 - 1e-9 else 0.0
        imp += dt * ((1 - integ.gamma) * f_prev + integ.gamma * f)  # Newmark's impulse
        f_prev = f
        out["t"].append(t)
        out["P"].append(linear_momentum(beam, st))
        out["H"].append(angular_momentum(beam, st))
        out["E"].append(kinetic_energy(beam, st) + strain_energy(beam, st))
        out["impulse"].append(imp)
    return {k: np.array(v) for k, v in out.items()}, integ


def test_flying_spaghetti_invariants():
    """docs/verification.md item 7 (Simo & Vu-Quoc 1988), beta = 1/4, gamma = 1/2: after the loads
    end, linear momentum equals the applied impulse to 1e-8 (Newmark integrates the impulse
    with its trapezoidal weights; it tends to 8 * 2.5 = 20 as dt -> 0), angular momentum and
    energy stay constant (energy drift < 1 % over 10 s; H drift < 1e-3)."""
    out, integ = _spaghetti(0.0)
    after = out["t"] > 2.5 + 1e-9
    np.testing.assert_allclose(out["P"][after, 0], out["impulse"][after], rtol=1e-8)
    assert np.abs(out["P"][after, 1:]).max() < 1e-8 * 20
    assert out["impulse"][-1] == pytest.approx(20.0, abs=8 * integ.dt)
    E, H = out["E"][after], out["H"][after, 2]
    assert np.abs(E - E[0]).max() < 1e-2 * E[0]
    assert np.abs(H - H[0]).max() < 1e-3 * abs(H[0])
    # the beam really tumbled: large rotation and translation
    st = integ.state
    assert st.pos[:, 0].min() > 8.0 and np.linalg.norm(st.crv(), axis=1).max() > 1.0


def test_flying_spaghetti_damped_energy_decreases():
    """docs/verification.md item 7: with numerical damping (gamma = 0.5 + 0.02) the energy after the
    loads end never increases (to 1e-9 relative round-off) and does decrease."""
    out, _ = _spaghetti(0.02, t_end=6.0)
    E = out["E"][out["t"] > 2.5 + 1e-9]
    assert np.all(np.diff(E) <= 1e-9 * E[0])
    assert E[-1] < E[0]


def _t_structure():
    """A small free 'aircraft': wing (2 x 2 elements) with dihedral, fuselage and fin joined
    at shared nodes, CG offsets and a lumped mass with inertia at the nose."""
    n = [[0, 0, 0], [0, 1, 0.05], [0, 2, 0.1], [0, 3, 0.15], [0, 4, 0.2],
         [0, -1, 0.05], [0, -2, 0.1], [0, -3, 0.15], [0, -4, 0.2],
         [1, 0, 0], [2, 0, 0], [-1, 0, 0], [-2, 0, 0], [-2, 0, 0.5], [-2, 0, 1.0]]
    el = [[0, 1, 2], [2, 3, 4], [0, 5, 6], [6, 7, 8], [10, 9, 0], [0, 11, 12], [12, 13, 14]]
    C = section_stiffness(1e6, 1e6, 1e6, 50.0, 80.0, 900.0)
    M = section_mass(0.8, [0.05, 0.01, 0.04], cg=[0.0, 0.05, 0.0])
    ori = [[1, 0, 0], [1, 0, 0], [-1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 1, 0], [1, 0, 0]]
    lm = (LumpedMass(10, 3.0, np.diag([0.2, 0.3, 0.1]), np.array([0.1, 0.0, -0.05])),)
    return Beam(np.array(n, float), np.array(el), C, M, np.array(ori, float), lm, ())


def test_free_fall_without_deformation():
    """docs/verification.md item 8: a free structure at rest under gravity falls as
    z = z0 - g t^2 / 2 with zero elastic deformation (1e-10), over 50 steps."""
    beam = _t_structure()
    g = 9.81
    dt = 0.02
    lo = Loads(gravity=[0, 0, -g])
    integ = NewmarkIntegrator(beam, dt, loads=lo, free=True)
    for _ in range(50):
        st = integ.step(lo)
    t = 50 * dt
    expected = beam.nodes - [0, 0, 0.5 * g * t * t]
    np.testing.assert_allclose(st.pos, expected, atol=1e-10)
    np.testing.assert_allclose(np.abs(st.quat[:, 0]), 1.0, atol=1e-12)
    assert strain_energy(beam, st) < 1e-18
    np.testing.assert_allclose(integ.frame_A()["vel_A"], [0, 0, -g * t], atol=1e-10)


def test_newmark_period_error_single_mode():
    """docs/verification.md item 9: trapezoidal Newmark (beta = 1/4, gamma = 1/2) on one linear mode
    gives the numerical frequency (2/dt) atan(omega dt / 2) -- period error 0.0833 % at
    omega dt = 0.1 -- and conserves its energy. First bending mode of a cantilever at tiny
    amplitude; period from zero crossings over 5 periods, 2e-5 relative."""
    beam = cantilever(1.0, 8, EA=1e4, GA=1e4, GJ=1.0, EIy=1.0, EIz=50.0,
                      inertia=(1e-2, 1e-4, 1e-4))
    mode = modal_analysis(beam, 1)
    w = mode.frequencies[0]
    dt = 0.1 / w
    amp = 1e-7
    phi = mode.shapes[0] / np.abs(mode.shapes[0][:, 2]).max() * amp
    quat = np.array([quat_from_crv(p) for p in phi[:, 3:]])
    z = np.zeros((beam.n_nodes, 3))
    st0 = BeamState(beam.nodes + phi[:, :3], quat, z, z, z, z)
    integ = NewmarkIntegrator(beam, dt, st0, damping=0.0)
    n_steps = int(5.2 * 2 * np.pi / (0.1))
    tip = [integ.state.pos[-1, 2]]
    E = []
    for _ in range(n_steps):
        st = integ.step()
        tip.append(st.pos[-1, 2])
        E.append(kinetic_energy(beam, st) + strain_energy(beam, st))
    tip = np.array(tip)
    t = dt * np.arange(len(tip))
    s = np.nonzero(np.sign(tip[:-1]) != np.sign(tip[1:]))[0]
    tz = t[s] - tip[s] * dt / (tip[s + 1] - tip[s])
    period = 2 * (tz[-1] - tz[0]) / (len(tz) - 1)
    w_num = 2 * np.pi / period
    w_h = 2 / dt * np.arctan(w * dt / 2)
    assert w_num == pytest.approx(w_h, rel=2e-5)
    assert (2 * np.pi / w_h) / (2 * np.pi / w) - 1 == pytest.approx(8.33e-4, rel=1e-2)
    E = np.array(E)
    assert np.abs(E - E[0]).max() < 1e-6 * E[0]


def test_accelerating_frame_equals_gravity():
    """Equivalence principle (exact for the discrete Newmark equations, since it integrates
    constant accelerations exactly): a cantilever clamped to frame A moving with constant
    acceleration a gives the same motion relative to A as a fixed cantilever under gravity
    -a (1e-9 m), here with large deflection."""
    beam = cantilever(1.0, 6, EA=1e4, GA=1e4, EIy=1.0, EIz=1.0)
    a = np.array([0.0, 0.0, 4.0])
    dt = 0.01
    fixed = NewmarkIntegrator(beam, dt, loads=Loads(gravity=-a))
    moving = NewmarkIntegrator(beam, dt, motion=FrameMotion(acc=a))
    for n in range(1, 81):
        t = n * dt
        s1 = fixed.step(Loads(gravity=-a))
        s2 = moving.step(motion=FrameMotion(pos=0.5 * a * t * t, vel=a * t, acc=a))
    np.testing.assert_allclose(moving.positions_in_A(), s1.pos, atol=1e-9)
    assert np.abs(s1.pos[-1, 2]) > 0.3


def test_clamped_dynamics_rejects_bad_input():
    """ValueErrors: non-positive dt, damping outside [0, 0.5], free beam without free=True,
    NaN loads naming the node."""
    beam = cantilever()
    with pytest.raises(ValueError, match="dt"):
        NewmarkIntegrator(beam, 0.0)
    with pytest.raises(ValueError, match="damping"):
        NewmarkIntegrator(beam, 0.1, damping=0.7)
    with pytest.raises(ValueError, match="free=True"):
        NewmarkIntegrator(cantilever(clamped="none"), 0.1)
    integ = NewmarkIntegrator(beam, 0.1)
    f = tip_load(beam, [0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match=r"dead has a non-finite value at index \(20, 2\)"):
        integ.step(Loads(dead=f))


def test_newmark_nonconvergence_raises_with_history():
    """A Newton limit too small for the step raises ConvergenceError (step number and residual
    history) when sub-stepping is disabled; with sub-stepping a step that full Newton needs 3
    iterations for succeeds, with a limit of 2, by splitting, and still conserves the momentum
    balance (force * dt, 1e-8)."""
    from gustenv.errors import ConvergenceError
    beam = cantilever(1.0, 4, EA=1e4, GA=1e4, clamped="none")
    lo = Loads(dead=tip_load(beam, [0, 0, 5.0, 0, 0, 0]))
    integ = NewmarkIntegrator(beam, 0.05, loads=Loads(), free=True, max_iter=1, max_substeps=0)
    with pytest.raises(ConvergenceError) as err:
        integ.step(lo)
    assert err.value.step == 1 and len(err.value.residuals) == 2
    lo = Loads(dead=tip_load(beam, [0, 0, 20.0, 0, 0, 0]))
    integ = NewmarkIntegrator(beam, 0.05, loads=Loads(), free=True, max_iter=3, damping=0.0,
                              reuse_tangent=False)
    integ.step(lo)
    assert integ.substeps == 0 and integ.iterations == [3]
    integ = NewmarkIntegrator(beam, 0.05, loads=Loads(), free=True, max_iter=2, damping=0.0,
                              reuse_tangent=False)
    integ.step(lo)
    assert integ.substeps >= 1
    # impulse of the linearly ramped load over the step (trapezoidal): 0.5 * 20 * dt
    assert linear_momentum(beam, integ.state)[2] == pytest.approx(0.5 * 20.0 * 0.05, rel=1e-8)


def test_checkpoint_restore_repeats_a_step_exactly():
    """Redoing a step from a checkpoint (what FSI sub-iterations do) gives bit-identical
    results, and the integrator's bookkeeping returns to the checkpoint."""
    beam = cantilever(1.0, 4, EA=1e4, GA=1e4)
    integ = NewmarkIntegrator(beam, 0.01)
    lo = Loads(dead=tip_load(beam, [0, 0, 0.5, 0, 0, 0]))
    integ.step(lo)
    cp = integ.checkpoint()
    a = integ.step(lo)
    integ.restore(cp)
    assert integ.step_count == 1 and integ.state is cp["state"]
    b = integ.step(lo)
    np.testing.assert_array_equal(a.pos, b.pos)
    np.testing.assert_array_equal(a.quat, b.quat)


def test_clamped_in_rotating_frame_spin_about_axis():
    """Prescribed rotation of frame A: a cantilever clamped to a frame spinning about the
    beam's own axis (symmetric section) spins rigidly -- positions in A fixed and every nodal
    rotation equal to A's (1e-10) -- exercising the prescribed-rotation path and the gyroscopic
    terms; root torsion moment zero (constant spin)."""
    from gustenv.structure import element_end_loads, initial_state
    from gustenv.structure.rotations import quat_from_crv
    beam = cantilever(2.0, 6, EA=1e4, GA=1e4, GJ=3.0, EIy=5.0, EIz=5.0, inertia=(0.2, 0.1, 0.1))
    w, dt = 4.0, 0.01

    def motion(t):
        return FrameMotion(quat=quat_from_crv(np.array([w * t, 0.0, 0.0])), omega=(w, 0, 0))
    integ = NewmarkIntegrator(beam, dt, initial_state(beam, motion(0.0)), motion=motion(0.0))
    for n in range(1, 61):
        st = integ.step(motion=motion(n * dt))
    np.testing.assert_allclose(integ.positions_in_A(), beam.nodes, atol=1e-10)
    qa = quat_from_crv(np.array([w * 0.6, 0.0, 0.0]))
    np.testing.assert_allclose(st.quat, np.tile(qa, (beam.n_nodes, 1)), atol=1e-10)
    assert abs(element_end_loads(beam, st, inertia=True)[0, 0, 3]) < 1e-9


def test_free_flight_frame_invariance():
    """Objectivity of the dynamics: rotating the whole free-flight problem (geometry,
    orientation vectors, loads, gravity) by Q rotates the trajectory by Q (1e-9 m), 30 steps
    of a loaded tumbling beam with a CG offset."""
    Q = np.linalg.qr(np.array([[0.3, -1.0, 0.2], [0.9, 0.4, -0.5], [0.1, 0.7, 1.1]]))[0]
    Q *= np.sign(np.linalg.det(Q))
    C = section_stiffness(1e3, 1e3, 1e3, 20.0, 30.0, 50.0)
    M = section_mass(1.0, [0.3, 0.1, 0.2], cg=[0.0, 0.05, 0.02])

    def run(R):
        beam = straight_beam(2.0, 4, C, M, direction=R @ [1.0, 0, 0],
                             orientation=R @ [0, 1.0, 0], clamped="none")
        f = tip_load(beam, np.concatenate([R @ [0.0, 3.0, 5.0], R @ [1.0, 0.0, 2.0]]))
        lo = Loads(dead=f, gravity=R @ [0, 0, -9.81])
        integ = NewmarkIntegrator(beam, 0.02, loads=lo, free=True)
        for _ in range(30):
            st = integ.step(lo)
        return st, beam
    (s1, b1), (s2, _) = run(np.eye(3)), run(Q)
    assert np.abs(s1.pos - b1.nodes).max() > 0.5 and np.linalg.norm(s1.crv(), axis=1).max() > 0.3
    np.testing.assert_allclose(s2.pos, s1.pos @ Q.T, atol=1e-9)
    np.testing.assert_allclose(s2.rotmats(), Q @ s1.rotmats() @ Q.T, atol=1e-9)


def test_rotating_frame_centrifugal_stretch():
    """A cantilever clamped to a frame spinning at omega about z (in the beam's plane of
    rotation) settles, once numerical damping has removed the start-up transient, at the exact
    centrifugal stretch of EA u'' + m omega^2 (s + u) = 0, u(0) = 0, u'(L) = 0:
    u(L) = tan(kL)/k - L, k^2 = m omega^2 / EA (2e-3 relative). (With gamma > 1/2 the
    numerical damping also drags the beam slightly behind the rotation, O((gamma - 1/2) dt).)"""
    from gustenv.structure import initial_state
    from gustenv.structure.rotations import quat_from_crv
    L, EA, m, w = 2.0, 1e3, 1.0, 3.0
    beam = cantilever(L, 8, EA=EA, GA=EA, GJ=50.0, EIy=100.0, EIz=100.0,
                      inertia=(0.01, 0.005, 0.005))

    def motion(t):
        return FrameMotion(quat=quat_from_crv(np.array([0.0, 0.0, w * t])), omega=(0, 0, w))
    dt = 0.02
    integ = NewmarkIntegrator(beam, dt, initial_state(beam, motion(0.0)), motion=motion(0.0),
                              damping=0.3)
    for n in range(1, 601):
        integ.step(motion=motion(n * dt))
    k = np.sqrt(m * w**2 / EA)
    u_exact = np.tan(k * L) / k - L
    assert integ.positions_in_A()[-1, 0] - L == pytest.approx(u_exact, rel=2e-3)


def _hale_in_flight(Q, dt=0.025):
    """The flexible HALE beam (gustenv.sim.build_model), undeformed, flying along its nose at
    10 m/s with frame A rotated by Q; dead lift and pitching moments on the wings, drag, and a
    download on the tail that the undeformed beam does not balance (so the light, very stiff
    tail -- 0.1 kg/m, EA = 1.5e8 N -- starts with accelerations of order 100 m/s^2), gravity;
    every load rotated with Q. Returns (beam, integrator, loads)."""
    from gustenv.sim import build_model
    from gustenv.structure import initial_state
    from gustenv.structure.rotations import quat_from_rotmat
    model = build_model("flexible")
    beam = model.beam
    f = np.zeros((beam.n_nodes, 6))
    for s in model.surfaces:
        wing = "wing" in s.name
        for i in s.nodes:
            if wing:
                f[i] += [-0.3, 0.0, 25.0, 0.0, -1.5, 0.0]      # drag, lift, nose-down moment
            elif s.name != "fin":
                f[i] += [0.0, 0.0, -2.0, 0.0, 0.2, 0.0]        # tail download
    f[:, :3] = f[:, :3] @ Q.T
    f[:, 3:] = f[:, 3:] @ Q.T
    lo = Loads(dead=f, gravity=Q @ [0.0, 0.0, -9.81])
    motion = FrameMotion(pos=Q @ [0.0, 0.0, 10.0], quat=quat_from_rotmat(Q), vel=Q @ [10.0, 0, 0])
    integ = NewmarkIntegrator(beam, dt, initial_state(beam, motion), lo, free=True,
                              reference_node=model.reference_node, reuse_tangent=False,
                              max_substeps=0)
    return beam, integ, lo


def _rot(axis, angle):
    from gustenv.structure.rotations import rotmat_from_crv
    a = np.asarray(axis, float)
    return rotmat_from_crv(angle * a / np.linalg.norm(a))


def test_free_flight_newton_independent_of_heading():
    """Regression (FSI failures when flying at heading pi): a free-flight Newmark step of the
    HALE with fixed loads converges in the same number (<= 4) of full-Newton iterations
    whatever the aircraft's orientation -- headings 0, pi/2, pi, pi - 1e-3, -3pi/4 about z and
    a general rotation of 2.5 rad (nodal rotations near and at 180 deg) -- with no step
    splitting, and the trajectory is the rotated copy of the heading-0 one (objectivity of the
    discrete equations, 1e-9 m / 1e-9 in the triads). The tail starts with accelerations of
    order 100 m/s^2 (unbalanced download): the constant-acceleration predictor alone put it
    dt^2/2 a away from equilibrium (residual ~1e7 N), and Newton failed at every heading."""
    rots = [_rot([0, 0, 1], a) for a in (0.0, np.pi / 2, np.pi, np.pi - 1e-3, -0.75 * np.pi)]
    rots.append(_rot([1.0, 2.0, 3.0], 2.5))
    runs = []
    for Q in rots:
        beam, integ, lo = _hale_in_flight(Q)
        states = [integ.step(lo) for _ in range(4)]
        runs.append((Q, integ, states))
    _, integ0, states0 = runs[0]
    assert np.abs(integ0.state.acc).max() > 50.0       # the stiff tail really is excited
    assert max(integ0.iterations) <= 4
    for Q, integ, states in runs:
        assert integ.substeps == 0
        assert integ.iterations == integ0.iterations
        for s, s0 in zip(states, states0):
            np.testing.assert_allclose(s.pos, s0.pos @ Q.T, atol=1e-9)
            np.testing.assert_allclose(s.rotmats(), Q @ s0.rotmats(), atol=1e-9)
            np.testing.assert_allclose(s.vel, s0.vel @ Q.T, atol=1e-7)
            np.testing.assert_allclose(s.omega, s0.omega, atol=1e-7)
    # the aircraft moved ~ 10 m/s * 0.1 s along its nose
    assert states0[-1].pos[0, 0] == pytest.approx(1.0, abs=0.05)


def test_free_flight_step_is_continuous_in_the_loads():
    """What FSI sub-iterations need: the converged step is a smooth function of the loads.
    Perturbing every load by eps times a fixed pattern moves the state linearly in eps (the
    ratio |dx| / eps agrees to 2 % between eps = 1e-3 and 1e-5). Newton must therefore stop
    near the round-off floor, not at a tolerance relative to a huge initial residual, and the
    step must not be split for some loads and not for their neighbours (in the coupled HALE
    that gave jumps of 2e-4 m between neighbouring load vectors)."""
    _, integ, lo = _hale_in_flight(_rot([0, 0, 1], np.pi))
    integ.step(lo)
    cp = integ.checkpoint()
    base = integ.step(lo)
    pattern = np.random.default_rng(3).standard_normal(lo.dead.shape)
    ratios = []
    for eps in (1e-3, 1e-5):
        integ.restore(cp)
        s = integ.step(Loads(dead=lo.dead + eps * pattern, gravity=lo.gravity))
        ratios.append(np.abs(s.pos - base.pos).max() / eps)
    assert integ.substeps == 0 and ratios[0] > 0
    assert ratios[1] == pytest.approx(ratios[0], rel=2e-2)


def test_warm_start_after_restore():
    """``step(warm_start=True)`` after ``restore``: with the same loads Newton starts at the
    converged increment and needs at most one iteration (the residual is at round-off); with
    slightly changed loads (1e-3 relative) it gives the cold-start solution (1e-9 m) in no more
    iterations; without a matching last step (no restore) it is ignored (bit-identical to a
    cold step)."""
    _, integ, lo = _hale_in_flight(np.eye(3))
    integ.step(lo)
    cp = integ.checkpoint()
    cold = integ.step(lo)
    n_cold = integ.iterations[-1]
    integ.restore(cp)
    warm = integ.step(lo, warm_start=True)
    assert integ.iterations[-1] <= 1
    np.testing.assert_allclose(warm.pos, cold.pos, atol=1e-9)
    lo2 = Loads(dead=lo.dead * (1 + 1e-3), gravity=lo.gravity)
    integ.restore(cp)
    cold2 = integ.step(lo2)
    n_cold2 = integ.iterations[-1]
    integ.restore(cp)
    integ.step(lo)                                  # the warm increment comes from here
    integ.restore(cp)
    warm2 = integ.step(lo2, warm_start=True)
    assert integ.iterations[-1] <= n_cold2 <= max(n_cold, 4)
    np.testing.assert_allclose(warm2.pos, cold2.pos, atol=1e-9)
    # no restore: the last step did not start from the current state -> plain predictor
    cp2 = integ.checkpoint()
    a = integ.step(lo2, warm_start=True)
    integ.restore(cp2)
    b = integ.step(lo2)
    np.testing.assert_array_equal(a.pos, b.pos)
    np.testing.assert_array_equal(a.quat, b.quat)
