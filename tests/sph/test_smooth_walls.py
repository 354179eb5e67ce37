"""Smooth walls (:attr:`sph.Physics.smooth_walls`): the pressure of a wall acts along its normal.

Each test holds the option to a property it has exactly: a plane wall of discrete particles
pushes water only along its normal wherever the water stands over it (with the full kernel
gradient an inclined one, a staircase on the lattice, also pushes it sideways: its roughness);
water sliding along it keeps its tangential momentum to round-off, which the full gradient
does not; the
pair forces of water and a curved wall stay equal and opposite; a wall particle whose normal
faces away from the water pushes it as a rough one; the normals turn with a moving body
without the Riemann solver.
"""

import numpy as np
import pytest

from sph import ArtificialViscosity, Motion, Physics, RiemannSolver, Scene, SettingsError, Solver
from tests.sph.scenes import lattice

DP = 0.02
C0 = 20.0
INVISCID = dict(c0=C0, gravity=(0.0, 0.0, 0.0), viscosity=ArtificialViscosity(0.0), density_diffusion=None)


TILT = np.radians(20.0)
"""Inclination of the plane wall [rad]: sampled on the Cartesian lattice it is a staircase."""
NORMAL = np.array([-np.sin(TILT), np.cos(TILT)])
TANGENT = np.array([np.cos(TILT), np.sin(TILT)])


def _plane_wall(tilt=TILT, rows=3):
    """The lattice points within ``rows`` spacings under the plane through the origin inclined by
    ``tilt``, with the plane's normal: flat for tilt 0, a staircase otherwise, as the case
    geometry samples curved walls (:mod:`geometry.band`)."""
    pts = lattice((-0.4, -0.4), (0.4, 0.4), DP)
    n = np.array([-np.sin(tilt), np.cos(tilt)])
    depth = -pts @ n
    keep = (depth > 0.0) & (depth <= rows * DP)
    return pts[keep], np.tile(n, (keep.sum(), 1))


def _rates(scene, physics):
    solver = Solver(scene, physics, device="cpu")
    solver._sort()
    solver._evaluate_rates()
    return solver


@pytest.mark.parametrize("riemann", [None, RiemannSolver()])
@pytest.mark.parametrize("tilt", [0.0, TILT])
def test_a_wall_pushes_water_along_its_normal_wherever_it_stands(riemann, tilt):
    wall, normals = _plane_wall(tilt)
    n = normals[0]
    t = np.array([n[1], -n[0]])
    sideways = []
    for s_along in (0.1 * DP, 0.3 * DP, 0.45 * DP, 1.7 * DP):
        x = s_along * t + 0.6 * DP * n
        scene = Scene(dim=2, dp=DP, domain_lo=(-0.5, -0.5), domain_hi=(0.5, 0.5))
        scene.add_fluid(x[None, :], np.zeros((1, 2)), densities=np.array([1005.0]))
        scene.add_body("wall", wall, normals)
        accs = {}
        for smooth in (False, True):
            s = _rates(scene, Physics(**INVISCID, riemann=riemann, smooth_walls=smooth))
            accs[smooth] = s.acc.numpy()[s.kind.numpy() == -1][0, :2]
        rough, smooth = accs[False], accs[True]
        assert rough @ n > 0.0  # pushed out of the wall
        sideways.append(abs(rough @ t) / (rough @ n))
        assert abs(smooth @ t) < 1e-6 * (smooth @ n)  # the smooth wall does not
        np.testing.assert_allclose(smooth @ n, rough @ n, rtol=1e-5)  # the normal push is the same
    if tilt:  # the staircase pushes sideways as well, by about 1 % of its push at rest
        assert max(sideways) > 3e-3, sideways


def test_a_wall_particle_whose_normal_faces_away_pushes_as_a_rough_one():
    """Water on the far side of a wall particle's normal (a thick wall's back rows, whose normals
    face its other side; a splitter's wedge) is not pushed along that normal, which there may
    lie along the wetted face: that pair takes the full kernel gradient."""
    wall, normals = _plane_wall(TILT)
    x = 0.3 * DP * TANGENT + 0.6 * DP * NORMAL
    scene = Scene(dim=2, dp=DP, domain_lo=(-0.5, -0.5), domain_hi=(0.5, 0.5))
    scene.add_fluid(x[None, :], np.zeros((1, 2)), densities=np.array([1005.0]))
    scene.add_body("wall", wall, -normals)
    accs = {}
    for smooth in (False, True):
        s = _rates(scene, Physics(**INVISCID, smooth_walls=smooth))
        accs[smooth] = s.acc.numpy()[s.kind.numpy() == -1][0, :2]
    np.testing.assert_array_equal(accs[True], accs[False])


def _sliding_block(smooth):
    """Tangential momentum of a block of water pressed onto the inclined wall by gravity along its
    normal while it slides along it at 2 m/s, at the start and after 0.1 s."""
    wall, normals = _plane_wall(rows=4)
    block = lattice((-0.1, 0.0), (0.0, 0.06), DP) @ np.array([TANGENT, NORMAL]) + 0.5 * DP * NORMAL
    scene = Scene(dim=2, dp=DP, domain_lo=(-0.5, -0.5), domain_hi=(0.5, 0.5))
    scene.add_fluid(block, np.tile(2.0 * TANGENT, (len(block), 1)))
    scene.add_body("wall", wall, normals)
    g = -9.81 * NORMAL
    physics = Physics(c0=C0, gravity=(g[0], g[1], 0.0), viscosity=ArtificialViscosity(0.0), density_diffusion=None,
                      riemann=RiemannSolver(), wall_suction="wall_pressure_floored", smooth_walls=smooth)
    solver = Solver(scene, physics, device="cpu")
    f = solver.fields()
    p0 = (f.mass[f.fluid] * (f.velocity[f.fluid, :2] @ TANGENT)).sum()
    solver.run(0.1)
    f = solver.fields()
    return p0, (f.mass[f.fluid] * (f.velocity[f.fluid, :2] @ TANGENT)).sum()


def test_water_sliding_along_a_smooth_wall_keeps_its_tangential_momentum():
    p0, p1 = _sliding_block(smooth=True)
    assert abs(p1 - p0) < 1e-4 * p0  # only the fluid's own pairs and gravity (normal) act: none along it
    q0, q1 = _sliding_block(smooth=False)
    assert q1 < (1.0 - 1e-2) * q0  # the staircase brakes it


def test_the_pair_forces_of_water_and_a_curved_wall_are_equal_and_opposite():
    # a quarter of a circular wall of radius 0.2 m, three rows, water inside it pressed on it
    r_wall = 0.2 + DP * (np.arange(3) + 0.5)
    theta = np.arange(0.0, np.pi / 2, DP / 0.2)
    rr, tt = np.meshgrid(r_wall, theta, indexing="ij")
    wall = np.stack([rr.ravel() * np.cos(tt.ravel()), rr.ravel() * np.sin(tt.ravel())], axis=1)
    normals = -wall / np.linalg.norm(wall, axis=1, keepdims=True)
    fluid = lattice((0.0, 0.0), (0.2, 0.2), DP)
    fluid = fluid[np.linalg.norm(fluid, axis=1) < 0.2 - 0.3 * DP]
    rng = np.random.default_rng(3)
    scene = Scene(dim=2, dp=DP, domain_lo=(-0.4, -0.4), domain_hi=(0.4, 0.4))
    scene.add_fluid(fluid, rng.normal(0.0, 0.5, (len(fluid), 2)), densities=1000.0 + rng.uniform(0.0, 10.0, len(fluid)))
    scene.add_body("wall", wall, normals)
    s = _rates(scene, Physics(**INVISCID, riemann=RiemannSolver(), smooth_walls=True))
    kind, m, a = s.kind.numpy(), s.mass.numpy(), s.acc.numpy()
    on_fluid = (m[kind == -1, None] * a[kind == -1]).sum(axis=0)
    on_wall = (m[kind == 0, None] * a[kind == 0]).sum(axis=0)
    assert np.linalg.norm(on_fluid) > 1.0  # N/m: the wall does push the water
    np.testing.assert_allclose(on_wall, -on_fluid, rtol=1e-4, atol=1e-4 * np.linalg.norm(on_fluid))


def test_the_normals_turn_with_a_moving_body_without_the_riemann_solver():
    wall, normals = _plane_wall(0.0)
    scene = Scene(dim=2, dp=DP, domain_lo=(-0.5, -0.5), domain_hi=(0.5, 0.5))
    scene.add_fluid(np.array([[0.5 * DP, 0.6 * DP]]), np.zeros((1, 2)))
    omega = 2.0  # rad/s about z through the origin
    scene.add_body("wall", wall, normals, motion=Motion.rotation(omega))
    solver = Solver(scene, Physics(**INVISCID, smooth_walls=True), device="cpu")
    solver.run(0.05)
    walls = solver.kind.numpy() == 0
    theta = omega * solver.time
    np.testing.assert_allclose(solver.wall_normal.numpy()[walls, :2], np.tile([-np.sin(theta), np.cos(theta)], (walls.sum(), 1)), atol=1e-6)


def test_smooth_walls_need_adami_walls():
    with pytest.raises(SettingsError, match="smooth_walls"):
        Physics(**INVISCID, walls="dbc", smooth_walls=True)
