"""Running a case into a run directory: ``pelton simulate``.

A run directory holds

=============================== ===============================================================
``case.toml``                   the fully resolved case (every default filled in), with the
                                run's ``[effective_physics]``: every sph.Physics setting it used
``summary.json``                case, name, description, result (``VerifyResult.to_dict()``;
                                ``{}`` for a run that did not finish), settings (the resolved
                                case), wall_s, device, particles, particle_slots, steps,
                                started_at, finished_at, status ("finished", "interrupted",
                                "failed"), cause, versions, health, and what the report leads
                                with: presentation and verdict (:mod:`pelton_app.presentation`)
``timeseries.csv``              one row per write instant: ``t_s``, then the case's columns,
                                then ``steps`` and ``wall_s``
``snapshots/particles.pvd``     the ParaView series of ``particles_NNNNNN.vtp``
``checkpoint/solver.npz``       the last checkpoint, in one file: the solver's whole state
                                (particles, clock, inlets, body-load series), the time series up
                                to it and what the case's sampling carries (``Prepared.memory``)
``report.html``, ``report.pdf`` the report (``reports.html``, ``reports.pdf``)
=============================== ===============================================================

Every file is written under a temporary name and renamed, so a run killed at any moment leaves
only whole files; ``--resume`` continues from the checkpoint and repeats the uninterrupted run
bit for bit on the CPU (the write instants are fixed from the start,
:func:`pelton_app.cases.case.write_instants`). A first Ctrl-C stops after the time step in
progress (:meth:`sph.Solver.request_stop`) and writes a checkpoint there; a second stops at once
(the last checkpoint stays).
"""

from __future__ import annotations

import csv
import datetime
import io
import json
import math
import os
import shutil
import signal
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from pelton_app import casefile

CASE_FILE = "case.toml"
SUMMARY_FILE = "summary.json"
TIMESERIES_FILE = "timeseries.csv"
SNAPSHOT_DIR = "snapshots"
CHECKPOINT_DIR = "checkpoint"
SOLVER_CHECKPOINT = "solver.npz"
LOCK_FILE = ".pelton.lock"
"""The lock file of a run directory (:class:`RunLock`)."""
SERIES_PREFIX = "series:"
"""Prefix of the time series' arrays in the checkpoint (:meth:`pelton_app.cases.case.Series.to_arrays`)."""
MEMORY_PREFIX = "memory:"
"""Prefix of the case's ``Prepared.memory`` arrays in the checkpoint."""
WALL_KEY = "run:wall_s"
"""The checkpoint's entry of the stepping wall time up to it, over all sessions [s]."""
RUN_FILES = (CASE_FILE, SUMMARY_FILE, TIMESERIES_FILE, SNAPSHOT_DIR, CHECKPOINT_DIR, "report.html", "report.pdf")
"""What a run writes into its directory (and what ``--force`` removes first)."""
RUN_COLUMNS = ("steps", "wall_s")
"""Columns the run adds to every row of the case's time series: time steps so far [-] and
stepping wall time so far [s] (over all sessions of a resumed run)."""
PLAIN_PROGRESS_S = 30.0
"""Wall time between two progress lines when stderr is not a terminal [s]."""


class RunError(Exception):
    """A run that is refused before it starts (its directory); the message names the problem."""


@dataclass
class Outcome:
    """What :func:`simulate` did: the directory, the summary and the exit status it implies."""

    directory: Path
    summary: dict
    exit_code: int
    warnings: list = field(default_factory=list)


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    tmp = path.with_name(f".{path.name}.part")
    tmp.write_text(text)
    os.replace(tmp, path)


def _jsonable(value):
    """``value`` with NaN and infinities as None and NumPy scalars as Python numbers."""
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: Path, data: dict) -> None:
    """Strict JSON (no NaN), written atomically."""
    write_text_atomic(path, json.dumps(_jsonable(data), indent=2, allow_nan=False) + "\n")


def write_timeseries(path: Path, series) -> None:
    """The scalar columns of ``series`` as CSV, ``t_s`` first, written atomically."""
    from pelton_app.cases.case import TIME_COLUMN

    names = [TIME_COLUMN] + [n for n in series.scalars if n != TIME_COLUMN]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in zip(*(series.scalars[n] for n in names)):
        writer.writerow([repr(float(v)) for v in row])
    write_text_atomic(path, buffer.getvalue())


def versions() -> dict:
    """Versions of pelton, Warp, NumPy and Python."""
    from importlib import metadata

    import warp as wp

    try:
        pelton = metadata.version("pelton")
    except metadata.PackageNotFoundError:
        pelton = "unknown"
    return {"pelton": pelton, "warp": wp.__version__, "numpy": np.__version__, "python": sys.version.split()[0]}


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def default_directory(case: casefile.Case) -> Path:
    """``runs/NAME`` in the working folder."""
    return Path("runs") / case.case.name


def holds_run(directory: Path) -> str | None:
    """The first run file in ``directory`` (summary, case, checkpoint), or None."""
    for name in (SUMMARY_FILE, CASE_FILE, CHECKPOINT_DIR):
        if (directory / name).exists():
            return name
    return None


class Progress:
    """Progress on stderr: a rich bar on a terminal, a plain line every :data:`PLAIN_PROGRESS_S`
    otherwise. Shows simulated time, steps/s, ETA, particles and particles removed."""

    def __init__(self, t_end: float, particles: int, t_start: float, steps_before: int):
        self.t_end, self.particles, self.t_start = t_end, particles, t_start
        self.tty = sys.stderr.isatty()
        self.start = time.perf_counter()
        self.steps_before = steps_before
        self.last_line = -math.inf
        self.bar = None
        if self.tty:
            from rich.console import Console
            from rich.progress import BarColumn, Progress as Bar, TextColumn, TimeRemainingColumn

            self.bar = Bar(TextColumn("t = {task.fields[t]:.4g} / {task.fields[t_end]:.4g} s"), BarColumn(), TextColumn("{task.percentage:>5.1f} %"),
                           TextColumn("{task.fields[rate]:>8.0f} steps/s"), TextColumn("{task.fields[particles]} particles at the start"),
                           TextColumn("{task.fields[health]}"), TimeRemainingColumn(), console=Console(stderr=True), transient=False)
            self.task = self.bar.add_task("run", total=t_end, t=0.0, t_end=t_end, rate=0.0, particles=particles, health="")
            self.bar.start()

    def update(self, solver) -> None:
        elapsed = time.perf_counter() - self.start
        rate = (solver.steps - self.steps_before) / max(elapsed, 1e-9)
        removed = solver.removed
        health = f"{removed} removed" if removed else ""
        if self.bar is not None:
            self.bar.update(self.task, completed=solver.time, t=solver.time, rate=rate, health=health)
            return
        done = solver.time >= self.t_end * (1.0 - 1e-12)
        if elapsed - self.last_line >= PLAIN_PROGRESS_S or done:
            self.last_line = elapsed
            fraction = solver.time / self.t_end
            session = (solver.time - self.t_start) / (self.t_end - self.t_start)
            eta = elapsed * (1.0 - session) / session if session > 0 else math.nan
            print(f"t = {solver.time:.4g} s of {self.t_end:.4g} s ({100 * fraction:.0f} %), {solver.steps} steps, {rate:.0f} steps/s, "
                  f"{self.particles} particles at the start{', ' + health if health else ''}, ETA {eta:.0f} s", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


class _Interrupts:
    """SIGINT handling while a run steps: the first asks the solver to stop after the step in
    progress (:meth:`sph.Solver.request_stop`), the second raises KeyboardInterrupt at once."""

    def __init__(self, solver):
        self.solver = solver
        self.requested = False
        self.previous = None

    def __enter__(self):
        import threading

        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        self.solver.request_stop()
        print("stopping after this time step with a checkpoint (Ctrl-C again to stop now)", file=sys.stderr, flush=True)

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False


def plan(case_arg: str | None, out: str | os.PathLike | None, resume: bool, sets=(), force: bool = False):
    """The case and the run directory (no Warp needed); :func:`check_directory` comes after the
    case's own checks.

    Parameters
    ----------
    case_arg : str or None
        Case file path or shipped name (:data:`pelton_app.casefile.DEFAULT_CASE` if None).
    out : path-like or None
        Run directory (``runs/NAME`` if None).
    resume : bool
        Continue the run in ``out`` (its ``case.toml``).
    sets : sequence of str
        ``--set key=value`` overrides.
    force : bool
        Start over in a directory that holds a run.

    Returns
    -------
    case : Case
        The validated case (the directory's own for a resume); :func:`pelton_app.casefile.prepare`
        builds its scene and checks its size next.
    directory : pathlib.Path

    Raises
    ------
    CaseError, RunError
        One line naming the problem.
    """
    if resume:
        if out is None:
            raise RunError("--resume needs --out DIR: the run directory to continue")
        if case_arg is not None or sets:
            raise RunError("--resume continues the case saved in the run directory: drop the CASE argument and --set")
        if force:
            raise RunError("--resume and --force exclude each other")
        directory = Path(out)
        if not (directory / CASE_FILE).is_file():
            raise RunError(f"{directory} holds no run to resume (no {CASE_FILE})")
        summary = directory / SUMMARY_FILE
        if summary.is_file():
            try:
                status = json.loads(summary.read_text()).get("status")
            except (OSError, ValueError, AttributeError):
                status = None
            if status == "finished" and not (directory / "report.html").is_file():
                raise RunError(f"{directory} holds a finished run without its report: write it with pelton report {directory}")
            if status == "finished":
                raise RunError(f"{directory} holds a finished run: nothing to resume (use --force to run it again, or another --out)")
        case = casefile.load(str(directory / CASE_FILE))
    else:
        case = casefile.load(case_arg, sets)
        directory = Path(out) if out is not None else default_directory(case)
    return case, directory


class RunLock:
    """An exclusive lock on a run directory, held while one ``pelton simulate`` writes it.

    An advisory ``flock`` on :data:`LOCK_FILE` in the directory (the file holds the owner's
    process id, for the message): the operating system releases it when the process ends, killed
    or not, so a stale lock never blocks a resume. ``--force`` and ``--resume`` take it too, so
    neither can replace or continue the files of a run still going.
    """

    def __init__(self, directory: Path):
        self.path = Path(directory) / LOCK_FILE
        self.fd = None

    def acquire(self) -> "RunLock":
        """Take the lock (creating the directory); RunError if it cannot be written or another
        process holds it."""
        import fcntl

        directory = self.path.parent
        try:
            directory.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise RunError(f"cannot write the run directory {directory}: {exc.strerror or exc}: choose a writable --out") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            owner = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise RunError(f"{directory} is in use by another run (process {owner}): wait for it to end, or use another --out") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd
        return self

    def release(self) -> None:
        """Give the lock up (the lock file stays: removing it would race with a waiting run)."""
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def check_directory(directory: Path, resume: bool, force: bool) -> RunLock:
    """Lock the run directory and refuse to start a new run where a run is (unless ``force``);
    called once the case has passed all its checks, so a bad case is named first.

    Returns
    -------
    RunLock
        Held; :func:`simulate` runs under it (the process's end releases it).

    Raises
    ------
    RunError
        For a directory that is a file or cannot be written, that another run holds, or that
        holds a run while neither resume nor force is set.
    """
    if directory.exists() and not directory.is_dir():
        raise RunError(f"--out {directory} is a file, not a directory")
    found = holds_run(directory) if directory.is_dir() else None
    if found and not (resume or force):
        raise RunError(f"{directory} already holds a run ({found}): use --resume to continue it, --force to start over, or another --out")
    return RunLock(directory).acquire()


def simulate(case: casefile.Case, directory: Path, prepared, resume: bool = False, pdf: bool = False, report: bool = True) -> Outcome:
    """Run a planned case into ``directory`` (see the module docstring for what it writes).

    Parameters
    ----------
    case, directory
        From :func:`plan`.
    prepared : Prepared
        ``pelton_app.casefile.prepare(case, device)``.
    resume : bool
        Continue from the checkpoint in ``directory`` (from the start if it has none).
    pdf : bool
        Also write ``report.pdf``.
    report : bool
        Write ``report.html`` (and the PDF) at the end.

    Returns
    -------
    Outcome
        Exit code 0 (finished), 1 (failed: a health check stopped it) or 130 (interrupted).
    """
    from sph import HealthError, SceneError, Solver

    from pelton_app.cases.case import Interrupted, Series, drive, write_instants

    resolved = casefile.resolved(case, prepared.settings, prepared.physics, prepared.scene.dim)
    device = prepared.settings.get("device", "cpu")
    directory.mkdir(parents=True, exist_ok=True)
    checkpoint = directory / CHECKPOINT_DIR
    if not resume:
        for name in RUN_FILES:
            path = directory / name
            if path.is_dir():
                shutil.rmtree(path)
            elif path.exists():
                path.unlink()
        write_text_atomic(directory / CASE_FILE, casefile.to_toml(resolved))
    checkpoint.mkdir(exist_ok=True)

    started = _now()
    if prepared.refinement is None:
        solver = Solver(prepared.scene, prepared.physics, device=device)
        whole_flow = solver.fields
    else:  # both levels; the snapshots show both, the case measures the fine one
        solver = prepared.refinement.solver(prepared.scene, prepared.physics, device)
        whole_flow = solver.fields_of_all_levels
    series = Series()
    restored = resume and (checkpoint / SOLVER_CHECKPOINT).is_file()
    extra = {}
    if restored:
        try:
            extra = solver.load_checkpoint(checkpoint / SOLVER_CHECKPOINT)
        except SceneError as exc:
            raise RunError(f"cannot resume: {exc}: restore the run's own {CASE_FILE} if it was edited, or start over with "
                           f"--force (or remove {checkpoint} to run again from the start)") from None
        series = Series.from_arrays({k[len(SERIES_PREFIX):]: v for k, v in extra.items() if k.startswith(SERIES_PREFIX)})
        prepared.memory.clear()
        prepared.memory.update({k[len(MEMORY_PREFIX):]: v for k, v in extra.items() if k.startswith(MEMORY_PREFIX)})
        try:
            started = json.loads((directory / SUMMARY_FILE).read_text()).get("started_at", started)
        except (OSError, ValueError, AttributeError):
            pass  # no summary yet (the run was killed): this session's start stands
    wall_before = float(extra.get(WALL_KEY, 0.0))
    steps_before = solver.steps

    snapshots = None
    if case.outputs.snapshots:
        from reports.vtk import SnapshotSeries

        folder = directory / SNAPSHOT_DIR
        snapshots = SnapshotSeries.resume(folder, kinds=case.outputs.kinds, keep_until=solver.time if restored else -1.0)
        if not restored:
            snapshots.write(whole_flow())
    if len(series):
        write_timeseries(directory / TIMESERIES_FILE, series)  # drop rows written after the checkpoint
    else:
        (directory / TIMESERIES_FILE).unlink(missing_ok=True)

    n_instants = len(write_instants(prepared.t_end, prepared.output_every))
    scenes = [prepared.scene] if prepared.refinement is None else [level.scene for level in solver.levels]
    particles = int(sum(scene.n_fluid + scene.n_boundary for scene in scenes))
    progress = Progress(prepared.t_end, particles, solver.time, steps_before)
    interrupts = _Interrupts(solver)

    def sample(s):
        return {**prepared.sample(s), "steps": s.steps, "wall_s": wall_before + s.wall_s}

    def save_checkpoint(s, ser):
        extra = {SERIES_PREFIX + k: v for k, v in ser.to_arrays().items()}
        extra.update({MEMORY_PREFIX + k: v for k, v in prepared.memory.items()}, **{WALL_KEY: wall_before + s.wall_s})
        s.save_checkpoint(checkpoint / SOLVER_CHECKPOINT, extra)

    def on_output(s, ser):
        k = len(ser)
        write_timeseries(directory / TIMESERIES_FILE, ser)
        if snapshots is not None and (k % case.run.snapshot_every == 0 or k == n_instants):
            snapshots.write(whole_flow())
        if k % case.run.checkpoint_every == 0 or k == n_instants:
            save_checkpoint(s, ser)
        progress.update(s)

    summary = {"case": case.kind, "name": case.case.name, "description": case.case.description, "result": {},
               "settings": resolved.to_dict(), "wall_s": None, "device": device, "particles": particles,
               "particle_slots": casefile.particle_slots(prepared), "steps": None, "started_at": started, "finished_at": None,
               "status": None, "cause": None, "versions": versions(), "health": {}}
    code = 0
    try:
        with interrupts:
            try:
                result = drive(replace(prepared, sample=sample), device, on_output=on_output, solver=solver, series=series)
            except Interrupted:
                save_checkpoint(solver, series)  # a second Ctrl-C here leaves the last one (written by a rename)
                raise
        result = replace(result, wall_s=wall_before + solver.wall_s)
        summary.update(status="finished", result=result.to_dict())
    except HealthError as exc:
        summary.update(status="failed", cause=str(exc))
        summary["health"].update(cause=exc.cause, time_s=exc.time, step=exc.step, particle=exc.particle,
                                 position_m=None if exc.position is None else [float(v) for v in exc.position], details=exc.details)
        code = 1
    except (Interrupted, KeyboardInterrupt):
        summary.update(status="interrupted", cause="stopped by the user (Ctrl-C); continue with --resume")
        code = 130
    finally:
        progress.close()
    summary.update(wall_s=wall_before + solver.wall_s, steps=solver.steps, finished_at=_now())
    summary["health"].update(removed=solver.removed, dt_clamped=solver.dt_clamped)
    from pelton_app.presentation import of_run

    summary.update(of_run(case, prepared, summary["result"]))
    write_json(directory / SUMMARY_FILE, summary)
    warnings = write_reports(directory, pdf) if report else []
    return Outcome(directory, summary, code, warnings)


def write_reports(directory: Path, pdf: bool) -> list:
    """``report.html`` (and ``report.pdf``) by the ``reports`` package; a warning line for each
    one that cannot be written (returned, not raised: the run's own files stay)."""
    warnings = []
    jobs = [("reports.html", "write_report", "report.html")] + ([("reports.pdf", "write_pdf", "report.pdf")] if pdf else [])
    for module_name, function, what in jobs:
        import importlib

        try:
            writer = getattr(importlib.import_module(module_name), function)
        except (ImportError, AttributeError) as exc:
            warnings.append(f"{what} not written: {module_name}.{function} is not available ({exc})")
            continue
        try:
            writer(directory)
        except Exception as exc:  # the report must not lose a finished run; say why it is missing
            warnings.append(f"{what} not written: {type(exc).__name__}: {exc}")
    return warnings
