"""Numba element kernels of the geometrically-exact beam (residuals and complex-step tangents).

Formulation (see also :mod:`gustenv.structure.beam`)
----------------------------------------------------
Total Lagrangian in positions, multiplicative in rotations. Nodal unknowns are the position
``x_i`` [m] and the rotation ``R_i`` (unit quaternion) that takes the reference nodal triad to the
current one, both in the frame the beam is defined in (A for statics, the inertial frame for
free flight). The material triad of element ``e`` at its node ``j`` is ``R_i Lambda0_ej``. Inside
an element the rotation field is interpolated objectively (Crisfield & Jelenic 1999): relative
CRVs ``phi_j = log(Lambda_r^T Lambda_j)`` to the middle node ``r`` are interpolated with the
quadratic shape functions, ``Lambda(xi) = Lambda_r exp(sum N_j phi_j)``. Strains in B:
``Gamma = Lambda^T x' - Gamma0``, ``K = T(phi) phi' - K0``; stress resultants
``[N; M] = C [Gamma; K]``.
Virtual work is tested with ``delta x = sum N_j dx_j`` and spatial spins
``delta theta = sum N_j dtheta_j``; this keeps the internal forces exactly in balance
(zero net force and moment, hence momentum conservation) and frame-invariant. Stiffness is
integrated with 2 Gauss points (reduced, no shear locking), inertia and distributed loads with 3.

Residual (per node, 6 rows: 3 forces, 3 spatial moments [N, N m]):
``r = f_internal + f_inertia - f_external``.

The unknown increments of a solve are ``dx_i`` and material rotation increments ``theta_i``
(``R_i = R_i^base exp(theta_i)``). The tangent ``dr/d(dx, theta)`` is computed here by complex
step on the element residual (exact to round-off), so every nonlinearity -- geometric
stiffness, follower loads, gravity with a CG offset, gyroscopic and Newmark terms -- is
included. The solvers use the real-arithmetic residual and analytic tangent of
:mod:`gustenv.structure._tangent` (~5x faster); :func:`assemble` here is the reference they
are tested against (``Assembler.evaluate(..., reference=True)``).

All arrays are flat float64 / int64 (complex128 only internally). Shapes are given per function.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gustenv.structure import _fastmath as fm
from gustenv.structure.rotations import (
    cross, crv_from_quat, matmul, matTvec, matvec, quat_conj, quat_from_crv, quat_mul, rotmat,
    tangent_crv,
)

# bit flags of ``mode``
STIFF = 1      # internal (elastic) forces
INERTIA = 2    # inertia forces from trial velocities/accelerations
EXTERNAL = 4   # gravity and distributed loads (element), follower nodal loads (node)
MASSMODE = 8   # trial state: accelerations = increments, zero velocities (mass matrix)
DYNAMIC = 16   # trial state from Newmark relations

GK = np.array([-1.0 / np.sqrt(3.0), 1.0 / np.sqrt(3.0)])
WK = np.array([1.0, 1.0])
GM = np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
WM = np.array([5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0])
H_CS = 1e-30  # complex-step size


@njit(cache=True)
def shape(xi):
    """Quadratic shape functions (nodes at xi = -1, 0, 1) and their xi-derivatives."""
    n = np.array([0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)])
    d = np.array([xi - 0.5, -2.0 * xi, xi + 0.5])
    return n, d


@njit(cache=True)
def _triads(qs, q0e):
    """Element material-triad quaternions at the 3 nodes and relative CRVs to the middle one."""
    qm = np.empty((3, 4), dtype=np.complex128)
    for j in range(3):
        qm[j] = quat_mul(qs[j], q0e[j].astype(np.complex128))
    qrc = quat_conj(qm[1])
    phi = np.zeros((3, 3), dtype=np.complex128)
    phi[0] = crv_from_quat(quat_mul(qrc, qm[0]))
    phi[2] = crv_from_quat(quat_mul(qrc, qm[2]))
    return qm, phi


@njit(inline="always", cache=True)
def _triads_stack(qs, q0e):
    """:func:`_triads` without allocation (tuples on the stack): the 3 nodal triad
    quaternions and the relative CRVs of the end nodes to the middle one."""
    qm0 = fm.qmul((qs[0, 0], qs[0, 1], qs[0, 2], qs[0, 3]),
                  (q0e[0, 0] + 0j, q0e[0, 1] + 0j, q0e[0, 2] + 0j, q0e[0, 3] + 0j))
    qm1 = fm.qmul((qs[1, 0], qs[1, 1], qs[1, 2], qs[1, 3]),
                  (q0e[1, 0] + 0j, q0e[1, 1] + 0j, q0e[1, 2] + 0j, q0e[1, 3] + 0j))
    qm2 = fm.qmul((qs[2, 0], qs[2, 1], qs[2, 2], qs[2, 3]),
                  (q0e[2, 0] + 0j, q0e[2, 1] + 0j, q0e[2, 2] + 0j, q0e[2, 3] + 0j))
    qrc = fm.qconj(qm1)
    return qm0, qm1, qm2, fm.qlog(fm.qmul(qrc, qm0)), fm.qlog(fm.qmul(qrc, qm2))


@njit(cache=True)
def raw_strains(xs, qs, q0e, jac):
    """Raw strain measures ``[Lambda^T x', T(phi) phi']`` at the 2 stiffness Gauss points.

    xs (3, 3) node positions, qs (3, 4) nodal rotations, q0e (3, 4) reference triads,
    jac (2,) ds/dxi. Returns (2, 6) complex.
    """
    qm, phi = _triads(qs, q0e)
    out = np.zeros((2, 6), dtype=np.complex128)
    for g in range(2):
        n, d = shape(GK[g])
        ph = n[0] * phi[0] + n[2] * phi[2]
        dph = d[0] * phi[0] + d[2] * phi[2]
        lam = rotmat(quat_mul(qm[1], quat_from_crv(ph)))
        dx = d[0] * xs[0] + d[1] * xs[1] + d[2] * xs[2]
        out[g, :3] = matTvec(lam, dx) / jac[g]
        out[g, 3:] = matvec(tangent_crv(ph), dph) / jac[g]
    return out


@njit(cache=True)
def _v(a, i):
    return (a[i, 0], a[i, 1], a[i, 2])


@njit(cache=True)
def _j3(j, v):
    """``j @ v`` for a real 3x3 matrix and a complex 3-tuple."""
    return (j[0, 0] * v[0] + j[0, 1] * v[1] + j[0, 2] * v[2],
            j[1, 0] * v[0] + j[1, 1] * v[1] + j[1, 2] * v[2],
            j[2, 0] * v[0] + j[2, 1] * v[1] + j[2, 2] * v[2])


@njit(cache=True)
def _c6(c, e0, e1, e2, e3, e4, e5):
    """``c @ e`` for a 6x6 matrix and a 6-vector given as scalars."""
    return (c[0, 0] * e0 + c[0, 1] * e1 + c[0, 2] * e2 + c[0, 3] * e3 + c[0, 4] * e4 + c[0, 5] * e5,
            c[1, 0] * e0 + c[1, 1] * e1 + c[1, 2] * e2 + c[1, 3] * e3 + c[1, 4] * e4 + c[1, 5] * e5,
            c[2, 0] * e0 + c[2, 1] * e1 + c[2, 2] * e2 + c[2, 3] * e3 + c[2, 4] * e4 + c[2, 5] * e5,
            c[3, 0] * e0 + c[3, 1] * e1 + c[3, 2] * e2 + c[3, 3] * e3 + c[3, 4] * e4 + c[3, 5] * e5,
            c[4, 0] * e0 + c[4, 1] * e1 + c[4, 2] * e2 + c[4, 3] * e3 + c[4, 4] * e4 + c[4, 5] * e5,
            c[5, 0] * e0 + c[5, 1] * e1 + c[5, 2] * e2 + c[5, 3] * e3 + c[5, 4] * e4 + c[5, 5] * e5)


@njit(cache=True)
def element_residual_fast(xs, qs, vs, acs, ws, als, q0e, jk, eps0, cmat, jm, msec_m, msec_c,
                          msec_j, grav, fdead, ffol, mode, has_ext, r):
    """Residual (18,) of one element for a trial state, written into ``r`` (complex).

    xs, vs, acs (3, 3): node positions, velocities, accelerations (spatial); qs (3, 4) nodal
    rotations; ws, als (3, 3) spatial angular velocities and accelerations; q0e (3, 4)
    reference triads; jk (2,), eps0 (2, 6), cmat (6, 6) stiffness in B; jm (3,) Jacobians at
    the mass points; msec_m mass per length, msec_c (3,) CG offset in B, msec_j (3, 3) inertia
    per length about the elastic axis in B; grav (3,) [m/s^2]; fdead (6,) dead force/moment per
    length in the frame of the solve; ffol (6,) follower force/moment per length in B.
    ``has_ext``: whether gravity or distributed loads act on this element (else the mass
    points are skipped in static mode). Allocation-free (tuples on the stack).
    """
    for k in range(18):
        r[k] = 0.0
    qm0, qm1, qm2, p0, p2 = _triads_stack(qs, q0e)
    x0, x1, x2 = _v(xs, 0), _v(xs, 1), _v(xs, 2)
    if mode & STIFF:
        for g in range(2):
            xi = GK[g]
            n0, n1, n2 = 0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)
            d0, d1, d2 = xi - 0.5, -2.0 * xi, xi + 0.5
            ph = fm.vadd(fm.vscale(n0, p0), fm.vscale(n2, p2))
            dph = fm.vadd(fm.vscale(d0, p0), fm.vscale(d2, p2))
            lam = fm.qmat(fm.qmul(qm1, fm.qexp(ph)))
            dx = fm.vadd(fm.vadd(fm.vscale(d0, x0), fm.vscale(d1, x1)), fm.vscale(d2, x2))
            gam = fm.mtv(lam, dx)
            kap = fm.tangent_apply(ph, dph)
            ij = 1.0 / jk[g]
            e0 = gam[0] * ij - eps0[g, 0]
            e1 = gam[1] * ij - eps0[g, 1]
            e2 = gam[2] * ij - eps0[g, 2]
            e3 = kap[0] * ij - eps0[g, 3]
            e4 = kap[1] * ij - eps0[g, 4]
            e5 = kap[2] * ij - eps0[g, 5]
            s0, s1, s2, s3, s4, s5 = _c6(cmat, e0, e1, e2, e3, e4, e5)
            nf = fm.mv(lam, (s0, s1, s2))
            mm = fm.mv(lam, (s3, s4, s5))
            xn = fm.vcross(dx, nf)
            w = WK[g]
            for k in range(3):
                r[k] += w * d0 * nf[k]
                r[3 + k] += w * (d0 * mm[k] - n0 * xn[k])
                r[6 + k] += w * d1 * nf[k]
                r[9 + k] += w * (d1 * mm[k] - n1 * xn[k])
                r[12 + k] += w * d2 * nf[k]
                r[15 + k] += w * (d2 * mm[k] - n2 * xn[k])
    if (mode & INERTIA) or ((mode & EXTERNAL) and has_ext):
        cb = (msec_c[0] + 0j, msec_c[1] + 0j, msec_c[2] + 0j)
        for g in range(3):
            xi = GM[g]
            n0, n1, n2 = 0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)
            ph = fm.vadd(fm.vscale(n0, p0), fm.vscale(n2, p2))
            lam = fm.qmat(fm.qmul(qm1, fm.qexp(ph)))
            c = fm.mv(lam, cb)
            f = (0j, 0j, 0j)
            m = (0j, 0j, 0j)
            if mode & INERTIA:
                a = fm.vadd(fm.vadd(fm.vscale(n0, _v(acs, 0)), fm.vscale(n1, _v(acs, 1))),
                            fm.vscale(n2, _v(acs, 2)))
                w = fm.vadd(fm.vadd(fm.vscale(n0, _v(ws, 0)), fm.vscale(n1, _v(ws, 1))),
                            fm.vscale(n2, _v(ws, 2)))
                al = fm.vadd(fm.vadd(fm.vscale(n0, _v(als, 0)), fm.vscale(n1, _v(als, 1))),
                             fm.vscale(n2, _v(als, 2)))
                wb = fm.mtv(lam, w)
                alb = fm.mtv(lam, al)
                jw = fm.mv(lam, _j3(msec_j, wb))
                ja = fm.mv(lam, _j3(msec_j, alb))
                f = fm.vscale(msec_m, fm.vadd(fm.vadd(a, fm.vcross(al, c)),
                                              fm.vcross(w, fm.vcross(w, c))))
                m = fm.vadd(fm.vadd(ja, fm.vcross(w, jw)), fm.vscale(msec_m, fm.vcross(c, a)))
            if (mode & EXTERNAL) and has_ext:
                fg = (msec_m * grav[0] + 0j, msec_m * grav[1] + 0j, msec_m * grav[2] + 0j)
                ff = fm.mv(lam, (ffol[0] + 0j, ffol[1] + 0j, ffol[2] + 0j))
                mf = fm.mv(lam, (ffol[3] + 0j, ffol[4] + 0j, ffol[5] + 0j))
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


@njit(cache=True)
def node_trial_into(xn, qn, vn, an, omn, aln, inc, mode, dt, beta, gamma, j, xs, qs, vs, acs,
                    ws, als):
    """Allocation-free :func:`node_trial`: writes the trial state into slot j of the arrays."""
    th = (inc[3], inc[4], inc[5])
    if mode & MASSMODE:
        rq = fm.qmat((qn[0] + 0j, qn[1] + 0j, qn[2] + 0j, qn[3] + 0j))
        al = fm.mv(rq, th)
        for k in range(3):
            xs[j, k] = xn[k]
            vs[j, k] = 0.0
            acs[j, k] = inc[k]
            ws[j, k] = 0.0
            als[j, k] = al[k]
        for k in range(4):
            qs[j, k] = qn[k]
        return
    q = fm.qmul((qn[0] + 0j, qn[1] + 0j, qn[2] + 0j, qn[3] + 0j), fm.qexp(th))
    for k in range(4):
        qs[j, k] = q[k]
    for k in range(3):
        xs[j, k] = xn[k] + inc[k]
    if mode & DYNAMIC:
        c1 = 1.0 / (beta * dt * dt)
        h = dt * dt * (0.5 - beta)
        for k in range(3):
            a = c1 * (inc[k] - dt * vn[k] - h * an[k])
            acs[j, k] = a
            vs[j, k] = vn[k] + dt * ((1.0 - gamma) * an[k] + gamma * a)
        am = (c1 * (inc[3] - dt * omn[0] - h * aln[0]), c1 * (inc[4] - dt * omn[1] - h * aln[1]),
              c1 * (inc[5] - dt * omn[2] - h * aln[2]))
        om = (omn[0] + dt * ((1.0 - gamma) * aln[0] + gamma * am[0]),
              omn[1] + dt * ((1.0 - gamma) * aln[1] + gamma * am[1]),
              omn[2] + dt * ((1.0 - gamma) * aln[2] + gamma * am[2]))
        rq = fm.qmat(q)
        w = fm.mv(rq, om)
        al = fm.mv(rq, am)
        for k in range(3):
            ws[j, k] = w[k]
            als[j, k] = al[k]
    else:
        for k in range(3):
            vs[j, k] = 0.0
            acs[j, k] = 0.0
            ws[j, k] = 0.0
            als[j, k] = 0.0


@njit(cache=True)
def translational_columns(xs, qs, q0e, jk, eps0, cmat, jm, msec_m, msec_c, mode, c1, jel):
    """Analytic tangent columns of the element residual w.r.t. the 9 nodal position increments.

    Writes ``jel[:, 6k:6k+3]`` (18 x 3 blocks, k = element node). The residual depends on the
    positions only through ``x'`` (stiffness) and the accelerations ``a = c1 dx`` (inertia; ``c1``
    = 1/(beta dt^2) in Newmark, 1 in the mass mode), so these columns are exact and cheap.
    Checked against finite differences in the tests.
    """
    for m in range(18):
        for k in range(3):
            for c in range(3):
                jel[m, 6 * k + c] = 0.0
    qm0, qm1, qm2, p0, p2 = _triads_stack(qs, q0e)
    lam = np.empty((3, 3))
    amat = np.empty((3, 3))
    bmat = np.empty((3, 3))
    if mode & STIFF:
        for g in range(2):
            xi = GK[g]
            nn_ = (0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0))
            dd = (xi - 0.5, -2.0 * xi, xi + 0.5)
            ph = fm.vadd(fm.vscale(nn_[0], p0), fm.vscale(nn_[2], p2))
            dph = fm.vadd(fm.vscale(dd[0], p0), fm.vscale(dd[2], p2))
            lt = fm.qmat(fm.qmul(qm1, fm.qexp(ph)))
            for a in range(3):
                for b in range(3):
                    lam[a, b] = lt[3 * a + b].real
            dx = np.zeros(3)
            for j in range(3):
                for a in range(3):
                    dx[a] += dd[j] * xs[j, a].real
            ij = 1.0 / jk[g]
            kap = fm.tangent_apply(ph, dph)
            eps = np.empty(6)
            for a in range(3):
                eps[a] = (lam[0, a] * dx[0] + lam[1, a] * dx[1] + lam[2, a] * dx[2]) * ij \
                    - eps0[g, a]
                eps[3 + a] = kap[a].real * ij - eps0[g, 3 + a]
            sig = np.zeros(6)
            for a in range(6):
                for b in range(6):
                    sig[a] += cmat[a, b] * eps[b]
            nf = np.zeros(3)
            for a in range(3):
                for b in range(3):
                    nf[a] += lam[a, b] * sig[b]
            # A = lam C_NG lam^T / J, B = lam C_MG lam^T / J (spatial)
            for a in range(3):
                for b in range(3):
                    sa = 0.0
                    sb = 0.0
                    for c in range(3):
                        for d in range(3):
                            sa += lam[a, c] * cmat[c, d] * lam[b, d]
                            sb += lam[a, c] * cmat[3 + c, d] * lam[b, d]
                    amat[a, b] = sa * ij
                    bmat[a, b] = sb * ij
            # skew(x') A - skew(n)
            sx = np.array([[0.0, -dx[2], dx[1]], [dx[2], 0.0, -dx[0]], [-dx[1], dx[0], 0.0]])
            sn = np.array([[0.0, -nf[2], nf[1]], [nf[2], 0.0, -nf[0]], [-nf[1], nf[0], 0.0]])
            cmat2 = np.empty((3, 3))
            for a in range(3):
                for b in range(3):
                    cmat2[a, b] = sx[a, 0] * amat[0, b] + sx[a, 1] * amat[1, b] + \
                        sx[a, 2] * amat[2, b] - sn[a, b]
            w = WK[g]
            for j in range(3):
                for k in range(3):
                    f1 = w * dd[j] * dd[k]
                    f2 = w * nn_[j] * dd[k]
                    for a in range(3):
                        for b in range(3):
                            jel[6 * j + a, 6 * k + b] += f1 * amat[a, b]
                            jel[6 * j + 3 + a, 6 * k + b] += f1 * bmat[a, b] - f2 * cmat2[a, b]
    if mode & INERTIA:
        for g in range(3):
            xi = GM[g]
            nn_ = (0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0))
            ph = fm.vadd(fm.vscale(nn_[0], p0), fm.vscale(nn_[2], p2))
            lt = fm.qmat(fm.qmul(qm1, fm.qexp(ph)))
            c = fm.mv(lt, (msec_c[0] + 0j, msec_c[1] + 0j, msec_c[2] + 0j))
            c0, c1_, c2 = c[0].real, c[1].real, c[2].real
            wj = WM[g] * jm[g] * msec_m * c1
            for j in range(3):
                for k in range(3):
                    f = wj * nn_[j] * nn_[k]
                    for a in range(3):
                        jel[6 * j + a, 6 * k + a] += f
                    # m skew(c) block (moment rows)
                    jel[6 * j + 3, 6 * k + 1] += -f * c2
                    jel[6 * j + 3, 6 * k + 2] += f * c1_
                    jel[6 * j + 4, 6 * k + 0] += f * c2
                    jel[6 * j + 4, 6 * k + 2] += -f * c0
                    jel[6 * j + 5, 6 * k + 0] += -f * c1_
                    jel[6 * j + 5, 6 * k + 1] += f * c0


@njit(cache=True)
def node_trial(xn, qn, vn, an, omn, aln, inc, mode, dt, beta, gamma):
    """Trial nodal state from an increment ``inc`` (6,) = (dx, theta) (complex).

    Returns x, q, v, a, w, alpha (spatial velocities/accelerations; the material angular
    velocity and acceleration are ``R^T w`` and ``R^T alpha``).
    """
    x = xn.astype(np.complex128) + inc[:3]
    q = quat_mul(qn.astype(np.complex128), quat_from_crv(inc[3:].copy()))
    z = np.zeros(3, dtype=np.complex128)
    if mode & MASSMODE:
        rq = rotmat(qn.astype(np.complex128))
        return (xn.astype(np.complex128), qn.astype(np.complex128), z, inc[:3].copy(), z.copy(),
                matvec(rq, inc[3:].copy()))
    if mode & DYNAMIC:
        c1 = 1.0 / (beta * dt * dt)
        a = c1 * (inc[:3] - dt * vn - dt * dt * (0.5 - beta) * an)
        v = vn + dt * ((1.0 - gamma) * an + gamma * a)
        am = c1 * (inc[3:] - dt * omn - dt * dt * (0.5 - beta) * aln)
        om = omn + dt * ((1.0 - gamma) * aln + gamma * am)
        rq = rotmat(q)
        return x, q, v, a, matvec(rq, om), matvec(rq, am)
    return x, q, z, z.copy(), z.copy(), z.copy()


@njit(cache=True)
def _node_state_all(xb, qb, vb, ab, omb, alb, inc, presc, px, pq, pv, pa, pw, pal,
                    mode, dt, beta, gamma):
    nn = xb.shape[0]
    X = np.empty((nn, 3), dtype=np.complex128)
    Q = np.empty((nn, 4), dtype=np.complex128)
    V = np.empty((nn, 3), dtype=np.complex128)
    A = np.empty((nn, 3), dtype=np.complex128)
    W = np.empty((nn, 3), dtype=np.complex128)
    AL = np.empty((nn, 3), dtype=np.complex128)
    for i in range(nn):
        if presc[i]:
            X[i], Q[i], V[i], A[i], W[i], AL[i] = px[i], pq[i], pv[i], pa[i], pw[i], pal[i]
        else:
            node_trial_into(xb[i], qb[i], vb[i], ab[i], omb[i], alb[i],
                            inc[i].astype(np.complex128), mode, dt, beta, gamma, i, X, Q, V, A,
                            W, AL)
    return X, Q, V, A, W, AL


@njit(cache=True)
def _lumped_residual(x, q, a, w, al, lm, lc, lj, ffol, grav, mode):
    """Residual (6,) of a node's lumped mass (inertia, gravity) and follower nodal load."""
    r = np.zeros(6, dtype=np.complex128)
    rq = rotmat(q)
    if mode & INERTIA:
        c = matvec(rq, lc.astype(np.complex128))
        js = matmul(matmul(rq, lj.astype(np.complex128)), rq.T.copy())
        f = lm * (a + cross(al, c) + cross(w, cross(w, c)))
        m = matvec(js, al) + cross(w, matvec(js, w)) + lm * cross(c, a)
        r[:3] += f
        r[3:] += m
    if mode & EXTERNAL:
        fg = lm * grav.astype(np.complex128)
        r[:3] -= fg
        r[3:] -= cross(matvec(rq, lc.astype(np.complex128)), fg)
        r[:3] -= matvec(rq, ffol[:3].astype(np.complex128))
        r[3:] -= matvec(rq, ffol[3:].astype(np.complex128))
    return r


@njit(cache=True)
def assemble(xb, qb, vb, ab, omb, alb, inc, presc, px, pq, pv, pa, pw, pal,
             conn, q0, jk, eps0, cmat, jm, mm, mc, mj, grav, fdead, ffol,
             lm, lc, lj, nfol, nflag, mode, dt, beta, gamma, want_jac):
    """Global residual and element/node tangent blocks for a trial increment.

    Base state (nn, .): xb, vb, ab (3), qb (4), omb, alb (3, material); inc (nn, 6) increments;
    presc (nn,) bool nodes whose trial state is prescribed (px.. pal); element data
    conn (ne, 3), q0 (ne, 3, 4), jk (ne, 2), eps0 (ne, 2, 6), cmat (ne, 6, 6), jm (ne, 3),
    mm (ne,), mc (ne, 3), mj (ne, 3, 3), grav (3,), fdead (ne, 6), ffol (ne, 6);
    nodal lm (nn,), lc (nn, 3), lj (nn, 3, 3) lumped mass/offset/inertia about the node, nfol
    (nn, 6) follower nodal loads in the nodal frame, nflag (nn,) bool nodes having any of these.

    Returns r (nn*6,), jel (ne, 18, 18), jnode (nn, 6, 6) (zeros where prescribed).
    """
    nn = xb.shape[0]
    ne = conn.shape[0]
    X, Q, V, A, W, AL = _node_state_all(xb, qb, vb, ab, omb, alb, inc, presc, px, pq, pv, pa,
                                        pw, pal, mode, dt, beta, gamma)
    r = np.zeros(nn * 6)
    jel = np.zeros((ne, 18, 18)) if want_jac else np.zeros((0, 18, 18))
    jnode = np.zeros((nn, 6, 6)) if want_jac else np.zeros((0, 6, 6))
    xs = np.empty((3, 3), dtype=np.complex128)
    qs = np.empty((3, 4), dtype=np.complex128)
    vs = np.empty((3, 3), dtype=np.complex128)
    acs = np.empty((3, 3), dtype=np.complex128)
    ws = np.empty((3, 3), dtype=np.complex128)
    als = np.empty((3, 3), dtype=np.complex128)
    r0 = np.empty(18, dtype=np.complex128)
    pinc = np.empty(6, dtype=np.complex128)
    gnz = grav[0] != 0.0 or grav[1] != 0.0 or grav[2] != 0.0
    for e in range(ne):
        has_ext = gnz
        for k in range(6):
            if fdead[e, k] != 0.0 or ffol[e, k] != 0.0:
                has_ext = True
        for j in range(3):
            i = conn[e, j]
            xs[j], qs[j], vs[j], acs[j], ws[j], als[j] = X[i], Q[i], V[i], A[i], W[i], AL[i]
        element_residual_fast(xs, qs, vs, acs, ws, als, q0[e], jk[e], eps0[e], cmat[e], jm[e],
                              mm[e], mc[e], mj[e], grav, fdead[e], ffol[e], mode, has_ext, r0)
        for j in range(3):
            i = conn[e, j]
            for k in range(6):
                r[6 * i + k] += r0[6 * j + k].real
        if not want_jac:
            continue
        if mode & (STIFF | INERTIA):
            c1 = 1.0 if mode & MASSMODE else (1.0 / (beta * dt * dt) if mode & DYNAMIC else 0.0)
            translational_columns(xs, qs, q0[e], jk[e], eps0[e], cmat[e], jm[e], mm[e], mc[e],
                                  mode if (mode & (DYNAMIC | MASSMODE)) else mode & ~INERTIA,
                                  c1, jel[e])
        for j in range(3):
            i = conn[e, j]
            if presc[i]:
                for m in range(18):
                    for k in range(3):
                        jel[e, m, 6 * j + k] = 0.0
                continue
            for k in range(3, 6):
                for kk in range(6):
                    pinc[kk] = inc[i, kk]
                pinc[k] += 1j * H_CS
                node_trial_into(xb[i], qb[i], vb[i], ab[i], omb[i], alb[i], pinc, mode, dt, beta,
                                gamma, j, xs, qs, vs, acs, ws, als)
                element_residual_fast(xs, qs, vs, acs, ws, als, q0[e], jk[e], eps0[e], cmat[e],
                                      jm[e], mm[e], mc[e], mj[e], grav, fdead[e], ffol[e], mode,
                                      has_ext, r0)
                for m in range(18):
                    jel[e, m, 6 * j + k] = r0[m].imag / H_CS
            xs[j], qs[j], vs[j], acs[j], ws[j], als[j] = X[i], Q[i], V[i], A[i], W[i], AL[i]
    for i in range(nn):
        if not nflag[i]:
            continue
        r0 = _lumped_residual(X[i], Q[i], A[i], W[i], AL[i], lm[i], lc[i], lj[i], nfol[i], grav,
                              mode)
        for k in range(6):
            r[6 * i + k] += r0[k].real
        if not want_jac or presc[i]:
            continue
        for k in range(6):
            pinc = inc[i].astype(np.complex128)
            pinc[k] += 1j * H_CS
            x, q, v, a, w, al = node_trial(xb[i], qb[i], vb[i], ab[i], omb[i], alb[i], pinc,
                                           mode, dt, beta, gamma)
            rp = _lumped_residual(x, q, a, w, al, lm[i], lc[i], lj[i], nfol[i], grav,
                              mode)
            for m in range(6):
                jnode[i, m, k] = rp[m].imag / H_CS
    return r, jel, jnode


@njit(cache=True)
def element_vectors(X, Q, V, A, W, AL, conn, q0, jk, eps0, cmat, jm, mm, mc, mj, grav, fdead,
                    ffol, mode):
    """Unassembled element residual vectors (ne, 18) for a given nodal state (real parts).

    X, V, A, W, AL (nn, 3) positions, velocities, accelerations, spatial angular velocities
    and accelerations; Q (nn, 4); element data as in :func:`assemble`.
    """
    ne = conn.shape[0]
    out = np.zeros((ne, 18))
    r = np.empty(18, dtype=np.complex128)
    xs = np.empty((3, 3), dtype=np.complex128)
    qs = np.empty((3, 4), dtype=np.complex128)
    vs = np.empty((3, 3), dtype=np.complex128)
    acs = np.empty((3, 3), dtype=np.complex128)
    ws = np.empty((3, 3), dtype=np.complex128)
    als = np.empty((3, 3), dtype=np.complex128)
    for e in range(ne):
        for j in range(3):
            i = conn[e, j]
            xs[j], qs[j], vs[j], acs[j], ws[j], als[j] = X[i], Q[i], V[i], A[i], W[i], AL[i]
        element_residual_fast(xs, qs, vs, acs, ws, als, q0[e], jk[e], eps0[e], cmat[e], jm[e],
                              mm[e], mc[e], mj[e], grav, fdead[e], ffol[e], mode, True, r)
        for k in range(18):
            out[e, k] = r[k].real
    return out


@njit(cache=True)
def gauss_triads(Q, conn, q0, pts):
    """Interpolated material triads (ne, n_pts, 3, 3) at the points ``pts`` (xi) of each
    element, for nodal rotations Q (nn, 4) (real)."""
    ne = conn.shape[0]
    out = np.zeros((ne, pts.shape[0], 3, 3))
    qs = np.empty((3, 4), dtype=np.complex128)
    for e in range(ne):
        for j in range(3):
            qs[j] = Q[conn[e, j]]
        qm, phi = _triads(qs, q0[e])
        for g in range(pts.shape[0]):
            n, _ = shape(pts[g])
            ph = n[0] * phi[0] + n[2] * phi[2]
            out[e, g] = rotmat(quat_mul(qm[1], quat_from_crv(ph))).real
    return out


@njit(cache=True)
def apply_increment(xb, qb, vb, ab, omb, alb, inc, dynamic, dt, beta, gamma):
    """State after increments ``inc`` (nn, 6) = (dx, theta) from a base state (real arrays).

    ``x = xb + dx``, ``q = qb exp(theta)`` (normalised); with ``dynamic`` also the Newmark
    accelerations and velocities, ``a = (dx - dt v - dt^2 (1/2 - beta) a_b) / (beta dt^2)``,
    ``v = v_b + dt ((1 - gamma) a_b + gamma a)``, and the same for the material angular ones.
    Returns pos, quat, vel, acc, omega, alpha (nn rows; the last four zeros without
    ``dynamic``). Same formulas as :func:`gustenv.structure.assembly.updated_state`.
    """
    nn = xb.shape[0]
    pos = np.empty((nn, 3))
    quat = np.empty((nn, 4))
    vel = np.zeros((nn, 3))
    acc = np.zeros((nn, 3))
    om = np.zeros((nn, 3))
    al = np.zeros((nn, 3))
    c1 = 1.0 / (beta * dt * dt)
    h = dt * dt * (0.5 - beta)
    for i in range(nn):
        t0, t1, t2 = inc[i, 3], inc[i, 4], inc[i, 5]
        t = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        half = 0.5 * t
        s = 0.5 - t * t / 48.0 if t < 1e-8 else np.sin(half) / t
        e0, e1, e2, e3 = np.cos(half), s * t0, s * t1, s * t2
        w1, x1, y1, z1 = qb[i, 0], qb[i, 1], qb[i, 2], qb[i, 3]
        q0 = w1 * e0 - x1 * e1 - y1 * e2 - z1 * e3
        q1 = w1 * e1 + x1 * e0 + y1 * e3 - z1 * e2
        q2 = w1 * e2 - x1 * e3 + y1 * e0 + z1 * e1
        q3 = w1 * e3 + x1 * e2 - y1 * e1 + z1 * e0
        n = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3] = q0 / n, q1 / n, q2 / n, q3 / n
        for k in range(3):
            pos[i, k] = xb[i, k] + inc[i, k]
            if dynamic:
                a = c1 * (inc[i, k] - dt * vb[i, k] - h * ab[i, k])
                acc[i, k] = a
                vel[i, k] = vb[i, k] + dt * ((1.0 - gamma) * ab[i, k] + gamma * a)
                b = c1 * (inc[i, 3 + k] - dt * omb[i, k] - h * alb[i, k])
                al[i, k] = b
                om[i, k] = omb[i, k] + dt * ((1.0 - gamma) * alb[i, k] + gamma * b)
    return pos, quat, vel, acc, om, al
