"""Solver.slots_for tells the particle slots a solver allocates before it is built."""

import pytest

from sph import Inlet, Physics, Profile, Scene, Solver
from tests.sph.scenes import lattice, tank_walls

PHYSICS = Physics(c0=20.0, gravity=(0.0, 0.0, 0.0))


def _tank(dim):
    dp = 0.02
    scene = Scene(dim=dim, dp=dp, domain_lo=(-0.1,) * dim, domain_hi=(0.3,) * dim)
    scene.add_fluid(lattice((0.0,) * dim, (0.1,) * dim, dp))
    walls, normals = tank_walls((0.0,) * dim, (0.2,) * dim, dp)
    scene.add_body("tank", walls, normals)
    return scene


def _jet(dim, symmetry_axis=None, layers=None):
    dp = 0.01
    lo = (-0.2, -0.2, 0.0 if symmetry_axis == 2 else -0.2)[:dim]
    scene = Scene(dim=dim, dp=dp, domain_lo=lo, domain_hi=(0.5, 0.2, 0.2)[:dim], symmetry_axis=symmetry_axis)
    scene.add_fluid(lattice((0.1, 0.05, 0.05)[:dim], (0.15, 0.1, 0.1)[:dim], dp))
    inlet = Inlet(centre=(0.0, 0.0, 0.0)[:dim], direction=(1.0, 0.0, 0.0)[:dim], diameter=0.06, profile=Profile.uniform(3.0), layers=layers)
    scene.add_inlet(inlet, duration=0.05)
    scene.add_outlet((0.4, 0.0, 0.0), (1.0, 0.0, 0.0))
    return scene


@pytest.mark.parametrize(
    "scene",
    [_tank(2), _tank(3), _jet(2), _jet(3), _jet(3, symmetry_axis=2), _jet(2, layers=2)],
    ids=["tank-2d", "tank-3d", "jet-2d", "jet-3d", "half-jet-3d", "jet-2d-own-layers"],
)
@pytest.mark.parametrize("h_over_dp", [1.3, 1.7, 2.0])
def test_slots_for_equals_the_solvers_allocation(scene, h_over_dp):
    physics = PHYSICS.replace(h_over_dp=h_over_dp)
    solver = Solver(scene, physics, cpu_threads=1)
    assert Solver.slots_for(scene, physics) == solver.n
    assert len(solver.kind.numpy()) == solver.n


def test_inlet_scenes_reserve_slots_for_the_fluid_they_create():
    scene = _jet(3)
    solver = Solver(scene, PHYSICS, cpu_threads=1)
    assert solver.n_initial > scene.n_fluid + scene.n_boundary  # the buffer
    assert Solver.slots_for(scene, PHYSICS) > solver.n_initial  # and the reserve behind it
    tank = _tank(2)
    assert Solver.slots_for(tank, PHYSICS) == tank.n_fluid + tank.n_boundary
