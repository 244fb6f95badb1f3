"""Real-arithmetic beam residual and its analytic consistent tangent (numba).

Same formulation, quadrature and small-angle branches as the complex-step kernels of
:mod:`gustenv.structure._kernels` (which stay as the reference the tests compare against:
residual to round-off, tangent to ~1e-12). One pass per element gives the residual and, on
request, the exact linearisation in all 18 element directions at once:

* positions enter through ``x'`` (stiffness) and the Newmark accelerations ``a = c1 dx``
  (inertia): closed-form columns as in :func:`_kernels.translational_columns`;
* a rotation increment ``dtheta_i`` of node ``i`` (``R_i = R_i^b exp(theta_i)``) turns the
  nodal triad by the spatial spin ``S_i dtheta_i``, ``S_i = R_i T(theta_i)``, and changes the
  spatial angular velocity and acceleration by ``Wd_i dtheta_i`` and ``Ad_i dtheta_i``
  (Newmark); per element, the relative CRVs ``phi_j = log(Lambda_r^T Lambda_j)`` change by
  ``T(phi_j)^-1 Lambda_j^T (dpsi_j - dpsi_r)``, the Gauss-point triad
  ``Lambda = Lambda_r exp(ph)`` by the spin ``dpsi_r + Lambda T(ph) dph``, and the curvature
  ``T(ph) ph'`` by ``T(ph) dph' + d(T(ph) a)/dph|_(a = ph') dph``. The 9 rotational
  directions of an element are carried as the columns of (3, 9) arrays through the element
  residual (forward mode, vectorised over directions).

Arrays: flat float64 / int64; shapes per function. No allocation inside the element loop;
:func:`element` is inlined into :func:`assemble` (residual 20 % faster, compilation ~4 s
longer, once: ``cache=True``). Small-vector algebra: :mod:`gustenv.structure._realmath`;
after editing it or :mod:`_fastmath`, touch this file (numba's cache does not see changes of
called functions in other modules).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gustenv.structure import _fastmath as fm
from gustenv.structure._kernels import DYNAMIC, EXTERNAL, GK, GM, INERTIA, MASSMODE, STIFF, WK, WM
from gustenv.structure._realmath import (
    cacc, cset, dtapply, madd, minv, mmul, mtrans, qexp, qlog, skew, tapply, tcoef, tcoef_deriv,
    tmat, xacc,
)


@njit(cache=True)
def inertia_lin(mass, c, js, a, w, al, jw, ja, dpsi, dc, dw, dal, djw, df, dm):
    """Add the linearisation of the inertia force and moment (per unit mass weight)
    ``f = m (a + al x c + w x (w x c))``, ``mo = Js al + w x (Js w) + m c x a`` to ``df``,
    ``dm`` (3, n), for triad spins ``dpsi``, offsets ``dc = -c x dpsi``, angular velocity and
    acceleration changes ``dw``, ``dal`` (``a`` fixed; ``Js = Lambda J Lambda^T``, ``jw = Js w``,
    ``ja = Js al``). ``djw`` is scratch."""
    sw = skew(w)
    sc = skew(c)
    xacc(c, dal, df, -mass)
    cacc(madd(skew(al), mmul(sw, sw), 1.0), dc, df, mass)
    cacc(madd(skew(fm.vcross(w, c)), mmul(sw, sc), 1.0), dw, df, -mass)
    cacc(madd(mmul(js, skew(al)), skew(ja), -1.0), dpsi, dm, 1.0)
    cacc(js, dal, dm, 1.0)
    cset(madd(mmul(js, sw), skew(jw), -1.0), dpsi, djw)
    cacc(js, dw, djw, 1.0)
    xacc(jw, dw, dm, -1.0)
    xacc(w, djw, dm, 1.0)
    xacc(a, dc, dm, -mass)


@njit(cache=True)
def _zero(a):
    for i in range(a.shape[0]):
        for k in range(a.shape[1]):
            a[i, k] = 0.0


@njit(cache=True, inline="always")
def element(xs, qs, acs, ws, als, sp, wd, ad, q0e, jk, eps0, cmat, jm, msec_m, msec_c, msec_j,
            grav, fdead, ffol, mode, has_ext, c1, want_jac, r, jt, wk):
    """Residual (18,) of one element into ``r`` and, with ``want_jac``, its tangent (18, 18)
    w.r.t. the node increments ``(dx, dtheta)`` into ``jt``.

    xs, acs (3, 3) trial positions and accelerations, ws, als (3, 3) spatial angular velocities
    and accelerations, qs (3, 4) rotations of the element nodes; sp, wd, ad (3, 3, 3) per node:
    the spatial spin, angular velocity and acceleration changes per rotation increment (zero
    for prescribed nodes); c1 = d(acceleration)/d(dx); wk (12, 3, 9) scratch. Other arguments
    as :func:`gustenv.structure._kernels.element_residual_fast`.
    """
    for k in range(18):
        r[k] = 0.0
    qm0 = fm.qmul((qs[0, 0], qs[0, 1], qs[0, 2], qs[0, 3]),
                  (q0e[0, 0], q0e[0, 1], q0e[0, 2], q0e[0, 3]))
    qm1 = fm.qmul((qs[1, 0], qs[1, 1], qs[1, 2], qs[1, 3]),
                  (q0e[1, 0], q0e[1, 1], q0e[1, 2], q0e[1, 3]))
    qm2 = fm.qmul((qs[2, 0], qs[2, 1], qs[2, 2], qs[2, 3]),
                  (q0e[2, 0], q0e[2, 1], q0e[2, 2], q0e[2, 3]))
    qrc = fm.qconj(qm1)
    p0 = qlog(fm.qmul(qrc, qm0))
    p2 = qlog(fm.qmul(qrc, qm2))
    x0, x1, x2 = (xs[0, 0], xs[0, 1], xs[0, 2]), (xs[1, 0], xs[1, 1], xs[1, 2]), \
        (xs[2, 0], xs[2, 1], xs[2, 2])
    dp0, dp2, dph_, ddph, dpsi = wk[0], wk[1], wk[2], wk[3], wk[4]
    if want_jac:
        for a in range(18):
            for b in range(18):
                jt[a, b] = 0.0
        # relative CRVs: d phi_j = T(phi_j)^-1 Lambda_j^T (dpsi_j - dpsi_r)
        a0, b0 = tcoef(p0)
        a2, b2 = tcoef(p2)
        m0 = mmul(minv(tmat(p0, a0, b0)), mtrans(fm.qmat(qm0)))
        m2 = mmul(minv(tmat(p2, a2, b2)), mtrans(fm.qmat(qm2)))
        _zero(dp0)
        _zero(dp2)
        cset(m0, sp[0], dp0[:, 0:3])
        cset(m0, sp[1], dp0[:, 3:6])
        cset(m2, sp[1], dp2[:, 3:6])
        cset(m2, sp[2], dp2[:, 6:9])
        for i in range(3):
            for k in range(3, 6):
                dp0[i, k] = -dp0[i, k]
                dp2[i, k] = -dp2[i, k]
    if mode & STIFF:
        for g in range(2):
            xi = GK[g]
            n0, n1, n2 = 0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)
            d0, d1, d2 = xi - 0.5, -2.0 * xi, xi + 0.5
            ph = fm.vadd(fm.vscale(n0, p0), fm.vscale(n2, p2))
            dph = fm.vadd(fm.vscale(d0, p0), fm.vscale(d2, p2))
            lam = fm.qmat(fm.qmul(qm1, qexp(ph)))
            dx = fm.vadd(fm.vadd(fm.vscale(d0, x0), fm.vscale(d1, x1)), fm.vscale(d2, x2))
            gam = fm.mtv(lam, dx)
            tal, tbe = tcoef(ph)
            kap = tapply(ph, dph, tal, tbe)
            ij = 1.0 / jk[g]
            e0 = gam[0] * ij - eps0[g, 0]
            e1 = gam[1] * ij - eps0[g, 1]
            e2 = gam[2] * ij - eps0[g, 2]
            e3 = kap[0] * ij - eps0[g, 3]
            e4 = kap[1] * ij - eps0[g, 4]
            e5 = kap[2] * ij - eps0[g, 5]
            s = (cmat[0, 0] * e0 + cmat[0, 1] * e1 + cmat[0, 2] * e2 + cmat[0, 3] * e3
                 + cmat[0, 4] * e4 + cmat[0, 5] * e5,
                 cmat[1, 0] * e0 + cmat[1, 1] * e1 + cmat[1, 2] * e2 + cmat[1, 3] * e3
                 + cmat[1, 4] * e4 + cmat[1, 5] * e5,
                 cmat[2, 0] * e0 + cmat[2, 1] * e1 + cmat[2, 2] * e2 + cmat[2, 3] * e3
                 + cmat[2, 4] * e4 + cmat[2, 5] * e5,
                 cmat[3, 0] * e0 + cmat[3, 1] * e1 + cmat[3, 2] * e2 + cmat[3, 3] * e3
                 + cmat[3, 4] * e4 + cmat[3, 5] * e5,
                 cmat[4, 0] * e0 + cmat[4, 1] * e1 + cmat[4, 2] * e2 + cmat[4, 3] * e3
                 + cmat[4, 4] * e4 + cmat[4, 5] * e5,
                 cmat[5, 0] * e0 + cmat[5, 1] * e1 + cmat[5, 2] * e2 + cmat[5, 3] * e3
                 + cmat[5, 4] * e4 + cmat[5, 5] * e5)
            nf = fm.mv(lam, (s[0], s[1], s[2]))
            mm = fm.mv(lam, (s[3], s[4], s[5]))
            xn = fm.vcross(dx, nf)
            w = WK[g]
            for k in range(3):
                r[k] += w * d0 * nf[k]
                r[3 + k] += w * (d0 * mm[k] - n0 * xn[k])
                r[6 + k] += w * d1 * nf[k]
                r[9 + k] += w * (d1 * mm[k] - n1 * xn[k])
                r[12 + k] += w * d2 * nf[k]
                r[15 + k] += w * (d2 * mm[k] - n2 * xn[k])
            if not want_jac:
                continue
            # rotational columns
            dg, dk, dn, dmo, dnf, dmm, dxn = wk[5], wk[6], wk[7], wk[8], wk[9], wk[10], wk[11]
            for i in range(3):
                for k in range(9):
                    dph_[i, k] = n0 * dp0[i, k] + n2 * dp2[i, k]
                    ddph[i, k] = d0 * dp0[i, k] + d2 * dp2[i, k]
            tm = tmat(ph, tal, tbe)
            cset(mmul(lam, tm), dph_, dpsi)
            for i in range(3):
                for k in range(3):
                    dpsi[i, 3 + k] += sp[1, i, k]
            cset(mmul(mtrans(lam), skew(dx)), dpsi, dg)
            dal, dbe = tcoef_deriv(ph)
            cset(tm, ddph, dk)
            cacc(dtapply(ph, dph, tal, tbe, dal, dbe), dph_, dk, 1.0)
            for k in range(9):
                ev = (dg[0, k] * ij, dg[1, k] * ij, dg[2, k] * ij,
                      dk[0, k] * ij, dk[1, k] * ij, dk[2, k] * ij)
                for i in range(3):
                    dn[i, k] = (cmat[i, 0] * ev[0] + cmat[i, 1] * ev[1] + cmat[i, 2] * ev[2]
                                + cmat[i, 3] * ev[3] + cmat[i, 4] * ev[4] + cmat[i, 5] * ev[5])
                    dmo[i, k] = (cmat[3 + i, 0] * ev[0] + cmat[3 + i, 1] * ev[1]
                                 + cmat[3 + i, 2] * ev[2] + cmat[3 + i, 3] * ev[3]
                                 + cmat[3 + i, 4] * ev[4] + cmat[3 + i, 5] * ev[5])
            cset(lam, dn, dnf)
            xacc(nf, dpsi, dnf, -1.0)
            cset(lam, dmo, dmm)
            xacc(mm, dpsi, dmm, -1.0)
            _zero(dxn)
            xacc(dx, dnf, dxn, 1.0)
            dd = (d0, d1, d2)
            nn_ = (n0, n1, n2)
            for j in range(3):
                for c in range(9):
                    col = 6 * (c // 3) + 3 + c % 3
                    for i in range(3):
                        jt[6 * j + i, col] += w * dd[j] * dnf[i, c]
                        jt[6 * j + 3 + i, col] += w * (dd[j] * dmm[i, c] - nn_[j] * dxn[i, c])
            # translational columns: A = lam C_NN lam^T / J, B = lam C_MN lam^T / J,
            # moment rows also skew(x') A - skew(n)
            cnn = (cmat[0, 0], cmat[0, 1], cmat[0, 2], cmat[1, 0], cmat[1, 1], cmat[1, 2],
                   cmat[2, 0], cmat[2, 1], cmat[2, 2])
            cmn = (cmat[3, 0], cmat[3, 1], cmat[3, 2], cmat[4, 0], cmat[4, 1], cmat[4, 2],
                   cmat[5, 0], cmat[5, 1], cmat[5, 2])
            lt = mtrans(lam)
            am = mmul(mmul(lam, cnn), lt)
            bm = mmul(mmul(lam, cmn), lt)
            cm = madd(mmul(skew(dx), am), skew(nf), -1.0 / ij)
            for j in range(3):
                for k in range(3):
                    f1 = w * dd[j] * dd[k] * ij
                    f2 = w * nn_[j] * dd[k] * ij
                    for a in range(3):
                        for b in range(3):
                            jt[6 * j + a, 6 * k + b] += f1 * am[3 * a + b]
                            jt[6 * j + 3 + a, 6 * k + b] += f1 * bm[3 * a + b] \
                                - f2 * cm[3 * a + b]
    if (mode & INERTIA) or ((mode & EXTERNAL) and has_ext):
        cb = (msec_c[0], msec_c[1], msec_c[2])
        jmat = (msec_j[0, 0], msec_j[0, 1], msec_j[0, 2], msec_j[1, 0], msec_j[1, 1],
                msec_j[1, 2], msec_j[2, 0], msec_j[2, 1], msec_j[2, 2])
        for g in range(3):
            xi = GM[g]
            n0, n1, n2 = 0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)
            ph = fm.vadd(fm.vscale(n0, p0), fm.vscale(n2, p2))
            lam = fm.qmat(fm.qmul(qm1, qexp(ph)))
            c = fm.mv(lam, cb)
            f = (0.0, 0.0, 0.0)
            m = (0.0, 0.0, 0.0)
            a = (0.0, 0.0, 0.0)
            w = (0.0, 0.0, 0.0)
            al = (0.0, 0.0, 0.0)
            jw = (0.0, 0.0, 0.0)
            ja = (0.0, 0.0, 0.0)
            if mode & INERTIA:
                a = fm.vadd(fm.vadd(fm.vscale(n0, (acs[0, 0], acs[0, 1], acs[0, 2])),
                                    fm.vscale(n1, (acs[1, 0], acs[1, 1], acs[1, 2]))),
                            fm.vscale(n2, (acs[2, 0], acs[2, 1], acs[2, 2])))
                w = fm.vadd(fm.vadd(fm.vscale(n0, (ws[0, 0], ws[0, 1], ws[0, 2])),
                                    fm.vscale(n1, (ws[1, 0], ws[1, 1], ws[1, 2]))),
                            fm.vscale(n2, (ws[2, 0], ws[2, 1], ws[2, 2])))
                al = fm.vadd(fm.vadd(fm.vscale(n0, (als[0, 0], als[0, 1], als[0, 2])),
                                     fm.vscale(n1, (als[1, 0], als[1, 1], als[1, 2]))),
                             fm.vscale(n2, (als[2, 0], als[2, 1], als[2, 2])))
                wb = fm.mtv(lam, w)
                alb = fm.mtv(lam, al)
                jw = fm.mv(lam, fm.mv(jmat, wb))
                ja = fm.mv(lam, fm.mv(jmat, alb))
                f = fm.vscale(msec_m, fm.vadd(fm.vadd(a, fm.vcross(al, c)),
                                              fm.vcross(w, fm.vcross(w, c))))
                m = fm.vadd(fm.vadd(ja, fm.vcross(w, jw)), fm.vscale(msec_m, fm.vcross(c, a)))
            fg = (0.0, 0.0, 0.0)
            ff = (0.0, 0.0, 0.0)
            mf = (0.0, 0.0, 0.0)
            ext = (mode & EXTERNAL) and has_ext
            if ext:
                fg = (msec_m * grav[0], msec_m * grav[1], msec_m * grav[2])
                ff = fm.mv(lam, (ffol[0], ffol[1], ffol[2]))
                mf = fm.mv(lam, (ffol[3], ffol[4], ffol[5]))
                cg = fm.vcross(c, fg)
                f = (f[0] - fg[0] - fdead[0] - ff[0], f[1] - fg[1] - fdead[1] - ff[1],
                     f[2] - fg[2] - fdead[2] - ff[2])
                m = (m[0] - cg[0] - fdead[3] - mf[0], m[1] - cg[1] - fdead[4] - mf[1],
                     m[2] - cg[2] - fdead[5] - mf[2])
            wj = WM[g] * jm[g]
            for k in range(3):
                r[k] += wj * n0 * f[k]
                r[3 + k] += wj * n0 * m[k]
                r[6 + k] += wj * n1 * f[k]
                r[9 + k] += wj * n1 * m[k]
                r[12 + k] += wj * n2 * f[k]
                r[15 + k] += wj * n2 * m[k]
            if not want_jac:
                continue
            dc, dw, dalp, djw, df, dm = wk[5], wk[6], wk[7], wk[8], wk[9], wk[10]
            for i in range(3):
                for k in range(9):
                    dph_[i, k] = n0 * dp0[i, k] + n2 * dp2[i, k]
            tal, tbe = tcoef(ph)
            cset(mmul(lam, tmat(ph, tal, tbe)), dph_, dpsi)
            for i in range(3):
                for k in range(3):
                    dpsi[i, 3 + k] += sp[1, i, k]
            _zero(dc)
            xacc(c, dpsi, dc, -1.0)
            _zero(df)
            _zero(dm)
            if mode & INERTIA:
                nn_ = (n0, n1, n2)
                for j in range(3):
                    for i in range(3):
                        for k in range(3):
                            dw[i, 3 * j + k] = nn_[j] * wd[j, i, k]
                            dalp[i, 3 * j + k] = nn_[j] * ad[j, i, k]
                js = mmul(mmul(lam, jmat), mtrans(lam))
                inertia_lin(msec_m, c, js, a, w, al, jw, ja, dpsi, dc, dw, dalp, djw, df, dm)
            if ext:
                xacc(ff, dpsi, df, 1.0)
                xacc(fg, dc, dm, 1.0)
                xacc(mf, dpsi, dm, 1.0)
            nn_ = (n0, n1, n2)
            for j in range(3):
                s = wj * nn_[j]
                for cc in range(9):
                    col = 6 * (cc // 3) + 3 + cc % 3
                    for i in range(3):
                        jt[6 * j + i, col] += s * df[i, cc]
                        jt[6 * j + 3 + i, col] += s * dm[i, cc]
            if (mode & INERTIA) and c1 != 0.0:
                c0_, c1_, c2_ = c[0], c[1], c[2]
                for j in range(3):
                    for k in range(3):
                        fj = wj * msec_m * c1 * nn_[j] * nn_[k]
                        for i in range(3):
                            jt[6 * j + i, 6 * k + i] += fj
                        jt[6 * j + 3, 6 * k + 1] += -fj * c2_
                        jt[6 * j + 3, 6 * k + 2] += fj * c1_
                        jt[6 * j + 4, 6 * k + 0] += fj * c2_
                        jt[6 * j + 4, 6 * k + 2] += -fj * c0_
                        jt[6 * j + 5, 6 * k + 0] += -fj * c1_
                        jt[6 * j + 5, 6 * k + 1] += fj * c0_


@njit(cache=True)
def gauss_strains(xs, qs, q0e, jk):
    """Raw strain measures ``[Lambda^T x', T(phi) phi']`` (B, before ``eps0`` is removed) at
    the 2 stiffness Gauss points of n elements, real arithmetic: the strains of
    :func:`element` (the complex counterpart is :func:`gustenv.structure._kernels.raw_strains`).

    xs (n, 3, 3) node positions [m], qs (n, 3, 4) nodal rotations, q0e (n, 3, 4) reference
    triads, jk (n, 2) ds/dxi at the Gauss points. Returns (n, 2, 6) [-, 1/m].
    """
    out = np.empty((xs.shape[0], 2, 6))
    for e in range(xs.shape[0]):
        qm0 = fm.qmul((qs[e, 0, 0], qs[e, 0, 1], qs[e, 0, 2], qs[e, 0, 3]),
                      (q0e[e, 0, 0], q0e[e, 0, 1], q0e[e, 0, 2], q0e[e, 0, 3]))
        qm1 = fm.qmul((qs[e, 1, 0], qs[e, 1, 1], qs[e, 1, 2], qs[e, 1, 3]),
                      (q0e[e, 1, 0], q0e[e, 1, 1], q0e[e, 1, 2], q0e[e, 1, 3]))
        qm2 = fm.qmul((qs[e, 2, 0], qs[e, 2, 1], qs[e, 2, 2], qs[e, 2, 3]),
                      (q0e[e, 2, 0], q0e[e, 2, 1], q0e[e, 2, 2], q0e[e, 2, 3]))
        qrc = fm.qconj(qm1)
        p0 = qlog(fm.qmul(qrc, qm0))
        p2 = qlog(fm.qmul(qrc, qm2))
        for g in range(2):
            xi = GK[g]
            n0, n2 = 0.5 * xi * (xi - 1.0), 0.5 * xi * (xi + 1.0)
            d0, d1, d2 = xi - 0.5, -2.0 * xi, xi + 0.5
            ph = fm.vadd(fm.vscale(n0, p0), fm.vscale(n2, p2))
            dph = fm.vadd(fm.vscale(d0, p0), fm.vscale(d2, p2))
            lam = fm.qmat(fm.qmul(qm1, qexp(ph)))
            x0 = (xs[e, 0, 0], xs[e, 0, 1], xs[e, 0, 2])
            x1 = (xs[e, 1, 0], xs[e, 1, 1], xs[e, 1, 2])
            x2 = (xs[e, 2, 0], xs[e, 2, 1], xs[e, 2, 2])
            gam = fm.mtv(lam, fm.vadd(fm.vadd(fm.vscale(d0, x0), fm.vscale(d1, x1)),
                                      fm.vscale(d2, x2)))
            ij = 1.0 / jk[e, g]
            for k in range(3):
                out[e, g, k] = gam[k] * ij
            tal, tbe = tcoef(ph)
            kap = tapply(ph, dph, tal, tbe)
            for k in range(3):
                out[e, g, 3 + k] = kap[k] * ij
    return out


@njit(cache=True)
def node_states(xb, qb, vb, ab, omb, alb, inc, presc, px, pq, pa, pw, pal, mode, dt, beta,
                gamma, want_jac):
    """Trial nodal states and their rotation sensitivities (real).

    Base state (nn, .) as in :func:`gustenv.structure._kernels.assemble`; px, pq, pa, pw, pal
    the prescribed trial positions, rotations, accelerations and spatial angular velocities
    and accelerations. Returns X, Q, A, W, AL (trial positions, rotations, accelerations,
    spatial angular velocities and accelerations) and, per node (nn, 3, 3), the spatial spin
    ``S = R T(theta)``, ``Wd = dW/dtheta`` and ``Ad = dAL/dtheta`` (zeros for prescribed
    nodes, and when not ``want_jac``).
    """
    nn = xb.shape[0]
    X = np.empty((nn, 3))
    Q = np.empty((nn, 4))
    A = np.zeros((nn, 3))
    W = np.zeros((nn, 3))
    AL = np.zeros((nn, 3))
    S = np.zeros((nn, 3, 3))
    WD = np.zeros((nn, 3, 3))
    AD = np.zeros((nn, 3, 3))
    c1 = 1.0 / (beta * dt * dt)
    h = dt * dt * (0.5 - beta)
    for i in range(nn):
        if presc[i]:
            for k in range(3):
                X[i, k], A[i, k], W[i, k], AL[i, k] = px[i, k], pa[i, k], pw[i, k], pal[i, k]
            for k in range(4):
                Q[i, k] = pq[i, k]
            continue
        qn = (qb[i, 0], qb[i, 1], qb[i, 2], qb[i, 3])
        th = (inc[i, 3], inc[i, 4], inc[i, 5])
        if mode & MASSMODE:
            rq = fm.qmat(qn)
            al = fm.mv(rq, th)
            for k in range(3):
                X[i, k] = xb[i, k]
                A[i, k] = inc[i, k]
                AL[i, k] = al[k]
            for k in range(4):
                Q[i, k] = qn[k]
            if want_jac:
                for a in range(3):
                    for b in range(3):
                        AD[i, a, b] = rq[3 * a + b]
            continue
        q = fm.qmul(qn, qexp(th))
        for k in range(4):
            Q[i, k] = q[k]
        for k in range(3):
            X[i, k] = xb[i, k] + inc[i, k]
        rq = fm.qmat(q)
        if want_jac:
            tal, tbe = tcoef(th)
            sm = mmul(rq, tmat(th, tal, tbe))
            for a in range(3):
                for b in range(3):
                    S[i, a, b] = sm[3 * a + b]
        if mode & DYNAMIC:
            for k in range(3):
                A[i, k] = c1 * (inc[i, k] - dt * vb[i, k] - h * ab[i, k])
            am = (c1 * (inc[i, 3] - dt * omb[i, 0] - h * alb[i, 0]),
                  c1 * (inc[i, 4] - dt * omb[i, 1] - h * alb[i, 1]),
                  c1 * (inc[i, 5] - dt * omb[i, 2] - h * alb[i, 2]))
            om = (omb[i, 0] + dt * ((1.0 - gamma) * alb[i, 0] + gamma * am[0]),
                  omb[i, 1] + dt * ((1.0 - gamma) * alb[i, 1] + gamma * am[1]),
                  omb[i, 2] + dt * ((1.0 - gamma) * alb[i, 2] + gamma * am[2]))
            w = fm.mv(rq, om)
            al = fm.mv(rq, am)
            for k in range(3):
                W[i, k] = w[k]
                AL[i, k] = al[k]
            if want_jac:
                # d(R om) = dpsi x (R om) + R d(om), d(om) = gamma dt c1 dtheta (same for alpha)
                kw = dt * gamma * c1
                sws = mmul(skew(w), sm)
                sas = mmul(skew(al), sm)
                for a in range(3):
                    for b in range(3):
                        WD[i, a, b] = kw * rq[3 * a + b] - sws[3 * a + b]
                        AD[i, a, b] = c1 * rq[3 * a + b] - sas[3 * a + b]
    return X, Q, A, W, AL, S, WD, AD


@njit(cache=True)
def lumped(x, q, a, w, al, lm, lc, lj, ffol, grav, mode, sp, wd, ad, c1, want_jac, r, jn, wk):
    """Residual (6,) of a node's lumped mass and follower nodal load into ``r`` (as
    :func:`gustenv.structure._kernels._lumped_residual`, real) and, with ``want_jac``, its
    tangent (6, 6) into ``jn``; sp, wd, ad (3, 3) the node's rotation sensitivities."""
    rq = fm.qmat((q[0], q[1], q[2], q[3]))
    av = (a[0], a[1], a[2])
    wv = (w[0], w[1], w[2])
    alv = (al[0], al[1], al[2])
    c = fm.mv(rq, (lc[0], lc[1], lc[2]))
    ljm = (lj[0, 0], lj[0, 1], lj[0, 2], lj[1, 0], lj[1, 1], lj[1, 2], lj[2, 0], lj[2, 1],
           lj[2, 2])
    js = mmul(mmul(rq, ljm), mtrans(rq))
    for k in range(6):
        r[k] = 0.0
    jw = fm.mv(js, wv)
    ja = fm.mv(js, alv)
    fg = (lm * grav[0], lm * grav[1], lm * grav[2])
    ff = fm.mv(rq, (ffol[0], ffol[1], ffol[2]))
    mf = fm.mv(rq, (ffol[3], ffol[4], ffol[5]))
    if mode & INERTIA:
        f = fm.vscale(lm, fm.vadd(fm.vadd(av, fm.vcross(alv, c)),
                                  fm.vcross(wv, fm.vcross(wv, c))))
        m = fm.vadd(fm.vadd(ja, fm.vcross(wv, jw)), fm.vscale(lm, fm.vcross(c, av)))
        for k in range(3):
            r[k] += f[k]
            r[3 + k] += m[k]
    if mode & EXTERNAL:
        cg = fm.vcross(c, fg)
        for k in range(3):
            r[k] -= fg[k]
        for k in range(3):
            r[3 + k] -= cg[k]
        for k in range(3):
            r[k] -= ff[k]
        for k in range(3):
            r[3 + k] -= mf[k]
    if not want_jac:
        return
    for i in range(6):
        for k in range(6):
            jn[i, k] = 0.0
    dc, djw, df, dm = wk[5][:, :3], wk[8][:, :3], wk[9][:, :3], wk[10][:, :3]
    _zero(dc)
    xacc(c, sp, dc, -1.0)
    _zero(df)
    _zero(dm)
    if mode & INERTIA:
        inertia_lin(lm, c, js, av, wv, alv, jw, ja, sp, dc, wd, ad, djw, df, dm)
        f = lm * c1
        for i in range(3):
            jn[i, i] += f
        jn[3, 1] += -f * c[2]
        jn[3, 2] += f * c[1]
        jn[4, 0] += f * c[2]
        jn[4, 2] += -f * c[0]
        jn[5, 0] += -f * c[1]
        jn[5, 1] += f * c[0]
    if mode & EXTERNAL:
        xacc(ff, sp, df, 1.0)
        xacc(fg, dc, dm, 1.0)
        xacc(mf, sp, dm, 1.0)
    for i in range(3):
        for k in range(3):
            jn[i, 3 + k] += df[i, k]
            jn[3 + i, 3 + k] += dm[i, k]


@njit(cache=True)
def assemble(xb, qb, vb, ab, omb, alb, inc, presc, px, pq, pa, pw, pal,
             conn, q0, jk, eps0, cmat, jm, mm, mc, mj, grav, fdead, ffol, ndead,
             lm, lc, lj, nfol, nflag, mode, dt, beta, gamma, want_jac):
    """Global residual (dead nodal loads ``ndead`` (nn, 6) included) and element/node tangent
    blocks, real arithmetic and the analytic tangent; otherwise as
    :func:`gustenv.structure._kernels.assemble` (the complex-step reference), with the
    prescribed state given by px, pq, pa, pw, pal (no velocities) and ``nflag`` the nodes
    with lumped mass (nodes with follower loads are added here).

    Returns r (nn*6,), jel (ne, 18, 18), jnode (nn, 6, 6) (zero columns where prescribed).
    """
    nn = xb.shape[0]
    ne = conn.shape[0]
    X, Q, A, W, AL, S, WD, AD = node_states(xb, qb, vb, ab, omb, alb, inc, presc, px, pq, pa,
                                            pw, pal, mode, dt, beta, gamma, want_jac)
    c1 = 1.0 if mode & MASSMODE else (1.0 / (beta * dt * dt) if mode & DYNAMIC else 0.0)
    r = np.zeros(nn * 6)
    for i in range(nn):
        for k in range(6):
            r[6 * i + k] = -ndead[i, k]
    jel = np.zeros((ne, 18, 18)) if want_jac else np.zeros((0, 18, 18))
    jnode = np.zeros((nn, 6, 6)) if want_jac else np.zeros((0, 6, 6))
    xs = np.empty((3, 3))
    qs = np.empty((3, 4))
    acs = np.empty((3, 3))
    ws = np.empty((3, 3))
    als = np.empty((3, 3))
    sp = np.empty((3, 3, 3))
    wd = np.empty((3, 3, 3))
    ad = np.empty((3, 3, 3))
    r0 = np.empty(18)
    wk = np.zeros((12, 3, 9))
    jdum = np.empty((18, 18))
    gnz = grav[0] != 0.0 or grav[1] != 0.0 or grav[2] != 0.0
    for e in range(ne):
        has_ext = gnz
        for k in range(6):
            if fdead[e, k] != 0.0 or ffol[e, k] != 0.0:
                has_ext = True
        for j in range(3):
            i = conn[e, j]
            for k in range(3):
                xs[j, k], acs[j, k], ws[j, k], als[j, k] = X[i, k], A[i, k], W[i, k], AL[i, k]
            for k in range(4):
                qs[j, k] = Q[i, k]
            if want_jac:
                for a in range(3):
                    for b in range(3):
                        sp[j, a, b], wd[j, a, b], ad[j, a, b] = \
                            S[i, a, b], WD[i, a, b], AD[i, a, b]
        jt = jel[e] if want_jac else jdum
        element(xs, qs, acs, ws, als, sp, wd, ad, q0[e], jk[e], eps0[e], cmat[e], jm[e], mm[e],
                mc[e], mj[e], grav, fdead[e], ffol[e], mode, has_ext, c1, want_jac, r0, jt, wk)
        for j in range(3):
            i = conn[e, j]
            for k in range(6):
                r[6 * i + k] += r0[6 * j + k]
            if want_jac and presc[i]:
                for m in range(18):
                    for k in range(6):
                        jt[m, 6 * j + k] = 0.0
    r6 = np.empty(6)
    for i in range(nn):
        if not nflag[i]:
            nz = False
            for k in range(6):
                if nfol[i, k] != 0.0:
                    nz = True
            if not nz:
                continue
        jn = jnode[i] if want_jac else jdum
        lumped(X[i], Q[i], A[i], W[i], AL[i], lm[i], lc[i], lj[i], nfol[i], grav, mode, S[i],
               WD[i], AD[i], c1, want_jac and not presc[i], r6, jn, wk)
        for k in range(6):
            r[6 * i + k] += r6[k]
    return r, jel, jnode
