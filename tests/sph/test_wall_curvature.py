"""The curved wall's centripetal load (:attr:`sph.Physics.wall_curvature`).

Water sliding at speed V along a wall of radius R accelerates towards the centre of the turn at
V^2/R, so the wall must press on it as a wall under water in a gravity V^2/R does: the tests
compare the two, check the curvature estimate against cylinders, a sphere and a plane, and
check that water at rest and the settings that cannot carry the term are left alone.
"""

import numpy as np
import pytest

from sph import ArtificialViscosity, Motion, Physics, Scene, SettingsError, Solver
from sph.walls import wall_curvature

DP = 0.002
R = 60 * DP
"""Radius of the 2D wall [m]: 60 spacings, so its curvature changes little across a support."""
V = 10.0
"""Speed of the film along it [m/s]."""


def _rings(radii, count):
    """Points on circles of the given radii [m], ``count`` to a circle, with the unit vectors
    towards the centre."""
    theta = np.arange(count) * 2.0 * np.pi / count
    pts = np.concatenate([np.stack([r * np.cos(theta), r * np.sin(theta)], 1) for r in radii])
    inward = -pts / np.linalg.norm(pts, axis=1)[:, None]
    return pts, inward


def _rows(heights, width):
    """Points on horizontal rows at the given heights [m], spaced DP over ``width`` [m]."""
    x = np.arange(-0.5 * width, 0.5 * width, DP) + 0.5 * DP
    return np.concatenate([np.stack([x, np.full_like(x, y)], 1) for y in heights])


def _wall_pressure(scene, physics):
    """Pressure of the wall particles of the first layer (nearest the water) after one rate
    evaluation, with the position of each [Pa], [m]."""
    solver = Solver(scene, physics, device="cpu")
    solver._sort()
    solver._evaluate_rates()
    nb = solver.n_boundary
    return solver.press.numpy()[:nb], solver.pos.numpy()[:nb, :2]


PHYSICS = dict(c0=10.0 * V, viscosity=ArtificialViscosity(0.0), density_diffusion=None, wall_suction="wall_pressure_floored")


def _turning_film(speed, curvature=True, spin=0.0):
    """Two rows of water moving at ``speed`` along the inside of a circular wall of three layers
    (turning counter-clockwise at ``spin`` [rad/s])."""
    count = int(round(2.0 * np.pi * R / DP))
    wall, inward = _rings([R + (k + 0.5) * DP for k in range(3)], count)
    water, towards = _rings([R - 0.5 * DP, R - 1.5 * DP], count)
    along = np.stack([towards[:, 1], -towards[:, 0]], 1)  # counter-clockwise tangent
    scene = Scene(dim=2, dp=DP, domain_lo=(-R - 6 * DP, -R - 6 * DP), domain_hi=(R + 6 * DP, R + 6 * DP))
    scene.add_fluid(water, speed * along)
    scene.add_body("wall", wall, inward, motion=Motion.rotation(spin) if spin else None)
    p, x = _wall_pressure(scene, Physics(gravity=(0.0, 0.0, 0.0), wall_curvature=curvature, **PHYSICS))
    first = np.abs(np.linalg.norm(x, axis=1) - (R + 0.5 * DP)) < 0.1 * DP
    return p[first]


def test_a_turning_film_loads_its_wall_as_its_centripetal_acceleration_in_gravity_would():
    """Wall pressure of the turning film against the same film at rest on a flat wall under the
    gravity V^2/R: equal within the curvature's change across the layers (2 % here) and the
    arc's lattice against the rows'; without the term the turning film loads the wall with
    nothing (its own pressure is zero, the density the reference)."""
    turning = _turning_film(V).mean()
    width = 40 * DP
    wall = _rows([-(k + 0.5) * DP for k in range(3)], 2 * width)
    water = _rows([0.5 * DP, 1.5 * DP], width)
    scene = Scene(dim=2, dp=DP, domain_lo=(-width, -6 * DP), domain_hi=(width, 6 * DP))
    scene.add_fluid(water, np.zeros_like(water))
    scene.add_body("floor", wall, np.tile([0.0, 1.0], (len(wall), 1)))
    p, x = _wall_pressure(scene, Physics(gravity=(0.0, -V**2 / R, 0.0), **PHYSICS))
    resting = p[(np.abs(x[:, 1] + 0.5 * DP) < 0.1 * DP) & (np.abs(x[:, 0]) < 0.25 * width)].mean()
    assert resting > 0.0
    assert turning == pytest.approx(resting, rel=0.04)
    assert np.abs(_turning_film(V, curvature=False)).max() == 0.0


def test_the_load_grows_as_the_square_of_the_speed_and_vanishes_at_rest():
    """u_t^T G u_t is quadratic in the speed; water at rest on the curved wall reads what it
    reads without the option, bit for bit."""
    assert _turning_film(2.0 * V).mean() == pytest.approx(4.0 * _turning_film(V).mean(), rel=1e-4)
    np.testing.assert_array_equal(_turning_film(0.0), _turning_film(0.0, curvature=False))


@pytest.mark.parametrize("wall_speed", [0.5 * V, -0.5 * V, V])
def test_a_turning_wall_loads_its_film_as_a_still_one_under_the_same_flow(wall_speed):
    """The same water (speed V along the ring) on a ring turning at Omega = wall_speed / R: its
    acceleration V^2 / R is the wall's Omega^2 R (eq. 27's a_w), plus the relative flow's
    w^2 / R on the wall standing still in its frame, plus Coriolis' 2 Omega w, w = V - Omega R;
    the wall's pressure is that of the still ring, within the fitted curvature's error (1 %,
    as on the cylinders below: the still ring takes all its load from the fit, the turning one
    part of it from a_w). Without Coriolis' term it would miss 2 Omega w / (V^2 / R) = 0.5,
    -1.5 and 0 of the load."""
    still = _turning_film(V)
    turning = _turning_film(V, spin=wall_speed / R)
    np.testing.assert_allclose(turning, still, rtol=0.01)


def test_a_moving_bodys_curvature_turns_with_it():
    """After the ring has turned by 1 rad, each wall particle's G still reads -1/r along the
    ring's tangent at its new place and 0 along the radius (a stale G would read
    -sin^2(1) / r = -0.71 / r there)."""
    count = int(round(2.0 * np.pi * R / DP))
    wall, inward = _rings([R + (k + 0.5) * DP for k in range(3)], count)
    water, _ = _rings([R - 0.5 * DP], count // 4)
    scene = Scene(dim=2, dp=DP, domain_lo=(-R - 6 * DP, -R - 6 * DP), domain_hi=(R + 6 * DP, R + 6 * DP))
    scene.add_fluid(water[: count // 8])
    spin = 20.0  # rad/s
    scene.add_body("wall", wall, inward, motion=Motion.rotation(spin))
    solver = Solver(scene, Physics(gravity=(0.0, 0.0, 0.0), wall_curvature=True, **PHYSICS), device="cpu")
    solver.t.assign(np.array([1.0 / spin]))
    solver._move_bodies(0.0)
    walls = solver.kind.numpy() == 0
    x = solver.pos.numpy()[walls, :2]
    d, o = solver.curvature_diagonal.numpy()[walls], solver.curvature_off_diagonal.numpy()[walls]
    r = np.linalg.norm(x, axis=1)
    radial = x / r[:, None]
    tangent = np.stack([-radial[:, 1], radial[:, 0]], 1)

    def form(u):
        return d[:, 0] * u[:, 0] ** 2 + d[:, 1] * u[:, 1] ** 2 + 2.0 * o[:, 0] * u[:, 0] * u[:, 1]

    np.testing.assert_allclose(form(tangent) * r, -1.0, atol=0.02)
    np.testing.assert_allclose(form(radial) * r, 0.0, atol=0.02)
    np.testing.assert_allclose(solver.body_spin.numpy()[solver.kind.numpy()[walls]], np.tile([0.0, 0.0, spin], (walls.sum(), 1)), rtol=1e-6)


def test_curvature_of_cylinders_a_sphere_and_a_plane():
    """Estimated from the normals of three wall layers: u^T G u = -|u|^2 / r for a tangent u at
    radius r of a cylinder or a sphere with the fluid inside (+ with it outside), 0 along the
    cylinder's axis and on a plane, and clipped where the normals turn faster than allowed."""
    h2 = 2.6 * DP
    rng = np.random.default_rng(0)
    z = np.arange(-10 * DP, 10 * DP, DP)
    count = int(round(2.0 * np.pi * R / DP))
    ring, inward = _rings([R + (k + 0.5) * DP for k in range(3)], count)
    cyl = np.concatenate([np.column_stack([ring, np.full(len(ring), zz)]) for zz in z])
    normals = np.concatenate([np.column_stack([inward, np.zeros(len(ring))]) for _ in z])
    for side in (1.0, -1.0):  # fluid inside (normals inwards), then outside
        d, o = wall_curvature(cyl, side * normals, h2, 1.0 / h2)
        mid = np.abs(cyl[:, 2]) < 5 * DP
        r = np.linalg.norm(cyl[:, :2], axis=1)
        t = np.column_stack([-cyl[:, 1], cyl[:, 0], np.zeros(len(cyl))]) / r[:, None]
        form = d[:, 0] * t[:, 0] ** 2 + d[:, 1] * t[:, 1] ** 2 + 2 * o[:, 0] * t[:, 0] * t[:, 1]
        np.testing.assert_allclose((form * r)[mid], -side, atol=0.01)
        np.testing.assert_allclose(d[mid, 2], 0.0, atol=1e-9)
    # a sphere of radius R, fluid inside: both tangential curvatures -1/r
    k = np.arange(40000)
    phi, cos_t = k * np.pi * (3.0 - np.sqrt(5.0)), 1.0 - 2.0 * (k + 0.5) / len(k)
    unit = np.column_stack([np.sqrt(1 - cos_t**2) * np.cos(phi), np.sqrt(1 - cos_t**2) * np.sin(phi), cos_t])
    shell = np.concatenate([(R + (j + 0.5) * 1.5 * DP) * unit for j in range(3)])
    support = 2.5 * 1.5 * DP * 2
    d, o = wall_curvature(shell, -np.concatenate([unit] * 3), support, 1.0 / support)
    g = np.zeros((len(shell), 3, 3))
    g[:, [0, 1, 2], [0, 1, 2]] = d
    g[:, 0, 1] = g[:, 1, 0] = o[:, 0]
    g[:, 0, 2] = g[:, 2, 0] = o[:, 1]
    g[:, 1, 2] = g[:, 2, 1] = o[:, 2]
    r = np.linalg.norm(shell, axis=1)
    inner = r < R + 1.0 * 1.5 * DP
    trace = np.trace(g, axis1=1, axis2=2) * r
    np.testing.assert_allclose(trace[inner], -2.0, atol=0.05)
    # a plane: no curvature; a fold of the normals by 90 degrees: clipped to the limit
    plane = np.column_stack([rng.uniform(-0.05, 0.05, (3000, 2)), rng.uniform(-3 * DP, 0, 3000)])
    d, o = wall_curvature(plane, np.tile([0.0, 0.0, 1.0], (3000, 1)), h2, 1.0 / h2)
    assert np.abs(d).max() < 1e-9 and np.abs(o).max() < 1e-9
    fold = _rows([-(k + 0.5) * DP for k in range(3)], 20 * DP)
    fold = np.column_stack([fold, np.zeros(len(fold))])
    normals = np.where((fold[:, 0] < 0)[:, None], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0])
    d, o = wall_curvature(fold, normals, h2, 1.0 / h2)
    assert np.abs(d).max() <= 1.0 / h2 + 1e-12 and np.abs(d).max() > 0.5 / h2


def test_settings_that_cannot_carry_the_term_are_refused():
    """DBC walls have no extrapolated pressure."""
    with pytest.raises(SettingsError, match="wall_curvature needs walls = 'adami'"):
        Physics(c0=10.0, walls="dbc", wall_curvature=True)
    with pytest.raises(SettingsError, match="wall_curvature must be true or false"):
        Physics(c0=10.0, wall_curvature=1)
