"""Design optimisation: a seeded search of fixed budget over bucket parameters, run on Dask, cached.

:func:`optimise` searches a box of parameters for the best value of an objective: each candidate
is one evaluation (for a bucket, one rotating-bucket SPH run, :class:`BucketObjective`), the
candidates of a batch run in parallel on a Dask client (a LocalCluster, pinned GPU workers or a
scheduler: the cluster options of ``pelton study``), and every finished evaluation is written at
once as one JSON line to ``evaluations.jsonl`` in the cache directory, keyed by the stable hash of
the objective's case and settings (:func:`pelton_app.study.run_key`). A rerun asks the same
candidates, finds them in the store and evaluates nothing again; a larger budget continues from
where the last call stopped.

**The optimiser** is Optuna's tree-structured Parzen estimator (Bergstra et al. 2011, multivariate
form of Falkner et al. 2018, in Optuna: Akiba et al. 2019), driven through its ask-and-tell
interface. Why this one:

* *a budget that is exact*: one trial is one evaluation, so a budget of 30 is 30 SPH runs.
  scipy's ``differential_evolution`` evaluates a population of ``popsize`` x parameters per
  generation (30 in two parameters at the default size, so a budget of 30 would not pass its
  initial population) and polishes with L-BFGS-B after it, which is not a count one can fix;
* *batches for parallel runs*: ask a batch of candidates, run them side by side, tell their values
  in the order asked; the "constant liar" keeps the candidates of one batch apart;
* *few evaluations and noise*: TPE models where the good and the bad candidates lie from the
  history itself and ranks them, so it makes progress with tens of evaluations and a noisy
  objective does not need a gradient or a smooth surrogate;
* *reproducible and replayable*: with the same seed and batch size the k-th candidate depends only
  on the values told before it, so a rerun from the cache is the same search;
* *maintained*: Optuna has regular releases (4.x, 5.x); scikit-optimize, the other usual choice
  for Bayesian optimisation, has had no release since 2021. Optuna's Gaussian-process sampler
  would need PyTorch, which this project does not otherwise install.

The candidates depend on the seed and the batch size, not on the number of workers: the same call
gives the same candidates on one worker or eight GPUs.

**Failed candidates.** A shape that no bucket can have (:class:`geometry.errors.DimensionError`) is
stored with status ``"invalid"``, a run that stops (a health check, a crash) with ``"failed"``,
both with the cause; the optimiser is told the ``penalty`` value for them (so that it learns to
avoid the region), or, with no penalty, that the trial failed (then it only forgets it).

**Compiled kernels.** The engine builds its kernels per :class:`sph.scheme.Scheme`, cached in the
process (``functools.lru_cache`` on each kernel factory) and on disk by Warp. A scheme holds the
spacing, dimension, smoothing length, density, speed of sound (from the jet speed), gravity and the
physics switches, and none of the bucket's geometry. So candidates of one operating point and
resolution share one scheme: the first evaluation in a worker process builds (or loads from
Warp's disk cache) the kernels, every later evaluation in that process reuses them, and a Dask
worker process lives across the tasks it runs.

**Noise.** :func:`scatter` evaluates one candidate several times with a perturbed start (an option
of the case, e.g. the jet's start phase or the simulated time) and gives the run-to-run spread, to
set against the gain the optimiser found.

**Files.** :func:`load_optimisation` reads and checks the TOML file of ``pelton optimise`` (its
format is in :mod:`pelton_app.commands.optimise`) and returns its tables, the
:class:`BucketObjective` and the start design.

References
----------
J. Bergstra, R. Bardenet, Y. Bengio, B. Kégl, "Algorithms for hyper-parameter optimization",
NeurIPS 24, 2011.
S. Falkner, A. Klein, F. Hutter, "BOHB: robust and efficient hyperparameter optimization at scale",
ICML 2018 (multivariate TPE).
T. Akiba, S. Sano, T. Yanase, T. Ohta, M. Koyama, "Optuna: a next-generation hyperparameter
optimization framework", KDD 2019.

Examples
--------
>>> def paraboloid(p):
...     return -(p["x"] - 0.3) ** 2 - (p["y"] + 0.2) ** 2
>>> import tempfile
>>> with tempfile.TemporaryDirectory() as cache:
...     outcome = optimise(paraboloid, {"x": (-1, 1), "y": (-1, 1)}, budget=40, seed=1, cache_dir=cache)
>>> outcome.performed, abs(outcome.best.params["x"] - 0.3) < 0.25
(40, True)
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import os
import socket
import time
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from pelton_app.study import PIN_VARIABLE, ResultStore, flatten, run_key

EVALUATIONS_FILE = "evaluations.jsonl"
"""Name of the evaluation store in the cache directory (one JSON line per finished evaluation)."""
BUCKET_CASE = "bucket-rotating"
"""The verification case that evaluates a bucket: one bucket turning through a jet."""
BUCKET_PARAMETERS = ("inlet_radius", "main_radius", "outlet_radius", "inlet_turn", "exit_angle", "wall_thickness", "length", "width", "inlet_angle")
"""Fields of :class:`geometry.bucket.ThreeCylinderBucket` an optimisation may vary (lengths [m], angles [deg])."""
BUCKET_MEASURES = ("efficiency", "torque_nm", "outflow_angle_deg")
"""Extras of the bucket case's result that an evaluation keeps as its measures, with its run's size and time."""
BUCKET_OBJECTIVES = ("efficiency", "torque_nm")
"""Measures a bucket optimisation may maximise: hydraulic efficiency [-] or mean torque [N m]."""


class OptimiseInputError(ValueError):
    """Bounds, a start or a budget that cannot be searched; the message names the parameter."""


class OptimiseError(RuntimeError):
    """An optimisation that cannot go on (every evaluation of its first batch failed)."""


class InvalidCandidate(ValueError):
    """A candidate that no design can have; stored with status ``"invalid"`` and its cause."""


class EvaluationStore(ResultStore):
    """The JSON-lines store of finished evaluations: :class:`pelton_app.study.ResultStore` in ``evaluations.jsonl``.

    Parameters
    ----------
    out : path-like
        Cache directory (created on the first write).
    """

    def __init__(self, out):
        self.path = Path(out) / EVALUATIONS_FILE


@dataclass(frozen=True)
class FunctionObjective:
    """A plain function of the parameters as an objective (analytic test functions, surrogates).

    Parameters
    ----------
    function : callable
        ``function(params, **options) -> float``; it runs on a Dask worker, so it must be
        importable or picklable there.
    name : str, optional
        Namespace of its cache keys; the function's module and name if not given.
    direction : {"maximize", "minimize"}, optional
        Whether larger or smaller values are better.
    options : dict, optional
        Keyword arguments passed on to the function and made part of the key (a perturbation of
        :func:`scatter`).
    """

    function: Callable
    name: str | None = None
    direction: str = "maximize"
    options: dict = field(default_factory=dict)

    @property
    def case(self):
        """Namespace of the keys: the name, or ``module.qualname`` of the function."""
        return self.name or f"{self.function.__module__}.{self.function.__qualname__}"

    def settings(self, params):
        """What identifies an evaluation: the parameters and the options."""
        return {**params, **flatten(self.options, "option.")}

    def replica(self, **changes):
        """The same objective with some options changed (a perturbed start)."""
        return dataclasses.replace(self, options={**self.options, **changes})

    def __call__(self, params):
        """Evaluate: ``{"value": function(params, **options)}``."""
        return {"value": float(self.function(params, **self.options))}

    def value(self, measures):
        """The objective value of an evaluation's measures."""
        return measures["value"]


@dataclass(frozen=True)
class BucketObjective:
    """A bucket's hydraulic efficiency (or torque) from one rotating-bucket SPH run.

    An evaluation builds the preset bucket with the candidate's dimensions (validated by
    :class:`geometry.bucket.ThreeCylinderBucket`) and runs
    ``get_case("bucket-rotating").run(dp=dp, dim=dim, device=device, preset=preset,
    bucket=params, phi=phi, jet_speed=jet_speed, jet_diameter=jet_diameter, **options)``.

    Parameters
    ----------
    phi : float
        Speed ratio u / V_j of the bucket's pitch-circle speed to the jet [-].
    jet_speed : float
        Jet velocity V_j [m/s].
    jet_diameter : float
        Jet diameter d_j [m] (the slot width in 2D); the double-cup preset is scaled to it (the
        Klemetsen preset is the rig's bucket, for its jet of 37 mm).
    dp : float
        Particle spacing [m].
    dim : {2, 3}, optional
        2 for the bucket's profile, 3 for the bucket.
    preset : str, optional
        Bucket the candidates modify (:data:`geometry.bucket.PRESETS`).
    metric : str, optional
        Measure to maximise, one of :data:`BUCKET_OBJECTIVES`.
    device : str, optional
        Warp device of the runs; not part of the cache key (as in ``pelton study``).
    options : dict, optional
        Further keyword arguments of the case's ``run`` (simulated time, physics, a start
        perturbation), part of the key.
    case : str, optional
        The case that runs a bucket.
    """

    phi: float
    jet_speed: float
    jet_diameter: float
    dp: float
    dim: int = 2
    preset: str = "double-cup"
    metric: str = "efficiency"
    device: str = "cpu"
    options: dict = field(default_factory=dict)
    case: str = BUCKET_CASE

    direction = "maximize"

    def __post_init__(self):
        from geometry.bucket import PRESETS

        if self.preset not in PRESETS:
            raise OptimiseInputError(f"unknown bucket preset {self.preset!r}: known presets are {', '.join(PRESETS)}")
        if self.metric not in BUCKET_OBJECTIVES:
            raise OptimiseInputError(f"unknown objective {self.metric!r}: use one of {', '.join(BUCKET_OBJECTIVES)}")

    def bucket(self, params):
        """The preset bucket with the dimensions ``params`` (:class:`geometry.errors.DimensionError` if none can have them)."""
        from geometry.bucket import PRESETS

        unknown = set(params) - set(BUCKET_PARAMETERS)
        if unknown:
            raise OptimiseInputError(f"unknown bucket parameter {sorted(unknown)[0]!r}: use {', '.join(BUCKET_PARAMETERS)}")
        factory = PRESETS[self.preset]
        scaled = "jet_diameter" in inspect.signature(factory).parameters  # the Klemetsen rig has its own jet
        return dataclasses.replace(factory(self.jet_diameter) if scaled else factory(), **params)

    def start(self, names):
        """The preset's values of the parameters ``names``: the design an optimisation starts from."""
        preset = self.bucket({})
        return {name: float(getattr(preset, name)) for name in names}

    def settings(self, params):
        """What identifies an evaluation: operating point, resolution, preset, dimensions, options (flat, dotted)."""
        fixed = {"dp": self.dp, "dim": self.dim, "preset": self.preset, "phi": self.phi, "jet_speed": self.jet_speed, "jet_diameter": self.jet_diameter}
        return {**fixed, **flatten({"bucket": dict(params)}), **flatten(self.options)}

    def replica(self, **changes):
        """The same objective with fields (``phi`` ...) or case options (a start perturbation) changed."""
        names = {f.name for f in dataclasses.fields(self)}
        fields = {k: v for k, v in changes.items() if k in names}
        options = {k: v for k, v in changes.items() if k not in names}
        return dataclasses.replace(self, **fields, options={**self.options, **options})

    def __call__(self, params):
        """Run the candidate; the measures (:data:`BUCKET_MEASURES`, run size and times) and the whole result."""
        import warp as wp

        from geometry.errors import GeometryError

        wp.config.log_level = wp.LOG_WARNING
        from pelton_app.cases import get_case

        try:
            self.bucket(params)
            result = get_case(self.case).run(
                dp=self.dp, dim=self.dim, device=self.device, preset=self.preset, bucket=dict(params),
                phi=self.phi, jet_speed=self.jet_speed, jet_diameter=self.jet_diameter, **self.options,
            )
        except GeometryError as exc:
            raise InvalidCandidate(str(exc)) from None
        extras = result.extras
        missing = [k for k in BUCKET_MEASURES if k not in extras]
        if missing:
            raise KeyError(f"the {self.case} result has no {', '.join(missing)}")
        measures = {k: float(extras[k]) for k in BUCKET_MEASURES}
        measures.update(wall_s=float(result.wall_s), particles=int(result.particles), steps=int(result.steps), device=result.device)
        return {**measures, "result": result.to_dict()}

    def value(self, measures):
        """The objective value of an evaluation's measures: the chosen metric."""
        return measures[self.metric]


def as_objective(objective):
    """An objective object as is; a plain callable as a :class:`FunctionObjective` (maximised)."""
    if all(hasattr(objective, a) for a in ("case", "settings", "value", "direction")):
        return objective
    if callable(objective):
        return FunctionObjective(objective)
    raise OptimiseInputError(f"not an objective: {objective!r}")


def evaluate(objective, params):
    """Evaluate one candidate; the task a Dask worker executes.

    Parameters
    ----------
    objective : FunctionObjective or BucketObjective
        What to evaluate.
    params : dict
        The candidate, parameter name -> value.

    Returns
    -------
    dict
        ``status`` (``"ok"``, ``"invalid"`` or ``"failed"``), ``measures`` (what the objective
        returned) or ``cause`` (``"ExceptionType: message"``), ``elapsed_s`` [s], ``worker``
        (host:pid) and, on a worker pinned to a GPU, ``gpu``. Exceptions are returned, not raised.
    """
    start = time.perf_counter()
    record = {"worker": f"{socket.gethostname()}:{os.getpid()}"}
    if PIN_VARIABLE in os.environ:
        record["gpu"] = os.environ[PIN_VARIABLE]
    try:
        measures = objective(params)
        value = objective.value(measures)
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise ValueError(f"objective value {value!r} is not a finite number")
        record.update(status="ok", measures=measures)
    except InvalidCandidate as exc:
        record.update(status="invalid", cause=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # every failure of a candidate is data of the optimisation
        record.update(status="failed", cause=f"{type(exc).__name__}: {exc}")
    record["elapsed_s"] = time.perf_counter() - start
    return record


@dataclass
class Evaluation:
    """One candidate of an optimisation, in the order the optimiser asked for it.

    Parameters
    ----------
    number : int
        Position in the search (0 is the start design when one was given).
    key : str
        Cache key (:func:`pelton_app.study.run_key` of the objective's case and settings).
    params : dict
        The candidate.
    status : str
        ``"ok"``, ``"invalid"`` or ``"failed"``.
    value : float or None
        Objective value (None unless ok).
    cached : bool
        Taken from the store, not evaluated by this call.
    record : dict
        The stored record (measures or cause, times, worker).
    """

    number: int
    key: str
    params: dict
    status: str
    value: float | None
    cached: bool
    record: dict


@dataclass
class Outcome:
    """What a call of :func:`optimise` found and did.

    Parameters
    ----------
    evaluations : list of Evaluation
        In search order; ``budget`` of them.
    direction : str
        ``"maximize"`` or ``"minimize"``.
    performed : int
        Evaluations run by this call (the others came from the store).
    out : pathlib.Path
        Cache directory.
    """

    evaluations: list
    direction: str
    performed: int
    out: Path

    @property
    def cached(self):
        """Evaluations taken from the store."""
        return sum(e.cached for e in self.evaluations)

    @property
    def ok(self):
        """Evaluations with a value."""
        return [e for e in self.evaluations if e.status == "ok"]

    @property
    def best(self):
        """The evaluation with the best value (None if none has one)."""
        ok = self.ok
        if not ok:
            return None
        pick = max if self.direction == "maximize" else min
        return pick(ok, key=lambda e: e.value)

    def best_so_far(self):
        """Best value after each evaluation (None before the first with a value)."""
        pick = max if self.direction == "maximize" else min
        best, trace = None, []
        for e in self.evaluations:
            if e.status == "ok":
                best = e.value if best is None else pick(best, e.value)
            trace.append(best)
        return trace


def _check_bounds(bounds):
    """Bounds as name -> (lo, hi) floats with lo < hi."""
    if not isinstance(bounds, dict) or not bounds:
        raise OptimiseInputError("bounds must name at least one parameter: {name: (lo, hi)}")
    checked = {}
    for name, pair in bounds.items():
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise OptimiseInputError(f"bounds of {name!r} must be two numbers [lo, hi], got {pair!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise OptimiseInputError(f"bounds of {name!r} must be finite with lo < hi, got [{lo:g}, {hi:g}]")
        checked[name] = (lo, hi)
    return checked


def _check_start(start, bounds):
    """The start design, inside the bounds and naming exactly their parameters."""
    if set(start) != set(bounds):
        raise OptimiseInputError(f"the start names {sorted(start)}, the bounds {sorted(bounds)}")
    for name, (lo, hi) in bounds.items():
        if not lo <= start[name] <= hi:
            raise OptimiseInputError(f"the start design's {name} = {start[name]:g} lies outside its bounds [{lo:g}, {hi:g}]")
    return {name: float(start[name]) for name in bounds}


def evaluate_all(jobs, client=None, cache_dir=".", resources=None, retry_failed=False, on_record=None):
    """Evaluate candidates that are not in the store, in parallel on a Dask client, storing each as it finishes.

    Parameters
    ----------
    jobs : list of (objective, params)
        The candidates; two with one key are evaluated once.
    client : distributed.Client or None, optional
        Cluster to run on; None evaluates here, one after the other.
    cache_dir : path-like, optional
        Directory of the store.
    resources : dict or None, optional
        Dask worker resources of each evaluation, e.g. ``{"GPU": 1}``.
    retry_failed : bool, optional
        Evaluate again the stored candidates that failed (not the invalid ones).
    on_record : callable, optional
        ``on_record(record)`` after each new record is stored.

    Returns
    -------
    records : dict
        Key -> stored record, for every job.
    performed : set of str
        The keys evaluated by this call.
    """
    from distributed import as_completed

    store = EvaluationStore(cache_dir)
    stored = store.load()
    records, todo = {}, {}
    for objective, params in jobs:
        key = run_key(objective.case, objective.settings(params))
        record = stored.get(key)
        if record is not None and not (retry_failed and record["status"] == "failed"):
            records[key] = record
        else:
            todo.setdefault(key, (objective, params))

    def finish(key, outcome):
        objective, params = todo[key]
        record = {"key": key, "case": objective.case, "settings": objective.settings(params), "params": dict(params), "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), **outcome}
        store.append(record)
        records[key] = record
        if on_record is not None:
            on_record(record)

    if client is None:
        for key, (objective, params) in todo.items():
            finish(key, evaluate(objective, params))
    elif todo:
        futures = {client.submit(evaluate, objective, params, pure=False, resources=resources): key for key, (objective, params) in todo.items()}
        for future in as_completed(futures):
            try:
                outcome = future.result()
            except Exception as exc:  # the worker died or the task could not be run
                outcome = {"status": "failed", "cause": f"{type(exc).__name__}: {exc}"}
            finish(futures[future], outcome)
    return records, set(todo)


def _sampler(seed, startup):
    """Optuna's multivariate TPE with the constant liar, seeded, after ``startup`` random candidates."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=startup, multivariate=True, constant_liar=True)


def optimise(objective, bounds, budget, seed, client=None, cache_dir=".", *, batch=4, start=None, penalty=None, startup=10, resources=None, retry_failed=False, on_evaluation=None):
    """Search the box ``bounds`` for the best objective value with ``budget`` evaluations.

    Parameters
    ----------
    objective : BucketObjective, FunctionObjective or callable
        What one candidate scores: an objective object, or a plain function
        ``f(params) -> float`` (maximised).
    bounds : dict
        Parameter name -> ``(lo, hi)``, the box searched (units of the parameter).
    budget : int
        Evaluations in all, the start design included; those already stored are not run again.
    seed : int
        Seed of the optimiser: the same seed, batch and bounds ask the same candidates.
    client : distributed.Client or None, optional
        Dask cluster that evaluates the candidates of a batch in parallel; None evaluates them
        here, one after the other.
    cache_dir : path-like, optional
        Directory of the store ``evaluations.jsonl``.
    batch : int, optional
        Candidates asked for at a time and evaluated side by side; it shapes the search (it is
        part of what the seed reproduces), the number of workers does not.
    start : dict or None, optional
        The design to evaluate first (e.g. the preset bucket), inside the bounds.
    penalty : float or None, optional
        Value told to the optimiser for an invalid or failed candidate (for an efficiency, 0); None
        tells it that the trial failed, so that it is left out of the model.
    startup : int, optional
        Candidates drawn at random (uniform in the box, seeded) before TPE models the history;
        Optuna's default. Like the seed and the batch it shapes the search, so it does not follow
        the budget: a larger budget continues the same search.
    resources : dict or None, optional
        Dask worker resources of each evaluation, e.g. ``{"GPU": 1}``.
    retry_failed : bool, optional
        Evaluate again the stored candidates that failed.
    on_evaluation : callable, optional
        ``on_evaluation(evaluation, budget)`` for each evaluation, in search order.

    Returns
    -------
    Outcome

    Raises
    ------
    OptimiseInputError
        For empty or reversed bounds, a start outside them, a budget or batch below 1.
    OptimiseError
        If every candidate of the first batch failed (a setting that no run can have, not a shape).
    """
    import optuna
    from optuna.distributions import FloatDistribution
    from optuna.trial import TrialState

    objective = as_objective(objective)
    bounds = _check_bounds(bounds)
    if not isinstance(budget, int) or budget < 1:
        raise OptimiseInputError(f"budget must be a whole number >= 1, got {budget!r}")
    if not isinstance(batch, int) or batch < 1:
        raise OptimiseInputError(f"batch must be a whole number >= 1, got {batch!r}")
    distributions = {name: FloatDistribution(lo, hi) for name, (lo, hi) in bounds.items()}
    study = optuna.create_study(direction=objective.direction, sampler=_sampler(seed, startup))
    if start is not None:
        study.enqueue_trial(_check_start(start, bounds))
    evaluations, performed = [], 0
    while len(evaluations) < budget:
        trials = [study.ask(distributions) for _ in range(min(batch, budget - len(evaluations)))]
        candidates = [{name: float(t.params[name]) for name in bounds} for t in trials]
        records, new = evaluate_all([(objective, p) for p in candidates], client, cache_dir, resources, retry_failed)
        performed += len(new)
        for trial, params in zip(trials, candidates):
            key = run_key(objective.case, objective.settings(params))
            record = records[key]
            value = objective.value(record["measures"]) if record["status"] == "ok" else None
            if value is not None:
                study.tell(trial, value)
            elif penalty is not None:
                study.tell(trial, float(penalty))
            else:
                study.tell(trial, state=TrialState.FAIL)
            evaluation = Evaluation(len(evaluations), key, params, record["status"], value, key not in new, record)
            evaluations.append(evaluation)
            if on_evaluation is not None:
                on_evaluation(evaluation, budget)
        if len(evaluations) == len(trials) and all(e.status == "failed" for e in evaluations):
            raise OptimiseError(f"every evaluation of the first batch failed, e.g. {evaluations[0].record['cause']}")
    return Outcome(evaluations, objective.direction, performed, Path(cache_dir))


@dataclass
class Scatter:
    """Run-to-run scatter of one candidate under perturbed starts.

    Parameters
    ----------
    params : dict
        The candidate.
    replicas : list of dict
        The perturbation of each run (case options).
    values : list of float or None
        Objective value of each replica (None where it failed).
    """

    params: dict
    replicas: list
    values: list

    @property
    def ok(self):
        """The values of the replicas that finished."""
        return [v for v in self.values if v is not None]

    @property
    def mean(self):
        """Mean value of the finished replicas (NaN if none)."""
        ok = self.ok
        return sum(ok) / len(ok) if ok else math.nan

    @property
    def std(self):
        """Sample standard deviation of the finished replicas (n − 1; NaN for fewer than two)."""
        ok = self.ok
        if len(ok) < 2:
            return math.nan
        mean = self.mean
        return math.sqrt(sum((v - mean) ** 2 for v in ok) / (len(ok) - 1))

    def summary(self):
        """JSON-serialisable: replicas, values, mean, std."""
        return {"params": self.params, "replicas": self.replicas, "values": self.values, "mean": self.mean, "std": self.std}


def scatter(objective, params, replicas, client=None, cache_dir=".", resources=None):
    """Evaluate one candidate once per perturbed start and give the spread of its value.

    An SPH objective is noisy: the particles that reach the bucket, and so the passage-mean
    torque, change with where the jet starts against the bucket's phase, or with how many
    passages a run averages. Evaluating one candidate under several such perturbations measures
    the scatter that an improvement must exceed to be one.

    Parameters
    ----------
    objective : BucketObjective or FunctionObjective
        Its ``replica(**changes)`` makes the perturbed objective (a case option such as the jet's
        start phase, or ``t_end``).
    params : dict
        The candidate.
    replicas : list of dict
        One dict of changes per run, e.g. ``[{"t_end": 0.2}, {"t_end": 0.25}, {"t_end": 0.3}]``.
    client, cache_dir, resources
        As :func:`optimise`; the replicas are cached under their own keys.

    Returns
    -------
    Scatter
    """
    objectives = [objective.replica(**changes) for changes in replicas]
    records, _ = evaluate_all([(o, params) for o in objectives], client, cache_dir, resources)
    values = []
    for o in objectives:
        record = records[run_key(o.case, o.settings(params))]
        values.append(o.value(record["measures"]) if record["status"] == "ok" else None)
    return Scatter(dict(params), [dict(r) for r in replicas], values)


# -- optimisation files (``pelton optimise FILE.toml``) ---------------------------------------


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False)


class OptimiseTable(_Table):
    """``[optimise]``: what is searched for, how long, from where."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    case: str = "bucket-rotating"
    description: str = ""
    objective: Literal["efficiency", "torque_nm"] = "efficiency"
    budget: int = Field(ge=1)
    seed: int = 0
    batch: int = Field(default=4, ge=1)
    preset: Literal["double-cup", "klemetsen"] = "double-cup"
    penalty: float | None = 0.0


class OperatingTable(_Table):
    """``[operating]``: the operating point and the resolution of every evaluation."""

    phi: float = Field(gt=0.0, lt=1.0)
    jet_speed: float = Field(gt=0.0)
    jet_diameter: float = Field(gt=0.0)
    dp: float = Field(gt=0.0)
    dim: Literal[2, 3] = 2


class CurveTable(_Table):
    """``[curve]``: speed ratios at which the best design is run again."""

    phi: list[float] = Field(min_length=2)

    @field_validator("phi")
    @classmethod
    def _inside(cls, values):
        if not all(0.0 <= v < 1.0 for v in values):
            raise ValueError("every phi must lie in [0, 1)")
        return values


class ScatterTable(_Table):
    """``[scatter]``: a case option and its values, one replica run each."""

    option: str = Field(min_length=1)
    values: list = Field(min_length=2)


class OptimisationFile(_Table):
    """A whole optimisation file."""

    optimise: OptimiseTable
    parameters: dict[str, tuple[float, float]] = Field(min_length=1)
    operating: OperatingTable
    options: dict = Field(default_factory=dict)
    curve: CurveTable | None = None
    scatter: ScatterTable | None = None


class OptimisationFileError(ValueError):
    """An optimisation file that cannot be run; the message names the file and the key."""


def load_optimisation(path):
    """Read and validate an optimisation file.

    Returns
    -------
    spec : OptimisationFile
    objective : BucketObjective
        On the CPU; ``objective.replica(device=...)`` moves it.
    start : dict
        The preset's values of the parameters (the first evaluation).

    Raises
    ------
    OptimisationFileError
        One line naming the file and the key: unreadable, not TOML, a missing or unknown key, a
        value out of range, a parameter that is not a bucket dimension, bounds not ``lo < hi``,
        a preset outside the bounds, an unknown case or case option.
    """
    from pelton_app.cases import VerifyInputError, get_case

    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise OptimisationFileError(f"cannot read optimisation file {str(path)!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise OptimisationFileError(f"{path.name} is not valid TOML: {exc}") from None
    try:
        spec = OptimisationFile.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "file"
        raise OptimisationFileError(f"{path.name}: {where}: {first['msg']}") from None
    for name, (lo, hi) in spec.parameters.items():
        if name not in BUCKET_PARAMETERS:
            raise OptimisationFileError(f"{path.name}: parameters.{name} is not a bucket dimension: use {', '.join(BUCKET_PARAMETERS)}")
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise OptimisationFileError(f"{path.name}: parameters.{name} must be [lo, hi] with lo < hi, got [{lo:g}, {hi:g}]")
    try:
        module = get_case(spec.optimise.case)
    except VerifyInputError as exc:
        raise OptimisationFileError(f"{path.name}: optimise.case: {exc}") from None
    taken = inspect.signature(module.run).parameters
    open_ended = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in taken.values())
    extra = list(spec.options) + ([spec.scatter.option] if spec.scatter else [])
    for name in extra:
        if name in ("device", "dp", "dim", "preset", "bucket", "phi", "jet_speed", "jet_diameter"):
            raise OptimisationFileError(f"{path.name}: {name!r} is set by [operating], [parameters] or --device, not as a case option")
        if name not in taken and not open_ended:
            raise OptimisationFileError(f"{path.name}: unknown option {name!r} of case {spec.optimise.case!r}: it takes {', '.join(taken)}")
    op = spec.operating
    objective = BucketObjective(phi=op.phi, jet_speed=op.jet_speed, jet_diameter=op.jet_diameter, dp=op.dp, dim=op.dim, preset=spec.optimise.preset, metric=spec.optimise.objective, options=dict(spec.options), case=spec.optimise.case)
    start = objective.start(list(spec.parameters))
    for name, (lo, hi) in spec.parameters.items():
        if not lo <= start[name] <= hi:
            raise OptimisationFileError(f"{path.name}: parameters.{name}: the {spec.optimise.preset} preset's {start[name]:g} (the start design) lies outside [{lo:g}, {hi:g}]")
    return spec, objective, start
