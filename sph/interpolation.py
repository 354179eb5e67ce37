r"""The fluid's velocity, density and pressure interpolated at arbitrary points, on the device.

A point :math:`x` sums over the fluid particles :math:`j` within its kernel support (and their
mirror images at a plane of symmetry), with the particle volumes :math:`V_j = m_j / \rho_j`:

* the **Shepard sum** :math:`S(x) = \sum_j V_j W(x - x_j)`, the completeness of the support
  (1 inside the fluid, about 0.5 on a free surface, 0 in air: Shepard 1968);
* each field :math:`f` (the three velocity components, the density and the pressure
  :math:`p_j = p(\rho_j)` of the equation of state) by the first-order (linear) moving least
  squares fit :math:`f_j \approx a + b \cdot (x_j - x)/h` with the weights :math:`V_j W(x - x_j)`:

  .. math:: M = \sum_j V_j W_j\, u_j u_j^T, \qquad u_j = (1, (x_j - x)/h), \qquad
            f(x) = a = e_0^T M^{-1} \sum_j V_j W_j\, u_j f_j,

  exact for a linear field whatever the particle arrangement, also where the support is cut by
  a free surface or a wall (Liu & Liu 2006, Appl. Numer. Math. 56, 19; the first-order
  interpolation DualSPHysics 5.4 fills its variable-resolution buffers with). Where M is
  ill-conditioned — :math:`\det M / S^{d+1}` (the spread of the neighbours about x, whatever
  their number) below :data:`MIN_MOMENT_DETERMINANT` of its value in a full support: neighbours
  on a line, a spray of a few particles — the value is the Shepard mean
  :math:`\sum_j V_j W_j f_j / S`, exact for constants.

This is the device twin of :func:`analysis.probes.interpolate` (which reads saved fields on the
host): the same fit, run on the solver's sorted arrays at the current step, so that a running
simulation can be probed — or another particle set's buffer filled — without copying the
particles off the device.

References
----------
D. Shepard (1968). A two-dimensional interpolation function for irregularly-spaced data.
Proc. 23rd ACM National Conference, 517-524.
M. B. Liu, G. R. Liu (2006). Restoring particle consistency in smoothed particle hydrodynamics.
Appl. Numer. Math. 56, 19-36.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
import warp as wp

from sph.eos import tait_functions
from sph.kernels import kernel_functions
from sph.kinds import FLUID
from sph.neighbour_loop import BOUNDARY_REGION, FLUID_REGION, make_point_loop, point_cell
from sph.scheme import Scheme

wp.set_module_options({"enable_backward": False})

MIN_MOMENT_DETERMINANT = 0.01
"""Fraction of the full-support value of det M / S^(d+1) below which the linear fit gives way to
the Shepard mean [-]. On the 2D lattice at h = 1.73 dp a support cut in half by a free surface
keeps 0.28 of it, a quarter support (a corner) 0.077, the support of a point 0.5 dp outside the
surface 0.063; neighbours on a line keep 0."""


class PointValues(NamedTuple):
    """What the points read (host arrays).

    Attributes
    ----------
    velocity : numpy.ndarray (n, 3)
        [m/s]; NaN where the point is empty.
    density : numpy.ndarray (n,)
        [kg/m^3]; NaN where empty.
    pressure : numpy.ndarray (n,)
        [Pa]; NaN where empty.
    shepard : numpy.ndarray (n,)
        Shepard sum S [-].
    linear : numpy.ndarray (n,) of bool
        The value is the linear fit (False: the Shepard mean, the moment matrix being
        ill-conditioned).
    """

    velocity: np.ndarray
    density: np.ndarray
    pressure: np.ndarray
    shepard: np.ndarray
    linear: np.ndarray


@wp.struct
class FitSums:
    """The sums of one point: the moment matrix M, the walls' Shepard sum sum_w V_w W_w, and
    M's right-hand sides for the velocity components, the density and the pressure
    (sum V_j W_j u_j f_j, u_j = (1, (x_j - x)/h))."""

    moment: wp.mat44
    walls: float
    vx: wp.vec4
    vy: wp.vec4
    vz: wp.vec4
    rho: wp.vec4
    p: wp.vec4


@wp.struct
class FitData:
    """What a fit pair reads: the particles' kinds, velocities, densities and masses."""

    kind: wp.array(dtype=int)
    vel: wp.array(dtype=wp.vec3)
    rho: wp.array(dtype=float)
    mass: wp.array(dtype=float)


def full_support_determinant(kernel: str, dim: int, h_over_dp: float) -> float:
    """det M / S^(d+1) of a point in a full support of the lattice of spacing dp = h / h_over_dp
    (the reference of :data:`MIN_MOMENT_DETERMINANT`) [-]; in 2D the z row and column are identity."""
    W, _ = _host_kernel(kernel, dim)
    n = int(np.ceil(2.0 * h_over_dp)) + 1
    g = (np.arange(-n, n + 1) + 0.5) / h_over_dp  # lattice offsets from the point, in units of h
    grids = np.meshgrid(*([g] * dim), indexing="ij")
    u = np.stack([grid.ravel() for grid in grids], axis=1)
    w = W(np.linalg.norm(u, axis=1)) / h_over_dp**dim
    full = np.concatenate([np.ones((len(u), 1)), u, np.zeros((len(u), 3 - dim))], axis=1)
    m = (full * w[:, None]).T @ full
    for k in range(dim + 1, 4):
        m[k, k] = 1.0
    return float(np.linalg.det(m) / m[0, 0] ** (dim + 1))


def _host_kernel(kernel: str, dim: int):
    """The kernel W(q) for h = 1 as a NumPy function (for :func:`full_support_determinant`)."""
    from sph.kernels import normalisation

    a = normalisation(kernel, dim)
    if kernel == "wendland":
        return (lambda q: np.where(q < 2.0, a * (1.0 - 0.5 * q) ** 4 * (2.0 * q + 1.0), 0.0)), None
    return (lambda q: np.where(q < 1.0, a * (1.0 - 1.5 * q**2 + 0.75 * q**3), np.where(q < 2.0, 0.25 * a * (2.0 - q) ** 3, 0.0))), None


@wp.struct
class Fit:
    """The interpolated state at a point: velocity [m/s], density [kg/m^3], pressure [Pa], the
    fluid's Shepard sum S [-], the walls' sum over their particles V_w W_w [-] (S plus it is
    the support that fluid or wall fills) and whether the linear fit was used (else the
    Shepard mean)."""

    vel: wp.vec3
    rho: float
    p: float
    shepard: float
    walls: float
    linear: bool


@wp.struct
class Grid:
    """The arrays and grid of the particle set a point is interpolated from."""

    pos: wp.array(dtype=wp.vec3)  # float32 (sph.neighbour_loop)
    kind: wp.array(dtype=int)
    vel: wp.array(dtype=wp.vec3)
    rho: wp.array(dtype=float)
    mass: wp.array(dtype=float)
    cell_start: wp.array(dtype=int)
    lo: wp.vec3
    inv_cell: float
    nx: int
    ny: int
    nz: int


def grid_of(solver) -> Grid:
    """The :class:`Grid` of a solver's particle set (its arrays as sorted at the last step)."""
    g = Grid()
    g.pos = solver.pos_loop
    g.kind = solver.kind
    g.vel = solver.vel
    g.rho = solver.rho
    g.mass = solver.mass
    g.cell_start = solver.cells.cell_start
    g.lo = wp.vec3(*solver.grid.lo)
    g.inv_cell = 1.0 / solver.grid.cell
    g.nx, g.ny, g.nz = solver.grid.dims
    return g


@functools.lru_cache(maxsize=None)
def make_fit(s: Scheme):
    """``fit(x, grid, min_linear) -> Fit``: the fluid of a particle set of scheme ``s``
    interpolated at x [m]; where the support that its fluid and walls fill (S plus the walls'
    sum) is below ``min_linear`` [-] the value is the Shepard mean whatever the moment matrix
    (a linear fit from a small part of a support extrapolates)."""
    W, _ = kernel_functions(s.kernel, s.dim, s.h)
    tait_pressure, _ = tait_functions(s.rho0, s.b, s.gamma)
    _, _, _, image_vector, _ = s.mirror
    inv_h = 1.0 / s.h
    two_d = s.dim == 2
    min_spread = MIN_MOMENT_DETERMINANT * full_support_determinant(s.kernel, s.dim, s.h / s.dp)
    powers = s.dim + 1

    @wp.func
    def fit_pair(acc: FitSums, d: FitData, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
        if region == BOUNDARY_REGION:
            acc.walls += d.mass[j] / d.rho[j] * W(wp.sqrt(r2))
            return acc
        if d.kind[j] != FLUID:
            return acc
        rho_j = d.rho[j]
        w = d.mass[j] / rho_j * W(wp.sqrt(r2))
        u = wp.vec4(1.0, -r_ij[0] * inv_h, -r_ij[1] * inv_h, -r_ij[2] * inv_h)
        wu = w * u
        v = image_vector(d.vel[j], image)
        acc.moment += wp.outer(wu, u)
        acc.vx += wu * v[0]
        acc.vy += wu * v[1]
        acc.vz += wu * v[2]
        acc.rho += wu * rho_j
        acc.p += wu * tait_pressure(rho_j)
        return acc

    loop = make_point_loop(s, fit_pair)

    @wp.func
    def fit(x: wp.vec3, g: Grid, min_linear: float):
        d = FitData()
        d.kind = g.kind
        d.vel = g.vel
        d.rho = g.rho
        d.mass = g.mass
        acc = FitSums()
        acc.moment = wp.mat44(0.0)
        acc.walls = float(0.0)
        acc.vx = wp.vec4(0.0)
        acc.vy = wp.vec4(0.0)
        acc.vz = wp.vec4(0.0)
        acc.rho = wp.vec4(0.0)
        acc.p = wp.vec4(0.0)
        cell = point_cell(x, g.lo, g.inv_cell, g.nx, g.ny, g.nz)
        acc = loop(-1, x, cell, FLUID_REGION, BOUNDARY_REGION + 1, acc, d, g.pos, g.cell_start, g.nx, g.ny, g.nz, g.lo, g.inv_cell)
        m = acc.moment
        out = Fit()
        out.shepard = m[0, 0]
        out.walls = acc.walls
        if wp.static(two_d):
            m[3, 3] = 1.0
        e = wp.vec4(0.0)  # the weights of the right-hand sides: row 0 of M^-1, or the Shepard mean's
        out.linear = False
        if out.shepard > 0.0 and out.shepard + out.walls >= min_linear and wp.determinant(m) > min_spread * wp.pow(out.shepard, float(powers)):
            e = wp.inverse(m)[0]
            out.linear = True
        elif out.shepard > 0.0:
            e = wp.vec4(1.0 / out.shepard, 0.0, 0.0, 0.0)
        out.vel = wp.vec3(wp.dot(e, acc.vx), wp.dot(e, acc.vy), wp.dot(e, acc.vz))
        out.rho = wp.dot(e, acc.rho)
        out.p = wp.dot(e, acc.p)
        return out

    return fit


@functools.lru_cache(maxsize=None)
def make_interpolation_kernel(s: Scheme):
    """The kernel that interpolates the fluid of scheme ``s`` at a set of points."""
    fit = make_fit(s)

    @wp.kernel(module="unique", enable_backward=False)
    def interpolate(
        points: wp.array(dtype=wp.vec3d),
        g: Grid,
        vel_out: wp.array(dtype=wp.vec3),
        rho_out: wp.array(dtype=float),
        p_out: wp.array(dtype=float),
        shepard_out: wp.array(dtype=float),
        linear_out: wp.array(dtype=int),
        offset: int,
    ):
        k = wp.tid() + offset
        r = fit(wp.vec3(points[k]), g, 0.0)
        vel_out[k] = r.vel
        rho_out[k] = r.rho
        p_out[k] = r.p
        shepard_out[k] = r.shepard
        linear_out[k] = int(r.linear)

    return interpolate
