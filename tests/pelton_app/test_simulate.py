"""``pelton simulate``: the run directory of the default case at a tiny size, refusals, a health
stop, and interrupted runs (Ctrl-C, SIGKILL at a seeded random moment) that resume to the same
final state bit for bit as an uninterrupted run on the CPU."""

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from pelton_app import casefile
from pelton_app import run as runs
from pelton_app.cli import app
from pelton_app.cases import jet_plate
from pelton_app.cases.case import write_instants

REPO = Path(__file__).resolve().parents[2]
TINY = ["hydrostatic", "--set", "resolution.dp=0.05", "--set", "run.t_end=0.5", "--set", "run.output_every=0.01",
        "--set", "run.checkpoint_every=1", "--set", "run.snapshot_every=5"]
"""The 2D tank at H/dp = 8 for 0.5 s, 50 write instants each with a checkpoint (about 850 steps,
2.5 s of stepping on the CPU)."""


def invoke(*args):
    return CliRunner().invoke(app, ["simulate", *args])


def spawn(*args, cwd):
    """``pelton simulate ARGS`` in a new process (the package from this checkout)."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen([sys.executable, "-m", "pelton_app.cli", "simulate", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def final_state(directory):
    """What must match bit for bit: the solver's arrays, the result (less its wall time), the
    snapshot times, the last snapshot's arrays and the time series (less wall time)."""
    import pyvista as pv

    from reports.vtk import read_pvd

    with np.load(directory / "checkpoint" / "solver.npz") as data:  # the wall times differ from run to run
        solver = {k: data[k] for k in data.files if "wall_s" not in k}
    summary = json.loads((directory / "summary.json").read_text())
    result = dict(summary["result"])
    result.pop("wall_s")
    snapshots, arrays = [], {}
    if (directory / "snapshots").is_dir():
        snapshots = read_pvd(directory / "snapshots" / "particles.pvd")
        last = pv.read(snapshots[-1][1])
        arrays = {name: np.asarray(last.point_data[name]) for name in last.point_data}
    rows = (directory / "timeseries.csv").read_text().splitlines()
    header = rows[0].split(",")
    keep = [i for i, name in enumerate(header) if name != "wall_s"]
    table = [[r.split(",")[i] for i in keep] for r in rows]
    return solver, result, [t for t, _ in snapshots], arrays, table, summary


def assert_same(a, b):
    solver_a, result_a, times_a, arrays_a, table_a, _ = a
    solver_b, result_b, times_b, arrays_b, table_b, _ = b
    assert set(solver_a) == set(solver_b)
    for name in solver_a:
        assert np.array_equal(solver_a[name], solver_b[name], equal_nan=solver_a[name].dtype.kind in "fc"), name
    assert result_a == result_b and times_a == times_b and table_a == table_b
    for name in arrays_a:
        assert np.array_equal(arrays_a[name], arrays_b[name]), name


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The tiny run uninterrupted, in this process."""
    directory = tmp_path_factory.mktemp("runs") / "reference"
    result = invoke(*TINY, "--out", str(directory), "--no-report")
    assert result.exit_code == 0, result.output
    return directory, final_state(directory)


def test_default_case_at_a_tiny_size_writes_the_run_directory(tmp_path):
    out = tmp_path / "quick"
    result = invoke("--set", "resolution.dp=0.05", "--set", "run.t_end=20.5", "--set", "run.output_every=0.5", "--set", "run.snapshot_every=10", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert "jet-plate-quick" in result.stdout and f"run directory: {out}" in result.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) >= {"case", "name", "description", "result", "settings", "wall_s", "device", "particles", "steps",
                            "started_at", "finished_at", "status", "cause", "versions", "health"}
    assert (summary["case"], summary["name"], summary["status"], summary["device"]) == ("jet-plate", casefile.DEFAULT_CASE, "finished", "cpu")
    assert set(summary["versions"]) == {"pelton", "warp", "numpy", "python"}
    assert summary["result"]["case"] == "jet-plate" and summary["result"]["d_over_dp"] == 4 and summary["steps"] == summary["result"]["steps"]
    assert [c["name"] for c in summary["result"]["curves"]] == ["wall_pressure_profile"]
    # the window and the labels are the run's own: it ends inside tU/L = 20-40
    assert summary["result"]["window_tU_L"] == [20.0, 20.5] and summary["result"]["metric"].endswith("tU/L = 20-20.5")
    assert "(tU/L = 20-20.5)" in summary["result"]["curves"][0]["title"]
    # what the report leads with: the headline, units per metre of span (2D), the case's verdict
    shown = summary["presentation"]
    assert [row["name"] for row in shown["headline"]] == ["mean_ratio", "wall_mean_ratio", "force_ratio"]
    assert shown["units"]["plate_force_N"] == "N/m_span" and shown["main_chart"] == "wall_pressure_profile"
    assert shown["settings_units"]["run.t_end"] == "L/U0" and shown["settings_units"]["effective_physics.rho0"] == "kg/m**3"
    assert summary["verdict"]["status"] in ("within tolerance", "flagged", "silent failure")
    # the resolved case: every default filled in, and it is the summary's settings
    resolved = tomllib.loads((out / "case.toml").read_text())
    assert resolved["resolution"] == {"dp": 0.05, "dim": 2} and resolved["run"]["t_end"] == 20.5 and resolved["physics"]["alpha"] == jet_plate.ALPHA
    assert resolved == summary["settings"]
    # with the physics the run used: Physics' defaults under the case's PHYSICS (no gravity)
    effective = resolved["effective_physics"]
    assert effective["gravity"] == [0.0, 0.0, 0.0] and effective["h_over_dp"] == 1.7 and effective["viscosity"]["alpha"] == jet_plate.ALPHA
    assert effective["c0"] == effective["c0_factor"] * jet_plate.SPEED
    # the time series: t_s first, the case's columns, then the run's
    instants = len(write_instants(20.5, 0.5))
    rows = (out / "timeseries.csv").read_text().splitlines()
    assert rows[0].split(",") == list(jet_plate.COLUMNS) + list(runs.RUN_COLUMNS)
    assert len(rows) == 1 + instants and float(rows[-1].split(",")[0]) == pytest.approx(20.5 * jet_plate.GAP / jet_plate.SPEED)
    # snapshots: the start, every 50th write instant and the last; ParaView's series reads back
    import pyvista as pv

    from reports.vtk import read_pvd

    snapshots = read_pvd(out / "snapshots" / "particles.pvd")
    assert len(snapshots) == 1 + instants // 10 + (instants % 10 > 0) and snapshots[0][0] == 0.0
    last = pv.read(snapshots[-1][1])
    assert last.points.dtype == np.float32 and last.n_points == summary["result"]["particles"]
    assert {"pressure", "velocity", "kind"} <= set(last.point_data)
    with np.load(out / "checkpoint" / "solver.npz") as data:  # one file: the solver, the series, the run's wall time
        assert {"pos", "press", "t", "extra:series:s:t_s", "extra:run:wall_s"} <= set(data.files)
    try:
        import reports.html  # noqa: F401
    except ImportError:
        assert "warning: report.html not written" in result.stderr
    else:
        html = (out / "report.html").read_text()
        assert html.index('<section id="headline">') < html.index('<section id="histories">') < html.index('<section id="case">')
        settings = html[html.index('<section id="case">'):]
        assert "<td><code>run.t_end</code></td><td>20.5</td><td>L/U0</td>" in settings
        assert "<td><code>effective_physics.rho0</code></td><td>1000</td><td>kg/m³</td>" in settings
    assert not list(out.rglob("*.part*")), "temporary files left behind"


def test_existing_run_is_not_overwritten(reference, tmp_path):
    directory, _ = reference
    before = {p: p.read_bytes() for p in directory.rglob("*") if p.is_file()}
    result = invoke(*TINY, "--out", str(directory))
    assert result.exit_code == 2 and result.stdout == ""
    assert result.stderr.strip() == f"error: {directory} already holds a run (summary.json): use --resume to continue it, --force to start over, or another --out"
    assert {p: p.read_bytes() for p in directory.rglob("*") if p.is_file()} == before
    # --force starts over: the old run's files go, the new run's come
    copy = tmp_path / "copy"
    shutil.copytree(directory, copy)
    (copy / "report.pdf").write_text("old")
    result = invoke("hydrostatic", "--set", "resolution.dp=0.1", "--set", "run.t_end=0.05", "--out", str(copy), "--force", "--no-report", "--set", "outputs.snapshots=false")
    assert result.exit_code == 0, result.output
    assert not (copy / "report.pdf").exists() and not (copy / "snapshots").exists()
    assert json.loads((copy / "summary.json").read_text())["settings"]["resolution"]["dp"] == 0.1


@pytest.mark.parametrize(
    "args, message",
    [
        (["--resume"], "--resume needs --out DIR"),
        (["--resume", "--out", "nowhere"], "nowhere holds no run to resume (no case.toml)"),
        (["hydrostatic", "--resume", "--out", "{ref}"], "drop the CASE argument and --set"),
        (["--resume", "--out", "{ref}"], "holds a finished run without its report: write it with pelton report"),
        (["no-such-case"], "no case file 'no-such-case' and no shipped case of that name"),
        (["hydrostatic", "--set", "resolution.dp=0.03"], "resolution.dp: dp = 0.03 m does not divide the water depth"),
    ],
)
def test_refusals_are_one_line(reference, args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke(*[a.replace("{ref}", str(reference[0])) for a in args])
    assert result.exit_code == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0]
    assert not (tmp_path / "runs").exists()


def test_a_health_stop_is_recorded_as_failed(tmp_path):
    out = tmp_path / "unstable"
    result = invoke("hydrostatic", "--set", "resolution.dp=0.1", "--set", "physics.dt_min=0.01", "--out", str(out), "--no-report")
    assert result.exit_code == 1
    estimate, error = result.stderr.strip().splitlines()  # the estimate first, then the one line of the cause
    assert estimate.startswith("estimate: ") and error.startswith("error: ") and "time step collapsed below its guard dt_min" in error
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["result"] == {} and summary["cause"].startswith("run stopped: time step collapsed")
    assert summary["health"]["step"] == 1 and summary["health"]["cause"] == "time step collapsed below its guard dt_min"


def wait_for_checkpoint(process, directory, timeout=120.0):
    """Block until the run has written its first checkpoint."""
    start = time.monotonic()
    while not (directory / "checkpoint" / "solver.npz").is_file():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() - start < timeout
        time.sleep(0.05)


def test_ctrl_c_stops_cleanly_and_resume_repeats_the_run(reference, tmp_path):
    out = tmp_path / "interrupted"
    process = spawn(*TINY, "--out", str(out), "--no-report", cwd=tmp_path)
    wait_for_checkpoint(process, out)
    process.send_signal(signal.SIGINT)
    sent = time.monotonic()
    stdout, stderr = process.communicate(timeout=120)
    # it stops after the step in progress (tests/sph/test_checkpoint.py times that), writes its
    # checkpoint and summary, and exits
    assert time.monotonic() - sent < 10.0
    assert process.returncode == 130, stderr
    assert "stopping after this time step" in stderr and "continue with pelton simulate --resume" in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["result"] == {}
    rows = (out / "timeseries.csv").read_text().splitlines()
    with np.load(out / "checkpoint" / "solver.npz") as data:  # the checkpoint is at the step where it stopped
        assert float(rows[-1].split(",")[0]) <= float(data["t"][0]) < 0.5 and len(data["extra:series:s:t_s"]) == len(rows) - 1
    result = invoke("--resume", "--out", str(out), "--no-report")
    assert result.exit_code == 0, result.output
    resumed = final_state(out)
    assert_same(resumed, reference[1])
    assert resumed[5]["started_at"] == summary["started_at"] and resumed[5]["wall_s"] >= summary["wall_s"]


def test_sigkill_at_a_random_moment_then_resume_is_bitwise_the_same(reference, tmp_path):
    # a seeded moment: a random write instant of the 50, then a random fraction of a write
    # interval, so the kill lands in a step, a snapshot or a checkpoint being written
    rng = random.Random(20261212)
    instant, delay = rng.randint(2, 40), rng.uniform(0.0, 0.03)
    out = tmp_path / "killed"
    process = spawn(*TINY, "--out", str(out), "--no-report", cwd=tmp_path)
    wait_for_checkpoint(process, out)
    series = out / "timeseries.csv"
    while len(series.read_text().splitlines()) <= instant:
        assert process.poll() is None, process.communicate()
        time.sleep(0.002)
    time.sleep(delay)
    assert process.poll() is None, "the run ended before the kill"
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=60)
    # whatever was written is whole: every file under its final name reads back
    from reports.vtk import read_pvd

    for path in out.rglob("*.npz"):
        if ".tmp" not in path.name:
            np.load(path).files
    for _, snapshot in read_pvd(out / "snapshots" / "particles.pvd"):
        assert snapshot.is_file()
    casefile.load(str(out / "case.toml"))
    assert not (out / "summary.json").exists()
    resumed = spawn("--resume", "--out", str(out), "--no-report", cwd=tmp_path)
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, stderr
    assert_same(final_state(out), reference[1])


MOVING = ["bucket-rotating", "--set", f"resolution.dp={0.037 / 6!r}", "--set", "run.t_end=0.02", "--set", "run.checkpoint_every=3",
          "--set", "outputs.snapshots=false"]
"""The 2D bucket section moving under the jet (an inlet, a moving tracked body, the case's
momentum balance over each write interval carried in ``Prepared.memory``) at d_j/dp = 6 for
0.02 s: 40 write instants, about 2000 steps, some 10 s of stepping on the CPU."""


def test_a_second_ctrl_c_stops_at_once(tmp_path):
    out = tmp_path / "twice"
    process = spawn(*TINY, "--out", str(out), "--no-report", cwd=tmp_path)
    wait_for_checkpoint(process, out)
    process.send_signal(signal.SIGINT)
    process.send_signal(signal.SIGINT)
    sent = time.monotonic()
    _, stderr = process.communicate(timeout=60)
    assert time.monotonic() - sent < 10.0 and process.returncode == 130, stderr
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    assert invoke("--resume", "--out", str(out), "--no-report").exit_code == 0


def test_random_sigint_and_sigkill_with_an_inlet_and_a_moving_body_resume_bit_for_bit(tmp_path):
    """Two SIGKILLs and two SIGINTs at seeded random moments, each followed by --resume: the
    result and every row of the time series (less the wall time) equal the uninterrupted run's."""
    straight = tmp_path / "straight"
    process = spawn(*MOVING, "--out", str(straight), "--no-report", cwd=tmp_path)
    started = time.monotonic()
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stderr
    length = time.monotonic() - started
    reference = final_state(straight)
    assert len(reference[4]) == 41 and any(float(row[1]) != 0.0 for row in reference[4][1:])  # the jet loads the bucket
    rng = random.Random(25)
    out = tmp_path / "interrupted"
    args = [*MOVING, "--out", str(out), "--no-report"]
    outcomes, finished = [], False
    for sig in rng.sample([signal.SIGKILL, signal.SIGKILL, signal.SIGINT, signal.SIGINT], 4):
        process = spawn(*args, cwd=tmp_path)
        time.sleep(rng.uniform(0.1, 0.45) * length)  # each session starts up again, then steps from its checkpoint
        if process.poll() is not None:  # finished before the signal: nothing left to interrupt
            assert process.returncode == 0, process.communicate()
            finished = True
            break
        process.send_signal(sig)
        sent = time.monotonic()
        _, stderr = process.communicate(timeout=60)
        if sig == signal.SIGINT and process.returncode == 130 and "stopping after this time step" in stderr:
            assert time.monotonic() - sent < 10.0, "Ctrl-C did not stop the run promptly"
        outcomes.append((sig.name, process.returncode))
        summary = out / "summary.json"
        if summary.is_file() and json.loads(summary.read_text()).get("status") == "finished":
            finished = True  # the run had ended when the signal came: nothing left to resume
            break
        args = ["--resume", "--out", str(out), "--no-report"]
    if not finished:
        process = spawn(*args, cwd=tmp_path)
        _, stderr = process.communicate(timeout=300)
        assert process.returncode == 0, (outcomes, stderr)
    assert ("SIGKILL", -9) in outcomes and ("SIGINT", 130) in outcomes, outcomes
    assert_same(final_state(out), reference)


def test_a_run_in_progress_is_locked_against_force_and_resume(tmp_path):
    out = tmp_path / "busy"
    process = spawn(*TINY, "--out", str(out), "--no-report", cwd=tmp_path)
    try:
        wait_for_checkpoint(process, out)
        for args in ([*TINY, "--force"], ["--resume"]):
            before = (out / "case.toml").read_bytes()
            result = invoke(*args, "--out", str(out), "--no-report")
            assert result.exit_code == 2, result.output
            lines = result.stderr.strip().splitlines()
            assert len(lines) == 1 and f"{out} is in use by another run (process {process.pid})" in lines[0]
            assert (out / "case.toml").read_bytes() == before
    finally:
        process.kill()
        process.communicate()
    # the lock went with the process: the run resumes
    assert invoke("--resume", "--out", str(out), "--no-report").exit_code == 0


@pytest.mark.parametrize("where, message", [("file", "is a file, not a directory"), ("file/run", "cannot write the run directory")])
def test_an_unwritable_out_is_one_line(tmp_path, where, message):
    (tmp_path / "file").write_text("keep")
    result = invoke(*TINY, "--out", str(tmp_path / where), "--no-report")
    assert result.exit_code == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]
    assert (tmp_path / "file").read_text() == "keep"


@pytest.mark.parametrize("damage, message", [
    ("edit", "was written with other settings than this run's: restore the run's own case.toml"),
    ("truncate", "cannot be read (BadZipFile"),
    ("garbage", "cannot be read"),
])
def test_resume_of_a_changed_case_or_a_damaged_checkpoint_is_one_line(reference, tmp_path, damage, message):
    out = tmp_path / "run"
    shutil.copytree(reference[0], out)
    (out / "summary.json").unlink()  # as if it had been killed after its last checkpoint
    checkpoint = out / "checkpoint" / "solver.npz"
    if damage == "edit":
        case = (out / "case.toml").read_text()
        assert "cfl" not in case.split("[effective_physics]")[0]
        (out / "case.toml").write_text(case.replace("[physics]\n", "[physics]\ncfl = 0.1\n", 1))
    elif damage == "truncate":
        checkpoint.write_bytes(checkpoint.read_bytes()[:1000])
    else:
        checkpoint.write_bytes(b"not a checkpoint")
    before = checkpoint.read_bytes()
    result = invoke("--resume", "--out", str(out), "--no-report")
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()  # the estimate, then the refusal
    assert len(lines) == 2 and lines[0].startswith("estimate: "), lines
    assert lines[1].startswith("error: cannot resume: checkpoint") and message in lines[1], lines
    assert checkpoint.read_bytes() == before


def test_a_run_past_the_cost_limit_is_refused_at_once_with_its_estimate(tmp_path):
    # issue 24: resolution.dp = 0.0001 started 12 M particles on 2 cores with no estimate
    out = tmp_path / "huge"
    start = time.monotonic()
    process = spawn("--set", "resolution.dp=0.0001", "--out", str(out), cwd=tmp_path)
    _, stderr = process.communicate(timeout=60)
    elapsed = time.monotonic() - start
    lines = [line for line in stderr.splitlines() if not line.startswith("Warp CUDA warning")]
    assert process.returncode == 2 and len(lines) == 1, stderr
    assert lines[0].startswith("error: resolution.dp: the run needs about") and "pass --yes to run it anyway" in lines[0]
    assert "particle slots" in lines[0] and "time steps on cpu" in lines[0]
    assert elapsed < 10.0 and not out.exists()


def test_the_estimate_comes_first_and_its_step_floor_holds(reference):
    from pelton_app import cost

    directory, _ = reference
    summary = json.loads((directory / "summary.json").read_text())
    prepared = casefile.prepare(casefile.load(str(directory / "case.toml")), "cpu")
    estimate = prepared.estimate
    assert estimate.slots == summary["particle_slots"] and estimate.fluid + estimate.boundary == summary["particles"]
    # the acoustic floor: the adaptive step is at most CFL h / c0, so the run takes at least as many
    assert estimate.steps <= summary["steps"] <= 1.5 * estimate.steps
    assert estimate.wall_s == pytest.approx(estimate.steps * (estimate.slots / estimate.throughput + cost.STEP_OVERHEAD_S["cpu"]))
    result = invoke(*TINY, "--out", str(directory.parent / "again"), "--no-report")
    assert result.exit_code == 0 and result.stderr.splitlines()[0] == estimate.line()


REFINED = ["jet-plate", "--set", "resolution.dp=0.02", "--set", "resolution.refine=[[-1.0, -1.0], [1.0, 0.46]]", "--set", "run.t_end=24.0",
           "--set", "run.checkpoint_every=5", "--set", "run.snapshot_every=20"]
"""The 2D jet on a plate at d/dp = 10 with the plate and the jet's last 2.3 d in a refinement zone
(d/dp = 5 upstream), to tU/L = 24: 48 write instants, some 15 s of stepping on the CPU."""


def test_a_refined_case_file_runs_shows_both_levels_and_resumes_bit_for_bit(tmp_path):
    """``resolution.refine`` in a case file: the run measures the fine level (the result's
    ``refine`` extra names both), the snapshots hold both levels' particles, and a run stopped
    by Ctrl-C resumes to the uninterrupted run's state bit for bit."""
    import pyvista as pv

    from reports.vtk import read_pvd

    straight = tmp_path / "straight"
    result = invoke(*REFINED, "--out", str(straight), "--no-report")
    assert result.exit_code == 0, result.output
    reference = final_state(straight)
    summary = reference[5]
    levels = summary["result"]["refine"]
    assert levels["dp_coarse"] == pytest.approx(0.04) and levels["fluid_coarse"] > 0 and levels["fluid_fine"] > 0
    assert casefile.parse_case((straight / "case.toml").read_text()).resolution.refine[1][1] == pytest.approx(0.48)
    last = pv.read(read_pvd(straight / "snapshots" / "particles.pvd")[-1][1])
    assert last.n_points > levels["fluid_fine"] + levels["fluid_coarse"]  # both levels' water, walls and sites
    out = tmp_path / "interrupted"
    process = spawn(*REFINED, "--out", str(out), "--no-report", cwd=tmp_path)
    wait_for_checkpoint(process, out)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    resumed = invoke("--resume", "--out", str(out), "--no-report")
    assert resumed.exit_code == 0, resumed.output
    assert_same(final_state(out), reference)
