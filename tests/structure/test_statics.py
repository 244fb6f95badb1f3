"""Nonlinear statics of the geometrically-exact beam against published and exact results."""

import numpy as np
import pytest
from structure_cases import cantilever, tip_load

from gustenv.errors import ConvergenceError
from gustenv.structure import Loads, solve_static, section_mass, section_stiffness, straight_beam


def test_linear_cantilever():
    """docs/verification.md item 1 (beam theory): PL^3/3EI + PL/GA, PL^2/2EI; ML^2/2EI, ML/EI;
    PL/EA; TL/GJ, with k = PL^2/EI = 1e-4, 10 quadratic elements, 1e-4 relative."""
    L, EA, GA, GJ, EI = 2.0, 1e6, 5e5, 30.0, 50.0
    beam = cantilever(L, 10, EA=EA, GA=GA, GJ=GJ, EIy=EI, EIz=EI)
    P = 1e-4 * EI / L**2
    s = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, P, 0, 0, 0])), n_steps=1).state
    assert s.pos[-1, 2] == pytest.approx(P * L**3 / (3 * EI) + P * L / GA, rel=1e-4)
    assert -s.crv()[-1, 1] == pytest.approx(P * L**2 / (2 * EI), rel=1e-4)
    M = 1e-4 * EI / L
    s = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, 0, 0, 0, M])), n_steps=1).state
    assert s.pos[-1, 1] == pytest.approx(M * L**2 / (2 * EI), rel=1e-4)
    assert s.crv()[-1, 2] == pytest.approx(M * L / EI, rel=1e-4)
    Pa = 1e-4 * EA
    s = solve_static(beam, Loads(dead=tip_load(beam, [Pa, 0, 0, 0, 0, 0])), n_steps=1).state
    assert s.pos[-1, 0] - L == pytest.approx(Pa * L / EA, rel=1e-4)
    T = 1e-4 * GJ / L
    s = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, 0, T, 0, 0])), n_steps=1).state
    assert s.crv()[-1, 0] == pytest.approx(T * L / GJ, rel=1e-4)


@pytest.mark.parametrize("factor, n_steps", [(1.0, 4), (2.0, 8)])
def test_pure_moment_roll_up(factor, n_steps):
    """docs/verification.md item 2 (exact elastica): a tip moment M = f*pi*EI/L bends the beam into
    an arc of curvature M/EI; f = 1 puts the tip at (0, 2L/pi), f = 2 closes the full circle.
    20 quadratic elements, 1e-3 L."""
    L, EI = 3.0, 2.0
    beam = cantilever(L, 20, EA=1e6, GA=1e6, EIy=EI, EIz=EI)
    M = factor * np.pi * EI / L
    sol = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, 0, 0, 0, M])), n_steps=n_steps)
    tip = sol.state.pos[-1]
    expected = np.array([0.0, 2 * L / np.pi, 0.0]) if factor == 1.0 else np.zeros(3)
    assert np.linalg.norm(tip - expected) < 1e-3 * L
    # every node lies on the circle of radius EI/M centred at (0, EI/M)
    rho = EI / M
    radii = np.linalg.norm(sol.state.pos[:, :2] - [0.0, rho], axis=1)
    np.testing.assert_allclose(radii, rho, atol=1e-3 * L)


MATTIASSON_DEAD = [(1, 0.05643, 0.30172, 0.46135), (2, 0.16064, 0.49346, 0.78175),
                   (5, 0.38763, 0.71379, 1.21537), (10, 0.55500, 0.81061, 1.43029)]


@pytest.mark.parametrize("k, u, w, theta", MATTIASSON_DEAD)
def test_mattiasson_dead_load(k, u, w, theta):
    """docs/verification.md item 3, Mattiasson (1981) elastica table, dead tip load k = PL^2/EI:
    tip shortening u/L, deflection w/L and rotation theta to 0.1 %."""
    L, EI = 1.0, 1.0
    beam = cantilever(L, 10, EA=1e5, GA=1e5, EIy=EI, EIz=EI)
    sol = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, -k * EI / L**2, 0, 0, 0])),
                       n_steps=max(2, k))
    tip = sol.state.pos[-1]
    assert (L - tip[0]) / L == pytest.approx(u, rel=1e-3)
    assert -tip[2] / L == pytest.approx(w, rel=1e-3)
    assert np.linalg.norm(sol.state.crv()[-1]) == pytest.approx(theta, rel=1e-3)


@pytest.mark.parametrize("k, u, w, theta", [(1, 0.06435, 0.32064, 0.49588),
                                            (2, 0.23264, 0.57384, 0.96824)])
def test_mattiasson_follower_load(k, u, w, theta):
    """docs/verification.md item 3, Mattiasson (1981), follower tip load normal to the deformed tip:
    u/L, w/L, theta to 0.2 %."""
    beam = cantilever(1.0, 10, EA=1e5, GA=1e5)
    sol = solve_static(beam, Loads(follower=tip_load(beam, [0, 0, -k, 0, 0, 0])),
                       n_steps=4 * k)
    tip = sol.state.pos[-1]
    assert 1.0 - tip[0] == pytest.approx(u, rel=2e-3)
    assert -tip[2] == pytest.approx(w, rel=2e-3)
    assert np.linalg.norm(sol.state.crv()[-1]) == pytest.approx(theta, rel=2e-3)
    # the load stayed normal to the tip: the tip's x_B is orthogonal to the applied force
    R = sol.state.rotmats()[-1]
    assert abs((R @ [1.0, 0, 0]) @ (R @ [0, 0, -k])) < 1e-9


def test_geradin_cardona_cantilever():
    """docs/verification.md item 4, Geradin & Cardona (2001): L = 5 m, EA 4.8e8, GA 3.231e8,
    GJ 1e6, EI 9.346e6, 600 kN dead tip load, 20 quadratic elements: tip deflection 2.159 m,
    shortening 0.596 m, rotation 0.672 rad, 0.2 %."""
    L = 5.0
    beam = straight_beam(L, 20, section_stiffness(4.8e8, 3.231e8, 3.231e8, 1e6, 9.346e6,
                                                  9.346e6), section_mass(1.0, [1, 1, 1]))
    sol = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, 6e5, 0, 0, 0])), n_steps=5)
    tip = sol.state.pos[-1]
    assert tip[2] == pytest.approx(2.159, rel=2e-3)
    assert L - tip[0] == pytest.approx(0.596, rel=2e-3)
    assert np.linalg.norm(sol.state.crv()[-1]) == pytest.approx(0.672, rel=2e-3)


def test_frame_invariance():
    """Objectivity (exact property of the formulation): rotating the whole problem -- geometry,
    orientation vectors and loads -- by Q rotates the solution by Q, to 1e-10. Large 3D
    deflection (tip force and torque, curved state)."""
    Q = np.linalg.qr(np.array([[0.3, -1.0, 0.2], [0.9, 0.4, -0.5], [0.1, 0.7, 1.1]]))[0]
    Q *= np.sign(np.linalg.det(Q))
    kw = dict(EA=1e4, GA=1e4, GJ=0.7, EIy=1.0, EIz=2.0)
    f = np.array([0.3, 1.5, -2.0, 0.4, 0.2, 0.3])
    b1 = cantilever(1.0, 6, **kw)
    b2 = cantilever(1.0, 6, direction=Q @ [1.0, 0, 0], orientation=Q @ [0, 1.0, 0], **kw)
    f2 = np.concatenate([Q @ f[:3], Q @ f[3:]])
    s1 = solve_static(b1, Loads(dead=tip_load(b1, f)), n_steps=4).state
    s2 = solve_static(b2, Loads(dead=tip_load(b2, f2)), n_steps=4).state
    assert np.linalg.norm(s1.pos[-1]) > 0.5  # genuinely nonlinear
    np.testing.assert_allclose(s2.pos, s1.pos @ Q.T, atol=1e-10)
    R1, R2 = s1.rotmats(), s2.rotmats()
    np.testing.assert_allclose(R2, Q @ R1 @ Q.T, atol=1e-10)


def test_nonconvergence_raises():
    """A load step far too large for Newton raises ConvergenceError carrying the residuals."""
    beam = cantilever(1.0, 4, EA=1e4, GA=1e4)
    with pytest.raises(ConvergenceError) as err:
        solve_static(beam, Loads(dead=tip_load(beam, [0, 0, 0, 0, 0, 40.0])), n_steps=1,
                     max_iter=3)
    assert len(err.value.residuals) >= 3


def test_free_structure_statics_rejected():
    """Statics of a beam with no clamped node is ill-posed: ValueError."""
    beam = cantilever(clamped="none")
    with pytest.raises(ValueError, match="clamped"):
        solve_static(beam, Loads())


def test_joined_members_l_frame():
    """Two members joined at a shared node with different material frames (an L-frame: a
    along x, then b along y, clamped at the origin). A small tip load P along z gives, by
    linear beam theory, w = P a^3/3EI + P b^3/3EI + P b^2 a/GJ (torsion of the first member by
    P b), 1e-4; the root section moments equal P b (torsion) and -P a (bending)."""
    from gustenv.structure import Beam, element_end_loads
    a, b, EI, GJ = 1.0, 0.6, 2.0, 1.5
    n = 8
    xs = np.linspace(0, a, 2 * n + 1)
    ys = np.linspace(0, b, 2 * n + 1)[1:]
    nodes = np.vstack([np.column_stack([xs, 0 * xs, 0 * xs]),
                       np.column_stack([a + 0 * ys, ys, 0 * ys])])
    el = [[2 * e, 2 * e + 1, 2 * e + 2] for e in range(2 * n)]
    ori = [[0, 1.0, 0]] * n + [[-1.0, 0, 0]] * n
    beam = Beam(nodes, np.array(el), section_stiffness(1e8, 1e8, 1e8, GJ, EI, EI),
                section_mass(1.0, [1, 1, 1]), np.array(ori), (), (0,))
    P = 1e-6
    sol = solve_static(beam, Loads(dead=tip_load(beam, [0, 0, P, 0, 0, 0])), n_steps=1)
    w = P * a**3 / (3 * EI) + P * b**3 / (3 * EI) + P * b**2 * a / GJ
    assert sol.state.pos[-1, 2] == pytest.approx(w, rel=1e-4)
    root = element_end_loads(beam, sol.state)[0, 0]
    assert root[3] == pytest.approx(P * b, rel=1e-6)
    assert root[4] == pytest.approx(-P * a, rel=1e-6)
