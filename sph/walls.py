"""Wall boundary conditions.

``adami``: the generalised wall condition of Adami, Hu & Adams (2012), J. Comput. Phys. 231,
7057, eq. 27. Each wall particle w takes the pressure extrapolated from its fluid neighbours f,

    p_w = ( sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ) / sum_f W_wf,

with r_wf = x_w - x_f and a_w the wall's acceleration (so moving walls feel the right inertial
pressure), its density from the inverse equation of state, rho_w = rho0 (1 + p_w / B)^(1/gamma),
and its mass m_w = rho_w V_w. The fluid then sees a wall whose pressure balances the flow, which
removes both the repulsion of DBC at a distance and the penetration it allows under impact.
A wall particle with no fluid neighbour keeps p = 0, rho = rho0. With
:attr:`sph.Physics.wall_suction` other than ``"allowed"``, p_w = max(p_w, 0): the wall pushes
the water but never pulls it.

With :attr:`sph.Physics.wall_curvature` the extrapolation also carries the acceleration that a
curved wall imposes on water sliding along it. Water at a wall keeps u . n = 0 (n the wall's
normal field, u the velocity relative to the wall), so along its path D(u . n)/Dt = 0 and its
acceleration normal to the wall is a . n = -u_t^T (grad n) u_t, with u_t the tangential part of
u: V^2 / R towards the centre of a turn of radius R. Eq. 27's body force g - a_w becomes
g - a_w - (a . n) n for each fluid neighbour, which adds

    sum_f rho_f W_wf (u_t^T G_w u_t) (n_w . r_wf)

to the numerator, G_w = grad n estimated once per wall particle from its neighbours' normals
(:func:`wall_curvature`). A film of thickness t on a wall of radius R then loads it with about
rho V^2 t / R, the centripetal load that the water's own pressure, about zero in a film one or
two particles thick, does not supply. On a moving body G_w is estimated in place and turned with
the body, G_w = R G_ref R^T; in the body's frame, where the wall stands still, the water's
acceleration is that on a fixed wall plus the frame's, a_w, plus Coriolis' 2 omega x u, so the
term reads (u_t^T G_w u_t - 2 (omega x u_t) . n_w)(n_w . r_wf) with omega the body's angular
velocity (a rotating bucket's film: 2 omega R / V of the centripetal term, about a tenth).

``dbc``: dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007, CMC 5, 173): wall
particles solve the continuity equation with their fluid neighbours and take the Tait pressure of
their density; nothing but the interaction kernel is needed (see :mod:`sph.interaction`).
"""

from __future__ import annotations

import functools

import numpy as np
import warp as wp

from sph.eos import tait_functions
from sph.kernels import kernel_functions
from sph.neighbour_loop import FLUID_REGION, make_neighbour_loop
from sph.scheme import Scheme


def wall_curvature(positions, normals, support: float, max_curvature: float):
    """The gradient of the wall normal field, G = grad n [1/m], at each wall particle.

    A weighted least-squares fit over the particle's wall neighbours within ``support`` [m]
    (one body's particles: a body's normals are one field): G minimises
    sum_b w_b |n_b - n_a - G (x_b - x_a)|^2 with w_b = (1 - r/support)^4 (1 + 4 r/support),
    the Wendland C2 shape, i.e. G = (sum w dn dx^T)(sum w dx dx^T)^+ (the pseudo-inverse covers a
    2D set and a one-layer wall); then symmetrised and projected on the tangent plane,
    P G P with P = I - n n^T (|n| = 1 makes G n = 0 exact), and its eigenvalues clipped to
    +-``max_curvature`` [1/m]: at a sharp edge the normals jump and the fit's curvature is of
    order 1/dp, which no film follows.

    Parameters
    ----------
    positions, normals : ndarray (N, 3)
        The wall particles [m] and their unit normals into the fluid [-].
    support : float
        Neighbour radius [m] (the kernel support 2h).
    max_curvature : float
        Largest curvature kept [1/m].

    Returns
    -------
    diagonal, off_diagonal : ndarray (N, 3)
        (G_xx, G_yy, G_zz) and (G_xy, G_xz, G_yz) [1/m]. On a cylinder of radius R with the
        fluid inside (normals towards the axis) the tangential eigenvalue is -1/R: u^T G u =
        -V^2/R for a film moving round it at speed V.
    """
    from scipy.spatial import cKDTree

    x = np.asarray(positions, float)
    n = np.asarray(normals, float)
    count = len(x)
    if count == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    pairs = cKDTree(x).query_pairs(support, output_type="ndarray")
    a, b = np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
    dx, dn = x[b] - x[a], n[b] - n[a]
    q = np.linalg.norm(dx, axis=1) / support
    w = (1.0 - q) ** 4 * (1.0 + 4.0 * q)
    moment = np.zeros((count, 3, 3))
    spread = np.zeros((count, 3, 3))
    for r in range(3):
        for c in range(3):
            moment[:, r, c] = np.bincount(a, weights=w * dx[:, r] * dx[:, c], minlength=count)
            spread[:, r, c] = np.bincount(a, weights=w * dn[:, r] * dx[:, c], minlength=count)
    g = spread @ np.linalg.pinv(moment, rcond=1e-6, hermitian=True)
    g = 0.5 * (g + np.swapaxes(g, 1, 2))
    tangent = np.eye(3)[None] - n[:, :, None] * n[:, None, :]
    g = tangent @ g @ tangent
    values, vectors = np.linalg.eigh(g)
    values = np.clip(values, -max_curvature, max_curvature)
    g = (vectors * values[:, None, :]) @ np.swapaxes(vectors, 1, 2)
    return np.stack([g[:, 0, 0], g[:, 1, 1], g[:, 2, 2]], axis=1), np.stack([g[:, 0, 1], g[:, 0, 2], g[:, 1, 2]], axis=1)


@wp.func
def curvature_form(diagonal: wp.vec3, off_diagonal: wp.vec3, u: wp.vec3):
    """u^T G u [1/m * (m/s)^2] for the symmetric G given by its diagonal and off-diagonal parts."""
    return (diagonal[0] * u[0] * u[0] + diagonal[1] * u[1] * u[1] + diagonal[2] * u[2] * u[2]
            + 2.0 * (off_diagonal[0] * u[0] * u[1] + off_diagonal[1] * u[0] * u[2] + off_diagonal[2] * u[1] * u[2]))


@wp.func
def curvature_times(diagonal: wp.vec3, off_diagonal: wp.vec3, r: wp.vec3):
    """G r [1/m * m] for the symmetric G given by its diagonal and off-diagonal parts: the change
    of the wall's normal over the offset r along the wall (G = grad n, tangential)."""
    return wp.vec3(diagonal[0] * r[0] + off_diagonal[0] * r[1] + off_diagonal[1] * r[2],
                   off_diagonal[0] * r[0] + diagonal[1] * r[1] + off_diagonal[2] * r[2],
                   off_diagonal[1] * r[0] + off_diagonal[2] * r[1] + diagonal[2] * r[2])


@wp.func
def footprint_normal(n_w: wp.vec3, r_wf: wp.vec3, diagonal: wp.vec3, off_diagonal: wp.vec3):
    """The wall's unit normal at the footprint of the point r_wf [m] from a wall particle of
    normal n_w and curvature G (its diagonal and off-diagonal parts): n_w + G (I + d G)^-1 r_t
    to first order in d G, i.e. n_w + (G - d G^2) r_wf with d = n_w . r_wf the point's height
    above the particle (G is tangential, so G r_wf = G r_t). On a ring of radius R the footprint
    of a point at height d lies r_t / (R - d) round from the particle, not r_t / R."""
    turn = curvature_times(diagonal, off_diagonal, r_wf)
    turn -= wp.dot(n_w, r_wf) * curvature_times(diagonal, off_diagonal, turn)
    return wp.normalize(n_w + turn)


@wp.struct
class WallSums:
    """The sums of eq. 27 over a wall particle's fluid neighbours f: sum W_wf, sum p_f W_wf,
    sum rho_f r_wf W_wf, and with the wall's curvature sum rho_f W_wf (u_t^T G u_t)(n . r_wf)."""

    w: float
    pw: float
    rrw: wp.vec3
    turn: float


@wp.struct
class WallData:
    """What a wall-fluid pair reads: the fluid's pressure and density; with the wall's curvature
    also the fluid's velocity and the wall particle's velocity, normal, curvature and (on a
    moving body) its body's angular velocity."""

    press: wp.array(dtype=float)
    rho: wp.array(dtype=float)
    vel: wp.array(dtype=wp.vec3)
    v_w: wp.vec3
    n_w: wp.vec3
    g_diagonal: wp.vec3
    g_off_diagonal: wp.vec3
    spin: wp.vec3


@functools.lru_cache(maxsize=None)
def make_adami_wall_kernel(s: Scheme):
    """Wall pressure, density and mass of every boundary particle (Adami et al. 2012)."""
    W, _ = kernel_functions(s.kernel, s.dim, s.h)
    _, tait_density = tait_functions(s.rho0, s.b, s.gamma)
    gravity = wp.vec3(*s.gravity)
    moving = s.moving_bodies
    rho0 = s.rho0
    floored = s.wall_suction != "allowed"
    curved = s.wall_curvature
    _, _, _, image_vector, _ = s.mirror

    @wp.func
    def wall_pair(acc: WallSums, d: WallData, j: int, image: int, region: int, r_wf: wp.vec3, r2: float):
        w = W(wp.sqrt(r2))
        acc.w += w
        acc.pw += d.press[j] * w
        acc.rrw += d.rho[j] * w * r_wf
        if wp.static(curved):
            u = image_vector(d.vel[j], image) - d.v_w
            u_t = u - wp.dot(u, d.n_w) * d.n_w
            turn = curvature_form(d.g_diagonal, d.g_off_diagonal, u_t)
            if wp.static(moving):  # in the body's frame the wall stands still: Coriolis' share
                turn -= 2.0 * wp.dot(wp.cross(d.spin, u_t), d.n_w)
            acc.turn += d.rho[j] * w * turn * wp.dot(d.n_w, r_wf)
        return acc

    neighbour_loop = make_neighbour_loop(s, wall_pair, own_region=False)

    @wp.kernel(module="unique", enable_backward=False)
    def adami_wall_state(
        pos: wp.array(dtype=wp.vec3),  # float32 (sph.neighbour_loop)
        rho: wp.array(dtype=float),
        press: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        volume: wp.array(dtype=float),
        wall_acc: wp.array(dtype=wp.vec3),
        kind: wp.array(dtype=int),
        vel: wp.array(dtype=wp.vec3),
        wall_normal: wp.array(dtype=wp.vec3),
        g_diagonal: wp.array(dtype=wp.vec3),
        g_off_diagonal: wp.array(dtype=wp.vec3),
        spin: wp.array(dtype=wp.vec3),  # each moving body's angular velocity [rad/s], by body index
        keys: wp.array(dtype=int),
        cell_start: wp.array(dtype=int),
        nx: int,
        ny: int,
        nz: int,
        lo: wp.vec3,  # the grid's corner [m], float32 (sph.neighbour_loop)
        inv_cell: float,
        offset: int,
    ):
        i = wp.tid() + offset
        if kind[i] < 0:
            return
        d = WallData()
        d.press = press
        d.rho = rho
        d.vel = vel
        d.v_w = wp.vec3(0.0)
        d.n_w = wp.vec3(0.0)
        d.g_diagonal = wp.vec3(0.0)
        d.g_off_diagonal = wp.vec3(0.0)
        d.spin = wp.vec3(0.0)
        if wp.static(curved):
            d.v_w = vel[i]
            d.n_w = wall_normal[i]
            d.g_diagonal = g_diagonal[i]
            d.g_off_diagonal = g_off_diagonal[i]
            if wp.static(moving):
                d.spin = spin[kind[i]]
        sums = WallSums()
        sums.w = float(0.0)
        sums.pw = float(0.0)
        sums.rrw = wp.vec3(0.0)
        sums.turn = float(0.0)
        sums = neighbour_loop(i, pos[i], FLUID_REGION, FLUID_REGION + 1, sums, d, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        p = float(0.0)
        if sums.w > 0.0:
            body_force = gravity
            if wp.static(moving):
                body_force = gravity - wall_acc[i]
            p = (sums.pw + wp.dot(body_force, sums.rrw) + sums.turn) / sums.w
            if wp.static(floored):  # the wall pushes, never pulls (Physics.wall_suction)
                p = wp.max(p, 0.0)
        rho_w = tait_density(p)
        if sums.w == 0.0:
            rho_w = rho0
        press[i] = p
        rho[i] = rho_w
        mass[i] = rho_w * volume[i]

    return adami_wall_state
