"""The settings of a coupled simulation: one frozen, validated object.

A :class:`~gustenv.sim.Simulation` keeps its settings as a :class:`SimulationConfig`; a
re-trim restarts from ``dataclasses.replace(config, airspeed=...)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gustenv.aero import UVLMNumerics

__all__ = ["SimulationConfig", "FSI_CRITERIA", "BEAM_ITERATIONS"]

#: FSI convergence measures.
FSI_CRITERIA = ("state", "loads")
#: Structural work per FSI iteration.
BEAM_ITERATIONS = ("single", "converged")


def _finite(name, value, lo=None, hi=None, lo_open=False, unit=""):
    v = float(value)
    ok = np.isfinite(v) and (lo is None or (v > lo if lo_open else v >= lo)) \
        and (hi is None or v <= hi)
    if not ok:
        lo_s = "" if lo is None else f"{'>' if lo_open else '>='} {lo}"
        hi_s = "" if hi is None else f"<= {hi}"
        raise ValueError(f"{name} must be finite{' and ' + lo_s if lo_s else ''}"
                         f"{' and ' + hi_s if hi_s else ''}{' ' + unit if unit else ''}; "
                         f"got {value!r}")


@dataclass(frozen=True)
class SimulationConfig:
    """Settings of :class:`~gustenv.sim.Simulation` (see its parameters for their meaning).

    Attributes
    ----------
    dt : float
        Time step [s] (> 0; paper: 0.025).
    airspeed, rho, gravity : float
        Trim airspeed [m/s], air density [kg/m³], gravity [m/s²].
    position : (3,) tuple
        Initial position of the reference point in G [m].
    heading : float or None
        Initial heading [rad] (None: into the mean wind at ``position``).
    wake_panels : int
        Wake rows kept behind every surface (>= 1).
    fsi_tol, relaxation, max_fsi, coupling, fsi_criterion : FSI iteration settings
    damping : float
        Newmark numerical damping.
    rate_limits : bool
        Limit control deflection rates to the actuator rates.
    clamped : bool
        Wind-tunnel mode (reference node clamped at ``position``, ``heading``, ``pitch``).
    pitch : float
        Pitch of the clamped frame [rad].
    numerics : UVLMNumerics
        Numerics of the UVLM solves.
    smooth_core : float
        Smooth (Vatistas) vortex-core radius [m].
    beam_iterations : {"single", "converged"}
    """

    dt: float = 0.025
    airspeed: float = 10.0
    rho: float = 1.225
    gravity: float = 9.81
    position: tuple = (0.0, 0.0, 10.0)
    heading: float | None = None
    wake_panels: int = 20
    fsi_tol: float = 1e-4
    relaxation: float = 0.5
    max_fsi: int = 40
    damping: float = 0.005
    rate_limits: bool = True
    coupling: str = "iqn-ils"          # checked by gustenv.sim.coupling.make_accelerator
    clamped: bool = False
    pitch: float = 0.0
    numerics: UVLMNumerics = field(default_factory=UVLMNumerics.coupled)
    smooth_core: float = 0.0
    fsi_criterion: str = "state"
    beam_iterations: str = "single"

    def __post_init__(self):
        _finite("dt", self.dt, lo=0.0, lo_open=True, unit="s")
        _finite("airspeed", self.airspeed, lo=0.0, lo_open=True, unit="m/s")
        _finite("rho", self.rho, lo=0.0, lo_open=True, unit="kg/m^3")
        _finite("gravity", self.gravity, lo=0.0, unit="m/s^2")
        pos = np.asarray(self.position, dtype=float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise ValueError(f"position must be 3 finite floats [m]; got {self.position}")
        object.__setattr__(self, "position", tuple(float(x) for x in pos))
        if self.heading is not None:
            _finite("heading", self.heading, unit="rad")
        if int(self.wake_panels) != self.wake_panels or self.wake_panels < 1:
            raise ValueError(f"wake_panels must be an integer >= 1; got {self.wake_panels}")
        _finite("fsi_tol", self.fsi_tol, lo=0.0, lo_open=True)
        _finite("relaxation", self.relaxation, lo=0.0, hi=1.0, lo_open=True)
        if int(self.max_fsi) != self.max_fsi or self.max_fsi < 1:
            raise ValueError(f"max_fsi must be an integer >= 1; got {self.max_fsi}")
        _finite("damping", self.damping, lo=0.0)
        _finite("pitch", self.pitch, unit="rad")
        _finite("smooth_core", self.smooth_core, lo=0.0, unit="m")
        for name, allowed in (("fsi_criterion", FSI_CRITERIA),
                              ("beam_iterations", BEAM_ITERATIONS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}; got "
                                 f"{getattr(self, name)!r}")
        if not isinstance(self.numerics, UVLMNumerics):
            raise ValueError(f"numerics must be a gustenv.aero.UVLMNumerics; got "
                             f"{self.numerics!r}")
