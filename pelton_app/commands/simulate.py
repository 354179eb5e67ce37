"""``pelton simulate``: run a case file into a run directory with snapshots, checkpoints and a report.

``pelton simulate [CASE] [--out DIR] [--device cpu|cuda] [--resume] [--set key=value]... [--pdf]``.
With no CASE it runs :data:`pelton_app.casefile.DEFAULT_CASE`. Exit codes: 0 finished, 1 stopped
by a health check (the cause on stderr and in ``summary.json``), 2 bad input (one ``error:``
line naming the key, nothing written), 130 interrupted by Ctrl-C (continue with ``--resume``).
"""

from typing import Annotated

import typer

CaseArgument = Annotated[str | None, typer.Argument(metavar="[CASE]", help="Case file (.toml) or shipped case name (pelton cases); the default quick case if omitted.", show_default=False)]
OutOption = Annotated[str | None, typer.Option("--out", metavar="DIR", help="Run directory (default runs/NAME).", show_default=False)]
DeviceOption = Annotated[str | None, typer.Option("--device", metavar="DEVICE", help="Warp device: cpu, cuda or cuda:N (default: the case's run.device, else cpu).", show_default=False)]
ResumeOption = Annotated[bool, typer.Option("--resume", help="Continue the run in --out DIR from its last checkpoint.")]
SetOption = Annotated[list[str] | None, typer.Option("--set", metavar="KEY=VALUE", help="Override a case key, e.g. --set resolution.dp=0.01 (repeatable; TOML values).", show_default=False)]
PdfOption = Annotated[bool, typer.Option("--pdf", help="Also write report.pdf.")]
NoReportOption = Annotated[bool, typer.Option("--no-report", help="Skip report.html (pelton report DIR writes it later).")]
ForceOption = Annotated[bool, typer.Option("--force", help="Start over in a run directory that holds a run (its run files are replaced).")]
YesOption = Annotated[bool, typer.Option("--yes", help="Run even when the estimated wall time passes the limit (pelton_app.cost.WALL_LIMIT_S, 1 h).")]


def simulate(
    case: CaseArgument = None,
    out: OutOption = None,
    device: DeviceOption = None,
    resume: ResumeOption = False,
    set_: SetOption = None,
    pdf: PdfOption = False,
    force: ForceOption = False,
    no_report: NoReportOption = False,
    yes: YesOption = False,
):
    """Simulate a case and write its run directory: summary.json, timeseries.csv, VTK snapshots
    (snapshots/particles.pvd for ParaView), checkpoints and report.html.

    Before it starts it prints the particle slots, the time steps and the wall time it will
    take, and refuses a run estimated past an hour unless --yes. Ctrl-C stops after the time step
    in progress with a checkpoint (a second Ctrl-C at once); --resume continues it.
    """
    from pelton_app import casefile, cost
    from pelton_app import run as runs

    try:
        case_file, directory = runs.plan(case, out, resume, set_ or (), force)
        from pelton_app.warp_start import start_warp

        start_warp(device or case_file.run.device)  # Warp's start-up and compile messages kept to what concerns the run
        prepared = casefile.prepare(case_file, device, max_wall_s=None if yes else cost.WALL_LIMIT_S)
        lock = runs.check_directory(directory, resume, force)
    except (casefile.CaseError, runs.RunError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2)
    typer.echo(prepared.estimate.line(), err=True)
    try:
        outcome = runs.simulate(case_file, directory, prepared, resume=resume, pdf=pdf, report=not no_report)
    except runs.RunError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2)
    except OSError as exc:  # a file of the run could not be written: what was written stays
        where = f" {exc.filename}" if exc.filename else ""
        typer.echo(f"error: cannot write{where}: {exc.strerror or exc}: free the disk or make the run directory writable, then --resume", err=True)
        raise typer.Exit(1)
    except KeyboardInterrupt:  # before the first write instant, while the solver was being set up
        typer.echo(f"interrupted before the run started: {directory} holds no checkpoint yet", err=True)
        raise typer.Exit(130)
    finally:
        lock.release()
    for warning in outcome.warnings:
        typer.echo(f"warning: {warning}", err=True)
    summary = outcome.summary
    if outcome.exit_code == 1:
        typer.echo(f"error: {summary['cause']}", err=True)
    elif outcome.exit_code == 130:
        typer.echo(f"interrupted at t = {_last_time(outcome.directory)}: continue with pelton simulate --resume --out {outcome.directory}", err=True)
    else:
        result = summary["result"]
        typer.echo(f"{summary['name']}: {result['metric']} = {result['error']:.4g} ({summary['particles']} particles at the start, "
                   f"{summary['steps']} steps, {summary['wall_s']:.1f} s on {summary['device']})")
    typer.echo(f"run directory: {outcome.directory}")
    if outcome.exit_code:
        raise typer.Exit(outcome.exit_code)


def _last_time(directory):
    """Simulated time of the last checkpoint in a run directory, as text."""
    import numpy as np

    from pelton_app.run import CHECKPOINT_DIR, SOLVER_CHECKPOINT

    path = directory / CHECKPOINT_DIR / SOLVER_CHECKPOINT
    if not path.is_file():
        return "0 s (no checkpoint yet)"
    with np.load(path) as data:
        return f"{float(data['t'][0]):.6g} s"
