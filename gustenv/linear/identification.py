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
interpolated between samples, is a sum of such pulses, so the responses superpose.

The aircraft is mirror-symmetric about its x_A z_A plane and so is its trim: the left
aileron's responses are the mirror images of the right one's (no flights), the responses to
the symmetric inputs (elevator, forward and vertical gusts) are projected on the symmetric
outputs and those to the lateral gust on the antisymmetric ones, which removes the
asymmetry the FSI tolerance leaves (~5e-4 of the peak loads at ``fsi_tol = 1e-6``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from gustenv.linear.channels import (CONTROL_INPUTS, GUST_INPUTS, LATERAL_OUTPUTS, OUTPUTS,
                                     flight_axes, output_vector, trim_reference)
from gustenv.wind.base import WindField, as_points, as_time

__all__ = ["ImpulseGust", "MarkovParameters", "impulse_responses", "gust_lead_distance",
           "DEFAULT_AMPLITUDES", "mirror_matrix", "SYMMETRIC_INPUTS", "ANTISYMMETRIC_INPUTS",
           "MIRRORED_INPUTS"]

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
    """A frozen gust pulse: ``amplitude * direction * max(0, 1 - |s - s0| / width)``, with
    ``s = (p - origin) . axis`` the distance along the horizontal flight direction ``axis`` [m].
    """

    def __init__(self, amplitude: float, direction, axis, origin, centre: float, width: float):
        if not (np.isfinite(width) and width > 0):
            raise ValueError(f"pulse half-width must be > 0 m; got {width}")
        self.amplitude = float(amplitude)
        self.direction = np.asarray(direction, dtype=float)
        self.axis = np.asarray(axis, dtype=float)
        self.origin = np.asarray(origin, dtype=float)
        self.centre, self.width = float(centre), float(width)

    def velocity(self, points, t: float = 0.0) -> np.ndarray:
        p = as_points(points)
        as_time(t)
        s = (p - self.origin) @ self.axis
        mag = self.amplitude * np.maximum(0.0, 1.0 - np.abs(s - self.centre) / self.width)
        return mag[:, None] * self.direction[None, :]


@dataclass(frozen=True)
class MarkovParameters:
    """Impulse responses ``Y`` (n_steps + 1, n_outputs, n_inputs) at ``dt`` (units: output
    unit per input unit), with the channel names, the gust lead distance [m] ahead of the
    reference point along the flight path, and the wall time they took [s]."""

    Y: np.ndarray
    dt: float
    inputs: tuple
    outputs: tuple
    lead_distance: float
    wall_time: float


def _lattice_vertices(sim) -> np.ndarray:
    lat = sim._lattice(sim.state, sim.controls, {})
    return np.concatenate([s.vertices.reshape(-1, 3) for s in lat.surfaces])


def gust_lead_distance(sim) -> float:
    """Distance [m] along the flight path from the reference point to the gust lead point:
    the foremost lattice vertex plus one step of flight ``U dt``."""
    axes = flight_axes(sim.heading0)
    ref = sim.state.pos[sim.model.reference_node]
    ahead = (_lattice_vertices(sim) - ref) @ axes[0]
    return float(ahead.max() + sim.trim_result.airspeed * sim.dt)


def impulse_responses(make_sim, n_steps: int, inputs=CONTROL_INPUTS + GUST_INPUTS,
                      amplitudes: dict | None = None, progress=None,
                      store=None, workers: int = 1) -> MarkovParameters:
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
        Channels among ``CONTROL_INPUTS + GUST_INPUTS``.
    amplitudes : dict, optional
        Pulse amplitudes overriding :data:`DEFAULT_AMPLITUDES`.
    progress : callable(str), optional
        Called with a message after every channel.
    store : callable(name) -> path, optional
        Where each channel's responses (and each flight, ``<stem>_plus``/``_minus``) are
        kept (.npy) as soon as they are flown; what is found there is read instead of flown
        again, so an interrupted build resumes.
    """
    amps = {**DEFAULT_AMPLITUDES, **(amplitudes or {})}
    bad = [c for c in inputs if c not in DEFAULT_AMPLITUDES]
    if bad or not inputs:
        raise ValueError(f"inputs must be channels among {tuple(DEFAULT_AMPLITUDES)}; got "
                         f"{tuple(inputs)}")
    if int(n_steps) != n_steps or n_steps < 2:
        raise ValueError(f"n_steps must be an integer >= 2; got {n_steps}")
    start = time.perf_counter()
    probe = make_sim(None)
    lead = gust_lead_distance(probe)
    axes = flight_axes(probe.heading0)
    origin = probe.state.pos[probe.model.reference_node].copy()
    width = probe.trim_result.airspeed * probe.dt
    M = mirror_matrix()
    flown, todo = {}, []
    for name in dict.fromkeys(MIRRORED_INPUTS.get(k, k) for k in inputs):
        path = store(name) if store is not None else None
        if path is not None and path.exists():
            y = np.load(path)
            if y.shape == (n_steps + 1, len(OUTPUTS)):
                flown[name] = y
                continue
        eps = float(amps[name])
        if not (np.isfinite(eps) and eps > 0):
            raise ValueError(f"pulse amplitude of {name!r} must be > 0; got {eps}")
        todo.append((name, eps, path))
    jobs, paths = [], []
    for name, eps, path in todo:
        for sign, tag in ((1.0, "plus"), (-1.0, "minus")):
            jobs.append((make_sim, name, sign * eps, n_steps, axes, origin, lead, width))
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

    if workers > 1 and len(left) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(min(workers, len(left)),
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(_fly_star, jobs[k]): k for k in left}
            for f in as_completed(futures):
                keep(futures[f], f.result())
    else:
        for k in left:
            keep(k, _fly_star(jobs[k]))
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
        y = flown[MIRRORED_INPUTS.get(name, name)]
        if name in MIRRORED_INPUTS:
            y = y @ M.T
        elif name in SYMMETRIC_INPUTS:
            y = 0.5 * (y + y @ M.T)
        elif name in ANTISYMMETRIC_INPUTS:
            y = 0.5 * (y - y @ M.T)
        Y[:, :, j] = y
    return MarkovParameters(Y, probe.dt, tuple(inputs), OUTPUTS, lead,
                            time.perf_counter() - start)


def _fly_star(job) -> np.ndarray:
    return _fly(*job)


def _fly(make_sim, name, eps, n_steps, axes, origin, lead, width) -> np.ndarray:
    """Outputs (n_steps + 1, n_outputs) of one flight with a pulse ``eps`` in channel
    ``name``."""
    if name in GUST_INPUTS:
        direction = axes[GUST_INPUTS.index(name)]
        sim = make_sim(ImpulseGust(eps, direction, axes[0], origin, lead, width))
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
