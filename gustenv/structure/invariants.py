"""Energy and momenta of a beam state (for verification and monitoring).

Consistent with the discretisation of the solvers: kinetic quantities use the same 3-point
Gauss interpolation of nodal velocities as the inertia forces, the strain energy the 2-point
integration of the stiffness. Frame: the frame of the state (G in dynamics). Angular momentum
about the origin of that frame.
"""

from __future__ import annotations

import numpy as np

from gustenv.structure import _kernels as K
from gustenv.structure.assembly import BeamState
from gustenv.structure.beam import Beam
from gustenv.structure.loads import raw_gauss_strains

__all__ = ["kinetic_energy", "strain_energy", "linear_momentum", "angular_momentum"]


def _mass_points(beam: Beam, st: BeamState):
    lam = K.gauss_triads(st.quat.astype(complex), beam.elements, beam._q0, K.GM)
    nmat = np.array([K.shape(xi)[0] for xi in K.GM])           # (3 pts, 3 nodes)
    wj = K.WM[None, :] * beam._jm                              # (ne, 3)
    el = beam.elements
    ws = st.omega_spatial()
    x, v, w = (np.einsum("gj,ejk->egk", nmat, a[el]) for a in (st.pos, st.vel, ws))
    c = np.einsum("egij,ej->egi", lam, beam._sec_c)
    js = np.einsum("egij,ejk,eglk->egil", lam, beam._sec_j, lam)
    return wj, x, v, w, c, js


def _lumped(beam: Beam, st: BeamState):
    R = st.rotmats()
    c = np.einsum("nij,nj->ni", R, beam._lc)
    js = np.einsum("nij,njk,nlk->nil", R, beam._lj, R)
    return beam._lm, c, js, st.omega_spatial()


def kinetic_energy(beam: Beam, state: BeamState) -> float:
    """Kinetic energy [J]."""
    wj, _, v, w, c, js = _mass_points(beam, state)
    m = beam._sec_m[:, None]
    t = 0.5 * m * (v * v).sum(-1) + m * (v * np.cross(w, c)).sum(-1) \
        + 0.5 * np.einsum("egi,egij,egj->eg", w, js, w)
    lm, lc, ljs, lw = _lumped(beam, state)
    tl = 0.5 * lm * (state.vel**2).sum(-1) + lm * (state.vel * np.cross(lw, lc)).sum(-1) \
        + 0.5 * np.einsum("ni,nij,nj->n", lw, ljs, lw)
    return float((wj * t).sum() + tl.sum())


def strain_energy(beam: Beam, state: BeamState) -> float:
    """Elastic strain energy [J] (2-point Gauss integration)."""
    eps = raw_gauss_strains(beam, state, np.arange(beam.n_elements)) - beam._eps0
    return 0.5 * float(np.einsum("egi,eij,egj,g,eg->", eps, beam.stiffness, eps, K.WK,
                                 beam._jk))


def linear_momentum(beam: Beam, state: BeamState) -> np.ndarray:
    """Linear momentum (3,) [kg m/s]."""
    wj, _, v, w, c, _ = _mass_points(beam, state)
    p = (wj[..., None] * beam._sec_m[:, None, None] * (v + np.cross(w, c))).sum((0, 1))
    lm, lc, _, lw = _lumped(beam, state)
    return p + (lm[:, None] * (state.vel + np.cross(lw, lc))).sum(0)


def angular_momentum(beam: Beam, state: BeamState) -> np.ndarray:
    """Angular momentum (3,) about the frame origin [kg m^2/s]."""
    wj, x, v, w, c, js = _mass_points(beam, state)
    m = beam._sec_m[:, None, None]
    p = m * (v + np.cross(w, c))
    h = np.cross(x, p) + np.einsum("egij,egj->egi", js, w) + m * np.cross(c, v)
    lm, lc, ljs, lw = _lumped(beam, state)
    pl = lm[:, None] * (state.vel + np.cross(lw, lc))
    hl = np.cross(state.pos, pl) + np.einsum("nij,nj->ni", ljs, lw) + \
        lm[:, None] * np.cross(lc, state.vel)
    return (wj[..., None] * h).sum((0, 1)) + hl.sum(0)
