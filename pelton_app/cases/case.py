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
"""

from __future__ import annotations

import math
import os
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
    """Run a prepared case to its end and summarise it.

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
    """
    from sph import Solver

    solver = Solver(prepared.scene, prepared.physics, device=device) if solver is None else solver
    series = Series() if series is None else series
    for target in write_instants(prepared.t_end, prepared.output_every)[len(series):]:
        solver.run(target)
        if solver.stop_requested:
            raise Interrupted(f"stopped at t = {solver.time:.6g} s, before the write instant {target:.6g} s")
        series.append(prepared.sample(solver))
        if on_output is not None:
            on_output(solver, series)
    return prepared.summarise(solver, series)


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
