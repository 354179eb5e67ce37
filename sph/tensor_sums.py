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
from sph.scheme import Scheme, neighbour_row, n_rows


@functools.lru_cache(maxsize=None)
def make_tensor_sum_kernel(s: Scheme, pair, finish):
    """Kernel storing ``finish(sum_j pair(r_ij, v_j - v_i, V_j, grad_i W_ij))`` [mat33] per fluid particle.

    ``pair`` and ``finish`` are Warp functions; in 2D ``finish`` receives the sum with its z row
    and column zero.
    """
    _, F = kernel_functions(s.kernel, s.dim, s.h)
    rows = n_rows(s.dim, s.cells_per_support)
    reach = s.cells_per_support
    support2 = s.support**2
    images, near, separation, image_vector, _ = s.mirror

    @wp.kernel(module="unique", enable_backward=False)
    def tensor_sum(
        pos: wp.array(dtype=wp.vec3d),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        kind: wp.array(dtype=int),
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        out: wp.array(dtype=wp.mat33),
        offset: int,
    ):
        i = wp.tid() + offset
        if kind[i] != FLUID:
            return
        xi = pos[i]
        near_plane = near(xi)
        vi = vel[i]
        n_cells = nx * ny * nz
        cell = keys[i] % n_cells
        m = wp.mat33(0.0)
        for reg in range(2):
            for row in range(rows):
                start, end = neighbour_row(cell, row, reach, n_cells * (1 - reg), nx, ny, nz, cell_start)
                for j in range(start, end):
                    for image in range(wp.static(images)):
                        r_ij = separation(xi, pos[j], image, j == i, near_plane)
                        r2 = wp.dot(r_ij, r_ij)
                        if r2 < support2:
                            m += pair(r_ij, image_vector(vel[j], image) - vi, mass[j] / rho[j], F(wp.sqrt(r2)) * r_ij)
        out[i] = finish(m)

    return tensor_sum
