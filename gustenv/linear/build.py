"""``linearise``: the linear flight model of an aircraft about its level-flight trim, cached on
disk.

Route (``docs/linear/README.md``): the Markov parameters of the nonlinear coupled
discrete-time map about the trim, by central differences of pulse responses
(:mod:`gustenv.linear.identification`); a balanced realisation of them by ERA at the order
where the Hankel singular values reach the responses' noise (``ERA_RTOL``: the "full"
identified model, checked stable); square-root balanced truncation of that model to the order
set by the Hankel-singular-value error bound ``rtol`` (:mod:`gustenv.linear.realisation`);
then the exact kinematic integrators (:func:`~gustenv.linear.model.augment_kinematics`).
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import time
from pathlib import Path

import numpy as np

from gustenv.errors import ModelOrderError, TrimError
from gustenv.linear.channels import INPUTS, OUTPUTS
from gustenv.linear.identification import (DEFAULT_AMPLITUDES, PULSE_VERSION,
                                           impulse_responses)
from gustenv.linear.model import LinearModel, augment_kinematics, lateral_drift
from gustenv.linear.realisation import balanced_truncation, era
from gustenv.linear.spanwise import expand_inputs, parse_channel

__all__ = ["linearise", "linear_key", "MODEL_SOURCES", "DEFAULT_FSI_TOL", "TRIM_TOL", "GUST_STATIONS"]

log = logging.getLogger(__name__)

#: FSI tolerance of the identification flights (the env's is 1e-4): the pulse responses are
#: differences of two flights, so the coupling error must stay well below them.
DEFAULT_FSI_TOL = 1e-6

#: Relative Hankel-singular-value bound of the ERA realisation (the "full" identified model
#: that balanced truncation then reduces): its discarded tail is at the pulse responses'
#: noise level.
ERA_RTOL = 1e-5

#: Relative Hankel-singular-value bound of the balanced truncation (``2 sum_(i>n) sigma_i <=
#: rtol sigma_1``, scaled units).
ORDER_RTOL = 5e-3

#: Spanwise gust stations of the default model (:mod:`gustenv.linear.spanwise`): tips, mid
#: semispans and centre. Three (tips and centre) keep each wing's mean gust and first moment
#: but miss most of the antisymmetric root bending that a Kaimal plane's small-scale w makes
#: (docs/linear/README.md "Kaimal": antisymmetric OOP RMS ratio 0.12-0.16 with three, 0.68-0.86
#: with five).
GUST_STATIONS = 5

#: Largest trim residual (force [N] / moment [N m]) accepted as a trim.
TRIM_TOL = 1e-3

#: The modules of this package that a flight model is built from (its cache key digests their
#: source): controllers and analyses designed on a model (``control.py``, ``flutter.py``,
#: ``structural.py``) are not among them, so editing them keeps the cached models.
MODEL_SOURCES = ("_kernels.py", "build.py", "channels.py", "identification.py", "model.py",
                 "realisation.py", "spanwise.py")

_DIGESTS: dict = {}


def _digest(names) -> bytes:
    """SHA-256 of the named modules of this package."""
    key = tuple(names)
    if key not in _DIGESTS:
        h = hashlib.sha256()
        folder = Path(__file__).resolve().parent
        files = [folder / n for n in names]
        for f in files:
            h.update(f.name.encode())
            h.update(f.read_bytes())
        _DIGESTS[key] = h.digest()
    return _DIGESTS[key]


def linear_key(trim_key: str, settings: dict, modules=MODEL_SOURCES) -> str:
    """SHA-256 of everything a linear model depends on: the trim's key (aircraft data, flight
    condition, dt, wake panels, solver sources), the identification and reduction settings and
    the source of this package's ``modules`` (default :data:`MODEL_SOURCES`; the stored pulse responses depend
    on ``channels.py`` and :data:`~gustenv.linear.identification.PULSE_VERSION` only)."""
    h = hashlib.sha256(trim_key.encode())
    h.update(repr(sorted(settings.items())).encode())
    h.update(_digest(modules))
    return h.hexdigest()


def _make_sim(cm, tr, dt, wake_panels, fsi_tol, wind):
    """A trimmed simulation in still air plus ``wind`` for the pulse flights. ``cm`` may be a
    preset name and ``tr`` a (airspeed, rho, gravity, disk) tuple: a worker process then
    builds the model and reads the trim from the disk cache itself — arrays unpickled from
    the parent arrive read-only and would make numba compile new specialisations of every
    kernel (minutes of CPU per worker, measured)."""
    from gustenv.sim import Simulation

    if isinstance(cm, str):
        from gustenv.envs.cache import get_model, get_trim

        cm = get_model(cm)
        airspeed, rho, gravity, disk = tr
        tr = get_trim(cm, airspeed=airspeed, rho=rho, gravity=gravity, dt=dt,
                      wake_panels=wake_panels, disk=disk)
    return Simulation(cm, wind, dt=dt, airspeed=tr.airspeed, rho=tr.rho, gravity=tr.gravity,
                      wake_panels=wake_panels, trim_result=tr, fsi_tol=fsi_tol,
                      rate_limits=False)


def linearise(model="flexible", *, airspeed: float = 10.0, dt: float = 0.025,
              rho: float = 1.225, gravity: float = 9.81, wake_panels: int = 20,
              duration: float = 30.0, order: int | None = None, rtol: float = ORDER_RTOL,
              inputs=INPUTS, amplitudes: dict | None = None,
              fsi_tol: float = DEFAULT_FSI_TOL, trim_result=None, trim_tol: float = TRIM_TOL,
              check_stable: bool = True, cache_dir=None, progress=None,
              workers: int | None = None,
              gust_stations: int = GUST_STATIONS) -> LinearModel:
    """The linear aeroelastic flight model of ``model`` about its level-flight trim.

    Parameters
    ----------
    model : str, Aircraft or CoupledModel
        HALE preset name (``"flexible"``, ``"stiff"``, ``"sharpy"``) or model.
    airspeed, dt, rho, gravity, wake_panels
        Flight condition and discretisation [m/s, s, kg/m^3, m/s^2, rows] (as the env's).
    duration : float
        Length of every pulse response [s]; it bounds the slowest dynamics identified
        (flexible HALE: 24 s keeps the symmetric responses within 0.2 % of the 30 s model's
        but not the antisymmetric ones, docs/linear/README.md "ROM build time").
    order : int, optional
        Balanced states kept; default the smallest meeting ``rtol``.
    rtol : float
        Relative Hankel-singular-value error bound for the automatic order
        (:data:`ORDER_RTOL`).
    inputs : sequence of str
        Input channels (:data:`~gustenv.linear.channels.INPUTS`); with ``gust_stations > 1``
        the model has ``gust_stations`` station inputs for each of the forward and vertical
        gusts (``gust_up_s0`` ... from the right tip to the left,
        :mod:`gustenv.linear.spanwise`).
    amplitudes : dict, optional
        Pulse amplitudes overriding :data:`~gustenv.linear.identification.DEFAULT_AMPLITUDES`.
    fsi_tol : float
        FSI tolerance of the identification flights.
    trim_result : TrimResult, optional
        Linearise about this trim (default the cached trim of the env).
    trim_tol : float
        Largest accepted trim residual [N, N m].
    check_stable : bool
        Raise :class:`~gustenv.errors.UnstableModelError` if the reduced model is unstable.
    cache_dir : None, False or path
        Disk cache folder (None: ``$GUSTENV_CACHE_DIR`` or ~/.cache/gustenv; False: none); the
        model is stored under ``<cache_dir>/linear/<key>.npz`` (:func:`linear_key`), the
        pulse responses under ``<cache_dir>/linear/pulses/`` (an interrupted build resumes).
    progress : callable(str), optional
        Called with a message when the pulse flights are done.
    workers : int, optional
        Processes flying the pulse flights in parallel (for all inputs 10 flights, plus 4 per
        extra pair of spanwise stations). Default: 2 where ``model`` is a preset name and no
        ``trim_result`` is given (the workers then build the model and read the trim from
        the disk cache themselves) and two or more cores are available to this process,
        else 1 (a model passed to workers arrives read-only and makes numba recompile its
        kernels in each).
    gust_stations : int
        Spanwise gust stations: 1 (the gust at one lead point on the centreline) or an odd
        number >= 3 (:mod:`gustenv.linear.spanwise`).

    Raises
    ------
    TrimError
        The trim's residual exceeds ``trim_tol``.
    ModelOrderError
        ``order`` is outside 1 .. the rank of the identified Hankel matrix.
    UnstableModelError
        The reduced model has an eigenvalue outside the unit circle.
    """
    from gustenv.envs.cache import cache_dir as folder_of, get_model, get_trim, trim_key

    cm = get_model(model)
    tr = trim_result if trim_result is not None else get_trim(
        cm, airspeed=airspeed, rho=rho, gravity=gravity, dt=dt, wake_panels=wake_panels,
        disk=cache_dir)
    if not float(np.abs(tr.residual).max()) <= trim_tol:
        raise TrimError(tr.residual, trim_tol)
    if not (np.isfinite(duration) and duration >= 4 * dt):
        raise ValueError(f"duration must be >= 4 dt = {4 * dt} s; got {duration}")
    inputs = tuple(inputs)
    unknown = set(inputs) - set(DEFAULT_AMPLITUDES) or \
        set(amplitudes or {}) - set(DEFAULT_AMPLITUDES)
    if unknown or not inputs:
        raise ValueError(f"unknown input channel(s) {sorted(unknown)}; valid: {INPUTS}")
    model_inputs = expand_inputs(inputs, gust_stations)
    amps = {k: float(v) for k, v in {**DEFAULT_AMPLITUDES, **(amplitudes or {})}.items()}
    n_steps = int(round(duration / dt))
    settings = {"n_steps": n_steps, "order": order, "rtol": float(rtol), "inputs": inputs,
                "amplitudes": tuple(sorted(amps.items())), "fsi_tol": float(fsi_tol),
                "alpha": float(tr.alpha), "elevator": float(tr.elevator),
                "thrust": float(tr.thrust), "gust_stations": int(gust_stations)}
    tkey = trim_key(cm, tr.airspeed, tr.rho, tr.gravity, dt, wake_panels)
    key = linear_key(tkey, settings)
    pulse_key = linear_key(tkey, {**{k: v for k, v in settings.items()
                                     if k not in ("order", "rtol", "inputs",
                                                  "gust_stations")},
                                  "version": PULSE_VERSION}, modules=("channels.py",))
    folder = folder_of(cache_dir)
    path = folder / "linear" / f"{key}.npz" if folder is not None else None
    store = (lambda name: folder / "linear" / "pulses" / f"{pulse_key[:32]}_{name}.npy") \
        if folder is not None else None
    if path is not None and path.exists():
        try:
            lin = LinearModel.load(path)
            log.info("linear model read from %s", path)
            return lin
        except (OSError, ValueError, KeyError) as err:
            log.warning("ignoring unreadable linear model %s (%s)", path, err)
    start = time.perf_counter()
    by_name = isinstance(model, str) and trim_result is None
    if workers is None:
        workers = 2 if by_name and len(os.sched_getaffinity(0)) >= 2 else 1
    if workers > 1 and by_name:
        make_sim = functools.partial(_make_sim, model, (airspeed, rho, gravity, cache_dir),
                                     dt, wake_panels, fsi_tol)
    else:
        make_sim = functools.partial(_make_sim, cm, tr, dt, wake_panels, fsi_tol)
    markov = impulse_responses(make_sim, n_steps, inputs=model_inputs, amplitudes=amps,
                               progress=progress, store=store, workers=workers,
                               gust_stations=gust_stations)
    scale = np.array([amps[parse_channel(k)[0]] for k in model_inputs])
    # a turn leaves the heading and so the lateral ground speed changed: the realisation
    # takes the decaying drift lateral_speed - U heading instead (augment_kinematics)
    Y = lateral_drift(markov.Y, OUTPUTS, dt, float(tr.airspeed))
    peak = np.abs(Y * scale[None, None, :]).max(axis=(0, 2))
    out_scale = np.where(peak > 0, peak, 1.0)
    full = era(Y, rtol=ERA_RTOL, input_scale=scale, output_scale=out_scale,
               check_stable=True, dt=dt, threads=max(1, workers))
    if order is not None and isinstance(order, (int, np.integer)) and \
            order > full.A.shape[0]:
        raise ModelOrderError(order, full.A.shape[0])
    if check_stable:
        real = balanced_truncation(full.A, full.B, full.C, order=order, rtol=rtol,
                                   input_scale=scale, output_scale=out_scale, dt=dt)
    else:
        real = full if order is None else era(Y, order=order, input_scale=scale,
                                              output_scale=out_scale, check_stable=False)
    A, B, C, names = augment_kinematics(real.A, real.B, real.C, OUTPUTS, dt,
                                        heading_speed=float(tr.airspeed))
    info = {"alpha": float(tr.alpha), "elevator": float(tr.elevator),
            "thrust": float(tr.thrust), "airspeed": float(tr.airspeed),
            "trim_loads": tr.root_loads().ravel(), "lead_distance": markov.lead_distance,
            "aero_order": int(real.A.shape[0]), "full_order": int(full.A.shape[0]),
            "hankel_singular_values": real.hankel_singular_values,
            "era_singular_values": full.hankel_singular_values,
            "error_bound": real.error_bound, "identification_time": markov.wall_time,
            "build_time": time.perf_counter() - start, "key": key,
            "markov_steps": n_steps, "gust_stations": markov.gust_stations,
            "gust_line": markov.gust_line, "gust_weights": markov.gust_weights}
    lin = LinearModel(A, B, C, np.zeros((C.shape[0], B.shape[1])), dt, model_inputs, names,
                      info)
    log.info("linear model: %d balanced states (+4 kinematic), bound %.3g, built in %.1f s",
             real.A.shape[0], real.error_bound, info["build_time"])
    if path is not None:
        try:
            lin.save(path)
        except OSError as err:
            log.warning("could not write linear model cache %s (%s)", path, err)
    return lin
