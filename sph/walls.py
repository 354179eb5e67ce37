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

``dbc``: dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007, CMC 5, 173): wall
particles solve the continuity equation with their fluid neighbours and take the Tait pressure of
their density; nothing but the interaction kernel is needed (see :mod:`sph.interaction`).
"""

from __future__ import annotations

import functools

import warp as wp

from sph.eos import tait_functions
from sph.kernels import kernel_functions
from sph.neighbour_loop import FLUID_REGION, make_neighbour_loop
from sph.scheme import Scheme


@wp.struct
class WallSums:
    """The sums of eq. 27 over a wall particle's fluid neighbours f: sum W_wf, sum p_f W_wf,
    sum rho_f r_wf W_wf."""

    w: float
    pw: float
    rrw: wp.vec3


@wp.struct
class WallData:
    """What a wall-fluid pair reads: the fluid's pressure and density."""

    press: wp.array(dtype=float)
    rho: wp.array(dtype=float)


@functools.lru_cache(maxsize=None)
def make_adami_wall_kernel(s: Scheme):
    """Wall pressure, density and mass of every boundary particle (Adami et al. 2012)."""
    W, _ = kernel_functions(s.kernel, s.dim, s.h)
    _, tait_density = tait_functions(s.rho0, s.b, s.gamma)
    gravity = wp.vec3(*s.gravity)
    moving = s.moving_bodies
    rho0 = s.rho0
    floored = s.wall_suction != "allowed"

    @wp.func
    def wall_pair(acc: WallSums, d: WallData, j: int, image: int, region: int, r_wf: wp.vec3, r2: float):
        w = W(wp.sqrt(r2))
        acc.w += w
        acc.pw += d.press[j] * w
        acc.rrw += d.rho[j] * w * r_wf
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
        sums = WallSums()
        sums.w = float(0.0)
        sums.pw = float(0.0)
        sums.rrw = wp.vec3(0.0)
        sums = neighbour_loop(i, pos[i], FLUID_REGION, FLUID_REGION + 1, sums, d, pos, keys, cell_start, nx, ny, nz, lo, inv_cell)
        p = float(0.0)
        if sums.w > 0.0:
            body_force = gravity
            if wp.static(moving):
                body_force = gravity - wall_acc[i]
            p = (sums.pw + wp.dot(body_force, sums.rrw)) / sums.w
            if wp.static(floored):  # the wall pushes, never pulls (Physics.wall_suction)
                p = wp.max(p, 0.0)
        rho_w = tait_density(p)
        if sums.w == 0.0:
            rho_w = rho0
        press[i] = p
        rho[i] = rho_w
        mass[i] = rho_w * volume[i]

    return adami_wall_state
