"""The "refined" bound solver (:class:`~gustenv.aero.numerics.RefinedSolve`) against direct
solves.

The first solve of a step takes Γ from a cached LU of an older lattice and refines it against
the exact normal-wash of the current one; later solves of the step are increments on it. With
exact kernels (θ = 0, double precision) and a tight ``refine_tol`` the first solves equal the
direct solves to round-off (iterative refinement converges to the direct solution, Golub & Van
Loan, *Matrix Computations*, §3.5.3); the increments are first-order in the lattice's motion
since the first solve.
"""

import numpy as np
import pytest

from gustenv.aero import UVLM, FlapStrip, Lattice, apply_controls
from gustenv.aero.numerics import RefinedSolve, StepReuse, UVLMNumerics

from aero_helpers import rectangular_wing, uniform_flow

FLAP = FlapStrip("flap", "wing", hinge_row=2, columns=(3, 5))


def _lattice():
    return Lattice([rectangular_wing(4.0, 1.0, 3, 8),
                    rectangular_wing(1.5, 0.5, 2, 3, name="tail", x0=3.0, z0=0.3)])


def _bent(lat, z, flap=0.0):
    """``lat`` with every vertex raised by z y² [m] and the flap deflected [rad]."""
    out = lat.with_vertices([s.vertices + np.array([0.0, 0.0, z]) * s.vertices[..., 1:2] ** 2
                             for s in lat.surfaces])
    return apply_controls(out, [FLAP], {"flap": flap}) if flap else out


def _solver(**kw):
    lat = _lattice()
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.08]), wake_rows=10, 
             numerics=UVLMNumerics(**kw))
    s.initialise(mode="impulsive")
    return lat, s


def _close(a, b, tol):
    for x, y in ((a.gamma, b.gamma), (a.segment_force, b.segment_force),
                 (a.panel_force, b.panel_force)):
        np.testing.assert_allclose(x, y, rtol=0, atol=tol * np.abs(y).max())


def test_first_solves_equal_direct_solves_to_round_off():
    """Ten steps of a bending wing and tail with a flap whose deflection changes every step
    (up to 0.1 rad): the refined first solves (exact kernels, ``refine_tol`` 1e-8: the
    residual after the accepted correction is of its square) give the loads of direct solves
    with a fresh LU to 1e-10 of their largest value, while the AIC is factored only at the
    first step."""
    lat, exact = _solver()
    _, fast = _solver(bound=RefinedSolve(refine_tol=1e-8), reuse=StepReuse(near_wake_tol=1e-3))
    for n in range(1, 11):
        new = _bent(lat, 2e-3 * n, 0.01 * n)
        _close(fast.step(new), exact.step(new), 1e-10)
    assert fast.system.factorisations == 1
    assert exact.system.factorisations + exact.system.refinements >= 10


def test_subiterations_are_first_order_increments():
    """Within a step, a lattice moved 0.4 mm at the tips from the first solve (an FSI
    sub-iteration) is solved as an increment: Γ and the loads within 1e-4 of the direct
    solve, and exact again (1e-10) once it is beyond ``anchor_tol`` (1 mm) of a rigid motion
    of the first (a new first solve)."""
    lat, exact = _solver()
    _, fast = _solver(bound=RefinedSolve(refine_tol=1e-12, increment_tol=0.0),
                      reuse=StepReuse(near_wake_tol=1e-3))
    for n in range(1, 4):
        exact.step(_bent(lat, 2e-3 * n))
        fast.step(_bent(lat, 2e-3 * n))
    exact.advance()
    fast.advance()
    first = _bent(lat, 0.01)
    _close(fast.solve(first), exact.solve(first), 1e-10)
    sub = _bent(lat, 0.0101)                   # 0.4 mm at the tips (y = 2 m)
    a, b = fast.solve(sub), exact.solve(sub)
    _close(a, b, 1e-4)
    assert np.abs(a.gamma - b.gamma).max() > 1e-12 * np.abs(b.gamma).max()  # an increment
    far = _bent(lat, 0.0115)                   # 6 mm at the tips: beyond the tolerance
    _close(fast.solve(far), exact.solve(far), 1e-10)


def test_refactors_when_refinement_does_not_converge():
    """An abrupt 0.6 rad flap deflection changes the AIC too much for the cached LU to be
    refined within three passes at ``refine_tol`` 1e-12: the AIC is factored afresh, and the
    loads equal the direct solve."""
    lat, exact = _solver()
    _, fast = _solver(bound=RefinedSolve(refine_tol=1e-12))
    exact.step(_bent(lat, 1e-3))
    fast.step(_bent(lat, 1e-3))
    n = fast.system.factorisations
    jump = _bent(lat, 1e-3, 0.6)
    _close(fast.step(jump), exact.step(jump), 1e-10)
    assert fast.system.factorisations == n + 1


def test_bad_options():
    lat = _lattice()
    with pytest.raises(ValueError, match="bound must be one of"):
        UVLMNumerics(bound="iterative")
    for bad in (0.0, -1e-3, np.nan):
        with pytest.raises(ValueError, match="refine_tol"):
            RefinedSolve(refine_tol=bad)
    with pytest.raises(ValueError, match="increment_tol"):
        RefinedSolve(increment_tol=-1.0)
    with pytest.raises(ValueError, match="anchor_tol"):
        RefinedSolve(anchor_tol=np.inf)


def test_background_reuse_samples_only_the_moved_points():
    """``StepReuse.background_tol``: within a step the first solve samples the background at
    every target; a sub-iteration whose targets all moved less than the tolerance samples
    nothing, one where some moved further samples exactly those. In a uniform flow the reuse
    is exact: loads equal those of sampling every solve to round-off."""
    calls = []
    flow = uniform_flow([1.0, 0.0, 0.08])

    def counted(p, t):
        calls.append(p.shape[0])
        return flow(p, t)

    lat = _lattice()
    runs = {}
    for tol in (None, 1e-3):
        s = UVLM(lat, dt=0.25, background=counted, wake_rows=10,
                 numerics=UVLMNumerics(bound=RefinedSolve(),
                                       reuse=StepReuse(background_tol=tol)))
        s.initialise(mode="impulsive")
        s.step(_bent(lat, 2e-3))
        s.advance()
        calls.clear()
        out = [s.solve(_bent(lat, z)) for z in (4e-3, 4.05e-3, 4.5e-3)]
        runs[tol] = (out, list(calls))
    nt = lat.geometry.targets.shape[0]
    assert runs[None][1] == [nt, nt, nt]
    targets = [_bent(lat, z).geometry.targets for z in (4e-3, 4.5e-3)]
    moved = int((np.abs(targets[1] - targets[0]).max(axis=1) > 1e-3).sum())
    assert 0 < moved < nt
    assert runs[1e-3][1] == [nt, moved]
    for a, b in zip(*(runs[k][0] for k in (1e-3, None))):
        _close(a, b, 1e-12)
    with pytest.raises(ValueError, match="background_tol"):
        StepReuse(background_tol=-1e-3)
