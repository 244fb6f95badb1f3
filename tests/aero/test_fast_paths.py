"""The fast paths of the solver against their slow, obviously-correct references: the
blocked grid kernels (AIC, velocity matrix), the numba lattice geometry,
control deflection and load kernels, LU refinement (exact to round-off), and the two
explicit approximations (far-wake reuse, AIC reuse for a deforming lattice) with their
measured errors."""

import numpy as np
import pytest

from gustenv.aero import UVLM, FlapStrip, Lattice, SurfaceGrid, _geometry, _kernels
from gustenv.aero.numerics import DirectSolve, StepReuse, UVLMNumerics
from gustenv.aero._reference import (compute_loads_reference, ring_aic_reference,
                                     ring_velocity_reference, segment_gamma,
                                     segments_velocity_reference, station_loads_reference)
from gustenv.aero.circulation import normalwash
from gustenv.aero.control import deflect_reference
from gustenv.aero.forces import compute_loads
from gustenv.aero.lattice import _ring_grid, cross, grid_segments

from aero_helpers import rectangular_wing, uniform_flow


def _random_grid(rng, m, n, z=0.0):
    base = np.stack(np.meshgrid(np.arange(m + 1.0), np.arange(n + 1.0), indexing="ij"), -1)
    P = np.concatenate([base, np.full((m + 1, n + 1, 1), z)], axis=-1)
    return P + 0.2 * rng.standard_normal(P.shape)


def _rings(P):
    m, n = P.shape[0] - 1, P.shape[1] - 1
    return np.stack([P[:-1, :-1], P[:-1, 1:], P[1:, 1:], P[1:, :-1]], axis=2).reshape(m * n, 4, 3)


def _packed(grids):
    verts = np.ascontiguousarray(np.concatenate([P.reshape(-1, 3) for P in grids]).T)
    sizes = [P.shape[0] * P.shape[1] for P in grids]
    off = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    rows = np.array([P.shape[0] - 1 for P in grids], dtype=np.int64)
    cols = np.array([P.shape[1] - 1 for P in grids], dtype=np.int64)
    return verts, off, rows, cols


def test_grid_kernels_match_reference():
    """The blocked grid kernel equals the ring-by-ring NumPy reference on two packed random
    warped grids (Katz & Plotkin 2001, eq. 10.115, in ``_reference``): the AIC (1e-11), the
    velocity matrix per unit ring circulation (15 targets: one padded block; 40: two full
    blocks and a partial one; hard and 0.05 m smooth core, 1e-11); a target on a bound
    segment is reported as a crossing, with its index."""
    rng = np.random.default_rng(12)
    grids = [_random_grid(rng, 2, 3), _random_grid(rng, 3, 2, z=2.0)]
    verts, off, rows, cols = _packed(grids)
    ring_off = np.array([0, 6], dtype=np.int64)
    rings = np.concatenate([_rings(P) for P in grids])
    t = rng.uniform(-1, 4, (15, 3))
    nrm = rng.standard_normal((15, 3))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    aic, hit = normalwash(t, nrm, verts, off, rows, cols, ring_off, 1e-6, 0.0)
    assert hit == -1
    np.testing.assert_allclose(aic, ring_aic_reference(t, nrm, rings, 1e-6), rtol=1e-11,
                               atol=1e-12)
    for nt, rc in ((15, 0.0), (40, 0.0), (40, 0.05)):
        tt = rng.uniform(-1, 4, (nt, 3))
        vel = np.empty((12, 3, nt))                          # (ring, component, target)
        _kernels.grid_ring_velocity_blocked(tt, verts, off, rows, cols, ring_off, 1e-6,
                                            rc ** 4, vel)
        for r in range(12):
            g = np.zeros(12)
            g[r] = 1.0
            np.testing.assert_allclose(vel[r].T, ring_velocity_reference(tt, rings, g, 1e-6,
                                                                         rc),
                                       rtol=1e-11, atol=1e-12)
    on = 0.5 * (grids[1][1, 0] + grids[1][1, 1])[None]
    two = np.concatenate([t[:3], on])                       # the crossing is target 3
    assert normalwash(two, np.concatenate([nrm[:3], nrm[:1]]), verts, off, rows, cols,
                      ring_off, 1e-6, 0.0)[1] == 3


def _geometry_reference(lat):
    """The per-surface NumPy construction of colloc, normals, areas, rings, segments."""
    out = {k: [] for k in ("colloc", "normals", "area", "centroid", "colloc_vel", "seg_a",
                           "seg_b", "seg_vel")}
    for s in lat.surfaces:
        P, V = s.vertices, s.velocities
        R, RV = _ring_grid(P), _ring_grid(V)
        C = 0.5 * (0.25 * (P[:-1, :-1] + P[:-1, 1:]) + 0.75 * (P[1:, :-1] + P[1:, 1:]))
        CV = 0.5 * (0.25 * (V[:-1, :-1] + V[:-1, 1:]) + 0.75 * (V[1:, :-1] + V[1:, 1:]))
        nrm = cross(P[1:, 1:] - P[:-1, :-1], P[:-1, 1:] - P[1:, :-1])
        ar = 0.5 * np.linalg.norm(nrm, axis=-1)
        out["colloc"].append(C.reshape(-1, 3))
        out["colloc_vel"].append(CV.reshape(-1, 3))
        out["normals"].append((nrm / (2 * ar[..., None])).reshape(-1, 3))
        out["area"].append(ar.reshape(-1))
        out["centroid"].append((0.25 * (R[:-1, :-1] + R[:-1, 1:] + R[1:, 1:] + R[1:, :-1])
                                ).reshape(-1, 3))
        ia, ib, *_ = grid_segments(s.m, s.n)
        out["seg_a"].append(R.reshape(-1, 3)[ia])
        out["seg_b"].append(R.reshape(-1, 3)[ib])
        out["seg_vel"].append(0.5 * (RV.reshape(-1, 3)[ia] + RV.reshape(-1, 3)[ib]))
    return {k: np.concatenate(v) for k, v in out.items()}


def _two_surfaces(rng):
    a = SurfaceGrid("a", _random_grid(rng, 3, 4), rng.standard_normal((4, 5, 3)))
    b = SurfaceGrid("b", _random_grid(rng, 2, 3, z=3.0), rng.standard_normal((3, 4, 3)))
    return Lattice([a, b])


def test_geometry_kernel_matches_numpy_construction():
    """The numba ring geometry of a two-surface random lattice equals the per-surface NumPy
    construction (quarter-chord rule, Katz & Plotkin 2001 §12.3) to 1e-14."""
    lat = _two_surfaces(np.random.default_rng(13))
    g = lat.geometry
    ref = _geometry_reference(lat)
    for k, v in ref.items():
        np.testing.assert_allclose(getattr(g, k), v, rtol=1e-14, atol=1e-14, err_msg=k)
    for k, s in enumerate(lat.surfaces):
        np.testing.assert_allclose(g.rings[k], _ring_grid(s.vertices), rtol=1e-14, atol=1e-14)


def test_deflect_kernel_matches_numpy_reference():
    """The in-place deflection kernel equals the NumPy Rodrigues version (1e-13) for a hinge
    inside the chord and for an all-moving strip, with a deflection rate."""
    rng = np.random.default_rng(14)
    for h, r0, j0, j1 in ((1, 2, 1, 3), (2, 0, 0, 4)):
        P = _random_grid(rng, 3, 4)
        V = rng.standard_normal(P.shape)
        P2, V2 = P.copy(), V.copy()
        _geometry.deflect(P, V, h, r0, j0, j1, 0.3, -1.7)
        deflect_reference(P2, V2, h, r0, j0, j1, 0.3, -1.7)
        np.testing.assert_allclose(P, P2, rtol=0, atol=1e-13)
        np.testing.assert_allclose(V, V2, rtol=0, atol=1e-13)


def test_load_kernels_match_numpy_reference():
    """Joukowski/unsteady loads and the station lumping (numba) equal the NumPy versions on
    a solved unsteady two-surface lattice (1e-12 relative)."""
    lat = Lattice([rectangular_wing(4.0, 1.0, 3, 6),
                   rectangular_wing(1.5, 0.5, 2, 3, name="tail", x0=3.0, z0=0.3)])
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.08]), wake_rows=8)
    s.initialise(mode="impulsive")
    for _ in range(4):
        res = s.step()
    rng = np.random.default_rng(15)
    v = rng.standard_normal((lat.geometry.seg_a.shape[0], 3))
    a = compute_loads(lat, 0.0, res.gamma, res.gamma_dot, v, 1.2)
    b = compute_loads_reference(lat, 0.0, res.gamma, res.gamma_dot, v, 1.2)
    for k in ("segment_force", "segment_point", "panel_force", "panel_force_unsteady"):
        x, y = getattr(a, k), getattr(b, k)
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * np.abs(y).max(), err_msg=k)
    for name, n in (("wing", 6), ("tail", 3)):
        pts = rng.standard_normal((n + 1, 3))
        for p in (None, pts):
            f, m = res.station_loads(name, p)
            f2, m2 = station_loads_reference(res, name, p)
            np.testing.assert_allclose(f, f2, rtol=0, atol=1e-12 * np.abs(f2).max())
            np.testing.assert_allclose(m, m2, rtol=0, atol=1e-12 * np.abs(m2).max())


def _setup(rows=12, **kw):
    lat = Lattice([rectangular_wing(4.0, 1.0, 3, 6),
                   rectangular_wing(1.5, 0.5, 2, 3, name="tail", x0=3.0, z0=0.3)])
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.08]), wake_rows=rows, 
             numerics=UVLMNumerics(**kw))
    s.initialise(mode="impulsive")
    for _ in range(8):
        s.step()
    return lat, s


def _bent(lat, amount):
    """Every surface bent: vertices lifted by amount * (spanwise distance from its centre)²."""
    new = {}
    for surf in lat.surfaces:
        v = surf.vertices.copy()
        v[..., 2] += amount * v[..., 1] ** 2
        new[surf.name] = v
    return lat.with_vertices(new)


def test_force_point_velocity_bound_pass_equals_segment_sum():
    """The bound rings packed as grids (:func:`gustenv.aero.farfield.pack_lattice`, closed
    on the trailing-edge ring line) plus the first wake row give the same force-point
    velocity as the bound segments plus the near-wake grid summed separately (1e-11)."""
    from gustenv.aero.farfield import far_wake_velocity, pack_lattice, pack_near_row
    lat, s = _setup()
    g = lat.geometry
    for k, w in enumerate(s.wakes):
        w.attach(g.rings[k][-1])
    gam = np.random.default_rng(16).standard_normal(lat.n_panels)
    f = ~g.trailing
    mids = 0.5 * (g.seg_a[f] + g.seg_b[f])
    near = pack_near_row(s.wakes)
    ref = far_wake_velocity(mids, g.seg_surface[f], near, core=1e-6)
    segments_velocity_reference(mids, g.seg_a, g.seg_b,
                                segment_gamma(g.ring_p, g.ring_m, gam), 1e-6, out=ref)
    got = far_wake_velocity(mids, g.seg_surface[f], near, core=1e-6)
    far_wake_velocity(mids, g.seg_surface[f], pack_lattice(g, gam), core=1e-6, out=got)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-11 * np.abs(ref).max())


def test_lu_refinement_equals_direct_factorisation():
    """Sub-iterations on lattices bent by up to 2 cm, solved by refining the cached LU, give
    the forces of a solver that factors every geometry (lu_refinement = 0) to 1e-12; at least
    one solve was accepted from refinement."""
    lat, s1 = _setup()
    _, s2 = _setup(bound=DirectSolve(lu_refinement=0))
    for s in (s1, s2):
        s.advance()
    for amount in (0.0, 1e-3, 2e-3, 2e-3 + 1e-6):
        b = _bent(lat, amount)
        r1, r2 = s1.solve(b), s2.solve(b)
        np.testing.assert_allclose(r1.panel_force, r2.panel_force, rtol=0,
                                   atol=1e-12 * np.abs(r2.panel_force).max())
    assert s1.system.refinements >= 1 and s2.system.refinements == 0


def test_far_wake_constant_reuse_bounded_error():
    """Far-wake reuse within a step over a 5 mm (tip) bend, tolerance 1 cm: the step's first
    far-wake velocity kept at the bent targets puts the total force within 1e-3 of the
    exact solve (measured 2.7e-4; 5.3e-4 for 1 cm: linear in the bend, ``|δx| |∇v|``), and
    it is an approximation (error > 0)."""
    lat, exact = _setup(reuse=StepReuse(far_wake_tol=None))
    _, const = _setup(reuse=StepReuse(far_wake_tol=1e-2))
    bent = _bent(lat, 5e-3 / 4.0)                  # 5 mm at the wing tips (y = ±2 m)
    out = {}
    for k, s in (("exact", exact), ("const", const)):
        s.advance()
        s.solve(lat)
        out[k] = s.solve(bent).force
    e_const = np.linalg.norm(out["const"] - out["exact"]) / np.linalg.norm(out["exact"])
    assert 0 < e_const <= 1e-3


def test_positive_aic_reuse_tolerance_bounded_error():
    """aic_reuse_tol = 5 mm: a lattice bent by 2 mm (rigid-fit residual < 5 mm) within the
    step reuses the LU and bound velocity matrix (no assembly), with forces within 1e-4 of
    the exact solve (measured 1.8e-5); a 1 cm bend is re-assembled and exact (1e-12)."""
    lat, exact = _setup()
    _, approx = _setup(bound=DirectSolve(aic_reuse_tol=5e-3, lu_refinement=0))
    for s in (exact, approx):
        s.advance()
        s.solve(lat)
    n = approx.system.assemblies
    small = _bent(lat, 2e-3 / 4.0)
    fe, fa = exact.solve(small).force, approx.solve(small).force
    assert approx.system.assemblies == n
    assert 0 < np.linalg.norm(fa - fe) <= 1e-4 * np.linalg.norm(fe)
    big = _bent(lat, 1e-2 / 4.0)
    fe, fa = exact.solve(big).force, approx.solve(big).force
    assert approx.system.assemblies == n + 1
    np.testing.assert_allclose(fa, fe, rtol=0, atol=1e-12 * np.linalg.norm(fe))


def test_controls_deflect_the_same_with_non_contiguous_grids():
    """deflect_grids on Fortran-ordered grids (NumPy path) equals the kernel path (1e-13)."""
    from gustenv.aero.control import deflect_grids
    rng = np.random.default_rng(17)
    P = _random_grid(rng, 3, 4)
    V = rng.standard_normal(P.shape)
    ctl = [FlapStrip("flap", "w", 1, (1, 3))]
    a = {"w": (P.copy(), V.copy())}
    b = {"w": (np.asfortranarray(P), np.asfortranarray(V))}
    deflect_grids(a, ctl, {"flap": (0.2, 0.5)})
    deflect_grids(b, ctl, {"flap": (0.2, 0.5)})
    np.testing.assert_allclose(a["w"][0], b["w"][0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(a["w"][1], b["w"][1], rtol=0, atol=1e-13)


def test_lattice_from_stacked_equals_surface_by_surface():
    """Lattice.from_stacked gives the same surfaces and geometry as building each SurfaceGrid
    (bit for bit) and names the surface and vertex of a non-finite value, and the surface
    and panel of a degenerate one."""
    lat = _two_surfaces(np.random.default_rng(18))
    layout = [(s.name, s.vertices.shape[:2]) for s in lat.surfaces]
    P = np.concatenate([s.vertices.reshape(-1, 3) for s in lat.surfaces])
    V = np.concatenate([s.velocities.reshape(-1, 3) for s in lat.surfaces])
    fast = Lattice.from_stacked(layout, P, V)
    assert fast.names == lat.names and fast.shapes == lat.shapes
    for a, b in zip(fast.surfaces, lat.surfaces):
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.velocities,
                                                                          b.velocities)
    for k in ("colloc", "normals", "area", "seg_a", "seg_vel", "ring_verts"):
        assert np.array_equal(getattr(fast.geometry, k), getattr(lat.geometry, k)), k
    bad = P.copy()
    bad[20 + 5] = np.nan                      # surface "b" (20 vertices in "a"), row 1, col 1
    with pytest.raises(ValueError, match=r"surface 'b': vertices of vertex \(row 1, column 1\)"):
        Lattice.from_stacked(layout, bad, V)
    flat = P.copy()
    flat[1] = flat[0]                         # collapses panel (0, 0) of "a"
    with pytest.raises(ValueError, match=r"surface 'a': panel \(row 0, column 0\) is degenerate"):
        Lattice.from_stacked(layout, flat)
