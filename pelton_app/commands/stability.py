"""``pelton stability``: run (or resume) the stability matrix and classify every run.

``pelton stability [SWEEP.toml]`` runs the sweep like ``pelton study`` (default: the shipped
``stability.toml``; a LocalCluster of ``--workers`` one-thread processes, one pinned worker per
GPU with ``--gpus``, or ``--scheduler ADDRESS``), skipping the runs already stored, then classifies each stored run
(:mod:`pelton_app.stability`: within tolerance, stopped with a named cause, silent failure, or
error), writes ``stability.csv``, ``stability.md``, ``stability.png`` and ``stability.html`` next to the study's
``runs.jsonl`` in ``--out`` (default ``studies/NAME``) and prints the count of each class.
Exit code 0 when the study completed, whatever its classes; a bad sweep file or option, or a
case without stability tolerances, one ``error:`` line and exit code 2; an unreachable scheduler
exit code 1; Ctrl-C exit code 130 with the finished runs kept.
"""

from pathlib import Path
from typing import Annotated

import typer

from pelton_app.commands.study import DeviceOption, GpusOption, LimitOption, OutOption, PerGpuOption, RetryOption, SchedulerOption, WorkersOption

DEFAULT_SWEEP = "stability.toml"
"""The shipped matrix, run when no sweep file is named."""

SweepArgument = Annotated[str, typer.Argument(metavar="[SWEEP.toml]", help="Sweep file; a shipped one by its name.", show_default=False)]


def stability(
    sweep_file: SweepArgument = DEFAULT_SWEEP,
    scheduler: SchedulerOption = None,
    out: OutOption = None,
    workers: WorkersOption = "1",
    device: DeviceOption = None,
    limit: LimitOption = None,
    retry_failed: RetryOption = False,
    gpus: GpusOption = None,
    per_gpu: PerGpuOption = "1",
):
    """Run the stability matrix (resuming it) and classify every run.

    Each run is within tolerance (its case's reference met), stopped with a named cause (the
    engine's health checks, with time and place) or a silent failure (finished, but wrong or
    non-physical); stability.csv, stability.md, stability.png and the report stability.html are
    written to the output directory.
    """
    from pelton_app.commands.study import _fail, _positive_int, _progress, cluster_plan, dask_client, run_resources, sweep_path
    from pelton_app.stability import CSV_FILE, HTML_FILE, MD_FILE, PNG_FILE, StabilityInputError, counts, tolerance, write_outputs
    from pelton_app.study import RESULTS_FILE, StudyInputError, load_sweep, pending_runs, run_study

    max_runs = None if limit is None else _positive_int("--limit", limit)
    plan = cluster_plan(scheduler, workers, gpus, per_gpu, device)
    device = plan["device"]
    try:
        sweep = load_sweep(sweep_path(sweep_file))
        tolerance(sweep.case)
    except (StudyInputError, StabilityInputError) as exc:
        _fail(exc, 2)
    out_dir = Path(out) if out is not None else Path("studies") / sweep.name
    if out_dir.exists() and not out_dir.is_dir():
        _fail(f"--out {str(out_dir)!r} exists and is not a directory", 2)

    todo = len(pending_runs(sweep, out_dir, retry_failed))
    typer.echo(f"stability {sweep.name}: case {sweep.case}, {len(sweep.runs)} runs ({todo} to run) on {device}, results in {out_dir}")
    if todo:
        try:
            with dask_client(plan) as client:
                resources = run_resources(client, device)
                run_study(sweep, out_dir, client, device=device, limit=max_runs, retry_failed=retry_failed, resources=resources, on_record=_progress)
        except KeyboardInterrupt:
            _fail(f"interrupted: the finished runs are stored in {out_dir / RESULTS_FILE}; run the same command again to resume", 130)
    else:
        run_study(sweep, out_dir, None, device=device)
    rows = write_outputs(sweep, out_dir)
    tally = ", ".join(f"{n} {name}" for name, n in counts(rows).items())
    typer.echo(f"stability {sweep.name}: {len(rows)} of {len(sweep.runs)} runs classified: {tally}")
    typer.echo(f"tables {out_dir / CSV_FILE}, {out_dir / MD_FILE}; picture {out_dir / PNG_FILE}; report {out_dir / HTML_FILE}")
