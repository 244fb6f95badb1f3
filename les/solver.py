"""The neutral atmospheric-boundary-layer LES: state, right-hand side and time step.

Filtered incompressible Navier–Stokes without viscous term, in skew-symmetric form
(the seed paper's eq. 1, z up):

    ∂u_i/∂t = −½ (u_j ∂_j u_i + ∂_j(u_i u_j)) − ∂_i p − ∂_j τ_ij + F δ_i1,   ∂_i u_i = 0,

with the Smagorinsky / Mason–Thomson stresses (:mod:`les.sgs`), the wall-stress model as the
bottom flux of τ_13, τ_23 (:mod:`les.wall`), free-slip walls at z = 0 and H, periodic x and y,
and the constant pressure-gradient forcing F = u*²/H (its mean wall stress F·H = u*²).
Low-storage RK3 with a projection after each substep, then the explicit filter each step.

The solver is steppable: :meth:`LES.step` advances one step and returns a :class:`StepInfo`;
time loops, output and statistics live in :mod:`les.run`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from les.filters import SpectralTestFilter
from les.grid import Grid
from les.operators import Operators
from les.parallel import Decomposition
from les.poisson import PressureSolver
from les._kernels import smagorinsky_kernel
from les.sgs import KAPPA, mason_thomson_cs
from les.timestepping import cfl_timestep, rk3_step
from les.wall import wall_coefficient, wall_stress

__all__ = ["LES", "StepInfo", "SimulationBlowUp"]

log = logging.getLogger(__name__)


class SimulationBlowUp(RuntimeError):
    """The LES became unstable (non-finite velocity or CFL above the limit)."""


@dataclass(frozen=True)
class StepInfo:
    """What one time step did.

    Attributes
    ----------
    step : int
        Steps taken so far.
    time : float
        Simulated time after the step [s].
    dt : float
        The step [s].
    cfl : float
        CFL number of the step (dimensionless).
    u_star : float
        Friction velocity from the plane-averaged wall stress [m/s] (nan without wall model).
    """

    step: int
    time: float
    dt: float
    cfl: float
    u_star: float


class LES:
    """Neutral ABL large-eddy simulation on a half-staggered compact-scheme grid.

    Parameters
    ----------
    grid : Grid
    u_star : float
        Target friction velocity [m/s] (sets F = u*²/H), > 0.
    z0 : float
        Roughness length [m], ``0 < z0 < Δz/2``.
    alpha_f : float or None
        Gaitonde–Visbal filter parameter (None: no filter).
    sgs, wall_model, forcing : bool
        Switch the Smagorinsky stresses, the wall stress and the forcing (all on for an ABL;
        off for the inviscid verification tests).
    cfl_max : float
        A step whose CFL exceeds this raises :class:`SimulationBlowUp`.
    comm : mpi4py communicator or None
        Communicator of the ranks sharing the run (None: serial, no MPI).
    dims : tuple of int, optional
        Pencil process grid ``(p_row, p_col)``.
    """

    def __init__(self, grid: Grid, *, u_star: float, z0: float, alpha_f: float | None = 0.49,
                 sgs: bool = True, wall_model: bool = True, forcing: bool = True,
                 cfl_max: float = 1.0, comm=None, dims=None, test_filter_ratio: float = 2.0):
        if not u_star > 0:
            raise ValueError(f"u_star must be > 0 m/s, got {u_star}")
        if not 0 < z0 < grid.dz / 2:
            raise ValueError(f"z0 must lie in (0, dz/2 = {grid.dz / 2:.4g}) m, got {z0}")
        if not cfl_max > 0:
            raise ValueError(f"cfl_max must be > 0, got {cfl_max}")
        self.grid = grid
        self.u_star = float(u_star)
        self.z0 = float(z0)
        self.sgs, self.wall_model, self.forcing = bool(sgs), bool(wall_model), bool(forcing)
        self.cfl_max = float(cfl_max)
        self.decomp = Decomposition(grid.shape, comm=comm, dims=dims)
        self.ops = Operators(grid, self.decomp, alpha_f)
        self.poisson = PressureSolver(self.ops)
        self.test_filter = SpectralTestFilter(grid.nx, grid.ny, test_filter_ratio)
        cs = mason_thomson_cs(grid.z, grid.delta, z0)
        self.cs_delta_sq = ((cs * grid.delta) ** 2)[:, None, None]
        self._cs_delta_sq_1d = np.ascontiguousarray(self.cs_delta_sq[:, 0, 0])
        self._tau_buffer = None  # Smagorinsky stresses of the last right-hand side
        self.F = self.u_star ** 2 / grid.lz if self.forcing else 0.0
        #: Extra uniform body force along x [m/s²] a spin-up strategy may set
        #: (:mod:`les.equilibrate`); 0 for the physics proper.
        self.body_force = 0.0
        # conservation defect of the one-sided stress derivative: with trapezoid weights W,
        # W·D τ = τ(H) − τ(0) + c·τ, where c ⊥ {1, z, z²}; removing c·τ/W_0 at the wall node
        # makes the wall flux enter exactly and keeps linear profiles exact.
        wq = np.full(grid.nz, grid.dz)
        wq[0] = wq[-1] = grid.dz / 2
        c = wq @ self.ops.z["d1_onesided", 1].dense()
        c[0] += 1.0
        c[-1] -= 1.0
        self._defect = c / wq[0]
        self.z1 = grid.dz / 2
        if self.wall_model:
            wall_coefficient(self.z1, self.z0)  # validates
        _, self._ys, self._xs = self.decomp.slices("z")
        shape = (grid.nz, self._ys.stop - self._ys.start, self._xs.stop - self._xs.start)
        self.local_shape = shape
        self.u = np.zeros(shape)
        self.v = np.zeros(shape)
        self.w = np.zeros(shape)
        self.time = 0.0
        self.nstep = 0
        self.last_wall = (np.zeros(shape[1:]), np.zeros(shape[1:]))
        self.last_tau13 = np.zeros(grid.nz)
        self.last_tau23 = np.zeros(grid.nz)

    # ------------------------------------------------------------------ initial condition
    def log_profile(self, z=None) -> np.ndarray:
        """Initial mean profile U(z) = (u*/κ) ln(max(z, Δz/2)/z0) [m/s]."""
        z = self.grid.z if z is None else np.asarray(z, float)
        return self.u_star / KAPPA * np.log(np.maximum(z, self.z1) / self.z0)

    def initialize(self, seed: int, perturbation: float = 2.0, scale: float = 8.0) -> None:
        """Log profile plus seeded, resolved-scale random perturbations, projected.

        Each perturbation plane is white noise low-passed in x and y to wavelengths of at
        least ``scale`` grid spacings and normalised to unit standard deviation, then tapered
        linearly to zero at z = H; grid-scale noise would be removed by the filter and the
        SGS model before it could seed turbulence.

        Parameters
        ----------
        seed : int
            Seed of the perturbations (same seed → bit-identical fields on any rank count).
        perturbation : float
            Standard deviation of the perturbations at the wall, over u*.
        scale : float
            Shortest perturbation wavelength over the grid spacing (>= 2).
        """
        if perturbation < 0:
            raise ValueError(f"perturbation must be >= 0, got {perturbation}")
        if not scale >= 2:
            raise ValueError(f"perturbation scale must be >= 2 grid spacings, got {scale}")
        g = self.grid
        ss = np.random.SeedSequence(int(seed))
        taper = (1 - g.z / g.lz)[:, None, None]
        mx = np.arange(g.nx // 2 + 1)
        my = np.abs(np.fft.fftfreq(g.ny) * g.ny)
        keep = (my[:, None] <= g.ny / scale) & (mx[None, :] <= g.nx / scale)
        keep[0, 0] = False
        comps = []
        for comp_seq in ss.spawn(3):
            arr = np.empty(self.local_shape)
            for k, ks in enumerate(comp_seq.spawn(g.nz)):
                plane = np.random.default_rng(ks).standard_normal((g.ny, g.nx))
                plane = np.fft.irfft2(np.fft.rfft2(plane) * keep, s=plane.shape)
                std = plane.std()
                arr[k] = (plane / std if std > 0 else plane)[self._ys, self._xs]
            comps.append(arr * taper * perturbation * self.u_star)
        u = self.log_profile()[:, None, None] + comps[0]
        v = comps[1]
        w = comps[2]
        w[0] = w[-1] = 0.0
        u, v, w = self.ops.filter(u, v, w)
        self.u, self.v, self.w, _ = self.poisson.project(u, v, w)
        self.time = 0.0
        self.nstep = 0

    def set_state(self, u, v, w, time: float = 0.0, nstep: int = 0) -> None:
        """Set the local Z-pencil velocity (copied) and the clock."""
        for a in (u, v, w):
            if a.shape != self.local_shape:
                raise ValueError(f"state arrays must have shape {self.local_shape}, "
                                 f"got {a.shape}")
        self.u, self.v, self.w = (np.array(a, dtype=float) for a in (u, v, w))
        self.time, self.nstep = float(time), int(nstep)

    # ------------------------------------------------------------------ right-hand side
    def compute_wall_stress(self, u, v):
        """Local wall stresses from the 2Δ test-filtered velocity at Δz/2 (Z-pencil plane)."""
        both = self.ops.zop("i_nc", np.stack([u, v], axis=1), 1)[0]
        d = self.decomp
        uh = self.test_filter(d.allgather_plane_z(both[0]))[self._ys, self._xs]
        vh = self.test_filter(d.allgather_plane_z(both[1]))[self._ys, self._xs]
        return wall_stress(uh, vh, self.z1, self.z0)

    def rhs(self, u, v, w):
        """Right-hand side of the momentum equations without the pressure gradient.

        Parameters
        ----------
        u, v, w : ndarray
            Local Z-pencil velocity [m/s].

        Returns
        -------
        ru, rv, rw : ndarray
            Tendencies [m/s²].
        """
        o = self.ops
        d1 = "d1"
        ux, vx, wx, uy, vy, wy = o.xy([u, v, w, u, v, w], xkinds=[d1, d1, d1, None, None, None],
                                      ykinds=[None, None, None, d1, d1, d1])
        uvz = o.zop(d1, np.stack([u, v], axis=1), 1)
        uz, vz = uvz[:, 0], uvz[:, 1]
        wz = o.zop(d1, w, -1)
        uw, vw = u * w, v * w
        fx = [0.5 * u * u, 0.5 * u * v, 0.5 * uw]
        fy = [0.5 * u * v, 0.5 * v * v, 0.5 * vw]
        fzw = 0.5 * w * w
        if self.sgs:
            tau = self._tau_buffer
            if tau is None or tau.shape[1:] != u.shape:
                tau = self._tau_buffer = np.empty((6,) + u.shape)
            smagorinsky_kernel(ux, uy, uz, vx, vy, vz, wx, wy, wz, self._cs_delta_sq_1d, tau)
            tau = {(0, 0): tau[0], (0, 1): tau[1], (0, 2): tau[2], (1, 1): tau[3],
                   (1, 2): tau[4], (2, 2): tau[5]}
            fx[0] += tau[0, 0]
            fx[1] += tau[0, 1]
            fx[2] += tau[0, 2]
            fy[0] += tau[0, 1]
            fy[1] += tau[1, 1]
            fy[2] += tau[1, 2]
            fzw = fzw + tau[2, 2]
            t13, t23 = tau[0, 2].copy(), tau[1, 2].copy()
        else:
            t13, t23 = np.zeros_like(u), np.zeros_like(u)
        dfx = o.xy(fx + fy, xkinds=[d1] * 3 + [None] * 3, ykinds=[None] * 3 + [d1] * 3)
        dz_adv = o.zop(d1, np.stack([0.5 * uw, 0.5 * vw], axis=1), -1)
        if self.wall_model:
            tw13, tw23 = self.compute_wall_stress(u, v)
            t13[0], t23[0] = tw13, tw23
            self.last_wall = (tw13, tw23)
        if self.sgs or self.wall_model:
            dz_tau = self.stress_divergence(np.stack([t13, t23], axis=1))
            npl = self.grid.nx * self.grid.ny
            self.last_tau13 = self.decomp.allreduce_sum(t13.sum(axis=(1, 2))) / npl
            self.last_tau23 = self.decomp.allreduce_sum(t23.sum(axis=(1, 2))) / npl
        else:
            dz_tau = np.zeros_like(dz_adv)
        dz_w = o.zop(d1, fzw, 1)
        ru = -(0.5 * (u * ux + v * uy + w * uz) + dfx[0] + dfx[3] + dz_adv[:, 0] + dz_tau[:, 0])
        rv = -(0.5 * (u * vx + v * vy + w * vz) + dfx[1] + dfx[4] + dz_adv[:, 1] + dz_tau[:, 1])
        rw = -(0.5 * (u * wx + v * wy + w * wz) + dfx[2] + dfx[5] + dz_w)
        if self.F or self.body_force:
            ru += self.F + self.body_force
        rw[0] = 0.0
        rw[-1] = 0.0
        return ru, rv, rw

    def stress_divergence(self, tau):
        """Conservative ∂τ/∂z of stresses whose wall value is the wall-model stress.

        The one-sided compact derivative corrected at the wall node so that its trapezoid
        integral is exactly τ(H) − τ(0) (the wall flux enters exactly); linear and quadratic
        profiles are still differentiated exactly.

        Parameters
        ----------
        tau : ndarray, shape (nz, ...)
            Stress [m²/s²] on the nodes (Z pencil, any trailing shape).
        """
        d = self.ops.zop("d1_onesided", tau, 1)
        d[0] -= np.tensordot(self._defect, tau, axes=(0, 0))
        return d

    # ------------------------------------------------------------------ time step
    def velocity_scale(self) -> float:
        """Global max(|u|/Δx + |v|/Δy + |w|/Δz) [1/s]."""
        g = self.grid
        c = np.abs(self.u) / g.dx + np.abs(self.v) / g.dy + np.abs(self.w) / g.dz
        return self.decomp.allreduce_max(float(c.max()) if c.size else 0.0)

    def cfl_dt(self, cfl: float) -> float:
        """Time step [s] for the target CFL number at the current state."""
        return cfl_timestep(cfl, self.velocity_scale())

    def friction_velocity(self) -> float:
        """u* [m/s] from the plane-averaged wall stress of the last right-hand side."""
        if not self.wall_model:
            return float("nan")
        n = self.grid.nx * self.grid.ny
        t13 = self.decomp.allreduce_sum(float(self.last_wall[0].sum())) / n
        t23 = self.decomp.allreduce_sum(float(self.last_wall[1].sum())) / n
        return float((t13 ** 2 + t23 ** 2) ** 0.25)

    def step(self, dt: float) -> StepInfo:
        """Advance one RK3 step of size ``dt`` [s] (projection each substep, then filter).

        Raises
        ------
        SimulationBlowUp
            If the CFL number exceeds ``cfl_max`` or the velocity becomes non-finite.
        """
        if not dt > 0:
            raise ValueError(f"time step must be > 0 s, got {dt}")
        vs = self.velocity_scale()
        cfl = vs * dt
        if not np.isfinite(cfl) or cfl > self.cfl_max:
            raise SimulationBlowUp(f"step {self.nstep}, t = {self.time:.4g} s: CFL = {cfl:.3g} "
                                   f"exceeds cfl_max = {self.cfl_max} (dt = {dt:.4g} s)")
        state = rk3_step((self.u, self.v, self.w), self.time, dt,
                         lambda t, s: self.rhs(*s),
                         project=lambda s: self.poisson.project(*s)[:3])
        u, v, w = self.ops.filter(*state)
        ok = np.isfinite(u).all() and np.isfinite(v).all() and np.isfinite(w).all()
        if not self.decomp.allreduce_max(0.0 if ok else 1.0) == 0.0:
            raise SimulationBlowUp(f"step {self.nstep}, t = {self.time:.4g} s: the velocity "
                                   f"became non-finite (dt = {dt:.4g} s, CFL = {cfl:.3g})")
        self.u, self.v, self.w = u, v, w
        self.time += dt
        self.nstep += 1
        return StepInfo(self.nstep, self.time, dt, cfl, self.friction_velocity())

    # ------------------------------------------------------------------ diagnostics
    def refresh_diagnostics(self) -> None:
        """Recompute the wall stress and the mean SGS stress profiles for the current state."""
        self.rhs(self.u, self.v, self.w)

    def kinetic_energy(self, u=None, v=None, w=None) -> float:
        """Domain-mean kinetic energy ½⟨u_i u_i⟩ with trapezoidal weights in z [m²/s²]."""
        u = self.u if u is None else u
        v = self.v if v is None else v
        w = self.w if w is None else w
        wz = np.ones(self.grid.nz)
        wz[0] = wz[-1] = 0.5
        e = (wz[:, None, None] * (u * u + v * v + w * w)).sum()
        tot = self.decomp.allreduce_sum(float(e))
        return 0.5 * tot / (wz.sum() * self.grid.nx * self.grid.ny)

    def max_divergence(self) -> float:
        """Max |D(u)| over the grid [1/s]."""
        dv = self.poisson.divergence(self.u, self.v, self.w)
        return self.decomp.allreduce_max(float(np.abs(dv).max()))
