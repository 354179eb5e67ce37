"""Buffer-zone inlets and outlet planes.

An inlet is a buffer of particles arranged on the lattice in ``layers`` layers upstream of its
plane, moving with the prescribed velocity V(r) d (times a ramp factor in time), in the manner of
the inlet/outlet zones of DualSPHysics v5 (Tafuni, Dominguez, Vacondio & Crespo 2018, Comput.
Methods Appl. Mech. Eng. 342, 604). Buffer particles take part in the sums of their fluid
neighbours (with the reference density and zero pressure: a free jet at atmospheric pressure),
so the fluid just past the plane has a full kernel support. When a buffer particle crosses the
plane, a fluid particle is created in its place, in a free slot of the particle arrays (the
slots behind the live particles after the sort by cell), with the buffer particle's velocity, and
the buffer particle steps back by ``layers`` dp. The mass flow is then rho0 sum_sites V dA_site,
the midpoint rule of rho0 integral V dA over the lattice sites of the cross-section, with the
particle mass scaled so that it equals the exact integral (see :func:`inlet_buffer`).

Profiles V(r) are piecewise-linear tables (r [m], V [m/s]) on the device: uniform, or a table
the caller hands in (a measured profile, a CSV file).

Outlets are planes: fluid particles beyond them are removed and counted, like particles leaving
the domain box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from sph.kinds import FLUID, INLET_FIRST, REMOVED

wp.set_module_options({"enable_backward": False})

CODE_CAPACITY = wp.constant(6)  # health code: no free particle slot for new fluid (an inlet's, a resolution level's)


class InletError(ValueError):
    """An inlet definition is impossible; the message names the problem."""


@dataclass(frozen=True)
class Profile:
    """Velocity profile V(r) of a jet: a piecewise-linear table, constant beyond its ends.

    Parameters
    ----------
    r : tuple of float
        Radial (3D) or lateral |y| (2D) positions [m], increasing from 0.
    v : tuple of float
        Speed at those positions [m/s].
    """

    r: tuple
    v: tuple

    def __post_init__(self):
        r = np.asarray(self.r, float)
        v = np.asarray(self.v, float)
        if r.ndim != 1 or len(r) < 1 or len(v) != len(r):
            raise InletError("a velocity profile needs matching r and V columns")
        if r[0] < 0 or np.any(np.diff(r) <= 0):
            raise InletError("profile radii must start at >= 0 and increase")
        if not (np.all(np.isfinite(v)) and np.all(v >= 0)):
            raise InletError("profile speeds must be finite and >= 0")

    @classmethod
    def uniform(cls, speed: float) -> "Profile":
        """V(r) = speed [m/s]."""
        if not (math.isfinite(speed) and speed > 0):
            raise InletError(f"jet speed must be > 0 (got {speed})")
        return cls((0.0,), (float(speed),))

    @classmethod
    def from_csv(cls, path) -> "Profile":
        """A table of two columns r [m], V [m/s] (comma-separated, '#' comments)."""
        try:
            data = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
        except (OSError, ValueError) as exc:
            raise InletError(f"cannot read the velocity profile {path}: {exc}") from exc
        if data.shape[1] != 2:
            raise InletError(f"the velocity profile {path} needs two columns r, V (found {data.shape[1]})")
        return cls(tuple(data[:, 0]), tuple(data[:, 1]))

    def __call__(self, r):
        """V(r) [m/s]."""
        return np.interp(np.abs(r), self.r, self.v)

    def scaled(self, speed: float) -> "Profile":
        """The same shape with its maximum set to ``speed`` [m/s]."""
        return Profile(self.r, tuple(np.asarray(self.v) * speed / max(self.v)))


@dataclass(frozen=True)
class Inlet:
    """A circular jet (3D) or a slot (2D) entering through a plane.

    Parameters
    ----------
    centre : tuple
        Centre of the inlet plane [m].
    direction : tuple
        Flow direction, normal to the plane (normalised here) [-].
    diameter : float
        Jet diameter (3D) or slot width (2D) [m].
    profile : Profile
        V(r) with r the distance from the axis [m].
    ramp : float
        Ramp-up time [s]: the speed grows linearly from 0 over ``ramp``; 0 starts at full speed.
    layers : int or None
        Buffer layers (None: enough to cover the kernel support).
    """

    centre: tuple
    direction: tuple
    diameter: float
    profile: Profile
    ramp: float = 0.0
    layers: int | None = None

    def __post_init__(self):
        if not (math.isfinite(self.diameter) and self.diameter > 0):
            raise InletError(f"inlet diameter must be > 0 (got {self.diameter})")
        if np.linalg.norm(self.direction) == 0:
            raise InletError("inlet direction must not be the zero vector")
        if not (math.isfinite(self.ramp) and self.ramp >= 0):
            raise InletError(f"inlet ramp time must be >= 0 (got {self.ramp})")


def volume_flow(profile: Profile, diameter: float, dim: int) -> float:
    """Exact volume flow of a profile: integral of V over the disc, 2 pi int_0^R V r dr [m^3/s]
    (3D), or over the slot, 2 int_0^R V dy [m^2/s] (2D), by the trapezoidal rule on the table's
    breakpoints refined 50-fold (exact for the piecewise-linear 2D table).

    >>> round(float(volume_flow(Profile.uniform(2.0), 0.1, 3) / (2.0 * math.pi * 0.05**2)), 6)
    1.0
    """
    radius = 0.5 * diameter
    knots = np.union1d(np.asarray(profile.r, float), [0.0, radius])
    knots = knots[knots <= radius]
    r = np.unique(np.concatenate([np.linspace(a, b, 51) for a, b in zip(knots[:-1], knots[1:])]))
    v = profile(r)
    if dim == 2:
        return 2.0 * np.trapezoid(v, r)
    return 2.0 * math.pi * np.trapezoid(v * r, r)


def inlet_buffer(inlet: Inlet, dim: int, dp: float, layers: int, mirror=None):
    """Buffer particles of an inlet: (positions (N, 3), radii (N,), site volume [m^dim]).

    The cross-section is sampled on a square lattice of spacing dp: in 2D with a site on the
    axis or offset from it by dp/2, whichever has the number of sites whose width dp comes
    nearer the slot's (the slot exactly, for any whole number of dp across it); in 3D offset by
    dp/2 along both lateral directions, so that a symmetry plane through the axis (:mod:`sph.mirror`)
    holds no site and a half run's sites are the whole run's half. The layers sit at
    (k + 1/2) dp upstream of the plane. All sites carry the volume
    dp^dim c, with c = (integral of V dA) / (dp^(dim-1) sum_sites V(r_site)) close to 1, so that
    the delivered mass flow rho0 dp^(dim-1) c sum_sites V equals rho0 integral of V dA exactly:
    the staircase of the disc's edge and the midpoint error of a sheared profile are absorbed.

    With a symmetry plane ``mirror = (axis, coordinate)`` (:mod:`sph.mirror`) only the sites on
    its high side are kept. The plane must contain the inlet's axis (the half cross-section,
    half the flow: the lattice, centred on the axis, has no site on the plane) or miss the
    cross-section.
    """
    d = np.asarray(inlet.direction, float)
    d = np.pad(d, (0, 3 - len(d))) if len(d) < 3 else d
    d = d / np.linalg.norm(d)
    c = np.pad(np.asarray(inlet.centre, float), (0, 3 - len(inlet.centre)))
    radius = 0.5 * inlet.diameter
    if dim == 2 and abs(d[2]) > 1e-12:
        raise InletError("a 2D inlet direction must lie in the x-y plane")
    # 2D: the lattice with a site on the axis or the one offset by dp/2, whichever covers the
    # slot with the fewer sites' volume to make up (5 dp wide: 5 sites, not 4); 3D: the offset
    # one, which a symmetry plane through the axis needs, so that a half run is the whole's half
    shifts = (0.5, 0.0) if dim == 2 else (0.5,)
    sites, radii = min((_section_sites(d, radius, dp, dim, shift) for shift in shifts),
                       key=lambda sr: abs(math.log(max(len(sr[1]), 1) * dp ** (dim - 1) / _section_area(radius, dim))))
    share = 1.0
    if mirror is not None:
        axis, plane = mirror
        offset = c[axis] - plane
        if abs(offset) <= 1e-9 * radius and abs(d[axis]) <= 1e-12:
            share = 0.5
        elif offset < radius * np.linalg.norm(np.delete(d, axis)) - 1e-12:
            raise InletError(f"the symmetry plane {'xyz'[axis]} = {plane:g} m cuts the inlet at {tuple(c)} off its axis: "
                             "put the axis in the plane or the whole inlet on the simulated side")
        keep = c[axis] + sites[:, axis] > plane
        sites, radii = sites[keep], radii[keep]
    if len(sites) == 0:
        raise InletError(f"inlet diameter {inlet.diameter} m holds no particle at dp = {dp} m")
    depth = (np.arange(layers) + 0.5) * dp
    pos = c + sites[None, :, :] - depth[:, None, None] * d
    discrete = dp ** (dim - 1) * float(np.sum(inlet.profile(radii)))
    if discrete <= 0.0:
        raise InletError("the inlet profile is zero over every lattice site of the cross-section")
    site_volume = dp * share * volume_flow(inlet.profile, inlet.diameter, dim) / discrete * dp ** (dim - 1)
    return pos.reshape(-1, 3), np.tile(radii, layers), site_volume


def _section_area(radius: float, dim: int) -> float:
    """Area of the inlet's cross-section [m^(dim-1)]: the slot's width in 2D, the disc in 3D."""
    return 2.0 * radius if dim == 2 else math.pi * radius**2


def _section_sites(d, radius: float, dp: float, dim: int, shift: float):
    """Sites of a square lattice of spacing dp in the cross-section normal to ``d``, at
    (k + shift) dp from the axis along each lateral direction, inside ``radius``: (offsets
    (n, 3) [m], radii (n,) [m])."""
    m = int(np.ceil(radius / dp)) + 1
    offsets = (np.arange(-m, m + 1) + shift) * dp
    if dim == 2:
        lateral = np.array([-d[1], d[0], 0.0])
        s = offsets[np.abs(offsets) < radius - 1e-9 * dp]
        return s[:, None] * lateral[None, :], np.abs(s)
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(d, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    a, b = np.meshgrid(offsets, offsets, indexing="ij")
    rr = np.hypot(a, b).ravel()
    keep = rr < radius - 1e-9 * dp
    return a.ravel()[keep, None] * e1 + b.ravel()[keep, None] * e2, rr[keep]


class InletTables:
    """Device copies of every inlet's geometry and profile table (``masses`` [kg] of a spawned
    particle and buffer ``layers`` per inlet)."""

    def __init__(self, inlets, masses, layers, dp, device):
        r, v, start, count, centre, direction, shift, ramp, mass = [], [], [], [], [], [], [], [], []
        offset = 0
        for inlet, m, n_layers in zip(inlets, masses, layers):
            d = np.pad(np.asarray(inlet.direction, float), (0, 3 - len(inlet.direction)))
            d /= np.linalg.norm(d)
            r.append(np.asarray(inlet.profile.r, float))
            v.append(np.asarray(inlet.profile.v, float))
            start.append(offset)
            count.append(len(inlet.profile.r))
            offset += len(inlet.profile.r)
            centre.append(np.pad(np.asarray(inlet.centre, float), (0, 3 - len(inlet.centre))))
            direction.append(d)
            shift.append(n_layers * dp)
            ramp.append(inlet.ramp)
            mass.append(m)
        self.r = wp.array(np.concatenate(r), dtype=float, device=device)
        self.v = wp.array(np.concatenate(v), dtype=float, device=device)
        self.start = wp.array(np.asarray(start, np.int32), dtype=int, device=device)
        self.count = wp.array(np.asarray(count, np.int32), dtype=int, device=device)
        self.centre = wp.array(np.asarray(centre), dtype=wp.vec3d, device=device)
        self.direction = wp.array(np.asarray(direction), dtype=wp.vec3d, device=device)
        self.shift = wp.array(np.asarray(shift), dtype=wp.float64, device=device)
        self.ramp = wp.array(np.asarray(ramp), dtype=float, device=device)
        self.mass = wp.array(np.asarray(mass), dtype=float, device=device)

    def motion_args(self):
        """Arguments of :func:`advance_inlets` after the particle arrays."""
        return [self.r, self.v, self.start, self.count, self.centre, self.direction, self.ramp]

    def spawn_args(self):
        """Arguments of :func:`spawn_from_inlets` after the free slots and rho0."""
        return [self.centre, self.direction, self.shift, self.mass]


@wp.func
def profile_speed(r_tab: wp.array(dtype=float), v_tab: wp.array(dtype=float), start: int, count: int, r: float):
    """Piecewise-linear V(r), constant beyond the table."""
    if r <= r_tab[start]:
        return v_tab[start]
    for k in range(start + 1, start + count):
        if r < r_tab[k]:
            w = (r - r_tab[k - 1]) / (r_tab[k] - r_tab[k - 1])
            return v_tab[k - 1] + w * (v_tab[k] - v_tab[k - 1])
    return v_tab[start + count - 1]


@wp.kernel
def advance_inlets(
    t_now: wp.array(dtype=wp.float64),
    dt: wp.array(dtype=wp.float64),
    time_fraction: wp.float64,
    step_fraction: wp.float64,
    kind: wp.array(dtype=int),
    pos: wp.array(dtype=wp.vec3d),
    vel: wp.array(dtype=wp.vec3),
    r_tab: wp.array(dtype=float),
    v_tab: wp.array(dtype=float),
    start: wp.array(dtype=int),
    count: wp.array(dtype=int),
    centre: wp.array(dtype=wp.vec3d),
    direction: wp.array(dtype=wp.vec3d),
    ramp: wp.array(dtype=float),
):
    """Buffer particles move by step_fraction dt with V(r) ramp(t) d, evaluated at
    t + time_fraction dt."""
    i = wp.tid()
    k = INLET_FIRST - kind[i]
    if k < 0 or k >= centre.shape[0]:  # not an inlet's (a resolution level's buffer site)
        return
    d = direction[k]
    x = pos[i]
    rel = x - centre[k]
    radial = rel - wp.dot(rel, d) * d
    speed = profile_speed(r_tab, v_tab, start[k], count[k], wp.float32(wp.length(radial)))
    t = wp.float32(t_now[0] + time_fraction * dt[0])
    if ramp[k] > 0.0:
        speed = speed * wp.min(t / ramp[k], 1.0)
    v = wp.vec3(d) * speed
    pos[i] = x + step_fraction * dt[0] * wp.vec3d(v)
    vel[i] = v


@wp.struct
class FreeSlots:
    """Where new fluid goes: a solver's particle arrays, its free slots (behind the live
    particles of the last sort: ``cell_start`` of the removed particles' key ``n_keys``, of
    ``capacity`` slots in all), the slots taken this step (``spawned``), the next particle id
    and the health counters."""

    kind: wp.array(dtype=int)
    pos: wp.array(dtype=wp.vec3d)
    vel: wp.array(dtype=wp.vec3)
    rho: wp.array(dtype=float)
    mass: wp.array(dtype=float)
    pid: wp.array(dtype=int)
    cell_start: wp.array(dtype=int)
    n_keys: int
    capacity: int
    spawned: wp.array(dtype=int)
    next_pid: wp.array(dtype=int)
    health_count: wp.array(dtype=int)


@wp.func
def spawn_fluid(x: wp.vec3d, v: wp.vec3, rho_new: float, m: float, slots: FreeSlots):
    """A new fluid particle at x [m] with velocity v [m/s], density rho_new [kg/m^3] and mass m
    [kg] in the next free slot of ``slots``. Returns False, counting :data:`CODE_CAPACITY`, when
    no slot is left."""
    slot = slots.cell_start[slots.n_keys] + wp.atomic_add(slots.spawned, 0, 1)
    if slot >= slots.capacity:
        wp.atomic_add(slots.health_count, CODE_CAPACITY, 1)
        return False
    slots.pos[slot] = x
    slots.vel[slot] = v
    slots.rho[slot] = rho_new
    slots.mass[slot] = m
    slots.kind[slot] = FLUID
    slots.pid[slot] = wp.atomic_add(slots.next_pid, 0, 1)
    return True


@wp.kernel
def spawn_from_inlets(
    slots: FreeSlots,
    rho0: float,
    centre: wp.array(dtype=wp.vec3d),
    direction: wp.array(dtype=wp.vec3d),
    shift: wp.array(dtype=wp.float64),
    site_mass: wp.array(dtype=float),
):
    """A buffer particle past its plane leaves a new fluid particle in a free slot and steps back."""
    i = wp.tid()
    k = INLET_FIRST - slots.kind[i]
    if k < 0 or k >= centre.shape[0]:  # not an inlet's (a resolution level's buffer site)
        return
    d = direction[k]
    x = slots.pos[i]
    if wp.dot(x - centre[k], d) <= wp.float64(0.0):
        return
    if spawn_fluid(x, slots.vel[i], rho0, site_mass[k], slots):
        slots.pos[i] = x - shift[k] * d


@wp.kernel
def apply_outlets(
    kind: wp.array(dtype=int),
    pos: wp.array(dtype=wp.vec3d),
    points: wp.array(dtype=wp.vec3d),
    normals: wp.array(dtype=wp.vec3d),
    n_outlets: int,
    removed: wp.array(dtype=int),
):
    """Fluid particles beyond an outlet plane ((x - p).n > 0) are removed and counted."""
    i = wp.tid()
    if kind[i] != FLUID:
        return
    for o in range(n_outlets):
        if wp.dot(pos[i] - points[o], normals[o]) > wp.float64(0.0):
            kind[i] = REMOVED
            wp.atomic_add(removed, 0, 1)
            return
