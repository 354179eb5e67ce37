"""The HTML report of a run directory: one self-contained page an engineer can forward.

:func:`write_report` reads a run directory as ``pelton simulate`` writes it

=========================== ==============================================================
``case.toml``               the resolved case, printed as it is
``summary.json``            case, result (contract keys and extras), settings, run facts,
                            health, versions
``timeseries.csv``          ``t_s`` [s], then scalar columns named with their units
``snapshots/particles.pvd`` the particle snapshots (:mod:`reports.vtk`)
=========================== ==============================================================

and writes ``report.html`` beside them from the jinja2 template ``templates/report.html.j2``,
the answer first: the headline (the case's headline quantities against their references, the
verdict, the error in the metric's own unit, the warnings and notices, the main chart), then
time histories, the result's curves, pictures of the flow and error against run time where the
result has a convergence study, then every number of the result, the settings with their units,
health and conservation figures, versions, device and run time, and the case file as an
appendix.

What the headline holds comes with the summary (``pelton_app`` writes it; without it the
headline is the metric and its error):

``summary["presentation"]``
    ``headline``: rows ``{"name", "label", "reference", "against"}``, a result key, its words,
    the result key of its reference (optional) and the reference in words; ``units``: result
    key or time-series column -> pint unit text (:func:`reports.quantities.unit_text`; a 2D
    run's per metre of span); ``error``: ``{"relative": true}`` for an error that is a fraction
    of the reference (shown in %), or ``{"relative": false, "unit", "label"}`` for an absolute
    difference in the metric's own unit; ``main_chart``: the name of the result curve the
    headline shows; ``settings_units``: dotted setting -> pint unit text.
``summary["verdict"]``
    ``{"status", "reason"}``: how the case judges the run (within tolerance, flagged, ...).
``result["warnings"]``, ``result["plausibility_warnings"]``, ``result["notices"]``
    Why the result cannot be trusted as it stands; how far it is from the theory and the
    measurements; what it is and is not (a 2D section).
Plots are inline SVG and renders inline PNG (``data:`` URIs), the style sheet is in the page, and
nothing is fetched from the network, so the file alone is the report. Any part that the run
directory lacks (an interrupted run with no snapshot yet, a result without curves) is left out.

The same template renders any summary-like mapping (:func:`write_summary_report`), such as the
report of ``pelton design``.
"""

from __future__ import annotations

import base64
import csv
import json
import math
import os
from datetime import datetime, timezone
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from reports.quantities import DIMENSIONLESS, UnitTextError, format_number, is_scalar, quantity, unit_text

CONTRACT_KEYS = ("case", "metric", "error", "reference", "wall_s", "particles", "steps", "device")
"""Keys of a verification result that are not extras (ARCHITECTURE.md)."""

STRUCTURED_KEYS = ("curves", "convergence")
"""Non-scalar result entries that the report draws."""

REFERENCE_SUFFIX = "_reference"
"""A result key ``<name>_reference`` holds the reference value of ``<name>``."""

REPORT_NAME = "report.html"


class ReportInputError(ValueError):
    """A run directory or summary that cannot be reported; the message names the file or key."""


def read_summary(run_dir: Path) -> dict:
    """The ``summary.json`` of a run directory as a dict.

    Raises
    ------
    ReportInputError
        When the folder or the file is missing, the file is not JSON, or it is not an object
        whose ``result`` (if any) is an object.
    """
    if not run_dir.is_dir():
        raise ReportInputError(f"{run_dir} is not a run directory (no such folder)")
    path = run_dir / "summary.json"
    if not path.is_file():
        raise ReportInputError(f"{run_dir} is not a run directory: it has no summary.json")
    try:
        summary = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ReportInputError(f"{path} is not valid JSON: {err}") from None
    if not isinstance(summary, dict):
        raise ReportInputError(f"{path} must hold a JSON object, not {type(summary).__name__}")
    if not isinstance(summary.get("result", {}), dict):
        raise ReportInputError(f"{path}: 'result' must be an object")
    return summary


def read_timeseries(path: Path) -> dict[str, np.ndarray]:
    """The columns of a time-series CSV (header row of names, then numbers; empty cells as NaN).

    Raises
    ------
    ReportInputError
        When the file has no header, a row has the wrong number of cells, or a cell is not a
        number.
    """
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ReportInputError(f"{path} is empty: it needs a header row of column names")
    header, body = rows[0], [r for r in rows[1:] if r]
    values = np.full((len(body), len(header)), np.nan)
    for i, row in enumerate(body):
        if len(row) != len(header):
            raise ReportInputError(f"{path}, line {i + 2}: {len(row)} cells for {len(header)} columns")
        for j, cell in enumerate(row):
            try:
                values[i, j] = float(cell) if cell.strip() else math.nan
            except ValueError:
                raise ReportInputError(f"{path}, line {i + 2}, column {header[j]!r}: {cell!r} is not a number") from None
    return {name: values[:, j] for j, name in enumerate(header)}


def deviation(value, reference, unit: str) -> str:
    """The difference of a value from its reference in the value's own unit, and relative to it.

    Parameters
    ----------
    value, reference : float
        The value and its reference, in one unit.
    unit : str
        The printed unit (:data:`reports.quantities.DIMENSIONLESS` for a pure number).

    Returns
    -------
    str
        ``"+d unit (+r %)"``; without the percentage for a zero reference; ``""`` where either
        is not a finite number.

    Examples
    --------
    >>> deviation(89.0, 142.4, "°"), deviation(0.64, 0.98, "-"), deviation(0.1, 0.0, "Pa")
    ('-53.4 ° (-37.50 %)', '-0.34 (-34.69 %)', '+0.1 Pa')
    """
    if not (_number(value) and _number(reference)):
        return ""
    difference = value - reference
    shown = ("+" if difference >= 0 else "") + format_number(float(f"{difference:.3g}")) + ("" if unit == DIMENSIONLESS else f" {unit}")
    return shown if reference == 0 else f"{shown} ({100.0 * (value - reference) / abs(reference):+.2f} %)"


def key_numbers(result: Mapping, units: Mapping | None = None) -> list[dict]:
    """Rows of the key-numbers table: every scalar extra of a result with its unit and reference.

    Parameters
    ----------
    result : mapping
        A result (contract keys and extras); ``<name>_reference`` gives the reference of
        ``<name>``.
    units : mapping of str to str, optional
        Result key -> pint unit text, as the run states them; a key it leaves out takes the unit
        of its name's suffix (:func:`reports.quantities.quantity`).

    Returns
    -------
    list of dict
        ``name, label, unit, value, reference, error`` (texts), ``error`` the deviation from the
        reference in the quantity's unit and in percent (:func:`deviation`).

    Examples
    --------
    >>> [(r["label"], r["unit"], r["value"], r["reference"], r["error"])
    ...  for r in key_numbers({"case": "x", "force_y_N": 98.0, "force_y_N_reference": 100.0, "dim": 2},
    ...                       {"force_y_N": "N/m_span"})]
    [('force y', 'N/m', '98', '100', '-2 N/m (-2.00 %)'), ('space dimension', '-', '2', '', '')]
    """
    rows = []
    for name, value in result.items():
        if name in CONTRACT_KEYS or name.endswith(REFERENCE_SUFFIX) or not is_scalar(value):
            continue
        reference = result.get(name + REFERENCE_SUFFIX)
        stated = quantity(name, units)
        rows.append({
            "name": name,
            "label": stated.label or name,
            "unit": stated.unit,
            "value": format_number(value),
            "reference": format_number(reference) if is_scalar(reference) else "",
            "error": deviation(value, reference, stated.unit),
        })
    return rows


def headline_rows(result: Mapping, rows, units: Mapping | None = None) -> list[dict]:
    """The headline table: each row's value with its unit, its reference and the deviation.

    Parameters
    ----------
    result : mapping
        The run's result.
    rows : sequence of mapping
        ``{"name", "label", "reference", "against"}``: a result key, its words, the result key
        of its reference (optional; ``reference_value`` gives a number instead) and what the
        reference is, in words.
    units : mapping of str to str, optional
        Result key -> pint unit text.

    Returns
    -------
    list of dict
        ``label, value, unit, reference, against, deviation`` (texts) for each row whose key the
        result holds; the deviation in the row's unit and in percent (:func:`deviation`).

    Examples
    --------
    >>> [(r["label"], r["value"], r["unit"], r["reference"], r["deviation"]) for r in headline_rows(
    ...     {"outflow_angle_deg": 89.0, "observed_deg": 142.4},
    ...     [{"name": "outflow_angle_deg", "label": "outflow angle β", "reference": "observed_deg", "against": "Klemetsen"}],
    ...     {"outflow_angle_deg": "deg"})]
    [('outflow angle β', '89', '°', '142.4', '-53.4 ° (-37.50 %)')]
    """
    shown = []
    for row in rows:
        name = row.get("name")
        if name not in result:
            continue
        value = result[name]
        reference = result.get(row["reference"]) if row.get("reference") else row.get("reference_value")
        unit = quantity(name, units).unit
        shown.append({
            "label": row.get("label") or name,
            "value": format_number(value) if is_scalar(value) else "n/a",
            "unit": "" if unit == DIMENSIONLESS else unit,
            "reference": format_number(reference) if is_scalar(reference) else "",
            "against": row.get("against", "") if is_scalar(reference) else "",
            "deviation": deviation(value, reference, unit),
        })
    return shown


def error_text(error, error_format: Mapping | None = None) -> str | None:
    """The case's error as the metric measures it.

    Parameters
    ----------
    error : float
        The result's ``error``.
    error_format : mapping, optional
        ``{"relative": true}`` (the default): a fraction of the reference, shown in %;
        ``{"relative": false, "unit": pint text, "label": words}``: an absolute difference in
        the metric's own unit.

    Examples
    --------
    >>> error_text(0.0592), error_text(0.154, {"relative": False, "unit": "", "label": "RMS ΔCp"})
    ('5.92 %', '0.154 (RMS ΔCp)')
    >>> error_text(1.5, {"relative": False, "unit": "deg"}), error_text(None)
    ('1.5 °', None)
    """
    if not _number(error):
        return None
    form = error_format or {}
    if form.get("relative", True):
        return f"{100.0 * error:.2f} %"
    unit = unit_text(form.get("unit", ""))
    text = format_number(float(error)) + ("" if unit == DIMENSIONLESS else f" {unit}")
    return f"{text} ({form['label']})" if form.get("label") else text


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def settings_rows(settings: Mapping, units: Mapping | None = None) -> list[tuple[str, str, str]]:
    """(dotted key, text, unit) of every setting: :func:`flatten` with each unit that the run
    states (pint text, printed by :func:`reports.quantities.unit_text`; a case's own scale that
    pint does not know, such as L/U0, as written), ``""`` where it states none (words,
    switches).

    Examples
    --------
    >>> settings_rows({"jet": {"speed": 20.0, "profile": "uniform"}, "run": {"t_end": 30.0}},
    ...               {"jet.speed": "m/s", "run.t_end": "L/U0"})
    [('jet.speed', '20', 'm/s'), ('jet.profile', 'uniform', ''), ('run.t_end', '30', 'L/U0')]
    """
    units = units or {}
    return [(key, text, _unit_or_words(units[key]) if key in units else "") for key, text in flatten(settings)]


def _unit_or_words(unit: str) -> str:
    """:func:`reports.quantities.unit_text`, or the text itself where pint knows no such unit."""
    try:
        return unit_text(unit)
    except UnitTextError:
        return unit


def flatten(mapping: Mapping, prefix: str = "") -> list[tuple[str, str]]:
    """(dotted key, text) pairs of a nested mapping, for a settings table.

    Examples
    --------
    >>> flatten({"dp_m": 0.002, "jet": {"velocity_m_s": 5.0, "profile": [1, 2]}, "walls": None})
    [('dp_m', '0.002'), ('jet.velocity_m_s', '5'), ('jet.profile', '1, 2'), ('walls', '-')]
    """
    pairs = []
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            pairs += flatten(value, name + ".")
        elif isinstance(value, (list, tuple)):
            text = ", ".join(format_number(v) if is_scalar(v) else json.dumps(v) for v in value)
            pairs.append((name, text if len(text) <= 160 else text[:157] + "..."))
        else:
            pairs.append((name, "-" if value is None else format_number(value)))
    return pairs


def data_uri(content: str | bytes, mime: str) -> str:
    """A ``data:`` URI of an image (SVG text or PNG bytes), base64-encoded."""
    raw = content.encode() if isinstance(content, str) else content
    return f"data:{mime};base64,{base64.b64encode(raw).decode('ascii')}"


def _svg_figures(plots) -> list[dict]:
    return [{"title": p.title, "src": data_uri(p.svg, "image/svg+xml")} for p in plots]


def report_context(summary: Mapping, case_toml: str | None = None, table: Mapping | None = None,
                   pictures=()) -> dict:
    """What the template shows, from a summary and the optional parts of a run.

    Parameters
    ----------
    summary : mapping
        As ``summary.json`` (``case, name, description, result, settings, wall_s, device,
        particles, particle_slots, steps, started_at, finished_at, status, cause, versions,
        health, presentation, verdict``; the module's description gives the last two); every
        key is optional.
    case_toml : str, optional
        Text of the resolved case file.
    table : mapping of str to array, optional
        Time-series columns with ``t_s`` [s].
    pictures : sequence of reports.render.Picture
        Flow pictures.

    Returns
    -------
    dict
        The template's variables.

    Raises
    ------
    ReportInputError
        When the result's curves, the convergence rows or the time series cannot be drawn.
    """
    from reports import plots

    result = dict(summary.get("result") or {})
    shown = summary.get("presentation") or {}
    units = shown.get("units") or {}
    try:
        histories = plots.time_histories(table, units) if table is not None and len(table.get("t_s", [])) else []
        result_curves = list(result.get("curves") or [])
        main_name = shown.get("main_chart")
        main = [c for c in result_curves if c.get("name") == main_name][:1] or result_curves[:1]
        rest = [c for c in result_curves if c not in main]
        curves = plots.curves(rest)
        main_chart = plots.curves(main)
        rows = (result.get("convergence") or {}).get("rows") or []
        convergence = [plots.convergence(rows)] if rows else []
    except (ValueError, TypeError, AttributeError) as err:
        raise ReportInputError(f"cannot draw the results: {err}") from None
    health = summary.get("health") or {}
    try:
        numbers = key_numbers(result, units)
        headline = headline_rows(result, shown.get("headline") or [], units)
        error = error_text(result.get("error"), shown.get("error"))
        settings = settings_rows(summary.get("settings") or {}, shown.get("settings_units"))
    except UnitTextError as err:
        raise ReportInputError(f"summary.json's presentation: {err}") from None
    physics = [p for p in histories if not p.group.health]
    if not main_chart and physics:
        main_chart, physics = physics[:1], physics[1:]
    verdict = summary.get("verdict") or {}
    run_facts = [(label, format_number(value) if is_scalar(value) else "-") for label, value in (
        ("status", summary.get("status")),
        ("device", summary.get("device", result.get("device"))),
        ("wall time [s]", summary.get("wall_s", result.get("wall_s"))),
        *_particle_counts(summary, result),
        ("time steps", summary.get("steps", result.get("steps"))),
        ("started", summary.get("started_at")),
        ("finished", summary.get("finished_at")),
    ) if value is not None]
    return {
        "title": summary.get("name") or summary.get("case") or "pelton run",
        "case": summary.get("case"),
        "description": summary.get("description"),
        "status": summary.get("status"),
        "cause": summary.get("cause"),
        "case_toml": case_toml,
        "settings": settings,
        "metric": result.get("metric"),
        "error": error,
        "reference": result.get("reference"),
        "headline": headline,
        "verdict": {"status": verdict.get("status"), "reason": verdict.get("reason")} if verdict.get("status") else None,
        "warnings": [str(w) for w in [*(result.get("warnings") or []), *(result.get("plausibility_warnings") or [])]],
        "notices": [str(n) for n in result.get("notices") or []],
        "main_chart": _svg_figures(main_chart),
        "key_numbers": numbers,
        "has_reference": any(row["reference"] for row in numbers),
        "histories": _svg_figures(physics),
        "health_histories": _svg_figures(p for p in histories if p.group.health),
        "curves": _svg_figures(curves),
        "pictures": [{"title": p.title, "src": data_uri(p.png, "image/png")} for p in pictures],
        "convergence": _svg_figures(convergence),
        "convergence_rows": _convergence_rows(rows),
        "health": flatten(health) if isinstance(health, Mapping) else [("health", str(health))],
        "run_facts": run_facts,
        "versions": flatten(summary.get("versions") or {}),
        "generated_by": _version(),
        "generated_at": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }


def _particle_counts(summary: Mapping, result: Mapping) -> list[tuple[str, object]]:
    """The run's particle counts, each named: at the start and at the end (fluid and wall
    together), the fluid at the end, the fluid that left the domain, and the slots the solver
    allocated (inlet buffers included).

    Examples
    --------
    >>> _particle_counts({"particles": 1712, "particle_slots": 4252, "health": {"removed": 120}},
    ...                  {"particles": 3168, "fluid_particles": 1500})  # doctest: +NORMALIZE_WHITESPACE
    [('particles at the start (fluid and walls)', 1712), ('particles at the end (fluid and walls)', 3168),
     ('fluid particles at the end', 1500), ('fluid particles that left the domain', 120), ('particle slots allocated', 4252)]
    """
    health = summary.get("health") if isinstance(summary.get("health"), Mapping) else {}
    counts = (
        ("particles at the start (fluid and walls)", summary.get("particles")),
        ("particles at the end (fluid and walls)", result.get("particles")),
        ("fluid particles at the end", result.get("fluid_particles")),
        ("fluid particles that left the domain", health.get("removed", result.get("removed"))),
        ("particle slots allocated", summary.get("particle_slots")),
    )
    return [(label, value) for label, value in counts if value is not None]


def _version() -> str:
    """The installed pelton's version."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("pelton")
    except PackageNotFoundError:
        return "(not installed)"


def _convergence_rows(rows) -> dict:
    """Header and text cells of the convergence table."""
    columns = list(dict.fromkeys(k for row in rows for k in row))
    return {"columns": columns, "rows": [[format_number(row.get(c)) if is_scalar(row.get(c)) else "-" for c in columns]
                                         for row in rows]}


def _template(name: str):
    """The jinja2 template ``name`` of ``reports/templates`` (autoescaped, undefined names refused)."""
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader("reports", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    return env.get_template(name)


def render_html(context: Mapping) -> str:
    """The report page from :func:`report_context`'s variables (template ``report.html.j2``)."""
    return _template("report.html.j2").render(**context)


def run_context(run_dir: str | os.PathLike, render: bool = True) -> dict:
    """The template's variables for a run directory (see the module's description).

    Parameters
    ----------
    run_dir : str or path-like
        The run directory.
    render : bool
        Render the flow pictures of the last snapshot (pyvista, off-screen).

    Raises
    ------
    ReportInputError
        When the run directory, its summary, its time series or its snapshots cannot be read.
    """
    run_dir = Path(run_dir)
    summary = read_summary(run_dir)
    case_path = run_dir / "case.toml"
    case_toml = case_path.read_text() if case_path.is_file() else None
    table_path = run_dir / "timeseries.csv"
    table = read_timeseries(table_path) if table_path.is_file() else None
    pvd = run_dir / "snapshots" / "particles.pvd"
    pictures = []
    if render and pvd.is_file():
        from reports.render import flow_pictures
        from reports.vtk import read_pvd

        try:
            if read_pvd(pvd):
                pictures = flow_pictures(pvd)
        except ValueError as err:
            raise ReportInputError(f"cannot render the snapshots: {err}") from None
    return report_context(summary, case_toml, table, pictures)


def write_report(run_dir: str | os.PathLike) -> Path:
    """Write ``report.html`` into a run directory.

    Parameters
    ----------
    run_dir : str or path-like
        A run directory with at least ``summary.json``.

    Returns
    -------
    pathlib.Path
        ``run_dir/report.html``.

    Raises
    ------
    ReportInputError
        When the run directory cannot be reported (the message names the file or entry).
    """
    run_dir = Path(run_dir)
    html = render_html(run_context(run_dir))
    return _write_text(run_dir / REPORT_NAME, html)


def write_summary_report(summary: Mapping, path: str | os.PathLike, table: Mapping | None = None) -> Path:
    """Write a report page for a summary-like mapping that has no run directory (a design).

    Parameters
    ----------
    summary : mapping
        As for :func:`report_context`.
    path : str or path-like
        The HTML file; its folder is created.
    table : mapping of str to array, optional
        Time-series columns with ``t_s`` [s].

    Returns
    -------
    pathlib.Path
        The file written.
    """
    return _write_text(Path(path), render_html(report_context(summary, table=table)))


def _write_text(path: Path, text: str) -> Path:
    """Write a file whole through a temporary name and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(f".{path.name}.part")
    part.write_text(text, encoding="utf-8")
    os.replace(part, path)
    return path


def write_stability_report(title: str, case: str, description: str, tally: Mapping, rows, run_time: float, picture: str | os.PathLike | None,
                           path: str | os.PathLike) -> Path:
    """Write the self-contained report page of a stability matrix (template ``stability.html.j2``).

    Parameters
    ----------
    title, case, description : str
        The study's name, case and description.
    tally : mapping of str to int
        Runs per class, in the order to show.
    rows : sequence of mapping
        One per run, as the stability matrix shows it: ``varied``, ``class``,
        ``error``, ``steps``, ``run_time`` and ``reason``.
    run_time : float
        The runs' time together [s].
    picture : path-like or None
        PNG of the classes over the parameter space, embedded in the page.
    path : str or path-like
        The HTML file.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    page = _template("stability.html.j2").render(
        title=title, case=case, description=description, tally=list(tally.items()), rows=rows, run_time=f"{run_time:.0f}",
        picture=data_uri(Path(picture).read_bytes(), "image/png") if picture is not None and Path(picture).exists() else None,
        generated_by=_version(), generated_at=datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))
    return _write_text(Path(path), page)
