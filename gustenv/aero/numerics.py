"""The numerics of an unsteady UVLM solve, apart from its physics: one frozen, validated object.

:class:`UVLMNumerics` is made of three strategies — how the bound circulation is found
(:class:`DirectSolve` or :class:`RefinedSolve`), how the far field is evaluated
(:class:`FarField`) and what the later solves of a time step reuse (:class:`StepReuse`) —
plus the order of Γ̇. Every field is checked when the object is made, and a combination in
which a setting would have no effect raises. Presets: :meth:`UVLMNumerics.exact` (every
solve exact to round-off) and :meth:`UVLMNumerics.coupled` (the coupled simulation's
approximations, measured in ``benchmarks/bench_uvlm_accuracy.py``). Steady solves
(:meth:`gustenv.aero.UVLM.steady`, a steady start) are always exact.

Use::

    from dataclasses import replace
    num = replace(UVLMNumerics.coupled(), far_field=FarField(opening=0.0))
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["UVLMNumerics", "DirectSolve", "RefinedSolve", "FarField", "StepReuse",
           "PRECISIONS"]

#: Far-field precision names -> the dtype of the segment evaluation.
PRECISIONS = {"double": np.float64, "single": np.float32}


def _tolerance(name: str, value, unit: str = "m", allow_none: bool = True) -> None:
    """Raise unless ``value`` is a finite number >= 0 (or None where allowed)."""
    if value is None and allow_none:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
            or not (np.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0 [{unit}]"
                         f"{' or None' if allow_none else ''}; got {value!r}")


@dataclass(frozen=True)
class DirectSolve:
    """Γ from an LU of the current lattice's AIC, the bound velocity at the force points from
    a velocity matrix or summed directly (:class:`~gustenv.aero.circulation.BoundSystem`).

    Attributes
    ----------
    aic_reuse_tol : float or None
        The LU (and with it a bound velocity matrix) is reused while the lattice is within this
        [m] of a rigid motion of the lattice it was factored for (best-fit residual). 0: exact
        rigid motion only — exact. > 0: an approximation for a deforming lattice, error ∝ the
        residual (HALE FSI step, 2 mm: nodal loads within 4e-5). None: never reused.
    normal_tol : float or None
        With ``aic_reuse_tol`` > 0, also every panel normal within this angle [rad] of its
        rotated reference (a deflected flap turns its normals by the deflection while moving
        its vertices only deflection × flap chord). None: no such check.
    velocity_tol : float or None
        With ``aic_reuse_tol`` not None, a tighter tolerance [m] of the bound velocity matrix
        (rebuilt at the current geometry, without refactoring, when only it is exceeded; in
        [0, ``aic_reuse_tol``]). None: ``aic_reuse_tol``.
    lu_refinement : int
        With ``aic_reuse_tol`` 0 or None: for a deformed lattice, at most this many steps of
        iterative refinement with the last LU before factoring afresh (accepted at round-off,
        so exact). 0: factor every new geometry. Must be 0 with ``aic_reuse_tol`` > 0 (a
        fresh factorisation then becomes the reference).
    """

    aic_reuse_tol: float | None = 0.0
    normal_tol: float | None = None
    velocity_tol: float | None = None
    lu_refinement: int = 6

    def __post_init__(self):
        _tolerance("aic_reuse_tol", self.aic_reuse_tol)
        _tolerance("velocity_tol", self.velocity_tol)
        if self.normal_tol is not None:
            if not self.aic_reuse_tol:
                raise ValueError(f"normal_tol = {self.normal_tol!r} rad needs aic_reuse_tol > 0 "
                                 f"(got {self.aic_reuse_tol!r}): it only gates an approximate "
                                 f"LU reuse")
            if not 0.0 < float(self.normal_tol) < np.pi:
                raise ValueError(f"normal_tol must be in (0, pi) [rad] or None; got "
                                 f"{self.normal_tol!r}")
        if self.velocity_tol is not None:
            if self.aic_reuse_tol is None or self.velocity_tol > self.aic_reuse_tol:
                raise ValueError(f"velocity_tol must be in [0, aic_reuse_tol = "
                                 f"{self.aic_reuse_tol!r}] [m]; got {self.velocity_tol!r}")
        r = self.lu_refinement
        if isinstance(r, bool) or int(r) != r or r < 0:
            raise ValueError(f"lu_refinement must be an integer >= 0; got {r!r}")
        if r and self.aic_reuse_tol:
            raise ValueError(f"lu_refinement = {r!r} has no effect with aic_reuse_tol = "
                             f"{self.aic_reuse_tol!r} > 0 (a new geometry is factored to "
                             f"become the reference); set lu_refinement=0")


@dataclass(frozen=True)
class RefinedSolve:
    """The step's first solve refines Γ from the cached LU, whatever lattice it was factored
    for, against the bound rings evaluated in one far-field pass (:class:`FarField`) at all
    targets; later solves of the step are increments on it (:mod:`gustenv.aero.refined`).

    Attributes
    ----------
    refine_tol : float
        Relative size (> 0) of the last refinement correction accepted (of max |Γ|); after
        three passes without it the AIC is factored afresh.
    anchor_tol : float or None
        Largest rigid-fit residual [m] of a later solve's lattice from the step's first for an
        increment ``ΔΓ = LU⁻¹ Δb`` (None: every solve is a first solve).
    increment_tol : float or None
        The float32 velocity matrix that carries the increments of Γ to the force points is
        kept while the lattice is within this [m] of a rigid motion of the lattice it was
        built for (None: rebuilt for every first solve).
    """

    refine_tol: float = 1e-4
    anchor_tol: float | None = 1e-3
    increment_tol: float | None = None

    def __post_init__(self):
        if isinstance(self.refine_tol, bool) or not (np.isfinite(self.refine_tol)
                                                     and self.refine_tol > 0.0):
            raise ValueError(f"refine_tol must be finite and > 0; got {self.refine_tol!r}")
        _tolerance("anchor_tol", self.anchor_tol)
        _tolerance("increment_tol", self.increment_tol)


@dataclass(frozen=True)
class FarField:
    """Evaluation of the far wake (wake rows ≥ 1; with :class:`RefinedSolve` also the bound
    rings' pass) by :func:`gustenv.aero.farfield.far_wake_velocity`; the first wake row is
    evaluated exactly in the same ``precision`` (one compiled kernel per precision).

    Attributes
    ----------
    opening : float
        θ ≥ 0: a run of ring rows is merged into one for a block of 16 targets when its length
        is at most θ times its distance (error O(θ²) of the merged rows' contribution). 0:
        every row — exact. On the flexible HALE in turbulence θ = 0.25 keeps the far wake's
        velocity within 1e-4 m/s (6.5e-4 of its largest value), 2x faster.
    precision : {"double", "single"}
        Arithmetic of the segment evaluation (sums are double either way); "single": ~1e-6
        relative error, ~1.5x faster.
    """

    opening: float = 0.0
    precision: str = "double"

    def __post_init__(self):
        _tolerance("opening", self.opening, unit="-", allow_none=False)
        if self.precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {sorted(PRECISIONS)}; got "
                             f"{self.precision!r}")


@dataclass(frozen=True)
class StepReuse:
    """What the later solves of a time step (FSI sub-iterations) reuse from earlier ones, at
    the solve targets that moved at most a tolerance [m] since (None: recomputed every solve).

    Attributes
    ----------
    far_wake_tol : float or None
        The far wake (fixed in G within a step): its velocity is kept at every target within
        this of where it was computed, the others recomputed alone (error ≤ tol × the far
        wake's velocity gradient). 0: only unchanged targets — exact.
    near_wake_tol : float or None
        The first wake row (its strengths fixed within a step, its leading edge on the moving
        trailing edge): its velocity is kept while no target moved more than this (error ≤
        tol / the row length of the row's velocity).
    background_tol : float or None
        The background flow (sampled at one time within a step): kept at the targets within
        this (error ≤ tol × the flow's gradient).
    """

    far_wake_tol: float | None = 0.0
    near_wake_tol: float | None = None
    background_tol: float | None = None

    def __post_init__(self):
        for name in ("far_wake_tol", "near_wake_tol", "background_tol"):
            _tolerance(name, getattr(self, name))


@dataclass(frozen=True)
class UVLMNumerics:
    """The numerical strategies of :class:`gustenv.aero.UVLM` (module docstring).

    Attributes
    ----------
    bound : DirectSolve or RefinedSolve
    far_field : FarField
    reuse : StepReuse
    gamma_dot_order : {1, 2}
        Backward-difference order of Γ̇ in the unsteady force.
    """

    bound: DirectSolve | RefinedSolve = field(default_factory=DirectSolve)
    far_field: FarField = field(default_factory=FarField)
    reuse: StepReuse = field(default_factory=StepReuse)
    gamma_dot_order: int = 2

    def __post_init__(self):
        for name, kinds in (("bound", (DirectSolve, RefinedSolve)), ("far_field", (FarField,)),
                            ("reuse", (StepReuse,))):
            if not isinstance(getattr(self, name), kinds):
                raise ValueError(f"{name} must be one of "
                                 f"{[k.__name__ for k in kinds]}; got {getattr(self, name)!r}")
        if self.gamma_dot_order not in (1, 2) or isinstance(self.gamma_dot_order, bool):
            raise ValueError(f"gamma_dot_order must be 1 or 2; got {self.gamma_dot_order!r}")

    @classmethod
    def exact(cls) -> "UVLMNumerics":
        """Every unsteady solve exact to round-off: direct LU (reused only after an exact rigid
        motion, refined to round-off otherwise), every far-wake row in double precision, the
        far wake's velocity kept only at unchanged targets."""
        return cls()

    @classmethod
    def coupled(cls) -> "UVLMNumerics":
        """The coupled simulation's numerics. Refined bound solves (refined to 1e-3 of max |Γ|,
        FSI sub-iterations as increments within 2 mm of a rigid motion of the step's first
        lattice, their velocity matrix kept within 50 mm), the far field and the first wake
        row in float32 (far-field rows merged at θ = 0.25), the far wake's velocity reused
        at targets that moved < 5 mm and the first wake row's while none moved > 1 mm. On
        the flexible HALE in regular von Kármán turbulence (``bench_uvlm_accuracy.py``) the
        root moments stay within 0.06 N m of exact solves over 40 open-loop steps (ranges
        288 / 113 N m) and 0.05–0.13 N m (median 0.09) over 60 steps of random elevator and
        aileron commands (5 sequences), against 0.03–0.07 N m between exact solves at FSI
        tolerance 1e-4 and 1e-6."""
        return cls(bound=RefinedSolve(refine_tol=1e-3, anchor_tol=2e-3, increment_tol=5e-2),
                   far_field=FarField(opening=0.25, precision="single"),
                   reuse=StepReuse(far_wake_tol=5e-3, near_wake_tol=1e-3))

    @classmethod
    def direct(cls) -> "UVLMNumerics":
        """:meth:`coupled` with direct bound solves: the LU reused within 20 mm of a rigid
        motion while no normal turned > 5e-3 rad, the bound velocity matrix within 5 mm (root
        moments within 0.063 / 0.092 N m of exact, same conditions)."""
        return cls(bound=DirectSolve(aic_reuse_tol=2e-2, normal_tol=5e-3, velocity_tol=5e-3,
                                     lu_refinement=0),
                   far_field=FarField(opening=0.25, precision="single"),
                   reuse=StepReuse(far_wake_tol=5e-3, near_wake_tol=1e-3))
