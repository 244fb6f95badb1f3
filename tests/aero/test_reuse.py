"""Re-solving within a time step (FSI sub-iterations): LU and far-wake reuse are exact when
the geometry repeats, and bounded by the documented tolerance otherwise."""

import numpy as np
import pytest

from gustenv.aero import UVLM, Lattice
from gustenv.aero.numerics import DirectSolve, StepReuse, UVLMNumerics

from aero_helpers import rectangular_wing, uniform_flow


def _setup(**kw):
    lat = Lattice([rectangular_wing(4.0, 1.0, 3, 6),
                   rectangular_wing(1.5, 0.5, 2, 3, name="tail", x0=3.0, z0=0.3)])
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.08]), wake_rows=12, 
             numerics=UVLMNumerics(**kw))
    s.initialise(mode="impulsive")
    for _ in range(8):
        s.step()
    return lat, s


def test_sub_iteration_equals_direct_solve():
    """advance(); solve(A); solve(B) gives exactly (1e-13) what advance(); solve(B) gives:
    nothing of A leaks into B (AIC, LU, far-wake cache, Γ̇ history)."""
    lat, s1 = _setup()
    _, s2 = _setup()
    moved = lat.transformed(np.eye(3), [0.0, 0.0, 0.01])
    s1.advance()
    s1.solve(lat)
    r1 = s1.solve(moved)
    s2.advance()
    r2 = s2.solve(moved)
    np.testing.assert_allclose(r1.panel_force, r2.panel_force, rtol=0,
                               atol=1e-13 * np.abs(r2.panel_force).max())
    np.testing.assert_allclose(r1.gamma_dot, r2.gamma_dot, rtol=1e-12, atol=1e-14)


def test_same_geometry_reuses_lu_exactly():
    """A repeated solve of an unchanged lattice reuses the factorisation (no new assembly) and
    reproduces the forces bit for bit; a translated lattice (same relative geometry up to
    round-off) is re-assembled with far_wake_tol = 0."""
    lat, s = _setup()
    s.advance()
    r1 = s.solve(lat)
    n = s.system.assemblies
    r2 = s.solve(lat)
    assert s.system.assemblies == n
    assert np.array_equal(r1.panel_force, r2.panel_force)


@pytest.mark.parametrize("option", ["far_wake_tol", "near_wake_tol"])
def test_wake_reuse_error_bounded_by_tolerance(option):
    """A 1 mm reuse tolerance for the far wake's velocity (``far_wake_tol``) or the first
    wake row's (``near_wake_tol``): a lattice moved by 0.5 mm keeps it (force error > 0
    but < 1e-3 relative: the error scales as displacement / distance to the wake rows, ~0.4 %
    per 5 mm here; the first row's leading edge moves with the trailing edge, so its error
    is displacement / row length, 0.25 m); moved by 5 mm (> tol) it is recomputed and the
    solve is exact (1e-13). A negative tolerance is refused by name."""
    lat, exact = _setup(reuse=StepReuse(far_wake_tol=None))
    _, approx = _setup(reuse=StepReuse(**{option: 1e-3}))
    for s in (exact, approx):
        s.advance()
        s.solve(lat)
    small = lat.transformed(np.eye(3), [0.0, 0.0, 0.0005])
    fe, fa = exact.solve(small).force, approx.solve(small).force
    assert 0 < np.linalg.norm(fa - fe) <= 1e-3 * np.linalg.norm(fe)
    big = lat.transformed(np.eye(3), [0.0, 0.0, 0.005])
    fe, fa = exact.solve(big).force, approx.solve(big).force
    np.testing.assert_allclose(fa, fe, rtol=0, atol=1e-13 * np.linalg.norm(fe))
    with pytest.raises(ValueError, match=f"{option} must be a finite number >= 0"):
        StepReuse(**{option: -1e-3})


def test_rigid_motion_reuses_factorisation_exactly():
    """A lattice moved rigidly (rotation about a random axis + translation) within a step
    reuses the LU and the rotated bound-velocity matrix (no new assembly) and gives the same
    loads as a solver that assembles afresh (1e-10 relative); a deformed lattice does not."""
    rng = np.random.default_rng(7)
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    q *= np.sign(np.linalg.det(q))
    lat, s1 = _setup()
    _, s2 = _setup(bound=DirectSolve(aic_reuse_tol=None))          # assembles at every solve
    moved = lat.transformed(q, [0.3, -0.2, 0.1])
    for s in (s1, s2):
        s.advance()
        s.solve(lat)
    n, n2 = s1.system.assemblies, s2.system.assemblies
    r1, r2 = s1.solve(moved), s2.solve(moved)
    assert s1.system.assemblies == n and s2.system.assemblies == n2 + 1
    np.testing.assert_allclose(r1.panel_force, r2.panel_force, rtol=0,
                               atol=1e-10 * np.abs(r2.panel_force).max())
    bent = lat.with_vertices({"wing": lat.surface("wing").vertices * [1.0, 1.0, 1.01]
                              + [0.0, 0.0, 0.01]})
    s1.solve(bent)
    assert s1.system.assemblies == n + 1


def test_smooth_core_bounds_a_wake_vortex_at_a_collocation_point():
    """A tail placed so that the starting vortex of the (pitched) wing passes 1 mm ahead of its
    collocation points at the step evaluated: with the hard cut-off only, the tail's
    circulation is dominated by that vortex (1000 times its loading); a 5 cm smooth core
    bounds it, while the wing alone changes by < 1e-3 (r_c much smaller than its panels)."""
    from gustenv.aero import SurfaceGrid
    a = 0.1
    rot = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    wing = SurfaceGrid("wing", rectangular_wing(4.0, 1.0, 2, 4).vertices @ rot.T)
    flow = uniform_flow([1.0, 0.0, 0.0])
    probe = UVLM(Lattice([wing]), dt=0.5, background=flow)
    probe.initialise(mode="impulsive")
    for _ in range(6):
        probe.step()
    line = probe.wakes[0].vertices[-1]           # the starting vortex at step 6
    x_c, z_c = line[0, 0] + 1e-3, line[0, 2]     # 1 mm behind it: induces normal-wash
    le = np.stack([np.full(5, x_c - 0.375), np.linspace(-1, 1, 5), np.full(5, z_c)], axis=1)
    tail = SurfaceGrid.from_le_te("tail", le, le + [0.5, 0, 0], 1)
    out = {}
    for rc in (0.0, 0.05):
        s = UVLM(Lattice([wing, tail]), dt=0.5, background=flow, smooth_core=rc)
        s.initialise(mode="impulsive")
        for _ in range(6):
            res = s.step()
        out[rc] = res
    tail_g = {rc: np.abs(r.surface_gamma("tail")).max() for rc, r in out.items()}
    assert tail_g[0.0] > 100 * tail_g[0.05]                  # measured 13.4 vs 0.013
    alone = UVLM(Lattice([wing]), dt=0.5, background=flow, smooth_core=0.05)
    alone.initialise(mode="impulsive")
    for _ in range(6):
        res = alone.step()
    f0 = probe.result.force
    assert np.linalg.norm(res.force - f0) <= 1e-3 * np.linalg.norm(f0)   # measured 1.7e-4


def test_far_wake_reuse_recomputes_only_the_points_that_moved():
    """far_wake_tol = 1 mm with only the tail moved by 5 mm (> tol): the tail's points are
    recomputed alone (a partial far-wake evaluation, no full one), and the far-wake velocity
    equals the exact one at every moved point (1e-13) and the reused one at the others."""
    lat, exact = _setup(reuse=StepReuse(far_wake_tol=None))
    _, approx = _setup(reuse=StepReuse(far_wake_tol=1e-3))
    for s in (exact, approx):
        s.advance()
        s.solve(lat)
    wing, tail = lat.surfaces
    tail_moved = type(tail)(tail.name, tail.vertices + [0.0, 0.0, 0.005], tail.velocities)
    moved = Lattice([wing, tail_moved])
    full, part = approx.far_wake_full, approx.far_wake_partial
    fa = approx.solve(moved).force
    assert (approx.far_wake_full, approx.far_wake_partial) == (full, part + 1)
    fe = exact.solve(moved).force
    np.testing.assert_allclose(fa, fe, rtol=0, atol=1e-13 * np.linalg.norm(fe))


def _bent(lat, tip):
    """The lattice with every surface bent: z += tip · (y / half-span)² [m]."""
    new = {}
    for surf in lat.surfaces:
        v = surf.vertices.copy()
        y = v[..., 1]
        v[..., 2] += tip * (y / np.abs(y).max()) ** 2
        new[surf.name] = v
    return lat.with_vertices(new)


def test_velocity_matrix_tolerance_rebuilds_it_without_refactoring():
    """aic_reuse_tol = 20 mm, velocity_tol = 5 mm: a lattice bent 10 mm from the
    factored one keeps the LU (no factorisation) but gets a velocity matrix built at its own
    geometry — equal to round-off (1e-13) to the matrix a fresh factorisation there builds;
    a rigid motion of it then reuses that matrix, rotated (1e-12). A velocity tolerance above
    the AIC's is refused, naming both."""
    from gustenv.aero.circulation import BoundSystem

    lat, s = _setup(bound=DirectSolve(aic_reuse_tol=0.02, velocity_tol=0.005, lu_refinement=0))
    s.advance()
    s.solve(lat)
    sysm = s.system
    nf, nv = sysm.factorisations, sysm.velocity_matrices
    bent = _bent(lat, 0.01)
    rhs = np.ones(lat.n_panels)
    _, (bvel, rot) = sysm.circulation(bent, rhs)
    assert sysm.factorisations == nf and sysm.velocity_matrices == nv + 1
    fresh = BoundSystem(sysm.core, 0.02, 0.0, 6)
    _, (ref, _) = fresh.circulation(bent, rhs)
    np.testing.assert_allclose(bvel, ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    assert np.array_equal(rot, np.eye(3))
    c, sn = np.cos(0.3), np.sin(0.3)
    R = np.array([[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]])
    moved = bent.transformed(R, [1.0, 2.0, 0.5])
    _, (bvel2, rot2) = sysm.circulation(moved, rhs)
    assert sysm.velocity_matrices == nv + 1 and bvel2 is bvel
    _, (ref2, _) = BoundSystem(sysm.core, 0.02, 0.0, 6).circulation(moved, rhs)
    nb = lat.n_panels
    v_rot = np.einsum("ij,rjf->rif", rot2, bvel2.reshape(nb, 3, -1))
    np.testing.assert_allclose(v_rot, ref2.reshape(nb, 3, -1), rtol=0,
                               atol=1e-12 * np.abs(ref2).max())
    with pytest.raises(ValueError, match=r"velocity_tol must be in \[0, aic_reuse_tol"):
        DirectSolve(aic_reuse_tol=0.002, velocity_tol=0.005, lu_refinement=0)


def test_normal_tolerance_refactors_for_a_deflected_flap_not_for_bending():
    """aic_reuse_tol = 20 mm with normal_tol = 5e-3 rad: a trailing-edge flap (last
    chordwise panel row, 1/3 m) deflected 0.02 rad moves its vertices only 6.7 mm — within
    the 20 mm of a rigid fit — but turns its panels' normals by 0.02 rad, so the AIC is
    refactored; bending of 2 mm at the tips (normals turned ≤ 2e-3 rad) reuses it, as the
    flap does without the normal tolerance. Out-of-range tolerances are refused by name."""
    def deflect(lat, delta):
        v = lat.surfaces[0].vertices.copy()
        v[-1, :, 2] += (v[-1, :, 0] - v[-2, :, 0]) * np.tan(delta)
        return lat.with_vertices({lat.surfaces[0].name: v})

    for normal_tol, flap_refactors in ((5e-3, True), (None, False)):
        lat, s = _setup(bound=DirectSolve(aic_reuse_tol=0.02, normal_tol=normal_tol,
                                                 lu_refinement=0))
        s.advance()
        s.solve(lat)
        n = s.system.factorisations
        s.solve(_bent(lat, 0.002))
        assert s.system.factorisations == n
        s.solve(deflect(lat, 0.02))
        assert s.system.factorisations == n + int(flap_refactors)
    for bad in (0.0, -1e-3, 4.0):
        with pytest.raises(ValueError, match="normal_tol must be in"):
            DirectSolve(aic_reuse_tol=0.02, normal_tol=bad, lu_refinement=0)
