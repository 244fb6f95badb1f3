"""Identities of the UVLM: docs/verification.md item 16 (steady limit, Galilean invariance, frame
rotation), plus load bookkeeping (station lumping conserves totals)."""

import numpy as np

from gustenv.aero import UVLM, Lattice, SurfaceGrid

from aero_helpers import rectangular_wing, uniform_flow


def _pitched_wing(alpha=0.05, m=4, n=8, span=4.0):
    w = rectangular_wing(span, 1.0, m, n)
    c, s = np.cos(alpha), np.sin(alpha)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])     # nose up about y
    return Lattice([SurfaceGrid("wing", w.vertices @ rot.T)])


def test_impulsive_start_converges_to_steady_vlm():
    """docs/verification.md item 16: a long impulsive start converges to the steady VLM with the
    same (straight, 40-row) wake: force within 2e-4 relative (measured 2.7e-7 after 100
    steps, 4e-13 after 200)."""
    lat = _pitched_wing()
    rows, dt = 40, 0.25
    solver = UVLM(lat, dt=dt, background=uniform_flow([1.0, 0, 0]), wake_rows=rows)
    steady = solver.steady(wake_length=rows * dt * 1.0)
    solver.initialise(mode="impulsive")
    for _ in range(200):
        res = solver.step()
    np.testing.assert_allclose(res.force, steady.force, rtol=0,
                               atol=2e-4 * np.linalg.norm(steady.force))
    np.testing.assert_allclose(res.gamma, steady.gamma, rtol=2e-4)


def test_galilean_invariance():
    """docs/verification.md item 16: a wing moving at −U through still air equals a fixed wing in a
    U stream, step by step from an impulsive start (1e-10 relative)."""
    lat = _pitched_wing()
    dt, u = 0.25, np.array([1.0, 0.0, 0.3])
    fixed = UVLM(lat, dt=dt, background=uniform_flow(u), wake_rows=15)
    moving = UVLM(lat, dt=dt, background=None, wake_rows=15)

    def moved(t):
        return Lattice([SurfaceGrid("wing", s.vertices - u * t,
                                    np.broadcast_to(-u, s.vertices.shape))
                        for s in lat.surfaces])

    ra = fixed.initialise(mode="impulsive")
    rb = moving.initialise(moved(0.0), mode="impulsive")
    for n in range(1, 25):
        scale = np.linalg.norm(ra.force)
        np.testing.assert_allclose(rb.force, ra.force, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(rb.gamma, ra.gamma, rtol=1e-10, atol=1e-12)
        ra = fixed.step()
        rb = moving.step(moved(n * dt))


def test_frame_rotation():
    """docs/verification.md item 16: rotating the lattice and the flow by R rotates every force by R
    (steady and unsteady, 1e-10 relative); moments about rotated points rotate too."""
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    rot = q * np.sign(np.linalg.det(q))
    lat = Lattice([_pitched_wing().surfaces[0],
                   rectangular_wing(1.5, 0.5, 2, 4, name="tail", x0=3.0, z0=0.4)])
    u = np.array([1.0, 0.1, 0.05])
    a = UVLM(lat, dt=0.2, background=uniform_flow(u), wake_rows=10)
    b = UVLM(lat.transformed(rot, [1.0, -2.0, 0.5]), dt=0.2, background=uniform_flow(rot @ u),
             wake_rows=10)
    ra, rb = a.steady(), b.steady()
    scale = np.linalg.norm(ra.force)
    np.testing.assert_allclose(rb.force, rot @ ra.force, atol=1e-10 * scale, rtol=0)
    ra, rb = a.initialise(mode="impulsive"), b.initialise(mode="impulsive")
    for _ in range(6):
        ra, rb = a.step(), b.step()
    np.testing.assert_allclose(rb.panel_force, ra.panel_force @ rot.T, atol=1e-10 * scale, rtol=0)
    p = np.array([0.3, 0.2, -0.1])
    np.testing.assert_allclose(rb.moment(rot @ p + [1.0, -2.0, 0.5]), rot @ ra.moment(p),
                               atol=1e-10 * scale * 4, rtol=0)


def test_station_loads_conserve_totals_and_panels_sum_to_total():
    """Lumping per spanwise station conserves the total force and the moment about any point
    exactly (1e-12), and the per-panel forces sum to the per-segment total: load mapping to
    beam nodes must not create or lose load."""
    lat = _pitched_wing()
    solver = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.2, 0.1]), wake_rows=8)
    solver.initialise(mode="impulsive")
    res = solver.step()
    f, mom = res.station_loads("wing")
    ref = 0.5 * (lat.surfaces[0].vertices[0] + lat.surfaces[0].vertices[-1])
    scale = np.linalg.norm(res.force)
    np.testing.assert_allclose(f.sum(axis=0), res.force, atol=1e-12 * scale)
    o = np.array([0.7, -0.4, 0.2])
    total_m = mom.sum(axis=0) + np.cross(ref - o, f).sum(axis=0)
    np.testing.assert_allclose(total_m, res.moment(o), atol=1e-12 * scale * 10)
    np.testing.assert_allclose(res.segment_force.sum(axis=0) + res.panel_force_unsteady.sum(axis=0),
                               res.force, atol=1e-12 * scale)
    assert res.surface_panel_forces("wing").shape == (4, 8, 3)


def test_steady_initialisation_stays_steady():
    """A steady start (SHARPy-style straight wake of wake_rows rows of length U Δt) in a
    uniform stream is a fixed point of the time stepping: forces unchanged after 30 steps
    (1e-10 relative, past a full wake truncation cycle) and Γ̇ = 0."""
    lat = _pitched_wing()
    solver = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.02]), wake_rows=20)
    r0 = solver.initialise(mode="steady")
    for _ in range(30):
        res = solver.step()
    scale = np.linalg.norm(r0.force)
    np.testing.assert_allclose(res.force, r0.force, rtol=0, atol=1e-10 * scale)
    assert np.abs(res.gamma_dot).max() <= 1e-10 * np.abs(r0.gamma).max() / 0.25
