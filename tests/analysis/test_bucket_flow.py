"""Film thickness, outflow angle, wall pressure on a curve and probe geometry, on particle sets of known answer."""

from types import SimpleNamespace

import numpy as np
import pytest

from analysis.film import film_thickness
from analysis.outflow import deflection_angle, outflow_angle
from analysis.probes import interpolate, points_on_line, points_on_plane
from analysis.wall_pressure import mean_at, particles_along_curve


def layer(dim, depth_layers, dp=0.01, wall_layers=4, n=24):
    """A flat water layer ``depth_layers`` spacings deep on a wall of ``wall_layers`` layers (y < 0)."""
    g = (np.arange(n) + 0.5) * dp
    heights = (np.arange(-wall_layers, depth_layers) + 0.5) * dp
    axes = [g, heights] if dim == 2 else [g, heights, g]
    grids = np.meshgrid(*axes, indexing="ij")
    pos = np.stack([a.ravel() for a in grids], axis=1)
    pos = np.pad(pos, ((0, 0), (0, 3 - dim)))
    count = len(pos)
    return SimpleNamespace(dim=dim, position=pos, density=np.full(count, 1e3), mass=np.full(count, 1e3 * dp**dim),
                           kind=np.where(pos[:, 1] < 0.0, 0, -1))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("depth", [3, 6, 12])
def test_film_thickness_of_a_flat_layer_is_its_depth(dim, depth):
    dp = 0.01
    f = layer(dim, depth, dp)
    centre = 12 * dp
    station = [[centre, 0.0]] if dim == 2 else [[centre, 0.0, centre]]
    normal = [[0.0, 1.0]] if dim == 2 else [[0.0, 1.0, 0.0]]
    t = film_thickness(f, station, normal, 1.7 * dp, kinds=(-1, 0), max_thickness=20 * dp)
    # the surface of a lattice lies half a spacing beyond its last row, where S = 1/2 by symmetry
    # of the kernel; the lattice's quadrature error of S moves the crossing by well under dp/4
    assert t[0] == pytest.approx(depth * dp, abs=0.25 * dp)


def test_film_thickness_is_zero_on_a_dry_wall_and_capped_above_max():
    dp = 0.01
    f = layer(2, 0, dp)
    assert film_thickness(f, [[0.12, 0.0]], [[0.0, 1.0]], 1.7 * dp, kinds=(-1, 0), max_thickness=0.1)[0] == 0.0
    deep = layer(2, 30, dp)
    assert film_thickness(deep, [[0.12, 0.0]], [[0.0, 1.0]], 1.7 * dp, kinds=(-1, 0), max_thickness=0.1)[0] == 0.1


def test_outflow_angle_of_a_synthetic_stream_with_strays():
    rng = np.random.default_rng(3)
    beta = np.radians(rng.normal(142.0, 1.5, 400))
    speed = rng.normal(19.0, 0.5, 400)
    v = np.stack([speed * np.sin(beta), -speed * np.cos(beta), rng.normal(0.0, 3.0, 400)], axis=1)
    strays = np.stack([rng.uniform(-5, 5, 20), rng.uniform(-5, 5, 20), np.zeros(20)], axis=1)  # slow spray
    flung = np.array([[15.0, 0.0, 0.0]] * 10)  # fast, at 90 deg
    o = outflow_angle(np.vstack([v, strays, flung]), [0.0, -1.0, 0.0], plane_normal=[0.0, 0.0, 1.0])
    # mean of 400 normal samples of sigma 1.5 deg: standard error 0.075 deg; the 3-MAD rule cuts
    # the tails beyond 3 sigma (0.3 % of the stream), which moves the mean by far less
    assert o.angle_deg == pytest.approx(142.0, abs=0.3)
    assert o.spread_deg == pytest.approx(1.5, abs=0.2)
    assert o.excluded >= 30 and o.used >= 390
    # the sideways component along the plane normal does not count as deflection
    assert deflection_angle([[0.0, 1.0, 50.0]], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0])[0] == pytest.approx(180.0)


def test_outflow_angle_of_an_empty_gate_is_nan():
    o = outflow_angle(np.empty((0, 2)), [0.0, -1.0])
    assert np.isnan(o.angle_deg) and o.used == 0


def test_particles_along_a_circle_carry_the_angle_of_their_closest_point():
    theta = np.radians(np.linspace(0.0, 180.0, 361))
    curve = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    pts = np.array([[1.02 * np.cos(0.5), 1.02 * np.sin(0.5)], [0.0, 0.5]])
    s = particles_along_curve(pts, curve, np.degrees(theta), 0.05, resolution=1e-3)
    assert s.index.tolist() == [0]
    assert s.parameter[0] == pytest.approx(np.degrees(0.5), abs=0.1)
    assert s.distance[0] == pytest.approx(0.02, abs=1e-3)
    assert mean_at([10.0, 11.0, 30.0], [1.0, 3.0, 5.0], [10.5], 1.0)[0] == 2.0


@pytest.mark.parametrize("dim", [2, 3])
def test_quadratic_field_converges_at_second_order(dim):
    """Linear MLS reproduces a quadratic field up to O(h^2): halving dp quarters the error."""
    errors = []
    for n, dp in ((12, 0.02), (24, 0.01)):
        g = (np.arange(n) + 0.5) * dp
        grids = np.meshgrid(*([g] * dim), indexing="ij")
        pos = np.pad(np.stack([a.ravel() for a in grids], axis=1), ((0, 0), (0, 3 - dim)))
        x = pos[:, :dim]
        f = SimpleNamespace(dim=dim, position=pos, density=np.full(len(pos), 1e3), mass=np.full(len(pos), 1e3 * dp**dim),
                            kind=np.full(len(pos), -1), pressure=(x**2).sum(axis=1) * 1e4)
        probe = np.full((1, dim), 0.1237)
        exact = 1e4 * dim * 0.1237**2
        errors.append(abs(interpolate(f, probe, 1.7 * dp).value[0] - exact))
    order = np.log2(errors[0] / errors[1])
    assert order == pytest.approx(2.0, abs=0.3)


def test_probe_lines_and_planes():
    line = points_on_line([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 11)
    assert line.shape == (11, 3) and line[5].tolist() == [0.0, 0.0, 0.5]
    plane = points_on_plane((-0.08, -0.05, 0.0), (1.4e-3, 0.0, 0.0), (0.0, 1e-3, 0.0), 101, 101)
    assert plane.shape == (10201, 3)
    assert plane[-1] == pytest.approx([-0.08 + 0.14, 0.05, 0.0])
