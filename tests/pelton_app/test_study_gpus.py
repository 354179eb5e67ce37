"""One Dask worker per GPU (issue 9), with CPU worker processes standing in for GPUs: each worker
is pinned to its own device id (CUDA_VISIBLE_DEVICES, observed from inside the task), tasks that
ask for the resource GPU=1 never share a device (while the same tasks without it do, on workers of
two threads), a study on pinned workers keeps the results store of any other cluster, and the
``--gpus`` option's errors are one line."""

import logging
import os
import time

import pytest
import typer
from typer.testing import CliRunner

from pelton_app import study
from pelton_app.commands.study import study as study_command

STAND_INS = ["3", "5", "7"]
"""Device ids of the stand-in GPUs: not 0, 1, 2, so that a worker seeing one was pinned to it."""


def occupy(seconds):
    """A task: the device this worker is pinned to, and when the task ran there."""
    start = time.monotonic()
    time.sleep(seconds)
    return os.environ.get(study.PIN_VARIABLE), os.getpid(), start, time.monotonic()


def overlaps(spans):
    """True if any two (start, end) spans of one device overlap."""
    spans = sorted(spans)
    return any(b[0] < a[1] for a, b in zip(spans, spans[1:]))


def by_device(results):
    spans = {}
    for device, _, start, end in results:
        spans.setdefault(device, []).append((start, end))
    return spans


def test_worker_specs_pin_each_worker_to_its_device():
    specs = study.gpu_worker_specs(["0", "1"], per_device=2)
    assert sorted(specs) == ["gpu-0-0", "gpu-0-1", "gpu-1-0", "gpu-1-1"]
    options = specs["gpu-1-0"]["options"]
    assert options["env"] == {"CUDA_VISIBLE_DEVICES": "1"} and options["resources"] == {"GPU": 1} and options["nthreads"] == 1
    with pytest.raises(study.StudyInputError, match="no GPU"):
        study.gpu_worker_specs([])


@pytest.fixture(scope="module")
def gpu_client():
    """Three stand-in GPU workers of two threads each: only the resource keeps tasks apart."""
    from distributed import Client

    with study.gpu_cluster(STAND_INS, threads=2) as cluster, Client(cluster) as client:
        client.wait_for_workers(len(STAND_INS))
        yield client


@pytest.mark.timeout(120)
def test_tasks_see_distinct_pinned_devices_and_never_share_one(gpu_client):
    futures = [gpu_client.submit(occupy, 0.3, pure=False, resources={"GPU": 1}) for _ in range(9)]
    results = gpu_client.gather(futures)
    spans = by_device(results)
    assert sorted(spans) == sorted(STAND_INS)  # every task saw a pinned device, each was used
    assert {device: len({pid for d, pid, *_ in results if d == device}) for device in spans} == {d: 1 for d in STAND_INS}
    assert not any(overlaps(s) for s in spans.values())
    # the control: the same tasks without the resource do share a device (two threads a worker)
    free = gpu_client.gather([gpu_client.submit(occupy, 0.3, pure=False) for _ in range(6)])
    assert any(overlaps(s) for s in by_device(free).values())
    assert study.gpu_resources(gpu_client) == {"GPU": 1}


@pytest.mark.timeout(240)
def test_study_on_pinned_workers_records_their_devices_in_the_same_store(tmp_path, gpu_client):
    path = tmp_path / "s.toml"
    path.write_text('[study]\nname = "tiny"\ncase = "hydrostatic"\ndp = 0.05\nt_end = 0.02\n\n[sweep]\nwalls = ["adami", "dbc"]\n')
    sweep = study.load_sweep(path)
    summary = study.run_study(sweep, tmp_path / "out", gpu_client, device="cpu", resources={"GPU": 1})
    assert (summary.ok, summary.failed) == (2, 0)
    records = study.ResultStore(tmp_path / "out").load()
    assert sorted(records) == sorted(r.key for r in sweep.runs)
    assert {r["gpu"] for r in records.values()} <= set(STAND_INS)
    again = study.run_study(sweep, tmp_path / "out", None)
    assert again.skipped == 2


def test_a_plain_cluster_declares_no_gpus():
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None, silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        assert study.gpu_resources(client) is None


@pytest.fixture
def app():
    group = typer.Typer()
    group.command("study")(study_command)

    @group.callback()
    def root():
        """Command group under test."""

    return group


@pytest.mark.parametrize(
    "visible, args, message",
    [
        ("", ["--gpus", "all"], "error: --gpus all: 0 CUDA devices are visible on this host"),
        ("0,1", ["--gpus", "3"], "error: --gpus 3: 2 CUDA devices are visible on this host"),
        ("0,1", ["--gpus", "0"], "error: --gpus must be a whole number >= 1 or 'all', got '0'"),
        ("0,1", ["--gpus", "2", "--per-gpu", "x"], "error: --per-gpu must be a whole number >= 1, got 'x'"),
        ("0,1", ["--gpus", "2", "--device", "cuda:1"], "error: --device cuda:1 with --gpus: each worker sees only its own GPU"),
        ("0,1", ["--gpus", "2", "--scheduler", "tcp://127.0.0.1:1"], "error: --gpus starts workers on this host and cannot be combined with --scheduler"),
    ],
)
def test_gpus_option_errors_are_one_line_and_exit_2(monkeypatch, app, visible, args, message):
    monkeypatch.setenv(study.PIN_VARIABLE, visible)
    result = CliRunner().invoke(app, ["study", "smoke.toml", *args])
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(message) and result.stderr.count("\n") == 1
    assert result.stdout == ""


def test_visible_gpus_follow_the_pinning_of_this_process(monkeypatch):
    monkeypatch.setenv(study.PIN_VARIABLE, "2, GPU-a1b2")
    assert study.visible_gpus() == ["2", "GPU-a1b2"]
