"""Parameter studies: a sweep file, its runs on Dask, a resumable results store and a table.

A sweep file (TOML) names a verification case, its fixed settings and the parameters to vary::

    [study]
    name = "smoke"                    # names the output directory
    case = "hydrostatic"              # a case of pelton_app.cases.CASES
    description = "..."               # optional
    group = "walls"                   # optional: the parameter that colours the plot
    t_end = 0.05                      # any other key is a setting of every run that does not
    physics.shepard_every = 0         # sweep it; physics.* override the case's Physics settings
                                      # (pelton_app.cases.tank.physics_overrides)

    [sweep]                           # lists of values; their cartesian product is run
    walls = ["adami", "dbc"]
    alpha = [0.05, 0.1]
    [sweep.zip]                       # optional: lists of equal length varied together,
    dp = [0.04, 0.02]                 # one axis of the product
    t_end = [0.05, 0.025]

``[[sweep]]`` (an array of tables) gives several such blocks; the study runs the union of their
runs (a run listed twice is run once), so a one-parameter-at-a-time sweep about the settings of
``[study]`` is one block per parameter. Settings are the keyword
arguments of the case's ``run`` (``dp``, ``walls``, ``dim``, ``alpha``, ``t_end``, ``physics``
...); nested tables are written with dotted keys and named so in the table (``physics.dbc_steps``).

Each run is keyed by a stable hash of its case and settings (:func:`run_key`). The client writes
each finished run as one JSON line to ``runs.jsonl`` in the output directory the moment its
result arrives, so a study stopped at any point loses only the runs in flight; a rerun skips the
runs already stored. A run that fails (a health check, bad input, a crashed worker) is stored
with its cause and the study goes on. Once the runs are done the store is written out as
``results.csv`` and ``error_vs_wall.png`` (error against run time).

Runs are submitted with optional Dask worker ``resources`` (e.g. ``{"GPU": 1}``), so that a
cluster whose workers each declare and pin one GPU runs one task per GPU at a time. On CUDA a task
is a batch of runs that step together in its process, each on its own CUDA stream
(:func:`execute_batch`): small scenes fill a GPU that way, where several processes on one GPU
only time-slice it.
:func:`gpu_cluster` starts such a cluster on this host: one worker process per GPU (or several,
if asked), each pinned to its device by ``CUDA_VISIBLE_DEVICES`` (so the run inside sees it as
``cuda:0``) and declaring the resource ``{"GPU": 1}``; :func:`gpu_resources` tells whether a
cluster's workers declare GPUs, so that runs on a scheduler's GPU workers are placed by resource
too. The results store is the same whatever the cluster: the device is not part of a run's key.
"""

import csv
import hashlib
import inspect
import itertools
import json
import math
import os
import socket
import subprocess
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

RESULTS_FILE = "runs.jsonl"
"""Name of the results store in a study's output directory (one JSON line per finished run)."""
TABLE_FILE = "results.csv"
"""Name of the results table."""
PLOT_FILE = "error_vs_wall.png"
"""Name of the error-against-run-time plot."""
STUDY_KEYS = ("name", "case", "description", "group")
"""Keys of ``[study]`` that describe the study; its other keys are fixed settings."""
REFUSED_SETTINGS = {"device": "pass the device to pelton study --device"}
"""Case arguments a sweep file may not set, with the reason."""
GPU_RESOURCE = "GPU"
"""Name of the Dask worker resource of one GPU."""
COMMIT_VARIABLE = "PELTON_COMMIT"
"""Environment variable that names the code's commit where no git checkout can tell it (a copy
of the tree without ``.git`` on a GPU machine)."""
UNKNOWN_COMMIT = "unknown"
"""The commit of code outside a git checkout, with :data:`COMMIT_VARIABLE` unset."""


def code_commit(root=None):
    """The commit of the code that runs: :data:`COMMIT_VARIABLE` if set, else the short hash of
    the git checkout holding the package, else :data:`UNKNOWN_COMMIT`.

    Parameters
    ----------
    root : path-like, optional
        Directory of the code; the one above this package (the repository root of a checkout)
        if None.

    Notes
    -----
    The hash is taken only where ``root`` is the top of its checkout, so a copy of the tree
    inside some other repository does not borrow that repository's commit.
    """
    given = os.environ.get(COMMIT_VARIABLE, "").strip()
    if given:
        return given
    root = Path(__file__).resolve().parent.parent if root is None else Path(root).resolve()
    try:
        answer = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel", "--short", "HEAD"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return UNKNOWN_COMMIT
    lines = answer.stdout.split()
    if answer.returncode != 0 or len(lines) != 2 or Path(lines[0]).resolve() != root:
        return UNKNOWN_COMMIT
    return lines[1]


PIN_VARIABLE = "CUDA_VISIBLE_DEVICES"
"""Environment variable that pins a worker process to its GPU (read by the CUDA driver at start)."""
TABLE_COLUMNS = ("key", "status", "error", "wall_s", "elapsed_s", "particles", "steps", "device")
"""Leading columns of the results table; the settings follow, then scalar extras, then the cause."""


class StudyInputError(ValueError):
    """A sweep file or study option that cannot be run; the message names the bad key."""


@dataclass(frozen=True)
class Run:
    """One run of a study.

    Parameters
    ----------
    key : str
        Stable hash of the case and settings (:func:`run_key`).
    settings : dict
        Flat settings, dotted name -> value (``{"dp": 0.02, "physics.dbc_steps": 50}``).
    """

    key: str
    settings: dict

    def options(self):
        """The settings as keyword arguments of the case's ``run`` (dotted names nested)."""
        return unflatten(self.settings)


@dataclass
class Sweep:
    """A validated sweep file.

    Parameters
    ----------
    name : str
        Study name (the default output directory).
    case : str
        Verification case run by every run.
    description : str
        Free text.
    group : str or None
        Setting whose values colour the plot; None takes the first swept one.
    fixed : dict
        Flat settings of ``[study]``: those of every run that does not sweep them.
    swept : list of str
        Names of the settings that vary, in file order.
    runs : list of Run
        The runs, without duplicates, in sweep order.
    """

    name: str
    case: str
    description: str = ""
    group: str | None = None
    fixed: dict = field(default_factory=dict)
    swept: list = field(default_factory=list)
    runs: list = field(default_factory=list)


@dataclass
class RunCounts:
    """What a call that runs the missing runs of a list did: the counts a study and a campaign share.

    Parameters
    ----------
    total : int
        Runs in the list.
    ok, failed : int
        Runs of this call that finished, and that failed.
    skipped : int
        Runs already stored, not run again.
    not_run : int
        Runs left for a later call (by ``limit``).
    """

    total: int
    ok: int = 0
    failed: int = 0
    skipped: int = 0
    not_run: int = 0

    def counts(self, *notes: str) -> str:
        """The counts in words, with ``notes`` (e.g. a dry run's) before the runs left for later."""
        text = f"{self.ok} ok, {self.failed} failed, {self.skipped} skipped of {self.total} runs"
        for note in notes:
            text += f", {note}"
        if self.not_run:
            text += f", {self.not_run} not run (limit)"
        return text


@dataclass
class Summary(RunCounts):
    """What a call of :func:`run_study` did (:class:`RunCounts`) and where its table is.

    Parameters
    ----------
    out : pathlib.Path
        Output directory.
    """

    out: Path = Path(".")

    def line(self):
        """One line: the counts and where the table is."""
        return f"{self.counts()}; table {self.out / TABLE_FILE}"


def flatten(table, prefix=""):
    """Nested tables as one dict with dotted keys.

    >>> flatten({"dp": 0.02, "physics": {"dbc_steps": 50}})
    {'dp': 0.02, 'physics.dbc_steps': 50}
    """
    flat = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def unflatten(flat):
    """Dotted keys as nested dicts; the inverse of :func:`flatten`.

    >>> unflatten({"dp": 0.02, "physics.dbc_steps": 50})
    {'dp': 0.02, 'physics': {'dbc_steps': 50}}
    """
    nested = {}
    for name, value in flat.items():
        *parents, leaf = name.split(".")
        node = nested
        for parent in parents:
            node = node.setdefault(parent, {})
        node[leaf] = value
    return nested


def run_key(case, settings):
    """Stable key of a run: the first 16 hex digits of the SHA-256 of its case and settings.

    Integers and floats of equal value give the same key (``dp = 1`` and ``dp = 1.0``), and the
    order of the settings does not matter.

    >>> run_key("hydrostatic", {"dp": 0.02, "walls": "dbc"}) == run_key("hydrostatic", {"walls": "dbc", "dp": 0.02})
    True
    """

    def canonical(value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return value
        return float(value)

    text = json.dumps({"case": case, "settings": {k: canonical(v) for k, v in settings.items()}}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _block_runs(block, where):
    """The flat settings of one ``[sweep]`` block: the product of its axes."""
    if not isinstance(block, dict) or not block:
        raise StudyInputError(f"{where} must be a table of parameter lists")
    axes = []
    zipped = block.get("zip", {})
    if not isinstance(zipped, dict):
        raise StudyInputError(f"{where}.zip must be a table of parameter lists")
    for name, values in flatten({k: v for k, v in block.items() if k != "zip"}).items():
        axes.append([{name: v} for v in _values(values, f"{where}.{name}")])
    if zipped:
        columns = {name: _values(values, f"{where}.zip.{name}") for name, values in flatten(zipped).items()}
        lengths = {len(v) for v in columns.values()}
        if len(lengths) > 1:
            sizes = ", ".join(f"{name} {len(v)}" for name, v in columns.items())
            raise StudyInputError(f"{where}.zip lists must have equal lengths (got {sizes})")
        axes.append([dict(zip(columns, row)) for row in zip(*columns.values())])
    if not axes:
        raise StudyInputError(f"{where} must list at least one parameter")
    names = [name for axis in axes for name in axis[0]]
    clash = {name for name in names if names.count(name) > 1}
    if clash:
        raise StudyInputError(f"{where}: {', '.join(sorted(clash))} is swept twice")
    return [dict(item for part in combo for item in part.items()) for combo in itertools.product(*axes)]


def _values(values, where):
    """A swept parameter's values: a non-empty list."""
    if not isinstance(values, list) or not values:
        raise StudyInputError(f"{where} must be a non-empty list of values (got {values!r})")
    return values


def _check_settings(module, case, settings):
    """Refuse settings the case's ``run`` does not take (where ``run`` passes ``**options`` on to
    ``prepare``, those ``prepare`` does not take); check physics overrides where it takes them."""
    from pelton_app.cases import refinement, tank
    from pelton_app.cases.result import VerifyInputError

    parameters = dict(inspect.signature(module.run).parameters)
    open_ended = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())
    if open_ended and hasattr(module, "prepare"):  # run(**options) hands them on to prepare
        taken = inspect.signature(module.prepare).parameters
        if not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in taken.values()):
            parameters = {**{n: p for n, p in parameters.items() if p.kind is not inspect.Parameter.VAR_KEYWORD}, **taken}
            open_ended = False
    for name in settings:
        top = name.split(".")[0]
        if top in REFUSED_SETTINGS:
            raise StudyInputError(f"setting {name!r} is not allowed in a sweep file: {REFUSED_SETTINGS[top]}")
        if top not in parameters and not open_ended and top != refinement.KEY:  # every case takes a refinement zone
            known = ", ".join(n for n in parameters if n not in REFUSED_SETTINGS)
            raise StudyInputError(f"unknown setting {name!r} for case {case!r}: it takes {known}")
    physics = unflatten(settings).get("physics")
    if physics is not None:
        try:
            tank.physics_overrides(physics)
        except VerifyInputError as exc:
            raise StudyInputError(str(exc)) from None


def parse_sweep(data, source="sweep file"):
    """Validate a parsed sweep file and expand its runs.

    Parameters
    ----------
    data : dict
        The file's tables (as :func:`tomllib.loads` returns them).
    source : str, optional
        Name of the file, for the messages.

    Returns
    -------
    Sweep

    Raises
    ------
    StudyInputError
        For a missing or unknown table or key, an unknown case or setting, a value that is not a
        list where a list is needed, or zipped lists of unequal length; the message names the key.
    """
    from pelton_app.cases import CASES

    unknown = set(data) - {"study", "sweep"}
    if unknown:
        raise StudyInputError(f"{source}: unknown table {sorted(unknown)[0]!r}: use [study] and [sweep]")
    study = data.get("study")
    if not isinstance(study, dict):
        raise StudyInputError(f"{source}: missing [study] table")
    for key in ("name", "case"):
        if not isinstance(study.get(key), str) or not study[key]:
            raise StudyInputError(f"{source}: study.{key} must be given as a non-empty string")
    name, case = study["name"], study["case"]
    if not all(c.isalnum() or c in "-_." for c in name):
        raise StudyInputError(f"{source}: study.name {name!r} may contain only letters, digits, '-', '_' and '.'")
    if case not in CASES:
        raise StudyInputError(f"{source}: unknown case study.case = {case!r}: known cases are {', '.join(CASES)}")
    fixed = flatten({k: v for k, v in study.items() if k not in STUDY_KEYS})
    blocks = data.get("sweep")
    if blocks is None:
        raise StudyInputError(f"{source}: missing [sweep] table (lists of the values to run)")
    swept, runs = expand_runs(case, fixed, blocks, "sweep")
    group = study.get("group")
    if group is not None and group not in swept:
        raise StudyInputError(f"{source}: study.group = {group!r} is not a swept setting (swept: {', '.join(swept)})")
    return Sweep(name, case, str(study.get("description", "")), group, fixed, swept, runs)


def expand_runs(case, fixed, blocks, where="sweep"):
    """The checked runs of one case: its fixed settings under each run of the sweep blocks.

    The one expansion of settings that sweep files (:func:`parse_sweep`) and campaign files
    (:mod:`pelton_app.campaign`) share, so that a run has the same settings and key in both.

    Parameters
    ----------
    case : str
        A case of :data:`pelton_app.cases.CASES`.
    fixed : dict
        Flat settings of every run (dotted names) that a block does not vary.
    blocks : dict, list of dict or None
        A ``[sweep]`` table or an array of them (lists of values, ``zip`` lists: module
        docstring); None is the one run of ``fixed``.
    where : str, optional
        Name of the blocks in the messages (``sweep``, ``run[2].sweep``).

    Returns
    -------
    swept : list of str
        The varied settings, in file order.
    runs : list of Run
        The runs, without duplicates, in block order.

    Raises
    ------
    StudyInputError
        For a malformed block, a setting the case does not take or a bad physics override.
    """
    from pelton_app.cases import CASES

    if blocks is None:
        varied_runs, labels = [{}], [where]
    else:
        blocks = blocks if isinstance(blocks, list) else [blocks]
        labels = [where] if len(blocks) == 1 else [f"{where}[{i}]" for i in range(len(blocks))]
        varied_runs = [varied for block, label in zip(blocks, labels) for varied in _block_runs(block, label)]
    swept, runs, seen = [], [], set()
    for varied in varied_runs:
        swept += [n for n in varied if n not in swept]
        settings = {**fixed, **varied}
        key = run_key(case, settings)
        if key not in seen:
            seen.add(key)
            runs.append(Run(key, settings))
    for run in runs:
        _check_settings(CASES[case], case, run.settings)
    return swept, runs


def read_toml(path, what: str) -> dict:
    """The table of the TOML file at ``path``; a missing or unreadable file, or one that is not
    TOML, is a :class:`StudyInputError` naming it as ``what`` (e.g. "sweep file")."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise StudyInputError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyInputError(f"{path.name} is not valid TOML: {exc}") from None


def load_sweep(path):
    """Read and validate the sweep file at ``path`` (see :func:`parse_sweep`).

    Raises
    ------
    StudyInputError
        If the file is missing, not TOML, or not a valid sweep.
    """
    return parse_sweep(read_toml(path, "sweep file"), Path(path).name)


class ResultStore:
    """The JSON-lines store of a study's finished runs.

    Parameters
    ----------
    out : path-like
        Output directory of the study (created on the first write).
    name : str, optional
        File name of the store in ``out``; :data:`RESULTS_FILE` unless given (a campaign's
        results file of one case, :mod:`pelton_app.campaign`).
    """

    def __init__(self, out, name=RESULTS_FILE):
        self.path = Path(out) / name

    def load(self):
        """Stored records by run key; a later line for the same key wins.

        A line that does not parse (the end of a write cut off by a kill) is ignored.
        """
        records = {}
        if not self.path.exists():
            return records
        for line in self.path.read_text().splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(record, dict) and "key" in record:
                records[record["key"]] = record
        return records

    def append(self, record):
        """Write one record as a JSON line and push it to disk before returning.

        A Ctrl-C (or a SIGTERM with a Python handler) that arrives during the write takes
        effect once the line is whole (:class:`interrupts_deferred`), so a store stopped that
        way holds no cut line.
        """
        line = json.dumps(record, allow_nan=True) + "\n"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with interrupts_deferred(), self.path.open("a") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())


class interrupts_deferred:
    """Context manager that holds SIGINT (Ctrl-C) and SIGTERM back until the block is done, then
    hands the first that came to the handler it would have met (Python's for SIGINT raises
    :class:`KeyboardInterrupt`). Only signals with a Python handler are held (SIGTERM's default
    ends the process at once, as before); outside the main thread, where Python takes no signal
    handler, it does nothing."""

    def __enter__(self):
        import signal
        import threading

        self.caught, self.previous = [], {}
        if threading.current_thread() is threading.main_thread():
            for number in (signal.SIGINT, signal.SIGTERM):
                handler = signal.getsignal(number)
                if callable(handler):
                    self.previous[number] = signal.signal(number, lambda n, frame: self.caught.append(n))
        return self

    def __exit__(self, *exc):
        import signal

        for number, handler in self.previous.items():
            signal.signal(number, handler)
        if self.caught and exc[0] is None:
            self.previous[self.caught[0]](self.caught[0], None)
        return False


def execute_run(case, options, device):
    """Run one case with ``options`` on ``device``; the task a Dask worker executes
    (:func:`execute_batch` of one run).

    Parameters
    ----------
    case : str
        Case name.
    options : dict
        Keyword arguments of the case's ``run``.
    device : str
        Warp device.

    Returns
    -------
    dict
        ``status`` (``"ok"`` or ``"failed"``), ``result`` (the case's ``VerifyResult.to_dict()``)
        or ``cause`` (``"ExceptionType: message"``), ``elapsed_s`` (set-up and run) [s],
        ``worker`` (host:pid) and, on a worker pinned to a GPU, ``gpu`` (its
        ``CUDA_VISIBLE_DEVICES``). Exceptions of the run are caught and returned as a failure.
    """
    return execute_batch(case, [options], device)[0]


def execute_batch(case, options, device, concurrent=None, on_record=None):
    """Run several runs of one case in this process, stepping together on ``device``; the task a
    Dask worker executes for a batch of a study on a GPU.

    Each run is its case's plan (:func:`pelton_app.cases.case.case_plan`: the runner's is its
    sweep of φ), and the runs of all of them step together, each on its own CUDA stream
    (:func:`execute_plans`), so that small scenes fill the GPU: one process a GPU, since
    processes only time-slice it.

    Parameters
    ----------
    case : str
        Case name.
    options : list of dict
        Keyword arguments of the case's ``run``, one dict per run.
    device : str
        Warp device.
    concurrent : int, optional
        Runs stepping at once; as many as fit the device's free memory if None
        (:func:`pelton_app.cases.case.default_concurrency`).
    on_record : callable, optional
        ``on_record(k, record)`` the moment run ``k`` is over (:func:`execute_plans`).

    Returns
    -------
    list of dict
        One record per run, in the order of ``options``, as :func:`execute_run` returns it;
        ``elapsed_s`` is the time from the start of the batch (set-up included) to the end of
        that run [s]. A run that fails (bad input, a health check) is a failed record and the
        others go on.
    """
    start = time.perf_counter()
    return execute_plans(plan_runs([(case, o) for o in options], device), device, concurrent, on_record, start)


def plan_runs(runs, device):
    """The plan of each run (:func:`pelton_app.cases.case.case_plan`), or the exception its
    set-up raised (bad input), in the order of ``runs``.

    Parameters
    ----------
    runs : sequence of (str, dict)
        Case name and keyword arguments of its ``run``, per run.
    device : str
        Warp device.

    Returns
    -------
    list
        Per run, a :class:`~pelton_app.cases.case.Plan` or an Exception.
    """
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    from pelton_app.cases import get_case
    from pelton_app.cases.case import case_plan

    plans = []
    for case, run_options in runs:
        try:
            plans.append(case_plan(get_case(case), device=device, **run_options))
        except Exception as exc:  # every failure of a run is data of the study
            plans.append(exc)
    return plans


class _CallbackError(Exception):
    """What a caller's ``on_record`` raised, carried out of the batch so that it is not taken
    for a failure of the runs still stepping."""


def execute_plans(plans, device, concurrent=None, on_record=None, start=None):
    """Drive prepared plans together in this process (:func:`pelton_app.cases.case.run_plans`)
    and make one record of each, handed on the moment it is over.

    Parameters
    ----------
    plans : sequence
        Per run, a :class:`~pelton_app.cases.case.Plan`, or the exception its set-up raised
        (:func:`plan_runs`), which becomes a failed record at once.
    device : str
        Warp device.
    concurrent : int, optional
        Runs stepping at once (:func:`pelton_app.cases.case.default_concurrency` if None).
    on_record : callable, optional
        ``on_record(k, record)`` once per run, as soon as run ``k`` is over, in the order the
        runs end: so that a caller stores each one at once, and a call cut short loses only the
        runs still stepping. What it raises ends the call.
    start : float, optional
        ``time.perf_counter()`` at the start of the runs' set-up, from which ``elapsed_s``
        counts; now if None.

    Returns
    -------
    list of dict
        Per run, in the order of ``plans``: ``status`` (``"ok"`` or ``"failed"``), ``result``
        (``VerifyResult.to_dict()``) or ``cause`` (``"ExceptionType: message"``), ``elapsed_s``
        (from ``start`` to the end of this run) [s], ``worker`` (host:pid), ``commit`` (the
        code's, :func:`code_commit`) and, on a worker pinned to a GPU, ``gpu`` (its
        ``CUDA_VISIBLE_DEVICES``).
    """
    from pelton_app.cases.case import run_plans

    start = time.perf_counter() if start is None else start
    base = {"worker": f"{socket.gethostname()}:{os.getpid()}", "commit": code_commit()}
    if PIN_VARIABLE in os.environ:
        base["gpu"] = os.environ[PIN_VARIABLE]
    plans = list(plans)
    records = [None] * len(plans)

    def finish(k, outcome):
        record = dict(base)
        if isinstance(outcome, Exception):
            record.update(status="failed", cause=f"{type(outcome).__name__}: {outcome}")
        else:
            record.update(status="ok", result=outcome.to_dict())
        record["elapsed_s"] = time.perf_counter() - start
        records[k] = record
        if on_record is not None:
            try:
                on_record(k, record)
            except Exception as exc:
                raise _CallbackError() from exc

    ready = [k for k, plan in enumerate(plans) if not isinstance(plan, Exception)]
    try:
        for k, plan in enumerate(plans):
            if isinstance(plan, Exception):
                finish(k, plan)
        try:
            run_plans([plans[k] for k in ready], device, concurrent, on_finished=lambda g, outcome: finish(ready[g], outcome))
        except _CallbackError:
            raise
        except Exception as exc:  # the batch itself could not be driven: each of its runs not over failed so
            for k in ready:
                if records[k] is None:
                    finish(k, exc)
    except _CallbackError as exc:
        raise exc.__cause__ from None
    return records


def visible_gpus():
    """The GPUs this process may use, as the ids that pin a worker to each.

    Returns
    -------
    list of str
        The entries of ``CUDA_VISIBLE_DEVICES`` if it is set (indices or UUIDs, in its order),
        else ``"0"`` ... ``"N-1"`` for the N devices the CUDA driver counts (none without a
        driver). The driver is asked directly (``cuDeviceGetCount``), not through Warp, so that
        this process neither loads Warp nor prints its warning on a host without a GPU.
    """
    pinned = os.environ.get(PIN_VARIABLE)
    if pinned is not None:
        return [d.strip() for d in pinned.split(",") if d.strip()]
    import ctypes

    try:
        driver = ctypes.CDLL("libcuda.so.1")
    except OSError:
        return []
    count = ctypes.c_int(0)
    if driver.cuInit(0) != 0 or driver.cuDeviceGetCount(ctypes.byref(count)) != 0:
        return []
    return [str(i) for i in range(count.value)]


def gpu_worker_specs(devices, per_device=1, threads=1):
    """Dask worker specifications of one pinned worker process per GPU (or ``per_device``).

    Parameters
    ----------
    devices : list of str
        Ids of the GPUs (``CUDA_VISIBLE_DEVICES`` entries), one pinned set of workers each.
    per_device : int, optional
        Worker processes per GPU; more than 1 lets that many runs share one GPU.
    threads : int, optional
        Threads of each worker; the resource ``{"GPU": 1}`` still runs one task at a time.

    Returns
    -------
    dict
        Worker name (``gpu-ID`` or ``gpu-ID-K``) -> ``{"cls": Nanny, "options": ...}``, as
        :class:`distributed.SpecCluster` takes them; each worker has ``CUDA_VISIBLE_DEVICES``
        set to its id and declares ``{"GPU": 1}``.

    Examples
    --------
    >>> specs = gpu_worker_specs(["0", "1"])
    >>> sorted(specs), specs["gpu-1"]["options"]["env"], specs["gpu-1"]["options"]["resources"]
    (['gpu-0', 'gpu-1'], {'CUDA_VISIBLE_DEVICES': '1'}, {'GPU': 1})
    """
    import logging

    from distributed import Nanny

    if not devices:
        raise StudyInputError("no GPU to start workers on")
    if per_device < 1 or threads < 1:
        raise StudyInputError("a GPU needs at least one worker process of at least one thread")
    specs = {}
    for device in devices:
        for k in range(per_device):
            name = f"gpu-{device}" if per_device == 1 else f"gpu-{device}-{k}"
            options = {"nthreads": threads, "resources": {GPU_RESOURCE: 1}, "env": {PIN_VARIABLE: str(device)}, "host": "127.0.0.1", "silence_logs": logging.CRITICAL}
            specs[name] = {"cls": Nanny, "options": options}
    return specs


def gpu_cluster(devices, per_device=1, threads=1):
    """A cluster on this host with one worker process per GPU, each pinned to its device.

    Parameters
    ----------
    devices, per_device, threads
        As :func:`gpu_worker_specs`.

    Returns
    -------
    distributed.SpecCluster
        Started; close it (or use it as a context manager) when done. Submit runs with
        ``resources={"GPU": 1}`` (:func:`run_study` ``resources=``) so that no two share a GPU
        beyond ``per_device``; inside a run the pinned GPU is Warp's ``"cuda:0"``.
    """
    import logging

    from distributed import Scheduler, SpecCluster

    scheduler = {"cls": Scheduler, "options": {"dashboard_address": None, "host": "127.0.0.1"}}
    return SpecCluster(workers=gpu_worker_specs(devices, per_device, threads), scheduler=scheduler, silence_logs=logging.CRITICAL)


def gpu_resources(client):
    """``{"GPU": 1}`` if any worker of the client's cluster declares GPUs, else None."""
    workers = client.scheduler_info()["workers"].values()
    return {GPU_RESOURCE: 1} if any(w.get("resources", {}).get(GPU_RESOURCE) for w in workers) else None


def pending_runs(sweep, out, retry_failed=False):
    """The runs of the sweep not yet in the store of ``out`` (and the failed ones if ``retry_failed``)."""
    stored = ResultStore(out).load()
    return [r for r in sweep.runs if r.key not in stored or (retry_failed and stored[r.key]["status"] != "ok")]


GPU_BATCH = 8
"""Runs of a study on CUDA that one worker steps together by default (one task): the most that
share a GPU at once by default (:data:`pelton_app.cases.case.HARDWARE_QUEUES`)."""


def batches(runs, device, concurrent=None):
    """The study's runs in the groups one task runs together: ``concurrent`` at a time if given,
    :data:`GPU_BATCH` on CUDA, one by one on the CPU (one run per worker process).

    >>> [len(b) for b in batches(list(range(10)), "cuda")], [len(b) for b in batches([1, 2], "cpu")]
    ([8, 2], [1, 1])
    """
    size = concurrent or (GPU_BATCH if device.startswith("cuda") else 1)
    return [runs[i:i + size] for i in range(0, len(runs), size)]


def run_study(sweep, out, client, device="cpu", limit=None, retry_failed=False, resources=None, on_record=None, concurrent=None):
    """Run the sweep's missing runs on a Dask client, storing each as it finishes.

    On CUDA the runs go to the workers in batches (:func:`batches`), each stepping together in
    one process (:func:`execute_batch`); a batch's records are stored when it ends, so a study
    stopped loses the batches in flight.

    Parameters
    ----------
    sweep : Sweep
        The study.
    out : path-like
        Output directory (results store, table, plot).
    client : distributed.Client or None
        Client of the cluster to run on; None will do when no run is pending.
    device : str, optional
        Warp device of every run.
    limit : int or None, optional
        Run at most this many of the missing runs (the rest wait for a later call).
    retry_failed : bool, optional
        Run the stored failed runs again.
    resources : dict or None, optional
        Dask worker resources each task needs, e.g. ``{"GPU": 1}``.
    on_record : callable, optional
        Called with ``(record, done, todo)`` after each record is stored.
    concurrent : int or None, optional
        Runs stepping together in one worker (a batch); see :func:`batches`.

    Returns
    -------
    Summary
    """
    from distributed import as_completed

    out = Path(out)
    store = ResultStore(out)
    pending = pending_runs(sweep, out, retry_failed)
    summary = Summary(total=len(sweep.runs), skipped=len(sweep.runs) - len(pending), out=out)
    if limit is not None:
        summary.not_run = max(len(pending) - limit, 0)
        pending = pending[:limit]
    futures = {}
    for batch in batches(pending, device, concurrent):
        futures[client.submit(execute_batch, sweep.case, [r.options() for r in batch], device, concurrent, pure=False, resources=resources)] = batch
    done = 0
    for future in as_completed(futures) if futures else []:
        batch = futures[future]
        try:
            outcomes = future.result()
        except Exception as exc:  # the worker died or the task could not be run
            outcomes = [{"status": "failed", "cause": f"{type(exc).__name__}: {exc}"}] * len(batch)
        for run, outcome in zip(batch, outcomes):
            done += 1
            record = {"key": run.key, "case": sweep.case, "settings": run.settings, "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), **outcome}
            store.append(record)
            summary.ok += record["status"] == "ok"
            summary.failed += record["status"] != "ok"
            if on_record is not None:
                on_record(record, done, len(pending))
    write_outputs(sweep, out)
    return summary


def table_rows(sweep, records):
    """Rows of the results table: one dict per stored run of the sweep, in sweep order.

    Settings are columns under their dotted names; scalar extras of the case (``scatter``,
    ``max_speed_m_s`` ...) follow; lists and tables among the extras are left out.
    """
    from pelton_app.cases.result import CONTRACT_KEYS

    rows = []
    for run in sweep.runs:
        record = records.get(run.key)
        if record is None:
            continue
        result = record.get("result", {})
        row = {"key": run.key, "status": record["status"], "elapsed_s": record.get("elapsed_s")}
        row.update({k: result.get(k) for k in CONTRACT_KEYS if k not in ("case", "metric", "reference")})
        row.update(run.settings)
        row.update({f"extra.{k}": v for k, v in result.items() if k not in CONTRACT_KEYS and k not in run.settings and not isinstance(v, (list, dict))})
        row["cause"] = record.get("cause", "")
        rows.append(row)
    return rows


def write_outputs(sweep, out):
    """Write ``results.csv`` and ``error_vs_wall.png`` from the store of the study in ``out``.

    Returns
    -------
    rows : list of dict
        The table's rows (:func:`table_rows`).
    """
    out = Path(out)
    rows = table_rows(sweep, ResultStore(out).load())
    columns = list(TABLE_COLUMNS) + [n for n in sweep.fixed] + [n for n in sweep.swept if n not in sweep.fixed]
    columns += sorted({k for row in rows for k in row if k.startswith("extra.")}) + ["cause"]
    out.mkdir(parents=True, exist_ok=True)
    with (out / TABLE_FILE).open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    plot_error_vs_wall(sweep, rows, out / PLOT_FILE)
    return rows


def plot_error_vs_wall(sweep, rows, path):
    """Plot the error of the finished runs against their run time (log-log), one colour per group.

    Parameters
    ----------
    sweep : Sweep
        The study; its ``group`` (else its first swept setting) colours the points.
    rows : list of dict
        Rows of :func:`table_rows`.
    path : path-like
        PNG file to write.
    """
    from reports.charts import error_against_run_time

    group = sweep.group or (sweep.swept[0] if sweep.swept else None)
    ok = [r for r in rows if r["status"] == "ok" and _positive(r["error"]) and _positive(r["wall_s"])]
    labels = sorted({str(r.get(group)) for r in ok}) if group else [None]
    series = []
    for label in labels:
        points = [r for r in ok if group is None or str(r.get(group)) == label]
        series.append({"label": f"{group} = {label}" if group else None, "run_time_s": [r["wall_s"] for r in points], "error": [r["error"] for r in points]})
    failed = sum(r["status"] != "ok" for r in rows)
    title = f"{sweep.name}: {sweep.case}, {len(ok)} runs" + (f" ({failed} failed, not shown)" if failed else "")
    error_against_run_time(series, title, path, legend=bool(group and ok))


def _positive(value):
    """True for a finite number > 0 (plottable on a log axis)."""
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0
