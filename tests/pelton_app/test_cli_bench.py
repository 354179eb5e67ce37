"""`pelton bench`: the JSON contract of ARCHITECTURE.md and its error paths."""

import json

import typer
from typer.testing import CliRunner

from pelton_app.commands.bench import bench
from pelton_app.study import code_commit

app = typer.Typer()
app.command()(bench)
runner = CliRunner()


def test_bench_json_has_the_contract_keys():
    result = runner.invoke(app, ["--particles", "20000", "--steps", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output.strip().splitlines()[-1])
    for key in ("case", "particles", "steps", "wall_s", "particle_steps_per_s", "device"):
        assert key in data
    assert data["steps"] == 2 and data["particles"] > 10_000
    assert data["particle_steps_per_s"] == data["particles"] * data["steps"] / data["wall_s"]
    assert data["ratio_to_reference"] == data["particle_steps_per_s"] / data["reference_particle_steps_per_s"]
    assert "DualSPHysics" in data["reference"]
    assert data["commit"] == code_commit()  # the result line names the code it measured


def test_bench_prints_its_figure_beside_the_peer_figure():
    result = runner.invoke(app, ["--particles", "20000", "--steps", "2"])
    assert result.exit_code == 0, result.output
    assert "x 2.8e+05 particle-steps/s of DualSPHysics 5.4 OpenMP" in result.output


def test_bench_rejects_bad_input_with_one_line():
    for args, word in ((["--particles", "10"], "--particles"), (["--hdp", "9"], "--hdp"), (["--device", "tpu"], "device")):
        result = runner.invoke(app, args)
        assert result.exit_code == 2
        assert word in result.output and len(result.output.strip().splitlines()) == 1


def test_kernel_profile_refuses_a_cpu_device(capsys):
    """``python3 -m pelton_app.bench --kernels`` times CUDA activity only: on the CPU it says so
    and exits non-zero before building a scene."""
    import pytest

    from pelton_app.bench import main

    with pytest.raises(SystemExit) as stop:
        main(["--device", "cpu", "--kernels", "--particles", "2000"])
    assert stop.value.code != 0
    assert "--kernels times CUDA kernels" in capsys.readouterr().err
