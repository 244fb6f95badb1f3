"""Fill-free block LU of the beam tangent (gustenv.structure._treelu)."""

import numpy as np
from structure_cases import cantilever
from test_dynamics import _t_structure

from gustenv.structure import Loads, reference_state
from gustenv.structure import _kernels as K
from gustenv.structure._treelu import TreeLU, TreePattern, elimination_order
from gustenv.structure.assembly import Assembler


def _tangent(asm, mode, seed=0):
    rng = np.random.default_rng(seed)
    st = reference_state(asm.beam)
    inc = 1e-2 * rng.standard_normal(6 * asm.beam.n_nodes)
    lo = Loads(gravity=[0, 0, -9.81]).resolved(asm.beam)
    r, mat = asm.evaluate(st, inc, lo, mode, 0.01, 0.25, 0.5)
    return st, inc, lo, mat.toarray()


def test_tree_lu_solves_like_a_dense_solver():
    """TreeLU solves as accurately as a dense LU (residual within 10x of LAPACK's, solution
    within 1e-14 cond(K) relative) for the dynamic tangent of a free T-structure (branches at
    shared nodes, lumped mass) and the static tangent of a clamped cantilever (prescribed node
    removed; EA / EI = 1e9, so cond ~ 1e12), for several right-hand sides."""
    cases = [(Assembler(_t_structure()), K.STIFF | K.INERTIA | K.EXTERNAL | K.DYNAMIC),
             (Assembler(cantilever(1.0, 6), (0,)), K.STIFF | K.EXTERNAL)]
    for asm, mode in cases:
        st, inc, lo, dense = _tangent(asm, mode)
        _, lu = asm.evaluate(st, inc, lo, mode, 0.01, 0.25, 0.5, want_jac="lu")
        assert isinstance(lu, TreeLU)
        rng = np.random.default_rng(1)
        for _ in range(3):
            b = rng.standard_normal(asm.n_free)
            x = np.linalg.solve(dense, b)
            xt = lu.solve(b)
            floor = 1e-15 * np.abs(dense).max() * np.abs(x).max() * asm.n_free
            assert np.linalg.norm(dense @ xt - b) <= 10 * np.linalg.norm(dense @ x - b) + floor
            cond = np.linalg.cond(dense)
            np.testing.assert_allclose(xt, x, rtol=0, atol=1e-14 * cond * np.abs(x).max())


def test_elimination_order_exists_for_trees_only():
    """A chain of 3-node elements and a star of branches have a perfect elimination order (no
    fill-in); a closed loop of four elements has none (three would close a triangle, which is chordal) (TreePattern.build returns None, and the
    assembler falls back to the banded LU)."""
    chain = np.array([[0, 1, 2], [2, 3, 4], [4, 5, 6]])
    assert elimination_order(7, _pairs(chain)) is not None
    star = np.array([[0, 1, 2], [0, 3, 4], [0, 5, 6], [6, 7, 8]])
    assert elimination_order(9, _pairs(star)) is not None
    loop = np.array([[0, 1, 2], [2, 3, 4], [4, 5, 6], [6, 7, 0]])
    assert elimination_order(8, _pairs(loop)) is None
    assert TreePattern.build(loop, np.zeros(8, bool)) is None


def _pairs(el):
    return np.array([(e[a], e[b]) for e in el for a in range(3) for b in range(a + 1, 3)])
