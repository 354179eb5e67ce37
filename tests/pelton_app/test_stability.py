"""The stability classification (`pelton_app.stability`) on synthetic records of each class, and
`pelton stability` on a two-run jet-plate sweep (one run stopped by the engine, one finished)."""

import csv
import math

import pytest
import typer
from typer.testing import CliRunner

from analysis.impingement import tait_water_hammer
from pelton_app import stability
from pelton_app.commands.stability import stability as stability_command
from pelton_app.commands.study import sweep_path
from pelton_app.study import load_sweep
from pelton_app.cases import bucket_rotating, bucket_static, dam_break, hydrostatic, jet_plate

DP = 0.02
T_END = 24.0
"""The synthetic jet-plate runs: d/dp = 10, to tU/L = 24."""


def jet_record(**result):
    """A finished jet-plate record whose numbers pass every check; ``result`` overrides them.

    The fluid count is what the inlet delivers: the pre-filled column (10 sites x 30 layers) plus
    10 sites per dp of jet travel, U0 t / dp = 40 m/s x 0.024 s / 0.02 m = 48 layers.
    """
    ph = tait_water_hammer(10.0)
    base = {"case": "jet-plate", "error": 0.05, "metric": "stagnation pressure", "dim": 2, "dp": DP, "c0_over_U0": 10.0,
            "force_ratio": 1.02, "mean_ratio": 1.0, "wall_mean_ratio": 1.01, "penetrating": 0, "fluid_particles": 300 + 480 - 200, "removed": 200,
            "stagnation": {"tU_L": [0.1, 1.1, 20.0], "p_rhoU2": [None, 0.9 * ph, 0.5], "p_wall_rhoU2": [0.0, -0.5 * ph, 0.5]}}
    base.update(result)
    return {"key": "k", "case": "jet-plate", "settings": {"dp": DP, "t_end": T_END}, "status": "ok", "result": base}


def stopped_record(code, particle=17, position=(0.1, -0.002, 0.0), details="3 particle(s) affected"):
    """A record stopped by the engine's health check ``code``, stored as execute_run stores it."""
    from sph.health import CAUSES, HealthError

    error = HealthError(CAUSES[code], 0.0031, 412, particle, position, details)
    return {"key": "k", "case": "jet-plate", "settings": {}, "status": "failed", "cause": f"{type(error).__name__}: {error}"}


def test_a_sound_jet_run_is_within_tolerance():
    verdict = stability.classify(jet_record())
    assert verdict.status == stability.WITHIN, verdict.reason
    assert [c.name for c in verdict.checks] == ["error", "force", "mass", "pressure", "penetration"]
    assert all(c.passed for c in verdict.checks)
    mass = next(c for c in verdict.checks if c.name == "mass")
    assert mass.value == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    "change, failed",
    [
        ({"error": 0.2}, "error"),
        ({"error": float("nan")}, "error"),
        ({"force_ratio": 0.85}, "force"),
        ({"fluid_particles": 300 + 480 - 200 - 20}, "mass"),  # two layers of fluid vanished
        ({"removed": 200 + 20}, "mass"),  # more left than came in
        ({"stagnation": {"tU_L": [1.1], "p_rhoU2": [2.1 * tait_water_hammer(10.0)], "p_wall_rhoU2": [0.5]}}, "pressure"),
        ({"stagnation": {"tU_L": [1.1], "p_rhoU2": [0.5], "p_wall_rhoU2": [-2.1 * tait_water_hammer(10.0)]}}, "pressure"),
        ({"stagnation": {"tU_L": [1.1], "p_rhoU2": [None], "p_wall_rhoU2": [None]}}, "pressure"),
        ({"penetrating": 3}, "penetration"),
    ],
)
def test_each_check_alone_makes_a_finished_run_a_silent_failure(change, failed):
    verdict = stability.classify(jet_record(**change))
    assert verdict.status == stability.SILENT
    assert [c.name for c in verdict.checks if not c.passed] == [failed]
    assert verdict.reason.startswith(f"{failed} = ")


def test_a_wrong_answer_the_case_diagnoses_itself_is_flagged_not_silent():
    """DBC's numbers from the matrix: the probe in the repulsion gap reads 0.27 p_s, the wall 8.1."""
    verdict = stability.classify(jet_record(error=0.73, mean_ratio=0.27, wall_mean_ratio=8.1))
    assert verdict.status == stability.FLAGGED and verdict.reason.startswith("near-wall pressure not resolved")
    empty = stability.classify(jet_record(error=None, mean_ratio=None, wall_mean_ratio=14.1))
    assert empty.status == stability.FLAGGED and "read no water" in empty.reason


def test_water_found_inside_walls_under_an_allowance_is_a_silent_failure():
    assert stability.classify(jet_record(penetration_worst=0)).status == stability.WITHIN
    verdict = stability.classify(jet_record(penetration_worst=2))
    assert (verdict.status, verdict.reason) == (stability.SILENT, "inside walls = 2 (= 0)")


def test_one_layer_of_inlet_timing_is_not_a_mass_error():
    assert stability.classify(jet_record(fluid_particles=300 + 480 - 200 - 10)).status == stability.WITHIN


@pytest.mark.parametrize("code, name", [(1, "nan"), (2, "dt-collapse"), (3, "density"), (4, "left-domain"), (5, "penetration"), (6, "capacity")])
def test_every_health_stop_is_named_with_time_and_place(code, name):
    verdict = stability.classify(stopped_record(code))
    assert verdict.status == stability.STOPPED
    stop = verdict.stop
    assert (stop.code, stop.time_s, stop.step, stop.particle, stop.position) == (name, 0.0031, 412, 17, (0.1, -0.002, 0.0))
    assert stop.details == "3 particle(s) affected"
    assert verdict.reason == f"{name} at t = 0.0031 s (step 412) at x = (0.1, -0.002, 0) m: 3 particle(s) affected"


def test_a_stop_without_a_particle_keeps_its_details():
    verdict = stability.classify(stopped_record(2, None, None, "stable dt = 1.000e-10 s < dt_min = 1.000e-09 s"))
    assert (verdict.status, verdict.stop.position, verdict.stop.particle) == (stability.STOPPED, None, None)
    assert verdict.reason == "dt-collapse at t = 0.0031 s (step 412): stable dt = 1.000e-10 s < dt_min = 1.000e-09 s"


def test_a_failure_that_is_not_a_health_stop_is_an_error():
    record = {"key": "k", "case": "jet-plate", "settings": {}, "status": "failed", "cause": "VerifyInputError: dp = 0.3 m must divide the jet diameter"}
    verdict = stability.classify(record)
    assert (verdict.status, verdict.reason) == (stability.ERROR, "VerifyInputError: dp = 0.3 m must divide the jet diameter")


def test_hydrostatic_and_dam_break_records_are_classified_by_their_case():
    still = {"key": "k", "case": "hydrostatic", "settings": {}, "status": "ok",
             "result": {"error": 0.01, "max_speed_m_s": 0.02, "removed": 0, "penetrating": 0}}
    assert stability.classify(still).status == stability.WITHIN
    still["result"]["max_speed_m_s"] = 0.5
    assert stability.classify(still).reason.startswith("at rest = 0.5")
    surge = {"key": "k", "case": "dam-break", "settings": {}, "status": "ok", "result": {"error": 0.12, "removed": 2}}
    assert stability.classify(surge).reason == "mass = 2 (= 0)"


def test_every_case_but_the_runner_sweep_is_judged_by_its_own_module():
    from pelton_app.cases import CASES

    assert list(stability.acceptances()) == [n for n in CASES if n != "runner"]
    assert all(stability.tolerance(n) is CASES[n].ACCEPTANCE for n in stability.acceptances())


def test_a_case_without_tolerances_is_refused(monkeypatch):
    monkeypatch.delattr(dam_break, "ACCEPTANCE")
    with pytest.raises(stability.StabilityInputError, match="case 'dam-break' has no stability tolerance"):
        stability.classify({"key": "k", "case": "dam-break", "settings": {}, "status": "ok", "result": {"error": 0.1}})


def test_the_shipped_matrix_covers_the_issue_axes():
    sweep = load_sweep(sweep_path("stability.toml"))
    assert sweep.case == "jet-plate" and sweep.fixed["dim"] == 2
    values = lambda name: sorted({r.settings.get(name) for r in sweep.runs} - {None})
    assert values("c0_factor") == [2.0, 5.0, 10.0, 20.0, 40.0]
    assert values("jet_speed") == [20.0, 80.0, 150.0]
    assert values("alpha") == [0.0, 0.02, 0.1]
    assert values("walls") == ["adami", "dbc"]
    assert min(jet_plate.DIAMETER / dp for dp in values("dp")) == pytest.approx(10.0)
    assert max(jet_plate.DIAMETER / dp for dp in values("dp")) == pytest.approx(80.0)
    assert len(values("physics.dt_fixed")) == 4
    assert len(sweep.runs) == 33


@pytest.fixture(scope="module")
def app():
    """The stability command in a command group, registered as pelton_app.cli registers it."""
    group = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    group.command("stability")(stability_command)

    @group.callback()
    def root():
        """Command group under test."""

    return group


@pytest.mark.timeout(300)
def test_command_runs_classifies_and_resumes_a_two_run_sweep(tmp_path, app):
    path = tmp_path / "tiny.toml"
    path.write_text('[study]\nname = "tiny"\ncase = "jet-plate"\ndp = 0.05\nt_end = 20.1\n\n[sweep]\nc0_factor = [2.0, 10.0]\n')
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["stability", str(path), "--out", str(out), "--workers", "1"])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    with (out / stability.CSV_FILE).open() as fh:
        rows = {float(row["c0_factor"]): row for row in csv.DictReader(fh)}
    # c0 = 2 U0: the impact compresses the water by a third (Tait shock: rho/rho0 = 1.34), beyond the band
    assert rows[2.0]["class"] == stability.STOPPED and rows[2.0]["stop_code"] == "density"
    assert float(rows[2.0]["stop_time_s"]) < 0.003 and len(rows[2.0]["stop_position_m"].split()) == 3
    # d/dp = 4: the probe one spacing above the plate is never complete, so the run has no
    # answer, and it says so itself (jet_plate.near_wall_warnings)
    assert rows[10.0]["class"] == stability.FLAGGED and rows[10.0]["reason"].startswith("near-wall pressure not resolved")
    tally = "1 stopped, 1 flagged, 0 silent failure"
    assert lines[-2] == f"stability tiny: 2 of 2 runs classified: 0 within tolerance, {tally}, 0 error"
    markdown = (out / stability.MD_FILE).read_text()
    assert "| stopped | 1 |" in markdown and "| c0_factor=2.0 | stopped |" in markdown
    assert (out / stability.PNG_FILE).stat().st_size > 10_000
    page = (out / stability.HTML_FILE).read_text()
    assert "<td>stopped</td><td>1</td>" in page and "<td>c0_factor=2.0</td><td>stopped</td>" in page
    assert 'src="data:image/png;base64,' in page  # the picture travels with the page
    assert len((out / "runs.jsonl").read_text().splitlines()) == 2

    again = CliRunner().invoke(app, ["stability", str(path), "--out", str(out)])
    assert again.exit_code == 0
    assert "2 runs (0 to run)" in again.stdout.splitlines()[0]
    assert again.stdout.splitlines()[-2] == lines[-2]
    assert len((out / "runs.jsonl").read_text().splitlines()) == 2  # nothing run again


def test_command_refuses_a_case_without_tolerances_in_one_line(tmp_path, app, monkeypatch):
    monkeypatch.delattr(hydrostatic, "ACCEPTANCE")
    path = tmp_path / "h.toml"
    path.write_text('[study]\nname = "h"\ncase = "hydrostatic"\n[sweep]\ndp = [0.05]\n')
    result = CliRunner().invoke(app, ["stability", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert result.stderr == "error: case 'hydrostatic' has no stability tolerance: known cases are dam-break, jet-plate, bucket-static, bucket-rotating, vane\n"
    assert not (tmp_path / "out").exists()


def _rotating(phi, **result):
    base = {"error": 0.06, "phi": phi, "efficiency": 0.62, "torque_balance_difference": 0.01, "torque_body_nm": 3000.0, "torque_balance_nm": 3030.0,
            "pitch_diameter_m": 0.74, "jet_power_w": 148000.0, "jet_speed_m_s": 20.0, "penetration_worst": 0, "warnings": []}
    return {"key": "k", "case": "bucket-rotating", "settings": {}, "status": "ok", "result": {**base, **result}}


def test_rotating_bucket_is_judged_at_its_operating_point():
    assert stability.classify(_rotating(0.47)).status == stability.WITHIN
    assert stability.classify(_rotating(0.47, error=0.2)).reason == "error = 0.2 (<= 0.15)"
    # held still the error is the torque's against the momentum theory, as strict as the plate force
    assert stability.classify(_rotating(0.0, error=0.12, efficiency=0.0)).reason == "error = 0.12 (<= 0.1)"
    # more power than a 180-degree turn can give
    assert stability.classify(_rotating(0.47, efficiency=1.01)).reason.startswith("efficiency = 1.01")
    assert stability.classify(_rotating(0.47, torque_balance_difference=-0.08)).reason == "torque balance = -0.08 (|.| <= 0.05)"
    # runaway: no error, no power taken (braking allowed), the torques compared on the jet's scale R rho Q Vj = 0.37 m * 740 N
    runaway = _rotating(1.0, error=None, efficiency=0.01, torque_body_nm=5.0, torque_balance_nm=9.0)
    assert stability.classify(runaway).status == stability.WITHIN
    assert stability.classify(_rotating(1.0, error=None, efficiency=-0.23, torque_body_nm=-2.7, torque_balance_nm=-2.72)).status == stability.WITHIN
    assert stability.classify(_rotating(1.0, error=None, efficiency=0.2, torque_body_nm=5.0, torque_balance_nm=5.0)).reason == "efficiency = 0.2 (<= 0.05)"
    runaway["result"]["torque_balance_nm"] = 5.0 + 0.06 * 0.37 * 740.0
    assert stability.classify(runaway).reason.startswith("torque balance = 0.06")
    # an under-resolved film the case reports itself
    thin = _rotating(0.47, error=0.4, warnings=["film under-resolved: ..."])
    assert stability.classify(thin).status == stability.FLAGGED


def _static(dim, **result):
    base = {"error": 0.09, "dim": dim, "force_ratio": 1.01, "outflow_angle_deg": 66.0, "cp_max": 0.38, "cp_stagnation": 0.528, "penetration_worst": 0, "warnings": []}
    return {"key": "k", "case": "bucket-static", "settings": {}, "status": "ok", "result": {**base, **result}}


def test_static_bucket_is_judged_by_momentum_pressure_bound_and_in_3d_by_the_taps():
    assert stability.classify(_static(3)).reason == "outflow = -76.4 (|.| <= 10 deg)"  # most water over the open ends
    assert stability.classify(_static(3, outflow_angle_deg=139.0)).status == stability.WITHIN
    assert stability.classify(_static(3, error=0.15, outflow_angle_deg=139.0)).reason == "error = 0.15 (<= 0.1)"
    assert stability.classify(_static(2, error=0.15)).status == stability.WITHIN  # the section is not the measured bucket
    assert stability.classify(_static(2, force_ratio=1.2)).reason == "force = 1.2 (within 10 % of 1)"
    assert stability.classify(_static(2, outflow_angle_deg=None)).reason == "outflow = n/a (in (0, 180])"
    assert stability.classify(_static(2, cp_max=0.7)).reason.startswith("pressure = 1.326")
    dbc = _static(2, cp_max=2.6, warnings=bucket_static.stagnation_warnings(2.6, 20.55, 20.0))
    assert stability.classify(dbc).status == stability.FLAGGED


def test_water_excluded_beyond_the_tolerance_is_flagged_by_its_warning_and_silent_without():
    from pelton_app.cases.result import exclusion_extras

    kept = _static(3, outflow_angle_deg=139.0, **exclusion_extras(2, 40000, 20000, []))
    assert stability.classify(kept).status == stability.WITHIN
    lost = exclusion_extras(1000, 40000, 19000, [])
    assert stability.classify(_static(3, outflow_angle_deg=139.0, **lost)).status == stability.FLAGGED
    unwarned = {**lost, "warnings": []}
    assert stability.classify(_static(3, outflow_angle_deg=139.0, **unwarned)).reason == "excluded = 0.01667 (<= 0.01)"


def test_the_shipped_bucket_matrices_cover_the_issue_axes():
    for name, dim in (("stability_bucket_rotating_2d.toml", 2), ("stability_bucket_rotating_3d.toml", 3)):
        sweep = load_sweep(sweep_path(name))
        assert sweep.case == "bucket-rotating" and sweep.fixed["dim"] == dim
        phis = sorted({r.settings.get("phi", sweep.fixed["phi"]) for r in sweep.runs})
        assert phis == ([0.0, 0.47, 1.0] if dim == 2 else [0.47, 1.0])  # held still in 3D: the static bucket's matrix
        assert {r.settings.get("walls") for r in sweep.runs} == {"adami", "dbc"}
        assert max(r.settings.get("jet_speed", bucket_rotating.JET_SPEED) for r in sweep.runs) == 150.0
    turning = load_sweep(sweep_path("stability_bucket_rotating_3d.toml")).runs  # rpm matters where the bucket turns
    rpm = max(r.settings.get("jet_speed", 20.0) * 0.47 / (0.5 * r.settings.get("pitch_ratio", 20.0) * 0.037) * 30 / math.pi for r in turning)
    assert rpm == pytest.approx(3032, rel=0.01)
    for name, dim in (("stability_bucket_static_2d.toml", 2), ("stability_bucket_static_3d.toml", 3), ("stability_jet_plate_3d.toml", 3)):
        sweep = load_sweep(sweep_path(name))
        assert sweep.fixed["dim"] == dim and {r.settings.get("walls") for r in sweep.runs} == {"adami", "dbc"}
        assert any("physics.dt_fixed" in r.settings for r in sweep.runs)
