"""Pairwise terms of the weakly-compressible SPH equations, one Warp function each.

Notation: particle i and neighbour j, r_ij = x_i - x_j, v_ij = v_i - v_j,
grad_w = grad_i W_ij = F(r) r_ij (see :mod:`sph.kernels`), eta^2 = 0.01 h^2.
Each function returns the contribution of one neighbour to d(rho_i)/dt [kg/(m^3 s)] or to
dv_i/dt [m/s^2].
"""

from __future__ import annotations

import warp as wp


@wp.func
def continuity(m_j: float, v_ij: wp.vec3, grad_w: wp.vec3):
    """d rho_i/dt += m_j v_ij . grad_i W_ij (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, 543)."""
    return m_j * wp.dot(v_ij, grad_w)


@wp.func
def hydrostatic_density_difference(rho0_over_c0sq: float, gravity: wp.vec3, r_ij: wp.vec3):
    """rho^H_j - rho^H_i = rho0 g . (x_j - x_i) / c0^2 [kg/m^3].

    First-order form of Fourtakas et al. (2019), eq. 12, rho0 ((1 + rho0 g.r_ji / B)^(1/gamma) - 1):
    over a kernel support the neglected second-order term is below 1e-5 of the first.
    """
    return -rho0_over_c0sq * wp.dot(gravity, r_ij)


@wp.func
def density_diffusion(coef: float, rho_i: float, rho_j: float, rho_h_ji: float, m_j: float, f: float, r2: float, eta2: float):
    """delta-SPH term d rho_i/dt += 2 delta h c0 (rho_j - rho_i - rho^H_ji) r_ji.grad_i W_ij / (r^2 + eta^2) V_j.

    ``coef`` = 2 delta h c0 [m^2/s]; r_ji.grad_i W_ij = -F(r) r^2. With rho^H_ji = 0 this is
    Molteni & Colagrossi (2009), Comput. Phys. Commun. 180, 861, eq. 8; with the hydrostatic
    difference it is Fourtakas et al. (2019), Comput. Fluids 190, 346.
    """
    return coef * (rho_j - rho_i - rho_h_ji) * (-f) * r2 / (r2 + eta2) * m_j / rho_j


@wp.func
def pressure_gradient(m_j: float, p_i: float, p_j: float, rho_i: float, rho_j: float, grad_w: wp.vec3):
    """dv_i/dt += -m_j (p_i + p_j) / (rho_i rho_j) grad_i W_ij (the symmetric form of DualSPHysics,
    Crespo et al. 2015, Comput. Phys. Commun. 187, 204, eq. 4); the pair force is antisymmetric."""
    return -m_j * (p_i + p_j) / (rho_i * rho_j) * grad_w


@wp.func
def monaghan_viscosity(alpha_c0: float, m_j: float, rho_i: float, rho_j: float, mu: float, grad_w: wp.vec3):
    """dv_i/dt += -m_j Pi_ij grad_i W_ij with Pi_ij = -alpha c0 mu_ij / rho_ij for approaching pairs.

    mu_ij = h v_ij.r_ij / (r^2 + eta^2) (negative when approaching, zero otherwise); rho_ij is the
    mean density. Monaghan (1992), eq. 4.2, with the speed of sound c0 as in DualSPHysics.
    """
    pi_ij = -alpha_c0 * mu / (0.5 * (rho_i + rho_j))
    return -m_j * pi_ij * grad_w


@wp.func
def laminar_viscosity(four_nu: float, m_j: float, rho_i: float, rho_j: float, r_ij: wp.vec3, v_ij: wp.vec3, grad_w: wp.vec3, r2: float, eta2: float):
    """dv_i/dt += 4 nu m_j (r_ij . grad_i W_ij) / ((rho_i + rho_j)(r^2 + eta^2)) v_ij.

    Lo & Shao (2002), Appl. Ocean Res. 24, 275, eq. 9 (Morris et al. 1997 form), ``four_nu`` = 4 nu.
    """
    return four_nu * m_j * wp.dot(r_ij, grad_w) / ((rho_i + rho_j) * (r2 + eta2)) * v_ij


@wp.func
def xsph_velocity(m_j: float, rho_i: float, rho_j: float, v_ij: wp.vec3, w: float):
    """XSPH smoothing velocity sum_j m_j / rho_ij (v_j - v_i) W_ij (Monaghan 1989, J. Comput. Phys. 82, 1);
    multiplied by epsilon and added to the position update."""
    return -m_j / (0.5 * (rho_i + rho_j)) * w * v_ij


@wp.func
def riemann_dissipation(limiter: float, c0: float, rho_ij: float, du: float):
    """2 P* - (p_i + p_j) = beta rho_ij du [Pa], the dissipative part of the interface pressure of
    :class:`sph.settings.RiemannSolver` (Zhang, Hu & Adams 2017, J. Comput. Phys. 335, 605): du [m/s] is the speed at which the pair closes, rho_ij the mean density and
    beta = min(limiter max(du, 0), c0)."""
    beta = wp.min(limiter * wp.max(du, 0.0), c0)
    return beta * rho_ij * du


@wp.func
def riemann_continuity(rho_i: float, m_j: float, rho_j: float, v_ij: wp.vec3, jump_over_rho_c: float, r_ij: wp.vec3, r: float, grad_w: wp.vec3):
    """d rho_i/dt += 2 rho_i (m_j / rho_j) (v_i - v*) . grad_i W_ij with the interface velocity
    v* = (v_i + v_j) / 2 + (p_j - p_i) / (2 rho_ij c0) e_ij of the acoustic Riemann solver (Zhang,
    Hu & Adams 2017); ``jump_over_rho_c`` = (p_j - p_i) / (rho_ij c0) [m/s] and
    e_ij = r_ij / r."""
    return rho_i * m_j / rho_j * wp.dot(v_ij - (jump_over_rho_c / r) * r_ij, grad_w)
