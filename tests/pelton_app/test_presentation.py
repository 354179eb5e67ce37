"""What a run's report leads with: each case's units (per metre of span in 2D), headline and verdict."""

import pytest

from pelton_app import presentation
from pelton_app.cases import bucket_rotating, bucket_static, jet_plate, runner, vane
from reports.quantities import unit_text

PRESENTED = (jet_plate, bucket_static, bucket_rotating, runner, vane)
"""The cases whose reports lead with a headline of their own."""


@pytest.mark.parametrize("module", PRESENTED, ids=lambda m: m.NAME)
def test_every_stated_unit_is_a_unit_and_every_headline_quantity_has_one(module):
    for dim in module.DIMS:
        for name, unit in presentation.units(module, dim).items():
            unit_text(unit)  # raises for a text pint cannot read
    stated = set(module.QUANTITIES)
    for name, _, reference, _ in module.HEADLINE:
        assert name in stated, name
        assert not isinstance(reference, str) or reference in stated, reference
    assert module is vane or module.MAIN_CHART  # the vane's result draws no curve

def test_a_section_states_its_loads_per_metre_of_span_and_a_3d_run_whole():
    in_2d, in_3d = presentation.units(bucket_rotating, 2), presentation.units(bucket_rotating, 3)
    assert [unit_text(in_2d[k]) for k in ("torque_nm", "power_w", "jet_power_w", "torque_Nm")] == ["N·m/m", "W/m", "W/m", "N·m/m"]
    assert [unit_text(in_3d[k]) for k in ("torque_nm", "power_w", "torque_Nm")] == ["N·m", "W", "N·m"]
    assert unit_text(in_2d["efficiency"]) == "-" and unit_text(in_2d["speed_rpm"]) == "rpm" and unit_text(in_2d["outflow_angle_deg"]) == "°"
    assert unit_text(presentation.units(bucket_static, 2)["force_jet_N"]) == "N/m"
    assert unit_text(presentation.units(jet_plate, 2)["plate_force_N"]) == "N/m"
    assert unit_text(presentation.units(jet_plate, 3)["plate_force_N"]) == "N"


def test_settings_carry_the_case_time_unit_and_the_physics_units():
    plate, bucket = presentation.settings_units(jet_plate), presentation.settings_units(bucket_static)
    assert plate["run.t_end"] == "L/U0" and bucket["run.t_end"] == "s" and bucket["jet.speed"] == "m/s"
    assert unit_text(bucket["effective_physics.rho0"]) == "kg/m³" and unit_text(bucket["effective_physics.gravity"]) == "m/s²"
    assert unit_text(bucket["effective_physics.viscosity.alpha"]) == "-" and unit_text(bucket["physics.c0_factor"]) == "-"


def test_the_static_bucket_error_reads_as_an_absolute_cp_difference():
    from reports.html import error_text

    shown = presentation.describe(bucket_static, "bucket-static", {}, {}, 2)
    assert shown["verdict"] is None  # no result, no verdict
    assert error_text(0.154, shown["presentation"]["error"]) == "0.154 (RMS ΔCp, absolute)"
    assert error_text(0.0592, presentation.describe(bucket_rotating, "bucket-rotating", {}, {}, 2)["presentation"]["error"]) == "5.92 %"


def test_the_verdict_is_the_stability_matrix_verdict():
    result = {"case": "bucket-rotating", "error": 0.04, "phi": 0.47, "efficiency": 0.56, "torque_balance_difference": 0.01,
              "torque_body_nm": 10.0, "torque_balance_nm": 10.1, "pitch_diameter_m": 0.74, "jet_power_w": 148000.0,
              "jet_speed_m_s": 20.0, "penetration_worst": 0, "warnings": []}
    judged = presentation.describe(bucket_rotating, "bucket-rotating", result, {}, 2)["verdict"]
    assert judged["status"] == "within tolerance" and judged["reason"].startswith("error = 0.04")
    broken = presentation.describe(bucket_rotating, "bucket-rotating", {**result, "torque_balance_difference": 0.3}, {}, 2)["verdict"]
    assert broken["status"] == "silent failure" and "torque balance" in broken["reason"]
    assert presentation.verdict("runner", result, {}) is None  # the runner sweep has no acceptance of its own
    point = presentation.describe(runner, "runner", {**result, "case": "runner"}, {}, 3)["verdict"]  # pelton simulate: one point
    assert point["status"] == "within tolerance"


def test_a_stored_vane_result_is_judged():
    stored = {"case": "vane", "error": 0.03, "force_balance_ratio": 1.01, "gate_flow_ratio": 0.97, "penetration_worst": 0}
    assert presentation.verdict("vane", stored, {})["status"] == "within tolerance"
    assert unit_text(presentation.units(vane, 2)["force_x_N"]) == "N/m" and presentation.settings_units(vane)["run.t_end"] == "T"
