"""The PDF report of a run directory: the HTML report printed to A4 pages with weasyprint.

The page is the one :mod:`reports.html` writes, from the same template; its print style sheet
(``@page`` and ``@media print`` in ``templates/report.css``) sets A4 pages with page numbers,
drops the navigation links and keeps figures and tables whole on a page. WeasyPrint needs
Pango from the system (Debian: ``libpango-1.0-0``, ``libpangoft2-1.0-0``; ``.ci/run`` installs
them) and fetches nothing: every image is a ``data:`` URI of the page.
"""

from __future__ import annotations

import os
from pathlib import Path

from reports.html import REPORT_NAME, ReportInputError, read_summary, write_report

PDF_NAME = "report.pdf"


def html_to_pdf(html: str, path: str | os.PathLike) -> Path:
    """Print an HTML page to a PDF file.

    Parameters
    ----------
    html : str
        A self-contained page (inline style, images as ``data:`` URIs).
    path : str or path-like
        The PDF file; its folder is created. Written through a temporary name and a rename.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    import weasyprint

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(f".{path.name}.part")
    weasyprint.HTML(string=html, base_url=str(path.parent)).write_pdf(part)
    os.replace(part, path)
    return path


def write_pdf(run_dir: str | os.PathLike) -> Path:
    """Write ``report.pdf`` into a run directory from its ``report.html``.

    The PDF prints the run's ``report.html``; that page is written first (:func:`reports.html.write_report`)
    when it is missing or older than the run's ``summary.json``, ``timeseries.csv`` or snapshot collection.

    Parameters
    ----------
    run_dir : str or path-like
        A run directory with at least ``summary.json``.

    Returns
    -------
    pathlib.Path
        ``run_dir/report.pdf``.

    Raises
    ------
    ReportInputError
        When the run directory cannot be reported (the message names the file or entry).
    """
    run_dir = Path(run_dir)
    html_path = run_dir / REPORT_NAME
    read_summary(run_dir)
    inputs = [run_dir / name for name in ("summary.json", "timeseries.csv", "snapshots/particles.pvd")]
    newest = max(p.stat().st_mtime for p in inputs if p.exists())
    if not html_path.is_file() or html_path.stat().st_mtime < newest:
        write_report(run_dir)
    return html_to_pdf(html_path.read_text(encoding="utf-8"), run_dir / PDF_NAME)


__all__ = ["ReportInputError", "html_to_pdf", "write_pdf"]
