"""Lumped models described by their parts: bodies, points, road inputs and connections.

A :class:`Structure` is what a model *is* before it is lowered: rigid bodies
with their coordinates and inertias, points on them, road inputs, and the
springs, dampers and tyres that connect them. Every template and every
user-defined model is a structure. Two computations start from it:

* :func:`lower` builds each element's deflection as a linear map and
  assembles ``M, C, K, Kr, Cr`` numerically (:func:`ridelab.assemble`);
* :func:`ridelab.symbolic.derive` writes the energies ``T``, ``U`` and ``D`` in
  SymPy and applies Lagrange's equations symbolically.

Kinematics (ISO 8855 axes: x forward, y left, z up)
---------------------------------------------------
A body has up to three coordinates: one vertical translation (``bounce``,
``hop`` or ``vertical``, [m], up positive), ``pitch`` [rad] (about y, **nose
down positive**) and ``roll`` [rad] (about x, **left side up positive**). A
point at ``(x, y)`` from the body's centre of mass moves vertically by
``z - x theta + y phi`` (the terms of coordinates the body lacks are absent).

A :class:`Connection` joins an ``upper`` end (a body point) to a ``lower`` end
(a body point or a road input). Its deflection is ``z_lower - z_upper``,
**positive in compression**; it stores ``k delta^2 / 2`` and dissipates
``c delta'^2 / 2``. An :class:`AntiRollBar` twists by the difference of two
connections' deflections over the distance between their upper points.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .._errors import ModelError, ParameterError, did_you_mean
from .._units import to_si_in
from ._linear import (
    Channel,
    Element,
    ElementKind,
    Inertia,
    LinearModel,
    assemble,
    element_channels,
    make_channel,
)

__all__ = [
    "VERTICAL",
    "AntiRollBar",
    "Connection",
    "Output",
    "Point",
    "Quantity",
    "RigidBody",
    "RoadPoint",
    "Structure",
    "lower",
]

#: Names a body's vertical coordinate may take (one per body).
VERTICAL = ("bounce", "hop", "vertical")
_COORDINATES = (*VERTICAL, "pitch", "roll")
_RATE_UNIT = {"m": "m/s", "rad": "rad/s"}
_ACC_UNIT = {"m": "m/s^2", "rad": "rad/s^2"}


@dataclass(frozen=True)
class Quantity:
    """A named physical parameter, as it enters a model.

    Parameters
    ----------
    name
        Parameter name, e.g. ``"front.spring_rate"`` (the key of
        :meth:`Structure.parameters`).
    value
        Its value in SI units.
    symbol
        Name of its SymPy symbol, e.g. ``"k_f"``.
    unit
        SI unit symbol, e.g. ``"N/m"``.
    factor
        The model uses ``factor * value``: ``-1`` for a point behind the centre
        of mass at distance ``value``, ``0.5`` for half a track width.
    """

    name: str
    value: float
    symbol: str
    unit: str
    factor: float = 1.0

    def __post_init__(self) -> None:
        value = float(self.value)
        if not np.isfinite(value):
            raise ModelError(f"{self.name}: {value} {self.unit} must be finite")
        object.__setattr__(self, "value", value)
        object.__setattr__(self, "factor", float(self.factor))

    @property
    def used(self) -> float:
        """``factor * value`` [SI]."""
        return self.factor * self.value

    def scaled(self, factor: float) -> Quantity:
        """Return the same parameter entering with ``factor`` times its value."""
        return Quantity(self.name, self.value, self.symbol, self.unit, self.factor * factor)


def _used(quantity: Quantity | None) -> float:
    return 0.0 if quantity is None else quantity.used


@dataclass(frozen=True)
class Point:
    """A point of a body at ``(x, y)`` [m] from its centre of mass (x forward, y left)."""

    name: str
    x: Quantity | None = None
    y: Quantity | None = None


@dataclass(frozen=True)
class RigidBody:
    """A rigid body (or a point mass) and its generalised coordinates.

    Parameters
    ----------
    name
        Body name; its coordinates are ``<name>.<coordinate>``.
    coordinates
        In order, from ``bounce``/``hop``/``vertical`` (at most one), ``pitch``
        and ``roll``.
    mass
        Mass [kg], required with a vertical coordinate.
    pitch_inertia, roll_inertia
        Moments of inertia [kg·m²] about the y and x axes through the centre of
        mass, required with ``pitch`` and ``roll``.
    points
        Named points of the body; the body's name alone refers to its centre of mass.
    """

    name: str
    coordinates: tuple[str, ...]
    mass: Quantity | None = None
    pitch_inertia: Quantity | None = None
    roll_inertia: Quantity | None = None
    points: tuple[Point, ...] = ()

    def __post_init__(self) -> None:
        where = f"body {self.name!r}"
        if not self.coordinates:
            raise ModelError(f"{where}: has no coordinates; expected some of {_COORDINATES}")
        for coordinate in self.coordinates:
            if coordinate not in _COORDINATES:
                raise ModelError(
                    f"{where}: coordinate {coordinate!r} is not one of "
                    f"{', '.join(_COORDINATES)}{did_you_mean(coordinate, list(_COORDINATES))}"
                )
        if len(set(self.coordinates)) != len(self.coordinates):
            raise ModelError(f"{where}: a coordinate is listed twice")
        if sum(c in VERTICAL for c in self.coordinates) > 1:
            raise ModelError(f"{where}: has more than one vertical coordinate ({VERTICAL})")
        for coordinate, inertia, what in (
            (self.vertical, self.mass, "mass"),
            ("pitch" if "pitch" in self.coordinates else None, self.pitch_inertia, "pitch_inertia"),
            ("roll" if "roll" in self.coordinates else None, self.roll_inertia, "roll_inertia"),
        ):
            if coordinate is not None and inertia is None:
                raise ModelError(f"{where}: {what} is needed for its {coordinate} coordinate")
            if inertia is not None and not inertia.value > 0:
                raise ModelError(
                    f"{inertia.name}: {inertia.value:g} {inertia.unit} must be positive"
                )
        names = [p.name for p in self.points]
        if len(set(names)) != len(names):
            raise ModelError(f"{where}: a point name is used twice")

    @property
    def vertical(self) -> str | None:
        """The vertical coordinate's name, or None."""
        return next((c for c in self.coordinates if c in VERTICAL), None)


@dataclass(frozen=True)
class RoadPoint:
    """A road input ``<name>`` [m], acting at ``(x, y)`` [m] from the vehicle's centre of mass."""

    name: str
    x: Quantity | None = None
    y: Quantity | None = None


@dataclass(frozen=True)
class Connection:
    """A spring and/or damper from an ``upper`` body point to a ``lower`` point or road input.

    Parameters
    ----------
    name
        Element label, e.g. ``"front.suspension"``.
    kind
        ``"suspension"``, ``"tire"`` or ``"spring"`` (a mount, a seat cushion...).
    upper, lower
        Ends: ``"<body>"`` (its centre of mass), ``"<body>.<point>"``, or (lower
        only) a road input's name.
    stiffness, damping
        Spring rate [N/m] and damping coefficient [N·s/m]; at least one.
    channels
        Labels of its deflection and force channels, default
        ``<name>_deflection`` and ``<name>_force``; ``None`` for no channels.
    ground_force
        An extra label for the force channel (the template ``bounce-pitch``
        labels its suspension force ``<corner>.tire_force`` too).
    """

    name: str
    kind: ElementKind
    upper: str
    lower: str
    stiffness: Quantity | None = None
    damping: Quantity | None = None
    channels: tuple[str, str] | None = ("", "")
    ground_force: str = ""

    def __post_init__(self) -> None:
        if self.stiffness is None and self.damping is None:
            raise ModelError(f"connection {self.name!r}: needs a stiffness, a damping or both")
        for quantity in (self.stiffness, self.damping):
            if quantity is not None and quantity.value < 0:
                raise ModelError(
                    f"{quantity.name}: {quantity.value:g} {quantity.unit} must be zero or positive"
                )
        if self.channels == ("", ""):
            object.__setattr__(self, "channels", (f"{self.name}_deflection", f"{self.name}_force"))


@dataclass(frozen=True)
class AntiRollBar:
    """A torsion bar twisted by the difference of two connections' deflections.

    Its angle is ``(delta_right - delta_left) / (y_left - y_right)`` [rad], with
    ``delta`` the two connections' deflections (compression positive) and ``y``
    their upper points' lateral positions: ``phi - (z_left - z_right) / t``
    for an axle under a rolling body.
    """

    name: str
    left: str
    right: str
    stiffness: Quantity
    channels: tuple[str, str] | None = None


@dataclass(frozen=True)
class Output:
    """A relative-motion output: ``z_lower - z_upper`` of two body points, or ``z_upper`` alone.

    Adds the channels ``<name>.displacement`` [m], ``<name>.velocity`` [m/s] and
    ``<name>.acceleration`` [m/s²] (up positive; with a ``lower`` point, positive when
    the two points close, like a deflection in compression).
    """

    name: str
    upper: str
    lower: str = ""


@dataclass(frozen=True)
class Structure:
    """A lumped model by its parts (see the module docstring for the conventions).

    Parameters
    ----------
    name
        Free text.
    template
        The template it comes from, or ``""``.
    bodies
        The bodies; the coordinates are theirs, in order.
    inputs
        Road inputs.
    connections
        Springs, dampers, tyres and anti-roll bars.
    """

    name: str
    template: str
    bodies: tuple[RigidBody, ...]
    inputs: tuple[RoadPoint, ...] = ()
    connections: tuple[Connection | AntiRollBar, ...] = ()
    outputs: tuple[Output, ...] = ()
    coordinate_symbols: dict[str, str] = field(default_factory=dict, compare=False, hash=False)
    input_symbols: dict[str, str] = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        names = [b.name for b in self.bodies]
        if not names:
            raise ModelError("a model needs at least one body")
        if len(set(names)) != len(names):
            raise ModelError(f"body names must be unique: {names}")
        inputs = [r.name for r in self.inputs]
        if len(set(inputs)) != len(inputs):
            raise ModelError(f"road input names must be unique: {inputs}")
        if set(inputs) & set(names):
            raise ModelError(f"a road input and a body share a name: {set(inputs) & set(names)}")
        labels = [c.name for c in self.connections]
        if len(set(labels)) != len(labels):
            raise ModelError(f"connection names must be unique: {labels}")
        connections = {c.name: c for c in self.connections if isinstance(c, Connection)}
        for c in self.connections:
            if isinstance(c, Connection):
                self.point(c.upper, f"connection {c.name!r}: upper")
                if c.lower not in inputs:
                    self.point(c.lower, f"connection {c.name!r}: lower")
            else:
                for side in (c.left, c.right):
                    if side not in connections:
                        raise ModelError(
                            f"anti-roll bar {c.name!r}: {side!r} is not a connection"
                            f"{did_you_mean(side, list(connections))}"
                        )
                if self.track(c) == 0.0:
                    raise ModelError(f"anti-roll bar {c.name!r}: its ends are not apart in y")
        for o in self.outputs:
            self.point(o.upper, f"output {o.name!r}: upper")
            if o.lower:
                self.point(o.lower, f"output {o.name!r}: lower")
        used = {c.lower for c in self.connections if isinstance(c, Connection)}
        for r in inputs:
            if r not in used:
                raise ModelError(f"road input {r!r} is connected to nothing")

    @property
    def coordinates(self) -> tuple[str, ...]:
        """Labels of the generalised coordinates, ``<body>.<coordinate>``, in order."""
        return tuple(f"{b.name}.{c}" for b in self.bodies for c in b.coordinates)

    @property
    def coordinate_units(self) -> tuple[str, ...]:
        """``"m"`` or ``"rad"`` for each coordinate."""
        return tuple("m" if c in VERTICAL else "rad" for b in self.bodies for c in b.coordinates)

    def body(self, name: str) -> RigidBody:
        """Return the body called ``name``."""
        for body in self.bodies:
            if body.name == name:
                return body
        raise ModelError(
            f"unknown body {name!r}{did_you_mean(name, [b.name for b in self.bodies])}"
        )

    def point(self, reference: str, where: str = "point") -> tuple[RigidBody, Point]:
        """Resolve ``"<body>"`` or ``"<body>.<point>"`` to the body and the point.

        Raises
        ------
        ModelError
            A dangling reference: no such body or point (the message lists the
            closest valid ones).
        """
        bodies = {b.name: b for b in self.bodies}
        if reference in bodies:
            return bodies[reference], Point(reference)
        owner, _, name = reference.rpartition(".")
        if owner in bodies:
            for point in bodies[owner].points:
                if point.name == name:
                    return bodies[owner], point
        choices = list(bodies) + [f"{b.name}.{p.name}" for b in self.bodies for p in b.points]
        choices += [r.name for r in self.inputs]
        raise ModelError(
            f"{where} {reference!r} is not a body, a body point or a road input"
            f"{did_you_mean(reference, choices, n=3, cutoff=0.5)}"
        )

    def track(self, bar: AntiRollBar) -> float:
        """Lateral distance [m] between the upper points of an anti-roll bar's two connections."""
        left, right = (self.connection(name) for name in (bar.left, bar.right))
        return _used(self.point(left.upper)[1].y) - _used(self.point(right.upper)[1].y)

    def connection(self, name: str) -> Connection:
        """Return the connection (not an anti-roll bar) called ``name``."""
        found = next(c for c in self.connections if c.name == name)
        assert isinstance(found, Connection)
        return found

    def quantities(self) -> tuple[Quantity, ...]:
        """Every quantity the model uses, once per parameter name, in order of appearance."""
        seen: dict[str, Quantity] = {}
        candidates: list[Quantity | None] = []
        for body in self.bodies:
            candidates += [body.mass, body.pitch_inertia, body.roll_inertia]
            for point in body.points:
                candidates += [point.x, point.y]
        for r in self.inputs:
            candidates += [r.x, r.y]
        for c in self.connections:
            if isinstance(c, Connection):
                candidates += [c.stiffness, c.damping]
            else:
                candidates.append(c.stiffness)
        for quantity in candidates:
            if quantity is not None and quantity.name not in seen:
                seen[quantity.name] = quantity
        return tuple(seen.values())

    def parameters(self) -> dict[str, float]:
        """Every parameter's value [SI] by name."""
        return {q.name: q.value for q in self.quantities()}

    def linear_parameters(self) -> frozenset[str]:
        """Return the parameters that ``M, C, K, Kr, Cr`` and the channels are affine in.

        Masses, inertias, stiffnesses and damping coefficients enter Lagrange's sums
        ``sum_e k_e a_e a_e^T`` linearly; a point's coordinates enter the maps ``a_e``, and
        so quadratically. A parameter used as both is not linear.
        """
        geometry = {q.name for b in self.bodies for p in b.points for q in (p.x, p.y) if q}
        geometry |= {q.name for r in self.inputs for q in (r.x, r.y) if q}
        return frozenset(self.parameters()) - geometry

    def skeleton(self) -> Structure:
        """Return the structure with every value 1: its shape, the key for caching derivations."""
        return replace(self._mapped(lambda q: replace(q, value=1.0)), name="")

    def resolve(self, name: str) -> tuple[str, float]:
        """Return ``(name, 1.0)`` for a parameter of the model (as :meth:`Vehicle.resolve`).

        Raises
        ------
        ParameterError
            For a name that is not a parameter of the model (the closest are suggested).
        """
        known = self.parameters()
        if name not in known:
            hint = did_you_mean(name, list(known), n=3, cutoff=0.5)
            raise ParameterError(name, f"is not a parameter of this model{hint}")
        return name, 1.0

    def parameter(self, name: str) -> float:
        """Return a parameter's value [SI]."""
        return self.parameters()[self.resolve(name)[0]]

    def parameter_unit(self, name: str) -> str:
        """Return a parameter's SI unit, e.g. ``"N/m"``."""
        name = self.resolve(name)[0]
        return next(q.unit for q in self.quantities() if q.name == name)

    def with_parameters(self, values: Mapping[str, float | str]) -> Structure:
        """Return a new structure with some parameters changed.

        Parameters
        ----------
        values
            New values by name, each a number in SI units or a string with units
            (``"45 kN/m"``), as in model files.

        Raises
        ------
        ParameterError
            For an unknown parameter name (the closest are suggested), a value with the
            wrong unit, or a value the model cannot take (a mass that is not positive, ...).
        """
        si = {}
        for name, value in values.items():
            self.resolve(name)
            unit = self.parameter_unit(name)
            si[name] = to_si_in(value, unit, name) if isinstance(value, str) else value
        try:
            return self._mapped(
                lambda q: replace(q, value=float(si[q.name])) if q.name in si else q
            )
        except ModelError as exc:  # a value the part cannot take: the parameter's fault
            raise ParameterError("", str(exc)) from None

    def _mapped(self, change: Callable[[Quantity], Quantity]) -> Structure:
        def f(q: Any) -> Any:
            return None if q is None else change(q)

        bodies = tuple(
            replace(
                b,
                mass=f(b.mass),
                pitch_inertia=f(b.pitch_inertia),
                roll_inertia=f(b.roll_inertia),
                points=tuple(replace(p, x=f(p.x), y=f(p.y)) for p in b.points),
            )
            for b in self.bodies
        )
        inputs = tuple(replace(r, x=f(r.x), y=f(r.y)) for r in self.inputs)
        connections = tuple(
            replace(c, stiffness=f(c.stiffness), damping=f(c.damping))
            if isinstance(c, Connection)
            else replace(c, stiffness=f(c.stiffness))
            for c in self.connections
        )
        return replace(self, bodies=bodies, inputs=inputs, connections=connections)


def point_map(structure: Structure, reference: str) -> np.ndarray:
    """Row ``a`` with the point's vertical displacement ``a . q`` [m]."""
    coordinates = structure.coordinates
    body, point = structure.point(reference)
    row = np.zeros(len(coordinates))
    for coordinate, coefficient in (
        (body.vertical, 1.0),
        ("pitch" if "pitch" in body.coordinates else None, -_used(point.x)),
        ("roll" if "roll" in body.coordinates else None, _used(point.y)),
    ):
        if coordinate is not None:
            row[coordinates.index(f"{body.name}.{coordinate}")] += coefficient
    return row


def _deflection_maps(structure: Structure, c: Connection) -> tuple[np.ndarray, np.ndarray]:
    inputs = [r.name for r in structure.inputs]
    b = np.zeros(len(inputs))
    a = -point_map(structure, c.upper)
    if c.lower in inputs:
        b[inputs.index(c.lower)] = 1.0
    else:
        a = a + point_map(structure, c.lower)
    return a, b


def _elements(structure: Structure) -> list[tuple[Element, AntiRollBar | Connection]]:
    maps = {
        c.name: _deflection_maps(structure, c)
        for c in structure.connections
        if isinstance(c, Connection)
    }
    elements = []
    for c in structure.connections:
        if isinstance(c, Connection):
            a, b = maps[c.name]
            element = Element(c.name, c.kind, _used(c.stiffness), _used(c.damping), a, b)
        else:
            t = structure.track(c)
            (a_left, b_left), (a_right, b_right) = maps[c.left], maps[c.right]
            element = Element(
                c.name,
                "anti_roll",
                c.stiffness.used,
                0.0,
                (a_right - a_left) / t,
                (b_right - b_left) / t,
                deflection_unit="rad",
            )
        elements.append((element, c))
    return elements


def _coordinate_channels(structure: Structure) -> list[Channel]:
    coordinates, units = structure.coordinates, structure.coordinate_units
    n, m = len(coordinates), len(structure.inputs)
    channels = []
    for i, (label, unit) in enumerate(zip(coordinates, units, strict=True)):
        e = np.zeros(n)
        e[i] = 1.0
        channels += [
            make_channel(label, unit, n, m, displacement=e, description=f"{label} displacement"),
            make_channel(
                f"{label}_velocity", _RATE_UNIT[unit], n, m, velocity=e, description="rate"
            ),
            make_channel(
                f"{label}_acceleration",
                _ACC_UNIT[unit],
                n,
                m,
                acceleration=e,
                description="acceleration",
            ),
        ]
    return channels


def _point_channels(structure: Structure) -> list[Channel]:
    """Displacement, velocity and acceleration of every named body point and output."""
    n, m = len(structure.coordinates), len(structure.inputs)
    rows = []
    for body in structure.bodies:
        for point in body.points:
            label = f"{body.name}.{point.name}"
            rows.append((label, point_map(structure, label), f"point {label}, up positive"))
    for o in structure.outputs:
        row = point_map(structure, o.upper)
        where = f"{o.upper}, up positive"
        if o.lower:
            row = point_map(structure, o.lower) - row
            where = f"{o.lower} relative to {o.upper}, closing positive"
        rows.append((o.name, row, where))
    channels = []
    for label, row, where in rows:
        channels += [
            make_channel(f"{label}.displacement", "m", n, m, displacement=row, description=where),
            make_channel(f"{label}.velocity", "m/s", n, m, velocity=row, description=where),
            make_channel(
                f"{label}.acceleration", "m/s^2", n, m, acceleration=row, description=where
            ),
        ]
    return channels


def _check_restoring(model: LinearModel) -> None:
    """Refuse a model with a rigid-body mode, naming the coordinates that move in it."""
    # a rigid-body mode is a null vector of K. Scaled to a unit diagonal, K's
    # eigenvalues do not depend on the units or on a stiff tyre next to a soft spring.
    diagonal = np.diag(model.K)
    free = [c for c, d in zip(model.coordinates, diagonal, strict=True) if d <= 0.0]
    if not free:
        scale = 1.0 / np.sqrt(diagonal)
        values, vectors = np.linalg.eigh(model.K * np.outer(scale, scale))
        if values[0] <= 1e-12 * len(diagonal):
            shape = np.abs(vectors[:, 0])
            free = [c for c, v in zip(model.coordinates, shape, strict=True) if v > 1e-6]
    if free:
        raise ModelError(
            f"{', '.join(free)}: inertia but no restoring element, so the model has a "
            "rigid-body mode (zero natural frequency); connect it to the rest with a spring"
        )


def lower(structure: Structure, *, name: str | None = None) -> LinearModel:
    """Lower a structure to its :class:`~ridelab.LinearModel`, numerically.

    Parameters
    ----------
    structure
        The model's parts.
    name
        The model's name; the structure's if omitted.

    Returns
    -------
    LinearModel
        Channels: each coordinate's displacement, ``_velocity`` and
        ``_acceleration``; each road input; each connection's deflection and
        force; and for a user-defined model (no template) each named point's
        and each output's ``.displacement``, ``.velocity`` and ``.acceleration``.

    Raises
    ------
    ModelError
        If a coordinate has inertia but nothing restores it (a rigid-body mode).
    """
    n, m = len(structure.coordinates), len(structure.inputs)
    inertias = []
    coordinates = structure.coordinates
    for body in structure.bodies:
        for coordinate, inertia, kind, what in (
            (body.vertical, body.mass, "mass", "mass"),
            ("pitch", body.pitch_inertia, "rotational", "pitch_inertia"),
            ("roll", body.roll_inertia, "rotational", "roll_inertia"),
        ):
            if coordinate not in body.coordinates or inertia is None:
                continue
            a = np.zeros(n)
            a[coordinates.index(f"{body.name}.{coordinate}")] = 1.0
            inertias.append(Inertia(f"{body.name}.{what}", inertia.used, a, kind))
    channels = _coordinate_channels(structure)
    for j, r in enumerate(structure.inputs):
        e = np.zeros(m)
        e[j] = 1.0
        channels.append(
            make_channel(
                r.name, "m", n, m, road=e, description="road elevation under the tyre, up positive"
            )
        )
    elements = []
    for element, c in _elements(structure):
        elements.append(element)
        if c.channels is None:
            continue
        deflection, force = element_channels(element, n, m, *c.channels)
        channels += [deflection, force]
        if isinstance(c, Connection) and c.ground_force:
            channels.append(_relabelled(force, c.ground_force))
    if not structure.template:  # a template's channels are the documented contract
        channels += _point_channels(structure)
    model = assemble(
        coordinates,
        structure.coordinate_units,
        [r.name for r in structure.inputs],
        inertias,
        elements,
        channels,
        name=structure.name if name is None else name,
        template=structure.template,
        input_positions=[(_used(r.x), _used(r.y)) for r in structure.inputs],
    )
    _check_restoring(model)
    return model


def _relabelled(channel: Channel, label: str) -> Channel:
    return Channel(
        label,
        channel.unit,
        channel.displacement,
        channel.velocity,
        channel.acceleration,
        channel.road,
        channel.road_rate,
        "dynamic force on the road (no wheel mass: the suspension force), compression positive",
        channel.element,
    )
