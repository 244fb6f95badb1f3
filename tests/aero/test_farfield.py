"""The far-wake evaluator (:mod:`gustenv.aero.farfield`) against the segment-by-segment
NumPy reference:
exact rows in double precision to round-off, float32 to single-precision round-off, merged
rows exact for a steady (straight, row-invariant) wake and second order in the opening θ
otherwise, and the UVLM option on a wing-and-tail flight against the exact solve."""

import numpy as np
import pytest

from gustenv.aero import UVLM, Lattice
from gustenv.aero._reference import (far_wake_segments, segment_gamma,
                                     segments_velocity_reference, wake_segments)
from gustenv.aero.farfield import far_wake_velocity, pack_far_wake, pack_near_row
from gustenv.aero.wake import Wake

from aero_helpers import rectangular_wing, uniform_flow


def _wavy_wake(rng, k, n, x0=1.0, z0=0.0, dx=0.25, span=8.0):
    """A wake of k rows behind a wing of span ``span``: rows dx apart from x0, heaving and
    circulation varying row to row (a shed history), warped by 2 cm noise."""
    w = Wake("w", n, None)
    x = x0 + dx * np.arange(k + 1)
    y = np.linspace(-span / 2, span / 2, n + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    Z = z0 + 0.1 * np.sin(0.8 * X) + 0.02 * rng.standard_normal(X.shape)
    w.vertices = np.stack([X, Y, Z], axis=-1)
    elliptic = np.sqrt(1.0 - np.linspace(-0.95, 0.95, n) ** 2)
    w.gamma = elliptic[None] * (1.0 + 0.3 * np.sin(0.5 * np.arange(k))[:, None])
    return w


def _targets(rng, nt, span=8.0):
    """Points on a wing of chord 1 ahead of x = 1 (collocation-like), labelled by half."""
    p = np.stack([rng.uniform(0.0, 0.9, nt), rng.uniform(-span / 2, span / 2, nt),
                  rng.uniform(-0.05, 0.05, nt)], axis=1)
    return p, (p[:, 1] > 0).astype(np.int64)


def _exact(targets, wakes, core=1e-6, rc=0.0):
    return segments_velocity_reference(targets, *far_wake_segments(wakes), core, rc=rc)


@pytest.mark.parametrize("rc", [0.0, 0.3])
def test_exact_rows_in_double_equal_the_segment_kernel(rc):
    """θ = 0, double precision: the same sum of Biot–Savart segments as the NumPy reference on
    the far part of the wakes (rows >= 1), so equal to round-off
    (1e-12 relative), with the hard core and with a 0.3 m Vatistas core; wakes of
    different sizes and one of a single row (its far part is the closing segment alone),
    targets far from the origin of G (a kilometre flown)."""
    rng = np.random.default_rng(3)
    wakes = [_wavy_wake(rng, 12, 10), _wavy_wake(rng, 5, 4, x0=1.5, z0=0.4, span=3.0),
             _wavy_wake(rng, 1, 3, x0=1.2, z0=-0.3, span=2.0)]
    t, lab = _targets(rng, 53)
    shift = np.array([1000.0, 0.0, 30.0])
    for w in wakes:
        w.vertices = w.vertices + shift
    ref = _exact(t + shift, wakes, rc=rc)
    v = far_wake_velocity(t + shift, lab, pack_far_wake(wakes), core=1e-6, rc=rc)
    np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_single_precision_within_float32_round_off():
    """float32 segments summed in double: within 1e-5 of the largest velocity (float32
    epsilon 6e-8 times ~10³ segments, partly cancelling), however far from the origin the
    aircraft is (relative vectors formed in double)."""
    rng = np.random.default_rng(4)
    wakes = [_wavy_wake(rng, 20, 16)]
    t, lab = _targets(rng, 70)
    shift = np.array([5000.0, -300.0, 100.0])
    wakes[0].vertices = wakes[0].vertices + shift
    ref = _exact(t + shift, wakes)
    v = far_wake_velocity(t + shift, lab, pack_far_wake(wakes), core=1e-6, precision="single")
    err = np.abs(v - ref).max() / np.abs(ref).max()
    assert 0.0 < err < 1e-5


def test_merged_rows_are_exact_for_a_steady_wake():
    """A steady wake (straight rows, the same circulation in every row) has no shed
    vorticity and straight, uniform trailing vortices: merging rows changes nothing, so any
    θ gives the exact velocity (1e-12) while evaluating fewer rows."""
    rng = np.random.default_rng(5)
    w = _wavy_wake(rng, 20, 12)
    w.vertices[..., 2] = 0.0
    w.gamma = np.repeat(w.gamma[:1], 20, axis=0)
    t, lab = _targets(rng, 40)
    ref = _exact(t, [w])
    v = far_wake_velocity(t, lab, pack_far_wake([w]), core=1e-6, opening=1.0)
    np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_merged_rows_error_is_second_order_in_the_opening():
    """A wavy wake with a strong shed history (circulation swinging ±30 % every ~6 rows):
    merging is a far-field expansion whose first neglected term (the run's quadrupole) is
    O((L/d)²), so the error falls at least as fast as θ² from θ = 0.5 (err(θ) ≤ err(0.5)
    (θ / 0.5)²; measured 2.6e-3, 6.1e-4, 1.0e-3 × θ² of the largest velocity at θ = 0.5,
    0.25, 0.125 — the runs are chosen discretely), and θ = 0.25 stays within 5e-3 of the
    largest velocity (measured 1.6e-3)."""
    rng = np.random.default_rng(6)
    w = _wavy_wake(rng, 40, 16)
    t, lab = _targets(rng, 96)
    ref = _exact(t, [w])
    pack = pack_far_wake([w])
    err = {th: np.abs(far_wake_velocity(t, lab, pack, core=1e-6, opening=th) - ref).max()
           for th in (0.125, 0.25, 0.5)}
    vmax = np.abs(ref).max()
    assert err[0.25] < 5e-3 * vmax
    for th in (0.125, 0.25):
        assert 0.0 < err[th] <= err[0.5] * (th / 0.5) ** 2


def test_bad_options_are_named():
    """Invalid opening/precision: ValueError naming the option and the valid range."""
    rng = np.random.default_rng(7)
    pack = pack_far_wake([_wavy_wake(rng, 3, 2)])
    t = np.zeros((2, 3))
    with pytest.raises(ValueError, match="opening must be finite and >= 0"):
        far_wake_velocity(t, np.zeros(2, int), pack, core=1e-6, opening=-0.1)
    with pytest.raises(ValueError, match="precision must be one of"):
        far_wake_velocity(t, np.zeros(2, int), pack, core=1e-6, precision="half")
    lat = Lattice([rectangular_wing(4.0, 1.0, 2, 4)])
    from gustenv.aero import FarField
    with pytest.raises(ValueError, match="opening"):
        FarField(opening=np.nan)
    with pytest.raises(ValueError, match="precision"):
        FarField(precision="float16")


def _wing_and_tail(**kw):
    lat = Lattice([rectangular_wing(8.0, 1.0, 4, 8),
                   rectangular_wing(3.0, 0.5, 2, 4, name="tail", x0=4.0, z0=0.5)])
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.1]), wake_rows=24, **kw)
    s.initialise(mode="impulsive")
    for _ in range(30):
        res = s.step()
    return res


def test_uvlm_far_wake_options_against_the_exact_solve():
    """A wing and a tail 3 m behind it, 30 steps from an impulsive start: the far wake in
    float32 with rows merged at θ = 0.25 changes the surfaces' loads by less than 1e-4 of
    their largest value (the far wake acts through the right-hand side and the force
    points only)."""
    exact = _wing_and_tail()
    from gustenv.aero import FarField, UVLMNumerics
    fast = _wing_and_tail(numerics=UVLMNumerics(far_field=FarField(0.25, "single")))
    for name in ("wing", "tail"):
        fe, _ = exact.station_loads(name)
        ff, _ = fast.station_loads(name)
        assert 0.0 < np.abs(ff - fe).max() <= 1e-4 * np.abs(fe).max()


def test_lattice_packing_with_the_wake_equals_the_grid_kernels():
    """:func:`pack_lattice` (the bound rings, closed on the trailing-edge ring line) plus the
    first wake row and :func:`pack_far_wake`, at θ = 0 in double precision, equal the bound
    segments plus the whole wake's segments summed one by one (the NumPy reference) to
    round-off at the collocation and force points of a wing and tail after 6 steps (a wake
    with a shed history), and with no wake rows yet (an impulsive start: the bound rings
    alone)."""
    from gustenv.aero.farfield import pack_lattice
    lat = Lattice([rectangular_wing(8.0, 1.0, 4, 8),
                   rectangular_wing(3.0, 0.5, 2, 4, name="tail", x0=4.0, z0=0.5)])
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.1]), wake_rows=24)
    res = s.initialise(mode="impulsive")
    g = lat.geometry
    targets = np.ascontiguousarray(g.targets)
    for step in range(7):
        if step:
            res = s.step()
        gam = res.gamma
        ref = segments_velocity_reference(targets, g.seg_a, g.seg_b,
                                          segment_gamma(g.ring_p, g.ring_m, gam), 1e-6)
        ref = segments_velocity_reference(targets, *wake_segments(s.wakes), 1e-6, out=ref)
        v = far_wake_velocity(targets, g.target_surface, pack_near_row(s.wakes), core=1e-6)
        v = far_wake_velocity(targets, g.target_surface, pack_far_wake(s.wakes), core=1e-6,
                              out=v)
        v = far_wake_velocity(targets, g.target_surface, pack_lattice(g, gam), core=1e-6,
                              out=v)
        np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
