"""The particle-interaction kernel: density rate and acceleration of every particle.

One kernel per :class:`~sph.scheme.Scheme`, built from the pair terms of :mod:`sph.terms`; the
terms a scheme does not use are removed at code generation (``wp.static``), not tested per
particle. Fluid particles interact with all neighbours (with the kernel gradient correction of
:mod:`sph.corrections` and the SPS stress of :mod:`sph.turbulence` when the scheme asks for them); boundary particles of bodies whose load
is tracked (and, with DBC walls, every boundary particle for its density) with fluid neighbours
only. The acceleration of a boundary particle times its mass is the force the fluid exerts on
it: the pair forces are antisymmetric, so summing them over a body gives its load exactly.
"""

from __future__ import annotations

import functools

import warp as wp

from sph.eos import tait_functions
from sph.kernels import kernel_functions
from sph.kinds import FLUID, INLET_FIRST, REMOVED
from sph.scheme import Scheme, neighbour_row, n_rows
from sph.terms import (
    continuity,
    density_diffusion,
    hydrostatic_density_difference,
    laminar_viscosity,
    monaghan_viscosity,
    pressure_gradient,
    xsph_velocity,
)


@functools.lru_cache(maxsize=None)
def make_eos_kernel(s: Scheme):
    """Pressure from density through Tait's equation for fluid particles (and DBC boundaries)."""
    tait_pressure, _ = tait_functions(s.rho0, s.b, s.gamma)
    dbc = s.walls == "dbc"

    @wp.kernel(module="unique", enable_backward=False)
    def equation_of_state(rho: wp.array(dtype=float), kind: wp.array(dtype=int), press: wp.array(dtype=float)):
        i = wp.tid()
        k = kind[i]
        if k == FLUID or (wp.static(dbc) and k >= 0):
            press[i] = tait_pressure(rho[i])

    return equation_of_state


@functools.lru_cache(maxsize=None)
def make_interaction_kernel(s: Scheme):
    """Build the interaction kernel of scheme ``s``."""
    W, F = kernel_functions(s.kernel, s.dim, s.h)
    rows = n_rows(s.dim, s.cells_per_support)
    reach = s.cells_per_support
    support2 = s.support**2
    eta2 = 0.01 * s.h * s.h
    h = s.h
    gravity = wp.vec3(*s.gravity)
    use_ddt = s.ddt_delta > 0.0
    ddt_coef = 2.0 * s.ddt_delta * s.h * s.c0
    fourtakas = s.ddt_fourtakas
    rho0_over_c0sq = s.rho0 / (s.c0 * s.c0)
    laminar = s.laminar
    alpha_c0 = max(s.artificial_alpha, 0.0) * s.c0
    four_nu = 4.0 * s.laminar_nu
    wall_viscosity = s.wall_viscosity
    use_xsph = s.xsph > 0.0
    dbc = s.walls == "dbc"
    push_only = not dbc and s.wall_suction == "pair_floored"
    tracked = s.tracked_bodies
    kgc = s.kernel_correction
    sps = s.sps
    images, near, separation, image_vector, image_tensor = s.mirror

    @wp.kernel(module="unique", enable_backward=False)
    def interaction(
        pos: wp.array(dtype=wp.vec3d),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        press: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        kind: wp.array(dtype=int),
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        body_tracked: wp.array(dtype=int),
        drho: wp.array(dtype=float),
        acc: wp.array(dtype=wp.vec3),
        visc_rate: wp.array(dtype=float),
        xsph: wp.array(dtype=wp.vec3),
        correction: wp.array(dtype=wp.mat33),
        sps_stress: wp.array(dtype=wp.mat33),
        offset: int,
    ):
        i = wp.tid() + offset
        ki = kind[i]
        if ki == REMOVED or ki <= INLET_FIRST:
            return
        is_fluid = ki == FLUID
        if not is_fluid:
            needed = wp.static(dbc)
            if wp.static(tracked):
                if body_tracked[ki] != 0:
                    needed = True
            if not needed:
                return
        xi = pos[i]
        near_plane = near(xi)
        vi = vel[i]
        rho_i = rho[i]
        p_i = press[i]
        l_i = wp.identity(3, dtype=float)
        if wp.static(kgc):
            if is_fluid:
                l_i = correction[i]
        sigma_i = wp.mat33(0.0)
        if wp.static(sps):
            if is_fluid:
                sigma_i = sps_stress[i] / rho_i
        n_cells = nx * ny * nz
        cell = keys[i] % n_cells
        d_rho = float(0.0)
        a = wp.vec3(0.0)
        mu_max = float(0.0)
        xs = wp.vec3(0.0)
        # region 0: fluid neighbours (keys from n_cells); region 1: boundary neighbours (fluid only)
        n_regions = int(1)
        if is_fluid:
            n_regions = 2
        for reg in range(n_regions):
            j_fluid = reg == 0
            for row in range(rows):
                start, end = neighbour_row(cell, row, reach, n_cells * (1 - reg), nx, ny, nz, cell_start)
                for j in range(start, end):
                    for image in range(wp.static(images)):
                        r_ij = separation(xi, pos[j], image, j == i, near_plane)
                        r2 = wp.dot(r_ij, r_ij)
                        if r2 >= support2:
                            continue
                        r = wp.sqrt(r2)
                        f = F(r)
                        grad_w = f * r_ij
                        if wp.static(kgc):
                            grad_w = l_i * grad_w
                        v_ij = vi - image_vector(vel[j], image)
                        m_j = mass[j]
                        rho_j = rho[j]
                        d_rho += continuity(m_j, v_ij, grad_w)
                        if wp.static(use_ddt):
                            if is_fluid and j_fluid:
                                rho_h = float(0.0)
                                if wp.static(fourtakas):
                                    rho_h = hydrostatic_density_difference(rho0_over_c0sq, gravity, r_ij)
                                d_rho += density_diffusion(ddt_coef, rho_i, rho_j, rho_h, m_j, f, r2, eta2)
                        p_j = press[j]
                        visc = float(1.0)
                        if not (is_fluid and j_fluid):  # a fluid-wall pair, seen from either side
                            visc = wp.static(wall_viscosity)
                            if wp.static(push_only):  # the pair pushes, never pulls (Physics.wall_suction)
                                p_j = wp.max(p_i + p_j, 0.0) - p_i
                        a += pressure_gradient(m_j, p_i, p_j, rho_i, rho_j, grad_w)
                        if wp.static(laminar):
                            a += visc * laminar_viscosity(four_nu, m_j, rho_i, rho_j, r_ij, v_ij, grad_w, r2, eta2)
                        else:
                            rv = wp.dot(v_ij, r_ij)
                            if rv < 0.0:
                                mu = h * rv / (r2 + eta2)
                                a += visc * monaghan_viscosity(alpha_c0, m_j, rho_i, rho_j, mu, grad_w)
                                mu_max = wp.max(mu_max, -mu)
                        if wp.static(sps):
                            if j_fluid:
                                a += m_j * ((sigma_i + image_tensor(sps_stress[j], image) / rho_j) * grad_w)
                        if wp.static(use_xsph):
                            if j_fluid:
                                xs += xsph_velocity(m_j, rho_i, rho_j, v_ij, W(r))
        drho[i] = d_rho
        if is_fluid:
            acc[i] = a + gravity
            visc_rate[i] = mu_max
            if wp.static(use_xsph):
                xsph[i] = xs
        else:
            acc[i] = a
            visc_rate[i] = 0.0

    return interaction


@functools.lru_cache(maxsize=None)
def make_shepard_kernel(s: Scheme):
    """(filter, apply) kernels of the Shepard density filter rho_i = sum_j m_j W_ij / sum_j (m_j / rho_j) W_ij over fluid
    neighbours and i itself, every ``shepard_every`` steps (Colagrossi & Landrini 2003, J. Comput.
    Phys. 191, 448; DualSPHysics v2). The filter writes a copy, which ``apply`` puts back, so no
    particle reads a neighbour's already filtered density."""
    W, _ = kernel_functions(s.kernel, s.dim, s.h)
    rows = n_rows(s.dim, s.cells_per_support)
    reach = s.cells_per_support
    support2 = s.support**2
    every = s.shepard_every
    images, near, separation, _, _ = s.mirror

    @wp.kernel(module="unique", enable_backward=False)
    def shepard_filter(
        step: wp.array(dtype=int),
        pos: wp.array(dtype=wp.vec3d),
        rho: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        kind: wp.array(dtype=int),
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        rho_out: wp.array(dtype=float),
        offset: int,
    ):
        i = wp.tid() + offset
        if step[0] % every != 0:
            return
        rho_out[i] = rho[i]
        if kind[i] != FLUID:
            return
        xi = pos[i]
        near_plane = near(xi)
        w0 = W(0.0)
        num = mass[i] * w0
        den = mass[i] / rho[i] * w0
        n_cells = nx * ny * nz
        for row in range(rows):
            start, end = neighbour_row(keys[i] % n_cells, row, reach, n_cells, nx, ny, nz, cell_start)
            for j in range(start, end):
                for image in range(wp.static(images)):
                    r_ij = separation(xi, pos[j], image, j == i, near_plane)
                    r2 = wp.dot(r_ij, r_ij)
                    if r2 < support2:
                        w = W(wp.sqrt(r2))
                        num += mass[j] * w
                        den += mass[j] / rho[j] * w
        rho_out[i] = num / den

    @wp.kernel(module="unique", enable_backward=False)
    def apply_shepard(step: wp.array(dtype=int), rho_filtered: wp.array(dtype=float), rho: wp.array(dtype=float)):
        i = wp.tid()
        if step[0] % every == 0:
            rho[i] = rho_filtered[i]

    return shepard_filter, apply_shepard
