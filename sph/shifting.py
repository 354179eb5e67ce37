"""Particle shifting with free-surface detection, the PST of delta-plus-SPH.

Sun, Colagrossi, Marrone & Zhang (2017), Comput. Methods Appl. Mech. Eng. 315, 25-49. After
each step every fluid particle i moves by

    dr_i = -CFL Ma (2h)^2 sum_j [1 + R (W_ij / W(dp))^n] grad_i W_ij V_j,

the Fickian shift of Lind et al. (2012), J. Comput. Phys. 231, 1499, with the tensile term of
Monaghan (2000) (R = 0.2, n = 4) that keeps pairs from clumping; Ma = U_max / c0 and CFL the
Courant number make it a fraction of what a particle travels in a step. On a regular lattice the
sum vanishes: the shift only undoes disorder. Where the kernel support is truncated the sum
would push particles out through the free surface, so the surface is found first
(Marrone, Colagrossi, Le Touzé & Graziani 2010, J. Comput. Phys. 229, 3652): lambda_i, the smallest
eigenvalue of the moment matrix M_i = sum_j V_j r_ji (x) grad_i W_ij (1 in the bulk, about 0.5
on a plane surface, near 0 for a droplet), and the surface normal n_i along -<grad lambda>_i,
the corrected gradient sum_j (lambda_j - lambda_i) M_i^-1 grad_i W_ij V_j. Then

    lambda_i < 0.4:                      dr_i = 0 (a splash or droplet: no shift),
    lambda_j <= 0.75 for j = i or a
    fluid neighbour within 2h:           dr_i = (I - n_i n_i) dr_i (the surface and the layer
                                         under it: tangential only),
    otherwise:                           dr_i as above (the bulk),

with the paper's thresholds. The layer under the surface must be held too: its raw shift
points out through the truncated support above it, and shifted fully it would crowd into the
surface row (measured: a hydrostatic tank's pressure 9 % of rho g H off without it). Wall
particles count in both sums as neighbours of full volume, so particles are shifted away from
walls as from each other, not into them. The fields are not corrected for the shift (as in the
paper: the shift is O(dp Ma) a step).

With :attr:`sph.Physics.tensile_control` the move also marks each fluid particle on or under the
free surface (a splash, or lambda <= 0.75 within its support: where the shift is held to the
surface), the region where the tensile instability control of :mod:`sph.interaction` is off.

Three kernels: the sums (M_i^-1, lambda_i and the raw shift), the normal and the displacement
(written over the raw shift), then the move.
"""

from __future__ import annotations

import functools

import warp as wp

from sph.kernels import kernel_functions
from sph.kinds import FLUID
from sph.neighbour_loop import BOUNDARY_REGION, FLUID_REGION, make_neighbour_loop
from sph.scheme import Scheme


@wp.struct
class ShiftSums:
    """Sums of the first pass over particle i's neighbours: the moment matrix
    sum_j V_j r_ji (x) grad_i W_ij [-] and the raw shift sum sum_j [1 + R (W_ij/W(dp))^n] grad_i W_ij V_j [1/m]."""

    moment: wp.mat33
    shift: wp.vec3


@wp.struct
class ShiftData:
    """What a shifting pair reads: the neighbours' densities and masses (their volumes), and
    for the second pass their lambda and particle i's lambda and inverse moment matrix."""

    rho: wp.array(dtype=float)
    mass: wp.array(dtype=float)
    lam: wp.array(dtype=float)
    lam_i: float
    m_inv_i: wp.mat33


@wp.struct
class NormalSums:
    """Sums of the second pass over particle i's fluid neighbours: the corrected gradient of
    lambda [1/m] and the smallest lambda among them [-]."""

    grad_lam: wp.vec3
    lam_min: float


@functools.lru_cache(maxsize=None)
def make_shifting_kernels(s: Scheme):
    """(sums, displacement, move) kernels of the particle shifting of scheme ``s`` (see the module
    docstring)."""
    W, F = kernel_functions(s.kernel, s.dim, s.h)
    w_dp = W(s.dp)  # Python float at code generation: the kernel value one spacing apart
    tensile = s.shift_tensile
    exponent = float(s.shift_exponent)
    coefficient = s.shift_coefficient
    surface, bulk = s.shift_surface, s.shift_bulk
    marks = s.tensile_control
    two_d = s.dim == 2

    @wp.func
    def sums_pair(acc: ShiftSums, d: ShiftData, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
        r = wp.sqrt(r2)
        volume = d.mass[j] / d.rho[j]
        grad_w = F(r) * r_ij
        acc.moment += volume * wp.outer(-r_ij, grad_w)
        acc.shift += (1.0 + tensile * wp.pow(W(r) / w_dp, exponent)) * volume * grad_w
        return acc

    @wp.func
    def normal_pair(acc: NormalSums, d: ShiftData, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
        volume = d.mass[j] / d.rho[j]
        acc.grad_lam += (d.lam[j] - d.lam_i) * volume * (d.m_inv_i * (F(wp.sqrt(r2)) * r_ij))
        acc.lam_min = wp.min(acc.lam_min, d.lam[j])
        return acc

    sums_loop = make_neighbour_loop(s, sums_pair)
    normal_loop = make_neighbour_loop(s, normal_pair)

    @wp.kernel(module="unique", enable_backward=False)
    def shifting_sums(
        pos: wp.array(dtype=wp.vec3),  # float32 (sph.neighbour_loop)
        rho: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        kind: wp.array(dtype=int),
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        lo: wp.vec3,  # the grid's corner [m], float32 (sph.neighbour_loop)
        inv_cell: float,
        lam: wp.array(dtype=float),
        m_inv: wp.array(dtype=wp.mat33),
        shift: wp.array(dtype=wp.vec3),
        offset: int,
    ):
        i = wp.tid() + offset
        if kind[i] != FLUID:
            return
        d = ShiftData()
        d.rho = rho
        d.mass = mass
        acc = ShiftSums()
        acc.moment = wp.mat33(0.0)
        acc.shift = wp.vec3(0.0)
        acc = sums_loop(i, pos[i], FLUID_REGION, BOUNDARY_REGION + 1, acc, d, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        m = acc.moment
        if wp.static(two_d):
            m[2, 2] = 1.0
        sym = 0.5 * (m + wp.transpose(m))
        q = wp.mat33()
        e = wp.vec3()
        wp.eig3(sym, q, e)
        lam[i] = wp.min(wp.min(e[0], e[1]), e[2])
        inv = wp.identity(3, dtype=float)
        if wp.abs(wp.determinant(m)) > 0.1:
            inv = wp.inverse(m)
        m_inv[i] = inv
        shift[i] = acc.shift

    @wp.kernel(module="unique", enable_backward=False)
    def shifting_displacement(
        pos: wp.array(dtype=wp.vec3),  # float32 (sph.neighbour_loop)
        rho: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        kind: wp.array(dtype=int),
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        lo: wp.vec3,  # the grid's corner [m], float32 (sph.neighbour_loop)
        inv_cell: float,
        lam: wp.array(dtype=float),
        m_inv: wp.array(dtype=wp.mat33),
        shift: wp.array(dtype=wp.vec3),
        near_surface: wp.array(dtype=int),
        offset: int,
    ):
        i = wp.tid() + offset
        if kind[i] != FLUID:
            return
        lam_i = lam[i]
        dr = wp.vec3(0.0)
        on_surface = int(1)
        if lam_i >= surface:
            dr = -coefficient * shift[i]
            d = ShiftData()
            d.rho = rho
            d.mass = mass
            d.lam = lam
            d.lam_i = lam_i
            d.m_inv_i = m_inv[i]
            acc = NormalSums()
            acc.grad_lam = wp.vec3(0.0)
            acc.lam_min = lam_i
            acc = normal_loop(i, pos[i], FLUID_REGION, FLUID_REGION + 1, acc, d, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
            # on the surface or within a support of it: along the surface only
            if acc.lam_min <= bulk and wp.length(acc.grad_lam) > 0.0:
                n = wp.normalize(acc.grad_lam)
                dr = dr - wp.dot(dr, n) * n
            if acc.lam_min > bulk:
                on_surface = 0
        shift[i] = dr  # particle i's own raw sum, read above: no other particle reads it
        if wp.static(marks):
            near_surface[i] = on_surface

    return shifting_sums, shifting_displacement, apply_shift


@wp.kernel(enable_backward=False)
def apply_shift(kind: wp.array(dtype=int), displacement: wp.array(dtype=wp.vec3), pos: wp.array(dtype=wp.vec3d)):
    """x_i += dr_i for fluid particles, once every displacement is known (no particle's shift
    reads a shifted neighbour)."""
    i = wp.tid()
    if kind[i] == FLUID:
        pos[i] = pos[i] + wp.vec3d(displacement[i])
