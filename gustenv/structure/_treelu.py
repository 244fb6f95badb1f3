"""Fill-free block LU of the beam tangent (numba): 6 x 6 node blocks, tree elimination order.

The tangent of a structure of 3-node beam elements couples two nodes only if they share an
element. When the elements form a tree (a wing, a T-tail aircraft: no closed loop of elements),
this node graph is chordal, and eliminating nodes in a *perfect elimination order* (each node,
when eliminated, has its remaining neighbours all coupled to each other -- the tips first,
working towards the root) creates no fill-in: the LU factors have the tangent's own block
pattern. Factorising then costs O(n_nodes) 6 x 6 block operations -- for the 65-node HALE about
a tenth of LAPACK's banded LU of the reordered matrix (half-bandwidth 41).

Pivoting is partial, within each 6 x 6 diagonal block (block Gaussian elimination, as for a
block-tridiagonal system). This is stable for the tangents of beam dynamics and statics
(stiffness plus mass, nearly symmetric and block diagonally dominant); Newton iterations
correct any residual error of the linear solve in any case.

Storage: ``blocks`` (n_blocks, 6, 6) holds every nonzero node block, ``slot`` indices address
them. Vectors are in free-DOF order (6 per free node, free nodes in node order).
"""

from __future__ import annotations

import numpy as np
from numba import njit


def elimination_order(n: int, pairs: np.ndarray) -> np.ndarray | None:
    """A perfect elimination order of the graph on ``n`` vertices with edges ``pairs``
    (m, 2), or None if there is none (the element graph has a loop). Greedy: repeatedly the
    vertex of least degree whose neighbours form a clique."""
    nbr = [set() for _ in range(n)]
    for a, b in pairs:
        if a != b:
            nbr[a].add(int(b))
            nbr[b].add(int(a))
    alive = set(range(n))
    order = []
    while alive:
        best = None
        for v in sorted(alive, key=lambda v: len(nbr[v])):
            nb = list(nbr[v])
            if all(nb[j] in nbr[nb[i]] for i in range(len(nb)) for j in range(i + 1, len(nb))):
                best = v
                break
        if best is None:
            return None
        order.append(best)
        alive.remove(best)
        for u in nbr[best]:
            nbr[u].discard(best)
        nbr[best] = set()
    return np.array(order, np.int64)


@njit(cache=True)
def _lu6(a, piv):
    """In-place LU with partial pivoting of a 6 x 6 block; returns False if singular."""
    for c in range(6):
        p = c
        big = abs(a[c, c])
        for r in range(c + 1, 6):
            if abs(a[r, c]) > big:
                big = abs(a[r, c])
                p = r
        piv[c] = p
        if big == 0.0:
            return False
        if p != c:
            for k in range(6):
                t = a[c, k]
                a[c, k] = a[p, k]
                a[p, k] = t
        inv = 1.0 / a[c, c]
        for r in range(c + 1, 6):
            a[r, c] *= inv
            f = a[r, c]
            if f != 0.0:
                for k in range(c + 1, 6):
                    a[r, k] -= f * a[c, k]
    return True


@njit(cache=True)
def _lu6_solve_vec(lu, piv, x):
    """Solve in place with the factors of :func:`_lu6`; ``x`` (6,)."""
    for c in range(6):
        p = piv[c]
        if p != c:
            t = x[c]
            x[c] = x[p]
            x[p] = t
    for r in range(1, 6):
        s = x[r]
        for k in range(r):
            s -= lu[r, k] * x[k]
        x[r] = s
    for r in range(5, -1, -1):
        s = x[r]
        for k in range(r + 1, 6):
            s -= lu[r, k] * x[k]
        x[r] = s / lu[r, r]


@njit(cache=True)
def _lu6_solve_mat(lu, piv, b):
    """Solve in place for the 6 columns of ``b`` (6, 6)."""
    for c in range(6):
        p = piv[c]
        if p != c:
            for k in range(6):
                t = b[c, k]
                b[c, k] = b[p, k]
                b[p, k] = t
    for r in range(1, 6):
        for k in range(r):
            f = lu[r, k]
            if f != 0.0:
                for col in range(6):
                    b[r, col] -= f * b[k, col]
    for r in range(5, -1, -1):
        for k in range(r + 1, 6):
            f = lu[r, k]
            if f != 0.0:
                for col in range(6):
                    b[r, col] -= f * b[k, col]
        inv = 1.0 / lu[r, r]
        for col in range(6):
            b[r, col] *= inv


@njit(cache=True)
def assemble_factor(jel, jnode, emap, nmap, nblk, order, dslot, lptr, lnbr, uslot, lslot,
                    pptr, pslot):
    """Scatter element/node tangent blocks into block storage and factorise.

    jel (ne, 18, 18), jnode (nn, 6, 6) (jnode may have 0 rows); emap (ne, 3, 3) slot of element
    block (a, b) or -1 (a prescribed node); nmap (nn,) slot of node i's diagonal or -1.
    order (nf,) free-node elimination order; dslot (nf,) diagonal slots; for the p-th
    eliminated node, later neighbours ``lnbr[lptr[p]:lptr[p+1]]`` with the slots of the
    blocks (k, i) ``uslot`` and (i, k) ``lslot``, and ``pslot[pptr[p]:pptr[p+1]]`` the slots of
    (i, j) for every ordered pair of later neighbours (row-major over the neighbour list).

    Returns (blocks (nblk, 6, 6), piv (nf, 6), ok, kmax): kmax the largest entry of the
    scattered element/node blocks; factors in place (diagonal slots:
    LU of the pivot block; (k, i): D^-1 A_ki; (i, k): the eliminated column A_ik).
    """
    blocks = np.zeros((nblk, 6, 6))
    kmax = 0.0
    ne = jel.shape[0]
    for e in range(ne):
        for a in range(3):
            for b in range(3):
                s = emap[e, a, b]
                if s < 0:
                    continue
                for r in range(6):
                    for c in range(6):
                        v = jel[e, 6 * a + r, 6 * b + c]
                        blocks[s, r, c] += v
                        if abs(v) > kmax:
                            kmax = abs(v)
    for i in range(jnode.shape[0]):
        s = nmap[i]
        if s < 0:
            continue
        for r in range(6):
            for c in range(6):
                v = jnode[i, r, c]
                blocks[s, r, c] += v
                if abs(v) > kmax:
                    kmax = abs(v)
    nf = order.shape[0]
    piv = np.zeros((nf, 6), np.int64)
    for p in range(nf):
        d = blocks[dslot[p]]
        if not _lu6(d, piv[p]):
            return blocks, piv, False, kmax
        n0, n1 = lptr[p], lptr[p + 1]
        for q in range(n0, n1):
            _lu6_solve_mat(d, piv[p], blocks[uslot[q]])
        m = n1 - n0
        for qi in range(m):
            lik = blocks[lslot[n0 + qi]]
            for qj in range(m):
                ukj = blocks[uslot[n0 + qj]]
                t = blocks[pslot[pptr[p] + qi * m + qj]]
                for r in range(6):
                    for c in range(6):
                        s = 0.0
                        for k in range(6):
                            s += lik[r, k] * ukj[k, c]
                        t[r, c] -= s
    return blocks, piv, True, kmax


@njit(cache=True)
def solve(blocks, piv, order, dslot, lptr, lnbr, uslot, lslot, rhs):
    """Solve with the factors of :func:`assemble_factor`; ``rhs`` (nf * 6,) free-DOF order."""
    nf = order.shape[0]
    y = rhs.copy().reshape(nf, 6)
    for p in range(nf):
        k = order[p]
        _lu6_solve_vec(blocks[dslot[p]], piv[p], y[k])
        for q in range(lptr[p], lptr[p + 1]):
            i = lnbr[q]
            lik = blocks[lslot[q]]
            for r in range(6):
                s = 0.0
                for c in range(6):
                    s += lik[r, c] * y[k, c]
                y[i, r] -= s
    for p in range(nf - 1, -1, -1):
        k = order[p]
        for q in range(lptr[p], lptr[p + 1]):
            j = lnbr[q]
            ukj = blocks[uslot[q]]
            for r in range(6):
                s = 0.0
                for c in range(6):
                    s += ukj[r, c] * y[j, c]
                y[k, r] -= s
    return y.reshape(nf * 6)


class TreePattern:
    """Block pattern and elimination schedule of a beam's free nodes (built once).

    Parameters
    ----------
    elements : (ne, 3) node indices; presc : (nn,) bool prescribed nodes.
    Use :meth:`build` (returns None when the element graph has a loop).
    """

    @classmethod
    def build(cls, elements: np.ndarray, presc: np.ndarray) -> "TreePattern | None":
        nn = presc.shape[0]
        free_nodes = np.nonzero(~presc)[0]
        fidx = -np.ones(nn, np.int64)
        fidx[free_nodes] = np.arange(free_nodes.size)
        pairs = []
        for el in elements:
            for a in range(3):
                for b in range(a + 1, 3):
                    i, j = fidx[el[a]], fidx[el[b]]
                    if i >= 0 and j >= 0 and i != j:
                        pairs.append((i, j))
        nf = free_nodes.size
        order = elimination_order(nf, np.array(pairs, np.int64).reshape(-1, 2))
        if order is None:
            return None
        self = cls()
        slot: dict = {}
        for i in range(nf):
            slot[(i, i)] = len(slot)
        for i, j in pairs:
            for key in ((i, j), (j, i)):
                if key not in slot:
                    slot[key] = len(slot)
        nbrs = [set() for _ in range(nf)]
        for i, j in pairs:
            nbrs[i].add(j)
            nbrs[j].add(i)
        rank = np.empty(nf, np.int64)
        rank[order] = np.arange(nf)
        lptr, lnbr, us, ls, pptr, ps = [0], [], [], [], [0], []
        for k in order:
            later = sorted(v for v in nbrs[k] if rank[v] > rank[k])
            for i in later:
                lnbr.append(i)
                us.append(slot[(k, i)])
                ls.append(slot[(i, k)])
            for i in later:
                for j in later:
                    ps.append(slot[(i, j)])  # exists: the order is a perfect elimination one
            lptr.append(len(lnbr))
            pptr.append(len(ps))
        ne = elements.shape[0]
        emap = -np.ones((ne, 3, 3), np.int64)
        for e, el in enumerate(elements):
            for a in range(3):
                for b in range(3):
                    i, j = fidx[el[a]], fidx[el[b]]
                    if i >= 0 and j >= 0:
                        emap[e, a, b] = slot[(i, j)]
        nmap = np.array([slot[(fidx[i], fidx[i])] if fidx[i] >= 0 else -1 for i in range(nn)],
                        np.int64)
        i64 = lambda v: np.array(v, np.int64)  # noqa: E731
        self.nblk = len(slot)
        self.order = order
        self.dslot = i64([slot[(k, k)] for k in order])
        self.lptr, self.lnbr, self.uslot, self.lslot = i64(lptr), i64(lnbr), i64(us), i64(ls)
        self.pptr, self.pslot = i64(pptr), i64(ps)
        self.emap, self.nmap = emap, nmap
        return self


class TreeLU:
    """Fill-free block LU of the free-DOF tangent; ``solve`` works in free-DOF order.

    Raises ``RuntimeError`` when a pivot block is singular.
    """

    def __init__(self, pat: TreePattern, jel: np.ndarray, jnode: np.ndarray):
        blocks, piv, ok, kmax = assemble_factor(
            jel, jnode, pat.emap, pat.nmap, pat.nblk, pat.order, pat.dslot, pat.lptr,
            pat.lnbr, pat.uslot, pat.lslot, pat.pptr, pat.pslot)
        if not ok:
            raise RuntimeError("singular tangent (zero pivot in a node block)")
        self._pat, self._blocks, self._piv = pat, blocks, piv
        self.kmax = float(kmax)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``K x = rhs`` (rhs in free-DOF order)."""
        p = self._pat
        return solve(self._blocks, self._piv, p.order, p.dslot, p.lptr, p.lnbr, p.uslot,
                     p.lslot, np.ascontiguousarray(rhs, dtype=np.float64))
