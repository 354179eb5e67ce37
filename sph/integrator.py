"""Time integration with an adaptive time step, all on the device: the symplectic
position-Verlet scheme (two rate evaluations a step) and the kick-drift-kick leapfrog (one).

Symplectic predictor (forces F^n, density rate D^n at state n), as in DualSPHysics (Crespo et al. 2015):

    rho^{n+1/2} = rho^n + dt/2 D^n,  v^{n+1/2} = v^n + dt/2 F^n,  x^{n+1/2} = x^n + dt/2 (v^n + eps_X X^n)

Corrector (F, D at n+1/2):

    v^{n+1} = v^n + dt F^{n+1/2},  x^{n+1} = x^n + dt/2 (v^n + v^{n+1}),
    rho^{n+1} = rho^n (2 - e) / (2 + e),  e = -(D^{n+1/2} / rho^{n+1/2}) dt

(Leimkuhler, Reich & Skeel 1996; Monaghan 2005, Rep. Prog. Phys. 68, 1703).

Kick-drift-kick leapfrog (velocity Verlet; Swope, Andersen, Berens & Wilson 1982, J. Chem. Phys.
76, 637), with F^n, D^n from the end of the previous step:

    v^{n+1/2} = v^n + dt/2 F^n,  rho^{n+1/2} = rho^n + dt/2 D^n,  x^{n+1} = x^n + dt (v^{n+1/2} + eps_X X^n)
    F^{n+1}, D^{n+1} at (x^{n+1}, v* = v^n + dt F^n, rho* = rho^n + dt D^n)
    v^{n+1} = v^{n+1/2} + dt/2 F^{n+1},  rho^{n+1} = rho^{n+1/2} + dt/2 D^{n+1}

One rate evaluation a step: the rates that close step n open step n + 1, the work of
DualSPHysics's Verlet scheme (Crespo et al. 2015, Comput. Phys. Commun. 187, 204) without its
three-level leap and the Euler steps that damp it. The rates depend on the velocity (viscosity,
the density rate) and the density (pressure) as well as the positions; evaluating them at the
predicted state v*, rho*, which differs from the end-of-step state by O(dt^2), keeps the scheme
second order (the predicted-velocity velocity Verlet of Groot & Warren 1997, J. Chem. Phys. 107,
4423, with lambda = 1/2), where the half-step state would make it first order.

Positions and time are float64, so increments of 1e-8 m on coordinates of metres are kept.

Time step (Monaghan & Kos 1999, J. Waterway Port Coastal Ocean Eng. 125, 145):

    dt = CFL min( sqrt(h / max|F_i|), h / (c0 + max_ij |h v_ij.r_ij / (r^2 + eta^2)|) )

reduced on the device: no host synchronisation per step.
"""

from __future__ import annotations

import functools

import warp as wp

wp.set_module_options({"enable_backward": False})

from sph.kinds import FLUID
from sph.scheme import Scheme

REDUCE_CHUNK = 256

#: health codes (index into the health arrays); 0 means healthy
CODE_DT_COLLAPSE = wp.constant(2)
CODE_DT_FORCED = wp.constant(7)
FORCED_CFL_LIMIT = 0.75
"""Largest Courant number dt (c0 + viscous rate) / h a forced time step may reach before the
run stops [-]. Monaghan (1992) gives about 0.4 for the acoustic bound of an explicit scheme;
a forced step of about h / c0 is unstable (and with DBC walls can run on to a wrong answer
instead of stopping), so a forced step is refused before it starts once it passes 0.75, well
inside the range where the scheme fails."""


@wp.kernel
def reduce_rates(acc: wp.array(dtype=wp.vec3), visc_rate: wp.array(dtype=float), kind: wp.array(dtype=int), n: int, out: wp.array(dtype=float)):
    """out[0] = max |acc|, out[1] = max viscous rate over fluid particles (chunked, then atomic)."""
    c = wp.tid()
    a_max = float(0.0)
    v_max = float(0.0)
    for i in range(c * REDUCE_CHUNK, wp.min((c + 1) * REDUCE_CHUNK, n)):
        if kind[i] == FLUID:
            a_max = wp.max(a_max, wp.length(acc[i]))
            v_max = wp.max(v_max, visc_rate[i])
    wp.atomic_max(out, 0, a_max)
    wp.atomic_max(out, 1, v_max)


@functools.lru_cache(maxsize=None)
def make_time_step_kernel(s: Scheme):
    """The kernel (one thread) that sets dt from the reduced rates and the output time."""
    h = s.h
    c0 = s.c0
    cfl = s.cfl
    dt_fixed = s.dt_fixed
    dt_min = s.dt_min
    clamp = s.dt_clamp
    forced_limit = FORCED_CFL_LIMIT / cfl

    @wp.kernel(module="unique", enable_backward=False)
    def time_step(
        rates: wp.array(dtype=float),
        t_now: wp.array(dtype=wp.float64),
        t_stop: wp.array(dtype=wp.float64),
        dt: wp.array(dtype=wp.float64),
        dt_stable: wp.array(dtype=wp.float64),
        n_clamped: wp.array(dtype=int),
        health_count: wp.array(dtype=int),
    ):
        a_max = wp.max(rates[0], 1.0e-20)
        dt_f = wp.sqrt(h / a_max)
        dt_cv = h / (c0 + rates[1])
        stable = wp.float64(cfl * wp.min(dt_f, dt_cv))
        dt_stable[0] = stable
        step = stable
        if wp.static(dt_fixed > 0.0):
            step = wp.float64(dt_fixed)
            if step > wp.float64(forced_limit) * stable:
                health_count[CODE_DT_FORCED] = health_count[CODE_DT_FORCED] + 1
        elif stable < wp.float64(dt_min):
            if wp.static(clamp):
                step = wp.float64(dt_min)
                n_clamped[0] = n_clamped[0] + 1
            else:
                health_count[CODE_DT_COLLAPSE] = health_count[CODE_DT_COLLAPSE] + 1
        remaining = t_stop[0] - t_now[0]
        if remaining <= step:
            step = remaining
        elif remaining < wp.float64(2.0) * step:
            step = wp.float64(0.5) * remaining
        dt[0] = step

    return time_step


@functools.lru_cache(maxsize=None)
def make_symplectic_kernels(s: Scheme):
    """(predictor, corrector) kernels of scheme ``s``."""
    use_xsph = s.xsph > 0.0
    eps_x = s.xsph
    dbc = s.walls == "dbc"
    rho0 = s.rho0
    dbc_steps = s.dbc_steps

    @wp.kernel(module="unique", enable_backward=False)
    def symplectic_predictor(
        dt_arr: wp.array(dtype=wp.float64),
        step: wp.array(dtype=int),
        kind: wp.array(dtype=int),
        pos: wp.array(dtype=wp.vec3d),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        acc: wp.array(dtype=wp.vec3),
        drho: wp.array(dtype=float),
        xsph: wp.array(dtype=wp.vec3),
        pos_n: wp.array(dtype=wp.vec3d),
        vel_n: wp.array(dtype=wp.vec3),
        rho_n: wp.array(dtype=float),
    ):
        i = wp.tid()
        k = kind[i]
        dt = dt_arr[0]
        half = wp.float32(wp.float64(0.5) * dt)
        if k == FLUID:
            v = vel[i]
            pos_n[i] = pos[i]
            vel_n[i] = v
            rho_n[i] = rho[i]
            rho[i] = rho[i] + half * drho[i]
            vel[i] = v + half * acc[i]
            u = v
            if wp.static(use_xsph):
                u = v + eps_x * xsph[i]
            pos[i] = pos[i] + wp.float64(0.5) * dt * wp.vec3d(u)
        elif wp.static(dbc):
            if k >= 0:
                rho_n[i] = rho[i]
                if step[0] % dbc_steps == 0:
                    rho[i] = wp.max(rho[i] + half * drho[i], rho0)

    @wp.kernel(module="unique", enable_backward=False)
    def symplectic_corrector(
        dt_arr: wp.array(dtype=wp.float64),
        step: wp.array(dtype=int),
        kind: wp.array(dtype=int),
        pos: wp.array(dtype=wp.vec3d),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        acc: wp.array(dtype=wp.vec3),
        drho: wp.array(dtype=float),
        xsph: wp.array(dtype=wp.vec3),
        pos_n: wp.array(dtype=wp.vec3d),
        vel_n: wp.array(dtype=wp.vec3),
        rho_n: wp.array(dtype=float),
    ):
        i = wp.tid()
        k = kind[i]
        dt = dt_arr[0]
        if k == FLUID:
            e = -(drho[i] / rho[i]) * wp.float32(dt)
            rho[i] = rho_n[i] * (2.0 - e) / (2.0 + e)
            v0 = vel_n[i]
            v1 = v0 + wp.float32(dt) * acc[i]
            vel[i] = v1
            u = 0.5 * (v0 + v1)
            if wp.static(use_xsph):
                u = u + eps_x * xsph[i]
            pos[i] = pos_n[i] + dt * wp.vec3d(u)
        elif wp.static(dbc):
            if k >= 0:
                if step[0] % dbc_steps == 0:
                    e = -(drho[i] / rho[i]) * wp.float32(dt)
                    rho[i] = wp.max(rho_n[i] * (2.0 - e) / (2.0 + e), rho0)

    return symplectic_predictor, symplectic_corrector


@functools.lru_cache(maxsize=None)
def make_leapfrog_kernels(s: Scheme):
    """(kick_drift, kick) kernels of the kick-drift-kick leapfrog of scheme ``s``.

    ``kick_drift`` keeps the half-step state (v^{n+1/2}, rho^{n+1/2}) and leaves the predicted
    state (v^n + dt F^n, rho^n + dt D^n) in ``vel`` and ``rho`` for the rate evaluation;
    ``kick`` completes the step from the half-step state and the new rates.
    """
    use_xsph = s.xsph > 0.0
    eps_x = s.xsph
    dbc = s.walls == "dbc"
    rho0 = s.rho0
    dbc_steps = s.dbc_steps

    @wp.kernel(module="unique", enable_backward=False)
    def leapfrog_kick_drift(
        dt_arr: wp.array(dtype=wp.float64),
        step: wp.array(dtype=int),
        kind: wp.array(dtype=int),
        pos: wp.array(dtype=wp.vec3d),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        acc: wp.array(dtype=wp.vec3),
        drho: wp.array(dtype=float),
        xsph: wp.array(dtype=wp.vec3),
        vel_half: wp.array(dtype=wp.vec3),
        rho_half: wp.array(dtype=float),
    ):
        i = wp.tid()
        k = kind[i]
        dt = dt_arr[0]
        half = wp.float32(wp.float64(0.5) * dt)
        if k == FLUID:
            a = acc[i]
            v = vel[i] + half * a
            vel_half[i] = v
            vel[i] = v + half * a
            r = rho[i] + half * drho[i]
            rho_half[i] = r
            rho[i] = r + half * drho[i]
            u = v
            if wp.static(use_xsph):
                u = v + eps_x * xsph[i]
            pos[i] = pos[i] + dt * wp.vec3d(u)
        elif wp.static(dbc):
            if k >= 0:
                if step[0] % dbc_steps == 0:
                    r = wp.max(rho[i] + half * drho[i], rho0)
                    rho_half[i] = r
                    rho[i] = wp.max(r + half * drho[i], rho0)

    @wp.kernel(module="unique", enable_backward=False)
    def leapfrog_kick(
        dt_arr: wp.array(dtype=wp.float64),
        step: wp.array(dtype=int),
        kind: wp.array(dtype=int),
        vel: wp.array(dtype=wp.vec3),
        rho: wp.array(dtype=float),
        acc: wp.array(dtype=wp.vec3),
        drho: wp.array(dtype=float),
        vel_half: wp.array(dtype=wp.vec3),
        rho_half: wp.array(dtype=float),
    ):
        i = wp.tid()
        k = kind[i]
        half = wp.float32(wp.float64(0.5) * dt_arr[0])
        if k == FLUID:
            vel[i] = vel_half[i] + half * acc[i]
            rho[i] = rho_half[i] + half * drho[i]
        elif wp.static(dbc):
            if k >= 0:
                if step[0] % dbc_steps == 0:
                    rho[i] = wp.max(rho_half[i] + half * drho[i], rho0)

    return leapfrog_kick_drift, leapfrog_kick


@wp.kernel
def advance_clock(
    dt: wp.array(dtype=wp.float64),
    t_now: wp.array(dtype=wp.float64),
    t_stop: wp.array(dtype=wp.float64),
    step: wp.array(dtype=int),
    step_stop: wp.array(dtype=int),
    n_recorded: wp.array(dtype=int),
    capacity: int,
    series_t: wp.array(dtype=wp.float64),
    series_dt: wp.array(dtype=wp.float64),
    health_count: wp.array(dtype=int),
    n_codes: int,
    keep_going: wp.array(dtype=int),
):
    """Record (t + dt/2, dt), then t += dt, step += 1; keep_going = 0 once t reaches t_stop or the
    step count step_stop, the series buffer is full or a health check has fired."""
    k = n_recorded[0]
    series_t[k] = t_now[0] + wp.float64(0.5) * dt[0]
    series_dt[k] = dt[0]
    t = t_now[0] + dt[0]
    t_now[0] = t
    step[0] = step[0] + 1
    k = k + 1
    n_recorded[0] = k
    go = int(1)
    if t >= t_stop[0] or step[0] >= step_stop[0] or k >= capacity:
        go = 0
    for c in range(1, n_codes):
        if health_count[c] > 0:
            go = 0
    keep_going[0] = go
