"""Precision of the engine on stiff runs, and its float32 state against float64 references.

What the engine stores in which precision (sph/solver.py, sph/integrator.py): positions, the
time, the time step and the body loads in float64; velocities, densities, pressures, masses and
every rate (accelerations, density rates) in float32. There is no all-float64 mode (the kernels
are written for float32 fields), so these tests compare the engine with float64 solutions
computed independently in NumPy, with tolerances derived from where the float32 rounding enters.

A stiff run: c0 = 1600 m/s (c0/U = 40 for a 40 m/s jet) at dp = 50 um gives the adaptive
dt = CFL h / c0 = 1.06e-8 s. Water drifting at 1e-4 m/s then moves 1.06e-12 m a step; on
coordinates of 1 m a float32 position (spacing 1.2e-7 m) would not move at all, a float64 one
(spacing 2.2e-16 m) keeps the increment to 2e-4 of itself. The float32 state has the same
problem with small increments of large values: a density change below half a float32 spacing of
rho0 (3.05e-5 kg/m^3 at 1000 kg/m^3) and a velocity change below half a spacing of the speed
(1.9e-6 m/s at 40 m/s) are rounded away at every step; the two ``xfail`` tests below measure
it (reported to the lead: storing the density as rho - rho0, or compensated sums, would keep
them).
"""

import numpy as np
import pytest

from sph import ArtificialViscosity, DensityDiffusion, Physics, Scene, Solver
from tests.sph.scenes import lattice

DP = 5.0e-5
"""Particle spacing of the stiff runs [m]."""
C0 = 1600.0
"""Speed of sound of the stiff runs [m/s]: 40 U for U = 40 m/s."""
DRIFT = 1.0e-4
"""Slow drift speed [m/s]."""
ORIGIN = np.array([1.0, 0.5])
"""Corner of the water patch [m]: coordinates of order 1 m, where float32 would lose the drift."""
EPS32 = float(np.finfo(np.float32).eps)


def stiff_patch(velocities, n=12):
    """A free n x n patch of water at ORIGIN (no walls, no gravity) with the stiff scheme;
    ``velocities`` is one vector or a function of the positions."""
    pts = ORIGIN + lattice((0.0, 0.0), (n * DP, n * DP), DP)
    scene = Scene(dim=2, dp=DP, domain_lo=tuple(ORIGIN - 20 * DP), domain_hi=tuple(ORIGIN + (n + 20) * DP))
    scene.add_fluid(pts, velocities(pts) if callable(velocities) else np.broadcast_to(velocities, pts.shape))
    physics = Physics(c0=C0, gravity=(0.0, 0.0, 0.0), viscosity=ArtificialViscosity(0.02), density_diffusion=DensityDiffusion(0.1))
    return Solver(scene, physics, device="cpu"), pts


def test_stiff_run_keeps_slowly_drifting_water_moving_at_its_speed():
    solver, _ = stiff_patch(np.array([DRIFT, 0.0]))
    f0 = solver.fields()
    solver.run_steps(4000)
    f1 = solver.fields()
    t = solver.time
    dt = solver.body_loads().dt
    assert 1.0e-8 < dt.min() <= dt.max() < 1.1e-8  # the stiff time step, CFL h / c0
    drift32 = float(np.float32(DRIFT))  # the stored velocity
    moved = f1.position[:, :2] - f0.position[:, :2]
    # each of the 4000 float64 additions rounds by at most half a spacing of the coordinate
    rounding = solver.steps * np.spacing(f1.position[:, 0].max()) / 2.0
    assert np.all(np.abs(moved[:, 0] - drift32 * t) <= rounding)
    assert rounding < 2.5e-4 * DRIFT * t
    assert np.all(moved[:, 1] == 0.0)
    # uniform motion: no divergence, no pressure, no force; mass and momentum are kept exactly
    assert np.array_equal(f1.velocity, f0.velocity) and np.array_equal(f1.mass, f0.mass)
    assert np.array_equal(f1.density, f0.density)


def test_stiff_run_conserves_mass_exactly_and_momentum_to_round_off():
    rng = np.random.default_rng(5)
    n = 12
    solver, _ = stiff_patch(lambda pts: np.array([DRIFT, 0.0]) + rng.normal(0.0, 0.3 * DRIFT, pts.shape), n)
    f0 = solver.fields()
    m = f0.mass[:, None]
    p0 = (m * f0.velocity).sum(0)
    x0 = (m * f0.position).sum(0) / m.sum()
    solver.run_steps(3000)
    f1 = solver.fields()
    p1 = (m * f1.velocity).sum(0)
    x1 = (m * f1.position).sum(0) / m.sum()
    assert np.array_equal(f1.mass, f0.mass) and len(f1.pid) == n * n and np.all(f1.fluid)
    assert not np.array_equal(f1.velocity, f0.velocity)  # the pressure and viscous forces act
    # pair forces are antisymmetric; the float32 velocities (relative spacing 1.2e-7) and the
    # float32 sums of the pair terms leave a few float32 roundings of the momentum scale
    # (measured 2.2 eps32 over 3000 steps)
    scale = (m * np.abs(f0.velocity)).sum()
    assert np.all(np.abs(p1 - p0) <= 10.0 * EPS32 * scale)
    # the centre of mass drifts with the total momentum: x_cm(t) = x_cm(0) + (P / M) t
    # (measured 1.8e-6 of the drift)
    expected = x0[:2] + p0[:2] / m.sum() * solver.time
    assert np.all(np.abs(x1[:2] - expected) <= 1e-5 * DRIFT * solver.time)


def test_free_fall_float32_velocities_against_the_float64_solution():
    """A patch thrown upwards under gravity, no internal forces (uniform velocity: no
    divergence, no pressure, no viscous force; density diffusion off, whose Fourtakas form would
    react to the hydrostatic part of a uniform density). The symplectic step is exact for a
    constant acceleration, x = x0 + v0 t + g t^2 / 2 with any step sequence, so the float64
    analytic solution is the float64 reference of the discrete scheme; the engine's only error is
    the float32 velocity: each step rounds v (relative 2^-24) and casts dt to float32 (relative
    2^-24, the same each step), and a velocity error made at step k moves the position for the
    rest of the run, so |x - x_exact| <= n eps32 |v|_max t."""
    dp = 0.01
    pts = lattice((0.0, 0.0), (8 * dp, 8 * dp), dp) + np.array([0.3, 0.2])
    v0 = np.array([0.5, 2.0])
    g = np.array([0.0, -9.81])
    scene = Scene(dim=2, dp=dp, domain_lo=(-1.0, -1.0), domain_hi=(2.0, 2.0))
    scene.add_fluid(pts, v0)
    solver = Solver(scene, Physics(c0=20.0, gravity=(0.0, -9.81, 0.0), density_diffusion=None), device="cpu")
    solver.run(0.3, output_every=0.05)
    f = solver.fields()
    t = solver.time
    exact = pts + v0 * t + 0.5 * g * t**2
    error = np.abs(f.position[:, :2] - exact)
    v_max = float(np.linalg.norm(v0) + 9.81 * t)
    bound = solver.steps * EPS32 * v_max * t
    assert solver.steps > 500
    assert error.max() <= bound
    assert np.allclose(f.velocity[:, :2], v0 + g * t, rtol=0.0, atol=solver.steps * EPS32 * v_max)
    # all particles fall alike: the spread of the error is that of the float64 positions only
    assert np.ptp(f.position[:, :2] - pts, axis=0).max() < 1e-12


FLOAT32_LOSS = "float32 state: increments below half a float32 spacing are rounded away at every step (sph/integrator.py)"


@pytest.mark.xfail(strict=True, reason=FLOAT32_LOSS)
def test_stiff_run_keeps_a_slow_compression_in_the_density():
    """Uniform compression v = -eps (x - xc), eps = 1/s, of a 24 x 24 patch for 20 stiff steps:
    by continuity the density rises by 2 eps rho0 t = 4.2e-4 kg/m^3 (7 float32 spacings of 1000)
    in the interior, which the relief from the free surface (0.2 h a step) does not reach in 20
    steps. Each step's increment, 2.1e-5 kg/m^3, is below half a spacing: the engine's density
    does not move (measured 0)."""
    n, eps = 24, 1.0
    solver, pts = stiff_patch(lambda pts: -eps * (pts - pts.mean(axis=0)), n)
    centre = pts.mean(axis=0)
    solver.run_steps(20)
    inner = np.all(np.abs(pts - centre) < 4 * DP, axis=1)
    rise = solver.fields().density[inner] - 1000.0
    assert np.all(np.abs(rise - 2.0 * eps * 1000.0 * solver.time) <= 2.0 * np.spacing(np.float32(1000.0)))


@pytest.mark.xfail(strict=True, reason=FLOAT32_LOSS)
def test_stiff_run_keeps_gravity_on_a_fast_jet():
    """Water moving down at 40 m/s under gravity, dt = 1.06e-8 s: g dt = 1.0e-7 m/s a step, below
    half the float32 spacing at 40 m/s (1.9e-6); after 300 steps v should be 40 + g t (8
    spacings beyond 40 m/s); the engine's stays at 40 m/s exactly."""
    pts = ORIGIN + lattice((0.0, 0.0), (4 * DP, 4 * DP), DP)
    scene = Scene(dim=2, dp=DP, domain_lo=(0.9, 0.0), domain_hi=(1.1, 0.6))
    scene.add_fluid(pts, np.array([0.0, -40.0]))
    solver = Solver(scene, Physics(c0=C0, gravity=(0.0, -9.81, 0.0), density_diffusion=None), device="cpu")
    solver.run_steps(300)
    speed = -solver.fields().velocity[:, 1]
    assert np.all(np.abs(speed - (40.0 + 9.81 * solver.time)) <= 2.0 * np.spacing(np.float32(40.0)))
