"""What a simulation contains: fluid particles, boundary bodies and their motion, the domain.

A :class:`Scene` holds NumPy arrays only; :class:`sph.solver.Solver` turns it into device
arrays and the kernels this scene needs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class SceneError(ValueError):
    """The scene is inconsistent; the message names the problem."""


@dataclass(frozen=True)
class Motion:
    """Prescribed rigid motion of a body.

    The body rotates about the axis through ``centre`` (at t = 0) with direction ``axis`` at the
    angular velocity omega(t) [rad/s] and translates with velocity V(t) [m/s]; both are
    piecewise-linear tables over ``times`` [s] (constant beyond the last entry).

    Parameters
    ----------
    times : sequence of float
        Table times [s], increasing, starting at 0.
    omega : sequence of float
        Angular velocity at those times [rad/s] (right-handed about ``axis``).
    velocity : sequence of 3-tuples
        Translation velocity at those times [m/s].
    centre : 3-tuple
        A point on the rotation axis at t = 0 [m].
    axis : 3-tuple
        Rotation axis direction (normalised here) [-].
    """

    times: tuple = (0.0,)
    omega: tuple = (0.0,)
    velocity: tuple = ((0.0, 0.0, 0.0),)
    centre: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)

    def __post_init__(self):
        t = np.asarray(self.times, float)
        if t.ndim != 1 or len(t) == 0 or t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise SceneError("motion times must be increasing and start at 0")
        if len(self.omega) != len(t) or len(self.velocity) != len(t):
            raise SceneError("motion omega and velocity tables need one entry per time")
        if np.linalg.norm(self.axis) == 0.0:
            raise SceneError("motion axis must not be the zero vector")

    @classmethod
    def rotation(cls, omega: float, centre=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), ramp: float = 0.0) -> "Motion":
        """Rotation at constant omega [rad/s] about an axis, optionally ramped up linearly over ``ramp`` [s]."""
        if ramp > 0.0:
            return cls(times=(0.0, ramp), omega=(0.0, omega), velocity=((0, 0, 0), (0, 0, 0)), centre=tuple(centre), axis=tuple(axis))
        return cls(omega=(float(omega),), centre=tuple(centre), axis=tuple(axis))

    @classmethod
    def translation(cls, velocity) -> "Motion":
        """Translation at a constant velocity [m/s]."""
        return cls(velocity=(tuple(float(v) for v in velocity),))

    def omega_at(self, t):
        """omega(t) [rad/s]."""
        return np.interp(t, self.times, self.omega)

    def angle_at(self, t):
        """Rotation angle theta(t) = integral of omega [rad] (exact for the piecewise-linear table)."""
        return _integrate_table(np.asarray(self.times, float), np.asarray(self.omega, float), np.asarray(t, float))

    def displacement_at(self, t):
        """Translation displacement integral of V [m], shape (..., 3)."""
        times = np.asarray(self.times, float)
        vel = np.asarray(self.velocity, float)
        return np.stack([_integrate_table(times, vel[:, k], np.asarray(t, float)) for k in range(3)], axis=-1)


def _integrate_table(times, values, t):
    """Integral from 0 to t of a piecewise-linear table that stays constant past its end."""
    t = np.asarray(t, float)
    tt = np.append(times, max(times[-1], float(np.max(t, initial=0.0))) + 1.0)
    vv = np.append(values, values[-1])
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (vv[1:] + vv[:-1]) * np.diff(tt))])
    k = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, len(tt) - 2)
    dt = t - tt[k]
    slope = (vv[k + 1] - vv[k]) / (tt[k + 1] - tt[k])
    return cumulative[k] + vv[k] * dt + 0.5 * slope * dt * dt


@dataclass
class Body:
    """A rigid set of boundary particles.

    Parameters
    ----------
    name : str
        Name used in the results.
    positions : ndarray (N, dim)
        Particle positions [m].
    normals : ndarray (N, dim)
        Unit normals pointing into the fluid [-].
    volumes : ndarray (N,)
        Particle volumes [m^dim].
    motion : Motion or None
        Prescribed motion; None is fixed.
    track_force : bool
        Accumulate the force and torque that the fluid exerts on the body.
    torque_axis_point, torque_axis : 3-tuples
        The torque is reported about this axis [m], [-] (defaults: the motion's axis, or z
        through the origin).
    """

    name: str
    positions: np.ndarray
    normals: np.ndarray
    volumes: np.ndarray
    motion: Motion | None = None
    track_force: bool = True
    torque_axis_point: tuple | None = None
    torque_axis: tuple | None = None

    @property
    def axis_point(self):
        if self.torque_axis_point is not None:
            return tuple(self.torque_axis_point)
        return tuple(self.motion.centre) if self.motion is not None else (0.0, 0.0, 0.0)

    @property
    def axis(self):
        if self.torque_axis is not None:
            a = np.asarray(self.torque_axis, float)
        else:
            a = np.asarray(self.motion.axis if self.motion is not None else (0.0, 0.0, 1.0), float)
        return tuple(a / np.linalg.norm(a))


@dataclass
class Scene:
    """Particles, bodies and domain of a run.

    Parameters
    ----------
    dim : {2, 3}
        Space dimension. 2D arrays may have 2 columns (padded with z = 0).
    dp : float
        Particle spacing [m].
    domain_lo, domain_hi : sequence of float
        Domain box [m]; particles leaving it are removed and counted.
    symmetry_axis : int or None
        Axis (0, 1, 2 for x, y, z) whose low face of the domain box is a plane of mirror
        symmetry (:mod:`sph.mirror`): the scene holds the half on the box's side, every particle
        strictly inside it, and the run stands for the whole symmetric flow. None: no plane.
    """

    dim: int
    dp: float
    domain_lo: tuple
    domain_hi: tuple
    symmetry_axis: int | None = None
    fluid_positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    fluid_velocities: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    fluid_volumes: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fluid_densities: np.ndarray = field(default_factory=lambda: np.zeros(0))
    bodies: list = field(default_factory=list)
    inlets: list = field(default_factory=list)
    outlets: list = field(default_factory=list)

    def __post_init__(self):
        if self.dim not in (2, 3):
            raise SceneError(f"dim must be 2 or 3 (got {self.dim})")
        if not (np.isfinite(self.dp) and self.dp > 0):
            raise SceneError(f"particle spacing dp must be > 0 (got {self.dp})")
        self.domain_lo = tuple(float(v) for v in _pad(np.asarray(self.domain_lo, float)[None, :])[0])
        self.domain_hi = tuple(float(v) for v in _pad(np.asarray(self.domain_hi, float)[None, :])[0])
        if self.dim == 2:
            self.domain_lo = self.domain_lo[:2] + (-self.dp,)
            self.domain_hi = self.domain_hi[:2] + (self.dp,)
        if any(h <= l for l, h in zip(self.domain_lo, self.domain_hi)):
            raise SceneError(f"domain box is empty: lo={self.domain_lo}, hi={self.domain_hi}")
        if self.symmetry_axis is not None and self.symmetry_axis not in range(self.dim):
            raise SceneError(f"symmetry_axis must be one of {list(range(self.dim))} in {self.dim}D (got {self.symmetry_axis!r})")

    @property
    def mirror(self):
        """(axis, coordinate [m]) of the symmetry plane, or None."""
        if self.symmetry_axis is None:
            return None
        return self.symmetry_axis, self.domain_lo[self.symmetry_axis]

    def _check_side(self, pos, what):
        """Every point strictly on the simulated side of the symmetry plane (a point on the plane
        would meet its own image at zero distance)."""
        if self.mirror is not None and len(pos) and np.min(pos[:, self.mirror[0]]) <= self.mirror[1]:
            axis = "xyz"[self.mirror[0]]
            raise SceneError(f"{what} reach the symmetry plane {axis} = {self.mirror[1]:g} m: keep them at {axis} > {self.mirror[1]:g} m")

    def add_fluid(self, positions, velocities=None, volumes=None, densities=None) -> None:
        """Add fluid particles: positions (N, dim) [m], velocities (N, dim) [m/s], volumes (N,)
        [m^dim], initial densities (N,) [kg/m^3] (None: the reference density)."""
        pos = _pad(np.asarray(positions, float))
        vel = np.zeros_like(pos) if velocities is None else _pad(np.broadcast_to(np.asarray(velocities, float), (len(pos), np.shape(positions)[1])).copy())
        vol = np.full(len(pos), self.dp**self.dim) if volumes is None else np.asarray(volumes, float).reshape(-1)
        if len(vol) != len(pos):
            raise SceneError("fluid volumes need one entry per particle")
        self._check_finite(pos, "fluid positions")
        self._check_finite(vel, "fluid velocities")
        self._check_side(pos, "fluid positions")
        self.fluid_positions = np.concatenate([self.fluid_positions, pos])
        self.fluid_velocities = np.concatenate([self.fluid_velocities, vel])
        self.fluid_volumes = np.concatenate([self.fluid_volumes, vol])
        rho = np.full(len(pos), np.nan) if densities is None else np.asarray(densities, float).reshape(-1)
        if len(rho) != len(pos):
            raise SceneError("fluid densities need one entry per particle")
        self.fluid_densities = np.concatenate([self.fluid_densities, rho])

    def add_body(self, name, positions, normals, volumes=None, motion=None, track_force=True, **axis) -> Body:
        """Add a rigid boundary body; see :class:`Body`."""
        pos = _pad(np.asarray(positions, float))
        nrm = _pad(np.asarray(normals, float))
        vol = np.full(len(pos), self.dp**self.dim) if volumes is None else np.asarray(volumes, float).reshape(-1)
        if nrm.shape != pos.shape or len(vol) != len(pos):
            raise SceneError(f"body {name!r}: positions, normals and volumes must have the same length")
        self._check_finite(pos, f"body {name!r} positions")
        self._check_side(pos, f"body {name!r} positions")
        if any(b.name == name for b in self.bodies):
            raise SceneError(f"body name {name!r} is used twice")
        body = Body(name, pos, nrm, vol, motion, track_force, axis.get("torque_axis_point"), axis.get("torque_axis"))
        self.bodies.append(body)
        return body

    def add_inlet(self, inlet, duration: float) -> None:
        """Add a :class:`sph.inlets.Inlet` that runs for ``duration`` [s] (particle slots are
        reserved for the fluid it creates over that time)."""
        if not (np.isfinite(duration) and duration > 0):
            raise SceneError(f"inlet duration must be > 0 (got {duration})")
        c = _pad(np.asarray(inlet.centre, float)[None, :])[0]
        below = c <= np.asarray(self.domain_lo)
        if self.mirror is not None:  # an inlet may sit on the symmetry plane, its half inside
            below[self.mirror[0]] = c[self.mirror[0]] < self.mirror[1]
        if np.any(below) or np.any(c >= np.asarray(self.domain_hi)):
            raise SceneError(f"inlet centre {tuple(c)} lies outside the domain box")
        self.inlets.append((inlet, float(duration)))

    def add_outlet(self, point, normal) -> None:
        """Remove fluid that crosses the plane through ``point`` [m] towards ``normal`` [-]."""
        n = _pad(np.asarray(normal, float)[None, :])[0]
        if np.linalg.norm(n) == 0:
            raise SceneError("outlet normal must not be the zero vector")
        self.outlets.append((tuple(_pad(np.asarray(point, float)[None, :])[0]), tuple(n / np.linalg.norm(n))))

    @staticmethod
    def _check_finite(a, what):
        if not np.all(np.isfinite(a)):
            raise SceneError(f"{what} contain NaN or infinity")

    @property
    def n_fluid(self) -> int:
        return len(self.fluid_positions)

    @property
    def n_boundary(self) -> int:
        return sum(len(b.positions) for b in self.bodies)


def _pad(a: np.ndarray) -> np.ndarray:
    """(N, 2) -> (N, 3) with z = 0; (N, 3) unchanged."""
    a = np.atleast_2d(a)
    if a.shape[1] == 3:
        return a.astype(float)
    if a.shape[1] == 2:
        return np.concatenate([a, np.zeros((len(a), 1))], axis=1)
    raise SceneError(f"arrays of points need 2 or 3 columns (got {a.shape[1]})")
