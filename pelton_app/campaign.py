"""Campaigns: a list of verification runs of any cases, run in one process, every result kept.

A campaign file (TOML) lists runs, each a case with its settings::

    [campaign]
    name = "buckets-3d"                # names the runs in the results lines
    description = "..."                # optional
    walls = "adami"                    # any other key: a setting of every run that does not set it

    [[run]]
    case = "bucket-static"             # a case of pelton_app.cases.CASES
    dim = 3                            # settings: the keyword arguments of the case's run
    symmetry_plane = true              # (dp, dim, alpha, t_end, symmetry_plane, physics.* ...)
    physics.wall_suction = "pair_floored"
    [run.sweep]                        # optional: lists of values, as a sweep file's [sweep]
    dp = [0.002, 0.0015, 0.001]        # (their product, [run.sweep.zip], [[run.sweep]] blocks)

    [[run]]
    case = "runner"
    dim = 3
    dp = 0.00185

Settings, ``physics.*`` overrides, sweeps and run keys are those of sweep files
(:func:`pelton_app.study.expand_runs`), so a run has the same key in a study and in a campaign.

Each finished run's ``pelton verify --json`` line, with the run's ``key``, the ``campaign`` name,
its ``options`` (the settings besides dp and dim), ``device_name`` and the code's ``commit``
(:func:`code_commit`), is appended to ``RESULTS/<case>-<dim>d.jsonl`` the moment the run ends,
also while others still step beside it on a GPU (:func:`pelton_app.study.execute_plans`); a run
that fails is a line with its cause under ``failed``. The results files are the store: a rerun
skips every run whose key a line of its results file holds (in ``RESULTS`` or in the further
directories given to resume from), so a campaign cut short, by Ctrl-C or by the end of a GPU
slot, loses only the runs in flight, and one campaign can be carried on over several calls on a
machine that keeps nothing between them.

A campaign needs neither Dask nor a cluster: it runs in this process, on one device, the runs of
all its cases stepping together on a GPU, each on its own CUDA stream
(:func:`pelton_app.cases.case.run_plans`), as many at once as fit the device's memory.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from pelton_app.study import COMMIT_VARIABLE, UNKNOWN_COMMIT, ResultStore, Run, RunCounts, StudyInputError, code_commit, expand_runs, flatten, read_toml, unflatten  # noqa: F401 (the commit's names, for callers)
from pelton_app.warp_start import device_name

CAMPAIGN_KEYS = ("name", "description")
"""Keys of ``[campaign]`` that describe the campaign; its other keys are settings of every run."""
RUN_KEYS = ("case", "sweep")
"""Keys of a ``[[run]]`` table that are not settings."""
DEFAULT_RESULTS = Path("docs") / "results"
"""Results directory of a campaign unless one is given (the repository's measurement history)."""


@dataclass(frozen=True)
class CampaignRun:
    """One run of a campaign.

    Parameters
    ----------
    case : str
        Case name.
    run : pelton_app.study.Run
        Its key and flat settings.
    dim : int
        Its space dimension: the ``dim`` setting, else the case's default.
    where : str
        Where the file lists it (``run[2]``), for messages.
    """

    case: str
    run: Run
    dim: int
    where: str = ""

    @property
    def key(self):
        """The run's key (:func:`pelton_app.study.run_key`)."""
        return self.run.key

    @property
    def results_name(self):
        """File name of its results file: ``<case>-<dim>d.jsonl``."""
        return f"{self.case}-{self.dim}d.jsonl"

    def label(self):
        """One line: case, dimension, dp and the other settings."""
        ordered = sorted(self.run.settings.items(), key=lambda item: item[0] != "dp")
        settings = " ".join(f"{k}={v}" for k, v in ordered if k != "dim")
        return f"{self.case} {self.dim}D" + (f" {settings}" if settings else "")


@dataclass
class Campaign:
    """A validated campaign file.

    Parameters
    ----------
    name : str
        Campaign name, written into every results line.
    description : str
        Free text.
    runs : list of CampaignRun
        The runs, without duplicates, in file order.
    """

    name: str
    description: str = ""
    runs: list = field(default_factory=list)


@dataclass
class Summary(RunCounts):
    """What a call of :func:`run_campaign` did (:class:`pelton_app.study.RunCounts`: runs already
    in a results file count as skipped) and where its results are.

    Parameters
    ----------
    results : pathlib.Path
        Results directory.
    checked : int
        Runs prepared and estimated but not run (a dry run).
    """

    results: Path = DEFAULT_RESULTS
    checked: int = 0

    def line(self):
        """One line: the counts and where the results are."""
        notes = [f"{self.checked} checked and not run (dry run)"] if self.checked else []
        return f"{self.counts(*notes)}; results in {self.results}"


def parse_campaign(data, source="campaign file"):
    """Validate a parsed campaign file and expand its runs.

    Parameters
    ----------
    data : dict
        The file's tables (as :func:`tomllib.loads` returns them).
    source : str, optional
        Name of the file, for the messages.

    Returns
    -------
    Campaign

    Raises
    ------
    StudyInputError
        For a missing or unknown table or key, an unknown case, a dimension the case does not
        have, a setting it does not take or a bad sweep block; the message names the run and the
        key.
    """
    from pelton_app.cases import CASES

    unknown = set(data) - {"campaign", "run"}
    if unknown:
        raise StudyInputError(f"{source}: unknown table {sorted(unknown)[0]!r}: use [campaign] and [[run]]")
    head = data.get("campaign", {})
    if not isinstance(head, dict):
        raise StudyInputError(f"{source}: campaign must be a table")
    name = head.get("name", Path(source).stem)
    if not isinstance(name, str) or not name or not all(c.isalnum() or c in "-_." for c in name):
        raise StudyInputError(f"{source}: campaign.name {name!r} must be a non-empty string of letters, digits, '-', '_' and '.'")
    shared = flatten({k: v for k, v in head.items() if k not in CAMPAIGN_KEYS})
    entries = data.get("run")
    if not isinstance(entries, list) or not entries or not all(isinstance(e, dict) for e in entries):
        raise StudyInputError(f"{source}: no runs: list them as [[run]] tables, each with its case")
    runs, seen = [], set()
    for i, entry in enumerate(entries):
        where = f"run[{i}]"
        case = entry.get("case")
        if not isinstance(case, str) or case not in CASES:
            raise StudyInputError(f"{source}: {where}.case = {case!r}: known cases are {', '.join(CASES)}")
        fixed = {**shared, **flatten({k: v for k, v in entry.items() if k not in RUN_KEYS})}
        try:
            _, expanded = expand_runs(case, fixed, entry.get("sweep"), f"{where}.sweep")
        except StudyInputError as exc:
            raise StudyInputError(f"{source}: {where} ({case}): {exc}") from None
        dims = CASES[case].DIMS
        for run in expanded:
            dim = run.settings.get("dim", dims[0])
            if isinstance(dim, bool) or dim not in dims:
                raise StudyInputError(f"{source}: {where} ({case}): dim = {dim!r}: the case has {' and '.join(map(str, dims))}")
            if run.key not in seen:
                seen.add(run.key)
                runs.append(CampaignRun(case, run, int(dim), where))
    return Campaign(name, str(head.get("description", "")), runs)


def load_campaign(path):
    """Read and validate the campaign file at ``path`` (see :func:`parse_campaign`).

    Raises
    ------
    StudyInputError
        If the file is missing, not TOML, or not a valid campaign.
    """
    return parse_campaign(read_toml(path, "campaign file"), Path(path).name)


def stored(campaign, directories):
    """The results lines of the campaign's runs found in ``directories``, by run key.

    Each run is looked for in its own results file (:attr:`CampaignRun.results_name`) of each
    directory, a later directory's line winning; lines without a key (written by hand or by other
    tools) and a line cut off by a kill are passed over.
    """
    found = {}
    for directory in directories:
        files = {}
        for run in campaign.runs:
            if run.results_name not in files:
                files[run.results_name] = ResultStore(directory, run.results_name).load()
            if run.key in files[run.results_name]:
                found[run.key] = files[run.results_name][run.key]
    return found


def pending_runs(campaign, directories, retry_failed=False):
    """The campaign's runs without a results line in ``directories`` (and, with
    ``retry_failed``, those whose line records a failure)."""
    done = stored(campaign, directories)
    return [r for r in campaign.runs if r.key not in done or (retry_failed and "failed" in done[r.key])]


def results_line(campaign, run, record, device, commit, hardware):
    """The results line of a finished run.

    Parameters
    ----------
    campaign : Campaign
        Its campaign.
    run : CampaignRun
        The run.
    record : dict
        Its record (:func:`pelton_app.study.execute_plans`).
    device : str
        The Warp device it ran on (a failed run has no result to name it).
    commit, hardware : str
        The code's commit (:func:`code_commit`) and the device's name (:func:`pelton_app.warp_start.device_name`).

    Returns
    -------
    dict
        A finished run: its ``pelton verify --json`` object (``case, metric, error, ...``, the
        extras), then ``key``, ``campaign``, ``options`` (the settings besides dp and dim,
        nested), ``device_name``, ``commit``, ``elapsed_s`` and ``finished_at`` (UTC); ``dp`` and
        ``dim`` are added where the case's extras lack them. A failed run: ``case``, ``dim``,
        ``dp`` (None for the case's default), ``failed`` (``"ExceptionType: message"``), then the
        same keys and ``device``.
    """
    settings = run.run.settings
    options = unflatten({k: v for k, v in settings.items() if k not in ("dp", "dim")})
    tail = {"key": run.key, "campaign": campaign.name, "options": options, "device_name": hardware, "commit": commit,
            "elapsed_s": record.get("elapsed_s"), "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    if record["status"] == "ok":
        line = dict(record["result"])
        line.setdefault("dim", run.dim)
        line.setdefault("dp", settings.get("dp"))
        return {**line, **tail}
    return {"case": run.case, "dim": run.dim, "dp": settings.get("dp"), "failed": record["cause"], "device": device, **tail}


def estimate_plan(plan, device):
    """The estimates of a plan's prepared runs on ``device`` (:func:`pelton_app.cost.estimate`);
    None for a run whose estimate cannot be made (it will fail with its own cause). Each is
    kept as its run's ``estimate``, which sizes the runs stepping together on a GPU
    (:func:`pelton_app.cases.case.default_concurrency`)."""
    from pelton_app import cost

    estimates = []
    for prepared in plan.prepared:
        try:
            prepared.estimate = cost.estimate(prepared, device)
        except Exception:  # the run itself will report what is wrong with it
            prepared.estimate = None
        estimates.append(prepared.estimate)
    return estimates


def run_campaign(campaign, results, device="cpu", resume_from=(), limit=None, retry_failed=False, concurrent=None, on_record=None,
                 on_estimate=None, dry_run=False):
    """Run the campaign's missing runs in this process, appending each result as it finishes.

    Parameters
    ----------
    campaign : Campaign
        The campaign.
    results : path-like
        Results directory: ``<case>-<dim>d.jsonl`` files, appended to (created on the first
        write); its lines are also what a rerun skips.
    device : str, optional
        Warp device of every run.
    resume_from : sequence of path-like, optional
        Further results directories whose lines count as finished runs (the repository's
        ``docs/results`` when ``results`` is a fresh folder on a GPU machine).
    limit : int or None, optional
        Run at most this many of the missing runs (the rest wait for a later call).
    retry_failed : bool, optional
        Run the runs whose stored line records a failure again.
    concurrent : int or None, optional
        Runs stepping together (:func:`pelton_app.cases.case.default_concurrency` if None:
        one at a time on the CPU, as many as fit the GPU's memory, at most 8, on CUDA).
    on_record : callable, optional
        ``on_record(run, line, path, done, todo)`` after each results line is written.
    on_estimate : callable, optional
        ``on_estimate(pairs)`` before the runs start, with ``(run, estimates)`` per run to run:
        its :func:`estimate_plan` (one estimate per prepared run, several for the runner's sweep).
    dry_run : bool, optional
        Prepare the runs and hand on their estimates on ``device``, but run nothing (the scenes
        are built on the CPU, so a GPU campaign can be checked on a machine without one).

    Returns
    -------
    Summary

    Raises
    ------
    StudyInputError
        If the device is not there or a run's set-up refuses its settings (a value out of
        range, a file that is not there): nothing has been run then. Other failures of a run
        are its results line.
    KeyboardInterrupt
        On Ctrl-C: the lines of the runs finished before it are written whole.
    """
    from pelton_app.cases.result import VerifyInputError
    from pelton_app.study import execute_plans, plan_runs

    from pelton_app.cases import tank

    results = Path(results)
    pending = pending_runs(campaign, [*resume_from, results], retry_failed)
    summary = Summary(total=len(campaign.runs), skipped=len(campaign.runs) - len(pending), results=results)
    if limit is not None:
        summary.not_run = max(len(pending) - limit, 0)
        pending = pending[:limit]
    if not pending:
        return summary
    if not dry_run:
        try:
            device = tank.check_device(device)
        except VerifyInputError as exc:
            raise StudyInputError(str(exc)) from None
    plans = plan_runs([(r.case, r.run.options()) for r in pending], "cpu" if dry_run else device)
    for run, plan in zip(pending, plans):
        if isinstance(plan, VerifyInputError):
            raise StudyInputError(f"{run.where} ({run.label()}): {plan}")
    if on_estimate is not None:
        on_estimate([(run, None if isinstance(plan, Exception) else estimate_plan(plan, device)) for run, plan in zip(pending, plans)])
    if dry_run:
        summary.checked = len(pending)
        return summary
    commit, hardware, done = code_commit(), device_name(device), [0]

    def keep(k, record):
        run = pending[k]
        line = results_line(campaign, run, record, device, commit, hardware)
        store = ResultStore(results, run.results_name)
        store.append(line)
        done[0] += 1
        summary.ok += record["status"] == "ok"
        summary.failed += record["status"] != "ok"
        if on_record is not None:
            on_record(run, line, store.path, done[0], len(pending))

    execute_plans(plans, device, concurrent, on_record=keep)
    return summary


def main(argv=None):
    """``python3 -m pelton_app.campaign FILE.toml [OPTIONS]``: ``pelton campaign`` alone.

    The full command line imports every command's dependencies (the design command's water
    properties among them); this entry point imports only what the runs need (NumPy, SciPy,
    Warp, typer and the geometry packages of the bucket cases), for a GPU machine that lacks the
    rest (docs/campaigns.md).
    """
    import typer

    from pelton_app.commands.campaign import campaign as command

    app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    app.command()(command)
    app(args=argv, prog_name="python3 -m pelton_app.campaign")


if __name__ == "__main__":  # pragma: no cover
    main()
