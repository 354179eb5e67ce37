r"""The stability matrix: every run of a study either gives a sound answer or stops and says why.

Each stored run of a study (a record of :mod:`pelton_app.study`) is put in one of five classes:

* **within tolerance** -- it finished, its case's reference is met (the case's own error is at
  most the tolerance of its ``ACCEPTANCE``) and every check below passes;
* **stopped** -- the engine stopped it with a named cause (:class:`sph.HealthError`: non-finite
  values, time-step collapse, density out of its band, a body or inlet particle leaving the
  domain, no free inlet slot, wall penetration), with the time, step and place (:class:`Stop`);
* **flagged** -- it finished with a wrong answer, and said so itself: the case's result names
  the cause in its ``warnings`` (e.g. jet-plate's near-wall pressure check, which DBC walls
  fail: their repulsion gap keeps the water off the wall); a named cause, as a stop is;
* **silent failure** -- it finished, but the answer is wrong or non-physical: a check failed
  (:class:`Check`): the case's own error above tolerance or not finite, mass not conserved,
  pressure outside physical bounds, particles inside walls, or a case-specific balance;
* **error** -- it did not run to a verdict for a reason that is not the scheme's (bad settings,
  a worker that died): not part of the stability question, listed so that nothing goes missing.

Each case judges its own runs: its module's ``ACCEPTANCE``
(:class:`pelton_app.cases.acceptance.Acceptance`) holds the tolerance of the case's error and
its further checks, computed from what the case's ``run`` already returns (the record's
``result``), so they need no re-run; each case module gives the reasons for its bounds.
This module applies them, and the checks that hold for every case: a result that reports ``penetration_worst`` (the engine's count of fluid found
inside walls under a ``penetration_allowance``, :attr:`sph.Solver.penetration_worst`) must
report 0 (``inside walls``): an allowance lets such a run finish, and a finished run with water
inside its walls is what this matrix calls a silent failure. Likewise a result that reports
``density_excluded_fraction`` (fluid removed for leaving the density band, ``density_out =
"exclude"``) must keep it within :data:`pelton_app.cases.result.EXCLUDED_TOLERANCE`
(``excluded``); past it the result carries its own warning.

A case without ``ACCEPTANCE`` cannot be classified (:class:`StabilityInputError`).
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from pathlib import Path

from pelton_app.cases.acceptance import Check, count_zero, finite_number
from pelton_app.cases.result import EXCLUDED_TOLERANCE

WITHIN = "within tolerance"
STOPPED = "stopped"
FLAGGED = "flagged"
SILENT = "silent failure"
ERROR = "error"
CLASSES = (WITHIN, STOPPED, FLAGGED, SILENT, ERROR)
"""The classes, in the order of the tables."""
CSV_FILE = "stability.csv"
MD_FILE = "stability.md"
PNG_FILE = "stability.png"
HTML_FILE = "stability.html"
COLOURS = {WITHIN: "tab:green", STOPPED: "tab:orange", FLAGGED: "tab:purple", SILENT: "tab:red", ERROR: "tab:gray"}
"""Colour of each class in the picture."""
_STOP = re.compile(
    r"^HealthError: run stopped: (?P<cause>.+?) at t = (?P<time>\S+) s \(step (?P<step>\d+)\)"
    r"(?: at particle (?P<particle>-?\d+) x = \((?P<position>[^)]*)\) m)?(?:; (?P<details>.*))?$",
    re.DOTALL,
)
"""The message of :class:`sph.HealthError` as :func:`pelton_app.study.execute_run` stores it."""


class StabilityInputError(ValueError):
    """A study that cannot be classified (a case without tolerances); the message names it."""


@dataclass(frozen=True)
class Stop:
    """Where and why the engine stopped a run (parsed from the stored :class:`sph.HealthError`).

    Parameters
    ----------
    code : str
        Short name of the cause: ``nan``, ``dt-collapse``, ``density``, ``left-domain``,
        ``capacity`` or ``penetration``.
    cause : str
        The engine's words for it.
    time_s : float
        Simulated time [s].
    step : int
        Time step.
    particle : int or None
        Original index of the first offending particle.
    position : tuple of float or None
        Its position [m].
    details : str
        The engine's details (counts, the density ratio, the stable dt).
    """

    code: str
    cause: str
    time_s: float
    step: int
    particle: int | None = None
    position: tuple | None = None
    details: str = ""

    def line(self):
        """``code at t = ... s (step n) at x = (...) m: details``."""
        where = "" if self.position is None else f" at x = ({', '.join(f'{v:.3g}' for v in self.position)}) m"
        return f"{self.code} at t = {self.time_s:.4g} s (step {self.step}){where}" + (f": {self.details}" if self.details else "")


@dataclass
class Verdict:
    """The class of one run and why.

    Parameters
    ----------
    status : str
        One of :data:`CLASSES`.
    reason : str
        One line: the failed checks, the stop or the error.
    checks : list of Check
        Checks of a finished run (empty otherwise).
    stop : Stop or None
        The engine's stop, for ``stopped`` runs.
    """

    status: str
    reason: str
    checks: list = field(default_factory=list)
    stop: Stop | None = None


def stop_codes():
    """The engine's cause texts -> short codes (from :data:`sph.health.CAUSES`)."""
    from sph.health import CAUSES, CODE_DENSITY, CODE_PENETRATION
    from sph.inlets import CODE_CAPACITY
    from sph.integrator import CODE_DT_COLLAPSE, CODE_DT_FORCED
    from sph.neighbours import CODE_BODY_LEFT, CODE_NONFINITE

    names = {int(CODE_NONFINITE): "nan", int(CODE_DT_COLLAPSE): "dt-collapse", int(CODE_DENSITY): "density",
             int(CODE_BODY_LEFT): "left-domain", int(CODE_CAPACITY): "capacity", int(CODE_PENETRATION): "penetration",
             int(CODE_DT_FORCED): "dt-forced"}
    return {text: names[code] for code, text in CAUSES.items()}


def parse_stop(cause):
    """The :class:`Stop` of a stored failure cause, or None if it is not a health stop.

    >>> parse_stop("HealthError: run stopped: fluid penetrated a wall at t = 0.0031 s (step 412)"
    ...            " at particle 17 x = (0.1, -0.002, 0) m; 3 particle(s) affected").line()
    'penetration at t = 0.0031 s (step 412) at x = (0.1, -0.002, 0) m: 3 particle(s) affected'
    >>> parse_stop("VerifyInputError: dp = 0.3 m does not divide d") is None
    True
    """
    match = _STOP.match(cause or "")
    if match is None:
        return None
    codes = stop_codes()
    text = match["cause"]
    position = tuple(float(v) for v in match["position"].split(",")) if match["position"] else None
    particle = int(match["particle"]) if match["particle"] is not None else None
    return Stop(codes.get(text, "other"), text, float(match["time"]), int(match["step"]), particle, position, match["details"] or "")


def acceptances():
    """Case name -> its :class:`~pelton_app.cases.acceptance.Acceptance`, for every case module
    that provides ``ACCEPTANCE`` (in :data:`pelton_app.cases.CASES` order)."""
    from pelton_app.cases import CASES

    return {name: module.ACCEPTANCE for name, module in CASES.items() if getattr(module, "ACCEPTANCE", None) is not None}


def tolerance(case):
    """The :class:`~pelton_app.cases.acceptance.Acceptance` of ``case``; :class:`StabilityInputError`
    naming the cases that have one otherwise."""
    known = acceptances()
    try:
        return known[case]
    except KeyError:
        raise StabilityInputError(f"case {case!r} has no stability tolerance: known cases are {', '.join(known)}") from None


def classify(record):
    """The :class:`Verdict` of one stored run of a study.

    Parameters
    ----------
    record : dict
        A line of the study's ``runs.jsonl``: ``case``, ``settings``, ``status`` and
        ``result`` (finished) or ``cause`` (failed).

    Returns
    -------
    Verdict

    Raises
    ------
    StabilityInputError
        If the record's case has no ``ACCEPTANCE``.
    """
    case = tolerance(record["case"])
    if record["status"] != "ok":
        cause = record.get("cause", "")
        stop = parse_stop(cause)
        if stop is None:
            return Verdict(ERROR, cause.splitlines()[0] if cause else "failed without a cause")
        return Verdict(STOPPED, stop.line(), stop=stop)
    result, settings = record["result"], record.get("settings", {})
    error = finite_number(result.get("error"))
    limit = case.error_limit(result)
    checks = [] if limit is None else [Check("error", error, f"<= {limit:g}", error is not None and error <= limit, f"the case's error: {result.get('metric', '')} [-]")]
    checks += case.checks(result, settings)
    if "penetration_worst" in result:
        checks.append(count_zero("inside walls", result["penetration_worst"], "most fluid particles inside walls at one health check, under a penetration allowance [-]"))
    if "density_excluded_fraction" in result:
        share = finite_number(result["density_excluded_fraction"])
        checks.append(Check("excluded", share, f"<= {EXCLUDED_TOLERANCE:g}", share is not None and share <= EXCLUDED_TOLERANCE,
                            "fluid particles removed for leaving the density band / all the run's fluid particles [-]"))
    failed = [c for c in checks if not c.passed]
    warnings = result.get("warnings")
    if warnings is None:
        warnings = case.warnings(result) if case.warnings is not None else []
    if failed and warnings:
        return Verdict(FLAGGED, "; ".join(warnings), checks)
    if failed:
        return Verdict(SILENT, "; ".join(c.line() for c in failed), checks)
    if limit is None:
        return Verdict(WITHIN, f"{len(checks)} checks passed (the error is not judged at this point)", checks)
    return Verdict(WITHIN, f"error = {error:.4g} (<= {limit:g}), {len(checks) - 1} checks passed", checks)


def varied(settings, fixed):
    """The settings of a run that differ from the study's fixed ones, as ``name=value`` text
    (``"base"`` for the base run).

    >>> varied({"dp": 0.01, "alpha": 0.0}, {"dp": 0.01, "alpha": 0.1})
    'alpha=0.0'
    """
    text = [f"{name}={value}" for name, value in settings.items() if fixed.get(name, object()) != value]
    return ", ".join(text) if text else "base"


def classify_study(sweep, out):
    """Classify every stored run of ``sweep`` in ``out``, in sweep order.

    Returns
    -------
    list of dict
        One row per stored run: ``key``, ``varied``, ``class``, ``reason``, the settings, the
        contract numbers (``error``, ``wall_s``, ``elapsed_s``, ``steps``, ``particles``), each
        check's value under ``check.NAME``, and the stop's ``stop_code``, ``stop_time_s``,
        ``stop_step``, ``stop_position_m``, ``stop_details``.
    """
    from pelton_app.study import ResultStore

    tolerance(sweep.case)
    records = ResultStore(out).load()
    rows = []
    for run in sweep.runs:
        record = records.get(run.key)
        if record is None:
            continue
        verdict = classify(record)
        result = record.get("result", {})
        row = {"key": run.key, "varied": varied(run.settings, sweep.fixed), "class": verdict.status, "reason": verdict.reason}
        row.update(run.settings)
        row.update({"error": result.get("error"), "wall_s": result.get("wall_s"), "elapsed_s": record.get("elapsed_s"), "steps": result.get("steps"), "particles": result.get("particles")})
        row.update({f"check.{c.name}": c.value for c in verdict.checks})
        if verdict.stop is not None:
            s = verdict.stop
            row.update(stop_code=s.code, stop_time_s=s.time_s, stop_step=s.step, stop_position_m=None if s.position is None else " ".join(f"{v:.4g}" for v in s.position), stop_details=s.details)
        rows.append(row)
    return rows


def counts(rows):
    """Runs per class, in :data:`CLASSES` order."""
    return {name: sum(r["class"] == name for r in rows) for name in CLASSES}


def run_time(row):
    """A classified run's time [s]: its ``wall_s``, else the worker's ``elapsed_s`` (None if neither)."""
    wall = finite_number(row.get("wall_s"))
    return wall if wall is not None else finite_number(row.get("elapsed_s"))


def shown_rows(rows):
    """The classified rows as the tables show them: ``varied``, ``class``, ``error``, ``steps``,
    ``run_time`` (text, "—" where missing) and ``reason``."""
    def text(value, form):
        return "—" if value is None else format(value, form)

    return [{"varied": r["varied"], "class": r["class"], "reason": r["reason"], "error": text(finite_number(r.get("error")), ".4f"),
             "steps": r.get("steps") or "—", "run_time": text(run_time(r), ".1f")} for r in rows]


def write_tables(sweep, rows, out):
    """Write ``stability.csv`` and ``stability.md`` (counts, then one line per run) to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lead = ["key", "varied", "class", "reason"]
    settings = list(sweep.fixed) + [n for n in sweep.swept if n not in sweep.fixed]
    numbers = ["error", "wall_s", "elapsed_s", "steps", "particles"]
    extra = sorted({k for r in rows for k in r if k.startswith("check.")})
    stop = ["stop_code", "stop_time_s", "stop_step", "stop_position_m", "stop_details"]
    with (out / CSV_FILE).open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=lead + settings + numbers + extra + stop, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    tally = counts(rows)
    lines = [f"# Stability matrix: {sweep.name} ({sweep.case})", "", sweep.description, "",
             "| class | runs |", "| --- | --- |", *[f"| {name} | {tally[name]} |" for name in CLASSES], "",
             "| varied (about the base) | class | error | steps | run time [s] | why |", "| --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {r['varied']} | {r['class']} | {r['error']} | {r['steps']} | {r['run_time']} | {r['reason']} |" for r in shown_rows(rows)]
    (out / MD_FILE).write_text("\n".join(lines) + "\n")


def plot_classes(sweep, rows, path):
    """Picture of the parameter space coloured by class: one panel per varied setting.

    Each panel holds the runs that differ from the base only in that setting, the base runs in
    every panel: x is the setting's value, y the case's error (log scale, the tolerance dashed);
    stopped runs and runs with no error sit on a band at the top, stopped ones labelled with
    their cause. The study's ``group`` setting (e.g. the wall condition), crossed with the
    others, is told apart by the marker.

    Parameters
    ----------
    sweep : pelton_app.study.Sweep
        The study.
    rows : list of dict
        Rows of :func:`classify_study`.
    path : path-like
        PNG file to write.
    """
    from reports.charts import stability_chart

    group = sweep.group
    factors = [n for n in sweep.swept if n != group] or list(sweep.swept)
    value = lambda row, name: str(row.get(name) if row.get(name) is not None else _default(sweep.case, name))
    base = {n: str(sweep.fixed[n]) if n in sweep.fixed else str(_default(sweep.case, n)) for n in factors}
    panels, shared = {n: [] for n in factors}, []
    for r in rows:
        changed = [n for n in factors if value(r, n) != base[n]]
        (panels[changed[0]] if changed else shared).append(r)
    names = [n for n in factors if panels[n]] or factors[:1]
    groups = sorted({value(r, group) for r in rows}) if group else []
    drawn = []
    for name in names:
        points = panels[name] + shared
        labels = sorted({value(r, name) for r in points}, key=_sort_key)
        drawn.append({"title": name, "labels": labels, "points": [
            {"at": labels.index(value(r, name)), "group": groups.index(value(r, group)) if group else None, "error": finite_number(r.get("error")),
             "class": r["class"], "stop": r.get("stop_code", "") if r["class"] == STOPPED else None} for r in points]})
    limit = tolerance(sweep.case).error
    limit = None if callable(limit) else limit  # a tolerance that depends on the operating point is not drawn
    title = (f"{sweep.name}: {sweep.case}, {len(rows)} runs, one setting at a time about the base"
             + (" (dashed: tolerance)" if limit is not None else " (tolerance by operating point)"))
    stability_chart(drawn, groups, group, COLOURS, counts(rows), limit, title, path, stopped=STOPPED)


def _default(case, name):
    """The default of a case option that a run does not set (``physics.*``: the case's scheme)."""
    import inspect

    from pelton_app.cases import CASES

    from pelton_app.cases import tank

    parameter = inspect.signature(CASES[case].run).parameters.get(name.split(".")[0])
    if "." in name or parameter is None or parameter.default is inspect.Parameter.empty:
        return "default"
    if parameter.default is None and tank.PHYSICS_OWN_KEYS.get(name) == name:  # an option that defaults to Physics' own setting
        return tank.physics_default(name)
    return parameter.default


def _sort_key(label):
    """Numbers in numeric order, then text."""
    try:
        return (0, float(label), "")
    except ValueError:
        return (1, 0.0, label)


def write_outputs(sweep, out):
    """Classify the stored runs of ``sweep`` in ``out`` and write the CSV, Markdown, PNG and HTML report.

    Returns
    -------
    list of dict
        The rows (:func:`classify_study`).
    """
    from reports.html import write_stability_report

    rows = classify_study(sweep, out)
    write_tables(sweep, rows, out)
    plot_classes(sweep, rows, Path(out) / PNG_FILE)
    total = sum(run_time(r) or 0.0 for r in rows)
    write_stability_report(sweep.name, sweep.case, sweep.description, counts(rows), shown_rows(rows), total, Path(out) / PNG_FILE, Path(out) / HTML_FILE)
    return rows
