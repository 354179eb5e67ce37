"""`pelton study`: sweep files and their errors, the results store, and tiny studies on a
LocalCluster of two one-thread worker processes (stopped after two runs by a limit, or killed, and
resumed; a failing run recorded with its cause; the command line against the same cluster)."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest
import typer
from typer.testing import CliRunner

from pelton_app import study
from pelton_app.commands.study import study as study_command
from pelton_app.commands.study import sweep_path

TINY = {"dp": 0.05, "t_end": 0.02}
"""Settings of the tiny hydrostatic runs: 64 fluid particles, about 35 steps."""


def sweep_from(text, tmp_path, name="s.toml"):
    """Write ``text`` as a sweep file and load it."""
    path = tmp_path / name
    path.write_text(text)
    return study.load_sweep(path)


def tiny_sweep(sweep_lines):
    """A hydrostatic sweep of the TINY runs with the given ``[sweep]`` lines."""
    return f'[study]\nname = "tiny"\ncase = "hydrostatic"\ndp = {TINY["dp"]}\nt_end = {TINY["t_end"]}\n\n[sweep]\n{sweep_lines}\n'


def read_table(out):
    """Rows of ``results.csv`` in ``out``."""
    with (out / study.TABLE_FILE).open() as fh:
        return list(csv.DictReader(fh))


def test_smoke_sweep_is_four_runs_with_stable_keys():
    sweep = study.load_sweep(sweep_path("smoke.toml"))
    assert (sweep.name, sweep.case, sweep.swept) == ("smoke", "hydrostatic", ["walls", "alpha"])
    assert [r.settings["walls"] for r in sweep.runs] == ["adami", "adami", "dbc", "dbc"]
    assert len({r.key for r in sweep.runs}) == 4
    assert [r.key for r in sweep.runs] == [r.key for r in study.load_sweep(sweep_path("smoke.toml")).runs]
    assert sweep.runs[0].options() == {"dp": 0.05, "t_end": 0.05, "walls": "adami", "alpha": 0.05}


def test_product_zip_blocks_and_duplicates(tmp_path):
    text = """
[study]
name = "blocks"
case = "hydrostatic"
alpha = 0.05
physics.shepard_every = 0

[[sweep]]
walls = ["adami", "dbc"]
[sweep.zip]
dp = [0.05, 0.04]
t_end = [0.02, 0.01]

[[sweep]]
alpha = [0.05, 0.1]
physics.shepard_every = [0, 50]
walls = ["adami"]
dp = [0.05]
t_end = [0.02]
"""
    sweep = sweep_from(text, tmp_path)
    settings = [r.settings for r in sweep.runs]
    # 2 x 2 from the first block, 2 x 2 from the second, one of which repeats the first block's
    assert len(settings) == 7
    assert {"alpha": 0.05, "physics.shepard_every": 0, "walls": "dbc", "dp": 0.04, "t_end": 0.01} in settings
    assert {"alpha": 0.1, "physics.shepard_every": 50, "walls": "adami", "dp": 0.05, "t_end": 0.02} in settings
    assert sweep.runs[-1].options()["physics"] == {"shepard_every": 50}
    assert study.run_key("hydrostatic", {"dp": 1}) == study.run_key("hydrostatic", {"dp": 1.0})


@pytest.mark.parametrize(
    "text, message",
    [
        ('[sweep]\nwalls = ["dbc"]\n', "missing [study] table"),
        ('[study]\nname = "x"\n[sweep]\nwalls = ["dbc"]\n', "study.case must be given"),
        ('[study]\nname = "x"\ncase = "no-such-case"\n[sweep]\nwalls = ["dbc"]\n', "unknown case study.case = 'no-such-case'"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n', "missing [sweep] table"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\nwalls = "dbc"\n', "sweep.walls must be a non-empty list"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\nwalls = []\n', "sweep.walls must be a non-empty list"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\n[sweep.zip]\n', "sweep must list at least one parameter"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\nspeed = [1, 2]\n', "unknown setting 'speed' for case 'hydrostatic'"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\ndevice = "cuda"\n[sweep]\ndp = [0.05]\n', "setting 'device' is not allowed"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\nphysics.shepherd_every = [0]\n', "unknown physics setting physics.shepherd_every"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\nphysics.walls = ["dbc"]\n', "physics.walls is set by the case: use walls"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\nwalls = ["dbc"]\n[sweep.zip]\ndp = [0.05, 0.04]\nalpha = [0.1]\n', "sweep.zip lists must have equal lengths"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\ngroup = "dp"\n[sweep]\nwalls = ["dbc"]\n', "study.group = 'dp' is not a swept setting"),
        ('[study]\nname = "x/y"\ncase = "hydrostatic"\n[sweep]\nwalls = ["dbc"]\n', "study.name 'x/y' may contain only"),
        ('[study]\nname = "x"\ncase = "hydrostatic"\n[sweep]\nwalls = ["dbc"]\n[extra]\na = 1\n', "unknown table 'extra'"),
        ('[study\nname = "x"\n', "is not valid TOML"),
        ('[study]\nname = "x"\ncase = "bucket-static"\n[sweep]\nsymetry_plane = [true]\n', "unknown setting 'symetry_plane' for case 'bucket-static': it takes"),
    ],
)
def test_sweep_errors_name_the_key(tmp_path, text, message):
    with pytest.raises(study.StudyInputError) as info:
        sweep_from(text, tmp_path)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_thesis_sweep_plans_22_runs_for_jet_plate():
    """The shipped thesis sweep is valid for the jet-plate case."""
    sweep = study.load_sweep(sweep_path("thesis_sweep.toml"))
    assert (sweep.case, sweep.group, len(sweep.runs)) == ("jet-plate", "walls", 22)
    schemes = {(r.settings["walls"], r.settings["physics.density_diffusion"]) for r in sweep.runs}
    assert schemes == {("dbc", False), ("adami", 0.1)}
    assert sorted({r.settings["c0_factor"] for r in sweep.runs}) == [2.0, 5.0, 10.0, 20.0]
    assert {r.settings["physics.dbc_steps"] for r in sweep.runs if r.settings["walls"] == "adami"} == {100}
    baseline = {"dim": 2, "t_end": 40.0, "dp": 0.01, "c0_factor": 5.0, "alpha": 8e-3, "walls": "dbc"}
    assert sum(all(r.settings[k] == v for k, v in baseline.items()) and r.settings["physics.shepard_every"] == 0 and r.settings["physics.dbc_steps"] == 100 and r.settings["physics.dt_min"] == 5e-9 for r in sweep.runs) == 1


def test_physics_overrides_reach_the_scheme():
    from pelton_app.cases import tank
    from pelton_app.cases.result import VerifyInputError

    overrides = tank.physics_overrides({"density_diffusion": False, "shepard_every": 50, "dbc_steps": 100, "dt_min": 5e-9, "density_bounds": [0.5, 2.0]})
    scheme = tank.physics("dbc", 20.0, 10.0, 8e-3, None, overrides)
    assert (scheme.density_diffusion, scheme.shepard_every, scheme.dbc_steps, scheme.dt_min, scheme.density_bounds) == (None, 50, 100, 5e-9, (0.5, 2.0))
    assert (scheme.walls, scheme.speed_of_sound, scheme.viscosity.alpha) == ("dbc", 200.0, 8e-3)
    assert tank.physics("adami", 20.0, 10.0, 0.1, None, tank.physics_overrides({"density_diffusion": {"delta": 0.05, "form": "molteni"}})).density_diffusion.form == "molteni"
    assert tank.physics("adami", 20.0, 10.0, 0.1, None, tank.physics_overrides({"density_diffusion": 0.2})).density_diffusion.delta == 0.2
    assert tank.physics("adami", 20.0, 10.0, 0.0, None, tank.physics_overrides({"riemann": True})).riemann.limiter == 3.0
    assert tank.physics("adami", 20.0, 10.0, 0.0, None, tank.physics_overrides({"riemann": 1.5})).riemann.limiter == 1.5
    assert tank.physics("adami", 20.0, 10.0, 0.0, None, tank.physics_overrides({"riemann": {"limiter": float("inf")}})).riemann.limiter == float("inf")
    assert tank.physics("adami", 20.0, 10.0, 0.0, None, tank.physics_overrides({"riemann": False})).riemann is None
    assert tank.physics("adami", 20.0, 10.0, 0.1, None, tank.physics_overrides({"shifting": True})).shifting.bulk == 0.75
    assert tank.physics("adami", 20.0, 10.0, 0.1, None, tank.physics_overrides({"shifting": {"tensile": 0.0}})).shifting.tensile == 0.0
    with pytest.raises(VerifyInputError, match=r"physics.shifting must be false, true or a table \{tensile"):
        tank.physics_overrides({"shifting": 0.5})
    laminar = tank.physics("adami", 20.0, 10.0, 0.0, None, tank.physics_overrides({"viscosity": {"nu": 1e-6, "sps": True}})).viscosity
    assert (type(laminar).__name__, laminar.nu, laminar.sps) == ("LaminarViscosity", 1e-6, True)
    with pytest.raises(VerifyInputError, match="physics.riemann: riemann limiter must be a number >= 0"):
        tank.physics_overrides({"riemann": -1.0})
    with pytest.raises(VerifyInputError, match="the Riemann solver needs walls = 'adami'"):
        tank.physics("dbc", 20.0, 10.0, 0.0, None, tank.physics_overrides({"riemann": True}))
    with pytest.raises(VerifyInputError, match="physics.c0_factor is set by the case: use c0_factor"):
        tank.physics_overrides({"c0_factor": 5})
    with pytest.raises(VerifyInputError, match="dbc_steps must be >= 1"):
        tank.physics("dbc", 20.0, 10.0, 0.1, None, tank.physics_overrides({"dbc_steps": 0}))
    with pytest.raises(VerifyInputError, match="physics.gravity cannot be overridden"):
        tank.physics_overrides({"gravity": [0.0, 0.0, -1.0]})
    with pytest.raises(VerifyInputError, match="c0_factor must be a positive number"):
        tank.check_c0_factor(0.0)


def test_store_keeps_the_last_record_and_skips_a_cut_line(tmp_path):
    store = study.ResultStore(tmp_path)
    store.append({"key": "a", "status": "failed", "cause": "HealthError: x"})
    store.append({"key": "a", "status": "ok"})
    with store.path.open("a") as fh:
        fh.write('{"key": "b", "stat')  # a write cut off by a kill
    assert store.load() == {"a": {"key": "a", "status": "ok"}}


@pytest.fixture(scope="module")
def app():
    """The study command in a command group, registered as pelton_app.cli registers it."""
    group = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    group.command("study")(study_command)

    @group.callback()
    def root():
        """Command group under test."""

    return group


@pytest.fixture(scope="module")
def client():
    """A LocalCluster of two worker processes, one thread each."""
    import logging

    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        with Client(cluster) as c:
            yield c


@pytest.mark.timeout(240)
def test_study_stopped_after_two_runs_resumes_the_other_two(tmp_path, client):
    sweep = sweep_from(tiny_sweep('walls = ["adami", "dbc"]\nalpha = [0.05, 0.1]'), tmp_path)
    out = tmp_path / "out"
    seen = []
    first = study.run_study(sweep, out, client, limit=2, on_record=lambda record, done, todo: seen.append((record["key"], done, todo)))
    assert (first.ok, first.failed, first.skipped, first.not_run) == (2, 0, 0, 2)
    assert [(done, todo) for _, done, todo in seen] == [(1, 2), (2, 2)]
    assert len(read_table(out)) == 2
    first_keys = {key for key, _, _ in seen}

    second = study.run_study(sweep, out, client)
    assert (second.ok, second.failed, second.skipped, second.not_run) == (2, 0, 2, 0)
    records = [json.loads(line) for line in (out / study.RESULTS_FILE).read_text().splitlines()]
    assert len(records) == 4
    assert {r["key"] for r in records[2:]} == {r.key for r in sweep.runs} - first_keys
    rows = read_table(out)
    assert [row["key"] for row in rows] == [r.key for r in sweep.runs]
    assert all(row["status"] == "ok" and 0.0 < float(row["error"]) < 1.0 and float(row["wall_s"]) > 0.0 for row in rows)
    assert {row["walls"] for row in rows} == {"adami", "dbc"}
    assert (out / study.PLOT_FILE).stat().st_size > 0
    done = study.run_study(sweep, out, None)  # nothing left to run: no cluster needed
    assert (done.ok, done.skipped) == (0, 4) and len(read_table(out)) == 4


def study_process(tmp_path, name, stderr=subprocess.DEVNULL):
    """``pelton study`` of the tiny four-run sweep in a process of its own (one worker), with its
    sweep file, its store and the process."""
    path = tmp_path / name
    path.write_text(tiny_sweep('walls = ["adami", "dbc"]\nt_end = [0.2, 0.25]'))
    out = tmp_path / "out"
    command = [sys.executable, "-c", "from pelton_app.cli import app; app()", "study", str(path), "--out", str(out), "--workers", "1"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=stderr, text=True, start_new_session=True)
    return path, out / study.RESULTS_FILE, process


def wait_for_lines(process, store, count, timeout=180.0):
    """Wait until ``store`` holds ``count`` whole lines, the process still running."""
    deadline = time.monotonic() + timeout
    while not (store.exists() and store.read_text().count("\n") >= count):
        assert process.poll() is None and time.monotonic() < deadline, f"the study ended before {count} runs were stored"
        time.sleep(0.05)


@pytest.mark.timeout(240)
def test_study_killed_after_two_runs_resumes_the_other_two(tmp_path, client, app):
    """``pelton study`` in a process of its own, killed (SIGKILL, with its cluster) once two runs are stored."""
    path, store, process = study_process(tmp_path, "kill.toml")
    try:
        wait_for_lines(process, store, 2)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    stored = len(store.read_text().splitlines())
    assert stored in (2, 3)  # a third may land between the poll and the kill
    result = CliRunner().invoke(app, ["study", str(path), "--scheduler", client.scheduler.address, "--out", str(store.parent)])
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[-1].startswith(f"study tiny: {4 - stored} ok, 0 failed, {stored} skipped of 4 runs")
    assert len(store.read_text().splitlines()) == 4
    assert [row["status"] for row in read_table(store.parent)] == ["ok"] * 4


@pytest.mark.timeout(240)
def test_study_stopped_by_sigterm_keeps_its_runs_and_says_so(tmp_path, client, app):
    """``pelton study`` in a process of its own sent SIGTERM (``timeout``) once a run is stored:
    exit code 130 with the interrupt's line, whole lines only, and the rerun runs what is left."""
    path, store, process = study_process(tmp_path, "term.toml", stderr=subprocess.PIPE)
    try:
        wait_for_lines(process, store, 1)
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1] == f"error: interrupted: the finished runs are stored in {store}; run the same command again to resume"
    stored = len([json.loads(line) for line in store.read_text().splitlines()])  # every line whole: each parses
    assert 1 <= stored <= 4
    result = CliRunner().invoke(app, ["study", str(path), "--scheduler", client.scheduler.address, "--out", str(store.parent)])
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[-1].startswith(f"study tiny: {4 - stored} ok, 0 failed, {stored} skipped of 4 runs")


@pytest.mark.timeout(240)
def test_failed_run_is_recorded_with_its_cause_and_the_study_goes_on(tmp_path, client):
    sweep = sweep_from(tiny_sweep("t_end = [0.02, -1.0]\nphysics.shepard_every = [5]"), tmp_path)
    out = tmp_path / "out"
    summary = study.run_study(sweep, out, client)
    assert (summary.ok, summary.failed) == (1, 1)
    rows = {row["t_end"]: row for row in read_table(out)}
    assert rows["0.02"]["status"] == "ok" and rows["0.02"]["cause"] == ""
    assert rows["-1.0"]["status"] == "failed"
    assert rows["-1.0"]["cause"].startswith("VerifyInputError: t_end must be a finite number > 0")
    again = study.run_study(sweep, out, client)
    assert (again.ok, again.failed, again.skipped) == (0, 0, 2)


def test_a_batch_runs_its_runs_together_and_records_each_as_run_alone():
    """execute_batch: one record per run in order, each as execute_run gives it, a failed one
    (bad input, a health check) among them recorded with its cause."""
    runs = [dict(TINY), {**TINY, "walls": "dbc"}, {**TINY, "t_end": -1.0}, {**TINY, "physics": {"dt_min": 1e-2}}]
    records = study.execute_batch("hydrostatic", runs, "cpu", concurrent=3)
    assert [r["status"] for r in records] == ["ok", "ok", "failed", "failed"]
    assert records[2]["cause"].startswith("VerifyInputError: t_end must be a finite number > 0")
    assert records[3]["cause"].startswith("HealthError: run stopped: time step collapsed")
    assert all(r["commit"] == study.code_commit() for r in records)  # every record names the code that ran it
    for record, options in zip(records[:2], runs):
        alone = study.execute_run("hydrostatic", options, "cpu")["result"]
        assert {k: v for k, v in record["result"].items() if k != "wall_s"} == {k: v for k, v in alone.items() if k != "wall_s"}
    assert [len(b) for b in study.batches(list(range(5)), "cpu", concurrent=2)] == [2, 2, 1]


def test_execute_plans_hands_on_each_record_as_its_run_ends_and_a_callback_error_ends_it():
    """A run whose set-up failed is handed on at once, before the runs that step; what the
    caller's callback raises comes out as it is, not as a failure of the runs."""
    plans = study.plan_runs([("hydrostatic", dict(TINY)), ("hydrostatic", {**TINY, "t_end": -1.0})], "cpu")
    seen = []
    records = study.execute_plans(plans, "cpu", on_record=lambda k, record: seen.append((k, record)))
    assert [k for k, _ in seen] == [1, 0] and all(record is records[k] for k, record in seen)
    assert [r["status"] for r in records] == ["ok", "failed"] and records[0]["elapsed_s"] >= records[1]["elapsed_s"]

    def broken(k, record):
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        study.execute_plans(study.plan_runs([("hydrostatic", dict(TINY))], "cpu"), "cpu", on_record=broken)


@pytest.mark.timeout(240)
def test_study_in_batches_stores_every_run(tmp_path, client):
    sweep = sweep_from(tiny_sweep('walls = ["adami", "dbc"]\nt_end = [0.02, 0.015, 0.01]'), tmp_path)
    out = tmp_path / "out"
    seen = []
    summary = study.run_study(sweep, out, client, concurrent=2, on_record=lambda record, done, todo: seen.append((done, todo)))
    assert (summary.ok, summary.failed) == (6, 0) and seen == [(k, 6) for k in range(1, 7)]
    assert sorted(row["key"] for row in read_table(out)) == sorted(r.key for r in sweep.runs)


@pytest.mark.timeout(240)
def test_command_on_a_scheduler_prints_progress_and_resumes(tmp_path, client, app):
    path = tmp_path / "cli.toml"
    path.write_text(tiny_sweep('walls = ["dbc"]\nt_end = [0.02, -1.0]'))
    out = tmp_path / "out"
    args = ["study", str(path), "--scheduler", client.scheduler.address, "--out", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output  # completed, with one failed run
    lines = result.stdout.splitlines()
    assert sum(line.startswith(("[1/2] ok", "[2/2] ok")) for line in lines) == 1
    assert any(line.startswith(("[1/2] failed", "[2/2] failed")) and "VerifyInputError: t_end must be" in line for line in lines)
    assert lines[-1].startswith("study tiny: 1 ok, 1 failed, 0 skipped of 2 runs")
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 0
    assert again.stdout.splitlines()[-1].startswith("study tiny: 0 ok, 0 failed, 2 skipped of 2 runs")
    retry = CliRunner().invoke(app, [*args, "--retry-failed"])
    assert retry.exit_code == 0
    assert retry.stdout.splitlines()[-1].startswith("study tiny: 0 ok, 1 failed, 1 skipped of 2 runs")
    assert [row["status"] for row in read_table(out)] == ["ok", "failed"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["no-such-sweep.toml"], "error: cannot read sweep file 'no-such-sweep.toml'"),
        (["smoke.toml", "--workers", "0"], "error: --workers must be a whole number >= 1, got '0'"),
        (["smoke.toml", "--limit", "two"], "error: --limit must be a whole number >= 1, got 'two'"),
        (["smoke.toml", "--device", "gpu"], "error: unknown device 'gpu'"),
        (["smoke.toml", "--concurrent", "0"], "error: --concurrent must be a whole number >= 1, got '0'"),
    ],
)
def test_command_input_errors_are_one_line_and_exit_2(app, args, message):
    result = CliRunner().invoke(app, ["study", *args])
    assert result.exit_code == 2
    assert result.stderr.startswith(message) and result.stderr.count("\n") == 1
    assert result.stdout == ""


def test_command_unknown_case_is_one_line(tmp_path, app):
    path = tmp_path / "bad.toml"
    path.write_text('[study]\nname = "x"\ncase = "jet-plat"\n[sweep]\ndp = [0.01]\n')
    result = CliRunner().invoke(app, ["study", str(path)])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: bad.toml: unknown case study.case = 'jet-plat'")


def test_a_stop_dropped_by_a_finaliser_still_stops_the_command():
    """A signal whose KeyboardInterrupt Python dropped (noted, not raised) stops the command at
    the next finished run, or at the block's end; the handlers before are back after."""
    from pelton_app.commands.study import stop_requests

    before = signal.getsignal(signal.SIGTERM)
    seen = []
    with pytest.raises(KeyboardInterrupt):
        with stop_requests() as stop:
            progress = stop.checked(seen.append)
            progress("first run")
            stop.signals.append(signal.SIGTERM)  # as the handler notes it when its exception is dropped
            progress("second run")
            seen.append("not reached")
    assert seen == ["first run", "second run"] and signal.getsignal(signal.SIGTERM) is before
    with pytest.raises(KeyboardInterrupt):
        with stop_requests() as stop:
            stop.signals.append(signal.SIGINT)
    assert signal.getsignal(signal.SIGTERM) is before


def test_a_ctrl_c_during_a_store_write_lands_after_the_line_is_whole(tmp_path, monkeypatch):
    """The store defers a Ctrl-C that lands while its line is written. Python's own Ctrl-C handler
    is put in place for the test: a process that a shell starts in the background inherits SIGINT
    ignored, and Python then leaves it so."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _ctrl_c_during_a_store_write(tmp_path, monkeypatch)
    finally:
        signal.signal(signal.SIGINT, previous)


def _ctrl_c_during_a_store_write(tmp_path, monkeypatch):
    store = study.ResultStore(tmp_path, "named.jsonl")
    written = []
    real_fsync = os.fsync

    def fsync_then_ctrl_c(fd):  # the signal arrives while the line is being pushed to disk
        os.kill(os.getpid(), signal.SIGINT)
        real_fsync(fd)
        written.append(store.path.read_text())

    monkeypatch.setattr(os, "fsync", fsync_then_ctrl_c)
    with pytest.raises(KeyboardInterrupt):
        store.append({"key": "a", "status": "ok"})
    assert written == ['{"key": "a", "status": "ok"}\n'] and store.load() == {"a": {"key": "a", "status": "ok"}}
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
