"""``pelton report RUN_DIR [--pdf]``: write the HTML (and PDF) report of a run directory.

The report is ``RUN_DIR/report.html`` (and ``RUN_DIR/report.pdf`` with ``--pdf``), made by
:mod:`reports.html` and :mod:`reports.pdf` from the run's ``summary.json``, ``timeseries.csv``
and snapshots. A folder that is not a run directory, or a summary that cannot be read, gets one
``error:`` line on stderr naming the file and exit code 1.
"""

from pathlib import Path
from typing import Annotated

import typer

RunDirArgument = Annotated[Path, typer.Argument(metavar="RUN_DIR", help="Run directory written by pelton simulate.", show_default=False)]
PdfOption = Annotated[bool, typer.Option("--pdf", help="Also write report.pdf (A4, weasyprint).")]


def report(run_dir: RunDirArgument, pdf: PdfOption = False):
    """Write report.html (and with --pdf report.pdf) into a run directory."""
    from reports.html import ReportInputError, write_report

    try:
        written = [write_report(run_dir)]
        if pdf:
            from reports.pdf import write_pdf

            written.append(write_pdf(run_dir))
    except ReportInputError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(1)
    except OSError as exc:
        typer.echo(f"error: cannot write the report into {run_dir}: {exc}", err=True)
        raise typer.Exit(1)
    for path in written:
        typer.echo(f"wrote {path}")
