"""The background (ambient) flow seen by the lattice and its wake.

The aerodynamics knows nothing of the wind package: the background flow is any object with a
method ``velocity(points, t) -> (n, 3)`` (points (n, 3) in frame G [m], total velocity in G
[m/s]), a plain callable with that signature, or ``None`` for still air. All the points a
solve needs are sampled in *one* call; only when that call fails, or returns something
non-finite, is the offending point searched for, so the error can name the surface and the
panel or wake vertex. An error of the flow keeps its type (a wind field's
:class:`~gustenv.errors.FieldBoundsError` stays one): the offending point is added to it as a
note (PEP 678).
"""

from __future__ import annotations

from itertools import accumulate
from typing import Callable, Sequence

import numpy as np

__all__ = ["Background", "PointBlock"]


class PointBlock:
    """Points to sample plus a way to describe point ``i`` in an error message.

    Parameters
    ----------
    points : (n, 3) float64
        Points in G [m].
    describe : callable int -> str
        E.g. ``lambda i: f"wake vertex (row {i // 9}, column {i % 9}) of surface 'fin'"``.
    """

    __slots__ = ("points", "describe")

    def __init__(self, points: np.ndarray, describe: Callable[[int], str]):
        self.points = points
        self.describe = describe


class Background:
    """Uniform access to a background flow (``None``, object with ``velocity``, or callable).

    Parameters
    ----------
    flow : None, object with ``velocity(points, t)``, or callable ``(points, t) -> (n, 3)``
        Total ambient velocity in G [m/s].
    """

    def __init__(self, flow):
        if flow is None:
            self._f = None
        elif hasattr(flow, "velocity") and callable(flow.velocity):
            self._f = flow.velocity
        elif callable(flow):
            self._f = flow
        else:
            raise ValueError("background flow must be None, an object with a method "
                             "velocity(points, t) -> (n, 3), or such a callable; got "
                             f"{type(flow).__name__}")
        self.flow = flow

    @property
    def still(self) -> bool:
        """True for still air (``None``)."""
        return self._f is None

    def _call(self, pts: np.ndarray, t: float) -> np.ndarray:
        v = np.asarray(self._f(pts, t), dtype=np.float64)
        if v.shape != pts.shape:
            raise ValueError(f"background flow returned shape {v.shape} for {pts.shape[0]} "
                             f"points at t = {t!r} s; expected {pts.shape}")
        return v

    def sample(self, blocks: Sequence[PointBlock], t: float) -> list:
        """Velocities [m/s] at every block's points at time ``t`` [s], one call in all.

        Raises
        ------
        Exception
            The flow's own error, of its own type, with a note naming the first offending
            point (surface, panel or wake vertex), its position and the time.
        ValueError
            The flow returned a wrong shape or a non-finite velocity (the message names the
            first offending point).
        """
        sizes = [b.points.shape[0] for b in blocks]
        if self._f is None:
            return [np.zeros((n, 3)) for n in sizes]
        pts = np.concatenate([b.points for b in blocks]) if blocks else np.zeros((0, 3))
        v = self.sample_stacked(pts, blocks, t)
        ends = list(accumulate(sizes))
        return [v[e - n:e] for n, e in zip(sizes, ends)]

    def sample_stacked(self, points: np.ndarray, blocks: Sequence[PointBlock],
                       t: float) -> np.ndarray:
        """Velocities (n, 3) [m/s] at ``points``, the blocks' points stacked in order, at time
        ``t`` [s] (for a caller that keeps its points stacked: no concatenation or split).
        Raises as :meth:`sample`; the blocks only serve to name the offending point."""
        if self._f is None:
            return np.zeros(points.shape)
        try:
            v = self._call(points, t)
        except Exception as exc:  # noqa: BLE001 - re-raised below with the offending point
            self._locate_failure(blocks, t, exc)
            raise  # the flow failed on the batch but on no single point: original error
        if not np.isfinite(v.sum()):              # cheap test first; locate only on failure
            bad = ~np.isfinite(v).all(axis=1)
            if bad.any():
                i = int(np.argmax(bad))
                k, loc = self._block_of([b.points.shape[0] for b in blocks], i)
                raise ValueError(f"background flow is not finite at "
                                 f"{blocks[k].describe(loc)}, point {points[i].tolist()} m, "
                                 f"t = {t!r} s: velocity {v[i].tolist()}")
        return v

    @staticmethod
    def _block_of(sizes, i):
        edges = np.cumsum(sizes)
        k = int(np.searchsorted(edges, i, side="right"))
        return k, i - (int(edges[k - 1]) if k else 0)

    def _locate_failure(self, blocks, t, exc):
        """Re-raise the flow's error at the first point of ``blocks`` where it fails alone,
        its type intact, with a note naming that point."""
        for b in blocks:
            try:
                self._call(b.points, t)
                continue
            except Exception:  # noqa: BLE001 - narrow down to one point
                pass
            for i in range(b.points.shape[0]):
                try:
                    self._call(b.points[i:i + 1], t)
                except Exception as one:  # noqa: BLE001 - re-raised as it is, with a note
                    one.add_note(f"background flow failed at {b.describe(i)}, point "
                                 f"{b.points[i].tolist()} m, t = {t!r} s")
                    raise one from exc
