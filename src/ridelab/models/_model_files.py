"""User-defined models in TOML: bodies, points, road inputs and connections.

A model file describes a :class:`~ridelab.models._structure.Structure` (see
that module for the kinematics and sign conventions) and is recognised by its
``[bodies]`` table. Values are plain numbers (SI) or strings with units. The
format is documented in ``docs/models.md``; every error is one
:class:`~ridelab.VehicleFileError` line naming the field.
"""

from __future__ import annotations

import re
from typing import Any, Literal

from pydantic import BaseModel, Field, ValidationError

from .._errors import ModelError, ParameterError, VehicleFileError, did_you_mean
from ._file_base import _quantity, _Strict
from ._structure import (
    AntiRollBar,
    Connection,
    Output,
    Point,
    Quantity,
    RigidBody,
    RoadPoint,
    Structure,
)

__all__ = ["parse_structure"]


class _PointFile(_Strict):
    x: _quantity("length") = 0.0
    y: _quantity("length") = 0.0


class _BodyFile(_Strict):
    coordinates: list[str] = Field(min_length=1)
    mass: _quantity("mass") | None = None
    pitch_inertia: _quantity("inertia") | None = None
    roll_inertia: _quantity("inertia") | None = None
    points: dict[str, _PointFile] = Field(default_factory=dict)


class _ConnectionFile(_Strict):
    name: str
    kind: Literal["suspension", "tire", "spring"] = "spring"
    upper: str
    lower: str
    stiffness: _quantity("stiffness") | None = None
    damping: _quantity("damping") | None = None


class _BarFile(_Strict):
    name: str
    left: str
    right: str
    stiffness: _quantity("rotational_stiffness")


class _OutputFile(_Strict):
    name: str
    upper: str
    lower: str = ""


class _ModelFile(_Strict):
    name: str = ""
    description: str = ""
    source: str = ""
    bodies: dict[str, _BodyFile] = Field(min_length=1)
    roads: dict[str, _PointFile] = Field(default_factory=dict)
    connections: list[_ConnectionFile] = Field(min_length=1)
    anti_roll_bars: list[_BarFile] = Field(default_factory=list)
    outputs: list[_OutputFile] = Field(default_factory=list)


def _identifier(text: str) -> str:
    return re.sub(r"\W+", "_", text).strip("_")


def _where(data: dict[str, Any], loc: tuple[Any, ...]) -> str:
    parts: list[str] = []
    node: Any = data
    for part in loc:
        if isinstance(part, int):
            name = node[part].get("name") if isinstance(node[part], dict) else None
            parts[-1] += f"[{part + 1}]" + (f" ({name})" if name else "")
        else:
            parts.append(str(part))
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            node = None
    return ".".join(parts)


def _describe(data: dict[str, Any], error: dict[str, Any]) -> str:
    loc = tuple(error["loc"])
    where = _where(data, loc)
    kind = error["type"]
    if kind == "missing":
        return f"{where}: missing"
    if kind == "extra_forbidden":
        parent: Any = _ModelFile
        for part in loc[:-1]:
            if isinstance(part, int) or parent is None:
                continue
            field = parent.model_fields.get(str(part)) if hasattr(parent, "model_fields") else None
            annotation = field.annotation if field else None
            inner = [annotation, *getattr(annotation, "__args__", ())]
            parent = next(
                (c for c in inner if isinstance(c, type) and issubclass(c, BaseModel)), None
            )
        allowed = list(parent.model_fields) if parent is not None else []
        hint = did_you_mean(str(loc[-1]), allowed)
        return f"{where}: unknown key" + (hint or f"; expected one of {', '.join(allowed)}")
    if kind == "value_error":
        cause = error.get("ctx", {}).get("error")
        problem = cause.problem if isinstance(cause, ParameterError) else str(cause)
        return f"{where}: {problem}"
    if kind == "literal_error":
        return f"{where}: {error['input']!r} is not one of {error['ctx']['expected']}"
    if kind == "too_short":
        return f"{where}: is empty; the model needs at least one"
    return f"{where}: {error['msg']}"


def parse_structure(data: dict[str, Any]) -> Structure:
    """Validate the contents of a model file and return its :class:`Structure`.

    Parameters
    ----------
    data
        The parsed TOML document.

    Returns
    -------
    Structure

    Raises
    ------
    VehicleFileError
        With one line naming the first offending field.
    """
    try:
        parsed = _ModelFile.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        raise VehicleFileError(_describe(data, first)) from None

    try:
        bodies = tuple(_body(name, body) for name, body in parsed.bodies.items())
        inputs = tuple(_road(name, r) for name, r in parsed.roads.items())
        connections = _connections(parsed.connections, parsed.anti_roll_bars)
        outputs = tuple(Output(o.name, o.upper, o.lower) for o in parsed.outputs)
        return Structure(parsed.name, "", bodies, inputs, connections, outputs)
    except ModelError as exc:
        raise VehicleFileError(str(exc)) from None


def _parameter(name: str, value: float | None, symbol: str, unit: str) -> Quantity | None:
    """Return the parameter ``name`` with its symbol made an identifier, None if not given."""
    return None if value is None else Quantity(name, value, _identifier(symbol), unit)


def _body(name: str, body: _BodyFile) -> RigidBody:
    """Return the rigid body ``name`` of a validated file, with its points."""
    points = tuple(
        Point(
            point,
            _parameter(f"bodies.{name}.points.{point}.x", p.x or None, f"x_{name}_{point}", "m"),
            _parameter(f"bodies.{name}.points.{point}.y", p.y or None, f"y_{name}_{point}", "m"),
        )
        for point, p in body.points.items()
    )
    return RigidBody(
        name,
        tuple(body.coordinates),
        _parameter(f"bodies.{name}.mass", body.mass, f"m_{name}", "kg"),
        _parameter(f"bodies.{name}.pitch_inertia", body.pitch_inertia, f"J_{name}_y", "kg*m^2"),
        _parameter(f"bodies.{name}.roll_inertia", body.roll_inertia, f"J_{name}_x", "kg*m^2"),
        points,
    )


def _road(name: str, road: _PointFile) -> RoadPoint:
    """Return the road input ``name.road`` of a validated file."""
    return RoadPoint(
        f"{name}.road",
        _parameter(f"roads.{name}.x", road.x or None, f"x_r_{name}", "m"),
        _parameter(f"roads.{name}.y", road.y or None, f"y_r_{name}", "m"),
    )


def _connections(
    springs: list[_ConnectionFile], bars: list[_BarFile]
) -> tuple[Connection | AntiRollBar, ...]:
    """Return the connections of a validated file, then its anti-roll bars."""
    connections: list[Connection | AntiRollBar] = []
    for i, c in enumerate(springs):
        where = f"connections[{i + 1}] ({c.name})"
        if c.stiffness is None and c.damping is None:
            raise ModelError(f"{where}: give a stiffness, a damping or both")
        connections.append(
            Connection(
                c.name,
                c.kind,
                c.upper,
                c.lower,
                _parameter(f"{c.name}.stiffness", c.stiffness, f"k_{c.name}", "N/m"),
                _parameter(f"{c.name}.damping", c.damping, f"c_{c.name}", "N*s/m"),
            )
        )
    for bar in bars:
        stiffness = _parameter(f"{bar.name}.stiffness", bar.stiffness, f"k_{bar.name}", "N*m/rad")
        assert stiffness is not None
        connections.append(AntiRollBar(bar.name, bar.left, bar.right, stiffness))
    return tuple(connections)
