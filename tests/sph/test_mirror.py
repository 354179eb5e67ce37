"""The symmetry plane: half a symmetric flow with its mirror gives the whole flow's answer."""

import numpy as np
import pytest

from sph import Inlet, Physics, Profile, Scene, Solver
from sph.inlets import InletError, inlet_buffer
from sph.scene import SceneError
from tests.sph.scenes import sheared_jet_profile

DP = 0.01
HALF = 3  # layers of the half block on each side of the plane z = 0


def _half_block(seed=3):
    """A jittered fluid block and a floor on the side z > 0, velocities with v_z odd in z."""
    rng = np.random.default_rng(seed)
    g = (np.arange(8) + 0.5) * DP
    x, y, z = np.meshgrid(g, g + 3 * DP, (np.arange(HALF) + 0.5) * DP, indexing="ij")
    fluid = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    fluid += rng.uniform(-0.1, 0.1, fluid.shape) * DP
    vel = np.column_stack([0.3 * np.cos(20 * fluid[:, 1]), -0.2 + 0.1 * fluid[:, 0], 2.0 * fluid[:, 2]])
    vel += rng.uniform(-0.05, 0.05, vel.shape)
    fx, fy, fz = np.meshgrid(np.arange(-3, 11) * DP + 0.5 * DP, (np.arange(3) + 0.5) * DP, (np.arange(HALF + 3) + 0.5) * DP, indexing="ij")
    floor = np.column_stack([fx.ravel(), fy.ravel(), fz.ravel()])
    normals = np.tile([0.0, 1.0, 0.0], (len(floor), 1))
    return fluid, vel, floor, normals


def _mirrored(a):
    """Points or vectors reflected in the plane z = 0."""
    b = a.copy()
    b[:, 2] = -b[:, 2]
    return b


def _run(symmetric: bool, physics: Physics, steps=6):
    fluid, vel, floor, normals = _half_block()
    lo, hi = [-0.05, -0.01, -0.1], [0.15, 0.2, 0.1]
    if symmetric:
        lo[2] = 0.0
        scene = Scene(dim=3, dp=DP, domain_lo=lo, domain_hi=hi, symmetry_axis=2)
        scene.add_fluid(fluid, velocities=vel)
        scene.add_body("floor", floor, normals)
    else:
        scene = Scene(dim=3, dp=DP, domain_lo=lo, domain_hi=hi)
        scene.add_fluid(np.vstack([fluid, _mirrored(fluid)]), velocities=np.vstack([vel, _mirrored(vel)]))
        scene.add_body("floor", np.vstack([floor, _mirrored(floor)]), np.vstack([normals, normals]))
    solver = Solver(scene, physics, device="cpu", cpu_threads=1)
    solver.run_steps(steps)
    return solver, len(fluid)


@pytest.mark.parametrize(
    "physics",
    [
        Physics(c0=10.0, walls="adami", gravity=(0.0, -9.81, 0.0)),
        Physics(c0=10.0, walls="dbc", gravity=(0.0, -9.81, 0.0), xsph=0.5, shepard_every=2, kernel_correction=True),
        Physics(c0=10.0, walls="adami", gravity=(0.0, -9.81, 0.0), integrator="leapfrog"),
    ],
    ids=["adami", "dbc-xsph-shepard-kgc", "adami-leapfrog"],
)
def test_half_domain_with_mirror_matches_the_whole_domain(physics):
    """Six steps of a jittered, moving block on a floor: every particle of the half with the
    mirror ends where its twin of the whole domain does, with the same density, and the floor
    feels the same force. The sums run in another order, so they agree to float32 round-off
    (relative 1e-6 per operation, a few hundred terms), not bit for bit."""
    half, n = _run(True, physics)
    whole, _ = _run(False, physics)
    fh, fw = half.fields(), whole.fields()
    assert half.time == pytest.approx(whole.time, rel=1e-6)
    np.testing.assert_allclose(fh.position[:n], fw.position[:n], atol=1e-7)
    np.testing.assert_allclose(fh.velocity[:n], fw.velocity[:n], atol=2e-4 * np.abs(fw.velocity[:n]).max())
    np.testing.assert_allclose(fh.density[:n], fw.density[:n], rtol=1e-5)
    force_half = half.body_loads().force[-1, 0]
    force_whole = whole.body_loads().force[-1, 0]
    np.testing.assert_allclose(force_half, force_whole, atol=1e-4 * np.abs(force_whole).max())
    assert abs(force_half[2]) < 1e-9  # the force across the plane cancels by construction


@pytest.mark.parametrize("integrator", ["symplectic", "leapfrog"])
def test_a_particle_crossing_the_plane_is_reflected(integrator):
    """A lone particle thrown at the plane comes back with its normal velocity reversed (its
    image pushes it away; what crosses in one step is reflected), and nothing is removed."""
    scene = Scene(dim=3, dp=DP, domain_lo=(-0.1, -0.1, 0.0), domain_hi=(0.1, 0.1, 0.1), symmetry_axis=2)
    scene.add_fluid([[0.0, 0.0, 0.005]], velocities=[[0.0, 0.0, -1.0]])
    solver = Solver(scene, Physics(c0=10.0, gravity=(0.0, 0.0, 0.0), integrator=integrator), device="cpu", cpu_threads=1)
    solver.run(0.02)
    f = solver.fields()
    assert solver.removed == 0
    assert f.position[0, 2] > 0.0
    assert f.velocity[0, 2] > 0.0


def test_half_inlet_carries_half_the_flow():
    """The lattice is centred on the axis with no site on a plane through it; the half keeps half
    the sites and its site volume delivers exactly half the flow."""
    inlet = Inlet(centre=(0.0, 0.5, 0.0), direction=(0.0, -1.0, 0.0), diameter=0.1, profile=sheared_jet_profile(0.05))
    full, r_full, v_full = inlet_buffer(inlet, 3, DP, 2)
    half, r_half, v_half = inlet_buffer(inlet, 3, DP, 2, mirror=(2, 0.0))
    assert len(half) * 2 == len(full) and np.all(half[:, 2] > 0.0)
    flow = lambda r, v: v * np.sum(inlet.profile(r)) / DP / 2  # per layer
    assert flow(r_half, v_half) == pytest.approx(0.5 * flow(r_full, v_full), rel=1e-12)


def test_planes_that_cannot_mirror_are_refused_with_the_reason():
    with pytest.raises(SceneError, match="symmetry plane z = 0 m"):
        Scene(dim=3, dp=DP, domain_lo=(0, 0, 0), domain_hi=(1, 1, 1), symmetry_axis=2).add_fluid([[0.5, 0.5, 0.0]])
    with pytest.raises(SceneError, match="symmetry_axis"):
        Scene(dim=2, dp=DP, domain_lo=(0, 0), domain_hi=(1, 1), symmetry_axis=2)
    inlet = Inlet(centre=(0.0, 0.5, 0.02), direction=(0.0, -1.0, 0.0), diameter=0.1, profile=Profile.uniform(1.0))
    with pytest.raises(InletError, match="off its axis"):
        inlet_buffer(inlet, 3, DP, 2, mirror=(2, 0.0))
