"""Biot–Savart kernels against the NumPy reference and against closed-form results."""

import numpy as np

from gustenv.aero._reference import (ring_aic_reference, ring_velocity_reference,
                                     segment_velocity_reference, segments_velocity_reference)
from gustenv.aero.circulation import normalwash
from gustenv.aero.farfield import far_wake_velocity, pack_ring_grids


def _cm(x):
    """Coordinate-major (3, n) layout of the kernels' sources."""
    return np.ascontiguousarray(np.asarray(x).T)


def _random_grid(rng, m, n):
    base = np.stack(np.meshgrid(np.arange(m + 1.0), np.arange(n + 1.0), indexing="ij"), -1)
    P = np.concatenate([base, np.zeros((m + 1, n + 1, 1))], axis=-1)
    return P + 0.2 * rng.standard_normal(P.shape)


def _rings(P):
    m, n = P.shape[0] - 1, P.shape[1] - 1
    return np.stack([P[:-1, :-1], P[:-1, 1:], P[1:, 1:], P[1:, :-1]], axis=2).reshape(m * n, 4, 3)


def _grid_velocity(targets, P, gamma, rc=0.0):
    """Velocity of the rings of the vertex grid P (M+1, N+1, 3) with circulations gamma
    (M, N) through the production evaluator: the grid behind an unevaluated zero row
    (:func:`~gustenv.aero.farfield.pack_ring_grids`), θ = 0, double precision."""
    pack = pack_ring_grids([np.concatenate([P[:1], P])],
                           [np.concatenate([np.zeros((1, P.shape[1] - 1)), gamma])])
    return far_wake_velocity(targets, np.zeros(len(targets), np.int64), pack, core=1e-6, rc=rc)


def _segment_velocity(targets, a, b, gamma, rc=0.0):
    """Velocity of the one segment a → b of circulation gamma through the production
    evaluator: a one-ring grid of zero chord (its chordwise sides have no length, so they
    induce nothing) continued by its own circulation, so only its leading side a → b is
    evaluated."""
    P = np.array([[a, b]] * 3, dtype=float)
    pack = pack_ring_grids([P], [np.array([[0.0], [gamma]])], [np.array([gamma])])
    return far_wake_velocity(targets, np.zeros(len(targets), np.int64), pack, core=1e-6, rc=rc)


def test_straight_segment_matches_infinite_line():
    """A segment 2e4 long, seen from its middle at h = 0.3, induces Γ/(2πh) times the
    finite-length factor (Biot–Savart, Katz & Plotkin 2001 eq. 2.72) perpendicular to it, to
    1e-12 relative: the law is evaluated without the cancellation of ``|r1||r2| + r1·r2``
    beside a long segment (that form alone loses ~4e-8 here)."""
    out = _segment_velocity(np.array([[0.3, 0.0, 0.0]]), [0.0, -1e4, 0.0], [0.0, 1e4, 0.0], 2.0)
    expected = 2.0 / (2 * np.pi * 0.3) / np.sqrt(1 + (0.3 / 1e4) ** 2)
    np.testing.assert_allclose(out[0], [0.0, 0.0, -expected], rtol=1e-12, atol=1e-14)


def test_square_ring_centre_velocity():
    """A square ring of side s induces 2√2 Γ/(π s) at its centre, along its axis."""
    s = 0.7
    P = np.array([[[0, 0, 0], [0, s, 0]], [[s, 0, 0], [s, s, 0]]], dtype=float)
    out = _grid_velocity(np.array([[s / 2, s / 2, 0.0]]), P, np.array([[1.5]]))
    np.testing.assert_allclose(out[0], [0, 0, -2 * np.sqrt(2) * 1.5 / (np.pi * s)], rtol=1e-12)


def test_kernel_velocity_matches_reference_rings():
    """Shared-segment grid evaluation = ring-by-ring NumPy reference on a random warped 3×4
    grid (1e-12)."""
    rng = np.random.default_rng(1)
    P = _random_grid(rng, 3, 4)
    gamma = rng.standard_normal(12)
    targets = rng.uniform(-1, 5, (50, 3))
    out = _grid_velocity(targets, P, gamma.reshape(3, 4))
    ref = ring_velocity_reference(targets, _rings(P), gamma, 1e-6)
    np.testing.assert_allclose(out, ref, rtol=1e-11, atol=1e-12)


def test_kernel_aic_matches_reference():
    """The AIC (normal component of the blocked ring-velocity kernel) = NumPy reference AIC
    on a random warped 2×3 grid, and it reports no crossing for points off the lattice
    (1e-12)."""
    rng = np.random.default_rng(2)
    P = _random_grid(rng, 2, 3)
    targets = rng.uniform(-1, 4, (20, 3))
    normals = rng.standard_normal((20, 3))
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    aic, hit = normalwash(targets, normals, _cm(P.reshape(-1, 3)), *_one_grid(2, 3), 1e-6,
                          0.0)
    assert hit == -1
    np.testing.assert_allclose(aic, ring_aic_reference(targets, normals, _rings(P), 1e-6),
                               rtol=1e-11, atol=1e-12)


def _one_grid(m, n):
    """Layout (vert_off, rows, cols, ring_off) of one m × n ring grid for the blocked kernels
    (read-only and writable as a lattice passes them: the same compiled kernel)."""
    lay = [np.zeros(1, np.int64), np.array([m]), np.array([n])]
    for a in lay:
        a.setflags(write=False)
    return (*lay, np.zeros(1, np.int64))


def test_core_cutoff_and_crossing_flag():
    """Inside the core a segment induces nothing (its own midpoint: no self-induction); the AIC
    kernel flags a target lying on a segment, and not one on its extension line."""
    a = np.array([0.0, 0.0, 0.0])
    b = np.array([1.0, 0.0, 0.0])
    on = np.array([[0.5, 0.0, 0.0], [0.5, 1e-8, 0.0], [3.0, 0.0, 0.0]])
    assert np.all(_segment_velocity(on, a, b, 1.0) == 0.0)
    assert np.all(segment_velocity_reference(on, a, b, 1.0, 1e-6) == 0.0)
    P = _cm(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]))     # one ring
    n = np.array([[0.0, 0.0, 1.0]])
    assert normalwash(on[:1], n, P, *_one_grid(1, 1), 1e-6, 0.0)[1] == 0
    assert normalwash(on[2:], n, P, *_one_grid(1, 1), 1e-6, 0.0)[1] == -1


def test_ring_grid_kernel_matches_segments_and_reference():
    """The wake packed as ring grids — first row (``pack_near_row``) plus the rest
    (``pack_far_wake``), evaluated by the far-field kernel exactly — equals the
    segment-by-segment and the ring-by-ring NumPy references on two random warped wakes
    (1e-11)."""
    from gustenv.aero._reference import wake_segments
    from gustenv.aero.farfield import far_wake_velocity, pack_far_wake, pack_near_row
    from gustenv.aero.wake import Wake

    rng = np.random.default_rng(4)
    wakes = []
    for k, n in ((5, 3), (1, 2)):
        w = Wake("w", n, None)
        w.vertices = _random_grid(rng, k, n)
        w.gamma = rng.standard_normal((k, n))
        wakes.append(w)
    targets = rng.uniform(-1, 6, (40, 3))
    lab = np.zeros(40, dtype=np.int64)
    grid = far_wake_velocity(targets, lab, pack_near_row(wakes), core=1e-6)
    far_wake_velocity(targets, lab, pack_far_wake(wakes), core=1e-6, out=grid)
    seg = segments_velocity_reference(targets, *wake_segments(wakes), 1e-6)
    ref = sum(ring_velocity_reference(targets, _rings(w.vertices), w.gamma.reshape(-1), 1e-6)
              for w in wakes)
    np.testing.assert_allclose(grid, seg, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(grid, ref, rtol=1e-11, atol=1e-12)


def test_smooth_core_vatistas_profile_and_reference():
    """Smooth core r_c = 0.1 m: a segment 2e4 long induces Γ h / (2π sqrt(h⁴ + r_c⁴)) at
    h = 0.05, 0.1, 0.3 m from its middle (Vatistas 1991, n = 2; 1e-8), and the ring-grid
    evaluation equals the NumPy references with the same core on a random wake (1e-11)."""
    from gustenv.aero._reference import wake_segments
    from gustenv.aero.farfield import far_wake_velocity, pack_far_wake, pack_near_row
    from gustenv.aero.wake import Wake

    rc = 0.1
    h = np.array([0.05, 0.1, 0.3])
    pts = np.stack([h, 0 * h, 0 * h], axis=1)
    v = _segment_velocity(pts, [0.0, -1e4, 0.0], [0.0, 1e4, 0.0], 2.0, rc=rc)
    np.testing.assert_allclose(-v[:, 2], 2.0 * h / (2 * np.pi * np.sqrt(h**4 + rc**4)),
                               rtol=1e-8)
    rng = np.random.default_rng(6)
    w = Wake("w", 3, None)
    w.vertices = _random_grid(rng, 4, 3)
    w.gamma = rng.standard_normal((4, 3))
    targets = rng.uniform(-1, 5, (30, 3))
    ref = ring_velocity_reference(targets, _rings(w.vertices), w.gamma.reshape(-1), 1e-6, rc)
    lab = np.zeros(30, dtype=np.int64)
    grid = far_wake_velocity(targets, lab, pack_near_row([w]), core=1e-6, rc=rc)
    far_wake_velocity(targets, lab, pack_far_wake([w]), core=1e-6, rc=rc, out=grid)
    np.testing.assert_allclose(grid, ref, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(segments_velocity_reference(targets, *wake_segments([w]), 1e-6,
                                                           rc=rc), ref, rtol=1e-11, atol=1e-12)
