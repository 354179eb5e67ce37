"""Per-fluid-particle tensor sums over all neighbours, the pre-passes of the interaction.

Both the kernel gradient correction (:mod:`sph.corrections`) and the SPS stress
(:mod:`sph.turbulence`) need, for each fluid particle i, a sum over its fluid and boundary
neighbours j of a 3 x 3 tensor built from r_ij, v_j - v_i, V_j = m_j / rho_j and grad_i W_ij,
followed by a local closing step. One kernel factory serves both.
"""

from __future__ import annotations

import functools

import warp as wp

from sph.kernels import kernel_functions
from sph.kinds import FLUID
from sph.neighbour_loop import BOUNDARY_REGION, FLUID_REGION, make_neighbour_loop
from sph.scheme import Scheme


@wp.struct
class TensorSumData:
    """What a tensor-sum pair reads: the neighbours' arrays and particle i's velocity."""

    vel: wp.array(dtype=wp.vec3)
    rho: wp.array(dtype=float)
    mass: wp.array(dtype=float)
    vi: wp.vec3


@functools.lru_cache(maxsize=None)
def make_tensor_sum_kernel(s: Scheme, pair, finish):
    """Kernel storing ``finish(sum_j pair(r_ij, v_j - v_i, V_j, grad_i W_ij))`` [mat33] per fluid particle.

    ``pair`` and ``finish`` are Warp functions; in 2D ``finish`` receives the sum with its z row
    and column zero.
    """
    _, F = kernel_functions(s.kernel, s.dim, s.h)
    _, _, _, image_vector, _ = s.mirror

    @wp.func
    def tensor_pair(m: wp.mat33, d: TensorSumData, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
        return m + pair(r_ij, image_vector(d.vel[j], image) - d.vi, d.mass[j] / d.rho[j], F(wp.sqrt(r2)) * r_ij)

    neighbour_loop = make_neighbour_loop(s, tensor_pair)

    @wp.kernel(module="unique", enable_backward=False)
    def tensor_sum(
        pos: wp.array(dtype=wp.vec3),  # float32 (sph.neighbour_loop)
        vel: wp.array(dtype=wp.vec3),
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
        out: wp.array(dtype=wp.mat33),
        offset: int,
    ):
        i = wp.tid() + offset
        if kind[i] != FLUID:
            return
        d = TensorSumData()
        d.vel = vel
        d.rho = rho
        d.mass = mass
        d.vi = vel[i]
        m = neighbour_loop(i, pos[i], FLUID_REGION, BOUNDARY_REGION + 1, wp.mat33(0.0), d, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        out[i] = finish(m)

    return tensor_sum
