"""Shared lattice builders for the aerodynamics tests (tests/aero is on sys.path)."""

import numpy as np
from gustenv.aero import SurfaceGrid


def uniform_flow(u):
    """A background flow of constant velocity ``u`` (3,) [m/s] in G."""
    u = np.asarray(u, dtype=float)
    return lambda p, t: np.broadcast_to(u, p.shape).copy()


def rectangular_wing(span, chord, m, n, name="wing", x0=0.0, z0=0.0):
    """Flat rectangular wing in the z = z0 plane, LE at x = x0, centred on y = 0."""
    y = np.linspace(-span / 2, span / 2, n + 1)
    le = np.stack([np.full_like(y, x0), y, np.full_like(y, z0)], axis=1)
    te = le + [chord, 0.0, 0.0]
    return SurfaceGrid.from_le_te(name, le, te, m)


def harmonic_2d(k, m, periods, *, plunge=0.0, pitch=0.0, pitch_axis=0.25, about=0.25,
                last_row=None, span=1e4, dt=None):
    """Lift and moment of a 2D (AR = ``span``) flat plate of chord 1 in a unit stream, ρ = 1.225,
    moving harmonically from rest: h = plunge (1 − cos ωt) [m] (down), α = pitch (1 − cos ωt)
    [rad] (nose up) about the chord fraction ``pitch_axis``; ω = 2k (b = 0.5), Δt = c/(M U)
    unless ``dt`` is given.

    Returns the complex amplitudes (per unit span) of lift and nose-up moment about the chord
    fraction ``about`` per unit motion amplitude (−plunge or −pitch: the oscillating part is
    −A cos ωt), from a harmonic fit of the last period. ``last_row=(w, dx)`` scales the last
    chordwise row's unsteady force by w and moves it by dx [m] in the loads (probes only)."""
    from gustenv.aero import UVLM, Lattice, SurfaceGrid

    b, u = 0.5, 1.0
    omega, dt = k * u / b, (1.0 / (m * u) if dt is None else dt)
    base = rectangular_wing(span, 1.0, m, 1)
    x0 = base.vertices[..., 0] - pitch_axis

    def lattice(t):
        al, ad = pitch * (1 - np.cos(omega * t)), pitch * omega * np.sin(omega * t)
        h, hd = plunge * (1 - np.cos(omega * t)), plunge * omega * np.sin(omega * t)
        verts = base.vertices.copy()
        verts[..., 0] = pitch_axis + x0 * np.cos(al)
        verts[..., 2] = -x0 * np.sin(al) - h
        vel = np.zeros_like(verts)
        vel[..., 0] = -x0 * np.sin(al) * ad
        vel[..., 2] = -x0 * np.cos(al) * ad - hd
        return Lattice([SurfaceGrid("wing", verts, vel)])

    solver = UVLM(lattice(0.0), dt=dt, background=uniform_flow([u, 0, 0]))
    solver.initialise(mode="impulsive")
    period = 2 * np.pi / omega
    n_steps = int(np.ceil(periods * period / dt))
    t = dt * np.arange(1, n_steps + 1)
    lift, mom = [], []
    for tn in t:
        res = solver.step(lattice(tn))
        g = res.lattice.geometry
        ref = np.array([about, 0.0, 0.0])
        ms = np.cross(res.segment_point - ref, res.segment_force).sum(axis=0)
        fu, xu = res.panel_force_unsteady, g.unsteady_point
        fz = res.force[2]
        if last_row is not None:
            # probe: the last row's unsteady force scaled by w and moved by dx chords
            w, dx = last_row
            fu, xu = fu.copy(), xu.copy()
            fz += (w - 1.0) * fu[-1, 2]
            fu[-1] *= w
            xu[-1, 0] += dx
        mu = np.cross(xu - ref, fu).sum(axis=0)
        lift.append(fz)
        mom.append(ms[1] + mu[1])
    last = t >= t[-1] - period
    basis = np.stack([np.cos(omega * t[last]), np.sin(omega * t[last]),
                      np.ones(last.sum()), t[last] - t[-1]], axis=1)
    amp = -(plunge if plunge else pitch)
    out = []
    for y in (np.array(lift), np.array(mom)):
        a, bb = np.linalg.lstsq(basis, y[last] / span, rcond=None)[0][:2]
        out.append((a - 1j * bb) / amp)
    return out[0], out[1]
