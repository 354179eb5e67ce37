"""``pelton design --case``: the designed runner's sector as a case file that ``pelton simulate`` runs."""

import math
import tomllib

import pytest
from typer.testing import CliRunner

from analysis.design import preliminary_design
from analysis.metrics import STANDARD_GRAVITY
from pelton_app import casefile
from pelton_app.cli import app
from pelton_app.design_case import DesignCaseError, runner_case

EXAMPLE = preliminary_design(500.0, 1.2, jets=2)
"""The README's design: D = 1.223 m, d_j = 89 mm, 22 buckets, V_j = 96 m/s."""


def test_full_scale_is_the_designed_runner_turning_at_its_speed_ratio():
    tables, header = runner_case(EXAMPLE)
    assert tables["case"]["kind"] == "runner"
    assert tables["jet"]["diameter"] == pytest.approx(EXAMPLE.jet_diameter_m, rel=1e-4)
    assert tables["jet"]["speed"] == pytest.approx(EXAMPLE.jet_velocity_m_s, rel=1e-4)
    assert tables["geometry"] == {"preset": "double-cup", "pitch_ratio": pytest.approx(EXAMPLE.jet_ratio, rel=1e-4), "n_buckets": 22, "sector": 3,
                                  "bucket": {"exit_angle": 165.0}}
    # phi once: u / sqrt(2 g H) on the net head in the design, on the jet's own head in the case
    u = EXAMPLE.bucket_speed_m_s
    assert tables["motion"]["phi"] == pytest.approx(u / EXAMPLE.jet_velocity_m_s, rel=1e-12) == pytest.approx(EXAMPLE.phi / EXAMPLE.cv)
    assert tables["resolution"] == {"dp": pytest.approx(EXAMPLE.jet_diameter_m / 10, rel=1e-3), "dim": 3, "symmetry_plane": True}
    assert "full scale" in header and "phi/Cv = 0.5" in header


def test_a_froude_model_keeps_the_jet_froude_number_and_states_its_reynolds_number():
    tables, header = runner_case(EXAMPLE, model_jet_diameter=0.037, across=8)
    d, v = tables["jet"]["diameter"], tables["jet"]["speed"]
    froude = EXAMPLE.jet_velocity_m_s / math.sqrt(STANDARD_GRAVITY * EXAMPLE.jet_diameter_m)
    assert v / math.sqrt(STANDARD_GRAVITY * d) == pytest.approx(froude, rel=1e-4)
    assert tables["motion"]["phi"] == pytest.approx(0.5) and tables["geometry"]["n_buckets"] == 22
    assert tables["resolution"]["dp"] <= d / 8 and tables["resolution"]["dp"] == pytest.approx(d / 8, rel=1e-3)
    scale = EXAMPLE.jet_diameter_m / 0.037
    reynolds = v * d / EXAMPLE.kinematic_viscosity_m2_s
    assert f"model scale 1:{scale:.4g}" in header and f"Reynolds number V_j d_j/nu = {reynolds:.3e}" in header
    assert f"(full scale {EXAMPLE.jet_reynolds:.3e})" in header


@pytest.mark.parametrize("options, words", [({"across": 4}, "--across must be at least 6"), ({"model_jet_diameter": 0.2}, "--model-jet must be"),
                                            ({"model_jet_diameter": -1.0}, "--model-jet must be")])
def test_a_case_out_of_range_is_refused_naming_the_option(options, words):
    with pytest.raises(DesignCaseError, match=words):
        runner_case(EXAMPLE, **options)


def test_the_written_case_is_a_runner_sector_that_pelton_simulate_builds(tmp_path):
    path = tmp_path / "r.toml"
    done = CliRunner().invoke(app, ["design", "--head", "500", "--flow", "1.2", "--jets", "2", "--case", str(path), "--model-jet", "0.037",
                                    "--across", "6", "--json"])
    assert done.exit_code == 0, done.output
    assert str(path) in done.stdout and tomllib.loads(path.read_text())["resolution"]["dim"] == 3
    case = casefile.load(str(path))
    prepared = casefile.prepare(case)  # the scene pelton simulate runs: three buckets, half domain
    assert [body.name for body in prepared.scene.bodies] == ["bucket1", "bucket2", "bucket3"]
    assert prepared.scene.dim == 3 and prepared.scene.symmetry_axis == 0
    assert prepared.settings["n_buckets"] == 22 and prepared.settings["phi"] == pytest.approx(0.5)
    refused = CliRunner().invoke(app, ["design", "--model-jet", "0.037"])
    assert refused.exit_code == 2 and refused.stderr.strip() == "error: --model-jet scales the case file of --case: give --case FILE.toml too"
