"""Flutter of a clamped wing from its identified linear aeroelastic model.

The route of the flight model (:mod:`gustenv.linear.identification`, ERA of
:mod:`gustenv.linear.realisation`) applied to a wing in the wind tunnel: the wing clamped at
its reference node (``Simulation(..., clamped=True)``), undeformed, at zero incidence and
without gravity — an equilibrium of a symmetric section, so there is nothing to trim — in a
uniform free stream U. Two nonlinear flights with a vertical gust pulse of ±ε at the gust
lead point (one step of flight ahead of the foremost lattice vertex), convected with the
free stream, give by central difference the Markov parameters of the coupled beam + UVLM map
from that gust input to :data:`CLAMPED_OUTPUTS`; ERA realises them. The wing flutters where
the least-damped eigenvalue of the realisation crosses the unit circle: :func:`flutter_speed`
sweeps U and interpolates the growth rate (the real part of the pole) of that mode to zero.

The time step follows the airspeed, ``dt = c / (M U)`` (the wake convects one panel row per
step, as in the UVLM's flutter setting); the eigenvalues are compared as continuous-time
poles ``s = log(z) / dt`` [1/s].
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from gustenv.linear.channels import flight_axes
from gustenv.linear.identification import ImpulseGust, fly_all, gust_lead_distance
from gustenv.linear.realisation import era

__all__ = ["CLAMPED_OUTPUTS", "FLUTTER_RTOL", "WingModel", "FlutterResult",
           "clamped_outputs", "clamped_simulation", "linearise_clamped", "flutter_speed"]

log = logging.getLogger(__name__)

#: Outputs of the clamped-wing model: root torsion and OOP moments of the (first) wing
#: [N m] (:func:`gustenv.sim.loads.root_moments`), tip height [m] and tip twist (the z_G
#: component of the tip's chord direction, [rad] for small twist) of its last station.
CLAMPED_OUTPUTS = ("torsion", "oop", "tip_z", "tip_twist")

#: Relative Hankel-singular-value bound of the clamped-wing realisations. Measured on the
#: Patil wing (U = 32-36 m/s): the least-damped pole is the same to three digits for 1e-3
#: and 1e-5 below the flutter speed; above it, the smaller bounds add poles fitted to the
#: odd harmonics of the grown (no longer linear) response, so the coarser bound is kept.
FLUTTER_RTOL = 1e-3

#: Largest even part of the pulse responses, ``|y(+eps) + y(-eps)| / |y(+eps) - y(-eps)|``
#: (peaks over the record): above it the undeformed wing is no equilibrium at this speed.
EQUILIBRIUM_TOL = 1e-3

_HEADING = np.pi      # nose along -x_G, into a free stream along +x_G


def clamped_outputs(sim) -> np.ndarray:
    """:data:`CLAMPED_OUTPUTS` of the clamped simulation ``sim`` now."""
    surf = sim.model.surfaces[0]
    tip = surf.nodes[-1]
    twist = (sim.state.rotmats()[tip] @ surf.chord_direction[-1])[2]
    root = sim.root_loads()[0]
    return np.array([root[0], root[1], sim.state.pos[tip, 2], twist])


def clamped_simulation(aircraft, airspeed: float, *, dt: float, rho: float = 1.225,
                       wake_panels: int = 80, fsi_tol: float = 1e-8, gust=None):
    """The wing ``aircraft`` clamped at its reference node, undeformed, at zero incidence and
    without gravity, nose along -x_G in a uniform free stream ``airspeed`` [m/s] along
    +x_G, plus the wind field ``gust`` (None: none); structural damping off. Built from the
    aircraft data, so that a worker process compiles nothing (see
    :func:`gustenv.linear.build._make_sim`)."""
    from gustenv.sim import Simulation, build_model
    from gustenv.wind import UniformWind

    wind = UniformWind(-airspeed * flight_axes(_HEADING)[0])
    if gust is not None:
        wind = wind + gust
    return Simulation(build_model(aircraft), wind=wind, dt=dt, rho=rho, gravity=0.0,
                      clamped=True, position=(0.0, 0.0, 0.0), heading=_HEADING, pitch=0.0,
                      wake_panels=wake_panels, damping=0.0, fsi_tol=fsi_tol)


def _fly_clamped(aircraft, airspeed, dt, rho, wake_panels, fsi_tol, eps, n_steps):
    """Outputs (n_steps + 1, 4) of one clamped flight with a vertical gust pulse ``eps``
    [m/s] at the gust lead point at t = 0, convected with the free stream."""
    settings = dict(dt=dt, rho=rho, wake_panels=wake_panels, fsi_tol=fsi_tol)
    probe = clamped_simulation(aircraft, airspeed, **settings)
    axes = flight_axes(_HEADING)
    origin = probe.state.pos[probe.model.reference_node].copy()
    pulse = ImpulseGust(eps, axes[2], axes[0], origin, gust_lead_distance(probe, airspeed),
                        airspeed * dt, convection_velocity=-airspeed * axes[0])
    sim = clamped_simulation(aircraft, airspeed, gust=pulse, **settings)
    y = np.empty((n_steps + 1, len(CLAMPED_OUTPUTS)))
    y[0] = clamped_outputs(sim)
    for k in range(n_steps):
        sim.step()
        y[k + 1] = clamped_outputs(sim)
    return y


@dataclass(frozen=True)
class WingModel:
    """The identified linear model of a clamped wing at one airspeed:
    ``x_(k+1) = A x_k + B u_k``, ``y_k = C x_k`` at ``dt`` [s], with ``u`` the vertical gust
    at the gust lead point [m/s] and ``y`` the :data:`CLAMPED_OUTPUTS` (deviations from the
    undeformed wing). ``markov`` (n_steps + 1, 4, 1) are the identified Markov parameters,
    ``hankel_singular_values`` those of ERA, ``cpu_time`` the flights' CPU time [s] in this
    process (0 for flights in workers)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    dt: float
    airspeed: float
    markov: np.ndarray = field(repr=False)
    hankel_singular_values: np.ndarray = field(repr=False)
    cpu_time: float = 0.0

    def poles(self) -> np.ndarray:
        """Continuous-time poles ``log(z) / dt`` [1/s], upper half plane and real ones,
        least damped (largest real part) first."""
        s = np.log(np.linalg.eigvals(self.A).astype(complex)) / self.dt
        s = s[s.imag >= 0.0]
        return s[np.argsort(-s.real)]

    def critical(self) -> complex:
        """The flutter mode's pole: the least-damped oscillatory pole ``s`` [1/s] (largest
        real part among those with ``0 < Im s < pi / dt``). Real poles are left out: the
        slow, overdamped ones of the wing in air and a divergence (a real pole through
        ``s = 0``) are no flutter."""
        s = self.poles()
        osc = s[(s.imag > 0.0) & (s.imag < (1.0 - 1e-9) * np.pi / self.dt)]
        if not osc.size:
            raise ValueError(f"the model at {self.airspeed} m/s has no oscillatory pole")
        return complex(osc[0])


def _check_positive(name, value):
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0; got {value}")


def linearise_clamped(aircraft, airspeed: float, *, rho: float = 1.225, dt: float | None = None,
                      wake_panels: int = 80, duration: float = 3.0, amplitude: float = 0.1,
                      fsi_tol: float = 1e-8, rtol: float = FLUTTER_RTOL,
                      workers: int = 1) -> WingModel:
    """The linear aeroelastic model of the clamped wing ``aircraft`` at ``airspeed``.

    Parameters
    ----------
    aircraft : gustenv.aircraft.Aircraft
        The wing (e.g. :func:`gustenv.aircraft.patil_wing`), clamped at its reference node,
        undeformed, at zero incidence; its first surface is observed.
    airspeed : float
        Free-stream speed [m/s].
    rho : float
        Air density [kg/m^3].
    dt : float, optional
        Time step [s]; default ``c / (M U)`` of the first surface.
    wake_panels : int
        Wake rows.
    duration : float
        Length of the pulse responses [s]; it bounds the slowest mode identified.
    amplitude : float
        Pulse amplitude ε [m/s].
    fsi_tol : float
        FSI tolerance of the flights (on the change of the nodal positions relative to
        their norm, so the small pulse responses need a tight one).
    rtol : float
        Relative Hankel-singular-value bound of the ERA order.
    workers : int
        Processes for the two flights.

    Raises
    ------
    ValueError
        A non-positive or non-finite setting, or an undeformed wing that is no equilibrium
        (even part of the responses above :data:`EQUILIBRIUM_TOL`).
    """
    for name, value in (("airspeed [m/s]", airspeed), ("rho [kg/m^3]", rho),
                        ("duration [s]", duration), ("amplitude [m/s]", amplitude),
                        ("fsi_tol", fsi_tol)):
        _check_positive(name, value)
    surf = aircraft.surfaces[0]
    dt = float(surf.chord) / (surf.chordwise_panels * airspeed) if dt is None else float(dt)
    _check_positive("dt [s]", dt)
    n_steps = int(round(duration / dt))
    if n_steps < 8:
        raise ValueError(f"duration must cover >= 8 steps of dt = {dt:.4g} s; got {duration} s")
    args = (aircraft, float(airspeed), dt, float(rho), int(wake_panels), float(fsi_tol))
    start = time.process_time()
    plus, minus = fly_all([(_fly_clamped, args + (s * amplitude, n_steps)) for s in (1, -1)],
                          workers)
    cpu = time.process_time() - start
    odd = np.abs(plus - minus).max(axis=0)
    even = np.abs(plus + minus).max(axis=0)
    ratio = float(np.max(even / np.where(odd > 0, odd, np.inf)))
    if not ratio <= EQUILIBRIUM_TOL:
        raise ValueError(f"the undeformed wing is not an equilibrium at {airspeed} m/s: the "
                         f"even part of the pulse responses is {ratio:.3g} of the odd part "
                         f"(> {EQUILIBRIUM_TOL}); a cambered, twisted or inclined wing needs "
                         f"a static solution first")
    Y = ((plus - minus) / (2.0 * amplitude))[:, :, None]
    real = era(Y, rtol=rtol, input_scale=[amplitude], check_stable=False, dt=dt)
    log.info("clamped wing at %.4g m/s: %d states, least-damped pole %s", airspeed,
             real.A.shape[0], np.round(np.log(np.linalg.eigvals(real.A)
                                               .astype(complex)).max() / dt, 4))
    return WingModel(real.A, real.B, real.C, dt, float(airspeed), Y,
                     real.hankel_singular_values, cpu)


@dataclass(frozen=True)
class FlutterResult:
    """Flutter speed ``speed`` [m/s] and frequency ``frequency`` [rad/s] (the damped
    frequency of the flutter mode, :meth:`WingModel.critical`, interpolated like its
    growth rate), with the swept ``speeds`` [m/s] and that mode's damping ratio ``damping``,
    growth rate ``growth`` [1/s] and damped frequency ``frequencies`` [rad/s] at each, and
    the models."""

    speed: float
    frequency: float
    speeds: np.ndarray
    damping: np.ndarray
    growth: np.ndarray
    frequencies: np.ndarray
    models: tuple = field(repr=False)


def flutter_speed(aircraft, speeds, **settings) -> FlutterResult:
    """Flutter speed of the clamped wing ``aircraft`` from its linear models at ``speeds``
    (ascending [m/s]; ``settings`` as :func:`linearise_clamped`): the first speed where the
    growth rate ``Re s`` of the least-damped oscillatory pole (:meth:`WingModel.critical`)
    changes sign from negative to positive, linearly interpolated between the two
    bracketing speeds. (The growth rate, the largest real part, is continuous in U where
    the least-damped mode changes; the damping ratio ``-Re s / |s|`` is not.)

    Raises
    ------
    ValueError
        Fewer than two speeds, speeds not ascending, or no sign change in the range (the
        growth rates are in the message).
    """
    U = np.asarray(speeds, dtype=float)
    if U.ndim != 1 or U.size < 2 or not np.all(np.diff(U) > 0):
        raise ValueError(f"speeds must be >= 2 ascending airspeeds [m/s]; got {speeds}")
    models = tuple(linearise_clamped(aircraft, u, **settings) for u in U)
    s = np.array([m.critical() for m in models])
    cross = np.flatnonzero((s.real[:-1] < 0) & (s.real[1:] >= 0))
    if not cross.size:
        raise ValueError(f"no flutter in {U.tolist()} m/s: growth rates of the least-damped "
                         f"oscillatory poles {np.round(s.real, 4).tolist()} 1/s do not change "
                         f"sign")
    i = int(cross[0])
    f = -s[i].real / (s[i + 1].real - s[i].real)
    speed = float(U[i] + f * (U[i + 1] - U[i]))
    freq = float(s[i].imag + f * (s[i + 1].imag - s[i].imag))
    return FlutterResult(speed, freq, U, -s.real / np.abs(s), s.real, s.imag, models)
