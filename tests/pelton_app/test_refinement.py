"""A case's run with a refinement zone (:mod:`pelton_app.cases.refinement`).

The 2D jet on a plate with the plate and the jet's last 2.3 d in a zone at d/dp = 20, and the
jet upstream at d/dp = 10, must give the stagnation pressure and the plate force of the uniform
run at d/dp = 20: the jet crosses the zone's face where it is still uniform (the axis pressure
there is below 0.02 p_s by the free-streamline solution), and the face passes on its mass and
momentum. Measured (CPU, to tU/L = 24): refined p_s 0.959, force 1.010 of rho Q U0; uniform
d/dp = 20 0.982 and 1.017; uniform d/dp = 10 0.957 and 1.049. Before the interface points took
the flux between particles that the jet's slowing down had spread apart (``sph.vres``), the
refined run read 0.70 and 0.78.

The 2D vane turning 90 degrees, the vane in a zone at jet/dp = 10 and the jet's first 1.5
jet sizes from its inlet at 5, must keep the sheet's speed and force as the vane's film
criteria ask (issue 22: w2/w1 >= 0.95, the force within 3 % of rho Q V (1 - cos beta)) and pass
the jet's mass on: measured (CPU) w2/w1 0.985, force 0.980, gate flow 0.986, against the
uniform run's 1.009, 1.020 and 1.002. Before the interface took the flux over the lattice
volume of the coarse inlet's heavier particles, and before a slot 5 spacings wide got 5 inlet
sites instead of 4, the gate saw 0.79 of the flow.
"""

import numpy as np
import pytest

from pelton_app.cases import bucket_rotating, jet_plate, refinement, runner, vane
from pelton_app.cases.case import case_plan, drive_plan
from pelton_app.cases.result import VerifyInputError
from pelton_app.study import StudyInputError, _check_settings

DP = jet_plate.DIAMETER / 20
T_END = 24.0
"""tU/L: the window's first 4 L/U0 (tU/L = 20-24)."""
BOX = [[-1.0, -1.0], [1.0, 2.3 * jet_plate.DIAMETER]]
"""The zone: the whole width, up to 2.3 d above the plate [m]."""


@pytest.fixture(scope="module")
def jets():
    refined = drive_plan(case_plan(jet_plate, dp=DP, dim=2, t_end=T_END, refine=BOX), "cpu")
    uniform = drive_plan(case_plan(jet_plate, dp=DP, dim=2, t_end=T_END, physics={"integrator": refinement.REFINED_INTEGRATOR}), "cpu")
    return refined, uniform


def test_the_refined_jet_gives_the_uniform_fine_stagnation_pressure(jets):
    """Window-mean p_s within 0.04 of the uniform run's at the zone's dp: 1.5 times the change
    of the uniform runs from d/dp = 10 to 20 (0.025); measured 0.023."""
    refined, uniform = jets
    assert refined.extras["mean_ratio"] == pytest.approx(uniform.extras["mean_ratio"], abs=0.04)
    assert refined.error < uniform.error + 0.02


def test_the_refined_jet_gives_the_plate_force(jets):
    """Plate force within 2 % of the uniform fine run's (measured 0.7 %): the zone's face passes
    the jet's momentum flux on."""
    refined, uniform = jets
    assert refined.extras["force_ratio"] == pytest.approx(uniform.extras["force_ratio"], abs=0.02)


def test_the_result_names_its_levels(jets):
    refined, _ = jets
    levels = refined.extras["refine"]
    assert levels["dp_coarse"] == pytest.approx(2 * DP)
    assert levels["hi"][1] == pytest.approx(0.46) and levels["fluid_fine"] > levels["fluid_coarse"] > 0
    assert refined.particles > levels["fluid_fine"] + levels["fluid_coarse"]


VANE_BOX = [[-1.5 * vane.JET_SIZE, -0.03], [0.08, 0.17]]
"""The 90-degree vane's zone: all of the vane past its feed wall, to beyond the exit gate [m]."""


@pytest.fixture(scope="module")
def refined_vane():
    return drive_plan(case_plan(vane, dp=vane.JET_SIZE / 10, dim=2, turning=90.0, refine=VANE_BOX), "cpu")


def test_the_refined_vane_keeps_the_sheets_speed_and_force(refined_vane):
    extras = refined_vane.extras
    assert extras["w2_over_w1"] >= 0.95
    assert extras["force_ratio"] == pytest.approx(1.0, abs=0.03)
    assert extras["outflow_angle_deg"] == pytest.approx(90.0, abs=2.0)


def test_the_refined_vane_passes_the_jets_mass_into_the_zone(refined_vane):
    """The gate sees the jet's flow within 3 % (measured 0.986; the uniform run 1.002): what the
    coarse jet carries to the zone's face the fine level makes."""
    assert refined_vane.extras["gate_flow_ratio"] == pytest.approx(1.0, abs=0.03)
    assert refined_vane.extras["refine"]["fluid_coarse"] > 0


def test_bad_zones_are_refused():
    with pytest.raises(VerifyInputError, match="refine must be"):
        refinement.prepare(jet_plate, {"dp": DP, "dim": 2}, [[0.0, 0.0], [1.0]])
    with pytest.raises(VerifyInputError, match="body 'plate'.*reaches outside"):
        refinement.prepare(jet_plate, {"dp": DP, "dim": 2}, [[-0.2, -1.0], [0.2, 0.4]])
    with pytest.raises(VerifyInputError, match="inlet 0 .* from the refinement zone"):
        refinement.prepare(jet_plate, {"dp": DP, "dim": 2}, [[-1.0, -1.0], [1.0, 0.6]])


def test_a_refined_run_steps_with_the_symplectic_integrator():
    """The case's leapfrog default gives way to the one integrator the refined solver takes; a
    run that names the leapfrog is refused in one line."""
    assert jet_plate.PHYSICS["integrator"] == "leapfrog"
    assert refinement.prepare(jet_plate, {"dp": DP, "dim": 2}, BOX).physics.integrator == "symplectic"
    with pytest.raises(VerifyInputError, match="refine: a refined run steps with the symplectic integrator only"):
        refinement.prepare(jet_plate, {"dp": DP, "dim": 2, "physics": {"integrator": "leapfrog"}}, BOX)


def test_a_sweep_may_set_a_zone():
    _check_settings(jet_plate, "jet-plate", {"refine": BOX, "dp": DP})
    with pytest.raises(StudyInputError, match="unknown setting"):
        _check_settings(jet_plate, "jet-plate", {"refinement": BOX})


SECTION_BOX = [[-1.0, -0.065], [1.0, 0.136]]
"""A zone about the 2D bucket section at the start: the whole width, from below the cups to 3.3
jet diameters above the splitter (the control volume's top lies at 3) [m]."""


def test_a_zone_moves_with_the_bucket_section_and_each_point_of_a_runner_curve_takes_it():
    prepared = refinement.prepare(bucket_rotating, {"dim": 2}, SECTION_BOX)
    bucket = prepared.scene.bodies[0]
    assert prepared.refinement.zone.motion == bucket.motion and bucket.motion.velocity[0][1] < 0.0
    from sph.vres import plan_levels

    levels = plan_levels(prepared.refinement.coarse, prepared.scene, prepared.refinement.zone, prepared.physics)
    for scene in (levels.coarse, levels.fine):  # the torque about the runner axis R away, on either level
        assert scene.bodies[0].axis_point == bucket.axis_point and np.allclose(scene.bodies[0].axis, bucket.axis)
    points = case_plan(runner, dim=2, phis=[0.4, 0.47, 0.55], refine=SECTION_BOX).prepared
    assert [p.settings["phi"] for p in points] == [0.4, 0.47, 0.55]
    assert all(p.refinement.zone.motion == p.scene.bodies[0].motion for p in points)
    speeds = [p.refinement.zone.motion.velocity[0][1] for p in points]
    assert speeds[0] > speeds[1] > speeds[2]  # u = phi V_j: each zone keeps to its own bucket


SECTOR_BOX = [[0.0, 0.15, -0.27], [0.09, 0.41, -0.02]]
"""A zone round the 3D sector's three buckets at the start (d_j = 37 mm, half domain), short of
the jet's inlet by more than a coarse support then [m]."""


def test_a_zone_turns_with_the_runner_sectors_buckets_and_is_kept_off_the_inlet():
    """The zone takes the buckets' rotation; a box round them is refused, naming the instant:
    turning with the runner, the part of it upstream of the jet's inlet rises into the jet
    (it reaches the inlet's rim by 1.3 ms), where the inlet would make coarse fluid inside it."""
    kwargs = {"dim": 3, "dp": bucket_rotating.JET_DIAMETER / 20, "symmetry_plane": True, "phi": 0.47}
    with pytest.raises(VerifyInputError, match=r"inlet 0 .* from the refinement zone at t = .* s"):
        refinement.prepare(runner, kwargs, SECTOR_BOX)
    fine = runner.prepare(**kwargs)
    motion = fine.scene.bodies[0].motion
    assert refinement._body_motion(fine.scene) == motion and np.any(np.asarray(motion.omega) != 0.0)
