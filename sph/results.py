"""What a run returns: particle fields at an instant and body-load time series (NumPy only)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sph.kinds import FLUID


@dataclass
class Fields:
    """Fields of the live particles at one instant, ordered by particle id ``pid``.

    ``kind`` is the particle's kind code (:mod:`sph.kinds`): :data:`sph.FLUID` for fluid, the
    body index (>= 0) for boundary particles and ``sph.kinds.inlet_kind(k)`` for the buffer
    particles of inlet k.
    Units: position [m], velocity [m/s], density [kg/m^3], pressure [Pa], mass [kg].
    """

    pid: np.ndarray
    time: float
    dim: int
    position: np.ndarray
    velocity: np.ndarray
    density: np.ndarray
    pressure: np.ndarray
    mass: np.ndarray
    kind: np.ndarray

    @property
    def fluid(self) -> np.ndarray:
        """Mask of the fluid particles."""
        return self.kind == FLUID

    def save(self, path: str | Path) -> None:
        """Write the fields to a compressed ``.npz`` file."""
        np.savez_compressed(path, pid=self.pid, time=self.time, dim=self.dim, position=self.position, velocity=self.velocity, density=self.density, pressure=self.pressure, mass=self.mass, kind=self.kind)

    @classmethod
    def load(cls, path: str | Path) -> "Fields":
        d = np.load(path)
        return cls(d["pid"], float(d["time"]), int(d["dim"]), d["position"], d["velocity"], d["density"], d["pressure"], d["mass"], d["kind"])


@dataclass
class BodyLoads:
    """Loads of the bodies on the fluid's account, one row per step (evaluated at mid-step).

    time [s], dt [s], force (steps, bodies, 3) [N], torque (steps, bodies, 3) [N m] about each
    body's axis point; ``axes`` (bodies, 3) are the unit axes for :meth:`axial_torque`.
    In 2D the loads are per metre of depth.
    """

    time: np.ndarray
    dt: np.ndarray
    names: list
    force: np.ndarray
    torque: np.ndarray
    axes: np.ndarray

    def axial_torque(self, body: int | str = 0) -> np.ndarray:
        """Torque component along the body's axis [N m]."""
        b = self.names.index(body) if isinstance(body, str) else body
        return self.torque[:, b] @ self.axes[b]

    def mean_force(self, body: int | str = 0, t_from: float = 0.0, t_to: float = np.inf) -> np.ndarray:
        """Time-weighted mean force over [t_from, t_to] [N]."""
        b = self.names.index(body) if isinstance(body, str) else body
        m = (self.time >= t_from) & (self.time <= t_to)
        w = self.dt[m]
        return (self.force[m, b] * w[:, None]).sum(axis=0) / w.sum()
