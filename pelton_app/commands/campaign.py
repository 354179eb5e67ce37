"""``pelton campaign``: run a list of verification runs of any cases in one process, keeping each
result the moment it finishes.

``pelton campaign FILE.toml [--device cpu|cuda] [--results DIR] [--resume-from DIR ...]`` runs
the runs of the campaign file (:mod:`pelton_app.campaign`) not yet in the results files,
stepping together on a GPU. Before the first step it prints each run's estimated size and time
(:mod:`pelton_app.cost`), then one line per finished run, and a summary. Each finished run's
``pelton verify --json`` line, with its device, device name and the code's commit, is appended
to ``DIR/<case>-<dim>d.jsonl`` (default ``docs/results``) as it finishes. A rerun skips the runs
already there (and those in the ``--resume-from`` directories). ``--dry-run`` prepares the runs
and prints the estimates without running them. The exit code is 0 when the campaign completed,
failed runs included; a bad file or option gets one ``error:`` line on stderr and exit code 2;
an interrupt (Ctrl-C, or SIGTERM from ``timeout``) exit code 130, with the finished runs kept.
The shipped campaigns are named by file name without a path (``pelton campaign buckets_3d.toml``)
when no such file exists here.
"""

from pathlib import Path
from typing import Annotated

import typer

from pelton_app.campaign import DEFAULT_RESULTS
from pelton_app.commands.study import _fail, _positive_int, stop_requests, sweep_path

CampaignArgument = Annotated[str, typer.Argument(metavar="FILE.toml", help="Campaign file; a shipped one (buckets_3d.toml) by its name.", show_default=False)]
DeviceOption = Annotated[str, typer.Option("--device", metavar="DEVICE", help="Warp device of every run: cpu, cuda or cuda:N.")]
ResultsOption = Annotated[str, typer.Option("--results", metavar="DIR", help="Directory of the results files <case>-<dim>d.jsonl, appended to as each run finishes.")]
ResumeOption = Annotated[list[str] | None, typer.Option("--resume-from", metavar="DIR", help="Another results directory whose runs count as done (repeatable), e.g. docs/results when --results is a fresh folder.", show_default=False)]
LimitOption = Annotated[str | None, typer.Option("--limit", metavar="N", help="Run at most N of the missing runs now; the rest on a later call.")]
RetryOption = Annotated[bool, typer.Option("--retry-failed", help="Run the runs whose stored line records a failure again.")]
ConcurrentOption = Annotated[str | None, typer.Option("--concurrent", metavar="N", help="Runs stepping together, each on its own CUDA stream; on CUDA as many as fit the GPU's free memory (at most 8), one at a time on the CPU, if omitted.", show_default=False)]
DryRunOption = Annotated[bool, typer.Option("--dry-run", help="Check the file, prepare the missing runs on the CPU and print their estimates on DEVICE; run nothing.")]


def _estimates(pairs, device):
    """The estimate of each run to run, and their sum one after another."""
    from pelton_app.cost import duration

    total, unknown = 0.0, 0
    for run, estimates in pairs:
        known = [e for e in estimates or [] if e is not None]
        if not known or len(known) < len(estimates or [None]):
            unknown += 1
        if not known:
            typer.echo(f"  {run.label()}: no estimate")
            continue
        wall = sum(e.wall_s for e in known)
        total += wall
        points = f"{len(known)} runs of " if len(known) > 1 else ""
        typer.echo(f"  {run.label()}: {points}{max(e.slots for e in known):,} particle slots, at least {sum(e.steps for e in known):,} steps, about {duration(wall)}")
    tail = f" ({unknown} without an estimate)" if unknown else ""
    typer.echo(f"estimate: about {duration(total)} one after another on {device}{tail}; the steps are a floor, and runs stepping together on a GPU overlap")


def _progress(run, line, path, done, todo):
    """One line per finished run: count, status, the run, error and time (or the cause)."""
    if "failed" in line:
        typer.echo(f"[{done}/{todo}] failed {run.label()}  {line['failed']}  -> {path}")
        return
    error = line.get("error")
    error = f"{error:.4e}" if isinstance(error, (int, float)) else error
    typer.echo(f"[{done}/{todo}] ok     {run.label()}  error {error}  wall {line['wall_s']:.1f} s  -> {path}")


def campaign(
    campaign_file: CampaignArgument,
    device: DeviceOption = "cpu",
    results: ResultsOption = str(DEFAULT_RESULTS),
    resume_from: ResumeOption = None,
    limit: LimitOption = None,
    retry_failed: RetryOption = False,
    concurrent: ConcurrentOption = None,
    dry_run: DryRunOption = False,
):
    """Run a list of verification runs (any cases) on one device, keeping each result as it finishes; rerunning resumes.

    The campaign file (TOML) has an optional "campaign" table (name, description, settings of
    every run) and one "run" table per run (case and settings, an optional "sweep" of value
    lists); see pelton_app/data/campaigns/buckets_3d.toml.
    """
    from pelton_app.campaign import load_campaign, pending_runs, run_campaign
    from pelton_app.cases import tank
    from pelton_app.study import StudyInputError

    max_runs = None if limit is None else _positive_int("--limit", limit)
    width = None if concurrent is None else _positive_int("--concurrent", concurrent)
    if not tank.is_device_name(device):
        _fail(f"unknown device {device!r}: use cpu, cuda or cuda:N", 2)
    try:
        plan = load_campaign(sweep_path(campaign_file, "campaigns"))
    except StudyInputError as exc:
        _fail(exc, 2)
    out = Path(results)
    others = [Path(d) for d in resume_from or []]
    for option, directory in [("--results", out)] + [("--resume-from", d) for d in others]:
        if directory.exists() and not directory.is_dir():
            _fail(f"{option} {str(directory)!r} exists and is not a directory", 2)
    todo = len(pending_runs(plan, [*others, out], retry_failed))
    typer.echo(f"campaign {plan.name}: {len(plan.runs)} runs ({todo} to run) on {device}, results in {out}")
    if todo:
        from pelton_app.warp_start import start_warp

        start_warp("cpu" if dry_run else device)  # a dry run builds the scenes on the CPU
    try:
        with stop_requests() as stop:  # `timeout` stops it as Ctrl-C does
            summary = run_campaign(plan, out, device, others, max_runs, retry_failed, width, on_record=stop.checked(_progress),
                                   on_estimate=lambda pairs: _estimates(pairs, device), dry_run=dry_run)
    except StudyInputError as exc:
        _fail(exc, 2)
    except KeyboardInterrupt:
        _fail(f"interrupted: the finished runs are in {out}; run the same command again to resume", 130)
    typer.echo(f"campaign {plan.name}: {summary.line()}")
