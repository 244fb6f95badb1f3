"""Aerodynamic loads from the bound circulation: per segment, per panel, per station, totals.

Steady part (seed paper eq. 4.1): a Joukowski force ``ρ Γ_s (v × dl)`` on every bound segment,
at its midpoint, with ``v`` the total velocity there relative to the surface (background −
body velocity + induction of every bound and wake segment; a segment does not induce on
itself, see the core cut-off in :mod:`gustenv.aero._kernels`) and ``Γ_s`` the segment's net
circulation. Trailing-edge segments carry none: their net vortex is the free, shed one.

Unsteady (apparent-mass) part (seed paper eq. 4.2): ``ρ A Γ̇ n`` on every panel at its ring
centroid, Γ̇ being the inertial rate of change of the ring circulation — the rate of the
potential jump across the panel (Katz & Plotkin 2001, eq. 13.37). Summed over a ring's four
segments this is the paper's ``ρ Γ̇ (v̂ × dl)`` with the panel-weighted velocity.

The trailing-edge row is the exception: its ring reaches a quarter panel behind the trailing
edge, into the wake, and its unsteady force is taken with half the panel area at the ring's
leading (bound) segment — a quarter of ρ A Γ̇ n to each ring vertex, none to the two vertices
off the surface (the distribution of SHARPy's UVLM, ``PostProc::calculate_dynamic_forces``).
With the full area at the ring centroid the moment converges only to first order in 1/M: in
the 2D limit against Theodorsen (harmonic plunge, k = 0.5, moment about 30 % chord) it is
+53 % / +22 % / +10 % in magnitude at M = 4 / 8 / 16, and the lift +8.2 % / +3.9 % / +1.9 %;
with this distribution −4.0 % / −0.9 % / −0.2 % and +0.7 % / +0.2 % / +0.04 % (second order;
``docs/torsion/README.md``, docs/verification.md item 26). On the HALE it is what the wing's
torsion response to a gust hinges on (the moment arm is the apparent-mass force's offset from
the elastic axis at 30 % chord). Γ̇ is a second-order backward difference, unfiltered; SHARPy's
HALE runs filter a first-order one (``gamma_dot_filtering``: a centred Wiener window at the end
of the record), which puts the 2D moment 45–92 % off Theodorsen's at k = 0.5–1 and is the rest
of the gust-torsion difference against SHARPy (``docs/torsion/README.md``, with the figure
``docs/torsion/gust_torsion.png``).

Frame G throughout; forces [N], moments [N m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gustenv.aero import _geometry
from gustenv.aero.lattice import Lattice, cross

__all__ = ["AeroResult", "compute_loads"]


@dataclass(frozen=True, eq=False)
class AeroResult:
    """Loads of one aerodynamic solve (frame G).

    Attributes
    ----------
    lattice : Lattice
        The geometry solved.
    t : float
        Time [s].
    gamma, gamma_dot : (nb,) float64
        Ring circulations [m²/s] and their rates [m²/s²] (global panel order).
    segment_force : (ns, 3) float64
        Joukowski force on every unique bound segment [N] (zero on trailing-edge segments).
    segment_point : (ns, 3) float64
        Segment midpoints [m].
    panel_force : (nb, 3) float64
        Total force per panel [N]: the Joukowski forces of its own four segments with its own
        circulation, plus its unsteady force.
    panel_force_unsteady : (nb, 3) float64
        The unsteady (apparent-mass) part of ``panel_force`` [N], acting at
        ``lattice.geometry.unsteady_point`` (the ring centroid but on the trailing-edge row).
    """

    lattice: Lattice
    t: float
    gamma: np.ndarray
    gamma_dot: np.ndarray
    segment_force: np.ndarray
    segment_point: np.ndarray
    panel_force: np.ndarray
    panel_force_unsteady: np.ndarray

    @property
    def force(self) -> np.ndarray:
        """Total aerodynamic force (3,) in G [N]."""
        return self.panel_force.sum(axis=0)

    def moment(self, about=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Total aerodynamic moment (3,) about the point ``about`` (G, [m]) [N m]."""
        o = np.asarray(about, dtype=np.float64)
        g = self.lattice.geometry
        m = cross(self.segment_point - o, self.segment_force).sum(axis=0)
        return m + cross(g.unsteady_point - o, self.panel_force_unsteady).sum(axis=0)

    def induced_drag(self, freestream) -> float:
        """Component of the total force along the unit vector of ``freestream`` (3,) [N].

        For a steady solution in a uniform stream this is the (near-field) induced drag.
        """
        u = np.asarray(freestream, dtype=np.float64)
        return float(self.force @ (u / np.linalg.norm(u)))

    def _slice(self, name):
        k = self.lattice.names.index(name) if name in self.lattice.names else None
        if k is None:
            raise ValueError(f"no surface {name!r}; surfaces are {list(self.lattice.names)}")
        s = self.lattice.surfaces[k]
        o = self.lattice.offsets
        return k, s, slice(int(o[k]), int(o[k + 1]))

    def surface_gamma(self, name: str) -> np.ndarray:
        """Ring circulations (M, N) of surface ``name`` [m²/s]."""
        _, s, sl = self._slice(name)
        return self.gamma[sl].reshape(s.m, s.n)

    def surface_panel_forces(self, name: str) -> np.ndarray:
        """Panel forces (M, N, 3) of surface ``name`` in G [N]."""
        _, s, sl = self._slice(name)
        return self.panel_force[sl].reshape(s.m, s.n, 3)

    def station_loads(self, name: str, points=None) -> tuple:
        """Loads lumped on the N+1 spanwise stations (vertex columns) of surface ``name``.

        A spanwise segment's force goes half to each of its two stations, a chordwise
        segment's to its own; a panel's unsteady force half to each side, at its point of
        action (``geometry.unsteady_point``). Moments are taken about each station's
        reference point, so force and moment totals are conserved exactly. Stations coincide
        with beam nodes when the lattice columns do.

        Parameters
        ----------
        name : str
            SurfaceGrid.
        points : (N+1, 3) array_like, optional
            Reference points of the stations in G [m] (e.g. beam nodes); default the
            mid-chord point of each vertex column.

        Returns
        -------
        forces, moments : (N+1, 3) float64
            Per-station force [N] and moment about its reference point [N m], frame G.
        """
        k, s, sl = self._slice(name)
        g = self.lattice.geometry
        if points is None:
            ref = 0.5 * (s.vertices[0] + s.vertices[-1])
        else:
            ref = np.ascontiguousarray(points, dtype=np.float64)
            if ref.shape != (s.n + 1, 3):
                raise ValueError(f"surface {name!r}: station points must have shape "
                                 f"{(s.n + 1, 3)}; got {ref.shape}")
        forces = np.zeros((s.n + 1, 3))
        moments = np.zeros((s.n + 1, 3))
        _geometry.station_loads(int(g.seg_off[k]), int(g.seg_off[k + 1]), g.seg_col,
                                g.seg_spanwise, self.segment_force, self.segment_point,
                                sl.start, s.m, s.n, self.panel_force_unsteady, g.unsteady_point, ref,
                                forces, moments)
        return forces, moments


def compute_loads(lattice: Lattice, t: float, gamma: np.ndarray, gamma_dot: np.ndarray,
                  v_mid: np.ndarray, rho: float) -> AeroResult:
    """Forces of a solved lattice.

    Parameters
    ----------
    lattice : Lattice
        Geometry.
    t : float
        Time [s].
    gamma, gamma_dot : (nb,) float64
        Ring circulations [m²/s] and rates [m²/s²].
    v_mid : (ns, 3) float64
        Total velocity relative to the surface at every bound segment midpoint [m/s].
    rho : float
        Air density [kg/m³].
    """
    g = lattice.geometry
    ns, nb = g.seg_a.shape[0], gamma.shape[0]
    seg_force, seg_point = np.empty((ns, 3)), np.empty((ns, 3))
    panel, unsteady = np.empty((nb, 3)), np.empty((nb, 3))
    _geometry.joukowski_loads(g.seg_a, g.seg_b, np.ascontiguousarray(v_mid), g.trailing,
                              g.ring_p, g.ring_m, gamma, np.ascontiguousarray(gamma_dot, float),
                              g.unsteady_area, g.normals, float(rho), seg_force, seg_point, panel,
                              unsteady)
    return AeroResult(lattice=lattice, t=float(t), gamma=gamma, gamma_dot=gamma_dot,
                      segment_force=seg_force, segment_point=seg_point,
                      panel_force=panel, panel_force_unsteady=unsteady)
