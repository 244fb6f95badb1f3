"""States, loads and the sparse global assembly shared by the beam solvers.

Degrees of freedom: 6 per node, ``[dx, dy, dz, theta_x, theta_y, theta_z]`` (increments of the
position in the frame of definition [m], material rotation increments of the nodal triad [rad]).
Residual rows: nodal forces [N] and spatial moments [N m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.linalg.lapack import dgbtrf, dgbtrs
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.sparse.linalg import splu

from gustenv.structure import _kernels as K
from gustenv.structure import _tangent as KT
from gustenv.structure._treelu import TreeLU, TreePattern
from gustenv.structure.beam import Beam
from gustenv.structure.rotations import crv_from_quat, rotmat_rows, spatial_rows

__all__ = ["BeamState", "Loads", "Assembler", "reference_state"]


def _array(a, shape, name):
    arr = np.asarray(a, dtype=float)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}; got {arr.shape}")
    # the sum is finite when every entry is (a cheap test: loads are resolved per FSI
    # iteration); an overflowing sum of finite entries falls through to the exact check
    if not math.isfinite(arr.sum()) and not np.all(np.isfinite(arr)):
        idx = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"{name} has a non-finite value at index {tuple(int(i) for i in idx)}"
                         f" (row = node or element)")
    return arr


@dataclass(frozen=True, eq=False)
class BeamState:
    """State of a beam: nodal positions, rotations, and (for dynamics) their rates.

    Attributes
    ----------
    pos : (n_nodes, 3)
        Node positions [m] in the frame of the solve (A for statics, G for free flight).
    quat : (n_nodes, 4)
        Unit quaternions of the nodal rotations (reference triad -> current).
    vel, acc : (n_nodes, 3)
        Node velocities [m/s] and accelerations [m/s^2], same frame as ``pos``.
    omega, alpha : (n_nodes, 3)
        Material angular velocity [rad/s] and acceleration [rad/s^2] of each node
        (components in the rotated nodal frame; spatial ones are ``rotmats() @ omega``).
    time : float
        Time [s] (0 for statics).
    """

    pos: np.ndarray
    quat: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    time: float = 0.0

    def __post_init__(self):
        # C-contiguous arrays (no copy when they already are): the kernels then see one
        # array layout and numba compiles one specialisation of each, not two
        for name in ("pos", "quat", "vel", "acc", "omega", "alpha"):
            a = getattr(self, name)
            if isinstance(a, np.ndarray) and not a.flags.c_contiguous:
                object.__setattr__(self, name, np.ascontiguousarray(a))

    def rotmats(self) -> np.ndarray:
        """Nodal rotation matrices, (n_nodes, 3, 3)."""
        return rotmat_rows(np.ascontiguousarray(self.quat, dtype=float))

    def crv(self) -> np.ndarray:
        """Nodal rotation vectors (CRV, angle in [0, pi]) [rad], (n_nodes, 3)."""
        return np.array([crv_from_quat(q) for q in self.quat])

    def omega_spatial(self) -> np.ndarray:
        """Spatial angular velocities [rad/s], (n_nodes, 3)."""
        return spatial_rows(np.ascontiguousarray(self.quat, dtype=float),
                            np.ascontiguousarray(self.omega, dtype=float))

    def alpha_spatial(self) -> np.ndarray:
        """Spatial angular accelerations [rad/s^2], (n_nodes, 3)."""
        return spatial_rows(np.ascontiguousarray(self.quat, dtype=float),
                            np.ascontiguousarray(self.alpha, dtype=float))


def reference_state(beam: Beam) -> BeamState:
    """The undeformed state at rest."""
    nn = beam.n_nodes
    q = np.zeros((nn, 4))
    q[:, 0] = 1.0
    z = np.zeros((nn, 3))
    return BeamState(beam.nodes.copy(), q, z, z.copy(), z.copy(), z.copy(), 0.0)


@dataclass(frozen=True, eq=False)
class Loads:
    """External loads on a beam (all default to zero).

    Parameters
    ----------
    dead : (n_nodes, 6)
        Nodal forces [N] and moments [N m] fixed in the frame of the solve.
    follower : (n_nodes, 6)
        Nodal forces and moments in the nodal frame (they rotate with the node; at the
        reference state the nodal frame is A).
    distributed_dead : (n_elem, 6)
        Force [N/m] and moment [N m/m] per unit length fixed in the frame of the solve.
    distributed_follower : (n_elem, 6)
        Force and moment per unit length in each element's material frame B.
    gravity : (3,)
        Gravitational acceleration [m/s^2] in the frame of the solve (acts on all masses).
    """

    dead: np.ndarray | None = None
    follower: np.ndarray | None = None
    distributed_dead: np.ndarray | None = None
    distributed_follower: np.ndarray | None = None
    gravity: np.ndarray | None = None

    def resolved(self, beam: Beam) -> "Loads":
        """Loads with every field a validated float array of the right shape."""
        nn, ne = beam.n_nodes, beam.n_elements
        def get(v, shape, name):
            return np.zeros(shape) if v is None else _array(v, shape, name)
        return Loads(get(self.dead, (nn, 6), "dead"), get(self.follower, (nn, 6), "follower"),
                     get(self.distributed_dead, (ne, 6), "distributed_dead"),
                     get(self.distributed_follower, (ne, 6), "distributed_follower"),
                     get(self.gravity, (3,), "gravity"))

    def scaled(self, s: float) -> "Loads":
        """All loads times ``s`` (fields must be resolved)."""
        return Loads(s * self.dead, s * self.follower, s * self.distributed_dead,
                     s * self.distributed_follower, s * self.gravity)


@dataclass(eq=False)
class Assembler:
    """Kernel-ready arrays of a beam and the sparse pattern of its free DOFs.

    Parameters
    ----------
    beam : Beam
    prescribed : sequence of int
        Nodes whose state is prescribed (clamped); their 6 DOFs are removed.
    """

    beam: Beam
    prescribed: tuple = ()
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        b = self.beam
        nn, ne = b.n_nodes, b.n_elements
        self.presc = np.zeros(nn, dtype=np.bool_)
        self.presc[list(self.prescribed)] = True
        free = np.ones(6 * nn, bool)
        for i in self.prescribed:
            free[6 * i:6 * i + 6] = False
        self.free = free
        self.free_dofs = np.nonzero(free)[0]
        self.n_free = int(free.sum())
        gmap = -np.ones(6 * nn, np.int64)
        gmap[self.free_dofs] = np.arange(self.n_free)
        dofs_e = (6 * b.elements[:, :, None] + np.arange(6)).reshape(ne, 18)
        rows = np.concatenate([np.repeat(dofs_e, 18, axis=1).ravel(),
                               np.repeat((6 * np.arange(nn)[:, None] + np.arange(6)), 6,
                                         axis=1).ravel()])
        cols = np.concatenate([np.tile(dofs_e, (1, 18)).ravel(),
                               np.tile((6 * np.arange(nn)[:, None] + np.arange(6)),
                                       (1, 6)).ravel()])
        r, c = gmap[rows], gmap[cols]
        self._mask = (r >= 0) & (c >= 0)
        key = c[self._mask] * self.n_free + r[self._mask]
        ukey, self._inv = np.unique(key, return_inverse=True)
        self._indices = (ukey % self.n_free).astype(np.int32)
        colk = ukey // self.n_free
        self._indptr = np.searchsorted(colk, np.arange(self.n_free + 1)).astype(np.int32)
        self._nnz = ukey.size
        self._setup_banded(rows, cols, gmap)
        self._tree = TreePattern.build(b.elements, self.presc) if self.n_free else None
        self.nflag = (b._lm > 0) | np.any(b._lj != 0, axis=(1, 2))
        z3 = np.zeros((nn, 3))
        q = np.zeros((nn, 4))
        q[:, 0] = 1.0
        self._zero_presc = tuple(a.astype(complex) for a in (b.nodes, q, z3, z3, z3, z3))
        self._zero_presc_real = (b.nodes.copy(), q, z3, z3, z3, z3)
        self.lref = max(float(np.ptp(b.nodes, axis=0).max()), 1e-300)

    def _setup_banded(self, rows: np.ndarray, cols: np.ndarray, gmap: np.ndarray) -> None:
        """Reverse Cuthill-McKee node ordering and the map of tangent entries into LAPACK band
        storage (the tangent of a tree of beams is banded after reordering)."""
        b = self.beam
        nn = b.n_nodes
        el = b.elements
        pairs = np.concatenate([el[:, [0, 1]], el[:, [1, 2]], el[:, [0, 2]]])
        adj = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(nn, nn))
        adj = (adj + adj.T + sp.eye(nn)).tocsr()
        order = reverse_cuthill_mckee(adj, symmetric_mode=True)
        rank = np.empty(nn, np.int64)
        rank[order] = np.arange(nn)
        # new position of each free DOF: by node rank, then DOF within the node
        key = rank[self.free_dofs // 6] * 6 + self.free_dofs % 6
        perm = np.empty(self.n_free, np.int64)
        perm[np.argsort(key, kind="stable")] = np.arange(self.n_free)
        self._perm = perm                                  # free index -> banded index
        r = perm[gmap[rows][self._mask]]
        c = perm[gmap[cols][self._mask]]
        bw = int(np.abs(r - c).max()) if r.size else 0
        self.kl = self.ku = bw
        nrow = 2 * bw + bw + 1
        self._band_shape = (nrow, self.n_free)
        self._band_index = (bw + bw + r - c) * self.n_free + c

    def banded_lu(self, jel: np.ndarray, jnode: np.ndarray) -> "BandedLU":
        """LU factors (LAPACK gbtrf) of the free-DOF tangent from element and node blocks."""
        vals = np.concatenate([jel.ravel(), jnode.ravel()])[self._mask]
        ab = np.bincount(self._band_index, weights=vals,
                         minlength=self._band_shape[0] * self._band_shape[1])
        ab = ab.reshape(self._band_shape)
        return BandedLU(ab, self.kl, self.ku, self._perm, float(np.abs(vals).max()))

    def sparse(self, jel: np.ndarray, jnode: np.ndarray) -> sp.csc_matrix:
        """Assemble the free-DOF tangent (CSC) from element and node blocks."""
        vals = np.concatenate([jel.ravel(), jnode.ravel()])[self._mask]
        data = np.bincount(self._inv, weights=vals, minlength=self._nnz)
        return sp.csc_matrix((data, self._indices, self._indptr),
                             shape=(self.n_free, self.n_free))

    def evaluate(self, base: BeamState, inc: np.ndarray, loads: Loads, mode: int,
                 dt: float = 1.0, beta: float = 0.25, gamma: float = 0.5,
                 prescribed_state: tuple | None = None, want_jac: bool = True,
                 reference: bool = False):
        """Residual on all DOFs (n_nodes*6,) and the free-DOF tangent (or None).

        ``loads`` must be resolved. ``prescribed_state`` is the tuple
        ``(pos, quat, vel, acc, omega_spatial, alpha_spatial)`` (n_nodes rows) used for the
        prescribed nodes; default: the reference state at rest. ``want_jac="lu"`` returns the
        factorised tangent instead of the sparse matrix (:class:`~gustenv.structure._treelu.
        TreeLU` when the elements form a tree, else :class:`BandedLU` when the reordered
        half-bandwidth is <= 48, else :class:`SparseLU`).

        The residual is evaluated in real arithmetic and the tangent analytically
        (:mod:`~gustenv.structure._tangent`, 0.05 ms / 0.2 ms for the HALE); ``reference=True``
        uses the complex-step kernels of :mod:`~gustenv.structure._kernels` instead (the
        reference the tests compare against; ~5x slower).
        """
        b = self.beam
        inc = inc.reshape(-1, 6)
        if not inc.flags.c_contiguous:
            inc = np.ascontiguousarray(inc)
        if reference:
            ps = self._zero_presc if prescribed_state is None else \
                tuple(np.asarray(a, dtype=complex) for a in prescribed_state)
            nfol = loads.follower
            r, jel, jnode = K.assemble(
                base.pos, base.quat, base.vel, base.acc, base.omega, base.alpha, inc,
                self.presc, ps[0], ps[1], ps[2], ps[3], ps[4], ps[5],
                b.elements, b._q0, b._jk, b._eps0, b.stiffness, b._jm, b._sec_m, b._sec_c,
                b._sec_j, loads.gravity, loads.distributed_dead, loads.distributed_follower,
                b._lm, b._lc, b._lj, nfol, self.nflag | np.any(nfol != 0, axis=1),
                mode, float(dt), float(beta), float(gamma), bool(want_jac))
            r -= loads.dead.ravel()
        else:
            ps = self._zero_presc_real if prescribed_state is None else \
                tuple(np.asarray(a, dtype=float) for a in prescribed_state)
            r, jel, jnode = KT.assemble(
                base.pos, base.quat, base.vel, base.acc, base.omega, base.alpha, inc,
                self.presc, ps[0], ps[1], ps[3], ps[4], ps[5],
                b.elements, b._q0, b._jk, b._eps0, b.stiffness, b._jm, b._sec_m, b._sec_c,
                b._sec_j, loads.gravity, loads.distributed_dead, loads.distributed_follower,
                loads.dead, b._lm, b._lc, b._lj, loads.follower, self.nflag,
                mode, float(dt), float(beta), float(gamma), bool(want_jac))
        if not want_jac:
            return r, None
        if want_jac == "lu":
            # fill-free block LU when the elements form a tree (all aircraft here): 0.06 ms
            # for the HALE, against 0.58 ms LAPACK banded (half-bandwidth 41)
            if self._tree is not None:
                return r, TreeLU(self._tree, jel, jnode)
            # LAPACK banded LU for narrow bands (chains and small trees of beams): the flexible
            # HALE (390 DOFs, half-bandwidth 41) factorises in 0.66 ms banded vs 2.4 ms
            # SuperLU; at the benchmark T-tail's 53 the two are about even
            if self.kl <= 48:
                return r, self.banded_lu(jel, jnode)
            return r, SparseLU(self.sparse(jel, jnode))
        return r, self.sparse(jel, jnode)


class BandedLU:
    """Banded LU factorisation of the reordered tangent; ``solve`` works in free-DOF order.

    Raises ``RuntimeError`` when the tangent is singular.
    """

    def __init__(self, ab: np.ndarray, kl: int, ku: int, perm: np.ndarray, kmax: float):
        lu, piv, info = dgbtrf(ab, kl, ku)
        if info > 0:
            raise RuntimeError(f"singular tangent (zero pivot {info})")
        self._lu, self._piv, self.kl, self.ku, self._perm = lu, piv, kl, ku, perm
        self.kmax = kmax

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``K x = rhs`` (rhs in free-DOF order)."""
        b = np.empty_like(rhs)
        b[self._perm] = rhs
        x, info = dgbtrs(self._lu, self.kl, self.ku, b, self._piv)
        return x[self._perm]


class SparseLU:
    """SuperLU factorisation of the free-DOF tangent with the same interface as BandedLU."""

    def __init__(self, mat: sp.csc_matrix):
        self._lu = splu(mat)  # RuntimeError when singular
        self.kmax = float(abs(mat).max())

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``K x = rhs`` (rhs in free-DOF order)."""
        return self._lu.solve(rhs)


def _qmul_rows(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Row-wise Hamilton product of (n, 4) quaternion arrays."""
    w1, x1, y1, z1 = p.T
    w2, x2, y2, z2 = q.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=1)


def _qexp_rows(v: np.ndarray) -> np.ndarray:
    """Row-wise exponential map of (n, 3) CRVs to unit quaternions."""
    t = np.linalg.norm(v, axis=1)
    half = 0.5 * t
    small = t < 1e-8
    s = np.where(small, 0.5 - t * t / 48.0, np.sin(half) / np.where(small, 1.0, t))
    return np.column_stack([np.cos(half), s[:, None] * v])


def updated_state(base: BeamState, inc: np.ndarray, presc: np.ndarray,
                  prescribed_state: tuple | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Positions and quaternions after applying increments (prescribed nodes as given);
    :func:`~gustenv.structure._kernels.apply_increment` (the NumPy reference of the rotation
    update is :func:`_qmul_rows` / :func:`_qexp_rows`)."""
    inc = np.ascontiguousarray(inc.reshape(-1, 6), dtype=float)
    pos, quat = K.apply_increment(base.pos, base.quat, base.vel, base.acc, base.omega,
                                  base.alpha, inc, False, 1.0, 0.25, 0.5)[:2]
    if prescribed_state is not None:
        pos[presc] = prescribed_state[0][presc]
        quat[presc] = prescribed_state[1][presc]
    return pos, quat
