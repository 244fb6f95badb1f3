"""Several interacting surfaces (a small T-tail aircraft) and the lattice builders."""

import numpy as np
import pytest

from gustenv.aero import UVLM, FlapStrip, Lattice, SurfaceGrid, apply_controls

from aero_helpers import uniform_flow


def _surface(name, root, tip, chord, m, n):
    root, tip = np.asarray(root, float), np.asarray(tip, float)
    le = root + np.linspace(0, 1, n + 1)[:, None] * (tip - root)
    return SurfaceGrid.from_le_te(name, le, le + [chord, 0, 0], m)


def _t_tail(m=2):
    """Wing halves (root to tip, so the right wing's normal points down), tailplane halves on
    top of a fin: five surfaces sharing root lines."""
    return Lattice([
        _surface("wing_right", [0, 0, 0], [0, -4, 0], 1.0, m, 6),
        _surface("wing_left", [0, 0, 0], [0, 4, 0], 1.0, m, 6),
        _surface("tail_right", [3, 0, 1], [3, -1.2, 1], 0.5, m, 3),
        _surface("tail_left", [3, 0, 1], [3, 1.2, 1], 0.5, m, 3),
        _surface("fin", [3, 0, 0], [3, 0, 1], 0.5, m, 3),
    ])


def _mirror(v):
    return v * np.array([1.0, -1.0, 1.0])


def test_t_tail_mirror_symmetry_steady_and_unsteady():
    """Mirror symmetry y -> −y of a T-tail at incidence: zero side force, rolling and yawing
    moment (1e-10 relative), mirrored station loads on the two wings, in the steady solve and
    after 10 unsteady steps (this also checks the unsteady force on a surface whose normal
    points down)."""
    lat = _t_tail()
    u = np.array([1.0, 0.0, 0.08])
    s = UVLM(lat, dt=0.25, background=uniform_flow(u), wake_rows=10)
    results = [s.steady()]
    s.initialise(mode="impulsive")
    for _ in range(10):
        res = s.step()
    results.append(res)
    for res in results:
        scale = np.linalg.norm(res.force)
        assert res.force[2] > 0
        assert abs(res.force[1]) < 1e-10 * scale
        m = res.moment([0.0, 0.0, 0.0])
        assert abs(m[0]) < 1e-10 * scale and abs(m[2]) < 1e-10 * scale
        fr, mr = res.station_loads("wing_right")
        fl, ml = res.station_loads("wing_left")
        np.testing.assert_allclose(fl, _mirror(fr), atol=1e-10 * scale)
        np.testing.assert_allclose(ml, -_mirror(mr), atol=1e-10 * scale)
    assert np.abs(results[1].gamma_dot).max() > 0


def test_rudder_gives_side_force_and_yaw():
    """A positive rudder deflection moves the fin's trailing edge against its normal (the fin's
    rows run aft and columns up, so its normal is −y: the TE moves to +y) and, as a flap
    does, pushes the force toward the normal: a side force along −y whose yawing moment
    about the wing root, M_z / F_y, is the fin's lever arm, between its LE and TE (3–3.5 m)."""
    lat = _t_tail()
    rudder = [FlapStrip("rudder", "fin", 1)]
    s = UVLM(lat, dt=0.25, background=uniform_flow([1.0, 0.0, 0.0]))
    res = s.steady(apply_controls(lat, rudder, {"rudder": 0.1}))
    fin_normal = lat.geometry.normals[lat.offsets[4]]
    np.testing.assert_allclose(fin_normal, [0.0, -1.0, 0.0], atol=1e-12)
    assert res.force[1] < 0
    assert 3.0 < res.moment([0.0, 0.0, 0.0])[2] / res.force[1] < 3.5


def test_reference_line_builder_matches_edges():
    """SurfaceGrid.from_reference_line (elastic axis at 35 % chord, chord along +x) places the same
    vertices as from_le_te (1e-15)."""
    y = np.linspace(0, 3, 5)
    c = np.linspace(1.0, 0.6, 5)
    ea = np.stack([0.35 * c, y, np.zeros(5)], axis=1)
    d = np.tile([1.0, 0.0, 0.0], (5, 1))
    a = SurfaceGrid.from_reference_line("w", ea, c, 0.35, d, 3)
    le = np.stack([np.zeros(5), y, np.zeros(5)], axis=1)
    b = SurfaceGrid.from_le_te("w", le, le + np.stack([c, 0 * c, 0 * c], axis=1), 3)
    np.testing.assert_allclose(a.vertices, b.vertices, atol=1e-15)
    with pytest.raises(ValueError, match="chord at station 2"):
        SurfaceGrid.from_reference_line("w", ea, [1, 1, 0, 1, 1], 0.35, d, 3)


def test_reference_line_velocities_are_rigid_section_motion():
    """Vertex velocities from node velocity v and angular velocity ω are v + ω × (P − node):
    equal (1e-9) to the central difference of positions under the rotated section; a pure
    pitch rate ω_y about the axis at 35 % chord gives the LE moving up and the TE down."""
    y = np.linspace(0, 3, 4)
    ea = np.stack([np.full(4, 0.35), y, np.zeros(4)], axis=1)
    d = np.tile([1.0, 0.0, 0.0], (4, 1))
    v = np.tile([0.0, 0.0, 0.2], (4, 1))
    w = np.tile([0.0, 0.5, 0.0], (4, 1))
    s = SurfaceGrid.from_reference_line("w", ea, 1.0, 0.35, d, 2, line_velocity=v,
                                    angular_velocity=w)
    eps = 1e-6

    def at(t):      # section rotated by ω t about +y, node moved by v t
        a = 0.5 * t
        dd = np.tile([np.cos(a), 0.0, -np.sin(a)], (4, 1))
        return SurfaceGrid.from_reference_line("w", ea + v * t, 1.0, 0.35, dd, 2).vertices

    np.testing.assert_allclose(s.velocities, (at(eps) - at(-eps)) / (2 * eps), atol=1e-9)
    assert s.velocities[0, 0, 2] > 0.2 > s.velocities[-1, 0, 2]


def test_with_vertices_keeps_surfaces_and_checks_shapes():
    """Lattice.with_vertices replaces positions/velocities by name and rejects wrong shapes."""
    lat = _t_tail()
    fin = lat.surface("fin")
    new = lat.with_vertices({"fin": fin.vertices + [0.1, 0, 0]},
                            {"fin": np.ones_like(fin.vertices)})
    assert new.names == lat.names
    np.testing.assert_array_equal(new.surface("fin").vertices, fin.vertices + [0.1, 0, 0])
    np.testing.assert_array_equal(new.surface("wing_left").velocities, 0.0)
    with pytest.raises(ValueError, match="surface 'fin': new vertices have shape"):
        lat.with_vertices({"fin": fin.vertices[:2]})


def _hale():
    """The aircraft issue's HALE-sized lattice: wings 16 × 4 (16 m semispan, chord 1 m), two
    tailplane halves and a fin 8 × 4 (224 panels), with its control surfaces."""
    lat = Lattice([
        _surface("wing_right", [0, 0, 0], [0, -16, 0], 1.0, 4, 16),
        _surface("wing_left", [0, 0, 0], [0, 16, 0], 1.0, 4, 16),
        _surface("tail_right", [4.5, 0, 1.5], [4.5, -2.5, 1.5], 0.5, 4, 8),
        _surface("tail_left", [4.5, 0, 1.5], [4.5, 2.5, 1.5], 0.5, 4, 8),
        _surface("fin", [4.5, 0, 0], [4.5, 0, 1.5], 0.5, 4, 8),
    ])
    controls = [FlapStrip("aileron_right", "wing_right", 3, columns=(8, 12)),
                FlapStrip("aileron_left", "wing_left", 3, columns=(8, 12)),
                FlapStrip("elevator_right", "tail_right", 1, all_moving=True),
                FlapStrip("elevator_left", "tail_left", 1, all_moving=True),
                FlapStrip("rudder", "fin", 3)]
    return lat, controls


def test_hale_lattice_aileron_mirror_identities():
    """HALE-sized lattice (224 panels, 20 wake rows, Δt = 0.025 s, U = 10 m/s) through 30
    unsteady steps with ailerons ±δ (mirror symmetry y -> −y maps δ onto −δ): lift and
    pitching moment are even in δ, rolling moment odd (1e-9 relative); the ailerons roll the
    aircraft (|M_x| > 0) and the 17 station loads of each wing sum to the wing's force."""
    lat, controls = _hale()
    u = np.array([10.0, 0.0, 0.5])
    res = {}
    for sign in (1.0, -1.0):
        d = 0.05 * sign
        # right-hand surfaces built root -> tip along -y have their normal down: the same
        # sign on both wings is the antisymmetric (rolling) pair, opposite signs on the two
        # tail halves a symmetric elevator (both trailing edges up)
        geo = apply_controls(lat, controls, {"aileron_right": (d, 0.2 * sign),
                                             "aileron_left": (d, 0.2 * sign),
                                             "elevator_right": 0.02, "elevator_left": -0.02})
        s = UVLM(geo, dt=0.025, background=uniform_flow(u), wake_rows=20)
        s.initialise(mode="steady")
        for _ in range(30):
            r = s.step(geo)
        res[sign] = r
    p, m = res[1.0], res[-1.0]
    scale = np.linalg.norm(p.force)
    mp, mm = p.moment(), m.moment()
    assert p.force[2] == pytest.approx(m.force[2], abs=1e-9 * scale)
    assert mp[1] == pytest.approx(mm[1], abs=1e-9 * scale * 16)
    assert mp[0] == pytest.approx(-mm[0], abs=1e-9 * scale * 16)
    assert abs(mp[0]) > 1e-3 * scale
    f_st, _ = p.station_loads("wing_right")
    assert f_st.shape == (17, 3)
    np.testing.assert_allclose(f_st.sum(axis=0), p.surface_panel_forces("wing_right").sum(
        axis=(0, 1)), atol=1e-10 * scale)
