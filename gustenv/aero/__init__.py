"""Unsteady vortex lattice method (UVLM) with a background-flow-convected wake.

Public API
----------
Surface, Lattice   lifting surfaces as (M+1) × (N+1) vertex grids in frame G
UVLM               steady VLM and unsteady time stepping; loads as AeroResult
AeroResult         per-segment, per-panel, per-station and total loads
ControlSurface     a hinged strip of panels (flap, aileron, elevator, rudder)
apply_controls     the lattice with control deflections (and rates) applied
trefftz_loads      induced drag and lift of the trailing-edge circulation (Trefftz plane)
theodorsen_function, theodorsen_loads, wagner_jones
                   2D unsteady thin-aerofoil references (:mod:`gustenv.aero.theory`)
"""

from gustenv.aero.control import ControlSurface, apply_controls
from gustenv.aero.forces import AeroResult
from gustenv.aero.lattice import Lattice, Surface
from gustenv.aero.theory import theodorsen_function, theodorsen_loads, wagner_jones
from gustenv.aero.trefftz import trefftz_loads
from gustenv.aero.uvlm import UVLM

__all__ = ["Surface", "Lattice", "UVLM", "AeroResult", "ControlSurface", "apply_controls",
           "trefftz_loads", "theodorsen_function", "theodorsen_loads", "wagner_jones"]
