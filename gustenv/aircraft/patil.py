"""The Patil–Hodges–Cesnik HALE wing (Patil, Hodges & Cesnik 2001), a classic flutter case.

Semispan 16 m, chord 1 m, elastic axis and centre of gravity at 50 % chord, GJ 1e4 N m²,
flapwise EI 2e4 N m², chordwise EI 4e6 N m², 0.75 kg/m, torsional inertia 0.1 kg m. The axial
and shear stiffnesses are not given; 1e9 N makes the beam effectively inextensible and
shear-rigid. Clamped at the root (docs/verification.md items 6 and 17).
"""

from __future__ import annotations

from gustenv.aircraft.model import Aircraft, Member, Section, Surface

__all__ = ["patil_wing"]


def patil_wing(elements: int = 8, chordwise_panels: int = 4) -> Aircraft:
    """The Patil wing as a one-member aircraft along -y_A (a right wing), root at the origin."""
    section = Section(EA=1e9, GA=1e9, GJ=1e4, EI_y=2e4, EI_z=4e6, m=0.75, J=0.1)
    wing = Member("wing", [(0.0, 0.0, 0.0), (0.0, -16.0, 0.0)], (elements,), section,
                  orientation=(1.0, 0.0, 0.0))
    surface = Surface("wing", "wing", chord=1.0, elastic_axis=0.5,
                      chordwise_panels=chordwise_panels)
    return Aircraft("Patil HALE wing", (wing,), (surface,), (), root_members=("wing",),
                    description=__doc__.split("\n\n")[0])
