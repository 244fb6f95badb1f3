"""The common wind interface: every source is a :class:`WindField`.

``field.velocity(points, t)`` takes an (n, 3) array of points in frame G [m] and a time [s]
and returns the total wind velocity in G, (n, 3) [m/s]. Fields add: ``mean + gust`` is a field.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

__all__ = ["WindField", "UniformWind", "SumWind", "as_points", "as_time", "as_vector3"]


def as_points(points) -> np.ndarray:
    """Validate sample points: a finite float64 (n, 3) array in frame G [m]."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim == 1 and p.shape == (3,):
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3) (x, y, z in frame G); got {p.shape}")
    if not np.isfinite(p.sum()) and not np.all(np.isfinite(p)):   # cheap test first
        bad = int(np.flatnonzero(~np.all(np.isfinite(p), axis=1))[0])
        raise ValueError(f"points[{bad}] = {p[bad].tolist()} is not finite")
    return np.ascontiguousarray(p)


def as_vector3(value, name: str) -> np.ndarray:
    """Validate a 3-vector (velocity, direction ...): finite float64 of shape (3,)."""
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be 3 finite floats; got {value}")
    return v


def as_time(t) -> float:
    """Validate a sample time: a finite scalar [s]."""
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"time t must be a finite scalar in seconds; got {t!r}") from None
    if not np.isfinite(t):
        raise ValueError(f"time t must be finite; got {t}")
    return t


class WindField(ABC):
    """A wind velocity field in frame G."""

    @abstractmethod
    def velocity(self, points, t: float = 0.0) -> np.ndarray:
        """Total wind velocity at ``points`` (n, 3) [m] in G at time ``t`` [s] -> (n, 3) [m/s]."""

    def __add__(self, other: "WindField") -> "SumWind":
        if not isinstance(other, WindField):
            return NotImplemented
        return SumWind(self, other)

    def sample(self, x, y, z, t=(0.0,)):
        """Tabulate this field on a regular grid, returning a :class:`GridField`.

        ``x, y, z`` are uniform coordinates in G [m]; ``t`` the snapshot times [s].
        """
        from gustenv.wind.field import GridField
        from gustenv.wind.fileformat import check_axis

        x, y, z, t = (check_axis(n, a) for n, a in zip("xyzt", (x, y, z, t)))
        Z, Y, X = np.meshgrid(z, y, x, indexing="ij")
        pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
        data = np.empty((3, t.size) + X.shape, dtype=np.float32)
        for i, ti in enumerate(t):
            vel = self.velocity(pts, ti)
            for c in range(3):
                data[c, i] = vel[:, c].reshape(X.shape)
        return GridField(x, y, z, t, data[0], data[1], data[2],
                         source=type(self).__name__.lower())

    def save(self, path, *, x, y, z, t=(0.0,), **attrs):
        """Tabulate on a grid (see :meth:`sample`) and write it in the gustenv.wind format."""
        return self.sample(x, y, z, t).save(path, **attrs)


class UniformWind(WindField):
    """The same velocity everywhere and always (still air by default).

    Parameters
    ----------
    velocity : 3 floats
        Wind velocity in frame G [m/s]; ``(U, 0, 0)`` is a mean wind U blowing along +x.
    """

    def __init__(self, velocity=(0.0, 0.0, 0.0)):
        self.value = as_vector3(velocity, "UniformWind velocity [m/s]")

    def velocity(self, points, t: float = 0.0) -> np.ndarray:
        p = as_points(points)
        as_time(t)
        return np.broadcast_to(self.value, p.shape).copy()

    def save(self, path, *, x=(0.0,), y=(0.0,), z=(0.0,), t=(0.0,), **attrs):
        """Write as a field (a single grid point by default: uniform along every axis)."""
        return super().save(path, x=x, y=y, z=z, t=t, **attrs)

    def __repr__(self):
        return f"UniformWind(velocity={self.value.tolist()})"


class SumWind(WindField):
    """The sum of several wind fields (e.g. a mean wind plus a discrete gust)."""

    def __init__(self, *fields: WindField):
        flat = []
        for f in fields:
            if not isinstance(f, WindField):
                raise ValueError(f"SumWind takes WindField objects; got {type(f).__name__}")
            flat.extend(f.fields if isinstance(f, SumWind) else [f])
        if not flat:
            raise ValueError("SumWind needs at least one field")
        self.fields = tuple(flat)

    def velocity(self, points, t: float = 0.0) -> np.ndarray:
        p = as_points(points)
        out = self.fields[0].velocity(p, t)
        for f in self.fields[1:]:
            out = out + f.velocity(p, t)
        return out

    def __repr__(self):
        return " + ".join(repr(f) for f in self.fields)
