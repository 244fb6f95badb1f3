"""Impulse responses of the nonlinear coupled model about trim, by central differences.

The discrete-time map of :class:`gustenv.sim.Simulation` (beam + UVLM + free flight, strongly
coupled) is linearised about the trimmed level flight by its Markov parameters: for every
input channel j, two flights start from the trim, one with a pulse ``+eps_j`` in channel j at
step 0 and one with ``-eps_j``, and

    Y_k[:, j] = (y_k(+eps_j) - y_k(-eps_j)) / (2 eps_j),     k = 0 ... n_steps,

is the response of the outputs at ``t_k = k dt`` (a central finite difference of the
nonlinear map: its error is O(eps^2), and the trim's own drift cancels). ``Y_0 = 0``: a
pulse applied during step 0 shows from ``t_1`` on.

Control pulses hold the deflection at ``eps`` during the first step only (the simulation's
lattice sees the deflection and its rate ``eps / dt``, then ``-eps / dt``). Gust pulses are a
frozen field in G whose profile along the flight path is the hat function of half-width
``U dt`` centred at the gust lead point (one step of flight ahead of the foremost lattice
vertex) at t = 0: the lead point sees ``eps`` at t_0 and 0 at every other t_k, a point a
distance d behind it sees the same pulse d / U later. A sampled gust history, linearly
interpolated between samples, is a sum of such pulses, so the responses superpose. With
spanwise gust stations (:mod:`gustenv.linear.spanwise`) the pulse of a station input has the
station's hat shape ``phi_j(y)`` across the span.

The aircraft is mirror-symmetric about its x_A z_A plane and so is its trim: the left
aileron's responses are the mirror images of the right one's (no flights), the responses to
the symmetric inputs (elevator, forward and vertical gusts) are projected on the symmetric
outputs and those to the lateral gust on the antisymmetric ones, which removes the
asymmetry the FSI tolerance leaves (~5e-4 of the peak loads at ``fsi_tol = 1e-6``). Of the
spanwise stations only the right wing's and the centre one are flown: station ``K - 1 - j``
is the mirror image of station ``j``, and the centre station is symmetric.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from gustenv.linear.channels import (CONTROL_INPUTS, GUST_INPUTS, LATERAL_OUTPUTS, OUTPUTS,
                                     flight_axes, output_vector, trim_reference)
from gustenv.linear.spanwise import (hat_basis, line_weights, parse_channel,
                                     station_offsets)
from gustenv.wind.base import WindField, as_points, as_time, as_vector3

__all__ = ["ImpulseGust", "MarkovParameters", "impulse_responses", "gust_lead_distance",
           "DEFAULT_AMPLITUDES", "mirror_matrix", "SYMMETRIC_INPUTS", "ANTISYMMETRIC_INPUTS",
           "MIRRORED_INPUTS", "gust_line", "mirrored_input", "fly_all"]

log = logging.getLogger(__name__)

#: Version of the pulse flights' definition (pulse shapes, outputs, symmetry treatment): part
#: of the stored pulse responses' cache key; bump it when a change alters what is flown.
PULSE_VERSION = 1

#: Pulse amplitudes per input channel ([rad] for controls, [m/s] for gusts).
DEFAULT_AMPLITUDES = {"elevator": np.deg2rad(1.0), "aileron_left": np.deg2rad(1.0),
                      "aileron_right": np.deg2rad(1.0), "gust_forward": 0.5,
                      "gust_left": 0.5, "gust_up": 0.5}


SYMMETRIC_INPUTS = ("elevator", "gust_forward", "gust_up")
ANTISYMMETRIC_INPUTS = ("gust_left",)
#: input -> the input whose mirrored responses it has
MIRRORED_INPUTS = {"aileron_left": "aileron_right"}


def mirrored_input(name: str, count: int = 1):
    """``(flown input, how)`` for input ``name`` of a model with ``count`` spanwise stations:
    the responses of ``name`` are those of the flown input, ``"mirror"``-ed, projected on the
    ``"symmetric"`` or ``"antisymmetric"`` outputs, or ``"as flown"``."""
    if name in MIRRORED_INPUTS:
        return MIRRORED_INPUTS[name], "mirror"
    base, j = parse_channel(name)
    if j is not None:
        centre = (count - 1) // 2
        if j > centre:
            return f"{base}_s{count - 1 - j}", "mirror"
        return name, "symmetric" if j == centre else "as flown"
    if name in SYMMETRIC_INPUTS:
        return name, "symmetric"
    if name in ANTISYMMETRIC_INPUTS:
        return name, "antisymmetric"
    return name, "as flown"


def mirror_matrix(outputs=OUTPUTS) -> np.ndarray:
    """The outputs of the mirror-image flight, ``M y``: right and left swapped, lateral
    quantities (:data:`~gustenv.linear.channels.LATERAL_OUTPUTS`) negated."""
    idx = {k: i for i, k in enumerate(outputs)}
    M = np.zeros((len(outputs), len(outputs)))
    for k, i in idx.items():
        if k.endswith("_right") or k.endswith("_left"):
            other = k[:-6] + "_left" if k.endswith("_right") else k[:-5] + "_right"
            M[i, idx[other]] = 1.0
        else:
            M[i, i] = -1.0 if k in LATERAL_OUTPUTS else 1.0
    return M


class ImpulseGust(WindField):
    """A gust pulse: ``amplitude * direction * max(0, 1 - |s - s0| / width)``, with
    ``s = (p - origin - convection_velocity t) . axis`` the distance along the horizontal
    flight direction ``axis`` [m]; frozen in G by default (a flying aircraft meets it), or
    convected with the free stream past a clamped wing.

    Across the span it is uniform, or with ``stations`` (ascending lateral offsets [m] along
    ``lateral``, from ``origin``) and ``station`` j it has the hat shape ``phi_j``
    (:func:`gustenv.linear.spanwise.hat_basis`).
    """

    def __init__(self, amplitude: float, direction, axis, origin, centre: float, width: float,
                 lateral=None, stations=None, station: int | None = None,
                 convection_velocity=(0.0, 0.0, 0.0)):
        if not (np.isfinite(width) and width > 0):
            raise ValueError(f"pulse half-width must be > 0 m; got {width}")
        if (stations is None) != (station is None) or \
                (stations is not None and lateral is None):
            raise ValueError("a spanwise pulse needs lateral, stations and station together")
        if stations is not None and not 0 <= station < len(stations):
            raise ValueError(f"station must be in 0..{len(stations) - 1}; got {station}")
        self.lateral = None if lateral is None else np.asarray(lateral, dtype=float)
        self.stations = None if stations is None else np.asarray(stations, dtype=float)
        self.station = station
        self.amplitude = float(amplitude)
        self.direction = np.asarray(direction, dtype=float)
        self.axis = np.asarray(axis, dtype=float)
        self.origin = np.asarray(origin, dtype=float)
        self.centre, self.width = float(centre), float(width)
        self.convection_velocity = as_vector3(convection_velocity,
                                              "convection_velocity [m/s]")

    def velocity(self, points, t: float = 0.0) -> np.ndarray:
        p = as_points(points)
        s = (p - self.origin - self.convection_velocity * as_time(t)) @ self.axis
        mag = self.amplitude * np.maximum(0.0, 1.0 - np.abs(s - self.centre) / self.width)
        if self.stations is not None:
            mag = mag * hat_basis(self.stations, (p - self.origin) @ self.lateral)[:, self.station]
        return mag[:, None] * self.direction[None, :]


@dataclass(frozen=True)
class MarkovParameters:
    """Impulse responses ``Y`` (n_steps + 1, n_outputs, n_inputs) at ``dt`` (units: output
    unit per input unit), with the channel names, the gust lead distance [m] ahead of the
    reference point along the flight path, the wall time they took [s], and the spanwise
    stations (K,) [m], gust line (M, 3) [m] and its weights (M,) of :func:`gust_line`."""

    Y: np.ndarray
    dt: float
    inputs: tuple
    outputs: tuple
    lead_distance: float
    wall_time: float
    gust_stations: np.ndarray = None
    gust_line: np.ndarray = None
    gust_weights: np.ndarray = None


def _lattice_vertices(sim) -> np.ndarray:
    lat = sim._lattice(sim.state, sim.controls, {})
    return np.concatenate([s.vertices.reshape(-1, 3) for s in lat.surfaces])


def gust_lead_distance(sim, airspeed: float | None = None) -> float:
    """Distance [m] along the flight path (the nose's heading) from the reference point to
    the gust lead point: the foremost lattice vertex plus one step of flight ``U dt``, U the
    trim airspeed or ``airspeed`` [m/s] (a clamped wing's free stream)."""
    axes = flight_axes(sim.heading0)
    ref = sim.state.pos[sim.model.reference_node]
    ahead = (_lattice_vertices(sim) - ref) @ axes[0]
    speed = sim.trim_result.airspeed if airspeed is None else airspeed
    return float(ahead.max() + speed * sim.dt)


def gust_line(sim, count: int = 1):
    """The spanwise stations and gust line of ``sim``'s trimmed aircraft
    (:mod:`gustenv.linear.spanwise`): ``(stations (K,), line (M, 3), weights (M,))``, the
    line's points as offsets from the reference point in the trim flight frame (forward,
    left, up) [m] — the wings' leading-edge vertices moved forward to the gust lead
    distance — and the spanwise widths they stand for [m]; for ``count = 1`` the lead point
    alone. The stations span the leading edges' lateral extent."""
    lead = gust_lead_distance(sim)
    if count == 1:
        return station_offsets(1.0, 1), np.array([[lead, 0.0, 0.0]]), np.ones(1)
    axes = flight_axes(sim.heading0)
    ref = sim.state.pos[sim.model.reference_node]
    lat = sim._lattice(sim.state, sim.controls, {})
    wings = [s for s, m in zip(lat.surfaces, sim.model.surfaces) if m.name.endswith("wing")]
    le = np.concatenate([s.vertices[0] for s in wings]) - ref
    off = le @ axes.T
    off = off[np.argsort(off[:, 1])]
    keep = np.concatenate([[True], np.diff(off[:, 1]) > 1e-6])     # the shared root vertex
    off = off[keep]
    off[:, 0] = lead
    semispan = float(np.abs(off[:, 1]).max())
    return station_offsets(semispan, count), off, line_weights(off[:, 1])


def impulse_responses(make_sim, n_steps: int, inputs=CONTROL_INPUTS + GUST_INPUTS,
                      amplitudes: dict | None = None, progress=None,
                      store=None, workers: int = 1,
                      gust_stations: int = 1) -> MarkovParameters:
    """Markov parameters of the nonlinear coupled model about its trim.

    Parameters
    ----------
    make_sim : callable(wind) -> Simulation
        Builds a fresh trimmed simulation in still air plus ``wind`` (a pulse field or None);
        picklable (e.g. a ``functools.partial`` of a module-level function) when
        ``workers > 1``.
    n_steps : int
        Steps of each flight (the response length).
    inputs : sequence of str
        Channels among ``CONTROL_INPUTS + GUST_INPUTS``, with ``gust_stations > 1`` the
        forward and vertical gusts as station inputs (``gust_up_s0`` ...,
        :func:`gustenv.linear.spanwise.expand_inputs`).
    amplitudes : dict, optional
        Pulse amplitudes overriding :data:`DEFAULT_AMPLITUDES`.
    progress : callable(str), optional
        Called with a message after every channel.
    store : callable(name) -> path, optional
        Where each channel's responses (and each flight, ``<stem>_plus``/``_minus``) are
        kept (.npy) as soon as they are flown; what is found there is read instead of flown
        again, so an interrupted build resumes.
    gust_stations : int
        Spanwise gust stations K (1, or odd >= 3).
    """
    amps = {**DEFAULT_AMPLITUDES, **(amplitudes or {})}
    parsed = [parse_channel(c) for c in inputs]
    bad = [c for c, (base, j) in zip(inputs, parsed) if base not in DEFAULT_AMPLITUDES or
           (j is not None and not j < gust_stations) or
           (j is None and gust_stations > 1 and base in ("gust_forward", "gust_up"))]
    if bad or not inputs:
        raise ValueError(f"inputs must be channels among {tuple(DEFAULT_AMPLITUDES)} (the "
                         f"forward and vertical gusts as stations 0..{gust_stations - 1} "
                         f"with gust_stations = {gust_stations}); got {tuple(inputs)}")
    if int(n_steps) != n_steps or n_steps < 2:
        raise ValueError(f"n_steps must be an integer >= 2; got {n_steps}")
    start = time.perf_counter()
    probe = make_sim(None)
    lead = gust_lead_distance(probe)
    stations, line, line_w = gust_line(probe, gust_stations)
    axes = flight_axes(probe.heading0)
    origin = probe.state.pos[probe.model.reference_node].copy()
    width = probe.trim_result.airspeed * probe.dt
    M = mirror_matrix()
    flown, todo = {}, []
    for name in dict.fromkeys(mirrored_input(k, gust_stations)[0] for k in inputs):
        stem = name if parse_channel(name)[1] is None else f"{name}of{gust_stations}"
        path = store(stem) if store is not None else None
        if path is not None and path.exists():
            y = np.load(path)
            if y.shape == (n_steps + 1, len(OUTPUTS)):
                flown[name] = y
                continue
        eps = float(amps[parse_channel(name)[0]])
        if not (np.isfinite(eps) and eps > 0):
            raise ValueError(f"pulse amplitude of {name!r} must be > 0; got {eps}")
        todo.append((name, eps, path))
    jobs, paths = [], []
    for name, eps, path in todo:
        for sign, tag in ((1.0, "plus"), (-1.0, "minus")):
            jobs.append((make_sim, name, sign * eps, n_steps, axes, origin, lead, width,
                         stations))
            paths.append(None if path is None else path.with_name(f"{path.stem}_{tag}.npy"))
    runs = [None] * len(jobs)
    for k, p in enumerate(paths):          # flights kept from an interrupted build
        if p is not None and p.exists():
            y = np.load(p)
            runs[k] = y if y.shape == (n_steps + 1, len(OUTPUTS)) else None
    left = [k for k in range(len(jobs)) if runs[k] is None]

    def keep(k, y):
        runs[k] = y
        if paths[k] is not None:
            paths[k].parent.mkdir(parents=True, exist_ok=True)
            np.save(paths[k], y)

    fly_all([(_fly, jobs[k]) for k in left], workers,
            lambda i, y: keep(left[i], y))
    for k, (name, eps, path) in enumerate(todo):
        flown[name] = (runs[2 * k] - runs[2 * k + 1]) / (2.0 * eps)
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            np.save(path, flown[name])
    if todo:
        msg = f"pulse responses of {[t[0] for t in todo]}: {len(jobs)} flights of " \
              f"{n_steps} steps, {time.perf_counter() - start:.1f} s"
        log.info(msg)
        if progress is not None:
            progress(msg)
    Y = np.zeros((n_steps + 1, len(OUTPUTS), len(inputs)))
    for j, name in enumerate(inputs):
        source, how = mirrored_input(name, gust_stations)
        y = flown[source]
        if how == "mirror":
            y = y @ M.T
        elif how == "symmetric":
            y = 0.5 * (y + y @ M.T)
        elif how == "antisymmetric":
            y = 0.5 * (y - y @ M.T)
        Y[:, :, j] = y
    return MarkovParameters(Y, probe.dt, tuple(inputs), OUTPUTS, lead,
                            time.perf_counter() - start, stations, line, line_w)


def fly_all(jobs, workers: int = 1, done=None) -> list:
    """Run the flights ``jobs`` (``(function, args)`` pairs, ``function(*args)`` returning a
    response array; module-level functions and picklable arguments when ``workers > 1``),
    in ``workers`` spawned processes (forked ones would recompile the numba kernels instead
    of loading their cache). ``done(i, y)`` is called as flight i finishes (e.g. to store
    it). Returns the responses in the order of ``jobs``."""
    out = [None] * len(jobs)

    def finish(i, y):
        out[i] = y
        if done is not None:
            done(i, y)

    if workers > 1 and len(jobs) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(min(workers, len(jobs)),
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(_call, job): i for i, job in enumerate(jobs)}
            for f in as_completed(futures):
                finish(futures[f], f.result())
    else:
        for i, job in enumerate(jobs):
            finish(i, _call(job))
    return out


def _call(job):
    function, args = job
    return function(*args)


def _fly(make_sim, name, eps, n_steps, axes, origin, lead, width, stations) -> np.ndarray:
    """Outputs (n_steps + 1, n_outputs) of one flight with a pulse ``eps`` in channel
    ``name`` (a station input with the hat shape of its station in ``stations``)."""
    base, j = parse_channel(name)
    if base in GUST_INPUTS:
        direction = axes[GUST_INPUTS.index(base)]
        span = {} if j is None else dict(lateral=axes[1], stations=stations, station=j)
        sim = make_sim(ImpulseGust(eps, direction, axes[0], origin, lead, width, **span))
        pulse = [None]
    else:
        sim = make_sim(None)
        trim_value = sim.controls[name]
        pulse = [{name: trim_value + eps}, {name: trim_value}]
    ref = trim_reference(sim)
    y = np.empty((n_steps + 1, len(OUTPUTS)))
    y[0] = output_vector(sim, ref)
    for k in range(n_steps):
        sim.step(pulse[k] if k < len(pulse) else None)
        y[k + 1] = output_vector(sim, ref)
    return y
