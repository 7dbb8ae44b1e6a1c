"""The exceptions ridelab raises for user errors.

Every user error is a :class:`RidelabError`; the concrete classes are also
``ValueError`` so that code written against the builtins keeps working. Messages
name the field, the value with its unit and what was expected, on one line.
"""

from __future__ import annotations

import difflib

__all__ = [
    "ModelError",
    "ParameterError",
    "RidelabError",
    "VehicleFileError",
    "did_you_mean",
    "unknown_name",
]


def did_you_mean(word: str, choices: list[str], *, n: int = 1, cutoff: float = 0.6) -> str:
    """Return `` (did you mean 'a', 'b'?)`` for the closest choices, or an empty string."""
    close = difflib.get_close_matches(str(word), list(choices), n=n, cutoff=cutoff)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def unknown_name(kind: str, label: str, choices: list[str] | tuple[str, ...]) -> str:
    """Return ``unknown <kind> '<label>'`` with the closest of ``choices`` suggested."""
    return f"unknown {kind} {label!r}{did_you_mean(label, list(choices), n=3, cutoff=0.5)}"


class RidelabError(Exception):
    """Base class of every error ridelab raises for bad input."""


class ParameterError(RidelabError, ValueError):
    """A physical parameter is missing, of the wrong kind or out of range.

    Parameters
    ----------
    field
        Dotted name of the parameter, e.g. ``"front.spring_rate"``.
    problem
        What is wrong, e.g. ``"-2000 N/m must be positive"``.
    """

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}" if field else problem)

    def within(self, prefix: str) -> ParameterError:
        """Return the same error with ``prefix.`` in front of its field name."""
        field = f"{prefix}.{self.field}" if self.field else prefix
        return ParameterError(field, self.problem)


class VehicleFileError(RidelabError, ValueError):
    """A vehicle file (or preset name) cannot be read."""


class ModelError(RidelabError, ValueError):
    """A linear model is structurally inconsistent (shapes, labels, definiteness)."""
