"""The Riemann-solver fluxes of Zhang, Hu & Adams (2017) (:class:`sph.RiemannSolver`).

Each test holds the scheme to a property it has exactly: the limiter's shape on a single
closing pair (no dissipation apart, quadratic in the closing speed below c0 / eta, linear
above), the continuity flux that conserves the total volume pair by pair, hydrostatic rest in
a tank, and the conservation of momentum and angular momentum with an energy that never grows
on a free rotating patch; against walls, dissipation of the water that strikes them and none for
the water that slides along them, with normals that turn with their body.
"""

import math

import numpy as np
import pytest

from sph import ArtificialViscosity, Physics, RiemannSolver, Scene, Solver
from tests.sph.scenes import hydrostatic_scene, lattice

DP = 0.02
C0 = 20.0
INVISCID = dict(c0=C0, gravity=(0.0, 0.0, 0.0), viscosity=ArtificialViscosity(0.0), density_diffusion=None)


def _pair_rates(riemann, closing_speed, densities=(1000.0, 1000.0)):
    """(dv/dt, drho/dt) of two fluid particles a spacing apart on x, closing at ``closing_speed``."""
    pts = np.array([[0.0, 0.0], [DP, 0.0]])
    vel = np.array([[0.5 * closing_speed, 0.0], [-0.5 * closing_speed, 0.0]])
    scene = Scene(dim=2, dp=DP, domain_lo=(-0.1, -0.1), domain_hi=(0.1, 0.1))
    scene.add_fluid(pts, vel, densities=np.array(densities))
    solver = Solver(scene, Physics(**INVISCID, riemann=riemann), device="cpu")
    solver.cells.sort(solver.pos, solver.kind, solver._sorted, solver.health_count, solver.health_first)
    solver._evaluate_rates()
    order = np.argsort(solver.pid.numpy())
    return solver.acc.numpy()[order, :2], solver.drho.numpy()[order], solver.mass.numpy()[order]


def test_a_pair_at_equal_pressure_feels_only_the_limited_dissipation():
    eta = 3.0
    slow = C0 / eta / 8  # beta = eta du below c0 / eta: a pressure quadratic in du
    a1, _, _ = _pair_rates(RiemannSolver(eta), slow)
    a2, _, _ = _pair_rates(RiemannSolver(eta), 2 * slow)
    assert a1[0, 0] < 0.0 < a1[1, 0]  # the closing pair is pushed apart
    np.testing.assert_allclose(a2[0, 0] / a1[0, 0], 4.0, rtol=1e-4)
    fast = 2 * C0 / eta  # beta = c0 above: linear in du
    a3, _, _ = _pair_rates(RiemannSolver(eta), fast)
    a4, _, _ = _pair_rates(RiemannSolver(eta), 2 * fast)
    np.testing.assert_allclose(a4[0, 0] / a3[0, 0], 2.0, rtol=1e-4)
    # limiter inf is the full acoustic dissipation beta = c0, linear at every speed
    b1, _, _ = _pair_rates(RiemannSolver(math.inf), slow)
    b2, _, _ = _pair_rates(RiemannSolver(math.inf), 2 * slow)
    np.testing.assert_allclose(b2[0, 0] / b1[0, 0], 2.0, rtol=1e-4)
    np.testing.assert_allclose(b1[0, 0] / a1[0, 0], C0 / (eta * slow), rtol=1e-4)
    # a separating pair at equal pressure feels nothing; the pair force is antisymmetric
    sep, _, _ = _pair_rates(RiemannSolver(eta), -slow)
    assert np.abs(sep).max() == 0.0
    np.testing.assert_allclose(a3[0], -a3[1], rtol=1e-6)


def test_the_continuity_flux_diffuses_density_and_conserves_volume():
    rho = (1000.0, 1010.0)  # the second particle denser, at higher pressure, both at rest
    _, drho, m = _pair_rates(RiemannSolver(), 0.0, densities=rho)
    assert drho[0] > 0.0 > drho[1]  # density flows from the denser to the lighter one
    volume_rates = m / np.array(rho) ** 2 * drho  # dV_i/dt = -(m_i / rho_i^2) drho_i/dt
    assert abs(volume_rates.sum()) < 1e-5 * abs(volume_rates[0])  # float32 rates
    _, standard, _ = _pair_rates(None, 0.0, densities=rho)
    assert np.abs(standard).max() == 0.0  # the standard continuity sees no velocity difference


def test_hydrostatic_tank_stays_at_rest():
    scene, c0 = hydrostatic_scene(2, 0.02, depth=0.2, width=0.2)
    physics = Physics(c0=c0, viscosity=ArtificialViscosity(0.0), density_diffusion=None, riemann=RiemannSolver())
    solver = Solver(scene, physics, device="cpu")
    solver.run(0.3)
    f = solver.fields()
    g, depth = 9.81, 0.2
    speed = np.linalg.norm(f.velocity[f.fluid], axis=1)
    assert speed.max() < 0.02 * np.sqrt(g * depth)  # spurious velocity under 2 % of sqrt(g H)
    y = f.position[f.fluid, 1]
    deep = y < 0.25 * depth
    p_exact = 1000.0 * g * (depth - y[deep])
    # the pressure of the deepest quarter against rho g (H - y), within 3 % of rho g H
    assert np.abs(f.pressure[f.fluid][deep] - p_exact).max() < 0.03 * 1000.0 * g * depth


@pytest.mark.parametrize("limiter", [3.0, math.inf])
def test_free_rotating_patch_keeps_its_momenta_and_never_gains_energy(limiter):
    omega, side = 10.0, 0.2
    pts = lattice((-side / 2, -side / 2), (side / 2, side / 2), DP)
    scene = Scene(dim=2, dp=DP, domain_lo=(-1.0, -1.0), domain_hi=(1.0, 1.0))
    scene.add_fluid(pts, velocities=np.stack([-omega * pts[:, 1] + 0.3, omega * pts[:, 0]], axis=1))
    solver = Solver(scene, Physics(**INVISCID, riemann=RiemannSolver(limiter)), device="cpu")
    gamma = 7.0
    b = 1000.0 * C0**2 / gamma

    def momenta_energy():
        f = solver.fields()
        m, x, v, rho = f.mass, f.position, f.velocity, f.density
        # Tait's internal energy e(rho) = integral of p / rho^2 from rho0 to rho
        e = b * ((rho ** (gamma - 1) / 1000.0**gamma) / (gamma - 1) + 1 / rho) - b * (1 / (1000.0 * (gamma - 1)) + 1 / 1000.0)
        p_lin = (m[:, None] * v).sum(0)
        l_ang = (m * (x[:, 0] * v[:, 1] - x[:, 1] * v[:, 0])).sum()
        return p_lin, l_ang, (m * (0.5 * (v**2).sum(1) + e)).sum()

    p0, l0, e0 = momenta_energy()
    energies = [e0]
    for k in range(1, 4):
        solver.run(0.05 * k)
        p, l_ang, e = momenta_energy()
        energies.append(e)
        np.testing.assert_allclose(p, p0, rtol=0, atol=1e-5 * np.abs(p0).max())
        # the linear motion carries angular momentum about the origin too: compare the total
        assert abs(l_ang - l0) < 1e-5 * abs(l0)
    # the inviscid scheme without dissipation keeps the energy to 0.3 % over this time (measured:
    # + 0.05 % at 0.1 s, + 0.3 % at 0.3 s, the time integration's error); the solver's terms only
    # take energy out, so the energy may not grow beyond that
    assert all(b_ <= a * 1.003 for a, b_ in zip(energies, energies[1:])), energies
    assert energies[-1] < energies[0]


def _particle_over_wall(riemann, velocity, wall_viscosity=0.0, motion=None, density=None, normal=1.0):
    """dv/dt of one fluid particle 0.6 dp above a flat wall of three rows (normal ``normal`` y),
    moving at ``velocity`` (of ``density``, rho0 if None), the wall's state extrapolated from it;
    and the solver."""
    wall = lattice((-0.1, -3 * DP), (0.1, 0.0), DP)
    scene = Scene(dim=2, dp=DP, domain_lo=(-0.2, -0.2), domain_hi=(0.2, 0.2))
    scene.add_fluid(np.array([[0.5 * DP, 0.6 * DP]]), np.array([velocity]), densities=None if density is None else np.array([density]))
    scene.add_body("wall", wall, np.tile([0.0, normal], (len(wall), 1)), motion=motion)
    physics = Physics(**INVISCID, riemann=riemann, wall_viscosity=wall_viscosity)
    solver = Solver(scene, physics, device="cpu")
    solver._sort()
    solver._evaluate_rates()
    fluid = solver.kind.numpy() == -1
    return solver.acc.numpy()[fluid][0, :2], solver


def test_a_wall_dissipates_the_water_that_strikes_it_and_not_the_water_that_slides_along_it():
    # wall = "normal": the Riemann problem along the wall's normal, du = 2 (v_w - v_i) . n_w
    none = RiemannSolver(limiter=0.0)  # beta = 0: no dissipation at all
    sliding = (3.0, 0.0)
    a_slide, _ = _particle_over_wall(RiemannSolver(wall="normal"), sliding)
    a_plain, _ = _particle_over_wall(none, sliding)
    np.testing.assert_array_equal(a_slide, a_plain)  # no friction: du = 0 exactly
    striking = (0.0, -3.0)
    a_strike, _ = _particle_over_wall(RiemannSolver(wall="normal"), striking)
    a_plain, _ = _particle_over_wall(none, striking)
    assert a_strike[1] - a_plain[1] > 0.0  # pushed back out of the wall
    assert abs(a_strike[0] - a_plain[0]) < 1e-3 * (a_strike[1] - a_plain[1])
    # wall = "own" with the wall's viscosity on: du along e_ij brakes the sliding particle
    a_own, _ = _particle_over_wall(RiemannSolver(wall="own"), sliding, wall_viscosity=1.0)
    a_plain, _ = _particle_over_wall(none, sliding)
    assert a_own[0] - a_plain[0] < -1.0  # m/s^2 against the motion


def test_a_wall_particle_answers_only_the_water_on_its_normals_side():
    """A thick wall's far rows point their normals to its other side (a bucket's back, a
    splitter's wedge), and water in a step of the lattice can sit below a face particle's
    tangent plane: along n_w the closing speed of water there has the wrong sign, and the
    acoustic answer pushed water leaving the wall after it (the 2D bucket's film left at
    w2/w1 = 1.74 of its speed, phi = 0). Such a pair takes no dissipation, striking or leaving."""
    full = RiemannSolver(wall_limiter=math.inf)
    none = RiemannSolver(limiter=0.0, wall_limiter=0.0)
    for velocity in ((0.0, -3.0), (0.0, 3.0), (2.0, -1.0)):
        behind, _ = _particle_over_wall(full, velocity, normal=-1.0)
        plain, _ = _particle_over_wall(none, velocity, normal=-1.0)
        np.testing.assert_array_equal(behind, plain)
    front, _ = _particle_over_wall(full, (0.0, -3.0))
    plain, _ = _particle_over_wall(none, (0.0, -3.0))
    assert front[1] - plain[1] > 1.0  # m/s^2: from the normal's side it is pushed back


def _particle_in_ring(riemann, curvature, speed=3.0):
    """dv/dt (radial outwards, along the ring) of one fluid particle 0.6 dp inside a ring of
    radius 30 dp and three layers, sliding along it at ``speed`` [m/s]."""
    radius = 30 * DP
    count = int(round(2.0 * np.pi * radius / DP))
    theta = np.arange(count) * 2.0 * np.pi / count
    wall = np.concatenate([np.stack([r * np.cos(theta), r * np.sin(theta)], 1) for r in radius + (np.arange(3) + 0.5) * DP])
    scene = Scene(dim=2, dp=DP, domain_lo=(-radius - 6 * DP,) * 2, domain_hi=(radius + 6 * DP,) * 2)
    scene.add_fluid(np.array([[radius - 0.6 * DP, 0.0]]), np.array([[0.0, speed]]))
    scene.add_body("wall", wall, -wall / np.linalg.norm(wall, axis=1)[:, None])
    solver = Solver(scene, Physics(**INVISCID, riemann=riemann, wall_curvature=curvature), device="cpu")
    solver._sort()
    solver._evaluate_rates()
    return solver.acc.numpy()[solver.kind.numpy() == -1][0, :2]


def test_water_sliding_along_a_curved_wall_does_not_close_on_the_wall_ahead():
    """Along a wall particle's own normal, water sliding tangentially over a curved wall closes
    on every wall particle ahead of it at 2 V sin(delta), delta the angle between their
    normals, and the acoustic answer brakes it (here 25 m/s^2 at 3 m/s, a particle stopped in
    0.12 s). With the walls' curvature G known the problem is posed along the normal at the
    water's footprint, n_w + G (I + d G)^-1 r_t (d = n_w . r_wf the water's height above the
    wall particle, r_t its offset along it): the brake falls to the residual of the curvature's
    fit (1 %, test_wall_curvature) and the truncation's, 2 % of it."""
    full = RiemannSolver(wall_limiter=math.inf)
    none = RiemannSolver(limiter=0.0, wall_limiter=0.0)
    brake = _particle_in_ring(full, False) - _particle_in_ring(none, False)
    assert brake[1] < -20.0  # m/s^2, against the motion
    footprint = _particle_in_ring(full, True) - _particle_in_ring(none, True)
    assert abs(footprint[1]) < 0.02 * abs(brake[1])
    assert abs(footprint[0]) < 0.02 * abs(brake[0])


def test_the_walls_normals_turn_with_their_body():
    from sph import Motion

    omega = 2.0  # rad/s about z through the origin
    _, solver = _particle_over_wall(RiemannSolver(), (0.0, 0.0), motion=Motion.rotation(omega))
    solver.run(0.05)
    walls = solver.kind.numpy() == 0
    theta = omega * solver.time
    normals = solver.wall_normal.numpy()[walls]
    np.testing.assert_allclose(normals[:, :2], np.tile([-np.sin(theta), np.cos(theta)], (walls.sum(), 1)), atol=1e-6)


def test_the_wall_limiter_gives_the_full_acoustic_answer_to_water_striking_a_wall():
    # wall_limiter = inf: P* - p = rho c0 du / 2 for every closing speed, linear in du
    none = RiemannSolver(limiter=0.0, wall_limiter=0.0)
    full = RiemannSolver(wall_limiter=math.inf)
    push = {}
    for speed in (0.05, 0.1):  # m/s, far below c0 / eta: the limited form is quadratic there
        a_full, _ = _particle_over_wall(full, (0.0, -speed))
        a_limited, _ = _particle_over_wall(RiemannSolver(), (0.0, -speed))
        a_plain, _ = _particle_over_wall(none, (0.0, -speed))
        push[speed] = (a_full[1] - a_plain[1], a_limited[1] - a_plain[1])
    np.testing.assert_allclose(push[0.1][0] / push[0.05][0], 2.0, rtol=1e-3)
    np.testing.assert_allclose(push[0.1][1] / push[0.05][1], 4.0, rtol=1e-3)
    # du = 2 * speed against the image; eta du against c0 at 0.1 m/s: the ratio of the pushes
    np.testing.assert_allclose(push[0.1][0] / push[0.1][1], C0 / (3.0 * 2 * 0.1), rtol=1e-3)
    # sliding along the wall: du = 0, nothing at all, and the fluid pairs keep their limiter
    a_slide, _ = _particle_over_wall(full, (3.0, 0.0))
    a_plain, _ = _particle_over_wall(none, (3.0, 0.0))
    np.testing.assert_array_equal(a_slide, a_plain)
    with pytest.raises(Exception, match="wall_limiter"):
        RiemannSolver(wall_limiter=-1.0)
    with pytest.raises(Exception, match="wall_limiter needs wall = 'normal'"):
        RiemannSolver(wall="own", wall_limiter=math.inf)


def test_the_wall_limiter_can_be_kept_to_water_in_tension_at_the_wall():
    # wall_limiter_where = "tension": the full acoustic answer where the wall's pressure is not
    # positive (the water at rest, rho0: p = 0), the pair's limiter where it pushes by itself
    tension = RiemannSolver(wall_limiter=math.inf, wall_limiter_where="tension")
    striking = (0.0, -0.1)
    for density, like in ((None, RiemannSolver(wall_limiter=math.inf)), (1001.0, RiemannSolver())):
        a, solver = _particle_over_wall(tension, striking, density=density)
        a_like, _ = _particle_over_wall(like, striking, density=density)
        walls = solver.kind.numpy() == 0
        assert (solver.press.numpy()[walls].max() > 0.0) == (density is not None)
        np.testing.assert_allclose(a, a_like, rtol=1e-6, atol=1e-9)
    full, _ = _particle_over_wall(RiemannSolver(wall_limiter=math.inf), striking, density=1001.0)
    assert full[1] > 2.0 * a[1] > 0.0  # the limited answer under pressure is far below the full one
    with pytest.raises(Exception, match="wall_limiter_where must be"):
        RiemannSolver(wall_limiter=math.inf, wall_limiter_where="sometimes")
    with pytest.raises(Exception, match="needs a wall_limiter"):
        RiemannSolver(wall_limiter_where="tension")
