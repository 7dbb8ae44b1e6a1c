"""Units at the boundary: quantities given as numbers (SI) or strings parsed by pint.

Inside ridelab every number is SI. This module is the only place that reads units.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import Any

from ._errors import ParameterError

__all__ = ["format_si", "to_si", "to_si_in"]

#: Quantity kinds: the SI unit a value is converted to, and a word for messages.
KINDS: dict[str, tuple[str, str]] = {
    "mass": ("kg", "a mass"),
    "inertia": ("kg*m^2", "a moment of inertia"),
    "length": ("m", "a length"),
    "stiffness": ("N/m", "a stiffness"),
    "damping": ("N*s/m", "a damping coefficient"),
    "rotational_stiffness": ("N*m/rad", "a rotational stiffness"),
    "modulus": ("Pa", "a modulus"),
    "count": ("", "a number"),
    "speed": ("m/s", "a speed"),
    "time": ("s", "a time"),
    "frequency": ("Hz", "a frequency"),
    "angle": ("rad", "an angle"),
    "road_psd": ("m^3", "a displacement PSD Gd(n0)"),
    "spatial_frequency": ("1/m", "a spatial frequency"),
}

#: How SI units are written in messages and tables.
SI_SYMBOL: dict[str, str] = {
    "kg": "kg",
    "kg*m^2": "kg·m²",
    "m": "m",
    "N/m": "N/m",
    "N*s/m": "N·s/m",
    "N*m/rad": "N·m/rad",
    "Pa": "Pa",
    "": "",
    "m/s": "m/s",
    "s": "s",
    "Hz": "Hz",
    "rad": "rad",
    "m^3": "m³",
    "1/m": "cycles/m",
}


def to_si_in(value: Any, unit: str, field: str) -> float:
    """Convert a number (SI) or a string with units to a finite float in the SI ``unit``.

    :func:`to_si` for a unit rather than a kind of quantity (a parameter knows its unit).

    Examples
    --------
    >>> to_si_in("45 kN/m", "N/m", "front.spring_rate")
    45000.0
    """
    kind = next((k for k, (si, _) in KINDS.items() if si == unit), None)
    if kind is not None:
        return to_si(value, kind, field)
    if isinstance(value, str):
        raise ParameterError(field, f"{value!r}: give a number, in {unit or 'its unit'}")
    return to_si(value, "count", field)


@lru_cache(maxsize=1)
def _registry() -> Any:
    import pint  # heavy: only when a value has units

    return pint.UnitRegistry()


def format_si(value: float, unit: str) -> str:
    """Format an SI value with its unit symbol, e.g. ``"-2000 N/m"``."""
    symbol = SI_SYMBOL.get(unit, unit)
    text = f"{value:.10g}"
    return f"{text} {symbol}" if symbol else text


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list | tuple):
        return "an array"
    return f"a {type(value).__name__}"


def to_si(value: Any, kind: str, field: str) -> float:
    """Convert a number (SI) or a string with units to a finite SI float.

    Parameters
    ----------
    value
        A plain number, taken as SI, or a string such as ``"13.5 kN/m"``.
    kind
        A key of :data:`KINDS`, e.g. ``"stiffness"``.
    field
        Dotted name used in error messages.

    Returns
    -------
    float
        The value in the SI unit of ``kind``.

    Raises
    ------
    ParameterError
        If the value is not a number or a parsable string, has the wrong
        dimension, or is not finite.

    Examples
    --------
    >>> to_si("13.5 kN/m", "stiffness", "front.spring_rate")
    13500.0
    >>> to_si(1500, "mass", "body.mass")
    1500.0
    """
    unit, word = KINDS[kind]
    expected = f"{word} in {SI_SYMBOL[unit]}" if unit else word
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ParameterError(field, f"expected {expected}, got {_describe(value)}")
    if isinstance(value, str):
        if kind in ("spatial_frequency", "frequency"):
            # a cycle is a count here ("cycles/m", ISO 8608's unit), not pint's 2 pi rad
            value = re.sub(r"(?<![A-Za-z_])cycles?\s*/", " 1/", value)
        result = _parse(value, unit, expected, field)
    else:
        try:
            result = float(value)
        except OverflowError:
            raise ParameterError(field, f"{value!r} is too large") from None
    if not math.isfinite(result):
        raise ParameterError(field, f"{format_si(result, unit)} must be finite")
    return result


def _parse(text: str, unit: str, expected: str, field: str) -> float:
    import pint  # heavy: only when a value has units

    ureg = _registry()
    try:
        quantity = ureg.Quantity(text.strip())
    except OverflowError:
        raise ParameterError(field, f"{text!r} is too large") from None
    except Exception as exc:  # pint raises many kinds on malformed text
        reason = str(exc).splitlines()[0] if isinstance(exc, pint.errors.PintError) else ""
        detail = f": {reason}" if reason else ""
        raise ParameterError(field, f"cannot read {text!r} as {expected}{detail}") from None
    try:
        if not isinstance(quantity, ureg.Quantity):  # a bare number in a string: SI
            return float(quantity)
        if not quantity.units._units:  # no unit at all: "1500" means SI, like 1500
            return float(quantity.magnitude)
        target = ureg.Unit(unit or "dimensionless")
        # compare base units, so that scaled dimensionless units (percent, mm/m, turns)
        # are refused instead of silently changing the number
        mine = ureg.Quantity(1.0, quantity.units).to_base_units()
        theirs = ureg.Quantity(1.0, target).to_base_units()
        if mine.units != theirs.units:
            raise pint.errors.DimensionalityError(quantity.units, target)
        return float(quantity.to(target).magnitude)
    except pint.errors.DimensionalityError:
        raise ParameterError(field, f"{text!r} has the wrong unit: expected {expected}") from None
    except OverflowError:
        raise ParameterError(field, f"{text!r} is too large") from None
