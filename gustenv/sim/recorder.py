"""Time histories of a simulation, kept as arrays and written to HDF5.

The base channels (:data:`CHANNELS`) are recorded always; ``Recorder(spanwise=True)`` adds
the spanwise channels of :data:`SPANWISE_CHANNELS` (the seed paper's figures 9 and 13 and
its in-plane root moment): the wind incident on every wing station, the lift lumped on every
station and the root loads by SHARPy's element-centre formula
(:func:`~gustenv.sim.loads.sharpy_element_loads`, evaluated on the flight state rewritten in
frame A: :func:`flight_sharpy_root_loads`).
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from gustenv._atomic import atomic_path
from gustenv.sim.loads import MIRROR, sharpy_element_loads
from gustenv.structure import BeamState
from gustenv.structure.rotations import quat_mul, rotmat

__all__ = ["Recorder", "CHANNELS", "SPANWISE_CHANNELS", "flight_sharpy_root_loads",
           "state_in_A", "wing_station_lift"]

CHANNELS = {
    "t": "time [s]",
    "root_loads": "(torsion, OOP, IP) root moments of (right, left) wing [N m], (n, 2, 3)",
    "position": "reference point in G [m], (n, 3)",
    "velocity_G": "reference-point velocity in G [m/s], (n, 3)",
    "velocity_A": "reference-point velocity in A [m/s], (n, 3)",
    "omega_A": "angular velocity of A in A [rad/s], (n, 3)",
    "quaternion": "orientation of A in G, (n, 4)",
    "roll": "roll, right wing down positive [rad]",
    "pitch": "pitch, nose up positive [rad]",
    "heading": "heading, counter-clockwise from +x_G [rad]",
    "alpha": "angle of attack at the reference point [rad]",
    "sideslip": "sideslip angle [rad]",
    "airspeed": "air-relative speed at the reference point [m/s]",
    "wind": "wind velocity at the reference point in G [m/s], (n, 3)",
    "tip_z": "height of the (right, left) wing tip above the reference point in A [m], (n, 2)",
    "controls": "control deflections [rad] in the order of attrs['control_names'], (n, k)",
    "thrust": "thrust [N]",
    "fsi_iterations": "FSI iterations of the step (0 for the initial record)",
}

SPANWISE_CHANNELS = {
    "station_wind": "wind velocity in G at each station (beam node) of the (right, left) wing, "
                    "root to tip [m/s], (n, 2, S, 3)",
    "station_lift": "aerodynamic force lumped on each station of the (right, left) wing along "
                    "the lift direction (normal to the air-relative velocity of the reference "
                    "point and to y_A) [N], (n, 2, S)",
    "station_span": "spanwise coordinate |y_A| of each station of the (right, left) wing "
                    "[m], (n, 2, S)",
    "root_loads_sharpy": "(torsion, OOP, IP) of the root element of the (right, left) wing by "
                         "SHARPy's element-centre formula, left wing mirrored [N m], (n, 2, 3)",
}


def state_in_A(sim) -> BeamState:
    """The simulation's beam state rewritten in its current frame A (origin at the reference
    node, A's axes), as a trim state is: positions, nodal orientations, velocities (in
    A components; the material angular rates are frame-free)."""
    f = sim.integrator.frame_A()
    c = rotmat(f["quat"])
    st = sim.state
    q_inv = f["quat"] * np.array([1.0, -1.0, -1.0, -1.0])
    quat = np.array([quat_mul(q_inv, q) for q in st.quat])
    return BeamState((st.pos - f["pos"]) @ c, quat, st.vel @ c, st.acc @ c,
                     st.omega.copy(), st.alpha.copy(), st.time)      # omega, alpha: material


def flight_sharpy_root_loads(sim) -> np.ndarray:
    """(torsion, OOP, IP) [N m] of each wing's root element by SHARPy's element-centre
    formula, on the current flight state in frame A; shape (2, 3), left wing mirrored like
    :func:`~gustenv.sim.loads.root_moments`. At t = 0 it equals the formula on the trim state."""
    model = sim.model
    state = state_in_A(sim)
    out = np.array([sharpy_element_loads(model, state, e)[3:] for e in model.root_elements])
    return out * MIRROR[: len(out)]


def wing_station_lift(sim, aero=None) -> tuple:
    """Lift [N] lumped on each station of the two wings and the lift direction (3,) in G.

    The station forces are :meth:`gustenv.aero.AeroResult.station_loads` of the last solve
    (``sim.uvlm.result``) at the wing's beam nodes; lift is their component along
    ``e_L = y_A x e_D`` (normalised), ``e_D`` the direction of the air-relative velocity at
    the reference point. Returns ``((2, S) lift, e_L)``.
    """
    aero = sim.uvlm.result if aero is None else aero
    e_L = lift_direction(sim)
    lift = [aero.station_loads(s.name, sim.state.pos[s.nodes])[0] @ e_L
            for s in sim.model.surfaces[:2]]
    return np.array(lift), e_L


def lift_direction(sim) -> np.ndarray:
    """Unit lift direction in G: normal to the air-relative velocity at the reference point
    (wind minus its velocity) and to the body axis y_A."""
    f = sim.integrator.frame_A()
    y_A = rotmat(f["quat"])[:, 1]
    ref = sim.model.reference_node
    rel = sim.wind.velocity(f["pos"][None], sim.t)[0] - sim.state.vel[ref]
    e_L = np.cross(y_A, rel / np.linalg.norm(rel))
    return e_L / np.linalg.norm(e_L)


class Recorder:
    """Collects one record per call to :meth:`record` (typically every step)."""

    def __init__(self, *, spanwise: bool = False, **attrs):
        self.attrs = dict(attrs)
        self.spanwise = bool(spanwise)
        self.channels = {**CHANNELS, **(SPANWISE_CHANNELS if self.spanwise else {})}
        self._data: dict[str, list] = {k: [] for k in self.channels}
        self.control_names: tuple | None = None

    def record(self, sim) -> None:
        """Append the simulation's current state."""
        fs = sim.flight_state()
        if self.control_names is None:
            self.control_names = tuple(sim.controls)
        d = self._data
        d["t"].append(sim.t)
        d["root_loads"].append(sim.root_loads())
        for key in ("position", "velocity_G", "velocity_A", "omega_A", "quaternion", "roll",
                    "pitch", "heading", "alpha", "sideslip", "airspeed", "wind", "tip_z"):
            d[key].append(np.asarray(fs[key], dtype=float))
        d["controls"].append([sim.controls[k] for k in self.control_names])
        d["thrust"].append(sim.thrust)
        d["fsi_iterations"].append(sim.fsi_history[-1] if sim.fsi_history else 0)
        if self.spanwise:
            wings = sim.model.surfaces[:2]
            pts = [sim.state.pos[s.nodes] for s in wings]
            d["station_wind"].append([sim.wind.velocity(p, sim.t) for p in pts])
            d["station_lift"].append(wing_station_lift(sim)[0])
            pos_A = sim.integrator.positions_in_A()
            d["station_span"].append([np.abs(pos_A[s.nodes, 1]) for s in wings])
            d["root_loads_sharpy"].append(flight_sharpy_root_loads(sim))

    def __len__(self) -> int:
        return len(self._data["t"])

    def arrays(self) -> dict:
        """Every channel as a numpy array (first axis: record)."""
        return {k: np.asarray(v) for k, v in self._data.items()}

    def save(self, path) -> Path:
        """Write all channels to HDF5 (temporary name, then rename); attrs hold the run's
        parameters and each dataset's description."""
        path = Path(path)
        with atomic_path(path) as tmp:
            with h5py.File(tmp, "w") as f:
                f.attrs["format"] = "gustenv.run"
                f.attrs["control_names"] = json.dumps(list(self.control_names or ()))
                for k, v in self.attrs.items():
                    f.attrs[k] = v if isinstance(v, (int, float, str, np.ndarray)) else str(v)
                for k, v in self.arrays().items():
                    ds = f.create_dataset(k, data=v)
                    ds.attrs["description"] = self.channels[k]
        return path
