"""A run stopped and resumed from a checkpoint continues exactly as the uninterrupted run."""

import numpy as np
import pytest

from sph import ArtificialViscosity, Inlet, Motion, Physics, Profile, Scene, SceneError, Solver
from tests.sph.scenes import hydrostatic_scene, lattice


def _scene():
    scene, c0 = hydrostatic_scene(2, 0.02, depth=0.2, width=0.2)
    paddle = lattice((0.05, 0.1), (0.07, 0.15), 0.02 / 2) * 1.0
    scene.add_body("paddle", paddle, np.tile([1.0, 0.0], (len(paddle), 1)), motion=Motion.rotation(2.0, centre=(0.1, 0.12, 0.0)))
    scene.add_inlet(Inlet(centre=(0.1, 0.3), direction=(0.0, -1.0), diameter=0.04, profile=Profile.uniform(1.0)), duration=0.2)
    return scene, Physics(c0=c0, viscosity=ArtificialViscosity(0.05))


@pytest.mark.parametrize("integrator", ["symplectic", "leapfrog"])
def test_resumed_run_matches_the_uninterrupted_one(tmp_path, integrator):
    scene, physics = _scene()
    physics = physics.replace(integrator=integrator)
    straight = Solver(scene, physics)
    straight.run(0.04, output_every=0.02)  # lands on t = 0.02 like the interrupted run
    first = Solver(scene, physics)
    first.run(0.02)
    first.save_checkpoint(tmp_path / "state.npz")
    resumed = Solver(scene, physics)
    resumed.load_checkpoint(tmp_path / "state.npz")
    resumed.run(0.04)
    a, b = straight.fields(), resumed.fields()
    assert resumed.steps == straight.steps
    np.testing.assert_array_equal(a.pid, b.pid)
    # the engine is deterministic on a device: the resumed run repeats the straight one bit for bit
    np.testing.assert_array_equal(b.position, a.position)
    np.testing.assert_array_equal(b.velocity, a.velocity)
    la, lb = straight.body_loads(), resumed.body_loads()
    np.testing.assert_array_equal(lb.force, la.force)


def test_checkpoint_of_other_settings_is_refused(tmp_path):
    scene, physics = _scene()
    solver = Solver(scene, physics)
    solver.save_checkpoint(tmp_path / "state.npz")
    other = Solver(scene, physics.replace(cfl=0.1))
    with pytest.raises(SceneError, match="other settings"):
        other.load_checkpoint(tmp_path / "state.npz")


def test_a_stop_request_returns_within_a_step_and_resumes_exactly(tmp_path):
    """Solver.request_stop (what Ctrl-C calls) ends run() after the step in progress, between two
    write instants, and a checkpoint there resumes the run bit for bit."""
    import threading
    import time

    scene, physics = _scene()
    straight = Solver(scene, physics)
    straight.run(0.04)
    stopped = Solver(scene, physics)
    stopped.run_steps(5)  # every kernel built, so the timing below is the stepping's
    began = time.monotonic()
    stopped.run_steps(20)
    per_step = (time.monotonic() - began) / 20
    # the stop is asked a third of the way through the steps left, however fast the machine
    delay = per_step * (straight.steps - stopped.steps) / 3.0
    timer = threading.Timer(delay, stopped.request_stop)
    timer.start()
    asked = time.monotonic() + delay
    stopped.run(0.04)
    returned = time.monotonic()
    timer.join()
    assert 0.0 < stopped.time < 0.04 and stopped.stop_requested
    assert returned - asked < 1.0  # the issue asks for a stop within a second
    stopped.save_checkpoint(tmp_path / "state.npz", extra={"note": np.arange(3.0)})
    resumed = Solver(scene, physics)
    assert np.array_equal(resumed.load_checkpoint(tmp_path / "state.npz")["note"], np.arange(3.0))
    resumed.run(0.04)
    assert resumed.steps == straight.steps
    np.testing.assert_array_equal(resumed.fields().position, straight.fields().position)
    np.testing.assert_array_equal(resumed.body_loads().force, straight.body_loads().force)


def test_a_damaged_checkpoint_is_refused_and_leaves_the_solver_as_it_was(tmp_path):
    scene, physics = _scene()
    solver = Solver(scene, physics)
    path = tmp_path / "state.npz"
    solver.save_checkpoint(path)
    path.write_bytes(path.read_bytes()[:200])
    before = solver.fields().position.copy()
    with pytest.raises(SceneError, match="cannot be read"):
        solver.load_checkpoint(path)
    np.testing.assert_array_equal(solver.fields().position, before)
