"""Modal analysis against exact beam frequencies and the Patil-Hodges-Cesnik HALE wing."""

import numpy as np
import pytest
from structure_cases import cantilever, tip_load

from gustenv.structure import (
    Loads, modal_analysis, section_mass, section_stiffness, solve_static, straight_beam,
)
from gustenv.structure.modal import system_matrices

EB = dict(EA=1e7, GA=1e7, GJ=1e3, EIy=1.0, EIz=100.0, m=1.0, inertia=(1e-3, 1e-6, 1e-6))


def test_cantilever_bending_and_torsion_frequencies():
    """docs/verification.md item 5 (Euler-Bernoulli): cantilever beta L = 1.87510, 4.69409, 7.85476,
    omega = (beta L)^2 sqrt(EI/(m L^4)); torsion omega_n = (2n-1) pi/(2L) sqrt(GJ/I); 0.1 %."""
    L = 2.0
    beam = cantilever(L, 20, **{**EB, "GJ": 0.1, "EIz": 1e4})
    res = modal_analysis(beam, 6)
    bl = np.array([1.87510, 4.69409, 7.85476, 10.99554])  # 4th: the next root of cos cosh = -1
    bending = bl**2 * np.sqrt(1.0 / (1.0 * L**4))
    torsion = np.array([1, 3]) * np.pi / (2 * L) * np.sqrt(0.1 / 1e-3)
    expected = np.sort(np.concatenate([bending, torsion]))
    np.testing.assert_allclose(res.frequencies, expected, rtol=1e-3)


def test_free_free_frequencies_and_rigid_modes():
    """docs/verification.md item 5: free-free beam beta L = 4.73004, 7.85320, 10.99561 plus 6 zero
    (rigid-body) modes; the rigid modes are exactly in the null space of K (1e-10)."""
    L = 1.0
    beam = cantilever(L, 20, clamped="none", **EB)
    res = modal_analysis(beam, 9)
    w1 = 4.73004**2
    assert np.all(np.abs(res.frequencies[:6]) < 1e-4 * w1)
    bl = np.array([4.73004, 7.85320, 10.99561])
    np.testing.assert_allclose(res.frequencies[6:], bl**2, rtol=1e-3)
    kmat, _, _ = system_matrices(beam, clamped=())
    x = beam.nodes
    rig = []
    for k in range(3):
        t = np.zeros((beam.n_nodes, 6))
        t[:, k] = 1.0
        rig.append(t.ravel())
        e = np.zeros(3)
        e[k] = 1.0
        r = np.zeros((beam.n_nodes, 6))
        r[:, :3] = np.cross(e, x)
        r[:, 3 + k] = 1.0
        rig.append(r.ravel())
    for v in rig:
        assert np.abs(kmat @ v).max() < 1e-10 * np.abs(kmat).max()


def test_patil_hale_wing_frequencies():
    """docs/verification.md item 6, Patil, Hodges & Cesnik (2001) HALE wing, clamped, in vacuum:
    semispan 16 m, GJ 1e4, EI flap 2e4, EI chord 4e6, m 0.75 kg/m, I 0.1 kg m:
    flap 2.2428, 14.0555, 39.3559; torsion 31.0456; chordwise 31.7183 rad/s, 0.1 %."""
    wing = straight_beam(16.0, 16, section_stiffness(1e9, 1e9, 1e9, 1e4, 2e4, 4e6),
                         section_mass(0.75, [0.1, 1e-5, 1e-5]))
    res = modal_analysis(wing, 5)
    expected = [2.2428, 14.0555, 31.0456, 31.7183, 39.3559]
    np.testing.assert_allclose(res.frequencies, expected, rtol=1e-3)
    # mode types: 1st flap is out-of-plane (z), the 31.72 rad/s one is chordwise (y)
    sh = res.shapes
    assert np.abs(sh[0, :, 2]).max() > 10 * np.abs(sh[0, :, 1]).max()
    assert np.abs(sh[3, :, 1]).max() > 10 * np.abs(sh[3, :, 2]).max()
    assert np.abs(sh[2, :, 3]).max() > 10 * np.abs(sh[2, :, 4]).max()


def test_prestressed_modes_vanish_at_buckling():
    """Modes about a deformed, pre-stressed state: an axial dead compression P on a cantilever
    lowers the first bending eigenvalue, which vanishes at the Euler load
    P_cr = pi^2 EI / (4 L^2) (exact). Extrapolating omega_1^2(P) linearly from 0.97 and
    0.99 P_cr must hit zero within 0.2 % of P_cr; the unloaded value is unchanged."""
    L, EI = 1.0, 1.0
    beam = cantilever(L, 16, **{**EB, "EIz": 4.0})
    pcr = np.pi**2 * EI / (4 * L**2)
    lams = []
    for frac in (0.97, 0.99):
        lo = Loads(dead=tip_load(beam, [-frac * pcr, 0, 0, 0, 0, 0]))
        st = solve_static(beam, lo, n_steps=1).state
        lams.append(modal_analysis(beam, 1, state=st, loads=lo).eigenvalues[0])
    p0 = 0.97 + (0.99 - 0.97) * lams[0] / (lams[0] - lams[1])
    assert p0 == pytest.approx(1.0, abs=2e-3)
    assert 0 < lams[1] < lams[0] < 0.1 * modal_analysis(beam, 1).eigenvalues[0]


def test_modal_rejects_bad_mode_count():
    """n_modes outside 1..n_free is a ValueError naming the valid range."""
    beam = cantilever(n=2)
    with pytest.raises(ValueError, match="valid range 1..24"):
        modal_analysis(beam, 100)
