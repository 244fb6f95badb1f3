"""The per-solve fast paths of an FSI sub-iteration against the NumPy code they replace.

Each test compares a kernel or a stored geometry quantity with a plain NumPy construction,
or a sub-iteration's loads with a direct solve; all to round-off.
"""

import numpy as np
import pytest

from gustenv.aero import UVLM, FlapStrip, Lattice, apply_controls
from gustenv.aero._fastpath import kabsch_rotation
from gustenv.aero.numerics import DirectSolve, StepReuse, UVLMNumerics

from aero_helpers import rectangular_wing, uniform_flow


def _kabsch_numpy(h):
    """Kabsch (1976) by NumPy's SVD: R = V diag(1, 1, sign det(V Uᵀ)) Uᵀ for h = U S Vᵀ."""
    u, _, vt = np.linalg.svd(h)
    det = np.sign(np.linalg.det(vt.T @ u.T))
    return vt.T @ np.diag([1.0, 1.0, det]) @ u.T


def test_kabsch_kernel_equals_numpy_svd_fit():
    """The numba rigid fit equals the NumPy SVD Kabsch rotation to 1e-12 on random
    cross-covariances (either sign of det h, so the reflection fix is exercised) and
    recovers a known rotation from exactly rotated points (Kabsch 1976)."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        h = rng.standard_normal((3, 3))
        rot = kabsch_rotation(h)
        np.testing.assert_allclose(rot, _kabsch_numpy(h), rtol=0, atol=1e-12)
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), rtol=0, atol=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0, abs=1e-12)
    x = rng.standard_normal((40, 3))
    x -= x.mean(axis=0)
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    q *= np.sign(np.linalg.det(q))
    np.testing.assert_allclose(kabsch_rotation(x.T @ (x @ q.T)), q, rtol=0, atol=1e-12)


def _two_surfaces():
    return Lattice([rectangular_wing(4.0, 1.0, 3, 6),
                    rectangular_wing(1.5, 0.5, 2, 3, name="tail", x0=3.0, z0=0.3)])


def test_geometry_targets_equal_numpy_construction():
    """The stored solve targets are the collocation points then the midpoints of the
    non-trailing segments, with their surfaces and body velocities (the NumPy expressions of
    the former ``UVLM._blocks`` / ``_target_surfaces``), exactly."""
    lat = _two_surfaces().transformed(np.eye(3), (0.1, -0.2, 0.3))
    lat = lat.with_vertices([s.vertices for s in lat.surfaces],
                            [np.random.default_rng(k).standard_normal(s.vertices.shape)
                             for k, s in enumerate(lat.surfaces)])
    g = lat.geometry
    force = np.flatnonzero(~g.trailing)
    np.testing.assert_array_equal(g.force_seg, force)
    np.testing.assert_array_equal(g.targets,
                                  np.concatenate([g.colloc, 0.5 * (g.seg_a[force]
                                                                   + g.seg_b[force])]))
    np.testing.assert_array_equal(g.force_points, g.targets[lat.n_panels:])
    np.testing.assert_array_equal(g.force_vel, g.seg_vel[force])
    col = np.repeat(np.arange(len(g.offsets) - 1), np.diff(g.offsets))
    np.testing.assert_array_equal(g.target_surface,
                                  np.concatenate([col, g.seg_surface[force]]))
    assert g.shapes == lat.shapes == ((3, 6), (2, 3))


@pytest.mark.parametrize("opts", [
    {"numerics": UVLMNumerics(bound=DirectSolve(lu_refinement=0))},
    {"numerics": UVLMNumerics(bound=DirectSolve(aic_reuse_tol=5e-3, lu_refinement=0),
                              reuse=StepReuse(far_wake_tol=5e-3))}])
def test_repeated_subiteration_equals_first_solve(opts):
    """A sub-iteration on the step's own (bent) lattice — rigid fit (identity), cached LU,
    bound velocity matrix, reused far wake — gives the loads of the step's first solve (new
    LU, bound rings summed directly) to 1e-12 of their largest value: the fast paths change
    how the same
    sums are formed, not the sums."""
    lat = _two_surfaces()
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.08]), wake_rows=8, **opts)
    s.initialise(mode="impulsive")
    for _ in range(4):
        s.step()
    verts = np.concatenate([x.vertices.reshape(-1, 3) for x in lat.surfaces])
    verts[:, 2] += 0.02 * verts[:, 1] ** 2                    # 8 cm at the wing tips
    layout_ = [(x.name, x.vertices.shape[:2]) for x in lat.surfaces]
    s.advance()
    n = s.system.factorisations
    first = s.solve(Lattice.from_stacked(layout_, verts))
    assert s.system.factorisations == n + 1
    again = s.solve(Lattice.from_stacked(layout_, verts))
    assert s.system.factorisations == n + 1                   # the reuse path
    for a, b in ((again.gamma, first.gamma), (again.segment_force, first.segment_force),
                 (again.panel_force, first.panel_force)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_nan_background_at_force_point_named_in_subiteration():
    """A background flow that is NaN at one force point in a sub-iteration names the
    bound-segment midpoint by surface and panel, and the point."""
    lat = _two_surfaces()
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.08]), wake_rows=4)
    s.initialise(mode="impulsive")
    s.step()
    p = lat.geometry.force_points[7]
    good = uniform_flow([1.0, 0.0, 0.08])

    def flow(x, t):
        v = good(x, t)
        v[np.all(x == p, axis=1)] = np.nan
        return v

    s.background._f = flow
    with pytest.raises(ValueError, match=r"not finite at a bound-segment midpoint of surface "
                                         r"'wing' panel .* point \["):
        s.solve(lat)


def test_overlapping_controls_still_rejected():
    """Two deflected strips on one surface overlap exactly when their column ranges share a
    column (every strip reaches the trailing edge): columns 0-3 and 3-6 raise, the adjacent
    strips 0-3 and 4-6 deflect."""
    lat = Lattice([rectangular_wing(4.0, 1.0, 3, 6)])
    a = FlapStrip("a", "wing", 1, (0, 3))
    b = FlapStrip("b", "wing", 2, (3, 6))
    c = FlapStrip("c", "wing", 2, (4, 6))
    with pytest.raises(ValueError, match="control 'b' overlaps another deflected control"):
        apply_controls(lat, [a, b], {"a": 0.1, "b": (0.1, 0.5)})
    out = apply_controls(lat, [a, c], {"a": 0.1, "c": -0.1})
    assert out.surfaces[0].vertices[-1, 0, 2] < 0 < out.surfaces[0].vertices[-1, 6, 2]


def test_refined_glue_kernels_equal_numpy():
    """The numba glue of a refined solve equals the NumPy expressions it replaces: the
    right-hand side −(v_bg − v_body + v_far + v_near)·n and the known force-point velocities
    scattered to their segments; the rigid reference (centred vertices, radii, extent, probe
    distances); the anchored bound velocity R v₀ + M w (w coordinate-major) — to 1e-12."""
    from gustenv.aero import _fastpath
    rng = np.random.default_rng(9)
    nc, nf, ns = 7, 11, 20
    vb, vfar, vnear = (rng.standard_normal((nc + nf, 3)) for _ in range(3))
    cvel, normals = rng.standard_normal((nc, 3)), rng.standard_normal((nc, 3))
    fvel = rng.standard_normal((nf, 3))
    seg = rng.permutation(ns)[:nf].astype(np.int64)
    vbound = rng.standard_normal((nf, 3))
    rhs, v_all = np.empty(nc), np.full((ns, 3), np.nan)
    _fastpath.known_rhs(vb, vfar, vnear, cvel, normals, rhs)
    _fastpath.force_velocity(vb, vfar, vnear, vbound, fvel, seg, nc, v_all)
    tot = vb + vfar + vnear
    np.testing.assert_allclose(rhs, -np.einsum("ij,ij->i", tot[:nc] - cvel, normals),
                               rtol=0, atol=1e-12)
    ref = np.zeros((ns, 3))
    ref[seg] = tot[nc:] - fvel + vbound
    np.testing.assert_allclose(v_all, ref, rtol=0, atol=1e-12)
    verts = rng.standard_normal((30, 3)) + [100.0, -5.0, 3.0]
    probe = np.array([0, 7, 29], dtype=np.int64)
    y, r, extent, d = _fastpath.rigid_reference(verts, probe)
    yc = verts - verts.mean(axis=0)
    np.testing.assert_allclose(y, yc, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r, np.linalg.norm(yc, axis=1), rtol=0, atol=1e-12)
    assert extent == pytest.approx(np.abs(yc).max(), abs=1e-12)
    np.testing.assert_allclose(d, np.linalg.norm(verts[probe][:, None] - verts[probe][None],
                                                 axis=2), rtol=0, atol=1e-12)
    v0, w = rng.standard_normal((nf, 3)), rng.standard_normal(3 * nf).astype(np.float32)
    rot, m = kabsch_rotation(rng.standard_normal((3, 3))), rng.standard_normal((3, 3))
    out = np.empty((nf, 3))
    _fastpath.rotated_sum(v0, rot, w, m, out)
    np.testing.assert_allclose(out, v0 @ rot.T + w.astype(float).reshape(3, -1).T @ m.T,
                               rtol=0, atol=1e-12)
