"""``pelton study``: run a parameter sweep of a verification case on Dask, resumably.

``pelton study SWEEP.toml`` starts a LocalCluster (``--workers`` processes of one thread each),
with ``--gpus N`` (or ``all``) a cluster of one worker process per GPU of this host, each pinned
to its GPU and declaring the resource ``GPU=1`` so that no two tasks share a GPU (``--per-gpu K``
lets K share one), or, with ``--scheduler ADDRESS``, uses an existing cluster (runs on CUDA are
placed by the resource ``GPU`` there when its workers declare it). On CUDA a task is a batch of
runs stepping together in one process (``--concurrent``, :func:`pelton_app.study.execute_batch`).
It prints one line per finished run and a summary, and writes ``runs.jsonl``, ``results.csv`` and
``error_vs_wall.png`` in ``--out`` (default ``studies/NAME``). A rerun skips the runs already stored. The exit code is 0 when the study
completed, failed runs included; a bad sweep file or option gets one ``error:`` line on stderr and
exit code 2; an unreachable scheduler exit code 1; an interrupt (Ctrl-C, or SIGTERM from ``timeout``) exit
code 130, with the finished runs kept. The shipped sweeps are named by file name
without a path (``pelton study smoke.toml``) when no such file exists here.
"""

import logging
from importlib import resources
from pathlib import Path
from typing import Annotated

import typer

from pelton_app.cases import tank

SweepArgument = Annotated[str, typer.Argument(metavar="SWEEP.toml", help="Sweep file; a shipped one (smoke.toml, thesis_sweep.toml) by its name.", show_default=False)]
SchedulerOption = Annotated[str | None, typer.Option("--scheduler", metavar="ADDRESS", help="Address of a running Dask scheduler, e.g. tcp://host:8786; a LocalCluster if omitted.")]
OutOption = Annotated[str | None, typer.Option("--out", metavar="DIR", help="Output directory; studies/NAME if omitted.")]
WorkersOption = Annotated[str, typer.Option("--workers", metavar="N", help="Worker processes of the LocalCluster (one thread each).")]
StudyWorkersOption = Annotated[str | None, typer.Option("--workers", metavar="N", help="Worker processes of the LocalCluster (one thread each); 2, or 1 on a CUDA device (processes only time-slice a GPU), if omitted.", show_default=False)]
DeviceOption = Annotated[str | None, typer.Option("--device", metavar="DEVICE", help="Warp device of every run: cpu, cuda or cuda:N; cpu if omitted, cuda with --gpus.", show_default=False)]
GpusOption = Annotated[str | None, typer.Option("--gpus", metavar="N|all", help="One worker process per GPU of this host (N of them, or all), each pinned to its GPU; runs are placed so that no two share a GPU.")]
PerGpuOption = Annotated[str, typer.Option("--per-gpu", metavar="K", help="With --gpus: worker processes (concurrent runs) per GPU.")]
LimitOption = Annotated[str | None, typer.Option("--limit", metavar="N", help="Run at most N of the missing runs now; the rest on a later call.")]
RetryOption = Annotated[bool, typer.Option("--retry-failed", help="Run the stored failed runs again.")]
ConcurrentOption = Annotated[str | None, typer.Option("--concurrent", metavar="N", help="Runs stepping together in one worker, each on its own CUDA stream; on CUDA 8 a batch, as many at once as fit the GPU's free memory, if omitted; one run per worker on the CPU.", show_default=False)]


def _fail(message, code):
    """One ``error:`` line on stderr and exit ``code``."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


class stop_requests:
    """Context manager: SIGINT (Ctrl-C) and SIGTERM (``timeout``, a batch system) stop a long
    command as one :class:`KeyboardInterrupt`; the handlers in place before are restored on exit.

    Python prints and drops an exception raised while it runs a finaliser (an array's
    ``__del__``), so a signal that lands there would be lost. The signals are noted: a callback
    wrapped by :meth:`checked` raises the stop again once it has run, and the block's exit raises
    it if the block ended without it.
    """

    def __init__(self):
        self.signals = []
        self.previous = {}

    def __enter__(self):
        import signal

        self.previous = {number: signal.signal(number, self._interrupt) for number in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, kind, value, traceback):
        import signal

        for number, handler in self.previous.items():
            signal.signal(number, handler)
        if self.signals and kind is None:
            raise KeyboardInterrupt
        return False

    def _interrupt(self, number, frame):
        self.signals.append(number)
        raise KeyboardInterrupt

    def checked(self, callback):
        """``callback``, then the stop a dropped signal asked for (at the next finished run)."""

        def call(*args):
            callback(*args)
            if self.signals:
                raise KeyboardInterrupt

        return call


def _positive_int(option, text):
    """An option's text as an integer >= 1, or exit 2 naming the option."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        _fail(f"{option} must be a whole number >= 1, got {text!r}", 2)
    return value


def cluster_plan(scheduler, workers, gpus, per_gpu, device):
    """Check the cluster options shared by ``pelton study`` and ``pelton optimise``.

    Parameters
    ----------
    scheduler, workers, gpus, per_gpu, device : str or None
        The options' texts (``--scheduler``, ``--workers``, ``--gpus``, ``--per-gpu``, ``--device``);
        no ``--workers`` is 2 processes, 1 on a CUDA device.

    Returns
    -------
    dict
        ``scheduler`` (address or None), ``n_workers`` (LocalCluster processes), ``gpus`` (list of
        GPU ids to pin workers to, or None), ``per_gpu`` (int) and ``device`` (the Warp device of
        every run: ``cuda:0`` on pinned workers, where each sees its own GPU as the first).

    Exits with code 2 and one line naming the option when they cannot be run.
    """
    n_workers = _positive_int("--workers", workers if workers is not None else ("1" if (device or "cpu").startswith("cuda") else "2"))
    n_per_gpu = _positive_int("--per-gpu", per_gpu)
    if device is not None and not tank.is_device_name(device):
        _fail(f"unknown device {device!r}: use cpu, cuda or cuda:N", 2)
    if gpus is None:
        return {"scheduler": scheduler, "n_workers": n_workers, "gpus": None, "per_gpu": n_per_gpu, "device": device or "cpu"}
    if scheduler is not None:
        _fail("--gpus starts workers on this host and cannot be combined with --scheduler: start the scheduler's workers with --resources GPU=1 instead", 2)
    if device not in (None, "cuda", "cuda:0"):
        _fail(f"--device {device} with --gpus: each worker sees only its own GPU, as cuda:0; leave --device out", 2)
    if gpus != "all" and not (gpus.isdigit() and int(gpus) >= 1):
        _fail(f"--gpus must be a whole number >= 1 or 'all', got {gpus!r}", 2)
    from pelton_app.study import visible_gpus

    visible = visible_gpus()
    wanted = len(visible) if gpus == "all" else int(gpus)
    if not visible or wanted > len(visible):
        _fail(f"--gpus {gpus}: {len(visible)} CUDA devices are visible on this host", 2)
    return {"scheduler": None, "n_workers": n_workers, "gpus": visible[:wanted], "per_gpu": n_per_gpu, "device": "cuda:0"}


def sweep_path(name, folder="studies"):
    """The sweep file ``name``: a path if it exists, else the shipped file of that name in
    ``pelton_app/data/<folder>`` (``studies``; ``campaigns`` for campaign files)."""
    path = Path(name)
    if path.exists() or path.parent != Path("."):
        return path
    shipped = resources.files("pelton_app").joinpath("data", folder, name)
    return Path(str(shipped)) if shipped.is_file() else path


def _progress(record, done, todo):
    """One line per finished run: count, status, settings, error and time (or the cause)."""
    settings = " ".join(f"{k}={v}" for k, v in record["settings"].items())
    if record["status"] == "ok":
        result = record["result"]
        tail = f"error {result['error']:.4e}  wall {result['wall_s']:.1f} s"
    else:
        tail = record["cause"]
    typer.echo(f"[{done}/{todo}] {record['status']:<6} {record['key']}  {settings}  {tail}")


def study(
    sweep_file: SweepArgument,
    scheduler: SchedulerOption = None,
    out: OutOption = None,
    workers: StudyWorkersOption = None,
    device: DeviceOption = None,
    limit: LimitOption = None,
    retry_failed: RetryOption = False,
    gpus: GpusOption = None,
    per_gpu: PerGpuOption = "1",
    concurrent: ConcurrentOption = None,
):
    """Run a parameter sweep of a verification case on Dask; rerunning resumes it.

    The sweep file (TOML) has a "study" table (name, case, settings of every run) and a "sweep"
    table of value lists whose cartesian product is run; see pelton_app/data/studies/smoke.toml.
    """
    from pelton_app.study import RESULTS_FILE, StudyInputError, load_sweep, pending_runs, run_study

    max_runs = None if limit is None else _positive_int("--limit", limit)
    width = None if concurrent is None else _positive_int("--concurrent", concurrent)
    plan = cluster_plan(scheduler, workers, gpus, per_gpu, device)
    device = plan["device"]
    try:
        sweep = load_sweep(sweep_path(sweep_file))
    except StudyInputError as exc:
        _fail(exc, 2)
    out_dir = Path(out) if out is not None else Path("studies") / sweep.name
    if out_dir.exists() and not out_dir.is_dir():
        _fail(f"--out {str(out_dir)!r} exists and is not a directory", 2)

    todo = len(pending_runs(sweep, out_dir, retry_failed))
    typer.echo(f"study {sweep.name}: case {sweep.case}, {len(sweep.runs)} runs ({todo} to run) on {device}, results in {out_dir}")
    if todo == 0:
        summary = run_study(sweep, out_dir, None, device=device)
    else:
        try:
            with stop_requests() as stop, dask_client(plan) as client:
                resources = run_resources(client, device)
                typer.echo(f"dask: {len(client.scheduler_info()['workers'])} workers at {client.scheduler.address}" + (f", one run per {resources}" if resources else ""))
                summary = run_study(sweep, out_dir, client, device=device, limit=max_runs, retry_failed=retry_failed, resources=resources,
                                    on_record=stop.checked(_progress), concurrent=width)
        except KeyboardInterrupt:
            _fail(f"interrupted: the finished runs are stored in {out_dir / RESULTS_FILE}; run the same command again to resume", 130)
    typer.echo(f"study {sweep.name}: {summary.line()}")


def run_resources(client, device):
    """Worker resources of every run: one GPU where the runs are on CUDA and the workers declare GPUs."""
    from pelton_app.study import gpu_resources

    return gpu_resources(client) if device.startswith("cuda") else None


class dask_client:
    """Context manager of the Dask client: a LocalCluster's, pinned GPU workers', or one connected to a scheduler.

    Parameters
    ----------
    plan : dict
        What :func:`cluster_plan` returns: ``scheduler`` (address or None for a cluster on this
        host), ``n_workers`` (LocalCluster processes, one thread each), ``gpus`` (ids to pin one
        worker each to, instead of the LocalCluster) and ``per_gpu``.
    """

    def __init__(self, plan):
        self.plan = plan
        self.scheduler = plan["scheduler"]
        self.cluster = None
        self.client = None

    def __enter__(self):
        from distributed import Client, LocalCluster

        from pelton_app.study import gpu_cluster

        if self.plan["gpus"]:
            self.cluster = gpu_cluster(self.plan["gpus"], self.plan["per_gpu"])
            self.client = Client(self.cluster)
            return self.client
        if self.scheduler is None:
            self.cluster = LocalCluster(n_workers=self.plan["n_workers"], threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.CRITICAL)
            self.client = Client(self.cluster)
            return self.client
        try:
            self.client = Client(self.scheduler, timeout="5s")
        except (OSError, TimeoutError, ValueError) as exc:
            _fail(f"cannot reach the Dask scheduler at {self.scheduler!r}: {exc}", 1)
        return self.client

    def __exit__(self, *exc):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False
