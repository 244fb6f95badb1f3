"""les: neutral atmospheric-boundary-layer LES writing gustenv.wind 3D wind fields.

Sixth-order compact finite differences on a half-staggered mesh, spectral pressure projection,
low-storage RK3, Smagorinsky/Mason–Thomson SGS, Bou-Zeid wall model, Gaitonde–Visbal filter,
2D pencil decomposition over MPI (the seed paper's section 2.2, WInc3D). Command line:
``les run config.toml``; library::

    from les import load_config, Run
    Run(load_config("les/configs/regular_laptop.toml")).execute()

Modules
-------
compact       sixth-order compact schemes (periodic Fourier symbols, z tridiagonal systems)
filters       Gaitonde–Visbal filter, the wall model's test filter
sgs, wall     Smagorinsky with Mason–Thomson damping, wall-stress model
poisson       spectral pressure solver and projection
timestepping  low-storage RK3, CFL time step
parallel      2D pencil decomposition with Alltoall transposes
solver        the steppable LES
refine        coarse grids of the staged spin-up, spectral/compact refinement
run, output   run driver (staged plan), snapshots/statistics/history/checkpoints
config, cost  TOML configuration, cost estimate of the plan
fields        default location of the finished fields of the paper's cases
cli           the ``les`` command
"""

from les.compact import (PeriodicAxis, ZOperator, kprime_collocated, kprime_staggered,
                         transfer_midpoint, z_operator)
from les.config import Config, StageConfig, config_from_dict, load_config
from les.cost import CostEstimate, StageCost, estimate_cost
from les.fields import CASES, case_config_path, case_field_path, field_path
from les.filters import SpectralTestFilter, filter_coefficients, filter_transfer
from les.grid import Grid
from les.parallel import Decomposition
from les.output import History, read_history
from les.poisson import PressureSolver
from les.refine import coarse_grid, refine_component
from les.run import Run, RunResult
from les.sgs import KAPPA, mason_thomson_cs, smagorinsky_stress
from les.solver import LES, SimulationBlowUp, StepInfo
from les.timestepping import RK3_GAMMA, RK3_ZETA, cfl_timestep, rk3_step
from les.wall import wall_coefficient, wall_stress

__all__ = [
    "LES", "StepInfo", "SimulationBlowUp", "Grid", "Decomposition", "PressureSolver",
    "Run", "RunResult", "Config", "StageConfig", "load_config", "config_from_dict",
    "estimate_cost", "CostEstimate", "StageCost", "CASES", "field_path", "case_field_path",
    "case_config_path", "History", "read_history", "coarse_grid", "refine_component",
    "PeriodicAxis", "ZOperator", "z_operator", "kprime_collocated", "kprime_staggered",
    "transfer_midpoint", "filter_coefficients", "filter_transfer", "SpectralTestFilter",
    "KAPPA", "mason_thomson_cs", "smagorinsky_stress", "wall_coefficient", "wall_stress",
    "RK3_GAMMA", "RK3_ZETA", "rk3_step", "cfl_timestep",
]
