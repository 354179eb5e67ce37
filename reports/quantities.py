"""Names with units: ``force_y_N`` is the quantity "force y" in newtons.

A run states the units of its quantities where it can: a mapping of name -> unit text that the
units library pint parses (``"N*m/m_span"``), so that a 2D run's torque reads N·m/m (per metre of
span, the unit :data:`SPAN_UNIT` that pint keeps apart from the metre so that it does not
cancel) while a 3D run's reads N·m. :func:`quantity` takes such a unit when the mapping has one
and :func:`unit_text` prints it. For the names a run states no unit for, the unit comes from the
name, as below.

Every column of a run's time series and every scalar of its results carries its unit as the last
part of its name, after an underscore (``t_s``, ``torque_Nm``, ``jet_velocity_m_s``,
``p_stagnation_rhoU2``). :func:`split_unit` takes a name apart into a readable label and a unit
for axes and tables; a name without a known unit suffix is a dimensionless number (``-``).
Matching is case-insensitive, so ``power_w`` and ``torque_nm`` of ``pelton design`` read as W
and N m too; a temperature is ``_c`` or ``_degc`` (°C).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import NamedTuple

import pint

UNITS = {
    "kg_m3": "kg/m³",
    "m3_s": "m³/s",
    "m2_s": "m²/s",
    "m_s2": "m/s²",
    "rad_s": "rad/s",
    "kg_s": "kg/s",
    "n_m": "N m",
    "m_s": "m/s",
    "rhou2": "ρU²",
    "rhou": "ρU",
    "nm": "N m",
    "pa": "Pa",
    "kpa": "kPa",
    "mpa": "MPa",
    "n": "N",
    "w": "W",
    "kw": "kW",
    "j": "J",
    "kg": "kg",
    "mm": "mm",
    "m2": "m²",
    "m3": "m³",
    "m": "m",
    "s": "s",
    "hz": "Hz",
    "rpm": "rpm",
    "deg": "°",
    "degc": "°C",
    "c": "°C",
    "rad": "rad",
    "pct": "%",
}
"""Unit suffixes (lower case, longest tried first) and how they are printed."""

DIMENSIONLESS = "-"
"""The unit printed for a name without a unit suffix."""


class Quantity(NamedTuple):
    """A name taken apart: ``label`` in words and its printed ``unit``."""

    label: str
    unit: str

    @property
    def axis_label(self) -> str:
        """``label [unit]`` for a plot axis."""
        return f"{self.label} [{self.unit}]"


_SUFFIXES = sorted(UNITS, key=lambda s: (-s.count("_"), -len(s)))


NAMED = {
    "dp": Quantity("particle spacing dp", "m"),
    "dim": Quantity("space dimension", "-"),
    "steps": Quantity("time steps", "-"),
    "wall_s": Quantity("wall time", "s"),
}
"""Names of the project whose unit is not in the name."""


def split_unit(name: str) -> Quantity:
    """Take a name with a unit suffix apart.

    Parameters
    ----------
    name : str
        Column or result name, words and unit joined by underscores.

    Returns
    -------
    Quantity
        The words before the unit, joined by spaces, and the printed unit (``-`` when the name
        has no known unit suffix, or is nothing but a unit); the names in :data:`NAMED` as given
        there.

    Examples
    --------
    >>> split_unit("force_y_N")
    Quantity(label='force y', unit='N')
    >>> split_unit("jet_velocity_m_s").axis_label
    'jet velocity [m/s]'
    >>> split_unit("p_stagnation_rhoU2")
    Quantity(label='p stagnation', unit='ρU²')
    >>> split_unit("efficiency_hydraulic")
    Quantity(label='efficiency hydraulic', unit='-')
    """
    if name in NAMED:
        return NAMED[name]
    parts = name.split("_")
    lowered = [p.lower() for p in parts]
    for suffix in _SUFFIXES:
        size = suffix.count("_") + 1
        if len(parts) > size and "_".join(lowered[-size:]) == suffix:
            return Quantity(" ".join(parts[:-size]), UNITS[suffix])
    return Quantity(" ".join(parts), DIMENSIONLESS)


SPAN_UNIT = "m_span"
"""The pint symbol of a metre of span: a 2D run's extensive quantities are per metre of the
third direction (force N/m_span, torque N·m/m_span, power W/m_span), printed "per m"."""

_PRINTED = (("m_span", "m"), ("deg", "°"), ("delta_degC", "°C"), ("degC", "°C"))
"""pint's short symbols that the report prints otherwise (in this order)."""


@functools.cache
def registry() -> pint.UnitRegistry:
    """The unit registry of the reports: pint's, with the metre of span (:data:`SPAN_UNIT`) as a
    dimension of its own, and units printed in the order they are written."""
    units = pint.UnitRegistry()
    units.define(f"metre_of_span = [span] = {SPAN_UNIT}")
    units.formatter.default_sort_func = None
    return units


class UnitTextError(ValueError):
    """A unit text that pint cannot parse; the message names it."""


def unit_text(unit: str) -> str:
    """A unit for a table or an axis, from its pint text.

    Parameters
    ----------
    unit : str
        Any unit pint parses, with ``m_span`` for a metre of span (2D runs); ``""``,
        ``"1"`` or ``"dimensionless"`` for a pure number.

    Returns
    -------
    str
        pint's short form with its middle dots and superscripts, a metre of span printed as m,
        degrees as °, and :data:`DIMENSIONLESS` for a pure number.

    Raises
    ------
    UnitTextError
        For a text that is not a unit.

    Examples
    --------
    >>> [unit_text(u) for u in ("N*m/m_span", "W/m_span", "N", "kg/m**3", "deg", "rpm", "", "1/min")]
    ['N·m/m', 'W/m', 'N', 'kg/m³', '°', 'rpm', '-', '1/min']
    """
    if unit in ("", "1", "-", "dimensionless"):
        return DIMENSIONLESS
    try:
        parsed = registry().Unit(unit)
    except (pint.errors.PintError, AttributeError, TypeError, ValueError, AssertionError) as err:
        raise UnitTextError(f"{unit!r} is not a unit: {err}") from None
    if parsed == registry().dimensionless:
        return DIMENSIONLESS
    text = format(parsed, "~P")
    for symbol, printed in _PRINTED:
        text = text.replace(symbol, printed)
    return text


def quantity(name: str, units: Mapping | None = None) -> Quantity:
    """A name with its unit: the one a run stated in ``units`` (pint text), else the name's suffix.

    Parameters
    ----------
    name : str
        Column or result name.
    units : mapping of str to str, optional
        Name -> pint unit text, as a run states them (``summary["presentation"]["units"]``).

    Returns
    -------
    Quantity
        The label of :func:`split_unit` and the stated unit printed by :func:`unit_text`.

    Examples
    --------
    >>> quantity("torque_nm", {"torque_nm": "N*m/m_span"})
    Quantity(label='torque', unit='N·m/m')
    >>> quantity("torque_nm")
    Quantity(label='torque', unit='N m')
    """
    named = split_unit(name)
    stated = (units or {}).get(name)
    if stated is None:
        return named
    return Quantity(named.label, unit_text(stated))


def is_scalar(value) -> bool:
    """True for a number, a bool or a string; False for lists, mappings and None.

    Examples
    --------
    >>> [is_scalar(v) for v in (1, 2.5, "adami", True, None, [1.0], {"a": 1})]
    [True, True, True, True, False, False, False]
    """
    return isinstance(value, (int, float, str, bool))


def format_number(value) -> str:
    """A number for a table: four significant digits, integers whole, other values as text.

    Floats from 10^4 to 10^12 are written out with thousands separators (rounded to four
    significant digits); smaller and larger ones in the shortest of fixed or exponent form.

    Examples
    --------
    >>> [format_number(v) for v in (5430123.0, 0.92512, 22, 1.5e-7, float("nan"), "adami", True)]
    ['5,430,000', '0.9251', '22', '1.5e-07', 'n/a', 'adami', 'yes']
    """
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "n/a"
        if 1e4 <= abs(value) < 1e12:  # whole thousands read better than 5.43e+06
            return f"{float(f'{value:.4g}'):,.0f}"
        return f"{value:.4g}"
    return str(value)
