"""The settings of a coupled simulation: one frozen, validated object.

A :class:`~gustenv.sim.Simulation` keeps its settings as a :class:`SimulationConfig`;
:meth:`SimulationConfig.updated` is the one way keyword settings enter it (unknown names
raise), and a re-trim restarts from ``config.updated(airspeed=...)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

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
    """Settings of :class:`~gustenv.sim.Simulation`: defaults, units and validation.

    Attributes
    ----------
    dt : float
        Time step [s] (> 0; paper: 0.025).
    airspeed, rho, gravity : float
        Trim airspeed [m/s], air density [kg/m³], gravity [m/s²].
    position : (3,) tuple
        Initial position of the reference point in G [m] (paper: Y offsets, 10 m altitude).
    heading : float or None
        Initial heading [rad], counter-clockwise from +x_G; None: into the mean wind sampled
        at ``position`` (π for a wind blowing along +x).
    wake_panels : int
        Wake rows kept behind every surface (>= 1; SHARPy: 20).
    fsi_tol : float
        FSI tolerance (> 0; SHARPy: 1e-4), on the quantity ``fsi_criterion`` names.
    relaxation : float
        Under-relaxation of the first FSI iteration, in (0, 1].
    max_fsi : int
        FSI iterations per step before :class:`~gustenv.errors.ConvergenceError`.
    damping : float
        Newmark numerical damping (SHARPy: 0.005).
    rate_limits : bool
        Limit control deflection rates to the aircraft's actuator rates.
    coupling : {"iqn-ils", "aitken"}
        FSI accelerator (:mod:`gustenv.sim.coupling`).
    clamped : bool
        Wind-tunnel mode: no trim; the reference node is clamped in a frame A fixed in G at
        ``position``, ``heading`` and ``pitch``; the structure starts undeformed.
    pitch : float
        Pitch of the clamped frame A [rad] (the wing's angle of attack).
    numerics : UVLMNumerics
        Numerics of the UVLM solves (default :meth:`UVLMNumerics.coupled`;
        :meth:`UVLMNumerics.exact` for exact solves).
    smooth_core : float
        Smooth (Vatistas) vortex-core radius of the UVLM [m] (0: hard cut-off only).
    fsi_criterion : {"state", "loads"}
        ``"state"`` (SHARPy's): relative changes of the structural positions (about the
        reference node) and velocities between FSI iterations, normalised by their
        first-iteration norms; at least two iterations per step. ``"loads"``: relative change
        (2-norm) of the nodal aerodynamic loads.
    beam_iterations : {"single", "converged"}
        ``"single"``: one Newton correction of the open Newmark step per FSI iteration
        (structure and coupling converge together); ``"converged"``: the beam step redone and
        solved to its own Newton tolerance at every FSI iteration.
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

    def updated(self, **settings) -> "SimulationConfig":
        """This config with ``settings`` replaced (validated again); an unknown name raises
        ``TypeError`` naming the valid ones."""
        names = [f.name for f in fields(self)]
        unknown = sorted(set(settings) - set(names))
        if unknown:
            raise TypeError(f"unknown simulation setting(s) {unknown}; valid: {names}")
        return replace(self, **settings) if settings else self
