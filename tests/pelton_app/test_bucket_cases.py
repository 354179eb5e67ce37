"""The bucket cases at coarse 2D resolutions: the momentum balances that must hold whatever dp."""

import math

import numpy as np
import pytest

from analysis.turbine import hydraulic_efficiency
from pelton_app.cases import bucket_rotating, bucket_scene, bucket_static
from pelton_app.cases.result import EXCLUDED_TOLERANCE, VerifyInputError

COARSE = 0.037 / 8  # d_j / dp = 8: a few hundred fluid particles


@pytest.fixture(scope="module")
def static_2d():
    return bucket_static.run(dp=COARSE, dim=2, t_end=0.02)


def test_static_bucket_force_is_the_momentum_it_turns(static_2d):
    """F = M (1 - cos beta), M = rho integral V^2 dA, with beta the measured outflow: the momentum
    balance of the water crossing the bucket. 12 %: the window (10-20 ms) still holds the film's
    slow filling of the cup (its momentum change is not in the balance), and at d_j/dp = 8 the
    exit gate sees two or three particle rows."""
    x = static_2d.extras
    assert x["force_ratio"] == pytest.approx(1.0, abs=0.12)
    assert x["penetration_worst"] <= bucket_scene.WALL_SETTINGS["penetration_allowance"]
    assert x["density_excluded_fraction"] <= EXCLUDED_TOLERANCE and not any(w.startswith("water excluded") for w in x["warnings"])


def test_static_bucket_outflow_angle_lies_between_the_cup_bottom_and_the_lip(static_2d):
    """The 2D section's film is as thick as the jet (1.4 d_j by the free-vortex estimate, thicker
    than the cup is deep), so the flow leaves before it has followed the wall to the lip's 142 deg;
    it has at least been turned past the bottom of the cup (90 deg, 85 with the gate's spread)."""
    beta = static_2d.extras["outflow_angle_deg"]
    assert 85.0 <= beta <= 142.0
    assert static_2d.extras["outflow_spread_deg"] < 20.0


def test_static_bucket_reports_the_contract_and_the_comparison(static_2d):
    d = static_2d.to_dict()
    for key in ("case", "metric", "error", "reference", "wall_s", "particles", "steps", "device", "outflow_angle_deg", "force_ratio"):
        assert key in d
    assert len(d["cp_taps"]) == 6 and all(v is not None for v in d["cp_taps"])
    assert 0.0 < d["error"] < 1.0
    assert {c["name"] for c in d["curves"]} == {"cp_theta", "film", "outflow"}


def test_static_section_says_how_far_it_is_from_the_bucket(static_2d):
    """The 2D section carries its notice, and a plausibility warning exactly where its outflow
    angle lies more than 10 degrees from the observed 142.4 or its Cp more than 0.1 RMS from the
    taps (the coarse section leaves at about 90 degrees: both far)."""
    x = static_2d.extras
    assert x["notices"] == [bucket_static.SECTION_NOTICE]
    said = {w.split(":")[0] for w in x["plausibility_warnings"]}
    assert ("outflow angle far from the observed" in said) == (abs(x["outflow_angle_deg"] - 142.4) > bucket_static.OUTFLOW_TOLERANCE)
    assert ("wall pressure far from the taps" in said) == (static_2d.error > bucket_static.CP_RMS_TOLERANCE)
    assert ("force far from the design theory" in said) == (abs(x["force_ratio_design"] - 1.0) > bucket_static.FORCE_TOLERANCE)
    assert x["force_design_theory_N"] == pytest.approx(x["force_jet_N"] / x["force_ratio_design"])
    assert x["plausibility_warnings"], "the coarse 2D section is far from the bucket and must say so"


def test_static_section_report_leads_with_cp_and_beta_per_metre_of_span(static_2d):
    """The report of the 2D run: its headline first, the force in N/m, β in degrees against the
    observed 142.4, the error as an absolute Cp difference, the warnings and the notice."""
    from pelton_app import presentation
    from reports.html import render_html, report_context

    result = static_2d.to_dict()
    summary = {"case": "bucket-static", "result": result, **presentation.describe(bucket_static, "bucket-static", result, {}, 2)}
    html = render_html(report_context(summary))
    headline = html[html.index('<section id="headline">'):html.index('<section id="curves">')]
    assert html.index('<section id="headline">') < html.index('<section id="results">')
    assert "<td>N/m</td>" in headline and "<td>°</td>" in headline and "observed, Klemetsen (2010)" in headline
    assert f"{static_2d.error:.4g} (RMS ΔCp, absolute)" in headline and "%</span>" not in headline
    assert "outflow angle far from the observed" in headline and "2D section" in headline
    assert 'alt="Centreline wall pressure"' in headline


def test_static_bucket_half_with_its_jet_plane_as_mirror_gives_the_whole_answer():
    """3D at dp = 6 mm (the 0.1 m bucket is 16 spacings long, so the half's wall lattice is the
    whole one's half) for 4 ms, the jet just past the cup's bottom: the half run with the mirror
    carries half the particles and reads the whole bucket's force and wall pressure to float32
    round-off of the sums (relative 1e-4 leaves room for the summation order's drift over ~400
    steps; at 6 mm the half ran 1.7 times faster here)."""
    half = bucket_static.run(dp=0.006, dim=3, t_end=0.004, symmetry_plane=True)
    whole = bucket_static.run(dp=0.006, dim=3, t_end=0.004)
    assert half.extras["symmetry_plane"] and not whole.extras["symmetry_plane"]
    assert half.particles * 2 == whole.particles
    assert half.steps == whole.steps
    assert half.extras["force_jet_N"] == pytest.approx(whole.extras["force_jet_N"], rel=1e-4)
    assert half.error == pytest.approx(whole.error, rel=1e-4)


def test_rotating_bucket_half_with_its_splitter_plane_as_mirror_gives_the_whole_torque():
    """The double cup turning about the x axis, normal to its splitter plane x = 0, which holds
    the jet: at d_j/dp = 6 for 6 ms (the jet on the bucket) the half with the mirror carries half
    the particles and reads the whole bucket's torque and the particles' momentum-balance torque
    (with the images) to round-off (1e-4 as above)."""
    half = bucket_rotating.run(dp=0.006, dim=3, t_end=0.006, symmetry_plane=True)
    whole = bucket_rotating.run(dp=0.006, dim=3, t_end=0.006)
    assert half.particles * 2 == whole.particles and half.steps == whole.steps
    assert whole.extras["torque_nm"] > 0.0
    assert half.extras["torque_nm"] == pytest.approx(whole.extras["torque_nm"], rel=1e-4)
    assert half.extras["torque_balance_nm"] == pytest.approx(whole.extras["torque_balance_nm"], rel=1e-4)


@pytest.mark.parametrize("module", [bucket_static, bucket_rotating])
@pytest.mark.parametrize("kwargs, key", [({"dim": 2, "symmetry_plane": True}, "needs dim = 3"), ({"dim": 3, "symmetry_plane": 1}, "true or false")])
def test_bucket_cases_refuse_a_symmetry_plane_they_cannot_have(module, kwargs, key):
    with pytest.raises(VerifyInputError, match=key):
        module.prepare(**kwargs)


def test_rotating_bucket_torques_agree_and_efficiency_is_bounded():
    """The body torque and the particles' angular-momentum balance measure the same exchange
    (10 %: the balance is sampled over 0.5 ms write intervals, a fraction of the filling of the
    coarse cup); the efficiency lies between 0 and Euler's bound for a full turn-back, 4 phi (1 - phi)."""
    r = bucket_rotating.run(dp=COARSE, dim=2, phi=0.47, t_end=0.02)
    x = r.extras
    assert abs(x["torque_balance_difference"]) < 0.10
    assert 0.0 < x["efficiency"] < 4.0 * 0.47 * 0.53
    assert x["torque_nm"] > 0.0 and x["power_w"] == pytest.approx(x["torque_nm"] * x["omega_rad_s"])
    assert x["relative_speed_ratio_3d"] == x["relative_speed_ratio"]  # the section has no third component
    # the section says what it is, and how far it lies from Euler with the design beta
    assert x["notices"] == [bucket_rotating.SECTION_NOTICE]
    far = abs(x["efficiency"] / x["euler_efficiency_design"] - 1.0) > bucket_rotating.EFFICIENCY_TOLERANCE
    assert any(w.startswith("efficiency far from the design theory") for w in x["plausibility_warnings"]) == far


def test_section_held_still_carries_the_momentum_theory_torque_and_at_runaway_none():
    """phi = 0: T = R M (1 - cos beta), the momentum balance of the static case about the runner
    axis (12 %, as the static bucket's force); phi = 1: the jet never catches the section, so the
    efficiency is nil (below 1 % of the jet's power)."""
    held = bucket_rotating.run(dp=COARSE, dim=2, phi=0.0)
    assert held.extras["torque_nm"] == pytest.approx(held.extras["torque_momentum_theory_nm"], rel=0.12)
    assert held.extras["efficiency"] == 0.0
    runaway = bucket_rotating.run(dp=COARSE, dim=2, phi=1.0, t_end=0.01)
    assert abs(runaway.extras["efficiency"]) < 0.01


def test_section_walls_lie_beneath_the_wetted_curve_and_the_jet_carries_its_profile():
    from geometry.bucket import double_cup
    from pelton_app.nozzle import klemetsen_profile

    b = double_cup(0.037)
    dp = 0.037 / 10
    ps = bucket_scene.section_walls(b, dp, 4)
    surface = bucket_scene.surface_layer(ps.positions, b.profile(), dp)
    assert surface.sum() > 0.5 * b.centreline().arc_length[-1] / dp
    profile = klemetsen_profile()
    inlet, column, velocity, volume = bucket_scene.jet(3, dp, 0.037, profile, 0.1, 0.05)
    radius = np.hypot(column[:, 0], column[:, 2])
    assert np.allclose(-velocity[:, 1], profile(radius)) and np.all(velocity[:, [0, 2]] == 0.0)
    assert len(column) == round(0.05 / dp) * np.count_nonzero(np.abs(column[:, 1] - column[:, 1].max()) < 1e-12)


def test_the_wall_rows_the_water_reaches_face_the_wetted_surface():
    """Every wall particle within the kernel's reach (4 layers) beneath the wetted surface has a
    normal pointing towards that surface, though the splitter's root or the cup's back lies
    nearer some of them (the walls' Riemann problem and smooth walls read them: sph.interaction);
    deeper particles keep their nearest face's normal. 2D section and 3D solid of the double cup."""
    import trimesh

    from geometry.bucket import double_cup

    b = double_cup(0.037)
    dp = 0.037 / 10
    ps = bucket_scene.section_walls(b, dp, 4)
    profile = b.profile()
    dense = np.concatenate([np.linspace(profile[i], profile[i + 1], 200) for i in range(len(profile) - 1)])
    gap = ps.positions[:, None, :] - dense[None, :, :]
    nearest = np.argmin(np.linalg.norm(gap, axis=2), axis=1)
    towards = dense[nearest] - ps.positions
    near = np.linalg.norm(towards, axis=1) < 4 * dp
    assert near.sum() > 100
    assert np.all(np.einsum("ij,ij->i", towards[near], ps.normals[near]) > 0.0)
    dp3 = 0.037 / 6
    walls = bucket_scene.body_walls(b, dp3, 3)
    closest, distance, _ = trimesh.proximity.closest_point(b.wetted_surface(), walls.positions)
    near = distance < 2 * dp3
    assert near.sum() > 100
    assert np.mean(np.einsum("ij,ij->i", closest[near] - walls.positions[near], walls.normals[near]) > 0.0) > 0.99


@pytest.mark.parametrize("kwargs, key", [
    ({"phi": 1.2}, "phi"), ({"phi": 0.0, "dim": 3}, "holds the bucket still"), ({"preset": "turgo"}, "preset"), ({"bucket": {"exit_angel": 170.0}}, "exit_angel"),
    ({"dp": 0.02}, "too coarse"), ({"sector": 0}, "sector"), ({"bucket": {"exit_angle": -5.0}}, "bucket"),
])
def test_rotating_case_refuses_impossible_inputs(kwargs, key):
    with pytest.raises(VerifyInputError, match=key):
        bucket_rotating.prepare(**{"dim": 2, **kwargs})


def test_euler_efficiency_peaks_at_half_the_jet_speed():
    assert hydraulic_efficiency(0.5, 1.0, 165.0) == pytest.approx(0.5 * (1 - math.cos(math.radians(165.0))))


def test_runner_sweep_from_separate_points_finds_euler_peak():
    """Points run apart (one process each) and read back from JSON combine into the sweep's curve:
    efficiencies on Euler's curve at constant beta put both peaks at phi = 1/2 and eta = (1 - cos beta) / 2."""
    from pelton_app.cases import runner
    from pelton_app.cases.result import VerifyResult

    beta = 160.0
    phis = [0.3, 0.4, 0.47, 0.55, 0.7]
    points = []
    for phi in phis:
        eta = float(hydraulic_efficiency(phi, 1.0, beta))
        r = VerifyResult(case="bucket-rotating", metric="m", error=0.0, reference="r", wall_s=1.0, particles=10, steps=5, device="cpu",
                         extras={"efficiency": eta, "euler_efficiency": eta, "outflow_angle_deg": beta, "torque_nm": 1.0, "torque_balance_difference": 0.01 * phi,
                                 "relative_speed_ratio": 1.0 - phi / 10, "design_exit_angle_deg": 165.0, "dim": 3, "walls": "adami", "dp": 0.0037, "dj_over_dp": 10.0, "preset": "double-cup",
                                 "sector": 3, "jet_speed_m_s": 20.0, "pitch_diameter_m": 0.74, "n_buckets": 25})
        points.append(VerifyResult.from_dict(r.to_dict()))
    x = runner.sweep_result(phis, points, "cpu").extras
    assert x["peak_phi"] == pytest.approx(0.5, abs=1e-9)
    assert x["theory_peak_phi"] == pytest.approx(0.5, abs=0.005)
    assert x["peak_efficiency"] == pytest.approx((1 - math.cos(math.radians(beta))) / 2, rel=1e-9)
    assert x["torque_balance_difference"] == pytest.approx(0.007)
    assert [p["relative_speed_ratio"] for p in x["points"]] == pytest.approx([1.0 - phi / 10 for phi in phis])


@pytest.mark.parametrize("preset", ["double-cup", "klemetsen"])
def test_every_documented_preset_of_the_moving_section_stays_in_its_domain_and_runs(preset):
    # issue 25: the klemetsen section (one cup, not centred on the jet) reached past the domain
    # box and the run stopped at its first step
    from sph import Solver

    dp = bucket_rotating.JET_DIAMETER / 6
    prepared = bucket_rotating.prepare(dp=dp, preset=preset, t_end=0.004)
    scene = prepared.scene
    body = scene.bodies[0].positions
    speed = float(-prepared.scene.bodies[0].motion.velocity[0][1])
    travelled = body - np.array([0.0, speed * prepared.t_end, 0.0])
    for where in (body, travelled):
        assert np.all(where[:, :2] > np.asarray(scene.domain_lo)[:2]) and np.all(where[:, :2] < np.asarray(scene.domain_hi)[:2])
    solver = Solver(scene, prepared.physics)
    solver.run_steps(30)  # a HealthError here is the failure
    assert solver.steps == 30 and solver.removed == 0


def test_static_bucket_from_its_stl_gives_the_presets_result(static_2d, tmp_path):
    """Klemetsen's bucket written to STL and run from the file (2D, d_j/dp = 8): its section walls
    are the preset's lattice points in the same order (the layers beneath the wetted curves take
    those curves' normals, which differ where the mesh's section ends), so the results differ by
    the scatter that a perturbation grows to in the jet's chaotic flow: c0 changed by 1e-4 moves
    the force by 1.3-1.4 %, the taps by up to 0.016 and beta by 0.15 deg (measured), inside the
    tolerances (3 %; 0.03, a tenth of the taps' rise from 0.105 to 0.419; 1 deg)."""
    from geometry.bucket import klemetsen

    path = klemetsen().write_stl(tmp_path / "klemetsen.stl")
    mesh = bucket_static.run(dp=COARSE, dim=2, t_end=0.02, stl=str(path))
    a, b = mesh.extras, static_2d.extras
    assert a["stl"] == "klemetsen.stl" and b["stl"] is None
    assert a["force_jet_N"] == pytest.approx(b["force_jet_N"], rel=0.03)
    assert a["outflow_angle_deg"] == pytest.approx(b["outflow_angle_deg"], abs=1.0)
    assert np.allclose(a["cp_taps"], b["cp_taps"], atol=0.03)
    assert a["force_design_theory_N"] == pytest.approx(b["force_design_theory_N"], rel=1e-6)  # the exit angle read from the mesh


def test_rotating_case_records_the_bucket_dimensions_it_overrode():
    """A run's settings say which of the preset's dimensions it changed (a campaign's record must
    tell a run with ellipsoidal cup ends from one with the preset's), and the bucket built is the
    overridden one."""
    dp = bucket_rotating.JET_DIAMETER / 6
    plain = bucket_rotating.prepare(dp=dp, t_end=0.004)
    changed = bucket_rotating.prepare(dp=dp, t_end=0.004, bucket={"exit_angle": 170.0})
    assert "bucket" not in plain.settings
    assert changed.settings["bucket"] == {"exit_angle": 170.0}
    assert changed.geometry.bucket.exit_angle == 170.0 != plain.geometry.bucket.exit_angle
