"""Renamed attributes kept under their old names.

ridelab's public names are promises: a renamed attribute keeps working under its old
name, read-only, with a :class:`DeprecationWarning` that names the new one. The old
name reads the new attribute (through an optional conversion, e.g. the old axis
order): there is no second copy to keep consistent.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["RenamedWarning", "renamed", "warn_renamed"]


class RenamedWarning(DeprecationWarning):
    """A former name or form of a result was used; the message names the new one."""


def warn_renamed(message: str, stacklevel: int = 3) -> None:
    """Warn with a :class:`RenamedWarning` (from the caller of the function that calls this)."""
    warnings.warn(message, RenamedWarning, stacklevel=stacklevel)


class renamed:  # noqa: N801 - used like ``property``
    """A read-only attribute that reads another one under its new name, and says so.

    Parameters
    ----------
    new
        The attribute's new name.
    convert
        Applied to the new attribute's value to give the old one (e.g. an axis order).
    note
        Appended to the warning, e.g. what the conversion does.

    Examples
    --------
    >>> import warnings
    >>> class Result:
    ...     def __init__(self):
    ...         self.output_labels = ("a",)
    ...     outputs = renamed("output_labels")
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     labels = Result().outputs
    >>> labels, str(caught[0].message)
    (('a',), 'Result.outputs is renamed Result.output_labels')
    """

    def __init__(
        self, new: str, convert: Callable[[Any], Any] | None = None, note: str = ""
    ) -> None:
        self.new = new
        self.convert = convert
        self.note = note
        self.old = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.old = name

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        cls = type(obj).__name__
        warn_renamed(f"{cls}.{self.old} is renamed {cls}.{self.new}{self.note}")
        value = getattr(obj, self.new)
        return value if self.convert is None else self.convert(value)
