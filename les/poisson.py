"""Direct spectral pressure solver and the projection onto discretely divergence-free fields.

Divergence at the cell centres and pressure gradient at the nodes (half-staggered mesh):

    D(u) = δx I_y I_z u + I_x δy I_z v + I_x I_y δz w,
    G_x p = δx I_y I_z p,  G_y p = I_x δy I_z p,  G_z p = I_x I_y δz p,

with δ the staggered compact derivatives and I the mid-point interpolations (node → centre in
D, centre → node in G). Periodic in x and y, and with the wall-symmetric closures in z (u, v, p
even, w odd), every one of these operators is diagonal in the Fourier (x, y) × cosine (z)
basis of the centres, so D G is diagonal with eigenvalue

    −λ = −[ k'_x² T_y² T_z² + T_x² k'_y² T_z² + T_x² T_y² k'_z² ],

k' = ω'_stag(ω)/h and T = T_mid(ω) the staggered modified wavenumber and interpolation
transfer function. The solver transforms the divergence (DCT-II in z, FFT in x, y), divides
by −λ, transforms back and subtracts the gradient: the projected field has D(u) = 0 to
round-off. Modes with λ = 0 (the mean, and modes the interpolation annihilates) carry no
divergence and get zero pressure.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft

from les.compact import kprime_staggered, transfer_midpoint
from les.operators import Operators

__all__ = ["PressureSolver"]


class PressureSolver:
    """Spectral Poisson solver consistent with the compact operators.

    Parameters
    ----------
    ops : Operators
    """

    def __init__(self, ops: Operators):
        self.ops = ops
        g = ops.grid
        d = ops.decomp
        self.nxh = g.nx // 2 + 1
        # eigenvalues in the Y pencil of the spectral data: (z chunk of nz-1, ny, kx chunk)
        zs, _, xs = d.slices("y", nz=g.nz - 1, nx=self.nxh)
        wx = 2 * np.pi * np.arange(self.nxh)[xs] / g.nx
        wy = 2 * np.pi * np.fft.fftfreq(g.ny)
        wz = np.pi * np.arange(g.nz - 1)[zs] / (g.nz - 1)
        kx2 = (kprime_staggered(wx) / g.dx) ** 2
        ky2 = (kprime_staggered(wy) / g.dy) ** 2
        kz2 = (kprime_staggered(wz) / g.dz) ** 2
        tx2, ty2, tz2 = transfer_midpoint(wx) ** 2, transfer_midpoint(wy) ** 2, \
            transfer_midpoint(wz) ** 2
        lam = (kx2[None, None, :] * ty2[None, :, None] * tz2[:, None, None]
               + tx2[None, None, :] * ky2[None, :, None] * tz2[:, None, None]
               + tx2[None, None, :] * ty2[None, :, None] * kz2[:, None, None])
        scale = max(1.0 / g.dx ** 2, 1.0 / g.dy ** 2, 1.0 / g.dz ** 2)
        with np.errstate(divide="ignore"):
            self.inv_neg_lam = np.where(lam > 1e-13 * scale, -1.0 / np.where(lam > 0, lam, 1.0),
                                        0.0)

    def divergence(self, u, v, w):
        """Discrete divergence D(u) at the cell centres [1/s] (Z pencil, nz − 1 levels)."""
        o = self.ops
        uc = o.zop("i_nc", u, 1)
        vc = o.zop("i_nc", v, 1)
        wc = o.zop("d1_nc", w, -1)
        du, dv, dw = o.xy([uc, vc, wc], xkinds=["d1_nc", "i_nc", "i_nc"],
                          ykinds=["i_nc", "d1_nc", "i_nc"])
        return du + dv + dw

    def gradient(self, p):
        """Discrete pressure gradient G p at the nodes (Z pencils, nz levels)."""
        o = self.ops
        pz = o.zop("i_cn", p, 1)
        dpz = o.zop("d1_cn", p, 1)
        return o.xy([pz, pz, dpz], xkinds=["d1_cn", "i_cn", "i_cn"],
                    ykinds=["i_cn", "d1_cn", "i_cn"])

    def solve(self, rhs):
        """Solve D G p = rhs for p at the cell centres (Z pencils in, Z pencils out)."""
        g = self.ops.grid
        d = self.ops.decomp
        nzc = g.nz - 1
        a = sfft.dct(rhs, type=2, axis=0)
        a = d.y_to_x(d.z_to_y(a))
        a = sfft.rfft(a, axis=2)
        a = d.x_to_y(a)
        a = sfft.fft(a, axis=1)
        a *= self.inv_neg_lam
        a = sfft.ifft(a, axis=1)
        a = d.y_to_x(a, nx=self.nxh)
        a = sfft.irfft(a, n=g.nx, axis=2)
        a = d.y_to_z(d.x_to_y(a), nz=nzc)
        return sfft.idct(a, type=2, axis=0)

    def project(self, u, v, w):
        """Project the velocity onto the discretely divergence-free fields.

        Serial runs take :meth:`_project_spectral` (the same operators, fused in Fourier
        space); parallel runs compose :meth:`divergence`, :meth:`solve` and :meth:`gradient`.

        Returns
        -------
        u, v, w : ndarray
            Projected velocity (new arrays) [m/s].
        phi : ndarray
            The potential whose gradient was removed (pressure × time step) [m²/s].
        """
        if self.ops.decomp.serial:
            return self._project_spectral(u, v, w)
        phi = self.solve(self.divergence(u, v, w))
        gx, gy, gz = self.gradient(phi)
        return u - gx, v - gy, w - gz, phi

    def _xy_symbols(self, xkind: str, ykind: str) -> np.ndarray:
        """Symbol of an x operator times a y operator on the rfft2 layout (ny, nx//2 + 1)."""
        o = self.ops
        sx = o.ax.symbols[xkind]
        sy = o.ay.symbols[ykind]
        ny = o.grid.ny
        # the y symbol on all fftfreq wavenumbers: a real operator has S(−ω) = conj S(ω)
        full = np.concatenate([sy, np.conj(sy[1:(ny + 1) // 2][::-1])])
        return full[:, None] * sx[None, :]

    def _project_spectral(self, u, v, w):
        """Serial projection with the x–y operators applied in one 2D Fourier space.

        The divergence is assembled from the rfft2 of the three z-interpolated / z-derived
        components without transforming it back, solved, and the gradient is formed from the
        potential's spectrum (z operators commute with the x–y transforms), so the projection
        takes 3 forward and 4 inverse 2D transforms instead of the 7 forward and inverse
        pairs per field of the general path. Same discrete operators, equal to round-off.
        """
        o = self.ops
        g = o.grid
        if not hasattr(self, "_sym2"):
            self._sym2 = {k: self._xy_symbols(*k) for k in
                          (("d1_nc", "i_nc"), ("i_nc", "d1_nc"), ("i_nc", "i_nc"),
                           ("d1_cn", "i_cn"), ("i_cn", "d1_cn"), ("i_cn", "i_cn"))}
        S = self._sym2
        uc = o.zop("i_nc", u, 1)
        vc = o.zop("i_nc", v, 1)
        wc = o.zop("d1_nc", w, -1)
        div = sfft.rfft2(uc, axes=(1, 2)) * S["d1_nc", "i_nc"]
        div += sfft.rfft2(vc, axes=(1, 2)) * S["i_nc", "d1_nc"]
        div += sfft.rfft2(wc, axes=(1, 2)) * S["i_nc", "i_nc"]
        a = sfft.dct(div, type=2, axis=0)
        a *= self.inv_neg_lam
        phat = sfft.idct(a, type=2, axis=0)

        def zop_complex(kind, c):
            r = o.zop(kind, np.ascontiguousarray(c).view(np.float64), 1)
            return r.view(np.complex128)

        pz = zop_complex("i_cn", phat)
        dpz = zop_complex("d1_cn", phat)
        shape = (g.ny, g.nx)
        gx = sfft.irfft2(pz * S["d1_cn", "i_cn"], s=shape, axes=(1, 2))
        gy = sfft.irfft2(pz * S["i_cn", "d1_cn"], s=shape, axes=(1, 2))
        gz = sfft.irfft2(dpz * S["i_cn", "i_cn"], s=shape, axes=(1, 2))
        phi = sfft.irfft2(phat, s=shape, axes=(1, 2))
        return u - gx, v - gy, w - gz, phi
