"""What the two file parsers share: strict pydantic models and quantities with units.

A vehicle file (:mod:`ridelab.models._files`) and a user-defined model file
(:mod:`ridelab.models._model_files`) both reject unknown keys and read every
physical value as a plain number (SI) or a string with units (``"18 kN/m"``).
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict

from .._units import to_si

__all__ = ["_Strict", "_quantity"]


def _quantity(kind: str) -> Any:
    def parse(value: Any) -> float:
        # a ParameterError is a ValueError: pydantic keeps it in the error's context
        return to_si(value, kind, "")

    return Annotated[float, BeforeValidator(parse)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
