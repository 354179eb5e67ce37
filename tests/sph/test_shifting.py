"""Particle shifting with free-surface detection (:mod:`sph.shifting`, Sun et al. 2017).

What it must do exactly: leave a regular lattice where it is, find its surface (lambda about 1
in the bulk, about 1/2 on a plane surface, below 0.4 at a corner) and move surface particles
only along the surface; what it is for: undo the disorder of a shaken lattice; what it must not
break: hydrostatic rest in a tank, with the walls where they were.
"""

import numpy as np

from sph import ArtificialViscosity, ParticleShifting, Physics, Scene, Solver
from tests.sph.scenes import hydrostatic_scene, lattice

DP = 0.02
SIDE = 0.4
STILL = dict(c0=10.0, u_max=1.0, gravity=(0.0, 0.0, 0.0), viscosity=ArtificialViscosity(0.0), shifting=ParticleShifting())


def _shifted(points, passes=1):
    """The solver after ``passes`` shifting passes alone (no time step) on a free patch of water."""
    scene = Scene(dim=2, dp=DP, domain_lo=(-0.2, -0.2), domain_hi=(SIDE + 0.2, SIDE + 0.2))
    scene.add_fluid(points)
    solver = Solver(scene, Physics(**STILL), device="cpu")
    for _ in range(passes):
        solver.cells.sort(solver.pos, solver.kind, solver._sorted, solver.health_count, solver.health_first)
        solver._shift()
    return solver


def _by_pid(solver, array):
    return array.numpy()[np.argsort(solver.pid.numpy())]


def test_a_regular_lattice_stays_and_its_surface_is_found():
    pts = lattice((0.0, 0.0), (SIDE, SIDE), DP)
    solver = _shifted(pts)
    lam = _by_pid(solver, solver.shift_lambda)
    moved = _by_pid(solver, solver.pos)[:, :2] - pts
    bulk = np.all((pts > 0.1) & (pts < SIDE - 0.1), axis=1)
    assert lam[bulk].min() > 0.95
    assert np.abs(moved[bulk]).max() < 1e-6 * DP  # the sum vanishes on the lattice
    corner = np.all((pts < DP) | (pts > SIDE - DP), axis=1)
    assert lam[corner].max() < 0.4 and np.abs(moved[corner]).max() == 0.0  # splash-like: not moved
    bottom = (pts[:, 1] < DP) & (pts[:, 0] > 0.1) & (pts[:, 0] < SIDE - 0.1)
    assert np.all((lam[bottom] > 0.4) & (lam[bottom] < 0.6))  # a plane surface: about 1/2
    assert np.abs(moved[bottom, 1]).max() < 1e-6 * DP  # along the surface only


def test_shifting_undoes_the_disorder_of_a_shaken_lattice():
    pts = lattice((0.0, 0.0), (SIDE, SIDE), DP)
    noisy = pts + np.random.default_rng(7).uniform(-0.15, 0.15, pts.shape) * DP
    bulk = np.all((pts > 0.1) & (pts < SIDE - 0.1), axis=1)

    def disorder(x):
        # rms of the distance to the nearest neighbour against dp, over the bulk
        d = np.linalg.norm(x[bulk][:, None, :] - x[None, :, :], axis=2)
        d[d == 0.0] = np.inf
        return np.sqrt(np.mean((d.min(axis=1) - DP) ** 2))

    before = disorder(noisy)
    shaken = _shifted(noisy, passes=60)
    after = disorder(_by_pid(shaken, shaken.pos)[:, :2])
    # 60 passes of a relaxation of about 8 % each (CFL Ma (2h)^2 |sum| against the noise)
    assert after < 0.35 * before, (before, after)


def test_hydrostatic_tank_with_shifting_stays_at_rest_with_its_walls():
    scene, c0 = hydrostatic_scene(2, 0.02, depth=0.2, width=0.2)
    solver = Solver(scene, Physics(c0=c0, shifting=ParticleShifting()), device="cpu")
    walls_before = solver.fields()
    solver.run(0.3)
    f = solver.fields()
    g, depth = 9.81, 0.2
    assert np.array_equal(f.position[~f.fluid], walls_before.position[~walls_before.fluid])
    # at rest by the hydrostatic case's criterion, 0.05 sqrt(g H) (measured: 0.044; without
    # shifting 0.010, the excess at the two corners where the free surface meets the walls)
    assert np.linalg.norm(f.velocity[f.fluid], axis=1).max() < 0.05 * np.sqrt(g * depth)
    y = f.position[f.fluid, 1]
    deep = y < 0.25 * depth
    assert np.abs(f.pressure[f.fluid][deep] - 1000.0 * g * (depth - y[deep])).max() < 0.03 * 1000.0 * g * depth
