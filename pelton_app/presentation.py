"""What a run's report leads with, and in which units: the case's headline and its verdict.

A case module may declare, as data,

``QUANTITIES``
    result key or time-series column -> ``(unit, per_span)``: the unit as pint text (``"N*m"``,
    ``"deg"``, ``""`` for a pure number) and whether a 2D run's value is per metre of span
    (forces, torques, powers, flow rates of a section: the engine's 2D loads are per metre of the
    third direction);
``HEADLINE``
    the rows the report opens with: ``(key, words, reference key or number or None, the
    reference in words)``;
``MAIN_CHART``
    the name of the result curve the headline shows;
``ERROR_FORMAT``
    how its ``error`` reads: ``{"relative": True}`` (a fraction of the reference, the default) or
    ``{"relative": False, "unit": pint text, "label": words}`` (an absolute difference in the
    metric's own unit, e.g. of a pressure coefficient);
``TIME_UNIT``
    the unit of its ``run.t_end`` and ``run.output_every`` (``"s"`` if it declares none);
``VERDICT_CASE``
    the case whose acceptance judges its runs, where that is another's (the ``runner``'s single
    operating point is a ``bucket-rotating`` run).

:func:`describe` turns them, the run's space dimension and its settings into the summary's
``presentation`` and ``verdict`` entries that :mod:`reports.html` shows (that module's
description gives their form). The verdict is :func:`pelton_app.stability.classify`'s, so that
the report and the stability matrix judge a run alike.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping

from reports.quantities import SPAN_UNIT

SETTING_UNITS = {
    "geometry.bucket": "",
    "geometry.n_buckets": "",
    "geometry.pitch_ratio": "",
    "geometry.sector": "",
    "geometry.turning": "deg",
    "jet.speed": "m/s",
    "jet.diameter": "m",
    "motion.phi": "",
    "motion.rpm": "rpm",
    "physics.alpha": "",
    "physics.c0_factor": "",
    "resolution.dp": "m",
    "resolution.dim": "",
    "run.snapshot_every": "",
    "run.checkpoint_every": "",
}
"""Units (pint text) of the numeric case-file keys (``pelton cases keys`` says them in words);
``run.t_end`` and ``run.output_every`` are in the case's ``TIME_UNIT``, ``[physics]`` overrides
and ``[effective_physics]`` in the units :class:`sph.Physics` documents."""

TIMED_KEYS = ("run.t_end", "run.output_every")
"""Case-file keys in the case's own time unit."""


def units(module, dim: int) -> dict:
    """Result key or column -> pint unit text for a run of ``module`` in ``dim`` dimensions.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> case = SimpleNamespace(QUANTITIES={"torque_nm": ("N*m", True), "phi": ("", False)})
    >>> units(case, 2), units(case, 3)["torque_nm"]
    ({'torque_nm': 'N*m/m_span', 'phi': ''}, 'N*m')
    """
    stated = {}
    for name, (unit, per_span) in getattr(module, "QUANTITIES", {}).items():
        stated[name] = f"{unit or '1'}/{SPAN_UNIT}" if per_span and dim == 2 else unit
    return stated


@functools.cache
def physics_units() -> dict:
    """:class:`sph.Physics` setting (dotted for the viscosity and density-diffusion tables) ->
    pint unit text, read from the units its numpydoc parameters state in brackets (``[m/s]``,
    ``[-]``); settings that state none are left out."""
    from sph.settings import ArtificialViscosity, DensityDiffusion, LaminarViscosity, Physics

    found = {}
    for prefix, cls in (("", Physics), ("viscosity.", ArtificialViscosity), ("viscosity.", LaminarViscosity),
                        ("density_diffusion.", DensityDiffusion)):
        for name, text in _parameters(cls.__doc__ or "").items():
            bracket = re.search(r"\[([^\]]+)\]", text)
            if bracket:
                unit = bracket.group(1).strip()
                found[prefix + name] = "" if unit == "-" else unit.replace("^", "**")
    return found


def _parameters(doc: str) -> dict:
    """Parameter name -> its description, from a numpydoc ``Parameters`` section."""
    lines = doc.splitlines()
    described, name = {}, None
    inside = False
    for line in lines:
        stripped = line.strip()
        if stripped == "Parameters":
            inside = True
            continue
        if not inside or set(stripped) == {"-"}:
            continue
        if stripped and not line.startswith(" " * 8) and line.startswith(" " * 4):
            match = re.match(r"\s{4}(\w+)\s*:", line)
            if match is None:
                break  # the next section
            name = match.group(1)
            described[name] = ""
        elif name is not None:
            described[name] += " " + stripped
    return described


def settings_units(module) -> dict:
    """Dotted setting -> pint unit text for the resolved case of ``module``: the case-file keys
    (:data:`SETTING_UNITS`, the case's ``TIME_UNIT``), the ``[physics]`` overrides and the
    ``[effective_physics]`` record (:func:`physics_units`)."""
    stated = dict(SETTING_UNITS)
    time_unit = getattr(module, "TIME_UNIT", "s")
    stated.update({key: time_unit for key in TIMED_KEYS})
    for name, unit in physics_units().items():
        stated[f"effective_physics.{name}"] = unit
        stated.setdefault(f"physics.{name}", unit)
    return stated


def headline(module) -> list:
    """The case's ``HEADLINE`` as the report's rows (empty for a case that declares none).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> headline(SimpleNamespace(HEADLINE=(("efficiency", "η", "euler_efficiency", "Euler"), ("phi", "φ", None, ""), ("r", "ratio", 1.0, "one"))))
    [{'name': 'efficiency', 'label': 'η', 'reference': 'euler_efficiency', 'against': 'Euler'}, {'name': 'phi', 'label': 'φ'}, {'name': 'r', 'label': 'ratio', 'reference_value': 1.0, 'against': 'one'}]
    """
    rows = []
    for name, label, reference, against in getattr(module, "HEADLINE", ()):
        row = {"name": name, "label": label}
        if isinstance(reference, str):
            row.update(reference=reference, against=against)
        elif reference is not None:
            row.update(reference_value=float(reference), against=against)
        rows.append(row)
    return rows


def verdict(kind: str, result: Mapping, settings: Mapping) -> dict | None:
    """How the case judges a finished run (:func:`pelton_app.stability.classify`), as
    ``{"status", "reason"}``; None for a case without an ``ACCEPTANCE`` or an empty result.

    A case whose checks cannot read the result gets the status ``"not judged"`` with the reason,
    so that the finished run's summary is written whatever its checks do.

    Examples
    --------
    >>> verdict("bucket-static", {"case": "bucket-static", "error": 0.1}, {})["status"]  # no dim: its checks cannot judge it
    'not judged'
    """
    from pelton_app.stability import StabilityInputError, classify

    if not result:
        return None
    try:
        judged = classify({"case": kind, "status": "ok", "result": dict(result), "settings": dict(settings)})
    except StabilityInputError:
        return None
    except Exception as exc:  # a case's checks must not lose the run they judge; the reason is recorded
        return {"status": "not judged", "reason": f"the case's checks could not read the result ({type(exc).__name__}: {exc})"}
    return {"status": judged.status, "reason": judged.reason}


def describe(module, kind: str, result: Mapping, settings: Mapping, dim: int) -> dict:
    """The summary's ``presentation`` and ``verdict`` of a run.

    Parameters
    ----------
    module
        The case module (its ``QUANTITIES``, ``HEADLINE``, ``MAIN_CHART``, ``ERROR_FORMAT``,
        ``TIME_UNIT``).
    kind : str
        The case's name.
    result : mapping
        The run's result (empty for a run that did not finish).
    settings : mapping
        The case's keyword settings as the case resolved them (``Prepared.settings``), for the
        checks of the verdict.
    dim : int
        The run's space dimension.

    Returns
    -------
    dict
        ``{"presentation": {...}, "verdict": {...} or None}``.
    """
    return {
        "presentation": {
            "headline": headline(module),
            "units": units(module, dim),
            "error": dict(getattr(module, "ERROR_FORMAT", {"relative": True})),
            "main_chart": getattr(module, "MAIN_CHART", None),
            "settings_units": settings_units(module),
        },
        "verdict": verdict(getattr(module, "VERDICT_CASE", kind), result, settings),
    }


def of_run(case, prepared, result: Mapping) -> dict:
    """:func:`describe` for a run of ``pelton simulate``: the case file's case, its
    :class:`~pelton_app.cases.case.Prepared` run and its result (empty if it did not finish)."""
    return describe(case.module, case.kind, result, prepared.settings, prepared.scene.dim)
