"""The coupled aeroelastic free-flight simulation: one steppable object.

Each :meth:`Simulation.step` advances the free-flying nonlinear beam (Newmark, absolute
coordinates) and the UVLM with its background-convected wake by ``dt``, iterating the two to
convergence (strong FSI coupling): the lattice is placed on the beam's trial state, the UVLM
solves the circulation with the wind sampled at the lattice, its loads go back to the beam
nodes, and the beam step is repeated from the same start until the nodal aerodynamic loads
stop changing (relative tolerance, Aitken-accelerated under-relaxation). The simulation starts
from a :func:`~gustenv.sim.trim.trim` solution flying level at the given position and heading.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from gustenv._threads import single_threaded_blas
from gustenv.aero import UVLM
from gustenv.errors import ConvergenceError
from gustenv.sim.config import SimulationConfig
from gustenv.sim.coupling import make_accelerator
from gustenv.sim.flight import air_data, attitude, frame_quaternion
from gustenv.sim.loads import root_moments
from gustenv.sim.model import CoupledModel, build_model
from gustenv.sim.placement import place_lattice
from gustenv.sim.trim import TrimResult, trim
from gustenv.structure import FrameMotion, Loads, NewmarkIntegrator, initial_state
from gustenv.wind import UniformWind, WindField

__all__ = ["Simulation", "StepResult"]

#: FSI iteration after which a step still not converged drops the quasi-Newton model's
#: secant columns from earlier steps (typical steps converge in 4-7 iterations; under abrupt
#: control inputs, stale columns can otherwise stall or diverge the coupling).
FSI_RESTART = 8

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class StepResult:
    """What one step produced.

    Attributes
    ----------
    t : float
        Time at the end of the step [s].
    root_loads : (2, 3)
        (torsion, OOP, IP) root moments of the (right, left) wing [N m].
    fsi_iterations : int
    controls : dict
        Control deflections applied during the step [rad] (aircraft convention).
    """

    t: float
    root_loads: np.ndarray
    fsi_iterations: int
    controls: dict


class Simulation:
    """A trimmed aircraft flying through a wind field, stepped in time.

    Parameters
    ----------
    model : CoupledModel or str
        Coupled model or HALE preset name (``"flexible"``, ``"stiff"``, ``"sharpy"``).
    wind : WindField, optional
        Ambient flow in G (default still air). The aircraft is trimmed in still air at
        ``airspeed`` and then flies relative to the local wind.
    dt : float, optional
        Time step [s]; shorthand for the ``dt`` setting.
    config : SimulationConfig, optional
        The settings (default ``SimulationConfig()``): time step, trim airspeed, FSI scheme,
        UVLM numerics, ... with their units and ranges (:class:`~gustenv.sim.SimulationConfig`).
    trim_result : TrimResult, optional
        Reuse a trim (it must be of the same model, airspeed, rho and gravity).
    **settings
        Fields of :class:`~gustenv.sim.SimulationConfig` replacing those of ``config``
        (``Simulation(model, wind, airspeed=12.0, fsi_tol=2e-4)``); an unknown name raises
        ``TypeError``.

    The settings in force are ``config`` (frozen and validated).
    """

    def __init__(self, model: CoupledModel | str = "flexible", wind: WindField | None = None,
                 dt: float | None = None, *, config: SimulationConfig | None = None,
                 trim_result: TrimResult | None = None, **settings):
        if isinstance(model, str):
            model = build_model(model)
        if not isinstance(model, CoupledModel):
            raise ValueError(f"model must be a CoupledModel or a preset name; got {model!r}")
        if config is None:
            config = SimulationConfig()
        elif not isinstance(config, SimulationConfig):
            raise ValueError(f"config must be a SimulationConfig; got {config!r}")
        if dt is not None:
            settings["dt"] = dt
        self.model = model
        self.wind = wind if wind is not None else UniformWind()
        self.config = config.updated(**settings)
        self._start(trim_result)

    def _start(self, trim_result: TrimResult | None) -> None:
        """Trim (unless given or clamped) and place the aircraft at t = 0 as ``self.config``
        says; build the UVLM, the integrator and the FSI accelerator."""
        cfg = self.config
        model = self.model
        self.fsi_criterion = cfg.fsi_criterion
        self.beam_iterations = cfg.beam_iterations
        self.dt = float(cfg.dt)
        self.rho, self.gravity = float(cfg.rho), float(cfg.gravity)
        self.fsi_tol, self.relaxation, self.max_fsi = cfg.fsi_tol, cfg.relaxation, int(cfg.max_fsi)
        self.rate_limits = cfg.rate_limits
        pos0 = np.asarray(cfg.position, dtype=float)
        w0 = self.wind.velocity(pos0[None], 0.0)[0]
        heading = cfg.heading
        if heading is None:
            horiz = np.hypot(w0[0], w0[1])
            heading = float(np.arctan2(-w0[1], -w0[0])) if horiz > 1e-9 else np.pi
        self.heading0 = float(heading)
        self.clamped = bool(cfg.clamped)
        beam = model.beam
        ref = model.reference_node
        self.controls = {name: 0.0 for name in model.control_names}
        self.limits = model.control_limits()
        if self.clamped:
            # wind-tunnel mode: frame A fixed in G at the given pitch, reference node clamped
            self.trim_result = None
            self.thrust = 0.0
            motion = FrameMotion(pos=pos0, quat=frame_quaternion(self.heading0, cfg.pitch))
            beam = beam.with_clamped([ref])
            state = initial_state(beam, motion)
        else:
            self.trim_result = trim_result or trim(model, airspeed=cfg.airspeed, rho=cfg.rho,
                                                   gravity=cfg.gravity, dt=cfg.dt,
                                                   wake_panels=cfg.wake_panels)
            tr = self.trim_result
            quat = frame_quaternion(self.heading0, tr.alpha)
            nose = np.array([np.cos(self.heading0), np.sin(self.heading0), 0.0])
            vel = w0 + tr.airspeed * nose                  # level flight relative to the air
            motion = FrameMotion(pos=pos0, quat=quat, vel=vel)
            state = initial_state(beam, motion, deformed=tr.state)
            if "elevator" in self.controls:
                self.controls["elevator"] = tr.elevator
            self.thrust = tr.thrust
        self.t = 0.0
        self._station_nodes = np.concatenate([sm.nodes for sm in model.surfaces])
        lattice = self._lattice(state, self.controls, {})
        self.uvlm = UVLM(lattice, self.dt, rho=self.rho, background=self.wind,
                         wake_rows=int(cfg.wake_panels), smooth_core=cfg.smooth_core,
                         numerics=cfg.numerics)
        aero = self.uvlm.initialise(lattice, 0.0, mode="steady")
        self._aero_loads = self._nodal_loads(aero, state)
        self.integrator = NewmarkIntegrator(beam, self.dt, state, self._loads(self._aero_loads),
                                            free=not self.clamped, damping=cfg.damping,
                                            reference_node=ref, reuse_tangent=False,
                                            motion=motion if self.clamped else None)
        self.state = self.integrator.state
        self.fsi_history: list[int] = []
        self.step_walls: list[float] = []    # wall time of each step of the last run() [s]
        self.accelerator = make_accelerator(cfg.coupling, cfg.relaxation)
        # loads below ~1e-3 of the weight (at 1 g) never decide convergence
        self._load_floor = 1e-3 * beam.total_mass() * max(self.gravity, 9.81)

    def trim(self, airspeed: float | None = None) -> TrimResult:
        """Trim for level flight at ``airspeed`` [m/s] (default: the current trim's) and
        restart the flight from that state at t = 0, at the initial position and heading.
        Returns the :class:`~gustenv.sim.trim.TrimResult`."""
        if self.clamped:
            raise ValueError("a clamped (wind-tunnel) simulation has no trim")
        if airspeed is None and self.trim_result is not None:
            result = self.trim_result
        else:
            if airspeed is not None:
                self.config = self.config.updated(airspeed=float(airspeed))
            c = self.config
            result = trim(self.model, airspeed=c.airspeed, rho=c.rho, gravity=c.gravity,
                          dt=c.dt, wake_panels=c.wake_panels)
        self._start(result)
        return result

    # ------------------------------------------------------------------ pieces
    def _lattice(self, state, controls, rates):
        defl = {k: (v, rates.get(k, 0.0)) for k, v in controls.items()}
        return place_lattice(self.model, state.pos, state.rotmats(), state.vel,
                             state.omega_spatial(), deflections=defl)

    def _nodal_loads(self, aero, state) -> np.ndarray:
        parts = [np.concatenate(aero.station_loads(s.name, state.pos[s.nodes]), axis=1)
                 for s in self.model.surfaces]
        out = np.zeros((self.model.beam.n_nodes, 6))
        np.add.at(out, self._station_nodes, np.concatenate(parts))
        return out

    def _state_change(self, previous, trial) -> float:
        """SHARPy's FSI residual: the larger of the relative changes of the structural state q
        (node positions about the reference node) and of its rate (node velocities) between
        consecutive iterations, each relative to its norm at the first iteration."""
        ref = self.model.reference_node
        q = trial.pos - trial.pos[ref]
        if previous is None:
            self._base = (max(np.linalg.norm(q), 1e-12), max(np.linalg.norm(trial.vel), 1.0))
            return np.inf
        dq = np.linalg.norm(q - (previous.pos - previous.pos[ref])) / self._base[0]
        dv = np.linalg.norm(trial.vel - previous.vel) / self._base[1]
        return float(max(dq, dv))

    def _predict_loads(self) -> np.ndarray:
        """Initial FSI guess: the last step's converged loads. (Linear extrapolation from the
        last two steps is worse here: 4.70 against 4.43 FSI iterations per step on 120 steps
        of the flexible HALE in regular turbulence — the light tail's loads carry step-to-step
        noise that extrapolation amplifies.)"""
        return self._aero_loads

    def _loads(self, aero_loads) -> Loads:
        follower = np.zeros((self.model.beam.n_nodes, 6))
        follower[self.model.thrust_node, 0] = self.thrust
        return Loads(dead=aero_loads, follower=follower,
                     gravity=np.array([0.0, 0.0, -self.gravity]))

    def _apply_command(self, command: dict | None) -> tuple:
        if command is None:
            return dict(self.controls), {k: 0.0 for k in self.controls}
        unknown = set(command) - set(self.controls) - {"thrust"}
        if unknown:
            raise ValueError(f"unknown control(s) {sorted(unknown)}; this aircraft has "
                             f"{sorted(self.controls)} and 'thrust'")
        new, rates = dict(self.controls), {}
        for name, value in command.items():
            v = float(value)
            if not np.isfinite(v):
                raise ValueError(f"control {name!r} command {value!r} is not finite")
            if name == "thrust":
                self.thrust = v
                continue
            lim, rate = self.limits[name]
            if abs(v) > lim:
                raise ValueError(f"control {name!r} command {v:.4f} rad is outside the "
                                 f"deflection limit +-{lim:.4f} rad")
            if self.rate_limits:
                step = rate * self.dt
                v = self.controls[name] + np.clip(v - self.controls[name], -step, step)
            new[name] = v
        rates = {k: (new[k] - self.controls[k]) / self.dt for k in new}
        return new, rates

    # ------------------------------------------------------------------ stepping
    def step(self, controls: dict | None = None) -> StepResult:
        """Advance one time step.

        Parameters
        ----------
        controls : dict, optional
            Commanded deflections [rad] by control name (aircraft convention, absolute: the
            trim elevator included) and optionally ``"thrust"`` [N]; unspecified controls hold
            their position.

        Raises
        ------
        ConvergenceError
            The FSI iteration did not converge in ``max_fsi`` iterations (residual history
            attached). The wake has then been advanced already: start a new simulation.
        ValueError
            Bad commands, or the wind field failing at a lattice or wake point (e.g. the
            aircraft left a non-periodic field or its time record).
        """
        with single_threaded_blas():
            return self._step(controls)

    def _step(self, controls: dict | None) -> StepResult:
        new_controls, rates = self._apply_command(controls)
        t_new = self.t + self.dt
        self.uvlm.advance(t_new)
        integ = self.integrator
        checkpoint = integ.checkpoint()
        single = self.beam_iterations == "single"
        if single:
            integ.begin_step()
        loads = self._predict_loads()
        acc = self.accelerator
        acc.start_step()
        history = []
        previous = None
        try:
            for k in range(self.max_fsi):
                if single:
                    trial, _ = integ.iterate(self._loads(loads), tangent="refresh")
                else:
                    if k:
                        integ.restore(checkpoint)
                    trial = integ.step(self._loads(loads), warm_start=k > 0)
                aero = self.uvlm.solve(self._lattice(trial, new_controls, rates))
                new = self._nodal_loads(aero, trial)
                if self.fsi_criterion == "loads":
                    scale = max(np.linalg.norm(new), self._load_floor)
                    history.append(float(np.linalg.norm(new - loads) / scale))
                else:
                    history.append(self._state_change(previous, trial))
                    previous = trial
                if history[-1] < self.fsi_tol:
                    loads = new
                    break
                if k + 1 == FSI_RESTART:
                    acc.restart()
                loads = acc.update(loads.ravel(), new.ravel()).reshape(new.shape)
            else:
                raise ConvergenceError("FSI coupling", history,
                                       step=checkpoint["step_count"] + 1,
                                       tolerance=self.fsi_tol)
        except BaseException:
            integ.restore(checkpoint)      # also abandons an open step
            raise
        if single:
            integ.commit()
        acc.end_step()
        self.fsi_residuals = history
        self._aero_loads = loads
        self.state = trial
        self.controls = new_controls
        self.t = t_new
        self.fsi_history.append(k + 1)
        return StepResult(self.t, self.root_loads(), k + 1, dict(new_controls))

    def run(self, duration: float, controls=None, recorder=None, progress: bool = False):
        """Step for ``duration`` seconds; ``controls`` is None, a dict, or a callable
        ``f(simulation) -> dict`` evaluated every step. Returns the recorder (if any).

        The wall time of each step is kept in :attr:`step_walls` [s]. The progress bar
        (``progress=True``) starts after the first step, so its rate and ETA leave out the
        one-time numba compilation a first run spends there.
        """
        n = int(round(duration / self.dt))
        if n < 1:
            raise ValueError(f"duration must be at least one time step ({self.dt:g} s); got "
                             f"{duration}")
        bar = None
        self.step_walls = []
        if recorder is not None:
            recorder.record(self)
        for _ in range(n):
            w0 = time.perf_counter()
            cmd = controls(self) if callable(controls) else controls
            self.step(cmd)
            if recorder is not None:
                recorder.record(self)
            self.step_walls.append(time.perf_counter() - w0)
            if progress and bar is None:
                from tqdm import tqdm

                bar = tqdm(total=n, initial=1, unit="step", desc="flying")
            elif bar is not None:
                bar.update(1)
            if bar is not None:
                bar.set_postfix(t=f"{self.t:.2f}s", fsi=self.fsi_history[-1], refresh=False)
        if bar is not None:
            bar.close()
        return recorder

    # ------------------------------------------------------------------ outputs
    def root_loads(self) -> np.ndarray:
        """(torsion, OOP, IP) root moments of the (right, left) wing now [N m], (2, 3)."""
        return root_moments(self.model, self.state)

    def flight_state(self) -> dict:
        """Position, attitude, velocities, air data and tip deflections of frame A now."""
        f = self.integrator.frame_A()
        roll, pitch, heading = attitude(f["quat"])
        wind = self.wind.velocity(f["pos"][None], self.t)[0]
        vel = self.state.vel[self.model.reference_node]
        alpha, beta, speed = air_data(f["quat"], vel, wind)
        pos_A = self.integrator.positions_in_A()
        tips = [s.nodes[-1] for s in self.model.surfaces[:2]]
        return {"position": f["pos"], "velocity_G": vel.copy(),
                "velocity_A": f["vel_A"], "omega_A": f["omega_A"], "quaternion": f["quat"],
                "roll": roll, "pitch": pitch, "heading": heading, "alpha": alpha,
                "sideslip": beta, "airspeed": speed, "wind": wind,
                "tip_z": np.array([pos_A[i, 2] for i in tips])}
