"""HALE T-tail presets and aircraft data definitions (issue 5, the aircraft)."""

import numpy as np
import pytest

from gustenv.aircraft import (ControlSurface, Member, Section, Surface, aircraft_from_dict, hale,
                              load_aircraft)


def test_sharpy_preset_mass_and_discretisation():
    """docs/verification.md item 18 / SHARPy simple HALE: 32 three-node elements, 65 nodes, total mass
    78.25 kg (2 x 16 x 0.75 + 10 x 0.2 + 2.5 x 0.3 + 5 x 0.3 + 50), 224 bound panels (M = 4)."""
    ac = hale("sharpy")
    d = ac.discretise()
    assert d.nodes.shape == (65, 3) and d.elements.shape == (32, 3)
    assert ac.total_mass() == pytest.approx(78.25, abs=1e-12)
    panels = sum(s.chordwise_panels * s.panels_per_element
                 * sum(ac.member(s.member).elements) for s in ac.surfaces)
    assert panels == 224
    assert [len(d.member_nodes[m]) for m in ("right_wing", "left_wing", "fuselage", "fin",
                                             "right_tail", "left_tail")] == [17, 17, 9, 9, 9, 9]


def test_geometry_in_frame_A():
    """Seed paper §5.1: wing tips at y = ±(12 + 4 cos 20°), z = 4 sin 20° (20° dihedral on the
    outer 4 m); fuselage 10 m aft; fin 2.5 m tall; T-tail 2.5 m semispan on top of the fin."""
    d = hale("flexible").discretise()
    tip_r = d.nodes[d.member_nodes["right_wing"][-1]]
    np.testing.assert_allclose(tip_r, [0.0, -(12 + 4 * np.cos(np.pi / 9)), 4 * np.sin(np.pi / 9)],
                               atol=1e-12)
    np.testing.assert_allclose(d.nodes[d.member_nodes["left_wing"][-1]], tip_r * [1, -1, 1])
    np.testing.assert_allclose(d.nodes[d.member_nodes["fuselage"][-1]], [-10, 0, 0])
    np.testing.assert_allclose(d.nodes[d.member_nodes["left_tail"][-1]], [-10, 2.5, 2.5])
    # joints are shared nodes: fin starts at the fuselage end, both tails at the fin top
    assert d.member_nodes["fin"][0] == d.member_nodes["fuselage"][-1]
    assert d.member_nodes["left_tail"][0] == d.member_nodes["right_tail"][0] \
        == d.member_nodes["fin"][-1]
    # the wing root node carries the 50 kg payload
    assert d.point_mass_nodes.tolist() == [0]


def test_preset_section_tables():
    """Seed paper table 3 (flexible / stiff) and SHARPy's code values (sharpy)."""
    flex = hale("flexible")
    w = flex.member("right_wing").section
    assert (w.GJ, w.EI_y, w.EI_z, w.m, w.J) == (1.5e4, 6.0e4, 4.2e6, 0.75, 0.1)
    assert (w.EA, w.GA) == (1.5e7, 1.5e5)
    f = flex.member("fuselage").section
    assert (f.GJ, f.EI_y, f.EI_z, f.m, f.J, f.EA, f.GA) == (1.5e5, 6e5, 4.2e7, 0.1, 0.01,
                                                            1.5e8, 1.5e6)
    s = hale("stiff").member("left_wing").section
    assert (s.GJ, s.EI_y, s.EI_z, s.EA, s.GA) == (1e6, 2e6, 1.4e8, 1.5e9, 1.5e7)
    sh = hale("sharpy")
    assert sh.member("fin").section.EI_y == 6e8 and sh.member("fuselage").section.m == 0.2
    np.testing.assert_array_equal(w.mass_diagonal(), [0.75, 0.75, 0.75, 0.1, 0.05, 0.05])


def test_controls():
    """Elevator = both all-moving tail halves (hinge at the LE); ailerons aft 25 % from 8 m to
    12 m on each wing; rudder aft 25 % of the fin."""
    ac = hale()
    assert set(ac.control_names) == {"elevator", "aileron_left", "aileron_right", "rudder"}
    tails = [s for s in ac.surfaces if s.controls and s.controls[0].name == "elevator"]
    assert len(tails) == 2 and all(s.controls[0].hinge == 0.0 for s in tails)
    ail = ac.surfaces[0].controls[0]
    assert (ail.hinge, ail.span) == (0.75, (8.0, 12.0))


def test_toml_definition(tmp_path):
    """A user-defined aircraft loads from TOML into the same data form as the presets."""
    text = """
name = "glider"
root_members = ["right_wing", "left_wing"]
[[members]]
name = "right_wing"
points = [[0, 0, 0], [0, -5, 0]]
elements = [4]
section = {EA = 1e7, GA = 1e5, GJ = 1e4, EI_y = 2e4, EI_z = 4e6, m = 0.5, J = 0.05}
[[members]]
name = "left_wing"
points = [[0, 0, 0], [0, 5, 0]]
elements = [4]
section = {EA = 1e7, GA = 1e5, GJ = 1e4, EI_y = 2e4, EI_z = 4e6, m = 0.5, J = 0.05}
[[surfaces]]
name = "right_wing"
member = "right_wing"
chord = 0.5
elastic_axis = 0.25
[[surfaces.controls]]
name = "aileron_right"
hinge = 0.75
span = [3.0, 5.0]
[[point_masses]]
position = [0, 0, 0]
mass = 3.0
"""
    path = tmp_path / "glider.toml"
    path.write_text(text)
    ac = load_aircraft(path)
    assert ac.total_mass() == pytest.approx(8.0)
    assert ac.discretise().nodes.shape == (17, 3)
    assert ac.control_names == ("aileron_right",)
    with pytest.raises(ValueError, match="missing"):
        aircraft_from_dict({"name": "x"})


@pytest.mark.parametrize("build, match", [
    (lambda: hale("paper"), "unknown HALE variant"),
    (lambda: Section(EA=-1, GA=1, GJ=1, EI_y=1, EI_z=1, m=1, J=1), "EA"),
    (lambda: Member("m", [(0, 0, 0), (0, 0, 0)], (2,), hale().members[0].section), "zero-length"),
    (lambda: Member("m", [(0, 0, 0), (1, 0, 0)], (2,), hale().members[0].section,
                    orientation=(2, 0, 0)), "parallel"),
    (lambda: Surface("s", "m", 1.0, 0.3, 4, controls=(ControlSurface("a", 0.7, (0, 1)),)),
     "panel boundary"),
    (lambda: ControlSurface("a", 1.2, (0, 1)), "hinge"),
    (lambda: hale(chordwise_panels=3), "panel boundary"),
])
def test_bad_definitions(build, match):
    """Inconsistent definitions raise ValueError naming the part and the valid range."""
    with pytest.raises(ValueError, match=match):
        build()


def test_disconnected_member_is_rejected():
    """A member that starts away from every earlier node would leave the structure in pieces."""
    ac = hale()
    bad = Member("float", [(5, 5, 5), (6, 5, 5)], (1,), ac.members[0].section,
                 orientation=(0, 1, 0))
    with pytest.raises(ValueError, match="disconnected"):
        type(ac)(ac.name, ac.members + (bad,), ac.surfaces, ac.point_masses)
