"""The coupled aeroelastic flight simulation: model building, trim, stepping, outputs.

>>> from gustenv.sim import Simulation, SimulationConfig
>>> sim = Simulation("flexible")          # trims at 10 m/s, flies into the wind at 10 m
>>> for _ in range(40):
...     sim.step()                        # 1 s of flight
>>> sim.root_loads()                      # (torsion, OOP, IP) of (right, left) wing [N m]
>>> sim = Simulation("flexible", config=SimulationConfig(dt=0.02, fsi_tol=2e-4))
"""

from gustenv.sim.flight import air_data, attitude, frame_quaternion
from gustenv.sim.loads import root_moments
from gustenv.sim.model import CoupledModel, SurfaceMap, build_model
from gustenv.sim.placement import place_lattice
from gustenv.sim.config import SimulationConfig
from gustenv.sim.recorder import CHANNELS, SPANWISE_CHANNELS, Recorder
from gustenv.sim.simulation import Simulation, StepResult
from gustenv.sim.trim import StaticAeroelastic, TrimResult, trim

__all__ = ["Simulation", "SimulationConfig", "StepResult", "trim", "TrimResult",
           "StaticAeroelastic",
           "build_model", "CoupledModel", "SurfaceMap", "place_lattice", "root_moments",
           "Recorder", "CHANNELS", "SPANWISE_CHANNELS", "attitude", "air_data", "frame_quaternion"]
