"""Two resolution levels coupled through buffer sites (:mod:`sph.vres`).

Water at rest in a tank whose lower half is a refinement zone (dp / 2) must keep the
hydrostatic pressure across the zone's surface: no jump there (the buffer sites carry the
other level's linear pressure field, which the linear fit reproduces exactly), the relative L2
error of the uniform fine run, no drift and no particle lost. Bad set-ups are refused by name.
"""

import numpy as np
import pytest

from sph import ArtificialViscosity, Motion, Physics, Scene, SceneError, Solver
from sph.kinds import BUFFER
from sph.vres import RefinedSolver, Zone
from tests.sph.scenes import hydrostatic_scene, lattice

G = 9.81
DEPTH = 0.4
WIDTH = 0.4
C0 = 10.0 * np.sqrt(2.0 * G * DEPTH)
DP = 0.02
INTERFACE = 0.2
"""The zone's upper face [m]: fine water below, coarse above."""
PHYSICS = Physics(c0=C0, viscosity=ArtificialViscosity(0.05))
T_END = 0.3
"""About five acoustic periods 4H/c0 [s]: the start's pressure waves have crossed the interface."""


def _tank(dp):
    """The tank at spacing dp, started at hydrostatic density."""
    return hydrostatic_scene(2, dp, DEPTH, WIDTH, C0)[0]


ZONE = Zone((-0.1, -0.1), (WIDTH + 0.1, INTERFACE))


def _deviation(fields):
    """z [m] and p - rho0 g (H - z) over rho0 g H [-] of the fluid particles of some fields."""
    z = np.concatenate([f.position[f.kind == -1, 1] for f in fields])
    p = np.concatenate([f.pressure[f.kind == -1] for f in fields])
    return z, (p - 1000.0 * G * (DEPTH - z)) / (1000.0 * G * DEPTH)


def _l2(fields):
    z, dev = _deviation(fields)
    return np.sqrt(np.sum(dev**2) / np.sum(((DEPTH - z) / DEPTH) ** 2))


@pytest.fixture(scope="module")
def runs():
    refined = RefinedSolver(_tank(DP), _tank(DP / 2), ZONE, PHYSICS, cpu_threads=2)
    refined.run(T_END)
    fine = Solver(_tank(DP / 2), PHYSICS, cpu_threads=2)
    fine.run(T_END)
    return refined, fine


def test_the_levels_keep_one_clock(runs):
    refined, _ = runs
    assert refined.coarse.time == pytest.approx(T_END) and refined.fine.time == pytest.approx(T_END)
    assert refined.coarse.steps == refined.fine.steps
    np.testing.assert_array_equal(refined.coarse.body_loads().dt, refined.fine.body_loads().dt)


def test_no_pressure_jump_at_the_zone_surface(runs):
    """Mean deviation of the row pairs on either side of the surface: fine below, coarse above.
    Tolerance 1e-3 rho0 g H, an eighth of the runs' own L2 error."""
    refined, _ = runs
    z, dev = _deviation([refined.coarse.fields(), refined.fine.fields()])
    below = dev[(z > INTERFACE - DP) & (z < INTERFACE)].mean()
    above = dev[(z > INTERFACE) & (z < INTERFACE + DP)].mean()
    assert abs(above - below) < 1.0e-3


def test_the_error_is_the_uniform_fine_runs(runs):
    """Relative L2 error no more than 5 % above the uniform fine run's (0.82 % at this dp;
    the refined run reads 0.76 %)."""
    refined, fine = runs
    e_refined = _l2([refined.coarse.fields(), refined.fine.fields()])
    e_fine = _l2([fine.fields()])
    assert e_refined < 1.05 * e_fine


def test_the_water_stays_at_rest_and_whole(runs):
    """No particle lost; the largest speed below 1 % of sqrt(g H)."""
    refined, _ = runs
    assert refined.coarse.removed == 0 and refined.fine.removed == 0
    speeds = [np.linalg.norm(f.velocity[f.kind == -1], axis=1).max() for f in (refined.coarse.fields(), refined.fine.fields())]
    assert max(speeds) < 0.01 * np.sqrt(G * DEPTH)


def test_bad_set_ups_are_refused():
    coarse = _tank(DP)
    with pytest.raises(SceneError, match="dp = coarse dp / 2"):
        RefinedSolver(coarse, _tank(DP / 4), ZONE, PHYSICS)
    with pytest.raises(SceneError, match="on the coarse lattice"):
        RefinedSolver(coarse, _tank(DP / 2), Zone((-0.1, -0.1), (WIDTH + 0.1, 0.205)), PHYSICS)
    with pytest.raises(SceneError, match="symplectic"):
        RefinedSolver(coarse, _tank(DP / 2), ZONE, Physics(c0=C0, integrator="leapfrog"))


# A uniform stream: a block of water 0.8 m long and 0.2 m high moving at U through a zone 0.4 m
# long that spans its height, with no gravity: it enters the fine level, fills the zone and
# leaves it, so both faces carry the stream at once.
U = 1.0
STREAM_ZONE = Zone((0.6, -0.1), (1.0, 0.3))
STREAM_TIMES = (0.3, 0.5, 0.7, 0.9)
"""Sampling times [s]: front in the zone; front through it; steady; steady."""


def _stream(dp):
    fluid = lattice((-0.4, 0.0), (0.4, 0.2), dp)
    scene = Scene(dim=2, dp=dp, domain_lo=(-0.6, -0.2), domain_hi=(2.0, 0.4))
    scene.add_fluid(fluid, velocities=np.tile([U, 0.0], (len(fluid), 1)))
    return scene


@pytest.fixture(scope="module")
def stream():
    physics = Physics(c0=10.0 * U, gravity=(0.0, 0.0, 0.0))
    refined = RefinedSolver(_stream(DP), _stream(DP / 2), STREAM_ZONE, physics, cpu_threads=2, spare_fraction=3.0)
    mass0 = refined.owned_mass()
    samples = []
    for t in STREAM_TIMES:
        refined.run(t)
        fields = (refined.coarse.fields(), refined.fine.fields())
        samples.append((refined.owned_mass(), fields, [float(np.sum(ledger.numpy())) for _, _, ledger in refined._interfaces]))
    return mass0, samples


def test_a_stream_through_a_zone_keeps_its_mass(stream):
    """The water's mass (each level's own region and what the interface points hold) within
    1e-3 of the start at every sample, and constant to 1e-5 while the stream is steady."""
    mass0, samples = stream
    masses = np.array([m for m, _, _ in samples])
    assert np.all(np.abs(masses / mass0 - 1.0) < 1.0e-3)
    assert abs(masses[3] / masses[2] - 1.0) < 1.0e-5


def test_the_fine_level_holds_the_stream_in_the_zone(stream):
    """Once steady, the fine level holds rho0 L H of water (800 particles of 10 mm), with
    what its entering face's points hold towards their next particles, to half a row of 20
    particles: the fine particles on their way out through the other face have given part of
    their mass to the coarse level's points (measured 0.2 % under)."""
    _, samples = stream
    fields, ledgers = samples[-1][1][1], samples[-1][2]
    fine_water = float(np.sum(fields.mass[fields.kind == -1])) + ledgers[1]
    assert fine_water == pytest.approx(1000.0 * 0.4 * 0.2, abs=10 * 1000.0 * (DP / 2) ** 2)


def test_a_stream_through_a_zone_gets_no_spurious_velocity(stream):
    """Every particle of both levels keeps the stream's velocity to 1e-4 U."""
    _, samples = stream
    for _, fields, _ in samples:
        for f in fields:
            v = f.velocity[f.kind == -1, :2]
            assert np.abs(v - [U, 0.0]).max() < 1.0e-4 * U


# A zone moving through still water: a block 1.6 x 0.4 m at rest, no gravity, and a zone
# 0.4 m long spanning its height that translates along x at U_ZONE for 0.8 s (0.4 m, its own
# length). The water must stay at rest and whole while the zone's leading face takes it in
# and its trailing face lets it out.
U_ZONE = 0.5


def _block(lo, hi, dp):
    """Still water filling the box [lo, hi] [m], 0.2 m of domain around it."""
    scene = Scene(dim=2, dp=dp, domain_lo=tuple(np.subtract(lo, 0.2)), domain_hi=tuple(np.add(hi, 0.2)))
    scene.add_fluid(lattice(lo, hi, dp))
    return scene


def _still(dp):
    return _block((0.0, 0.0), (1.6, 0.4), dp)


@pytest.fixture(scope="module")
def sweep():
    zone = Zone((0.2, -0.1), (0.6, 0.5), motion=Motion.translation((U_ZONE, 0.0, 0.0)))
    refined = RefinedSolver(_still(DP), _still(DP / 2), zone, Physics(c0=10.0 * U_ZONE, gravity=(0.0, 0.0, 0.0)), cpu_threads=2)
    mass0 = refined.owned_mass()
    start = refined.fine.fields()
    samples = [start.position[start.kind == int(BUFFER), 0]]
    for t in (0.4, 0.8):
        refined.run(t)
        samples.append((refined.owned_mass(), refined.coarse.fields(), refined.fine.fields()))
    return mass0, samples


def test_a_moving_zone_keeps_the_water_whole_and_at_rest(sweep):
    """Mass within 1e-5 of the start (measured 5e-7); every particle's speed below 1e-4 U_zone
    (measured 1e-5); the zone holds rho0 L H of fine water wherever it is, 1600 particles, to
    one row of 40: the leading face makes a row and the trailing one removes one every dp / U,
    not in the same step."""
    mass0, samples = sweep
    for mass, coarse, fine in samples[1:]:
        assert abs(mass / mass0 - 1.0) < 1.0e-5
        for f in (coarse, fine):
            assert np.linalg.norm(f.velocity[f.kind == -1], axis=1).max() < 1.0e-4 * U_ZONE
        assert abs(np.sum(fine.kind == -1) - 1600) <= 40
    sites = samples[-1][2].position[samples[-1][2].kind == int(BUFFER), 0]
    moved = 0.8 * U_ZONE  # the sites are placed at the start of each step: one step behind
    assert sites.min() - samples[0].min() == pytest.approx(moved, abs=1e-3) and sites.max() - samples[0].max() == pytest.approx(moved, abs=1e-3)


@pytest.mark.parametrize("motion", [Motion.rotation(2.0, centre=(0.6, 0.6, 0.0)), Motion.translation((0.4, 0.3, 0.0))], ids=["turning", "oblique"])
def test_a_turning_or_oblique_zone_keeps_the_water_whole_and_at_rest(motion):
    """A zone 0.4 m square inside still water, turning about its centre at 2 rad/s (its corners
    sweeping through the water at 0.57 m/s) or translating obliquely at 0.5 m/s, for 0.4 s:
    its corners take particles in and let them out again within half a cell. The mass moved
    between the levels is debited from the particles, so the water's mass holds to 1e-6
    (measured 2e-9, round-off; 1.6e-2 in 0.8 s when the fine level was made from the flux and the coarse
    one lost a particle only once it was half a spacing in); every speed stays below 1e-4 of
    the corners' (measured 1.5e-5), and the zone holds its water, 1600 fine particles' mass, to
    one row of 40: fine water, the partly crossed coarse particles and the fine points' ledgers
    (measured 8 particles' mass over turning, 22 over translating)."""
    scene = lambda dp: _block((0.0, 0.0), (1.2, 1.2), dp)  # noqa: E731
    zone = Zone((0.4, 0.4), (0.8, 0.8), motion=motion)
    refined = RefinedSolver(scene(DP), scene(DP / 2), zone, Physics(c0=5.0, gravity=(0.0, 0.0, 0.0)), cpu_threads=2)
    mass0 = refined.owned_mass()
    refined.run(0.4)
    assert abs(refined.owned_mass() / mass0 - 1.0) < 1.0e-6 and refined.unpaid_mass == 0.0
    for level in refined.levels:
        f = level.fields()
        assert np.linalg.norm(f.velocity[f.kind == -1], axis=1).max() < 1.0e-4 * 0.57
    in_zone = 0.0  # the water of both levels whose centres lie in the zone, and what its faces' fine points hold
    for level in refined.levels:
        f = level.fields()
        water = f.kind == -1
        inside = zone.depth_inside(zone.in_frame(f.position[water, :2], refined.time)) > 0.0
        in_zone += float(np.sum(f.mass[water][inside]))
    in_zone += float(np.sum(refined._interfaces[1][2].numpy()))
    assert in_zone == pytest.approx(1600 * 1000.0 * (DP / 2) ** 2, abs=40 * 1000.0 * (DP / 2) ** 2)


def test_a_refined_run_offers_what_a_case_reads(runs):
    """What the cases' samples and summaries read of a solver (``pelton_app.cases``), read on
    the fine level: a refined run goes wherever a uniform one does."""
    refined, _ = runs
    assert refined.physics is refined.fine.physics and refined.scheme is refined.fine.scheme
    assert refined.fields().position.shape == refined.fine.fields().position.shape
    assert len(refined.body_loads().time) == len(refined.fine.body_loads().time)
    for name in ("time", "steps", "wall_s", "removed", "penetration_worst", "density_excluded", "stop_requested"):
        assert getattr(refined, name) is not None
    assert refined.interpolate(np.array([[0.2, 0.1]])).pressure.shape == (1,)


def test_a_refined_run_resumes_from_its_checkpoint_exactly(tmp_path):
    """Both levels, the interface points' ledgers and a moving zone's sites come back: a run
    stopped at 0.1 s, saved and restored into a new solver, reaches 0.2 s with the same state
    to the bit as the run that went on; a checkpoint of another zone is refused by name."""
    zone = Zone((0.2, -0.1), (0.6, 0.5), motion=Motion.translation((U_ZONE, 0.0, 0.0)))
    physics = Physics(c0=10.0 * U_ZONE, gravity=(0.0, 0.0, 0.0))
    first = RefinedSolver(_still(DP), _still(DP / 2), zone, physics)
    first.run(0.1)
    first.save_checkpoint(tmp_path / "refined.npz", {"note": np.arange(3)})
    first.run(0.2)
    second = RefinedSolver(_still(DP), _still(DP / 2), zone, physics)
    assert second.load_checkpoint(tmp_path / "refined.npz")["note"].tolist() == [0, 1, 2]
    assert second.time == pytest.approx(0.1)
    second.run(0.2)
    assert second.steps == first.steps
    for a, b in zip(first.levels, second.levels):
        np.testing.assert_array_equal(a.pos.numpy(), b.pos.numpy())
        np.testing.assert_array_equal(a.rho.numpy(), b.rho.numpy())
    np.testing.assert_array_equal(first._interfaces[1][2].numpy(), second._interfaces[1][2].numpy())
    whole = second.fields_of_all_levels()
    assert len(whole.pid) == len(second.coarse.fields().pid) + len(second.fine.fields().pid)
    still = RefinedSolver(_still(DP), _still(DP / 2), Zone((0.2, -0.1), (0.8, 0.5)), physics)
    with pytest.raises(SceneError, match="checkpoint"):
        still.load_checkpoint(tmp_path / "refined.npz")
    assert still.time == 0.0


def test_a_zone_may_carry_its_buffer_band_past_the_domain_box():
    """A zone whose outer buffer band its motion carries past the domain's edge (the 2D bucket
    section's zone, moving with the bucket to the bottom of its domain): the sites there stay,
    in the edge cell, and the run goes on with the water's mass kept."""
    zone = Zone((1.0, -0.1), (1.4, 0.5), motion=Motion.translation((U_ZONE, 0.0, 0.0)))
    refined = RefinedSolver(_still(DP), _still(DP / 2), zone, Physics(c0=10.0 * U_ZONE, gravity=(0.0, 0.0, 0.0)))
    mass0 = refined.owned_mass()
    refined.run(0.8)  # the zone's face at x = 1.8, the domain's edge; its band beyond it
    sites = refined.fine.fields()
    assert sites.position[sites.kind == int(BUFFER), 0].max() > 1.8
    assert abs(refined.owned_mass() / mass0 - 1.0) < 1.0e-4
