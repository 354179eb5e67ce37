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
from sph.neighbour_loop import BOUNDARY_REGION, FLUID_REGION, contiguous_float, contiguous_vec3, make_neighbour_loop
from sph.scheme import Scheme
from sph.terms import (
    continuity,
    density_diffusion,
    hydrostatic_density_difference,
    laminar_viscosity,
    monaghan_viscosity,
    pressure_gradient,
    riemann_continuity,
    riemann_dissipation,
    xsph_velocity,
)
from sph.walls import footprint_normal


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


@wp.struct
class Rates:
    """The interaction sums of particle i: drho/dt [kg/m^3/s], dv/dt without gravity [m/s^2],
    the largest -mu_ij of the artificial viscosity or closing speed of the Riemann solver (the
    signal speed beyond c0, for the time step) [m/s] and the XSPH velocity sum [m/s]."""

    d_rho: float
    a: wp.vec3
    mu_max: float
    xs: wp.vec3


@wp.struct
class InteractionData:
    """What an interaction pair reads: the neighbours' arrays and particle i's own values
    (its kernel-gradient correction L_i and SPS stress sigma_i / rho_i, identity and zero where
    not used; ``p_i_pair`` is the p_i of its pairs' pressure term: -p_i under the tensile
    instability control, else p_i)."""

    vel: wp.array(dtype=wp.vec3)
    rho: wp.array(dtype=float)
    press: wp.array(dtype=float)
    mass: wp.array(dtype=float)
    sps_stress: wp.array(dtype=wp.mat33)
    wall_normal: wp.array(dtype=wp.vec3)
    g_diagonal: wp.array(dtype=wp.vec3)
    g_off_diagonal: wp.array(dtype=wp.vec3)
    vi: wp.vec3
    rho_i: float
    p_i: float
    p_i_pair: float
    l_i: wp.mat33
    sigma_i: wp.mat33
    is_fluid: bool
    n_i: wp.vec3
    g_i_diagonal: wp.vec3
    g_i_off_diagonal: wp.vec3


@functools.lru_cache(maxsize=None)
def make_interaction_kernel(s: Scheme):
    """Build the interaction kernel of scheme ``s``."""
    W, F = kernel_functions(s.kernel, s.dim, s.h)
    eta2 = 0.01 * s.h * s.h
    h = s.h
    gravity = wp.vec3(*s.gravity)
    use_ddt = s.ddt_delta > 0.0
    ddt_coef = 2.0 * s.ddt_delta * s.h * s.c0
    fourtakas = s.ddt_fourtakas
    rho0_over_c0sq = s.rho0 / (s.c0 * s.c0)
    laminar = s.laminar
    riemann = s.riemann
    wall_normal_riemann = s.riemann_wall_normal
    smooth_walls = s.smooth_walls
    wall_normals = s.pair_normals
    limiter = s.riemann_limiter
    wall_limiter = s.riemann_wall_limiter
    wall_limiter_tension = s.riemann_wall_limiter_tension
    footprint = s.riemann_wall_footprint
    c0 = s.c0
    rho0 = s.rho0
    weighs = any(g != 0.0 for g in s.gravity)
    # the Riemann solver's dissipation replaces the artificial viscosity when alpha is 0
    artificial = not laminar and not (riemann and s.artificial_alpha == 0.0)
    alpha_c0 = max(s.artificial_alpha, 0.0) * s.c0
    four_nu = 4.0 * s.laminar_nu
    wall_viscosity = s.wall_viscosity
    use_xsph = s.xsph > 0.0
    dbc = s.walls == "dbc"
    push_only = not dbc and s.wall_suction == "pair_floored"
    tracked = s.tracked_bodies
    kgc = s.kernel_correction
    sps = s.sps
    tensile_control = s.tensile_control
    _, _, _, image_vector, image_tensor = s.mirror
    # leapfrog: the rates of a step's end open the next step, so a slot that turns into fluid
    # in between (an inlet's buffer particle or a free slot it spawns into) must hold zero rates
    clear_idle = s.leapfrog

    @wp.func
    def interaction_pair(acc: Rates, d: InteractionData, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
        j_fluid = region == FLUID_REGION
        r = wp.sqrt(r2)
        f = F(r)
        grad_w = f * r_ij
        if wp.static(kgc):
            grad_w = d.l_i * grad_w
        wall_pair = not (d.is_fluid and j_fluid)
        n_w = wp.vec3(0.0)  # the wall's normal into the fluid, of a fluid-wall pair seen from either side
        wall_to_fluid = wp.vec3(0.0)
        facing = False  # the fluid is on the side the wall particle's normal points to
        if wp.static(wall_normals):
            if wall_pair:
                n_w = d.n_i
                wall_to_fluid = -r_ij
                if d.is_fluid:
                    n_w = image_vector(d.wall_normal[j], image)
                    wall_to_fluid = r_ij
                facing = wp.dot(n_w, wall_to_fluid) > 0.0
        grad_p = grad_w  # the kernel gradient of the pressure and continuity terms
        if wp.static(smooth_walls):  # a smooth wall: its pressure acts along its normal only
            if facing:  # (a particle whose normal faces the wall's other side pushes as a rough one)
                grad_p = wp.dot(grad_w, n_w) * n_w
        v_ij = d.vi - image_vector(contiguous_vec3(d.vel, j), image)
        m_j = contiguous_float(d.mass, j)
        rho_j = contiguous_float(d.rho, j)
        p_j = contiguous_float(d.press, j)
        if wp.static(riemann):
            jump = p_j - d.p_i  # p_j - p_i less its hydrostatic part
            if wp.static(weighs):
                jump += rho0 * wp.dot(gravity, r_ij)
            rho_ij = 0.5 * (d.rho_i + rho_j)
            acc.d_rho += riemann_continuity(d.rho_i, m_j, rho_j, v_ij, jump / (rho_ij * c0), r_ij, wp.max(r, 1.0e-6 * h), grad_p)
        else:
            acc.d_rho += continuity(m_j, v_ij, grad_p)
        if wp.static(use_ddt):
            if d.is_fluid and j_fluid:
                rho_h = float(0.0)
                if wp.static(fourtakas):
                    rho_h = hydrostatic_density_difference(rho0_over_c0sq, gravity, r_ij)
                acc.d_rho += density_diffusion(ddt_coef, d.rho_i, rho_j, rho_h, m_j, f, r2, eta2)
        p_i = d.p_i_pair
        visc = float(1.0)
        if wall_pair:  # a fluid-wall pair, seen from either side
            visc = wp.static(wall_viscosity)
            if wp.static(push_only):  # the pair pushes, never pulls (Physics.wall_suction)
                p_j = wp.max(p_i + p_j, 0.0) - p_i
        if wp.static(riemann):
            du = -wp.dot(v_ij, r_ij) / wp.max(r, 1.0e-6 * h)  # the speed at which the pair closes
            scale = visc
            eta = float(limiter)
            if wp.static(wall_normal_riemann):
                if wall_pair:  # along the wall's normal, against the fluid's image
                    fluid_past_wall = -v_ij
                    if d.is_fluid:
                        fluid_past_wall = v_ij
                    # a wall particle answers the water on its normal's side only: behind it
                    # (a thick wall's far rows, whose normals face its other side, or water in
                    # a step of the lattice below a face particle's tangent plane) du along n_w
                    # has the wrong sign, and along -n_w it holds water in the steps
                    # (posed along the normal at the fluid's footprint, water sliding along a
                    # curved wall does not close on the wall particles ahead of it)
                    du = float(0.0)
                    if facing:
                        n_f = n_w
                        if wp.static(footprint):
                            if d.is_fluid:  # the wall particle's normal and G, on its image's side
                                n_f = image_vector(footprint_normal(d.wall_normal[j], image_vector(wall_to_fluid, image), d.g_diagonal[j], d.g_off_diagonal[j]), image)
                            else:
                                n_f = footprint_normal(n_w, wall_to_fluid, d.g_i_diagonal, d.g_i_off_diagonal)
                        du = -2.0 * wp.dot(fluid_past_wall, n_f)
                    scale = 1.0
                    eta = float(wall_limiter)
                    if wp.static(wall_limiter_tension):  # where the wall's own pressure pushes, the pair's limiter
                        p_wall = d.p_i
                        if d.is_fluid:
                            p_wall = d.press[j]
                        if p_wall > 0.0:
                            eta = float(limiter)
            p_j += scale * riemann_dissipation(eta, c0, 0.5 * (d.rho_i + rho_j), du)
            acc.mu_max = wp.max(acc.mu_max, du)
        acc.a += pressure_gradient(m_j, p_i, p_j, d.rho_i, rho_j, grad_p)
        if wp.static(laminar):
            acc.a += visc * laminar_viscosity(four_nu, m_j, d.rho_i, rho_j, r_ij, v_ij, grad_w, r2, eta2)
        elif wp.static(artificial):
            rv = wp.dot(v_ij, r_ij)
            if rv < 0.0:
                mu = h * rv / (r2 + eta2)
                acc.a += visc * monaghan_viscosity(alpha_c0, m_j, d.rho_i, rho_j, mu, grad_w)
                acc.mu_max = wp.max(acc.mu_max, -mu)
        if wp.static(sps):
            if j_fluid:
                acc.a += m_j * ((d.sigma_i + image_tensor(d.sps_stress[j], image) / rho_j) * grad_w)
        if wp.static(use_xsph):
            if j_fluid:
                acc.xs += xsph_velocity(m_j, d.rho_i, rho_j, v_ij, W(r))
        return acc

    neighbour_loop = make_neighbour_loop(s, interaction_pair)

    @wp.kernel(module="unique", enable_backward=False, module_options={"fast_math": s.fast_math})
    def interaction(
        pos: wp.array(dtype=wp.vec3),  # float32 (sph.neighbour_loop)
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
        lo: wp.vec3,  # the grid's corner [m], float32 (sph.neighbour_loop)
        inv_cell: float,
        body_tracked: wp.array(dtype=int),
        drho: wp.array(dtype=float),
        acc: wp.array(dtype=wp.vec3),
        visc_rate: wp.array(dtype=float),
        xsph: wp.array(dtype=wp.vec3),
        correction: wp.array(dtype=wp.mat33),
        sps_stress: wp.array(dtype=wp.mat33),
        near_surface: wp.array(dtype=int),
        wall_normal: wp.array(dtype=wp.vec3),
        g_diagonal: wp.array(dtype=wp.vec3),
        g_off_diagonal: wp.array(dtype=wp.vec3),
        offset: int,
    ):
        i = wp.tid() + offset
        ki = kind[i]
        if ki == REMOVED or ki <= INLET_FIRST:
            if wp.static(clear_idle):
                acc[i] = wp.vec3(0.0)
                drho[i] = 0.0
                visc_rate[i] = 0.0
            return
        is_fluid = ki == FLUID
        if not is_fluid:
            needed = wp.static(dbc)
            if wp.static(tracked):
                if body_tracked[ki] != 0:
                    needed = True
            if not needed:
                return
        d = InteractionData()
        d.vel = vel
        d.rho = rho
        d.press = press
        d.mass = mass
        d.sps_stress = sps_stress
        d.wall_normal = wall_normal
        d.g_diagonal = g_diagonal
        d.g_off_diagonal = g_off_diagonal
        d.n_i = wp.vec3(0.0)
        d.g_i_diagonal = wp.vec3(0.0)
        d.g_i_off_diagonal = wp.vec3(0.0)
        if wp.static(wall_normals):
            if not is_fluid:
                d.n_i = wall_normal[i]
                if wp.static(footprint):
                    d.g_i_diagonal = g_diagonal[i]
                    d.g_i_off_diagonal = g_off_diagonal[i]
        d.vi = vel[i]
        d.rho_i = rho[i]
        d.p_i = press[i]
        d.p_i_pair = d.p_i
        if wp.static(tensile_control):  # Sun et al. (2018): p_j - p_i for p_i < 0 in the bulk
            if is_fluid and d.p_i < 0.0 and near_surface[i] == 0:
                d.p_i_pair = -d.p_i
        d.l_i = wp.identity(3, dtype=float)
        if wp.static(kgc):
            if is_fluid:
                d.l_i = correction[i]
        d.sigma_i = wp.mat33(0.0)
        if wp.static(sps):
            if is_fluid:
                d.sigma_i = sps_stress[i] / d.rho_i
        d.is_fluid = is_fluid
        sums = Rates()
        sums.d_rho = float(0.0)
        sums.a = wp.vec3(0.0)
        sums.mu_max = float(0.0)
        sums.xs = wp.vec3(0.0)
        # fluid particles sum over fluid and boundary neighbours, boundary particles over fluid ones
        end_region = FLUID_REGION + 1
        if is_fluid:
            end_region = BOUNDARY_REGION + 1
        sums = neighbour_loop(i, pos[i], FLUID_REGION, end_region, sums, d, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        drho[i] = sums.d_rho
        if is_fluid:
            acc[i] = sums.a + gravity
            visc_rate[i] = sums.mu_max
            if wp.static(use_xsph):
                xsph[i] = sums.xs
        else:
            acc[i] = sums.a
            visc_rate[i] = 0.0

    return interaction


@wp.struct
class ShepardSums:
    """The sums of the Shepard filter: sum m_j W_ij [kg/m^dim] and sum (m_j / rho_j) W_ij [-]."""

    num: float
    den: float


@wp.struct
class ShepardData:
    """What a Shepard pair reads: the neighbours' densities and masses."""

    rho: wp.array(dtype=float)
    mass: wp.array(dtype=float)


@functools.lru_cache(maxsize=None)
def make_shepard_kernel(s: Scheme):
    """(filter, apply) kernels of the Shepard density filter rho_i = sum_j m_j W_ij / sum_j (m_j / rho_j) W_ij over fluid
    neighbours and i itself, every ``shepard_every`` steps (Colagrossi & Landrini 2003, J. Comput.
    Phys. 191, 448; DualSPHysics v2). The filter writes a copy, which ``apply`` puts back, so no
    particle reads a neighbour's already filtered density."""
    W, _ = kernel_functions(s.kernel, s.dim, s.h)
    every = s.shepard_every

    @wp.func
    def shepard_pair(acc: ShepardSums, d: ShepardData, j: int, image: int, region: int, r_ij: wp.vec3, r2: float):
        w = W(wp.sqrt(r2))
        acc.num += d.mass[j] * w
        acc.den += d.mass[j] / d.rho[j] * w
        return acc

    neighbour_loop = make_neighbour_loop(s, shepard_pair)

    @wp.kernel(module="unique", enable_backward=False)
    def shepard_filter(
        step: wp.array(dtype=int),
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
        rho_out: wp.array(dtype=float),
        offset: int,
    ):
        i = wp.tid() + offset
        if step[0] % every != 0:
            return
        rho_out[i] = rho[i]
        if kind[i] != FLUID:
            return
        d = ShepardData()
        d.rho = rho
        d.mass = mass
        w0 = W(0.0)
        sums = ShepardSums()
        sums.num = mass[i] * w0
        sums.den = mass[i] / rho[i] * w0
        sums = neighbour_loop(i, pos[i], FLUID_REGION, FLUID_REGION + 1, sums, d, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        rho_out[i] = sums.num / sums.den

    @wp.kernel(module="unique", enable_backward=False)
    def apply_shepard(step: wp.array(dtype=int), rho_filtered: wp.array(dtype=float), rho: wp.array(dtype=float)):
        i = wp.tid()
        if step[0] % every == 0:
            rho[i] = rho_filtered[i]

    return shepard_filter, apply_shepard
