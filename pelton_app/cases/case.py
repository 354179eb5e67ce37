"""One shape for every case: prepare a run, drive it, summarise what it sampled.

A case module's ``prepare(dp=None, device="cpu", walls="adami", dim=None, **options)`` checks its
inputs and returns a :class:`Prepared`: the scene, the physics, the simulated duration, the write
interval, a ``sample(solver)`` that reads one row of the time series at each write instant, and a
``summarise(solver, series)`` that turns the finished run into a
:class:`~pelton_app.cases.result.VerifyResult`. :func:`drive` runs it (``pelton verify``);
``pelton simulate`` runs the same object with snapshots, checkpoints and a report around it, so
both give the same numbers.

The time series (:class:`Series`) holds, per write instant, named scalars (the CSV columns of a
run) and named arrays (e.g. the wall pressure of every surface particle, for a time average); it
saves to and loads from one ``.npz``, so a resumed run continues the series it had.

Many runs on one GPU
--------------------
:func:`drive_many` steps several prepared runs together in one process (the points of a sweep:
φ of a runner curve, a study's settings), so that small 3D scenes fill the GPU: five runner
sectors at d_j/dp = 10 (70 k slots each) leave most of an H100 idle one at a time, and as five
processes they only time-slice it. Each run's solver is built, captured and stepped on its own
CUDA stream (:func:`sph.streams.run_streams`), and the host launches each run's captured step
loop up to its next write instant (:meth:`sph.Solver.start`) and services whichever run's stream
has gone idle (:meth:`sph.Solver.finish`, the sample, the caller's outputs), then launches it
again; it never waits on the device per step, and while it samples one run the others step.

Streams with one captured graph per run were chosen over several scenes in one set of arrays
because they leave the engine as it is: each run keeps its own arrays, grid, scheme, time step,
write instants, checkpoint and health checks, so a run's numbers are those of :func:`drive`
exactly and an unstable run stops alone; one merged scene would need a per-scene time step,
clock and stop condition inside every kernel, and its sorts and reductions would span scenes.
What streams cannot do is fill the GPU with *one* small run, nor share one launch's overhead
between runs.

On the CPU a launch runs before it returns, so the runs take turns; with the default of one run
at a time (:func:`default_concurrency`) that is :func:`drive` on each in order. :func:`drive` is
:func:`drive_many` of one run. A case run that is several prepared runs (the runner's sweep) is a
:class:`Plan`; :func:`run_plans` drives the runs of many plans together and combines each plan's
results.
"""

from __future__ import annotations

import inspect
import math
import os
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

TIME_COLUMN = "t_s"
"""Name of the time column of every series [s]."""


@dataclass
class Series:
    """Samples of a run at its write instants: scalar columns and array-valued entries.

    Examples
    --------
    >>> s = Series()
    >>> s.append({"t_s": 0.1, "force_N": 2.0, "p": np.array([1.0, 2.0])})
    >>> s.append({"t_s": 0.2, "force_N": 3.0, "p": np.array([3.0, 4.0])})
    >>> s.column("force_N").tolist(), s.stack("p").shape
    ([2.0, 3.0], (2, 2))
    """

    scalars: dict = field(default_factory=dict)
    arrays: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.scalars.get(TIME_COLUMN, []))

    def append(self, row: dict) -> None:
        """Add one write instant; ``row`` must hold ``t_s`` and the same keys each time."""
        if TIME_COLUMN not in row:
            raise ValueError(f"a sample needs the time {TIME_COLUMN!r}")
        for name, value in row.items():
            if np.ndim(value) == 0:
                self.scalars.setdefault(name, []).append(float(value) if value is not None else np.nan)
            else:
                self.arrays.setdefault(name, []).append(np.asarray(value))

    def column(self, name: str) -> np.ndarray:
        """The scalar ``name`` at every instant (NaN where it was None)."""
        return np.asarray(self.scalars[name], dtype=float)

    def stack(self, name: str) -> np.ndarray:
        """The array entry ``name`` stacked over the instants, shape (instants, ...)."""
        return np.stack(self.arrays[name]) if self.arrays.get(name) else np.empty((0,))

    def head(self, n: int) -> "Series":
        """The first ``n`` write instants (e.g. those up to a checkpoint's time)."""
        return Series({k: v[:n] for k, v in self.scalars.items()}, {k: v[:n] for k, v in self.arrays.items()})

    def to_arrays(self) -> dict:
        """The series as named NumPy arrays (``s:NAME`` scalar columns, ``a:NAME`` stacked array
        entries), e.g. for a checkpoint; :meth:`from_arrays` reads them back."""
        data = {f"s:{k}": np.asarray(v, float) for k, v in self.scalars.items()}
        data.update({f"a:{k}": np.stack(v) for k, v in self.arrays.items() if v})
        return data

    @classmethod
    def from_arrays(cls, data) -> "Series":
        """The series of :meth:`to_arrays`' output (other keys are ignored)."""
        series = cls()
        for key, value in data.items():
            kind, _, name = key.partition(":")
            if kind == "s":
                series.scalars[name] = [float(v) for v in value]
            elif kind == "a":
                series.arrays[name] = list(value)
        return series

    def save(self, path) -> None:
        """Write to ``path`` (.npz) through a temporary file and a rename."""
        path = os.fspath(path)
        tmp = path + ".tmp.npz"
        np.savez_compressed(tmp, **self.to_arrays())
        os.replace(tmp, path)

    @classmethod
    def load(cls, path) -> "Series":
        """Read what :meth:`save` wrote."""
        with np.load(os.fspath(path)) as data:
            return cls.from_arrays({key: data[key] for key in data.files})


class Interrupted(Exception):
    """:func:`drive` stopped between two steps after ``solver.request_stop()`` (a Ctrl-C): the
    solver holds the state of a whole step and the series every write instant before it, so a
    checkpoint written now resumes exactly."""


class Cancelled(Exception):
    """A run of :func:`drive_many` stopped, or never started, because another run of its group
    failed (a point of a sweep whose curve cannot be had any more)."""


@dataclass
class Prepared:
    """A run that is ready to start.

    Parameters
    ----------
    case : str
        Case name.
    scene : sph.Scene
        What exists.
    physics : sph.Physics
        The scheme.
    t_end : float
        Simulated time to reach [s].
    output_every : float
        Interval between write instants [s].
    sample : callable
        ``sample(solver) -> dict``: one row of the :class:`Series` (``t_s`` and scalars or arrays).
    summarise : callable
        ``summarise(solver, series) -> VerifyResult``.
    settings : dict
        The resolved inputs of the run (dp, dim, walls and the case's options), JSON-serialisable.
    memory : dict of str to numpy.ndarray
        What ``sample`` carries from one write instant to the next (e.g. the fields of the
        previous instant, for a balance over the interval), kept in this dict so that a
        checkpoint saves it and a resumed run restores it in place before it samples again;
        empty for a case whose ``sample`` reads the solver alone.
    estimate : pelton_app.cost.Estimate or None
        Its size and cost, set by :func:`pelton_app.casefile.prepare`.
    refinement : pelton_app.cases.refinement.Refinement or None
        A refinement zone: ``scene`` is then the fine level's, and the run steps a
        :class:`sph.vres.RefinedSolver` (:mod:`pelton_app.cases.refinement`).
    geometry : types.SimpleNamespace or None
        What the case built the scene from, for scripts that read a run further than its
        ``sample`` (bucket-rotating: ``bucket`` and the sector's ``layout``); None where a
        case keeps nothing.
    """

    case: str
    scene: Any
    physics: Any
    t_end: float
    output_every: float
    sample: Callable
    summarise: Callable
    settings: dict = field(default_factory=dict)
    memory: dict = field(default_factory=dict)
    estimate: Any = None
    refinement: Any = None
    geometry: Any = None


def write_instants(t_end: float, output_every: float) -> list:
    """The write instants of a run [s]: every ``output_every`` from the start, and ``t_end``.

    The same grid as ``sph.Solver.run(t_end, output_every)`` started at t = 0, computed from the
    start whatever time a resumed solver is at, so that a resumed run stops at exactly the
    instants of an uninterrupted one (and repeats it bit for bit).

    >>> write_instants(0.3, 0.1)
    [0.1, 0.2, 0.3]
    >>> write_instants(1.0, 1.0)
    [1.0]
    """
    return [float(t) for t in np.arange(0.0 + output_every, t_end, output_every)] + [float(t_end)]


def drive(prepared: Prepared, device: str, on_output: Callable | None = None, solver=None, series: Series | None = None):
    """Run a prepared case to its end and summarise it (:func:`drive_many` of this one run).

    Parameters
    ----------
    prepared : Prepared
        The run.
    device : str
        Warp device.
    on_output : callable, optional
        ``on_output(solver, series)`` after each sample (snapshots, checkpoints, progress).
    solver : sph.Solver, optional
        A solver of this scene and physics to continue (a restored checkpoint); a new one if None.
    series : Series, optional
        The samples taken before the checkpoint of ``solver``: one per write instant reached,
        so the run continues at the next instant of :func:`write_instants` (with
        ``prepared.memory`` restored with them).

    Returns
    -------
    VerifyResult

    Raises
    ------
    Interrupted
        After ``solver.request_stop()``, between two steps.
    sph.HealthError
        When a health check stopped the run.
    """
    each = None if on_output is None else (lambda k, s, ser: on_output(s, ser))
    (outcome,) = drive_many([prepared], device, on_output=each, solvers=[solver], series=[series], concurrent=1)
    if isinstance(outcome, Exception):
        raise outcome
    return outcome


HARDWARE_QUEUES = 8
"""Runs that share a GPU at once by default, at most [-]: CUDA feeds the streams of a context to
the device through ``CUDA_DEVICE_MAX_CONNECTIONS`` hardware work queues (8 unless that variable
says otherwise); more streams than queues share them and queue behind each other's launches."""
MEMORY_SHARE = 0.8
"""Share of the device's free memory the runs stepping together may take [-], the rest left for
the captured graphs, the memory pool's rounding and the caller's own arrays."""
POLL_S = 2e-4
"""Sleep between two looks at the runs' streams when none is idle [s]: short beside a segment
(the steps to the next write instant: milliseconds to seconds) and beside one step of a small 3D
scene (about 2 ms for the runner sector at d_j/dp = 10)."""
STALL_S = 10.0
"""Wall time with no run's stream idle after which the driver waits on one of them [s]: a stream
whose work failed never reports idle (``cuStreamQuery`` returns the error), and waiting on it
raises that error as the run's outcome instead of polling for ever."""


def default_concurrency(prepared: list, device: str) -> int:
    """How many of the ``prepared`` runs step together on ``device`` by default.

    On the CPU one (a launch there runs before it returns, so nothing overlaps). On CUDA as many
    as fit in :data:`MEMORY_SHARE` of the device's free memory at the largest run's size
    (:func:`pelton_app.cost.estimate`), at most :data:`HARDWARE_QUEUES` (or the
    ``CUDA_DEVICE_MAX_CONNECTIONS`` set) and at most the number of runs.

    >>> default_concurrency([None, None], "cpu")
    1
    """
    if not str(device).startswith("cuda") or not prepared:
        return 1
    import warp as wp

    from pelton_app import cost

    need = max((p.estimate or cost.estimate(p, device)).bytes for p in prepared)
    fit = int(MEMORY_SHARE * wp.get_device(device).free_memory // max(need, 1))
    queues = int(os.environ.get("CUDA_DEVICE_MAX_CONNECTIONS", HARDWARE_QUEUES))
    return max(1, min(len(prepared), queues, fit))


@dataclass
class _Run:
    """One run of :func:`drive_many` while it steps: its solver, its series, the write instants
    it has left and the stream it steps on (None on the CPU)."""

    index: int
    prepared: Prepared
    solver: Any
    series: Series
    targets: deque
    stream: Any
    cancelled: bool = False


def drive_many(prepared: list, device: str, on_output: Callable | None = None, solvers: list | None = None, series: list | None = None,
               concurrent: int | None = None, groups: list | None = None, on_finished: Callable | None = None) -> list:
    """Run prepared cases stepping together on one device, and summarise each.

    Up to ``concurrent`` runs step at once, each on its own stream (module docstring); the next
    run starts as one ends. Each run's numbers are those of :func:`drive` on it alone: its own
    solver, write instants, samples, outputs and health checks.

    Parameters
    ----------
    prepared : sequence of Prepared
        The runs.
    device : str
        Warp device.
    on_output : callable, optional
        ``on_output(k, solver, series)`` after each sample of run ``k`` (its index in
        ``prepared``), called while that run's stream is the device's current one.
    solvers : sequence of sph.Solver or None, optional
        Per run, a solver to continue (a restored checkpoint) or None for a new one.
    series : sequence of Series or None, optional
        Per run, the samples taken before its solver's checkpoint (as for :func:`drive`).
    concurrent : int, optional
        Runs stepping at once; :func:`default_concurrency` if None.
    groups : sequence, optional
        A label per run: when a run fails, the others of its label are stopped at their next
        write instant or not started, with :class:`Cancelled` (the points of one sweep). Each run
        is its own group if None.
    on_finished : callable, optional
        ``on_finished(k, outcome)`` once per run, the moment run ``k`` is over (in the order the
        runs end, which stepping together need not be the order of ``prepared``), with the
        outcome it will have in the returned list: so that a caller keeps each result as it
        arrives, and a call cut short loses only the runs still stepping. What it raises ends
        the call (the runs still stepping are waited for first).

    Returns
    -------
    list
        Per run, in the order of ``prepared``: its :class:`~pelton_app.cases.result.VerifyResult`,
        or the exception that ended it (:class:`sph.HealthError` with its diagnosis,
        :class:`Interrupted` after ``solver.request_stop()``, :class:`Cancelled`, or whatever
        its set-up, sampling or summary raised); the other runs go on.

    Raises
    ------
    ValueError
        For ``concurrent`` < 1 or per-run lists of another length than ``prepared``.
    """
    from sph.streams import run_streams

    prepared = list(prepared)
    n = len(prepared)
    solvers = [None] * n if solvers is None else list(solvers)
    series = [None] * n if series is None else list(series)
    groups = list(range(n)) if groups is None else list(groups)
    if not len(solvers) == len(series) == len(groups) == n:
        raise ValueError(f"solvers, series and groups need one entry per run ({n})")
    width = default_concurrency(prepared, device) if concurrent is None else int(concurrent)
    if width < 1:
        raise ValueError(f"concurrent must be at least 1 (got {concurrent!r})")
    width = min(width, max(n, 1))
    outcomes = [None] * n
    # one run at a time steps on the device's current stream, as a solver does by itself: no
    # stream of its own to create, and its reads wait for its steps as they always have
    free = run_streams(device, width) if width > 1 else [None]
    waiting, active, failed = deque(range(n)), [], set()

    def end(run, outcome):
        _settle(run)
        outcomes[run.index] = outcome
        active.remove(run)
        free.append(run.stream)
        if isinstance(outcome, Exception) and not isinstance(outcome, Cancelled) and groups[run.index] not in failed:
            failed.add(groups[run.index])
            for other in active:
                if groups[other.index] == groups[run.index]:
                    other.cancelled = True
                    other.solver.request_stop()
        if on_finished is not None:
            on_finished(run.index, outcome)

    def step(run, started=False):
        """One segment of ``run`` on its stream; its outcome recorded once it is over."""
        with _on_stream(run.stream):
            try:
                if started:
                    _open(run, device)
                outcome = _service(run, on_output, started)
            except Exception as exc:  # every failure of a run is its outcome; the others go on
                outcome = exc
        if outcome is not None:
            end(run, outcome)
        else:  # to the back of the queue, so that on the CPU the runs take turns
            active.remove(run)
            active.append(run)

    try:
        while waiting or active:
            while waiting and len(active) < width:
                k = waiting.popleft()
                if groups[k] in failed:
                    outcomes[k] = Cancelled("not run: another run of its group failed")
                    if on_finished is not None:
                        on_finished(k, outcomes[k])
                    continue
                run = _Run(k, prepared[k], solvers[k], Series() if series[k] is None else series[k], deque(), free.pop(0))
                active.append(run)
                step(run, started=True)
            if active:
                step(_next_idle(active))
    finally:  # nothing may be released while its steps are still queued (sph.streams)
        for run in active:
            _settle(run)
    return outcomes


def _on_stream(stream):
    """The context in which a run's work goes to its stream (nothing on the CPU)."""
    import contextlib

    import warp as wp

    return contextlib.nullcontext() if stream is None else wp.ScopedStream(stream)


def _settle(run) -> None:
    """Wait for the run's queued work (on CUDA)."""
    if run.stream is not None:
        import warp as wp

        wp.synchronize_stream(run.stream)


def _open(run, device) -> None:
    """The run's solver (a new one unless it continues a checkpoint) and its write instants left."""
    from sph import Solver

    p = run.prepared
    if run.solver is None:
        run.solver = Solver(p.scene, p.physics, device=device) if p.refinement is None else p.refinement.solver(p.scene, p.physics, device)
    run.targets.extend(write_instants(p.t_end, p.output_every)[len(run.series):])


def _next_idle(active):
    """The first active run whose stream has no work queued (the first on the CPU), looking
    every :data:`POLL_S`; the first run after :data:`STALL_S` with none idle, so that its reads
    wait for it (and a device error surfaces there as its exception)."""
    deadline = time.perf_counter() + STALL_S
    while True:
        for run in active:
            if run.stream is None or run.stream.is_complete:
                return run
        if time.perf_counter() > deadline:
            return active[0]
        time.sleep(POLL_S)


def _service(run, on_output, started: bool = False):
    """Move a run on by one segment once its stream is idle: read its steps; at a write instant
    sample it and call ``on_output``; launch the steps to the next instant (``started``: the run
    was just opened, launch its first).

    Returns None while the run goes on, and its summary (a VerifyResult), :class:`Interrupted` or
    :class:`Cancelled` once it is over; raises what the run raises (a health check)."""
    solver = run.solver
    if not started:
        if not solver.finish():
            return None  # more steps to the same instant were launched
        if solver.stop_requested:
            if run.cancelled:
                return Cancelled(f"stopped at t = {solver.time:.6g} s: another run of its group failed")
            return Interrupted(f"stopped at t = {solver.time:.6g} s, before the write instant {run.targets[0]:.6g} s")
        run.series.append(run.prepared.sample(solver))
        run.targets.popleft()
        if on_output is not None:
            on_output(run.index, solver, run.series)
    if not run.targets:
        return run.prepared.summarise(solver, run.series)
    solver.start(run.targets[0])
    return None


@dataclass
class Plan:
    """The prepared runs of one case result and how their results combine into it.

    Parameters
    ----------
    prepared : list of Prepared
        The runs (one for most cases; the points of a sweep for ``runner``).
    combine : callable
        ``combine(results, wall_s) -> VerifyResult`` from the runs' results in the order of
        ``prepared``; ``wall_s`` is the wall time the runs took together [s] when they stepped
        at the same time, None when they ran one after another.
    """

    prepared: list
    combine: Callable


def only_result(results, wall_s=None):
    """The ``combine`` of a one-run :class:`Plan`: that run's result."""
    return results[0]


def case_plan(module, **arguments) -> Plan:
    """The plan of ``module.run(**arguments)``: the case's own ``plan`` (a sweep) if it has one,
    else its ``prepare`` with the arguments ``run`` passes to it.

    A case's ``run`` is ``drive(prepare(...), device)`` with its own arguments and defaults
    (:mod:`pelton_app.cases`), so its parameters are bound with their defaults and handed to
    ``prepare`` by name. A ``refine`` box among the arguments makes the run a refined one
    (:func:`pelton_app.cases.refinement.prepare`), or each run of a sweep's plan.
    """
    from pelton_app.cases import refinement

    box = arguments.pop(refinement.KEY, None)
    if hasattr(module, "plan"):
        return module.plan(**arguments) if box is None else module.plan(**arguments, **{refinement.KEY: box})
    signature = inspect.signature(module.run)
    bound = signature.bind(**arguments)
    bound.apply_defaults()
    kwargs = {}
    for name, value in bound.arguments.items():
        if signature.parameters[name].kind is inspect.Parameter.VAR_KEYWORD:
            kwargs.update(value)
        else:
            kwargs[name] = value
    return Plan([module.prepare(**kwargs) if box is None else refinement.prepare(module, kwargs, box)], only_result)


def run_plans(plans: list, device: str, concurrent: int | None = None, on_finished: Callable | None = None) -> list:
    """Drive the runs of several plans together (:func:`drive_many`) and combine each plan's.

    A plan is combined the moment its last run is over, so that ``on_finished`` hands each
    plan's result on while the other plans still step; the ``wall_s`` a plan's ``combine`` is
    given when its runs stepped together is the time from the start of this call to that moment.

    Parameters
    ----------
    plans : sequence of Plan
        The plans.
    device : str
        Warp device.
    concurrent : int, optional
        Runs stepping at once; :func:`default_concurrency` of all the plans' runs if None.
    on_finished : callable, optional
        ``on_finished(g, outcome)`` once per plan, as soon as plan ``g`` (its index in ``plans``)
        is over, in the order the plans end, with the outcome it will have in the returned list.

    Returns
    -------
    list
        Per plan, its VerifyResult or the exception of its first failed run (a
        :class:`Cancelled` run's only where no run of the plan failed on its own); a plan's failed
        run stops its other runs, the other plans go on.
    """
    plans = list(plans)
    prepared = [p for plan in plans for p in plan.prepared]
    groups = [g for g, plan in enumerate(plans) for _ in plan.prepared]
    firsts = np.cumsum([0] + [len(plan.prepared) for plan in plans]).tolist()
    width = default_concurrency(prepared, device) if concurrent is None else int(concurrent)
    together = min(width, len(prepared)) > 1
    outcomes, left, results = [None] * len(prepared), [len(plan.prepared) for plan in plans], [None] * len(plans)
    start = time.perf_counter()

    def combine(g):
        part = outcomes[firsts[g]:firsts[g + 1]]
        failures = [o for o in part if isinstance(o, Exception)]
        if failures:
            results[g] = next((f for f in failures if not isinstance(f, Cancelled)), failures[0])
        else:
            try:
                results[g] = plans[g].combine(part, time.perf_counter() - start if together else None)
            except Exception as exc:
                results[g] = exc
        if on_finished is not None:
            on_finished(g, results[g])

    def finished(k, outcome):
        outcomes[k] = outcome
        left[groups[k]] -= 1
        if left[groups[k]] == 0:
            combine(groups[k])

    for g, plan in enumerate(plans):
        if not plan.prepared:  # nothing to step: over at once
            combine(g)
    drive_many(prepared, device, concurrent=width, groups=groups, on_finished=finished)
    return results


def drive_plan(plan: Plan, device: str, concurrent: int | None = None):
    """The result of one plan (:func:`run_plans`); raises the exception of its failed run."""
    (outcome,) = run_plans([plan], device, concurrent)
    if isinstance(outcome, Exception):
        raise outcome
    return outcome


def run_case(module, concurrent: int | None = None, **arguments):
    """``module.run(**arguments)``, with the runs of a case that is several (one with a ``plan``:
    the runner's sweep) stepping ``concurrent`` at a time (:func:`drive_plan`)."""
    if hasattr(module, "plan"):
        return drive_plan(module.plan(**arguments), arguments.get("device", "cpu"), concurrent)
    return module.run(**arguments)


def check_number(name: str, value, unit: str, minimum: float = 0.0, inclusive: bool = False) -> float:
    """A finite number above ``minimum`` (at or above it if ``inclusive``), as a float.

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : float
        The value given.
    unit : str
        Its unit, for the message (e.g. ``"s"``, ``"-"``).
    minimum : float, optional
        Lower bound.
    inclusive : bool, optional
        Whether ``minimum`` itself is allowed.

    Raises
    ------
    VerifyInputError
        Naming the option, for a value that is not a number, not finite or out of range.

    Examples
    --------
    >>> check_number("alpha", 0, "-", inclusive=True)
    0.0
    >>> check_number("t_end", -1.0, "s")
    Traceback (most recent call last):
    ...
    pelton_app.cases.result.VerifyInputError: t_end must be a finite number > 0 [s] (got -1.0)
    """
    from pelton_app.cases.result import VerifyInputError

    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < minimum or (value == minimum and not inclusive):
        raise VerifyInputError(f"{name} must be a finite number {'>=' if inclusive else '>'} {minimum:g} [{unit}] (got {value!r})")
    return float(value)


def layer_means(z, values, dp: float):
    """Means of ``values`` over layers of height ``dp`` in ``z``: (layer-mean z, mean value), for
    profiles in a report (:data:`curves <Prepared>` of a case)."""
    z, values = np.asarray(z, float), np.asarray(values, float)
    layer = np.floor(z / dp).astype(np.int64)
    _, index = np.unique(layer, return_inverse=True)
    counts = np.bincount(index)
    return np.bincount(index, z) / counts, np.bincount(index, values) / counts


def json_number(value):
    """A float, or None for NaN and inf (JSON has neither).

    >>> json_number(2), json_number(float("nan"))
    (2.0, None)
    """
    return float(value) if np.isfinite(value) else None


def curve(name: str, title: str, x_label: str, y_label: str, *series: dict) -> dict:
    """One entry of ``extras["curves"]``: a plot the report draws as it is.

    Each series is ``{"label", "x", "y", "style"}`` with style ``"line"`` or ``"points"``; build
    it with :func:`curve_series`.
    """
    return {"name": name, "title": title, "x_label": x_label, "y_label": y_label, "series": list(series)}


def curve_series(label: str, x, y, style: str = "line") -> dict:
    """A series of a :func:`curve`: finite floats, None where a value is missing (JSON has no NaN)."""
    if style not in ("line", "points"):
        raise ValueError(f"style must be 'line' or 'points', not {style!r}")
    clean = lambda v: [float(a) if a is not None and math.isfinite(a) else None for a in v]
    return {"label": label, "x": clean(x), "y": clean(y), "style": style}
