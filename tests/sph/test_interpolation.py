"""Device interpolation of the fluid at points (:mod:`sph.interpolation`, :meth:`sph.Solver.interpolate`).

The linear moving-least-squares fit reproduces a linear field exactly whatever the arrangement,
also where the support is cut by the free surface, so the tests hold it to float32 round-off on
a jittered block; the host probe of :mod:`analysis.probes` computes the same fit in float64 and
must agree; a point in air reads empty; a few scattered particles fall back to the Shepard mean,
exact for a constant; at a plane of symmetry the mirror images complete the support as the whole
block would.
"""

import numpy as np
import pytest

from analysis.probes import interpolate as host_interpolate
from sph import Physics, Scene, Solver
from tests.sph.scenes import lattice

DP = 0.02
PHYSICS = Physics(c0=20.0, gravity=(0.0, 0.0, 0.0))
GRAD_V = np.array([[0.5, -1.0, 0.0], [2.0, 0.25, 0.0], [0.0, 0.0, 0.0]])  # dv/dx [1/s]
GRAD_RHO = np.array([3.0, -2.0, 0.0])  # drho/dx [kg/m^4]


def _block(dim, lo, hi, jitter=0.15, seed=3):
    """A jittered lattice block whose velocity and density are linear fields."""
    rng = np.random.default_rng(seed)
    pts = lattice(lo, hi, DP)
    pts = pts + rng.uniform(-jitter, jitter, pts.shape) * DP
    x = np.pad(pts, ((0, 0), (0, 3 - dim)))
    vel = 1.0 + x @ GRAD_V.T
    rho = 1000.0 + x @ GRAD_RHO
    return pts, vel[:, :dim], rho


def _solver(dim, pts, vel, rho, lo, hi, physics=PHYSICS, **scene):
    sc = Scene(dim=dim, dp=DP, domain_lo=lo, domain_hi=hi, **scene)
    sc.add_fluid(pts, velocities=vel, densities=rho)
    return Solver(sc, physics, device="cpu", cpu_threads=2)


@pytest.fixture(scope="module")
def block_2d():
    lo, hi = (0.0, 0.0), (0.4, 0.3)
    pts, vel, rho = _block(2, lo, hi)
    return _solver(2, pts, vel, rho, (-0.1, -0.1), (0.5, 0.4))


def test_a_linear_field_is_read_exactly_in_the_bulk_and_at_the_free_surface(block_2d):
    points = np.array([[0.2, 0.15], [0.13, 0.21], [0.2, 0.295], [0.005, 0.1], [0.395, 0.005]])  # bulk, bulk, top, left, corner
    r = block_2d.interpolate(points, min_shepard=0.1)
    x = np.pad(points, ((0, 0), (0, 1)))
    assert r.linear.all()
    np.testing.assert_allclose(r.velocity[:, :2], (1.0 + x @ GRAD_V.T)[:, :2], atol=2e-5)
    assert not r.velocity[:, 2].any()
    np.testing.assert_allclose(r.density, 1000.0 + x @ GRAD_RHO, rtol=2e-6)
    assert r.shepard[0] == pytest.approx(1.0, abs=0.05)  # a full support
    assert 0.2 < r.shepard[2] < 0.7  # cut by the free surface


def test_it_agrees_with_the_host_probe(block_2d):
    points = np.array([[0.21, 0.11], [0.37, 0.28], [0.05, 0.02]])
    r = block_2d.interpolate(points)
    f = block_2d.fields()
    s = block_2d.scheme
    f.pressure = s.b * ((f.density / s.rho0) ** s.gamma - 1.0)  # the equation of state, as the device applies it
    h = PHYSICS.h_over_dp * DP
    eos_resolution = s.gamma * s.b * np.finfo(np.float32).eps  # float32 (rho/rho0)^7 - 1 near 1 [Pa]
    np.testing.assert_allclose(r.pressure, host_interpolate(f, points, h, "pressure").value, rtol=1e-5, atol=eos_resolution)
    np.testing.assert_allclose(r.shepard, host_interpolate(f, points, h, "pressure").shepard, rtol=1e-5)


def test_a_point_in_air_reads_empty(block_2d):
    r = block_2d.interpolate([[0.45, 0.35], [2.0, 2.0]])  # beyond the block; beyond the domain
    assert np.isnan(r.velocity).all() and np.isnan(r.density).all() and np.isnan(r.pressure).all()
    assert r.shepard[1] == 0.0 and r.shepard[0] < 0.5


def test_a_spray_falls_back_to_the_shepard_mean():
    pts = np.array([[0.0, 0.0], [0.012, 0.003]])
    s = _solver(2, pts, np.array([[2.0, -1.0]] * 2), np.full(2, 1003.0), (-0.2, -0.2), (0.2, 0.2))
    r = s.interpolate([[0.006, 0.0]], min_shepard=0.0)
    assert not r.linear[0]
    np.testing.assert_allclose(r.velocity[0], [2.0, -1.0, 0.0], atol=1e-6)
    assert r.density[0] == pytest.approx(1003.0, rel=1e-7)


def test_mirror_images_complete_the_support_at_a_symmetry_plane():
    """A 3D block cut in half by the plane z = 0 with a velocity symmetric about it reads what
    the whole block reads at points near the plane."""
    lo, hi = (0.0, 0.0, -0.1), (0.16, 0.16, 0.1)
    pts = lattice(lo, hi, DP)
    x = pts.copy()
    vel = np.stack([1.0 + 2.0 * x[:, 0], -0.5 + x[:, 1], 3.0 * x[:, 2]], axis=1)  # v_z odd in z
    rho = 1000.0 + 5.0 * x[:, 0]
    whole = _solver(3, pts, vel, rho, (-0.1, -0.1, -0.2), (0.3, 0.3, 0.2))
    keep = pts[:, 2] > 0.0
    half = _solver(3, pts[keep], vel[keep], rho[keep], (-0.1, -0.1, 0.0), (0.3, 0.3, 0.2), symmetry_axis=2)
    points = np.array([[0.08, 0.07, 0.005], [0.05, 0.11, 0.02], [0.08, 0.08, 0.09]])
    a, b = whole.interpolate(points), half.interpolate(points)
    np.testing.assert_allclose(b.velocity, a.velocity, atol=2e-5)
    np.testing.assert_allclose(b.density, a.density, rtol=1e-6)
    np.testing.assert_allclose(b.shepard, a.shepard, rtol=1e-4)


def test_bad_points_are_refused(block_2d):
    with pytest.raises(ValueError, match="interpolation points"):
        block_2d.interpolate([[0.1, np.nan]])
    with pytest.raises(ValueError, match="interpolation points"):
        block_2d.interpolate([[0.1, 0.2, 0.3, 0.4]])


def test_the_point_loop_in_two_passes_reads_what_one_pass_reads():
    """``Physics.row_masks`` (the GPU's loop) on points that are no particles, with mirror
    images at a symmetry plane: the same sums in the same order, so the same reading bit for bit."""
    lo, hi = (0.0, 0.0, 0.0), (0.16, 0.16, 0.1)
    pts, vel, rho = _block(3, lo, hi)
    points = np.array([[0.08, 0.07, 0.005], [0.05, 0.11, 0.02], [0.08, 0.08, 0.09], [0.001, 0.15, 0.05]])
    readings = []
    for masks in (False, True):
        solver = _solver(3, pts, vel, rho, (-0.1, -0.1, 0.0), (0.3, 0.3, 0.2), physics=PHYSICS.replace(row_masks=masks), symmetry_axis=2)
        assert solver.scheme.row_masks == masks
        readings.append(solver.interpolate(points, min_shepard=0.1))
    for field in ("velocity", "density", "shepard"):
        np.testing.assert_array_equal(getattr(readings[1], field), getattr(readings[0], field))
