"""Health checks: a run either gives a sound answer or stops and says why.

Every ``health_every`` steps a kernel checks the fluid particles (NaN/Inf, density band) and
another whether fluid has entered a wall band (penetration); the cell assignment checks positions every
step (and that bodies stay in the domain) and the time-step kernel checks dt against its guard. Each check counts its
offenders in ``health_count[code]`` and keeps the smallest offending index in
``health_first[code]``; the step loop stops as soon as a count is non-zero, and the host turns
the counts into a :class:`HealthError` naming the cause, the time and the worst particle.
"""

from __future__ import annotations

import functools

import numpy as np
import warp as wp

from sph.kinds import FLUID, REMOVED
from sph.neighbours import CODE_BODY_LEFT, CODE_NONFINITE
from sph.inlets import CODE_CAPACITY
from sph.integrator import CODE_DT_COLLAPSE, CODE_DT_FORCED, FORCED_CFL_LIMIT
from sph.neighbour_loop import BOUNDARY_REGION, make_neighbour_loop
from sph.scheme import Scheme

CODE_DENSITY = wp.constant(3)
CODE_PENETRATION = wp.constant(5)
N_CODES = 8

CAUSES = {
    int(CODE_NONFINITE): "non-finite position, velocity or density (NaN/Inf)",
    int(CODE_DT_COLLAPSE): "time step collapsed below its guard dt_min",
    int(CODE_DT_FORCED): "the forced time step dt_fixed exceeds the stability limit",
    int(CODE_DENSITY): "fluid density left its allowed band",
    int(CODE_BODY_LEFT): "a body's or inlet's particle left the domain box",
    int(CODE_CAPACITY): "no free particle slot left for new fluid (an inlet's: raise its duration; a refined scene's: raise RefinedSolver's spare_fraction)",
    int(CODE_PENETRATION): "fluid penetrated a wall",
}


class HealthError(RuntimeError):
    """A health check fired. Attributes: ``cause``, ``time`` [s], ``step``, ``particle`` (original
    index or None), ``position`` [m] and ``details``."""

    def __init__(self, cause, time, step, particle=None, position=None, details=""):
        self.cause, self.time, self.step = cause, time, step
        self.particle, self.position, self.details = particle, position, details
        where = "" if position is None else f" at particle {particle} x = ({', '.join(f'{v:.4g}' for v in position)}) m"
        super().__init__(f"run stopped: {cause} at t = {time:.6g} s (step {step}){where}{('; ' + details) if details else ''}")


@functools.lru_cache(maxsize=None)
def make_health_kernel(s: Scheme):
    """NaN/Inf and density-band check of fluid particles, active every ``health_every`` steps;
    with ``density_out = "exclude"`` a particle outside the band is removed and counted in
    ``excluded`` instead of stopping the run (DualSPHysics's RhopOut)."""
    every = s.health_every
    rho_low = s.rho_low
    rho_high = s.rho_high
    exclude = s.density_exclude

    @wp.kernel(module="unique", enable_backward=False)
    def check_health(
        step: wp.array(dtype=int),
        kind: wp.array(dtype=int),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        health_count: wp.array(dtype=int),
        health_first: wp.array(dtype=int),
        excluded: wp.array(dtype=int),
    ):
        i = wp.tid()
        if step[0] % every != 0 or kind[i] != FLUID:
            return
        v = vel[i]
        r = rho[i]
        if not (wp.isfinite(v[0]) and wp.isfinite(v[1]) and wp.isfinite(v[2]) and wp.isfinite(r)):
            wp.atomic_add(health_count, CODE_NONFINITE, 1)
            wp.atomic_min(health_first, CODE_NONFINITE, i)
        elif r < rho_low or r > rho_high:
            if wp.static(exclude):
                kind[i] = REMOVED
                wp.atomic_add(excluded, 0, 1)
            else:
                wp.atomic_add(health_count, CODE_DENSITY, 1)
                wp.atomic_min(health_first, CODE_DENSITY, i)

    return check_health


def interior_flags(positions: np.ndarray, dp: float, dim: int) -> np.ndarray:
    """1 for the boundary particles inside a wall band, 0 for those on one of its faces.

    A boundary particle is interior when boundary particles sit on all 3^dim - 1 lattice sites
    around it (its Moore neighbourhood, diagonals included, within dp/4), so the front, back and
    open ends of every band are faces. Fluid whose nearest boundary particle is interior has
    entered the wall band: that is penetration. With the diagonals, the interior of a band
    beneath an inclined or curved face starts about a spacing beneath it (beneath a 45° face
    the axis neighbours alone would make interior a surface-layer site 0.7 dp deep, next to
    which fluid resting on the wall sits). Walls thinner than three layers have no interior and
    cannot be checked.
    """
    import itertools

    from scipy.spatial import cKDTree

    if len(positions) == 0:
        return np.zeros(0, np.int32)
    tree = cKDTree(positions)
    interior = np.ones(len(positions), bool)
    for offset in itertools.product((-1.0, 0.0, 1.0), repeat=dim):
        if not any(offset):
            continue
        step = np.zeros(3)
        step[:dim] = np.asarray(offset) * dp
        distance, _ = tree.query(positions + step, distance_upper_bound=0.25 * dp)
        interior &= np.isfinite(distance)
    return interior.astype(np.int32)


@wp.struct
class Nearest:
    """The nearest boundary neighbour found so far: its sorted index (-1: none) and r^2 [m^2]."""

    index: int
    r2: float


@wp.func
def nearer(acc: Nearest, unused: int, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
    """Keep j if it is nearer than the nearest so far."""
    if r2 < acc.r2:
        acc.r2 = r2
        acc.index = j
    return acc


@functools.lru_cache(maxsize=None)
def make_penetration_kernel(s: Scheme):
    """Count fluid particles whose nearest boundary particle is inside a wall band (see
    :func:`interior_flags`), every ``health_every`` steps. The search visits the walls
    themselves, not their mirror images."""
    every = s.health_every
    support2 = s.support**2
    neighbour_loop = make_neighbour_loop(s, nearer, mirror=False, own_region=False)

    @wp.kernel(module="unique", enable_backward=False)
    def check_penetration(
        step: wp.array(dtype=int),
        pos: wp.array(dtype=wp.vec3),  # float32 (sph.neighbour_loop)
        kind: wp.array(dtype=int),
        pid: wp.array(dtype=int),
        interior: wp.array(dtype=int),
        first_boundary_pid: int,
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        lo: wp.vec3,  # the grid's corner [m], float32 (sph.neighbour_loop)
        inv_cell: float,
        health_count: wp.array(dtype=int),
        health_first: wp.array(dtype=int),
        offset: int,
    ):
        i = wp.tid() + offset
        if step[0] % every != 0 or kind[i] != FLUID:
            return
        found = Nearest()
        found.index = int(-1)
        found.r2 = float(support2)
        found = neighbour_loop(i, pos[i], BOUNDARY_REGION, BOUNDARY_REGION + 1, found, int(0), pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        nearest = found.index
        if nearest >= 0:
            if interior[pid[nearest] - first_boundary_pid] != 0:
                wp.atomic_add(health_count, CODE_PENETRATION, 1)
                wp.atomic_min(health_first, CODE_PENETRATION, i)

    return check_penetration


@functools.lru_cache(maxsize=None)
def make_penetration_allowance_kernel(s: Scheme):
    """Keep the worst penetration count and excuse counts up to ``penetration_allowance``; an
    excused check forgets its first particle too, whose index the next sort makes stale."""
    allowance = s.penetration_allowance

    @wp.kernel(module="unique", enable_backward=False)
    def allow_penetration(health_count: wp.array(dtype=int), health_first: wp.array(dtype=int), worst: wp.array(dtype=int)):
        count = health_count[CODE_PENETRATION]
        worst[0] = wp.max(worst[0], count)
        if count <= allowance:
            health_count[CODE_PENETRATION] = 0
            health_first[CODE_PENETRATION] = 2147483647

    return allow_penetration


def diagnose(counts: np.ndarray, first: np.ndarray, time: float, step: int, pid, pos, rho, dt_stable: float, dt_min: float, rho0: float):
    """Turn the health counters into a :class:`HealthError` (or None when all are zero)."""
    for code in (int(CODE_NONFINITE), int(CODE_BODY_LEFT), int(CODE_CAPACITY), int(CODE_DENSITY), int(CODE_PENETRATION), int(CODE_DT_COLLAPSE), int(CODE_DT_FORCED)):
        if counts[code] == 0:
            continue
        i = int(first[code]) if first[code] < len(pid) else None
        details = f"{int(counts[code])} particle(s) affected"
        if code == int(CODE_DENSITY) and i is not None:
            details = f"{int(counts[code])} particle(s) outside the band, first has rho/rho0 = {rho[i] / rho0:.4f}"
        if code == int(CODE_DT_COLLAPSE):
            details = f"stable dt = {dt_stable:.3e} s < dt_min = {dt_min:.3e} s"
            i = None
        if code == int(CODE_DT_FORCED):
            details = f"stable dt at the run's CFL = {dt_stable:.3e} s; a forced step may reach the Courant number {FORCED_CFL_LIMIT}"
            i = None
        return HealthError(CAUSES[code], time, step, None if i is None else int(pid[i]), None if i is None else pos[i], details)
    return None
