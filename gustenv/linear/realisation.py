"""Balanced state-space realisations of impulse responses (the eigensystem realisation
algorithm), with the order chosen by the Hankel singular values.

With Markov parameters ``Y_k = C A^(k-1) B`` (k >= 1) the block Hankel matrices

    H0[i, j] = Y_(i+j+1),    H1[i, j] = Y_(i+j+2),   i < r, j < s,

factor as ``H0 = O Q`` (observability times controllability). From the SVD
``H0 = U S V^T`` truncated to n, ERA (Juang & Pappa 1985) takes

    A = S^-1/2 U^T H1 V S^-1/2,   B = (S^1/2 V^T)[:, :m],   C = (U S^1/2)[:p, :],

a realisation whose finite-horizon observability and controllability Gramians are both
``S``: it is balanced, and truncating it at n is balanced truncation of the identified
system (Kung 1978; the singular values of H0 approximate the Hankel singular values, exactly
as r, s grow for a stable system). The a-priori error bound of balanced truncation,
``||G - G_n||_inf <= 2 sum_(i>n) sigma_i`` (Glover 1984), picks the order. Inputs and outputs
are scaled to comparable units first (``input_scale``, ``output_scale``), because the SVD
weighs channels by their numbers.

The block rows and columns need not be consecutive lags: with row lags ``t_i`` and column lags
``tau_j`` (both starting at 0 and 1 apart at first), ``H0[i, j] = Y_(t_i + tau_j + 1)`` still
factors as ``O Q`` with the rows ``C A^t_i`` and columns ``A^tau_j B`` and ``H1`` as
``O A Q`` (the generalised ERA of Juang, Cooper & Wright 1988). Consecutive lags over the
first seconds and sparser ones after keep the slow flight-dynamic modes (periods ~20 s) in a
Hankel matrix of a few thousand rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from gustenv.errors import ModelOrderError, UnstableModelError

__all__ = ["Realisation", "era", "order_for_bound", "lag_set", "balanced_truncation",
           "check_stable", "modal_form"]


@dataclass(frozen=True)
class Realisation:
    """A discrete-time state-space model from ERA.

    Attributes
    ----------
    A, B, C : arrays (n, n), (n, m), (p, n)
        In physical units (the scalings undone).
    hankel_singular_values : (min(r p, s m),)
        Singular values of the scaled Hankel matrix, descending.
    error_bound : float
        ``2 sum_(i > n) sigma_i`` in scaled units, the balanced-truncation bound on the
        H-infinity norm of the error of the scaled system.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    hankel_singular_values: np.ndarray
    error_bound: float


def order_for_bound(sigma: np.ndarray, rtol: float) -> int:
    """The smallest n with ``2 sum_(i > n) sigma_i <= rtol * sigma_1``: the balanced-
    truncation bound on the H-infinity error, relative to the largest Hankel singular value
    (a lower bound of the H-infinity norm)."""
    if not (np.isfinite(rtol) and 0 < rtol < 1):
        raise ValueError(f"rtol must be in (0, 1); got {rtol}")
    tail = np.concatenate([np.cumsum(sigma[::-1])[::-1], [0.0]])   # tail[n] = sum_(i>=n)
    return int(np.flatnonzero(2.0 * tail <= rtol * sigma[0])[0])


def lag_set(last: int, dense: int, count: int) -> np.ndarray:
    """Lags 0 .. ``dense - 1``, then ``count - dense`` more spread evenly up to ``last``."""
    if last < 1 or dense < 1 or count < dense:
        raise ValueError(f"lag_set needs last >= 1 and 1 <= dense <= count; got {last}, "
                         f"{dense}, {count}")
    head = np.arange(min(dense, last + 1))
    tail = np.linspace(head[-1], last, count - head.size + 1)[1:]
    return np.unique(np.concatenate([head, np.round(tail).astype(int)]))


def era(Y: np.ndarray, *, order: int | None = None, rtol: float = 1e-3,
        input_scale=None, output_scale=None, row_lags=None, col_lags=None,
        stability_tol: float = 1e-9, check_stable: bool = True,
        dt: float = 1.0, threads: int = 1) -> Realisation:
    """Balanced realisation of Markov parameters ``Y`` (n_steps + 1, p, m) (``Y[0]`` is the
    feed-through, not used).

    Parameters
    ----------
    order : int, optional
        State dimension; default the smallest meeting ``rtol`` (:func:`order_for_bound`),
        lowered (with ``check_stable``) to the largest order whose realisation is stable.
    rtol : float
        Relative Hankel-singular-value error bound for the automatic order.
    input_scale, output_scale : (m,), (p,)
        Typical input and output magnitudes; default unit inputs and outputs normalised by
        their peak impulse response.
    row_lags, col_lags : int arrays, optional
        Lags of the Hankel block rows and columns (see the module docstring); default 200
        consecutive then 100 spread row lags over two thirds of the record, and 100 then 50
        column lags over the rest.
    stability_tol : float
        Eigenvalues with ``|z| > 1 + stability_tol`` are unstable.
    check_stable : bool
        Raise :class:`~gustenv.errors.UnstableModelError` for an unstable realisation.
    dt : float
        Time step [s] (for the growth rate the error reports).
    threads : int
        Threads for the stable-order search (the eigenvalue problems of the orders tried).

    Raises
    ------
    ModelOrderError
        ``order`` is not in 1 .. the Hankel matrix's rank.
    UnstableModelError
        The realisation has an eigenvalue outside the unit circle (with ``check_stable``).
    """
    Y = np.asarray(Y, dtype=float)
    if Y.ndim != 3 or Y.shape[0] < 4:
        raise ValueError(f"Y must be (n_steps + 1 >= 4, p, m); got {Y.shape}")
    if not np.all(np.isfinite(Y)):
        raise ValueError("Y has non-finite entries")
    n_t, p, m = Y.shape
    su = np.ones(m) if input_scale is None else np.asarray(input_scale, dtype=float)
    Ys = Y * su[None, None, :]
    if output_scale is None:
        peak = np.abs(Ys[1:]).max(axis=(0, 2))
        sy = np.where(peak > 0, peak, 1.0)
    else:
        sy = np.asarray(output_scale, dtype=float)
    if su.shape != (m,) or sy.shape != (p,) or np.any(su <= 0) or np.any(sy <= 0):
        raise ValueError(f"input_scale must be {m} and output_scale {p} positive numbers")
    Ys = Ys / sy[None, :, None]
    last = n_t - 3                       # H1 needs Y up to t + tau + 2 <= n_t - 1
    if row_lags is None:
        row_lags = lag_set(max(1, (2 * last) // 3), min(200, last), min(300, last))
    if col_lags is None:
        col_lags = lag_set(max(1, last - int(np.max(row_lags))), min(100, last),
                           min(150, last))
    tr, tc = np.asarray(row_lags, dtype=int), np.asarray(col_lags, dtype=int)
    if tr.min() < 0 or tc.min() < 0 or tr.max() + tc.max() > last:
        raise ValueError(f"row_lags + col_lags must stay within the record's {last} lags; got "
                         f"max {tr.max()} + {tc.max()}")
    r, s = tr.size, tc.size
    lag = tr[:, None] + tc[None, :]                                  # (r, s)
    H0 = Ys[lag + 1].transpose(0, 2, 1, 3).reshape(r * p, s * m)
    H1 = Ys[lag + 2].transpose(0, 2, 1, 3).reshape(r * p, s * m)
    U, sig, Vt = sla.svd(H0, full_matrices=False, lapack_driver="gesdd")
    rank = int(np.sum(sig > sig[0] * 1e-13))
    automatic = order is None
    if automatic:
        order = max(1, min(order_for_bound(sig, rtol), rank))
    if not isinstance(order, (int, np.integer)) or not 1 <= order <= rank:
        raise ModelOrderError(order, rank)

    # the order-n realisation's A is the leading n x n block of the largest one's: one
    # projection of H1 serves every order tried
    n0 = int(order)
    half0 = np.sqrt(sig[:n0])
    A0 = (U[:, :n0].T @ H1 @ Vt[:n0].T) / half0[:, None] / half0[None, :]

    def realise(n):
        half = half0[:n]
        B = (half[:, None] * Vt[:n, :m]) / su[None, :]
        C = sy[:, None] * (U[:p, :n] * half[None, :])
        return A0[:n, :n].copy(), B, C

    n = n0
    if check_stable and automatic:
        n = _largest_stable_order(A0, n0, stability_tol, threads)
    A, B, C = realise(n)
    if check_stable:
        globals()["check_stable"](A, stability_tol, dt)
    return Realisation(A, B, C, sig, float(2.0 * sig[n:].sum()))


def _largest_stable_order(A0: np.ndarray, n0: int, tol: float, threads: int = 1) -> int:
    """The first stable leading block of ``A0`` among the orders ``n0``, ``0.95 n0``,
    ``0.95^2 n0`` ... (each at least one less than the last; 1 if none is): the spurious
    modes ERA fits to noise and to truncated slow responses come with the small singular
    values. Each try is an n x n eigenvalue problem; ``threads`` of them run at a time (LAPACK
    releases the GIL), the answer the same. (Stability is not monotone in the order near the
    boundary — flexible HALE: stable at 608 and 577, unstable at 548 — so the sequence is
    scanned from the top, not bisected.)"""
    seq = [n0]
    while seq[-1] > 1:
        seq.append(max(1, min(seq[-1] - 1, int(0.95 * seq[-1]))))

    def stable(n):
        return np.abs(np.linalg.eigvals(A0[:n, :n].copy())).max() <= 1.0 + tol

    if threads <= 1:
        return next(n for n in seq if n == 1 or stable(n))
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(threads) as pool:
        for k in range(0, len(seq), threads):
            batch = seq[k:k + threads]
            for n, ok in zip(batch, pool.map(stable, batch)):
                if ok or n == 1:
                    return n
    return 1


def check_stable(A: np.ndarray, tol: float = 1e-9, dt: float = 1.0) -> None:
    """Raise :class:`~gustenv.errors.UnstableModelError` if ``A`` has ``|z| > 1 + tol``."""
    z = np.linalg.eigvals(A)
    bad = z[np.abs(z) > 1.0 + tol]
    if bad.size:
        raise UnstableModelError(bad, tol, dt)


def _psd_factor(W: np.ndarray) -> np.ndarray:
    """``L`` with ``L L^T = W`` for a symmetric positive semi-definite ``W`` (eigenvalues
    below round-off set to zero, never a failed Cholesky on a rank-deficient Gramian)."""
    lam, Q = sla.eigh(0.5 * (W + W.T))
    lam = np.where(lam > lam.max() * 1e-14, lam, 0.0)
    return Q * np.sqrt(lam)[None, :]


def balanced_truncation(A, B, C, *, order: int | None = None, rtol: float = 1e-3,
                        input_scale=None, output_scale=None, dt: float = 1.0) -> Realisation:
    """Square-root balanced truncation of a stable discrete-time system.

    The Gramians solve ``Wc = A Wc A^T + B B^T`` and ``Wo = A^T Wo A + C^T C``
    (:func:`scipy.linalg.solve_discrete_lyapunov`, on the scaled system); with
    ``Lc Lc^T = Wc``, ``Lo Lo^T = Wo`` and ``Lo^T Lc = U S V^T`` the Hankel singular values
    are ``S`` and ``T = Lc V S^-1/2``, ``T^-1 = S^-1/2 U^T Lo^T`` balance the system
    (Laub et al. 1987). The truncated model is stable (Pernebo & Silverman 1982) and
    ``||G - G_n||_inf <= 2 sum_(i>n) sigma_i`` (Glover 1984).

    Raises
    ------
    UnstableModelError
        ``A`` is not stable (no finite Gramians).
    ModelOrderError
        ``order`` outside 1 .. the number of non-zero Hankel singular values.
    """
    A, B, C = (np.asarray(M, dtype=float) for M in (A, B, C))
    check_stable(A, 0.0, dt)
    su = np.ones(B.shape[1]) if input_scale is None else np.asarray(input_scale, float)
    sy = np.ones(C.shape[0]) if output_scale is None else np.asarray(output_scale, float)
    Bs, Cs = B * su[None, :], C / sy[:, None]
    Wc = sla.solve_discrete_lyapunov(A, Bs @ Bs.T)
    Wo = sla.solve_discrete_lyapunov(A.T, Cs.T @ Cs)
    Lc, Lo = _psd_factor(Wc), _psd_factor(Wo)
    U, sig, Vt = sla.svd(Lo.T @ Lc)
    rank = int(np.sum(sig > sig[0] * 1e-12))
    if order is None:
        order = max(1, order_for_bound(sig[:rank], rtol))
    if not isinstance(order, (int, np.integer)) or not 1 <= order <= rank:
        raise ModelOrderError(order, rank)
    n = int(order)
    half = 1.0 / np.sqrt(sig[:n])
    T = Lc @ Vt[:n].T * half[None, :]
    Ti = (U[:, :n] * half[None, :]).T @ Lo.T
    Ar = Ti @ A @ T
    check_stable(Ar, 1e-9, dt)
    return Realisation(Ar, (Ti @ Bs) / su[None, :], sy[:, None] * (Cs @ T), sig[:rank],
                       float(2.0 * sig[n:rank].sum()))


def modal_form(A, B, C, max_condition: float = 1e8):
    """The same system in real modal coordinates ``z = T^-1 x``: ``T^-1 A T`` is block
    diagonal (1 x 1 blocks for real eigenvalues, 2 x 2 for complex pairs;
    :func:`scipy.linalg.cdf2rdf`), so a time step costs O(n) instead of O(n^2).

    Returns ``(bands, Bm, Cm, T)``: ``bands`` (3, n) the diagonal, super- and sub-diagonal of
    ``T^-1 A T`` (``bands[1, i] = [i, i + 1]``, ``bands[2, i] = [i, i - 1]``; all else is
    zero), ``Bm = T^-1 B``, ``Cm = C T``.

    Raises
    ------
    ValueError
        The eigenvector matrix's condition number exceeds ``max_condition`` (a nearly
        defective ``A``: modal coordinates would amplify round-off).
    """
    A, B, C = (np.asarray(M, dtype=float) for M in (A, B, C))
    w, V = sla.eig(A)
    wr, T = sla.cdf2rdf(w, V)
    cond = float(np.linalg.cond(T))
    if not cond <= max_condition:
        raise ValueError(f"the eigenvectors of A have condition number {cond:.3g} > "
                         f"max_condition {max_condition:.3g}: no well-conditioned modal form")
    Ti = np.linalg.inv(T)
    Am = Ti @ A @ T
    n = A.shape[0]
    bands = np.zeros((3, n))
    bands[0] = np.diag(Am)
    bands[1, :-1] = np.diag(Am, 1)
    bands[2, 1:] = np.diag(Am, -1)
    return bands, Ti @ B, C @ T, T
