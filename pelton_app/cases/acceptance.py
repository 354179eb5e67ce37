"""How a case judges a finished run: its :class:`Check` results and its :class:`Acceptance`.

Every case module that can be classified by :mod:`pelton_app.stability` provides ``ACCEPTANCE``,
an :class:`Acceptance`: the tolerance of its own error and its further checks, each computed from
what the case's ``run`` returns (a stored result), so that judging a run needs no re-run. A case
without ``ACCEPTANCE`` (e.g. ``runner``, a sweep of ``bucket-rotating`` runs) is not classified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Check:
    """One check of a finished run.

    Parameters
    ----------
    name : str
        Short name (``error``, ``force``, ``mass``, ``pressure``, ``penetration``, ``at rest``).
    value : float or None
        What was measured (units in ``what``); None where the result holds nothing to check.
    limit : str
        The bound, in words with its number (``"<= 0.15"``).
    passed : bool
        Whether the bound holds.
    what : str
        What the value is, with its unit.
    """

    name: str
    value: float | None
    limit: str
    passed: bool
    what: str

    def line(self):
        """``name = value (limit)``."""
        shown = "n/a" if self.value is None else f"{self.value:.4g}"
        return f"{self.name} = {shown} ({self.limit})"


@dataclass(frozen=True)
class Acceptance:
    """What a case's finished run must satisfy.

    Parameters
    ----------
    error : float or callable
        Largest acceptable value of the case's own error [-], or ``error(result) -> float or
        None`` where it depends on the operating point (None: the error is undefined there and
        the checks judge the run).
    checks : callable
        ``checks(result, settings) -> list of Check``: the case's further checks.
    warnings : callable, optional
        ``warnings(result) -> list of str``: the case's own diagnosis of a result it cannot vouch
        for, recomputed from the stored result for results written before the case reported
        ``warnings`` itself.
    """

    error: object
    checks: object
    warnings: object = None

    def error_limit(self, result):
        """The tolerance of the case's error for ``result`` (None: not judged at this point)."""
        return self.error(result) if callable(self.error) else self.error


def finite_number(value):
    """A finite float, or None (for None, a bool, text, NaN or inf).

    >>> finite_number(2), finite_number(float("nan")), finite_number(True)
    (2.0, None, None)
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def count_zero(name, value, what):
    """A :class:`Check` that a count is zero.

    >>> count_zero("mass", 2, "particles removed [-]").line()
    'mass = 2 (= 0)'
    """
    count = finite_number(value)
    return Check(name, count, "= 0", count == 0, what)


def stored_warnings(result):
    """The warnings a case stored with its result (none before it reported them)."""
    return list(result.get("warnings", []))
