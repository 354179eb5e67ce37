r"""Variable resolution: a coarse and a fine particle set coupled through buffers.

A refinement :class:`Zone` (a box) holds particles of half the spacing. The two resolutions are
two uniform simulations, each a :class:`~sph.solver.Solver` of its own dp, h, grid and compiled
kernels, in the manner of the variable resolution of DualSPHysics 5.4 (``JSphVResDriver``,
``JSphGpu_VRes_iker.cu`` in DualSPHysics/DualSPHysics; the choice and its reasons:
``docs/variable-resolution.md``):

* the **fine level** holds the fluid inside the zone, and a band of **buffer sites** (kind
  :data:`~sph.kinds.BUFFER`) outside it, one kernel support 2h_fine wide;
* the **coarse level** holds the fluid outside the zone, and a band of buffer sites just inside
  it, 2h_coarse wide; its fluid deeper inside the zone is not simulated;
* a buffer site is a fixed point of its level's lattice that takes no forces: every step, after
  the sort, it takes the velocity, density and pressure of the *other* level's fluid
  interpolated at it (the linear moving-least-squares fit of :mod:`sph.interpolation`) and the
  mass of one particle of its level — or, where the other level's fluid and walls fill less
  than :data:`MIN_BUFFER_SHEPARD` of its support (air, beyond a free surface), no mass, so
  that it adds nothing to any sum;
* the interior fluid of each level then sees a full support of its own spacing everywhere: its
  own particles on one side of the zone's surface, the buffer sites on the other;
* both levels take the same time step, the smaller of their stable steps (as DualSPHysics 5.4:
  no sub-cycling), so their states stay at the same instants.

The buffer sites are fixed (Eulerian), where DualSPHysics moves its buffer particles with the
interpolated velocity: a fixed site needs no creation or removal of buffer particles and keeps
a regular lattice beside the interior fluid. The other level's fluid ends at the zone's surface,
so a site next to it sees half a support filled, and the linear fit is exact there for a linear
field; a site just beyond a free surface is empty.

Water crosses the zone's surface as through an open boundary, its mass moved and never made:

* points of each level's lattice on the zone's faces take, every step, the mass that the other
  level's particles' cells carry across their patch of the face (the part of a particle's
  cell that has crossed, as in the adaptive particle refinement of Chiron et al. 2018): it is
  debited from the particle and held in the point's ledger (:func:`make_creation_kernel`),
  which creates a particle of its level once it holds one particle's mass, as the interface
  points of DualSPHysics 5.4 do;
* a fluid particle whose centre is more than :data:`TRANSFER_DEPTH` dp (half its cell) into
  its own level's buffer band leaves that level, and what mass it still has goes into the
  ledger of the other level's point that last saw it (:func:`remove_entering_band`);
* the water's mass (:meth:`RefinedSolver.owned_mass`, both levels' fluid and the ledgers)
  then changes only by round-off, whatever the zone's motion: a particle that grazes a corner
  of a turning zone and leaves again goes on lighter by the part of it that crossed
  (``tests/sph/test_vres.py``, ``docs/variable-resolution.md``).

Both levels share c0, the reference density and the Tait constants, so a density means the
same pressure on both sides of the surface.

A scene's inlets feed the coarse level (they must lie a coarse support outside the zone: a
jet is made coarse and refined where it reaches the zone); its outlets act on both levels.

A zone may move (:attr:`Zone.motion`): its buffer sites and interface points are fixed in
its frame and carried along, the fluid is tested against the box in that frame, and the flux
through a face is taken relative to the face's own velocity: a translation, a rotation (a
zone that turns with a runner's buckets) or both.
"""

from __future__ import annotations

import functools
import time as _time
from dataclasses import dataclass, replace

import numpy as np
import warp as wp
from scipy.spatial import cKDTree

from sph.inlets import FreeSlots, spawn_fluid
from sph.interpolation import FitData, Grid, grid_of, make_fit
from sph.kernels import kernel_functions
from sph.neighbour_loop import FLUID_REGION, make_point_loop, point_cell
from sph.kinds import BUFFER, FLUID, REMOVED
from sph.bodies import MotionTables, rotate, table_integral, table_value_and_slope
from sph.scene import Motion, Scene, SceneError
from sph.scheme import Scheme
from sph.settings import Physics
from sph.results import Fields
from sph.solver import Solver, advance_while, read_checkpoint, write_checkpoint

wp.set_module_options({"enable_backward": False})

RATIO = 2
"""Coarse spacing over fine spacing [-] (one level of refinement)."""
MIN_BUFFER_SHEPARD = 0.4
"""Support that the other level's fluid and walls must fill around a buffer site (their Shepard
sums together) for the site to be full [-]. A site by the zone's surface reads about 0.55 (the
other level's fluid fills half its support and a little more), one where the surface meets a
wall as much with the wall's share, one half a spacing above a free surface about 0.3, one in
air 0. Counting the walls matters in 3D: where the surface meets the edge of two walls the
fluid alone fills an eighth of the support, and without the walls those sites fell empty and
let the water beside them sag (the 3D tank read 1.8 % of rho0 g H high below the surface)."""
MIN_BUFFER_FLUID = 0.05
"""The other level's own Shepard sum below which a site is empty whatever the walls fill [-]
(DualSPHysics 5.4 drops a buffer particle below 0.05): a site in air beside a wall."""
LINEAR_MIN_SHEPARD = 0.2
"""Support filled by the other level's fluid and walls below which a buffer site takes the
Shepard mean of that fluid, not its linear fit [-]. A site by the zone's surface reads about 0.5, one in a corner of it and a
wall about 0.25, and both need the fit, which makes the hydrostatic field exact (with 0.4 the
tank's pressure bends by 1.5e-3 rho g H at the surface); a site that a front has just reached
reads less, where a fit from a few particles extrapolates to densities far off."""
TRANSFER_DEPTH = 0.5
"""Depth into its own level's buffer band, in that level's dp, past which a fluid particle is
removed from the level [-]: half a spacing, when its whole cell has crossed the zone's surface
and the other level's interface points have taken all its mass (what rounding or a slanted
crossing leaves is paid to the point that last saw it)."""


SPARE_MARGIN = 0.1
"""Slots of the fine level beyond the water it can come to hold, as a fraction of them [-]:
for water compressed at the impact of a jet and water on its way out through the buffer band."""


@dataclass(frozen=True)
class Zone:
    """A refinement zone: the box [lo, hi] [m] whose fluid is simulated at dp / :data:`RATIO`.

    Its faces must lie on the coarse lattice's cell faces (lo + k dp of the scene's lattice
    origin), so that the fine lattice nests in the coarse one. With a ``motion`` (that of the
    body it holds, e.g. a runner's) the box moves rigidly with it: [lo, hi] is the box at
    t = 0, and :meth:`in_frame` takes positions back there.
    """

    lo: tuple
    hi: tuple
    motion: Motion | None = None

    def in_frame(self, x, t: float):
        """Positions x (n, dim) [m] at time t [s] in the zone's frame: where they were at t = 0
        relative to the box (x itself for a zone that does not move)."""
        x = np.asarray(x, float)
        m = self.motion
        if m is None:
            return x
        d = x.shape[1]
        axis = np.asarray(m.axis, float) / np.linalg.norm(m.axis)
        centre = np.asarray(m.centre, float) + m.displacement_at(t)
        r = np.pad(x, ((0, 0), (0, 3 - d))) - centre
        theta = -float(m.angle_at(t))
        turned = r * np.cos(theta) + np.cross(axis, r) * np.sin(theta) + np.outer(r @ axis, axis) * (1.0 - np.cos(theta))
        return (turned + np.asarray(m.centre, float))[:, :d]

    def depth_inside(self, x):
        """Distance of points x (n, dim) [m] inside the box to its surface (<= 0 outside) [m]."""
        x = np.asarray(x, float)
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        return np.min(np.minimum(x - lo, hi - x), axis=1)

    def distance_outside(self, x):
        """Euclidean distance of points x (n, dim) [m] to the box (0 inside) [m]."""
        x = np.asarray(x, float)
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        return np.linalg.norm(np.maximum(np.maximum(lo - x, x - hi), 0.0), axis=1)


def lattice_sites(lo, hi, dp, origin):
    """The cell-centred lattice points origin + (k + 1/2) dp inside the box [lo, hi] [m]."""
    lo, hi, origin = (np.asarray(a, float) for a in (lo, hi, origin))
    k0 = np.ceil((lo - origin) / dp - 0.5 - 1e-9)
    k1 = np.floor((hi - origin) / dp - 0.5 + 1e-9)
    axes = [origin[d] + (np.arange(k0[d], k1[d] + 1) + 0.5) * dp for d in range(len(lo))]
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def _level_scene(scene: Scene, keep_fluid, sites, walls_near, with_inlets: bool) -> Scene:
    """A copy of ``scene`` with only the fluid particles ``keep_fluid`` (mask), the bodies'
    particles within reach (``walls_near(positions) -> mask``), its inlets if ``with_inlets``
    and all its outlets, then the buffer ``sites`` added as the last fluid particles."""
    level = Scene(dim=scene.dim, dp=scene.dp, domain_lo=scene.domain_lo, domain_hi=scene.domain_hi, symmetry_axis=scene.symmetry_axis)
    d = scene.dim
    level.add_fluid(scene.fluid_positions[keep_fluid, :d], velocities=scene.fluid_velocities[keep_fluid, :d],
                    volumes=scene.fluid_volumes[keep_fluid], densities=scene.fluid_densities[keep_fluid])
    for body in scene.bodies:
        near = walls_near(body.positions[:, :d])
        if near.any():
            level.bodies.append(replace(body, positions=body.positions[near], normals=body.normals[near], volumes=body.volumes[near]))  # all else as it is
    if with_inlets:
        for inlet, duration in scene.inlets:
            level.add_inlet(inlet, duration)
    for point, normal in scene.outlets:
        level.add_outlet(point[:d], normal[:d])
    level.add_fluid(sites)
    return level


def _inlet_opening(inlet, dim: int, n: int = 16):
    """Points of an inlet's opening [m]: its centre and the rim of its disc (3D) or the ends of
    its slot (2D), in the inlet plane."""
    centre = np.asarray(inlet.centre, float)[:dim]
    axis = np.asarray(inlet.direction, float)[:dim]
    axis = axis / np.linalg.norm(axis)
    radius = 0.5 * inlet.diameter
    if dim == 2:
        across = np.array([-axis[1], axis[0]])
        return centre + radius * np.outer([0.0, -1.0, 1.0], across)
    a = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(axis, a)
    angles = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.vstack([centre, centre + radius * (np.outer(np.cos(angles), a) + np.outer(np.sin(angles), b))])


def check_inlets(scene: Scene, zone: Zone, physics: Physics, instants: int = 65) -> None:
    """Refuse (:class:`~sph.scene.SceneError`) an inlet of the coarse ``scene`` whose opening
    comes within one coarse kernel support of the zone while it feeds (at ``instants`` times
    over its duration where the zone moves): inlets feed the coarse level, and the fluid they
    make must start outside its buffer band. A zone turning with a runner sweeps towards the
    jet, so its whole path counts, not its place at the start."""
    d = scene.dim
    clearance = 2.0 * physics.h_over_dp * scene.dp
    for k, (inlet, duration) in enumerate(scene.inlets):
        opening = _inlet_opening(inlet, d)
        times = np.linspace(0.0, float(duration), instants) if zone.motion is not None and np.isfinite(duration) else np.zeros(1)
        gaps = [float(zone.distance_outside(zone.in_frame(opening, t)).min()) for t in times]
        worst = int(np.argmin(gaps))
        if gaps[worst] < clearance:
            when = f" at t = {times[worst]:.4g} s" if len(times) > 1 else ""
            raise SceneError(f"inlet {k} at {tuple(round(float(v), 6) for v in opening[0])} m lies {gaps[worst]:g} m from the refinement zone{when}: "
                             f"a refined scene's inlets feed its coarse level and must lie at least one coarse support ({clearance:g} m) outside the zone")


def _in_fluid_space(points, scene: Scene):
    """Mask of the points (n, dim) [m] that are no lattice site of a wall particle of ``scene``
    (none lies within dp/2) and lie on the simulated side of its symmetry plane."""
    keep = np.ones(len(points), bool)
    if scene.bodies and len(points):
        walls = np.concatenate([b.positions[:, : scene.dim] for b in scene.bodies])
        near, _ = cKDTree(walls).query(points, distance_upper_bound=0.5 * scene.dp)
        keep &= ~np.isfinite(near)
    if scene.symmetry_axis is not None:
        keep &= points[:, scene.symmetry_axis] > scene.domain_lo[scene.symmetry_axis]
    return keep


def _buffer_band(zone: Zone, scene: Scene, width: float, inside: bool, origin):
    """The lattice sites of ``scene``'s dp within ``width`` [m] of the zone's surface, inside
    or outside it, in the domain box and not on a wall particle of the scene."""
    d, dp = scene.dim, scene.dp
    lo = np.asarray(zone.lo, float) - (0.0 if inside else width)
    hi = np.asarray(zone.hi, float) + (0.0 if inside else width)
    lo = np.maximum(lo, np.asarray(scene.domain_lo[:d], float))
    hi = np.minimum(hi, np.asarray(scene.domain_hi[:d], float))
    sites = lattice_sites(lo, hi, dp, origin)
    if inside:
        depth = zone.depth_inside(sites)
        sites = sites[(depth > 0.0) & (depth < width)]
    else:
        distance = zone.distance_outside(sites)
        sites = sites[(distance > 0.0) & (distance < width)]
    return sites[_in_fluid_space(sites, scene)]


def _interface_points(zone: Zone, scene: Scene, into_zone: bool, origin):
    """The points of ``scene``'s lattice (spacing dp, cell-centred) on the zone's faces, in the
    domain and off the walls, with their normals into the level's own fluid: into the zone for
    the fine level, out of it for the coarse level. Returns (points (n, dim), normals (n, dim)) [m], [-]."""
    d, dp = scene.dim, scene.dp
    lo, hi = np.asarray(zone.lo, float), np.asarray(zone.hi, float)
    dom_lo, dom_hi = np.asarray(scene.domain_lo[:d], float), np.asarray(scene.domain_hi[:d], float)
    points, normals = [], []
    for axis in range(d):
        for face, outward in ((lo[axis], -1.0), (hi[axis], 1.0)):
            if not dom_lo[axis] < face < dom_hi[axis]:
                continue
            box_lo, box_hi = np.maximum(lo, dom_lo), np.minimum(hi, dom_hi)
            box_lo[axis], box_hi[axis] = face - 0.5 * dp, face + 0.5 * dp  # the one lattice layer across the face, moved onto it
            layer = lattice_sites(box_lo, box_hi, dp, origin - np.eye(d)[axis] * 0.5 * dp)
            layer[:, axis] = face
            n = np.zeros((len(layer), d))
            n[:, axis] = -outward if into_zone else outward
            points.append(layer)
            normals.append(n)
    points = np.concatenate(points) if points else np.zeros((0, d))
    normals = np.concatenate(normals) if normals else np.zeros((0, d))
    keep = _in_fluid_space(points + 0.5 * dp * normals, scene)  # where the particles they make go
    return points[keep], normals[keep]


@functools.lru_cache(maxsize=None)
def make_buffer_fill_kernel(source: Scheme):
    """The kernel that fills the buffer sites of one level from the fluid of the level of scheme ``source``."""
    fit = make_fit(source)
    rho0 = source.rho0

    @wp.kernel(module="unique", enable_backward=False)
    def fill_buffers(
        kind: wp.array(dtype=int),
        pos: wp.array(dtype=wp.vec3d),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        press: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        site_mass: float,
        min_shepard: float,
        other: Grid,
        offset: int,
    ):
        i = wp.tid() + offset
        if kind[i] != BUFFER:
            return
        r = fit(wp.vec3(pos[i]), other, LINEAR_MIN_SHEPARD)
        if r.shepard >= wp.static(MIN_BUFFER_FLUID) and r.shepard + r.walls >= min_shepard:
            vel[i] = r.vel
            rho[i] = r.rho
            press[i] = r.p
            mass[i] = site_mass
        else:
            vel[i] = wp.vec3(0.0)
            rho[i] = rho0
            press[i] = 0.0
            mass[i] = 0.0

    return fill_buffers


@wp.kernel
def common_time_step(dt_a: wp.array(dtype=wp.float64), dt_b: wp.array(dtype=wp.float64)):
    """Both levels take the smaller of their two steps."""
    dt = wp.min(dt_a[0], dt_b[0])
    dt_a[0] = dt
    dt_b[0] = dt


@wp.kernel
def both_going(a: wp.array(dtype=int), b: wp.array(dtype=int)):
    """The levels go on only while both would (a health stop of either stops both)."""
    go = wp.min(a[0], b[0])
    a[0] = go
    b[0] = go


@wp.struct
class Frame:
    """The zone's rigid motion at one instant (:attr:`Zone.motion`): a point x0 of the zone's
    frame (its position at t = 0) is at centre0 + shift + R(axis, theta) (x0 - centre0), and
    moves at velocity + omega axis x (x - centre0 - shift)."""

    centre0: wp.vec3d
    shift: wp.vec3d
    axis: wp.vec3d
    theta: wp.float64
    omega: wp.float64
    velocity: wp.vec3d


@wp.struct
class ZoneMotion:
    """The zone's motion tables on the device (:class:`sph.bodies.MotionTables` of the zone alone)."""

    times: wp.array(dtype=wp.float64)
    values: wp.array(dtype=wp.float64)
    cumulative: wp.array(dtype=wp.float64)
    start: wp.array(dtype=int)
    count: wp.array(dtype=int)
    centre: wp.array(dtype=wp.vec3d)
    axis: wp.array(dtype=wp.vec3d)


def zone_motion(zone: "Zone", device) -> ZoneMotion:
    """The :class:`ZoneMotion` of ``zone`` (no motion: it stays where it is)."""
    tables = MotionTables([zone], device)
    m = ZoneMotion()
    m.times, m.values, m.cumulative, m.start, m.count, m.centre, m.axis = (
        tables.times, tables.values, tables.cumulative, tables.start, tables.count, tables.centre, tables.axis)
    return m


@wp.func
def zone_frame(t: wp.float64, m: ZoneMotion):
    """The :class:`Frame` of the zone at time t [s]."""
    n = m.count[0]
    s0 = m.start[0]
    f = Frame()
    f.centre0 = m.centre[0]
    f.axis = m.axis[0]
    f.theta = table_integral(m.times, m.values, m.cumulative, s0, n, t)
    f.shift = wp.vec3d(table_integral(m.times, m.values, m.cumulative, s0 + n, n, t), table_integral(m.times, m.values, m.cumulative, s0 + 2 * n, n, t),
                       table_integral(m.times, m.values, m.cumulative, s0 + 3 * n, n, t))
    omega, alpha = table_value_and_slope(m.times, m.values, s0, n, t)
    vx, ax = table_value_and_slope(m.times, m.values, s0 + n, n, t)
    vy, ay = table_value_and_slope(m.times, m.values, s0 + 2 * n, n, t)
    vz, az = table_value_and_slope(m.times, m.values, s0 + 3 * n, n, t)
    f.omega = omega
    f.velocity = wp.vec3d(vx, vy, vz)
    return f


@wp.func
def to_frame(f: Frame, x: wp.vec3d):
    """Where x [m] was at t = 0, relative to the zone."""
    return f.centre0 + rotate(x - f.centre0 - f.shift, f.axis, -f.theta)


@wp.func
def from_frame(f: Frame, x0: wp.vec3d):
    """Where the point x0 [m] of the zone's frame is now."""
    return f.centre0 + f.shift + rotate(x0 - f.centre0, f.axis, f.theta)


@wp.func
def frame_velocity(f: Frame, x: wp.vec3d):
    """Velocity of the zone's frame at x [m/s]."""
    return f.velocity + f.omega * wp.cross(f.axis, x - f.centre0 - f.shift)


@wp.kernel
def move_sites(kind: wp.array(dtype=int), site_frame: wp.array(dtype=wp.vec3d), pos: wp.array(dtype=wp.vec3d), t: wp.array(dtype=wp.float64), motion: ZoneMotion):
    """The buffer sites of a moving zone to where its motion has carried them at t."""
    i = wp.tid()
    if kind[i] != BUFFER:
        return
    pos[i] = from_frame(zone_frame(t[0], motion), site_frame[i])


@wp.struct
class TransferData:
    """What the transfer's pairs read and write: the other level's particles (kinds,
    velocities, densities, masses) and the interface point that last took from each
    (``last``); the point (``point``) and its face: its normal axis in the zone's frame, its
    normal into the level that receives (``normal``, world frame), the face's velocity there
    [m/s], the zone's turn, the step [s], the half width of the point's patch [m] and the share
    of its outflow that each particle gets back (``credit_share``) [-]."""

    kind: wp.array(dtype=int)
    vel: wp.array(dtype=wp.vec3)
    rho: wp.array(dtype=float)
    mass: wp.array(dtype=float)
    last: wp.array(dtype=int)
    point: int
    axis: int
    normal: wp.vec3
    face_velocity: wp.vec3
    turn_axis: wp.vec3d
    turn: wp.float64
    dt: float
    half_patch: float
    credit_share: float


@wp.struct
class TransferSums:
    """The other level's sums at an interface point: sum_j m_j W_j [kg/m^d], sum_j m_j W_j v_j
    [kg/m^(d-1)/s] and sum_j (m_j / rho_j) W_j [-] (the state of a particle created there),
    and the mass its particles' cells carry through the point's patch in the step, into the
    level (``inflow``) and out of it (``outflow``) [kg] (per metre in 2D)."""

    mw: float
    mvw: wp.vec3
    vw: float
    inflow: float
    outflow: float


@functools.lru_cache(maxsize=None)
def make_creation_kernel(source: Scheme):
    """The kernel that moves mass into a level at its interface points from the fluid of the
    level of scheme ``source`` (the other level), and creates the level's particles from it.

    The transfer is the geometric flux of the other level's particles' cells through the
    point's patch of the face (its own cell's face, dp_level wide along every direction of the
    face): the part of a particle's cell inside the zone, which the adaptive particle
    refinement of Chiron et al. (2018, J. Comput. Phys. 354:552) shares between resolutions. A
    particle j whose cell (the cube of side dp_source about it, in the zone's frame) straddles
    the face carries through the patch, in a step dt, the mass

        dm_j = (m_j / dp_source^d) ((v_j - u_face) . n) A_j dt,

    with A_j the area its cell's section shares with the patch and n the normal into the level.
    The mass is taken from the particle itself (an atomic debit of m_j, never below zero) and
    put into the point's ledger, so that the water's mass moves between the levels and is never
    made or lost: a particle that crosses the face has given all its mass once its centre is
    half a spacing in, where :func:`remove_entering_band` removes it and pays what rounding and
    a slanted path left of it into the ledger of the point that last took from it; one that
    grazes a corner of a turning zone and leaves again goes on lighter by what it gave. Water of
    the other level leaving through the patch gets back its share of what the ledger held
    before the step. Once the ledger holds one particle's mass it creates a particle of the
    level, with the mass-weighted mean velocity and the Shepard-normalised density of the other
    level's fluid at the point (its kernel sums), half a spacing inside the face plus the
    distance it would have moved since the ledger filled.

    The transfer measured on still water with a zone turning inside it keeps the mass to
    round-off (2e-9), where a flux from the kernel sums, with removal by depth alone, made
    1.6e-2 in 0.8 s at the corners (``docs/variable-resolution.md``).
    """
    W, _ = kernel_functions(source.kernel, source.dim, source.h)
    _, _, _, image_vector, _ = source.mirror
    dim = source.dim
    inv_cell_volume = 1.0 / source.dp**dim
    half_cell = 0.5 * source.dp

    @wp.func
    def cell_share(r: float, half_patch: float):
        """The width a particle's cell (dp_source wide) shares with a patch of half width
        half_patch whose centre lies r from it [m]."""
        a = wp.abs(r)
        return wp.max(wp.min(half_patch, a + half_cell) - wp.max(-half_patch, a - half_cell), 0.0)

    @wp.func
    def cell_flux(d: TransferData, j: int, image: int, r_world: wp.vec3):
        """The mass particle j's cell carries through the point's patch in the step, into the
        level (> 0) or out of it (< 0) [kg]; zero where its cell does not straddle the face."""
        r = r_world
        if d.turn != wp.float64(0.0):  # the cell and the patch in the zone's frame
            r = wp.vec3(rotate(wp.vec3d(r_world), d.turn_axis, -d.turn))
        if wp.abs(r[d.axis]) >= half_cell:
            return float(0.0)
        area = float(1.0)
        for b in range(wp.static(dim)):
            if b != d.axis:
                area = area * cell_share(r[b], d.half_patch)
        q = wp.dot(image_vector(d.vel[j], image) - d.face_velocity, d.normal)
        return d.mass[j] * wp.static(inv_cell_volume) * q * area * d.dt

    @wp.func
    def sums_pair(acc: TransferSums, d: TransferData, j: int, image: int, region: int, r_world: wp.vec3, r2: float):
        if d.kind[j] != FLUID:
            return acc
        mw = d.mass[j] * W(wp.sqrt(r2))
        acc.mw += mw
        acc.mvw += mw * image_vector(d.vel[j], image)
        acc.vw += mw / d.rho[j]
        f = cell_flux(d, j, image, r_world)
        if f > 0.0:
            acc.inflow += f
        else:
            acc.outflow -= f
        return acc

    @wp.func
    def move_pair(acc: TransferSums, d: TransferData, j: int, image: int, region: int, r_world: wp.vec3, r2: float):
        """Debit the particle what its cell carried in (at most what it has), credit it its share of what went out."""
        if d.kind[j] != FLUID:
            return acc
        f = cell_flux(d, j, image, r_world)
        if f > 0.0:
            d.last[j] = d.point  # a point whose patch its cell crosses: where what is left of it goes
            had = wp.atomic_add(d.mass, j, -f)
            took = wp.min(f, wp.max(had, 0.0))
            if took < f:
                wp.atomic_add(d.mass, j, f - took)
            acc.inflow += took
        elif f < 0.0:
            wp.atomic_add(d.mass, j, -f * d.credit_share)
        return acc

    sums_loop = make_point_loop(source, sums_pair)
    move_loop = make_point_loop(source, move_pair)

    @wp.func
    def zero_sums():
        acc = TransferSums()
        acc.mw = float(0.0)
        acc.mvw = wp.vec3(0.0)
        acc.vw = float(0.0)
        acc.inflow = float(0.0)
        acc.outflow = float(0.0)
        return acc

    @wp.kernel(module="unique", enable_backward=False)
    def create_entering_fluid(
        points: wp.array(dtype=wp.vec3d),
        normals: wp.array(dtype=wp.vec3d),
        ledger: wp.array(dtype=wp.float64),
        dt: wp.array(dtype=wp.float64),
        face_area: wp.float64,
        particle_mass: float,
        spacing: wp.float64,
        other: Grid,
        last: wp.array(dtype=int),
        slots: FreeSlots,
        t: wp.array(dtype=wp.float64),
        motion: ZoneMotion,
        offset: int,
    ):
        k = wp.tid() + offset
        n0 = normals[k]  # in the zone's frame: along one of its axes
        axis = int(0)
        if wp.abs(n0[1]) > 0.5:
            axis = 1
        elif wp.abs(n0[2]) > 0.5:
            axis = 2
        frame = zone_frame(t[0], motion)
        point = from_frame(frame, points[k])
        normal = rotate(n0, frame.axis, frame.theta)
        d = TransferData()
        d.kind = other.kind
        d.vel = other.vel
        d.rho = other.rho
        d.mass = other.mass
        d.last = last
        d.point = k
        d.axis = axis
        d.normal = wp.vec3(normal)
        d.face_velocity = wp.vec3(frame_velocity(frame, point))
        d.turn_axis = frame.axis
        d.turn = frame.theta
        d.dt = float(dt[0])
        d.half_patch = float(wp.float64(0.5) * spacing)
        x = wp.vec3(point)
        cell = point_cell(x, other.lo, other.inv_cell, other.nx, other.ny, other.nz)
        sums = sums_loop(-1, x, cell, FLUID_REGION, FLUID_REGION + 1, zero_sums(), d, other.pos, other.cell_start, other.nx, other.ny, other.nz, other.lo, other.inv_cell)
        held = ledger[k]
        given_back = wp.min(wp.float64(sums.outflow), held)
        if sums.inflow > 0.0 or given_back > wp.float64(0.0):
            d.credit_share = float(0.0)
            if sums.outflow > 0.0:
                d.credit_share = float(given_back / wp.float64(sums.outflow))
            moved = move_loop(-1, x, cell, FLUID_REGION, FLUID_REGION + 1, zero_sums(), d, other.pos, other.cell_start, other.nx, other.ny, other.nz, other.lo, other.inv_cell)
            held = held + wp.float64(moved.inflow) - given_back
        if held >= wp.float64(particle_mass) and sums.mw > 0.0:
            rho_in = sums.mw / sums.vw  # the Shepard-normalised density
            # the mass beyond one particle entered during this step: the particle crossed the
            # surface that much earlier and has moved on by it, which keeps the rows one dp apart
            ahead = wp.min((held - wp.float64(particle_mass)) / (wp.float64(rho_in) * face_area), wp.float64(0.5) * spacing)
            xn = point + (wp.float64(0.5) * spacing + ahead) * normal
            if spawn_fluid(xn, sums.mvw / sums.mw, rho_in, particle_mass, slots):
                held = held - wp.float64(particle_mass)  # else it waits in the ledger
        ledger[k] = held

    return create_entering_fluid


@wp.kernel
def remove_entering_band(kind: wp.array(dtype=int), pos: wp.array(dtype=wp.vec3d), mass: wp.array(dtype=float), last: wp.array(dtype=int),
                         lo: wp.vec3d, hi: wp.vec3d, depth: wp.float64, inside: int, other_ledger: wp.array(dtype=wp.float64),
                         unpaid: wp.array(dtype=wp.float64), removed: wp.array(dtype=int), t: wp.array(dtype=wp.float64), motion: ZoneMotion):
    """Fluid more than ``depth`` [m] into its level's buffer band leaves the level (or, in the
    band at all, once it has given all its mass): into the zone's box for the coarse level
    (``inside`` 1), out of it for the fine level (0); the box where the zone's motion has
    carried it at t. What mass it still has goes into the ledger of the other level's
    interface point that last saw it (``last``), or into ``unpaid`` where none did."""
    i = wp.tid()
    if kind[i] != FLUID:
        return
    x = to_frame(zone_frame(t[0], motion), pos[i])
    into = wp.min(wp.min(wp.min(x[0] - lo[0], hi[0] - x[0]), wp.min(x[1] - lo[1], hi[1] - x[1])), wp.min(x[2] - lo[2], hi[2] - x[2]))
    if inside == 0:
        into = -into
    if into > depth or (into > wp.float64(0.0) and mass[i] <= 0.0):
        kind[i] = REMOVED
        wp.atomic_add(removed, 0, 1)
        k = last[i]
        if k >= 0:
            wp.atomic_add(other_ledger, k, wp.float64(mass[i]))
        else:
            wp.atomic_add(unpaid, 0, wp.float64(mass[i]))
        mass[i] = 0.0
        last[i] = -1


@dataclass(frozen=True)
class Levels:
    """The two levels' scenes of a refined run, before their solvers exist: ``coarse`` and
    ``fine`` (with their buffer sites as their last fluid), the ``sites`` of each (n, dim) [m],
    the ``spare`` particle slots of each for the fluid it creates, and the ``origin`` of the
    lattices [m]."""

    coarse: Scene
    fine: Scene
    sites: tuple
    spare: tuple
    origin: np.ndarray

    def slots(self, physics: Physics) -> int:
        """Particle slots of both levels' solvers together [-] (:meth:`sph.Solver.slots_for` and the spare)."""
        return sum(Solver.slots_for(scene, physics) + extra for scene, extra in zip((self.coarse, self.fine), self.spare))


def plan_levels(coarse: Scene, fine: Scene, zone: Zone, physics: Physics, origin=None, spare_fraction: float = 1.0) -> Levels:
    """The :class:`Levels` of :class:`RefinedSolver` (same arguments), or the
    :class:`~sph.scene.SceneError` that names what is wrong with them: NumPy only, so that a
    run's size is known before anything is allocated on a device."""
    d = coarse.dim
    if fine.dim != d or not np.isclose(coarse.dp, RATIO * fine.dp, rtol=1e-9):
        raise SceneError(f"the fine scene must have dp = coarse dp / {RATIO} = {coarse.dp / RATIO:g} m in {d}D (got {fine.dp:g} m in {fine.dim}D)")
    if len(zone.lo) != d or len(zone.hi) != d or not np.all(np.asarray(zone.hi) > np.asarray(zone.lo)):
        raise SceneError(f"the refinement zone needs {d} coordinates in lo and hi with hi > lo (got {zone.lo}, {zone.hi})")
    if physics.integrator != "symplectic":
        raise SceneError("a refined scene steps with the symplectic integrator only")
    origin = np.asarray(coarse.domain_lo[:d] if origin is None else origin, float)
    faces = (np.concatenate([zone.lo, zone.hi]) - np.tile(origin, 2)) / coarse.dp
    if not np.allclose(faces, np.round(faces), atol=1e-6):
        raise SceneError(f"the refinement zone's faces must lie on the coarse lattice (origin {tuple(origin)} m + k {coarse.dp:g} m)")
    support_c = 2.0 * physics.h_over_dp * coarse.dp
    support_f = 2.0 * physics.h_over_dp * fine.dp
    coarse_sites = _buffer_band(zone, coarse, support_c, True, origin)
    fine_sites = _buffer_band(zone, fine, support_f, False, origin)
    outside_zone = zone.depth_inside(coarse.fluid_positions[:, :d]) <= 0.0
    in_zone = zone.depth_inside(fine.fluid_positions[:, :d]) > 0.0
    reach = 2.0 * support_f
    check_inlets(coarse, zone, physics)
    coarse_scene = _level_scene(coarse, outside_zone, coarse_sites, lambda x: np.ones(len(x), bool), True)
    fine_scene = _level_scene(fine, in_zone, fine_sites, lambda x: zone.distance_outside(x) < reach, False)
    spare = [int(np.ceil(spare_fraction * sc.n_fluid)) + 64 for sc in (coarse_scene, fine_scene)]
    # the fine level may come to hold all the water the inlets make, at RATIO^d fine particles
    # each, but never more than fills its zone
    inlet_slots = Solver.slots_for(coarse_scene, physics) - coarse_scene.n_fluid - coarse_scene.n_boundary
    lo = np.maximum(np.asarray(zone.lo, float), np.asarray(fine.domain_lo[:d], float))
    hi = np.minimum(np.asarray(zone.hi, float), np.asarray(fine.domain_hi[:d], float))
    zone_slots = (1.0 + SPARE_MARGIN) * float(np.prod(np.maximum(hi - lo, 0.0))) / fine.dp**d
    spare[1] = max(spare[1], int(np.ceil(min(zone_slots, (1.0 + SPARE_MARGIN) * RATIO**d * inlet_slots))) + 64)
    return Levels(coarse_scene, fine_scene, (coarse_sites, fine_sites), tuple(spare), origin)


class RefinedSolver:
    """Two resolution levels of one scene, coupled through buffer sites (see the module's notes).

    Parameters
    ----------
    coarse : Scene
        The whole scene at the coarse spacing: fluid, bodies, inlets and outlets (its fluid
        inside the zone is not simulated).
    fine : Scene
        The scene at dp = coarse.dp / :data:`RATIO`, at least over the zone and one fine support
        around it (fluid outside the zone is dropped, bodies farther than two fine supports, and
        inlets; its outlets are taken).
    zone : Zone
        The refinement box [m].
    physics : Physics
        The scheme of both levels (its h_over_dp, c0 and equation of state shared).
    device : str
        Warp device.
    origin : sequence of float, optional
        The origin of the scenes' cell-centred lattices (points at origin + (k + 1/2) dp) [m];
        default the coarse domain's low corner.
    cpu_threads : int or None
        As :class:`~sph.solver.Solver`.
    spare_fraction : float
        Free slots of each level for the fluid it creates, as a fraction of its initial fluid
        (and buffer sites) [-]; the slots of removed fluid are reused, so this covers the excess
        of water that has entered a level over water that has left it. The fine level gets at
        least enough for all the water the inlets make (at RATIO^d fine particles to a coarse
        one), up to what fills its zone, plus :data:`SPARE_MARGIN`; too few stop the run with
        the capacity diagnosis.
    """

    def __init__(self, coarse: Scene, fine: Scene, zone: Zone, physics: Physics, device: str = "cpu", origin=None, cpu_threads=None, spare_fraction: float = 1.0):
        d = coarse.dim
        self.zone = zone
        levels = plan_levels(coarse, fine, zone, physics, origin, spare_fraction)
        self.coarse_scene, self.fine_scene = levels.coarse, levels.fine
        coarse_sites, fine_sites = levels.sites
        spare, origin = levels.spare, levels.origin
        self.coarse = Solver(self.coarse_scene, physics, device, cpu_threads=cpu_threads, spare_slots=spare[0])
        self.fine = Solver(self.fine_scene, physics, device, cpu_threads=cpu_threads, spare_slots=spare[1])
        for level, sites in ((self.coarse, coarse_sites), (self.fine, fine_sites)):  # the sites are the last fluid added
            if len(sites):
                level.kind[level.scene.n_fluid - len(sites) : level.scene.n_fluid].fill_(int(BUFFER))
        self.n_sites = (len(coarse_sites), len(fine_sites))
        dev = self.coarse.device
        self._interfaces = []
        for level, into_zone in ((self.coarse, False), (self.fine, True)):
            points, normals = _interface_points(zone, level.scene, into_zone, origin)
            pad = ((0, 0), (0, 3 - d))
            self._interfaces.append((wp.array(np.pad(points, pad), dtype=wp.vec3d, device=dev), wp.array(np.pad(normals, pad), dtype=wp.vec3d, device=dev),
                                     wp.zeros(len(points), dtype=wp.float64, device=dev)))
        self._create = (make_creation_kernel(self.fine.scheme), make_creation_kernel(self.coarse.scheme))
        self._last = []  # each level's particles: the other level's interface point that last saw them
        for level in self.levels:
            last = wp.full(level.n, -1, dtype=int, device=dev)
            level._sorted.append(last)
            self._last.append(last)
        self._unpaid = [wp.zeros(1, dtype=wp.float64, device=dev) for _ in self.levels]
        self._site_mass = tuple(level.scheme.rho0 * level.scene.dp**d for level in self.levels)  # one particle's [kg]
        self._fill = (make_buffer_fill_kernel(self.fine.scheme), make_buffer_fill_kernel(self.coarse.scheme))
        lo = np.pad(np.asarray(zone.lo, float), (0, 3 - d), constant_values=-1e30)
        hi = np.pad(np.asarray(zone.hi, float), (0, 3 - d), constant_values=1e30)
        self._box = (wp.vec3d(*lo), wp.vec3d(*hi))
        self.device = self.coarse.device
        self._motion = zone_motion(zone, dev)
        self._site_frame = []
        if zone.motion is not None:  # each site's place in the zone's frame, sorted with the particles
            for level in self.levels:
                frame = wp.clone(level.pos)
                level._sorted.append(frame)
                self._site_frame.append(frame)
        self._graph = None
        self.stop_requested = False
        self.wall_s = 0.0
        """Wall time spent stepping [s]."""
        self._target = self._since = 0.0

    @property
    def levels(self):
        """(coarse, fine) solvers."""
        return self.coarse, self.fine

    @property
    def time(self) -> float:
        return self.coarse.time

    def _fill_buffers(self):
        """Every buffer site takes the other level's fluid state at its position."""
        for k, (level, other) in enumerate(((self.coarse, self.fine), (self.fine, self.coarse))):
            other._loop_positions()
            args = [level.kind, level.pos, level.vel, level.rho, level.press, level.mass, self._site_mass[k], MIN_BUFFER_SHEPARD, grid_of(other)]
            level._launch_neighbour_loop(self._fill[k], args, 0, level.n)

    def _transfer(self):
        """The interface points of each level take the mass the other level's particles carry
        across them and create the level's fluid from it (:func:`make_creation_kernel`); then
        fluid half a cell into its own level's buffer band leaves the level, what mass it still
        has paid to the other level (:func:`remove_entering_band`)."""
        for k, (level, other) in enumerate(((self.coarse, self.fine), (self.fine, self.coarse))):
            points, normals, ledger = self._interfaces[k]
            if points.shape[0] == 0:
                continue
            dp = level.scene.dp
            other._loop_positions()  # the slots this makes count on from the level's _close_step (its inlets')
            args = [points, normals, ledger, level.dt, wp.float64(dp ** (level.scene.dim - 1)), self._site_mass[k], wp.float64(dp), grid_of(other),
                    self._last[1 - k], level.free_slots(), level.t, self._motion]
            wp.launch(self._create[k], points.shape[0], inputs=[*args, 0], device=level.device)
        lo, hi = self._box
        for k, (level, inside) in enumerate(((self.coarse, 1), (self.fine, 0))):
            depth = wp.float64(TRANSFER_DEPTH * level.scene.dp)
            level._launch(remove_entering_band, [level.kind, level.pos, level.mass, self._last[k], lo, hi, depth, inside, self._interfaces[1 - k][2],
                                                 self._unpaid[k], level.cells.removed, level.t, self._motion])

    def owned_mass(self) -> float:
        """Mass of the water [kg] (per metre in 2D): the fluid of both levels (a particle that
        crosses the zone's surface has given the part of it that crossed to the other level's
        interface points) and what those points hold. The transfer moves mass and makes none,
        so this changes only by the inlets' water and the water removed at outlets and the
        domain's edges (and by :attr:`unpaid_mass`, were any)."""
        total = 0.0
        for level in self.levels:
            f = level.fields()
            total += float(np.sum(f.mass[f.kind == int(FLUID)], dtype=np.float64))
        return total + sum(float(np.sum(ledger.numpy())) for _, _, ledger in self._interfaces)

    @property
    def unpaid_mass(self) -> float:
        """Mass of fluid removed on entering the other level with no interface point of it
        within a kernel support to take it [kg]: lost from :meth:`owned_mass` (none where every
        face the water crosses has points)."""
        return sum(float(u.numpy()[0]) for u in self._unpaid)

    def step(self):
        """One symplectic step of both levels: sort both, fill the buffers, rates and the
        stable step of each, the common step, then each level's predictor, corrector and
        bookkeeping, and the transfer of fluid that entered a buffer band."""
        for level, frame in zip(self.levels, self._site_frame):  # a moving zone's sites where it has carried them
            level._launch(move_sites, [level.kind, frame, level.pos, level.t, self._motion])
        for level in self.levels:
            level._sort()
        self._fill_buffers()
        for level in self.levels:
            level._evaluate_rates()
            level._time_step()
        wp.launch(common_time_step, 1, inputs=[self.coarse.dt, self.fine.dt], device=self.device)
        for level in self.levels:
            level._symplectic_update()
            level._shift()
            level._close_step()
        self._transfer()
        wp.launch(both_going, 1, inputs=[self.coarse.keep_going, self.fine.keep_going], device=self.device)

    def _advance(self):
        """Step both levels until either stops (its t_stop, a full series buffer or a health
        check; :func:`sph.solver.advance_while`)."""
        advance_while(self, self.coarse.keep_going)

    # ------------------------------------------------------------------ running: as sph.Solver
    def run(self, t_end: float) -> None:
        """Advance both levels to ``t_end`` [s] (:meth:`start` and :meth:`finish` back to
        back). Raises :class:`~sph.health.HealthError` as a single solver does; returns early
        after :meth:`request_stop`."""
        self.start(t_end)
        while not self.finish():
            pass

    def start(self, t_end: float) -> None:
        """Start advancing both levels to ``t_end`` [s] without waiting for the device (as
        :meth:`sph.Solver.start`, so that :func:`pelton_app.cases.case.drive_many` steps a
        refined run as any other)."""
        if not np.isfinite(t_end) or t_end < self.time:
            raise ValueError(f"t_end = {t_end} s lies before the current time {self.time} s")
        self._target = float(t_end)
        self._since = _time.perf_counter()
        for level in self.levels:
            level.t_stop.fill_(self._target)
        self._launch_segment()

    def finish(self) -> bool:
        """Read both levels' series and health counters, waiting for their steps, and launch
        the next steps if ``t_end`` is not reached yet; True once it is (or a stop was
        requested). Raises :class:`~sph.health.HealthError` as :meth:`sph.Solver.finish`."""
        try:
            for level in self.levels:
                level._drain()
            return not self._launch_segment()
        finally:
            now = _time.perf_counter()
            self.wall_s += now - self._since
            self._since = now

    def _launch_segment(self) -> bool:
        if self.time >= self._target * (1.0 - 1e-12) or self.stop_requested:
            return False
        for level in self.levels:
            level.keep_going.fill_(1)
        self._advance()
        return True

    def request_stop(self) -> None:
        """Make :meth:`run` return after the step in progress (as :meth:`sph.Solver.request_stop`)."""
        self.stop_requested = True

    @property
    def steps(self) -> int:
        """Steps taken (both levels take the same)."""
        return self.coarse.steps

    # ------------------------------------------------------------------ what a case measures
    # A case measures what happens in the zone (a body's loads, the water on it), at the fine
    # level's resolution: these read the fine level, so that a case's sample and summary take a
    # refined run as a uniform one at the fine dp.
    @property
    def scheme(self) -> Scheme:
        return self.fine.scheme

    @property
    def physics(self) -> Physics:
        """The physics of both levels."""
        return self.fine.physics

    @property
    def scene(self) -> Scene:
        """The fine level's scene."""
        return self.fine.scene

    @property
    def kind(self):
        return self.fine.kind

    def fields(self):
        """The fine level's fields (its buffer sites are of kind :data:`~sph.kinds.BUFFER`)."""
        return self.fine.fields()

    def body_loads(self):
        """The loads on the fine level's bodies (those in the zone and within two fine supports of it)."""
        return self.fine.body_loads()

    def interpolate(self, points, min_shepard: float = 0.5):
        """The fine level's fluid interpolated at ``points`` (:meth:`sph.Solver.interpolate`)."""
        return self.fine.interpolate(points, min_shepard)

    @property
    def removed(self) -> int:
        """Fluid particles the fine level removed: those that left the zone and its outlets' water."""
        return self.fine.removed

    @property
    def penetration_worst(self) -> int:
        return self.fine.penetration_worst

    @property
    def density_excluded(self) -> int:
        return self.fine.density_excluded

    @property
    def dt_clamped(self) -> int:
        """Steps whose stable step either level had to clamp (:attr:`sph.Solver.dt_clamped`)."""
        return max(level.dt_clamped for level in self.levels)

    # ------------------------------------------------------------------ the whole flow
    def fields_of_all_levels(self):
        """The live particles of both levels in one :class:`~sph.results.Fields` (the coarse
        level's first, its pids as they are, the fine level's after them with theirs offset by
        the coarse level's slots), for snapshots that show the whole flow: the coarse water
        outside the zone, the fine inside, each level's buffer sites of kind
        :data:`~sph.kinds.BUFFER`."""
        coarse, fine = (level.fields() for level in self.levels)
        offset = self.coarse.n
        return Fields(np.concatenate([coarse.pid, fine.pid + offset]), fine.time, fine.dim,
                      *(np.concatenate([getattr(coarse, name), getattr(fine, name)]) for name in ("position", "velocity", "density", "pressure", "mass", "kind")))

    # ------------------------------------------------------------------ checkpoints
    def save_checkpoint(self, path, extra: dict | None = None) -> None:
        """Write both levels' states, the interface points' ledgers and a moving zone's site
        frames to one file (:meth:`sph.Solver.save_checkpoint`)."""
        write_checkpoint(path, self._checkpoint_state(), extra)

    def load_checkpoint(self, path) -> dict:
        """Restore what :meth:`save_checkpoint` wrote (the same scenes, zone and physics); the
        solver is unchanged if the file does not fit it (:class:`~sph.scene.SceneError`).
        Returns the ``extra`` arrays saved with it."""
        stored, extra = read_checkpoint(path)
        parts = {name: {key[len(name) + 1 :]: value for key, value in stored.items() if key.startswith(name + "/")} for name in LEVEL_NAMES}
        for name, level in zip(LEVEL_NAMES, self.levels):
            level.check_state(parts[name], path)
        for key, array in self._coupling_arrays().items():
            if key not in stored or stored[key].shape[:1] != array.shape[:1]:
                raise SceneError(f"checkpoint {path} lacks the refined run's {key!r} of {array.shape[0]} entries (another zone or version)")
        for name, level in zip(LEVEL_NAMES, self.levels):
            level.restore_state(parts[name])
        for key, array in self._coupling_arrays().items():
            array.assign(stored[key])
        return extra

    def _coupling_arrays(self) -> dict:
        """The device arrays of the coupling's state: each level's interface ledger and, for a
        moving zone, its sites' frame positions."""
        arrays = {f"ledger_{LEVEL_NAMES[k]}": ledger for k, (_, _, ledger) in enumerate(self._interfaces)}
        arrays.update({f"last_point_{LEVEL_NAMES[k]}": last for k, last in enumerate(self._last)})
        arrays.update({f"unpaid_{LEVEL_NAMES[k]}": unpaid for k, unpaid in enumerate(self._unpaid)})
        arrays.update({f"site_frame_{LEVEL_NAMES[k]}": frame for k, frame in enumerate(self._site_frame)})
        return arrays

    def _checkpoint_state(self) -> dict:
        data = {"t": self.coarse.t.numpy()}  # the run's time, where a single solver's checkpoint has it
        for name, level in zip(LEVEL_NAMES, self.levels):
            data.update({f"{name}/{key}": value for key, value in level.checkpoint_state().items()})
        data.update({key: array.numpy() for key, array in self._coupling_arrays().items()})
        return data


LEVEL_NAMES = ("coarse", "fine")
"""Names of the levels in a refined run's checkpoint."""
