"""Design optimisation: the seeded TPE loop on analytic objectives (finds the optimum, replays
from the cache, continues a larger budget, gives the same candidates on Dask), invalid and failed
candidates, the scatter of a perturbed candidate, the bucket objective's invalid shapes, and
``pelton optimise`` on bad files and end to end with a stand-in bucket case; one real
rotating-bucket evaluation once that case exists."""

import dataclasses
import json
import math
import types

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from pelton_app import optimise as opt
from pelton_app.commands.optimise import file_path
from pelton_app.commands.optimise import optimise as optimise_command

OPTIMUM = {"x": 0.3, "y": -0.2}
BOX = {"x": (-1.0, 1.0), "y": (-1.0, 1.0)}
FAR_START = {"x": -0.8, "y": 0.8}


def paraboloid(p):
    """Maximum 0 at OPTIMUM."""
    return -((p["x"] - OPTIMUM["x"]) ** 2) - (p["y"] - OPTIMUM["y"]) ** 2


def noisy(p, phase=0.0):
    """The paraboloid plus a 0.01-amplitude ripple of the start phase (a stand-in for SPH noise)."""
    return paraboloid(p) + 0.01 * math.sin(2.0 * math.pi * phase)


def no_bucket_right_of_half(p):
    """The paraboloid, with every candidate x > 0.5 impossible."""
    if p["x"] > 0.5:
        raise opt.InvalidCandidate(f"x = {p['x']:g} > 0.5")
    return paraboloid(p)


def always_broken(p):
    raise RuntimeError("no run can have this setting")


def distance(params):
    return math.hypot(params["x"] - OPTIMUM["x"], params["y"] - OPTIMUM["y"])


def stored_lines(cache):
    return (cache / opt.EVALUATIONS_FILE).read_text().splitlines()


def test_tpe_finds_the_optimum_of_a_paraboloid_within_its_budget(tmp_path):
    """40 evaluations in the box [-1, 1]^2 from a far start.

    Tolerance 0.15 (7.5 % of the box side): over seeds 0-59 the search's worst distance from the
    optimum was 0.126 (median 0.056), while 40 uniform random points come within 0.15 only half
    the time (1 - (1 - pi 0.15^2 / 4)^40 = 0.51), so a search no better than random would fail.
    """
    outcome = opt.optimise(paraboloid, BOX, budget=40, seed=0, cache_dir=tmp_path, start=FAR_START)
    assert len(outcome.evaluations) == 40 and outcome.performed == 40
    assert outcome.evaluations[0].params == FAR_START
    assert distance(outcome.best.params) < 0.15
    assert outcome.best_so_far()[-1] == outcome.best.value
    assert all(a <= b for a, b in zip(outcome.best_so_far(), outcome.best_so_far()[1:]))
    assert len(stored_lines(tmp_path)) == 40


def test_rerun_evaluates_nothing_and_a_larger_budget_continues_the_search(tmp_path):
    first = opt.optimise(paraboloid, BOX, budget=12, seed=3, cache_dir=tmp_path)
    again = opt.optimise(paraboloid, BOX, budget=12, seed=3, cache_dir=tmp_path)
    assert (first.performed, again.performed, again.cached) == (12, 0, 12)
    assert [e.key for e in again.evaluations] == [e.key for e in first.evaluations]
    longer = opt.optimise(paraboloid, BOX, budget=20, seed=3, cache_dir=tmp_path)
    assert (longer.performed, longer.cached) == (8, 12)
    assert [e.key for e in longer.evaluations[:12]] == [e.key for e in first.evaluations]
    other_seed = opt.optimise(paraboloid, BOX, budget=4, seed=4, cache_dir=tmp_path)
    assert other_seed.performed == 4
    assert len(stored_lines(tmp_path)) == 24


@pytest.fixture(scope="module")
def client():
    """A LocalCluster of two worker processes, one thread each."""
    import logging

    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        with Client(cluster) as c:
            yield c


@pytest.mark.timeout(120)
def test_candidates_on_dask_are_those_of_the_serial_search(tmp_path, client):
    serial = opt.optimise(paraboloid, BOX, budget=12, seed=5, cache_dir=tmp_path / "serial", batch=4)
    parallel = opt.optimise(paraboloid, BOX, budget=12, seed=5, client=client, cache_dir=tmp_path / "dask", batch=4)
    assert [e.params for e in parallel.evaluations] == [e.params for e in serial.evaluations]
    assert [e.value for e in parallel.evaluations] == [e.value for e in serial.evaluations]
    records = [json.loads(line) for line in stored_lines(tmp_path / "dask")]
    assert len({r["worker"] for r in records}) == 2  # both workers took candidates


def test_invalid_candidates_are_stored_with_their_cause_and_penalised(tmp_path):
    outcome = opt.optimise(no_bucket_right_of_half, BOX, budget=24, seed=2, cache_dir=tmp_path, penalty=-10.0)
    invalid = [e for e in outcome.evaluations if e.status == "invalid"]
    assert invalid and all(e.params["x"] > 0.5 and e.value is None for e in invalid)
    assert all(e.record["cause"].startswith("InvalidCandidate: x = ") for e in invalid)
    assert outcome.best.params["x"] <= 0.5
    records = {json.loads(line)["key"]: json.loads(line) for line in stored_lines(tmp_path)}
    assert {records[e.key]["status"] for e in invalid} == {"invalid"}


def test_a_first_batch_that_fails_whole_stops_the_search(tmp_path):
    with pytest.raises(opt.OptimiseError, match="RuntimeError: no run can have this setting"):
        opt.optimise(always_broken, BOX, budget=30, seed=0, cache_dir=tmp_path, penalty=0.0)
    assert len(stored_lines(tmp_path)) == 4  # one batch, not the budget


@pytest.mark.parametrize(
    "bounds, start, message",
    [
        ({}, None, "bounds must name at least one parameter"),
        ({"x": (1.0, -1.0)}, None, "bounds of 'x' must be finite with lo < hi"),
        ({"x": (-1.0, 1.0)}, {"x": 2.0}, "start design's x = 2 lies outside its bounds"),
    ],
)
def test_bad_bounds_and_starts_are_refused(tmp_path, bounds, start, message):
    with pytest.raises(opt.OptimiseInputError, match=message):
        opt.optimise(paraboloid, bounds, budget=4, seed=0, cache_dir=tmp_path, start=start)


def test_scatter_of_one_candidate_over_perturbed_starts(tmp_path):
    objective = opt.FunctionObjective(noisy)
    phases = [0.0, 0.25, 0.5, 0.75]
    result = opt.scatter(objective, OPTIMUM, [{"phase": p} for p in phases], cache_dir=tmp_path)
    expected = [0.01 * math.sin(2.0 * math.pi * p) for p in phases]
    assert result.values == pytest.approx(expected, abs=1e-15)
    assert result.std == pytest.approx(np.std(expected, ddof=1))
    assert len(stored_lines(tmp_path)) == 4  # each replica under its own key
    opt.scatter(objective, OPTIMUM, [{"phase": p} for p in phases], cache_dir=tmp_path)
    assert len(stored_lines(tmp_path)) == 4


def test_bucket_objective_keys_and_invalid_shapes():
    objective = opt.BucketObjective(phi=0.46, jet_speed=20.0, jet_diameter=0.037, dp=0.0037)
    start = objective.start(["exit_angle", "main_radius"])
    assert start == {"exit_angle": 165.0, "main_radius": pytest.approx(0.0222)}
    settings = objective.settings(start)
    assert settings["bucket.exit_angle"] == 165.0 and settings["dp"] == 0.0037 and "device" not in settings
    assert objective.replica(device="cuda:0").settings(start) == settings  # the device is not in the key
    assert objective.replica(phi=0.5).settings(start)["phi"] == 0.5
    assert objective.replica(t_end=0.3).settings(start)["t_end"] == 0.3
    record = opt.evaluate(objective, {"exit_angle": 150.0, "main_radius": 0.03})
    assert record["status"] == "invalid"
    assert record["cause"].startswith("InvalidCandidate: width = 0.1147 m cannot be reached")


# -- the command ---------------------------------------------------------------------------


@pytest.fixture
def app():
    group = typer.Typer()
    group.command("optimise")(optimise_command)

    @group.callback()
    def root():
        """Command group under test."""

    return group


def stand_in_run(dp=None, device="cpu", walls="adami", dim=None, *, preset="double-cup", bucket=None, phi=0.46, jet_speed=20.0, jet_diameter=0.037, t_end=1.0):
    """A rotating-bucket case of the real case's interface whose efficiency is analytic.

    Euler's 2 (1 - cos beta) phi (1 - phi) for the exit angle, times a bell in the main radius
    about 20 mm: the optimum is the largest exit angle and a 20 mm bottom radius.
    """
    from analysis.turbine import hydraulic_efficiency
    from geometry.bucket import PRESETS
    from pelton_app.cases.result import VerifyResult

    shape = dataclasses.replace(PRESETS[preset](jet_diameter), **(bucket or {}))
    efficiency = float(hydraulic_efficiency(phi, 1.0, shape.exit_angle)) * math.exp(-(((shape.main_radius - 0.020) / 0.004) ** 2))
    extras = {"efficiency": efficiency, "torque_nm": 10.0 * efficiency, "outflow_angle_deg": shape.exit_angle - 5.0}
    return VerifyResult("bucket-rotating", "stand-in", 0.0, "analytic", 0.01, 100, 10, device, extras)


@pytest.fixture
def stand_in_case(monkeypatch):
    """``bucket-rotating`` replaced by :func:`stand_in_run` in this process."""
    from pelton_app import cases

    monkeypatch.setitem(cases.CASES, opt.BUCKET_CASE, types.SimpleNamespace(run=stand_in_run))
    return stand_in_run


GOOD = """
[optimise]
name = "t"
budget = 8
seed = 1
batch = 4
[parameters]
exit_angle = [150.0, 178.0]
main_radius = [0.016, 0.028]
[operating]
phi = 0.46
jet_speed = 20.0
jet_diameter = 0.037
dp = 0.0037
"""


@pytest.mark.parametrize(
    "edit, message",
    [
        (("budget = 8", "budget = 0"), "t.toml: optimise.budget: Input should be greater than or equal to 1"),
        (("seed = 1", "seed = 1\nbudgte = 3"), "t.toml: optimise.budgte: Extra inputs are not permitted"),
        (("exit_angle = [150.0, 178.0]", "exit_angel = [150.0, 178.0]"), "t.toml: parameters.exit_angel is not a bucket dimension"),
        (("main_radius = [0.016, 0.028]", "main_radius = [0.028, 0.016]"), "t.toml: parameters.main_radius must be [lo, hi] with lo < hi"),
        (("exit_angle = [150.0, 178.0]", "exit_angle = [170.0, 178.0]"), "t.toml: parameters.exit_angle: the double-cup preset's 165 (the start design) lies outside [170, 178]"),
        (("phi = 0.46", "phi = 1.5"), "t.toml: operating.phi: Input should be less than 1"),
        (("dp = 0.0037", "dp = 0.0037\n[options]\nwalls_x = 1"), "t.toml: unknown option 'walls_x' of case 'bucket-rotating'"),
        (("budget = 8", "budget = 8\ncase = \"jet-plat\""), "t.toml: optimise.case: unknown case 'jet-plat'"),
        (("[optimise]", "[optimize]"), "t.toml: optimise: Field required"),
    ],
)
def test_command_bad_files_are_one_line_and_exit_2(tmp_path, app, stand_in_case, edit, message):
    path = tmp_path / "t.toml"
    path.write_text(GOOD.replace(*edit))
    result = CliRunner().invoke(app, ["optimise", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"error: {message}"), result.stderr
    assert result.stderr.count("\n") == 1 and result.stdout == ""
    assert not (tmp_path / "out").exists()


def test_command_missing_file_is_one_line(app):
    result = CliRunner().invoke(app, ["optimise", "no-such.toml"])
    assert result.exit_code == 2
    assert result.stderr == "error: cannot read optimisation file 'no-such.toml': No such file or directory\n"


def test_shipped_file_searches_two_parameters_with_a_budget_of_30_or_more(stand_in_case):
    spec, objective, start = opt.load_optimisation(file_path("bucket_2d.toml"))
    assert len(spec.parameters) >= 2 and spec.optimise.budget >= 30
    assert objective.case == "bucket-rotating" and objective.metric == "efficiency"
    assert set(start) == set(spec.parameters)


@pytest.fixture
def threads_scheduler():
    """A cluster of two worker threads in this process, so that they see the stand-in case."""
    import logging

    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        with Client(cluster):
            yield cluster.scheduler_address


@pytest.mark.timeout(180)
def test_command_end_to_end_writes_the_report_and_resumes(tmp_path, app, stand_in_case, threads_scheduler):
    path = tmp_path / "t.toml"
    path.write_text(GOOD + "[curve]\nphi = [0.3, 0.5, 0.7]\n[scatter]\noption = \"t_end\"\nvalues = [1.0, 1.5]\n")
    out = tmp_path / "out"
    args = ["optimise", str(path), "--scheduler", threads_scheduler, "--out", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[1].startswith("[1/8] ok") and "exit_angle=165 main_radius=0.0222" in lines[1]
    assert lines[-1].startswith("optimise t: 8 evaluated, 0 stored, best efficiency")
    for name in ("evaluations.jsonl", "history.csv", "convergence.png", "best.json", "profiles.png", "best_bucket.stl", "efficiency_phi.png"):
        assert (out / name).stat().st_size > 0, name
    best = json.loads((out / "best.json").read_text())
    assert best["counts"]["ok"] + best["counts"]["invalid"] == 8
    assert best["start"]["params"] == {"exit_angle": 165.0, "main_radius": pytest.approx(0.0222)}
    assert best["gain"] == best["best"]["value"] - best["start"]["value"] >= 0.0
    assert [c["phi"] for c in best["curve"]] == [0.3, 0.5, 0.7]
    assert best["scatter"]["best"]["std"] == 0.0  # the stand-in ignores t_end
    # 8 candidates, 3 curve points, 2 x 2 scatter replicas
    assert len((out / "evaluations.jsonl").read_text().splitlines()) <= 8 + 3 + 4
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 0
    assert again.stdout.splitlines()[-1].startswith("optimise t: 0 evaluated, 8 stored")


# -- one real evaluation -------------------------------------------------------------------


def _bucket_case_missing():
    from pelton_app.cases import VerifyInputError, get_case

    try:
        get_case(opt.BUCKET_CASE)
    except VerifyInputError:
        return True
    return False


@pytest.mark.skipif(_bucket_case_missing(), reason="the bucket-rotating case does not exist yet")
@pytest.mark.timeout(300)
def test_one_real_bucket_evaluation_at_a_tiny_size_reuses_the_kernels():
    """Two candidates at d_j / 6 (the coarsest the case takes), a quarter of the case's simulated
    time (about 1 000 steps, 2 s each on the CPU once the kernels are built): the record is ok,
    the efficiency lies between 0 and Euler's bound for a full reversal, 4 phi (1 - phi), and
    the second shape is run by the kernels of the first (one scheme, no new build)."""
    from sph.interaction import make_interaction_kernel

    phi = 0.46
    objective = opt.BucketObjective(phi=phi, jet_speed=20.0, jet_diameter=0.037, dp=0.037 / 6, options={"t_end": 0.0087})
    first = opt.evaluate(objective, {"exit_angle": 165.0})
    assert first["status"] == "ok", first.get("cause")
    measures = first["measures"]
    assert 0.0 < measures["efficiency"] <= 4.0 * phi * (1.0 - phi)
    assert math.isfinite(measures["torque_nm"]) and math.isfinite(measures["outflow_angle_deg"])
    built = make_interaction_kernel.cache_info().misses
    second = opt.evaluate(objective, {"exit_angle": 172.0})
    assert second["status"] == "ok", second.get("cause")
    assert second["measures"]["efficiency"] != measures["efficiency"]
    assert make_interaction_kernel.cache_info().misses == built  # another shape, the same scheme
