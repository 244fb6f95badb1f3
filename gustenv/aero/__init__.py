"""Unsteady vortex lattice method (UVLM) with a background-flow-convected wake.

Public API
----------
SurfaceGrid, Lattice
                   lifting surfaces as (M+1) × (N+1) vertex grids in frame G
UVLM               steady VLM and unsteady time stepping; loads as AeroResult
UVLMNumerics       the numerics of an unsteady solve (presets exact(), coupled(), direct()),
                   made of DirectSolve or RefinedSolve, FarField and StepReuse
AeroResult         per-segment, per-panel, per-station and total loads
FlapStrip          a hinged strip of panels (flap, aileron, elevator, rudder)
apply_controls     the lattice with control deflections (and rates) applied
trefftz_loads      induced drag and lift of the trailing-edge circulation (Trefftz plane)
theodorsen_function, theodorsen_loads, wagner_jones
                   2D unsteady thin-aerofoil references (:mod:`gustenv.aero.theory`)
"""

from gustenv.aero.control import FlapStrip, apply_controls
from gustenv.aero.forces import AeroResult
from gustenv.aero.lattice import Lattice, SurfaceGrid
from gustenv.aero.numerics import DirectSolve, FarField, RefinedSolve, StepReuse, UVLMNumerics
from gustenv.aero.theory import theodorsen_function, theodorsen_loads, wagner_jones
from gustenv.aero.trefftz import trefftz_loads
from gustenv.aero.uvlm import UVLM

__all__ = ["SurfaceGrid", "Lattice", "UVLM", "UVLMNumerics", "DirectSolve", "RefinedSolve",
           "FarField", "StepReuse", "AeroResult", "FlapStrip", "apply_controls",
           "trefftz_loads", "theodorsen_function", "theodorsen_loads", "wagner_jones"]
