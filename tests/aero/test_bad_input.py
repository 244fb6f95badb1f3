"""Bad input gets a clear ValueError naming the surface and the panel (or wake vertex)."""

import numpy as np
import pytest

from gustenv.aero import UVLM, Lattice, SurfaceGrid

from aero_helpers import rectangular_wing, uniform_flow


def test_degenerate_panel_named():
    """A panel with two coincident vertices (zero-length edge) is rejected by name."""
    w = rectangular_wing(2.0, 1.0, 2, 3)
    v = w.vertices.copy()
    v[1, 2] = v[1, 1]
    with pytest.raises(ValueError,
                       match=r"surface 'wing': panel \(row 0, column 1\) is degenerate"):
        SurfaceGrid("wing", v)


def test_non_finite_vertex_and_velocity_named():
    """NaN positions and NaN vertex velocities name the surface and vertex."""
    w = rectangular_wing(2.0, 1.0, 2, 3)
    v = w.vertices.copy()
    v[2, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"surface 'wing': vertices of vertex \(row 2, column 3\)"):
        SurfaceGrid("wing", v)
    vel = np.zeros_like(w.vertices)
    vel[0, 1, 2] = np.inf
    with pytest.raises(ValueError, match=r"velocities of vertex \(row 0, column 1\) is not finite"):
        SurfaceGrid("wing", w.vertices, vel)


def test_nan_background_at_collocation_point_named():
    """A background flow returning NaN at one collocation point names surface and panel."""
    lat = Lattice([rectangular_wing(2.0, 1.0, 2, 4)])
    c = lat.geometry.colloc[5]

    def flow(p, t):
        v = np.tile([1.0, 0.0, 0.1], (len(p), 1))
        v[np.all(p == c, axis=1)] = np.nan
        return v

    with pytest.raises(ValueError, match=r"not finite at the collocation point of surface "
                                         r"'wing' panel \(row 1, column 1\)"):
        UVLM(lat, dt=0.1, background=flow).steady()


class _BoxWind:
    """A wind object defined for x < 2.2 m only (like a finite wind field)."""

    def velocity(self, points, t):
        if (points[:, 0] >= 2.2).any():
            raise IndexError(f"x = {points[:, 0].max():.3f} m outside the field (x < 2.2 m)")
        return np.tile([1.0, 0.0, 0.05], (len(points), 1))


def test_wind_failing_at_wake_vertex_named():
    """A wind object that raises at a wake point: its own error, type intact (IndexError),
    with a note naming the wake vertex (row, column), the surface and the point."""
    lat = Lattice([rectangular_wing(2.0, 1.0, 2, 2, name="fin")])
    solver = UVLM(lat, dt=0.25, background=_BoxWind())
    solver.initialise(mode="impulsive")
    with pytest.raises(IndexError, match=r"failed at wake vertex \(row \d+, column 0\) of surface "
                                         r"'fin'") as info:
        for _ in range(10):
            solver.step()
    assert "outside the field" in str(info.value)


def test_field_bounds_error_keeps_its_type():
    """A wind field's FieldBoundsError raised at a collocation point reaches the caller as a
    FieldBoundsError (what the env catches to truncate an episode), naming the panel."""
    from gustenv.errors import FieldBoundsError

    class Box:
        def velocity(self, points, t):
            if (points[:, 1] > 0.4).any():
                raise FieldBoundsError("a point lies outside the field along y")
            return np.tile([1.0, 0.0, 0.05], (len(points), 1))

    solver = UVLM(Lattice([rectangular_wing(2.0, 1.0, 2, 2)]), dt=0.25, background=Box())
    with pytest.raises(FieldBoundsError, match=r"outside the field along y") as info:
        solver.initialise(mode="impulsive")
    assert any("collocation point" in n for n in info.value.__notes__)


def test_crossing_surfaces_named():
    """A fin whose bound segment passes through a wing collocation point: the wing panel and
    the fin panel are both named."""
    wing = rectangular_wing(2.0, 1.0, 4, 4)
    yc = wing.vertices[0, 1, 1] + 0.25            # mid-span of wing column 1
    z = np.array([-0.5, 0.0, 0.5])
    le = np.stack([np.zeros(3), np.full(3, yc), z], axis=1)
    fin = SurfaceGrid.from_le_te("fin", le, le + [1.0, 0, 0], 4)
    lat = Lattice([wing, fin])
    with pytest.raises(ValueError, match=r"surfaces cross or coincide: the collocation point "
                                         r"of surface 'wing' panel \(row 0, column 1\)"
                                         r".*surface 'fin'"):
        UVLM(lat, dt=0.1, background=uniform_flow([1.0, 0, 0])).steady()


def test_solver_argument_errors():
    """Invalid solver arguments and calls name the value and the valid range."""
    lat = Lattice([rectangular_wing(2.0, 1.0, 2, 2)])
    with pytest.raises(ValueError, match="dt"):
        UVLM(lat, dt=0.0)
    from gustenv.aero import DirectSolve, StepReuse, UVLMNumerics
    with pytest.raises(ValueError, match="aic_reuse_tol"):
        DirectSolve(aic_reuse_tol=-1.0)
    with pytest.raises(ValueError, match="far_wake_tol"):
        StepReuse(far_wake_tol=np.nan)
    with pytest.raises(ValueError, match="gamma_dot_order"):
        UVLMNumerics(gamma_dot_order=3)
    with pytest.raises(ValueError, match="numerics must be"):
        UVLM(lat, dt=0.1, numerics={"aic_reuse_tol": 0.0})
    # settings that would have no effect are refused
    with pytest.raises(ValueError, match="normal_tol .* needs aic_reuse_tol > 0"):
        DirectSolve(normal_tol=5e-3)
    with pytest.raises(ValueError, match="lu_refinement = 6 has no effect"):
        DirectSolve(aic_reuse_tol=0.02)
    with pytest.raises(ValueError, match="bound must be one of"):
        UVLMNumerics(bound=StepReuse())
    with pytest.raises(ValueError, match="background flow must be"):
        UVLM(lat, dt=0.1, background=42)
    s = UVLM(lat, dt=0.1, background=uniform_flow([1.0, 0, 0]))
    with pytest.raises(ValueError, match="initialise"):
        s.step()
    with pytest.raises(ValueError, match="needs a finite wake_rows"):
        s.initialise(mode="steady")
    with pytest.raises(ValueError, match="mode must be"):
        s.initialise(mode="warm")
    s.initialise(mode="impulsive")
    with pytest.raises(ValueError, match="not one step"):
        s.step(t=0.5)
    other = Lattice([rectangular_wing(2.0, 1.0, 3, 2)])
    with pytest.raises(ValueError, match="differ from the solver"):
        s.solve(other)
    with pytest.raises(ValueError, match="no flow relative to the trailing edge"):
        UVLM(lat, dt=0.1).steady()
    with pytest.raises(ValueError, match="unique"):
        Lattice([rectangular_wing(2.0, 1.0, 2, 2), rectangular_wing(2.0, 1.0, 2, 2)])
