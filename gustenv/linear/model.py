"""The linear flight model: a discrete-time state-space system about a trim.

``x_(k+1) = A x_k + B u_k``, ``y_k = C x_k + D u_k`` at the time step ``dt``, with ``u`` the
control deflections about trim and the gust inputs (the gust at the gust lead point,
:mod:`gustenv.linear.channels`, or its spanwise station values, :mod:`gustenv.linear.spanwise`)
and ``y`` the deviations of root loads and flight state from trim. The state is the balanced aeroelastic state of the realisation followed by four
kinematic integrators (altitude, heading, along- and cross-track position), which are exact
and marginally stable by nature (eigenvalue 1).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field

import numpy as np

from gustenv._atomic import atomic_path
from gustenv.linear._kernels import advance
from gustenv.linear.channels import (CONTROL_INPUTS, GUST_INPUTS, KINEMATIC, flight_axes)
from gustenv.linear.spanwise import parse_channel, projection
from gustenv.wind import WindField

__all__ = ["LinearModel", "Mode", "augment_kinematics", "lateral_drift"]

@dataclass(frozen=True)
class Mode:
    """One eigenvalue of the linear model (one per complex-conjugate pair).

    Attributes
    ----------
    name : str
        Identified physical mode (e.g. ``"phugoid"``, ``"short period"``,
        ``"symmetric wing bending"``) or ``"aeroelastic"`` where none fits.
    z : complex
        Discrete-time eigenvalue.
    frequency : float
        Undamped natural frequency |log(z)| / dt / (2 pi) [Hz].
    damped_frequency : float
        Im(log z) / dt / (2 pi) [Hz].
    damping : float
        Damping ratio -Re(s) / |s|, s = log(z) / dt.
    period : float
        Damped period [s] (inf for a real mode).
    time_constant : float
        -1 / Re(s) [s] (negative: growth).
    participation : dict
        Output name -> share of the mode's scaled output magnitude.
    weight : float
        The mode's share of the model's response: the H2 norm of its term
        ``R / (z - lambda)`` (residue ``R = (C v)(w^T B)``, v and w^T its right and left
        eigenvectors; inputs scaled by their identification pulse amplitudes, outputs by
        their steady RMS), ``||R||_F / sqrt(1 - |lambda|^2)`` (its pair counted twice).
    """

    name: str
    z: complex
    frequency: float
    damped_frequency: float
    damping: float
    period: float
    time_constant: float
    participation: dict = field(repr=False)
    weight: float = 0.0


def augment_kinematics(A, B, C, outputs: tuple, dt: float, heading_speed: float = 0.0):
    """Append the kinematic integrators of :data:`~gustenv.linear.channels.KINEMATIC`, one
    after the other: ``z_(k+1) = z_k + dt / 2 (v_k + v_(k+1))`` with ``v = C_v x`` the rate
    row in the system augmented so far. With ``heading_speed`` U [m/s] the ``lateral_speed``
    row of ``C`` is the lateral *drift* ``lateral_speed - U heading`` (which decays where the
    lateral speed itself does not: a turn leaves the heading changed) and becomes
    ``drift + U heading`` once the heading integrator exists. Returns (A, B, C, names)."""
    A, B, C = (np.asarray(M, dtype=float) for M in (A, B, C))
    names = list(outputs)
    for name, rate in KINEMATIC:
        if rate == "lateral_speed" and heading_speed:
            C = C.copy()
            C[names.index(rate)] += heading_speed * C[names.index("heading")]
        n, m = B.shape
        cv = C[names.index(rate)]
        A2 = np.zeros((n + 1, n + 1))
        A2[:n, :n] = A
        A2[n, :n] = 0.5 * dt * cv @ (np.eye(n) + A)
        A2[n, n] = 1.0
        B2 = np.vstack([B, 0.5 * dt * cv @ B])
        C2 = np.zeros((C.shape[0] + 1, n + 1))
        C2[:-1, :n] = C
        C2[-1, n] = 1.0
        A, B, C = A2, B2, C2
        names.append(name)
    return A, B, C, tuple(names)


def lateral_drift(Y: np.ndarray, outputs: tuple, dt: float, heading_speed: float):
    """Markov parameters ``Y`` (n_steps + 1, p, m) with the ``lateral_speed`` row replaced by
    the drift ``lateral_speed - U heading`` of :func:`augment_kinematics`, the heading the
    trapezoidal integral of ``heading_rate`` (the integrator's own rule)."""
    Y = np.array(Y, dtype=float)
    hr = Y[:, outputs.index("heading_rate")]
    heading = dt * (np.cumsum(hr, axis=0) - 0.5 * hr - 0.5 * hr[:1])
    Y[:, outputs.index("lateral_speed")] -= heading_speed * heading
    return Y


class LinearModel:
    """A linear aeroelastic flight model about a trim (see the module docstring).

    Parameters
    ----------
    A, B, C, D : arrays (n, n), (n, m), (p, n), (p, m)
    dt : float
        Time step [s].
    inputs, outputs : tuple of str
        Channel names (:mod:`gustenv.linear.channels`).
    info : dict
        Trim and build data: ``alpha``, ``elevator``, ``thrust``, ``airspeed`` (trim, SI),
        ``trim_loads`` (6,) [N m], ``lead_distance`` [m] (gust lead point ahead of the
        reference point), ``aero_order`` (balanced states before the integrators),
        ``hankel_singular_values``, ``error_bound``, ``build_time`` [s], ``key``; with
        spanwise gust inputs ``gust_stations`` (K,), ``gust_line`` (M, 3) and
        ``gust_weights`` (M,) (:func:`gustenv.linear.identification.gust_line`).
    """

    def __init__(self, A, B, C, D, dt: float, inputs, outputs, info: dict):
        self.A, self.B = np.ascontiguousarray(A, float), np.ascontiguousarray(B, float)
        self.C, self.D = np.ascontiguousarray(C, float), np.ascontiguousarray(D, float)
        n, m = self.B.shape
        p = self.C.shape[0]
        if self.A.shape != (n, n) or self.C.shape != (p, n) or self.D.shape != (p, m):
            raise ValueError(f"inconsistent shapes A {self.A.shape}, B {self.B.shape}, "
                             f"C {self.C.shape}, D {self.D.shape}")
        self.dt = float(dt)
        self.inputs, self.outputs = tuple(inputs), tuple(outputs)
        if len(self.inputs) != m or len(self.outputs) != p:
            raise ValueError(f"{len(self.inputs)} input and {len(self.outputs)} output names "
                             f"for B {self.B.shape}, C {self.C.shape}")
        self.info = dict(info)
        self.input_index = {k: i for i, k in enumerate(self.inputs)}
        self.output_index = {k: i for i, k in enumerate(self.outputs)}
        self.controls = tuple(c for c in self.inputs if c in CONTROL_INPUTS)
        self.gusts = tuple(c for c in self.inputs if parse_channel(c)[0] in GUST_INPUTS)
        self._gust_sampling()
        self.x = np.zeros(n)

    def _gust_sampling(self) -> None:
        """The gust line and the matrices turning its samples into the gust inputs."""
        info = self.info
        line = info.get("gust_line")
        if line is None:
            line = np.array([[float(info.get("lead_distance", 0.0)), 0.0, 0.0]])
        #: Points (M, 3) where the gust is sampled: offsets from the reference point in the
        #: trim flight frame (forward, left, up) [m].
        self.gust_line = np.asarray(line, dtype=float).reshape(-1, 3)
        m = self.gust_line.shape[0]
        weights = np.asarray(info.get("gust_weights", np.ones(m)), dtype=float)
        stations = np.asarray(info.get("gust_stations", np.zeros(1)), dtype=float)
        P = projection(stations, self.gust_line[:, 1], weights) if m > 1 else np.ones((1, 1))
        mean = weights / weights.sum()
        #: Gust inputs from line samples g (M, 3) in the flight frame:
        #: ``u[k] = gust_projection[k] @ g[:, gust_direction[k]]``.
        self.gust_projection = np.zeros((len(self.gusts), m))
        self.gust_direction = np.zeros(len(self.gusts), dtype=np.int64)
        for k, name in enumerate(self.gusts):
            base, j = parse_channel(name)
            self.gust_direction[k] = GUST_INPUTS.index(base)
            self.gust_projection[k] = mean if j is None else P[j]

    def gust_inputs(self, samples) -> np.ndarray:
        """The gust inputs (in ``self.gusts`` order) of gust velocities ``samples`` (M, 3) at
        the ``gust_line`` points, in the trim flight frame (forward, left, up) [m/s]."""
        g = np.asarray(samples, dtype=float)
        if g.shape != self.gust_line.shape:
            raise ValueError(f"gust samples must have the gust line's shape "
                             f"{self.gust_line.shape}; got {g.shape}")
        return np.einsum("km,mk->k", self.gust_projection, g[:, self.gust_direction])

    @property
    def order(self) -> int:
        return self.A.shape[0]

    # ------------------------------------------------------------------ stepping
    def reset(self) -> None:
        """Back to the trim (zero state)."""
        self.x = np.zeros(self.order)

    def _input(self, u, gust) -> np.ndarray:
        vec = np.zeros(len(self.inputs))
        for group, values in (("control", u), ("gust", gust)):
            if values is None:
                continue
            if isinstance(values, dict):
                for k, v in values.items():
                    rows = [self.input_index[k]] if k in self.input_index else \
                        [i for i, c in enumerate(self.inputs) if parse_channel(c)[0] == k] \
                        if group == "gust" else []
                    if not rows:
                        raise ValueError(f"unknown {group} input {k!r}; inputs: {self.inputs}")
                    vec[rows] = float(v)
                continue
            names = self.controls if group == "control" else self.gusts
            arr = np.asarray(values, dtype=float)
            if group == "gust" and arr.size != len(names) and arr.shape in \
                    ((3,), self.gust_line.shape):
                arr = self.gust_inputs(np.broadcast_to(arr, self.gust_line.shape))
            arr = arr.ravel()
            if arr.size != len(names):
                extra = f", (3,) uniform or {self.gust_line.shape} samples on the gust line" \
                    if group == "gust" else ""
                raise ValueError(f"{group} must have {len(names)} entries {names}{extra}; "
                                 f"got shape {np.shape(values)}")
            for k, v in zip(names, arr):
                vec[self.input_index[k]] = v
        if not np.all(np.isfinite(vec)):
            raise ValueError(f"inputs must be finite; got {vec.tolist()}")
        return vec

    def step(self, u=None, gust=None) -> np.ndarray:
        """Advance one step with control deflections ``u`` about trim [rad] (dict by name or
        array in ``self.controls`` order) held during the step and the gust at the step's
        start [m/s]: a dict by input name (a spanwise channel's base name, e.g.
        ``"gust_up"``, sets all its stations), an array in ``self.gusts`` order, a (3,)
        gust uniform across the span (forward, left, up in the trim flight frame) or samples
        (M, 3) on ``gust_line`` (:meth:`gust_inputs`); returns the outputs at the step's end
        (deviations from trim)."""
        vec = self._input(u, gust)
        y = np.empty(self.C.shape[0])
        x = np.empty(self.order)
        advance(self.A, self.B, self.C, self.x, vec, x, y)
        self.x = x
        return y

    def output(self) -> np.ndarray:
        """Outputs now (deviations from trim), without feed-through."""
        return self.C @ self.x

    def simulate(self, wind: WindField, duration: float, controls=None, *,
                 position=(0.0, 0.0, 10.0), heading: float = math.pi,
                 mean_wind=None) -> dict:
        """Fly ``duration`` seconds from trim through ``wind``.

        The gust inputs at step k come from the wind on the gust line (``gust_line``: the
        lead point, or the wings' leading edges moved to it) at t_k, less ``mean_wind``
        (default: the wind at ``position`` at t = 0), in the trim flight frame
        (:meth:`gust_inputs`). The reference point moves
        along the trimmed track at airspeed plus mean wind, plus the model's along-,
        cross-track and altitude deviations.

        Parameters
        ----------
        controls : None, dict, (n_steps, n_controls) array or callable(k, y) -> dict
            Deflections about trim [rad].

        Returns
        -------
        dict with ``t`` (n + 1,), ``y`` (n + 1, p) outputs, ``u`` (n, m) inputs, ``outputs``.
        """
        if not (np.isfinite(duration) and duration > 0):
            raise ValueError(f"duration must be > 0 s; got {duration}")
        n = int(round(duration / self.dt))
        pos0 = np.asarray(position, dtype=float)
        axes = flight_axes(heading)
        mean = wind.velocity(pos0[None], 0.0)[0] if mean_wind is None else \
            np.asarray(mean_wind, dtype=float)
        ground = mean + self.info["airspeed"] * axes[0]
        line = self.gust_line @ axes                 # (M, 3) offsets in G
        idx = [self.output_index[k] for k in ("along_track", "cross_track", "altitude")]
        self.reset()
        y = np.zeros((n + 1, len(self.outputs)))
        uu = np.zeros((n, len(self.inputs)))
        for k in range(n):
            t = k * self.dt
            dev = y[k, idx]
            p = pos0 + ground * t + dev[0] * axes[0] + dev[1] * axes[1]
            p[2] += dev[2]
            g = self.gust_inputs((wind.velocity(p + line, t) - mean) @ axes.T)
            if callable(controls):
                u = controls(k, y[k])
            elif controls is None or isinstance(controls, dict):
                u = controls
            else:
                u = np.asarray(controls)[k]
            y[k + 1] = self.step(u, g)
            uu[k] = self._input(u, g)
        return {"t": np.arange(n + 1) * self.dt, "y": y, "u": uu, "outputs": self.outputs}

    # ------------------------------------------------------------------ analysis
    def output_scale(self) -> np.ndarray:
        """Steady RMS of every output (p,) when all inputs are independent white sequences
        of their identification pulse amplitude (1 deg controls, 0.5 m/s gusts): the
        output covariance ``C W C^T`` with ``W = A W A^T + B S^2 B^T`` of the balanced
        part; 1 for the kinematic outputs (which grow without bound)."""
        if "_output_scale" not in self.__dict__:
            from scipy.linalg import solve_discrete_lyapunov

            from gustenv.linear.identification import DEFAULT_AMPLITUDES

            na = int(self.info.get("aero_order", self.order))
            amp = np.array([DEFAULT_AMPLITUDES[parse_channel(k)[0]] for k in self.inputs])
            Bs = self.B[:na] * amp[None, :]
            W = solve_discrete_lyapunov(self.A[:na, :na], Bs @ Bs.T)
            Ca = self.C[:, :na]
            var = np.einsum("ij,jk,ik->i", Ca, W, Ca)
            self._output_scale = np.where(var > 0, np.sqrt(np.maximum(var, 0.0)), 1.0)
        return self._output_scale

    def eigen(self) -> list:
        """The model's modes (one per conjugate pair; the kinematic integrators left out),
        sorted by natural frequency; see :class:`Mode`.

        Naming rule: the mode's output vector ``y = C v`` (v its eigenvector) is scaled by
        each output's steady RMS (:meth:`output_scale`), so an output counts by how much
        the mode moves it relative to how much it moves at all; its shares summed over the
        groups structural (root loads, tip heights), longitudinal (airspeed, alpha, pitch,
        q, vertical and forward speed) and lateral (roll, p, r, sideslip, heading rate,
        lateral speed) pick the group (see ``_mode_name``). Symmetric vs antisymmetric: the
        nearer of ``y`` to its mirror image ``+M y`` or ``-M y``
        (:func:`~gustenv.linear.identification.mirror_matrix`: right and left swapped,
        lateral quantities negated).

        Flight-mode names (``"phugoid"``, ``"short period"``, ``"dutch roll"``,
        ``"spiral"``, ``"roll subsidence"``) are given below :data:`FLIGHT_BAND_HZ` only
        (above it the participation rule's flight groups are aeroelastic modes of the
        wings, named ``"aeroelastic"``), and to one mode each: the one with the largest
        :attr:`Mode.weight` (its share of the model's H2 norm) keeps the name, the others
        are ``"longitudinal (secondary)"`` or ``"lateral (secondary)"`` (ERA fits several
        weak, often heavily damped low-frequency modes beside the physical one,
        docs/linear/README.md)."""
        from gustenv.linear.identification import DEFAULT_AMPLITUDES, mirror_matrix

        na = int(self.info.get("aero_order", self.order))
        z, V = np.linalg.eig(self.A[:na, :na])
        Y = self.C[:, :na] @ V
        scale = self.output_scale()
        M = mirror_matrix(self.outputs)
        kinematic = np.array([k in dict(KINEMATIC) for k in self.outputs])
        amp = np.array([DEFAULT_AMPLITUDES[parse_channel(k)[0]] for k in self.inputs])
        WB = np.linalg.solve(V, self.B[:na] * amp[None, :])          # w_i^T B, scaled
        modes = []
        for i in np.flatnonzero(z.imag >= -1e-12):
            s = np.log(complex(z[i])) / self.dt
            wn = abs(s)
            ys = np.where(kinematic, 0.0, Y[:, i] / scale)
            share = np.abs(ys) / max(np.abs(ys).sum(), 1e-300)
            part = {k: float(v) for k, v in zip(self.outputs, share)}
            symmetric = np.linalg.norm(ys - M @ ys) <= np.linalg.norm(ys + M @ ys)
            pair = 1.0 if abs(z[i].imag) <= 1e-12 else 2.0
            weight = pair * np.linalg.norm(ys) * np.linalg.norm(WB[i]) / \
                math.sqrt(max(1.0 - abs(z[i]) ** 2, 1e-300))
            modes.append(Mode(_mode_name(part, s, symmetric), complex(z[i]), wn / (2 * np.pi),
                              abs(s.imag) / (2 * np.pi), -s.real / wn if wn > 0 else 0.0,
                              2 * np.pi / abs(s.imag) if abs(s.imag) > 1e-12 else math.inf,
                              -1.0 / s.real if s.real != 0 else math.inf, part,
                              float(weight)))
        return sorted(_unique_flight_names(modes), key=lambda m: m.frequency)

    def poles(self) -> np.ndarray:
        """Continuous-time equivalents ``log(z) / dt`` of all eigenvalues [1/s]."""
        return np.log(np.linalg.eigvals(self.A).astype(complex)) / self.dt

    # ------------------------------------------------------------------ storage
    def save(self, path) -> None:
        """Write to ``path`` (.npz)."""
        scalars = {k: v for k, v in self.info.items() if not isinstance(v, np.ndarray)}
        arrays = {f"info_{k}": v for k, v in self.info.items() if isinstance(v, np.ndarray)}
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            np.savez(f, A=self.A, B=self.B, C=self.C, D=self.D, dt=self.dt,
                     inputs=np.array(self.inputs), outputs=np.array(self.outputs),
                     info=json.dumps(scalars), **arrays)

    @classmethod
    def load(cls, path) -> "LinearModel":
        """Read a model written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as f:
            info = json.loads(str(f["info"]))
            info.update({k[5:]: f[k] for k in f.files if k.startswith("info_")})
            return cls(f["A"], f["B"], f["C"], f["D"], float(f["dt"]),
                       tuple(str(s) for s in f["inputs"]), tuple(str(s) for s in f["outputs"]),
                       info)


#: Flight-mode names given to one mode each (:meth:`LinearModel.eigen`) -> the name of the
#: others.
FLIGHT_MODES = {"phugoid": "longitudinal (secondary)", "short period":
                "longitudinal (secondary)", "dutch roll": "lateral (secondary)",
                "spiral": "lateral (secondary)", "roll subsidence": "lateral (secondary)"}


#: Natural frequency [Hz] below which flight-mode names are given. On the flexible HALE's
#: model the participation rule alone calls ~80 modes of 4-20 Hz "dutch roll" or "short
#: period" (their outputs are the body rates and angles the vibrating wings move); its
#: phugoid, spiral and short period are below 1 Hz.
FLIGHT_BAND_HZ = 2.0


def _unique_flight_names(modes: list) -> list:
    """``modes`` with the :data:`FLIGHT_MODES` names limited to :data:`FLIGHT_BAND_HZ` and
    each kept by its largest-weight mode only."""
    modes = [dataclasses.replace(m, name="aeroelastic") if m.name in FLIGHT_MODES and
             m.frequency >= FLIGHT_BAND_HZ else m for m in modes]
    keep = {}
    for m in modes:
        if m.name in FLIGHT_MODES and (m.name not in keep or m.weight > keep[m.name].weight):
            keep[m.name] = m
    return [m if m.name not in FLIGHT_MODES or keep[m.name] is m else
            dataclasses.replace(m, name=FLIGHT_MODES[m.name]) for m in modes]


def _mode_name(part: dict, s: complex, symmetric: bool) -> str:
    """A physical name from a mode's output participation (heuristic; "aeroelastic" when no
    group dominates)."""
    def total(*keys):
        return sum(v for k, v in part.items() if any(k == q or k.startswith(q + "_")
                                                      for q in keys))
    oscill = abs(s.imag) > 1e-3 * max(abs(s), 1e-12)
    loads = total("torsion", "oop", "ip")
    lon = total("airspeed", "alpha", "pitch", "q", "vertical_speed", "forward_speed")
    lat = total("roll", "p", "r", "sideslip", "heading_rate", "lateral_speed")
    tips = total("tip_z")
    if loads + tips > max(lon, lat):
        kind = max((total("torsion"), "torsion"), (total("oop") + tips, "bending"),
                   (total("ip"), "in-plane bending"))[1]
        return f"{'symmetric' if symmetric else 'antisymmetric'} wing {kind}"
    if lon >= lat:
        if not oscill:
            return "longitudinal (real)"
        return "phugoid" if total("airspeed", "forward_speed") > total("alpha", "q") \
            else "short period"
    if not oscill:
        return "roll subsidence" if total("p") > total("roll", "heading_rate") else "spiral"
    return "dutch roll"
