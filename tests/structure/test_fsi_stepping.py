"""The FSI stepping API of NewmarkIntegrator: begin_step / iterate / commit / abandon.

Each :meth:`iterate` is one (modified) Newton correction; these tests check that the
corrections converge to what :meth:`step` (full Newton to ``tol``) gives, alone and inside a
fixed-point coupling whose loads change per call, and that free flight through this path keeps
the exact invariants of the discrete equations.
"""

import numpy as np
import pytest
from test_dynamics import _hale_in_flight, _rot, _spaghetti, _t_structure

from gustenv.structure import (
    Loads, NewmarkIntegrator, angular_momentum, kinetic_energy, linear_momentum, strain_energy,
)


def _iterate_to_convergence(integ, loads_fn, max_it=40):
    """begin_step, iterate until the residual before a correction is below tol, commit."""
    integ.begin_step()
    infos = []
    for _ in range(max_it):
        trial, info = integ.iterate(loads_fn(trial if infos else None))
        infos.append(info)
        if info["converged"]:
            break
    else:
        raise AssertionError(f"no convergence: {[i['residual'] for i in infos]}")
    return integ.commit(), infos


def test_iterate_with_constant_loads_converges_to_step():
    """Repeated iterate() with the loads of step() converges to step()'s state (1e-9 relative
    in positions, velocities, rotations), also with a tangent kept from earlier steps; the
    bookkeeping (time, step_count, iterations) is that of a step. Case: the flexible HALE in
    free flight with unbalanced loads (test_dynamics._hale_in_flight)."""
    _, integ, lo = _hale_in_flight(_rot([1, 2, 3], 0.7))
    for _ in range(2):
        integ.step(lo)
    cp = integ.checkpoint()
    ref = integ.step(lo)
    ref2 = integ.step(lo)
    integ.restore(cp)
    for target in (ref, ref2):
        st, infos = _iterate_to_convergence(integ, lambda _: lo)
        assert st is integ.state and st.time == pytest.approx(target.time, abs=1e-15)
        size = np.abs(st.pos).max()
        np.testing.assert_allclose(st.pos, target.pos, rtol=0, atol=1e-9 * size)
        np.testing.assert_allclose(st.vel, target.vel, rtol=0,
                                   atol=1e-9 * np.abs(target.vel).max())
        np.testing.assert_allclose(st.quat * np.sign(st.quat[:, :1]),
                                   target.quat * np.sign(target.quat[:, :1]), atol=1e-9)
        np.testing.assert_allclose(st.omega, target.omega, atol=1e-9 * max(
            1.0, np.abs(target.omega).max()))
        assert infos[0]["iteration"] == 1 and infos[-1]["iteration"] == len(infos)
        assert integ.iterations[-1] == len(infos)
    assert integ.step_count == cp["step_count"] + 2
    # relative to the step's first residual (the predictor's), as in step()
    assert infos[0]["residual"] == pytest.approx(1.0)
    assert infos[-1]["residual"] <= integ.tol < infos[-2]["residual"]


def _spring_loads(beam, lo0, stiffness, z_ref):
    """An 'aerodynamic' load that depends on the state at t + dt, as in FSI: a vertical force
    -k (z - z_ref) on every node of the given base loads."""
    def loads(state):
        f = lo0.dead.copy()
        if state is not None:
            f[:, 2] -= stiffness * (state.pos[:, 2] - z_ref)
        return Loads(dead=f, gravity=lo0.gravity)
    return loads


def test_iterate_in_a_fixed_point_coupling_converges_to_the_coupled_solution():
    """A state-dependent load (springs, k = 50 N/m per node, a stand-in for aerodynamics)
    coupled by fixed-point iteration: the classic way (restore + full-Newton step per FSI
    iteration, iterated to 1e-13 m) and the new way (one iterate() per FSI iteration, the
    loads of each call computed from the previous trial) reach the same coupled state to
    1e-9 m, over 3 steps of the free-flying HALE."""
    beam, integ, lo = _hale_in_flight(np.eye(3))
    lo = lo.resolved(beam)
    z_ref = integ.state.pos[:, 2].copy()
    loads_of = _spring_loads(beam, lo, 50.0, z_ref)
    integ.step(lo)
    cp = integ.checkpoint()
    classic, n_classic = [], []
    for _ in range(3):
        c = integ.checkpoint()
        trial, prev = None, None
        for k in range(60):
            if k:
                integ.restore(c)
            trial = integ.step(loads_of(trial), warm_start=k > 0)
            if prev is not None and np.abs(trial.pos - prev.pos).max() < 1e-13:
                break
            prev = trial
        classic.append(trial)
        n_classic.append(k + 1)
    integ.restore(cp)
    for target, n_c in zip(classic, n_classic):  # noqa: B007
        integ.begin_step()
        trial, prev = None, None
        for k in range(60):
            trial, info = integ.iterate(loads_of(trial))
            if prev is not None and np.abs(trial.pos - prev.pos).max() < 1e-13:
                break
            prev = trial
        st = integ.commit()
        np.testing.assert_allclose(st.pos, target.pos, rtol=0, atol=1e-9)
        np.testing.assert_allclose(st.vel, target.vel, rtol=0, atol=1e-7)
        assert k + 1 < 60 and n_c < 60


def test_fsi_api_errors_and_abandon():
    """Misuse raises RuntimeError/ValueError naming what to do; abandon() leaves no trace
    (a following step() is bit-identical to one without the abandoned step)."""
    _, integ, lo = _hale_in_flight(np.eye(3))
    with pytest.raises(RuntimeError, match="begin_step"):
        integ.iterate(lo)
    with pytest.raises(RuntimeError, match="begin_step"):
        integ.commit()
    cp = integ.checkpoint()
    integ.begin_step()
    assert integ.step_open
    with pytest.raises(RuntimeError, match="no trial"):
        integ.commit()
    with pytest.raises(RuntimeError, match="already open|commit"):
        integ.begin_step()
    with pytest.raises(RuntimeError, match="commit\\(\\) or abandon\\(\\)"):
        integ.step(lo)
    with pytest.raises(ValueError, match="tangent"):
        integ.iterate(lo, tangent="sometimes")
    integ.iterate(lo)
    integ.iterate(lo)
    integ.abandon()
    assert not integ.step_open and integ.state is cp["state"] and integ.step_count == 0
    a = integ.step(lo)
    integ.restore(cp)
    b = integ.step(lo)
    np.testing.assert_array_equal(a.pos, b.pos)
    np.testing.assert_array_equal(a.omega, b.omega)
    integ.begin_step()
    integ.restore(cp)  # restore drops an open step
    assert not integ.step_open
    with pytest.raises(ValueError, match="free beam"):
        integ.begin_step(motion=integ.motion)


def test_iterate_tangent_modes():
    """tangent="refresh" refactorises at every call, "reuse" never once a tangent exists,
    "auto" at the first call (none yet), then keeps it while corrections contract and stay
    below tangent_rtol of the increment."""
    _, integ, lo = _hale_in_flight(np.eye(3))
    integ.begin_step()
    assert [integ.iterate(lo, tangent="refresh")[1]["refreshed"] for _ in range(2)] == \
        [True, True]
    assert [integ.iterate(lo, tangent="reuse")[1]["refreshed"] for _ in range(2)] == \
        [False, False]
    integ.commit()
    integ._tangent.clear()
    integ.tangent_rtol = 1.0       # only the contraction test
    integ.begin_step()
    flags = [integ.iterate(lo)[1]["refreshed"] for _ in range(4)]
    assert flags[0] and not any(flags[1:])
    integ.abandon()
    integ.tangent_rtol = 1e-12     # every correction is "large": refresh each time
    integ.begin_step()
    assert all(integ.iterate(lo)[1]["refreshed"] for _ in range(3))


def test_free_fall_through_iterate():
    """docs/verification.md item 8 through the FSI API: the free T-structure at rest under gravity
    falls as z = z0 - g t^2 / 2 without deformation (1e-10 m, strain energy < 1e-18 J) over 50
    steps, and its linear momentum is m g t (1e-9 relative)."""
    beam = _t_structure()
    g, dt = 9.81, 0.02
    lo = Loads(gravity=[0, 0, -g])
    integ = NewmarkIntegrator(beam, dt, loads=lo, free=True)
    for _ in range(50):
        st, _ = _iterate_to_convergence(integ, lambda _: lo)
    t = 50 * dt
    np.testing.assert_allclose(st.pos, beam.nodes - [0, 0, 0.5 * g * t * t], atol=1e-10)
    assert strain_energy(beam, st) < 1e-18
    p = linear_momentum(beam, st)
    np.testing.assert_allclose(p, [0, 0, -beam.total_mass() * g * t],
                               rtol=1e-9, atol=1e-9 * beam.total_mass() * g * t)


def test_flying_spaghetti_invariants_through_iterate():
    """docs/verification.md item 7 (Simo & Vu-Quoc 1988) through the FSI API, trapezoidal rule: once
    the loads end (t > 2.5 s) linear momentum equals Newmark's impulse (1e-8), angular
    momentum (1e-3) and energy (1 %) stay constant -- and the states match step()'s run to
    1e-8 m at t = 4 s."""
    ref, ref_integ = _spaghetti(0.0, t_end=4.0)
    beam = ref_integ.beam

    def loads(t):
        f = np.zeros((beam.n_nodes, 6))
        if t < 2.5 - 1e-9:
            f[0, 0], f[0, 5] = 8.0, 80.0
        return Loads(dead=f)
    dt = ref_integ.dt
    integ = NewmarkIntegrator(beam, dt, loads=loads(0.0), free=True, damping=0.0)
    P, H, E = [], [], []
    for n in range(len(ref["t"])):
        st, _ = _iterate_to_convergence(integ, lambda _, t=(n + 1) * dt: loads(t))
        P.append(linear_momentum(beam, st))
        H.append(angular_momentum(beam, st))
        E.append(kinetic_energy(beam, st) + strain_energy(beam, st))
    P, H, E = np.array(P), np.array(H), np.array(E)
    after = ref["t"] > 2.5 + 1e-9
    np.testing.assert_allclose(P[after, 0], ref["impulse"][after], rtol=1e-8)
    assert np.abs(E[after] - E[after][0]).max() < 1e-2 * E[after][0]
    assert np.abs(H[after, 2] - H[after][0, 2]).max() < 1e-3 * abs(H[after][0, 2])
    np.testing.assert_allclose(integ.state.pos, ref_integ.state.pos, atol=1e-8)
