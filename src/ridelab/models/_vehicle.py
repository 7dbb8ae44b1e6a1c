"""Vehicle parameters: frozen, validated, SI.

A :class:`Vehicle` names a template (``quarter-car``, ``bounce-pitch``,
``half-car``, ``full-car``) and carries a :class:`Body` and its corners: one
``wheel`` for the quarter car, ``front`` and ``rear`` :class:`Corner` objects
otherwise. In ``bounce-pitch`` and ``half-car`` a corner is an axle (both
wheels together); in ``full-car`` it is one wheel, left and right alike.
Every value is SI; units are read only at the boundary (vehicle files, CLI).

Parameters are addressed by dotted names, e.g. ``"front.spring_rate"``, in
:meth:`Vehicle.parameters` and :meth:`Vehicle.with_parameters`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, Literal

from .._errors import ParameterError, did_you_mean
from .._units import format_si, to_si_in

__all__ = [
    "COIL_FIELDS",
    "FIELD_UNITS",
    "PER_WHEEL_FIELDS",
    "TEMPLATES",
    "Body",
    "Coil",
    "Corner",
    "TemplateSpec",
    "Vehicle",
    "coil_spring_rate",
    "field_of",
    "unit_of",
]

Template = Literal["quarter-car", "bounce-pitch", "half-car", "full-car"]

#: SI unit and constraint of every parameter field: (unit, "positive" | "nonnegative").
FIELD_UNITS: dict[str, tuple[str, str]] = {
    "mass": ("kg", "positive"),
    "pitch_inertia": ("kg*m^2", "positive"),
    "roll_inertia": ("kg*m^2", "positive"),
    "distance_to_cg": ("m", "positive"),
    "spring_rate": ("N/m", "positive"),
    "damping": ("N*s/m", "nonnegative"),
    "unsprung_mass": ("kg", "positive"),
    "tire_rate": ("N/m", "positive"),
    "tire_damping": ("N*s/m", "nonnegative"),
    "track_width": ("m", "positive"),
    "anti_roll_rate": ("N*m/rad", "nonnegative"),
    "wire_diameter": ("m", "positive"),
    "mean_diameter": ("m", "positive"),
    "active_coils": ("", "positive"),
    "shear_modulus": ("Pa", "positive"),
}


#: Corner fields that count a wheel or an axle: each has the names ``<field>_per_wheel`` and
#: ``<field>_per_axle`` beside its own, whose meaning is the template's (module notes).
PER_WHEEL_FIELDS = ("spring_rate", "damping", "unsprung_mass", "tire_rate", "tire_damping")
#: A coil's fields: the parameters ``<corner>.coil.<field>`` of a corner with a coil.
COIL_FIELDS = ("wire_diameter", "mean_diameter", "active_coils", "shear_modulus")
_SUFFIXES = ("_per_wheel", "_per_axle")


def field_of(name: str) -> str:
    """Return the field a dotted name is of: ``spring_rate`` for ``front.spring_rate_per_wheel``."""
    field = name.rsplit(".", 1)[-1]
    for suffix in _SUFFIXES:
        if field.removesuffix(suffix) in PER_WHEEL_FIELDS or field == f"anti_roll_rate{suffix}":
            return field.removesuffix(suffix)
    return field


def unit_of(name: str) -> str:
    """Return the SI unit of a dotted parameter name, e.g. ``"N/m"`` for ``front.spring_rate``.

    Explicit per-wheel and per-axle names and a coil's fields (``front.coil.active_coils``)
    have their field's unit; an unknown name has ``""``.
    """
    return FIELD_UNITS.get(field_of(name), ("", ""))[0]


def _check(obj: Any) -> None:
    """Coerce a dataclass's numeric fields to float and check their constraints."""
    for f in fields(obj):
        if f.name not in FIELD_UNITS:
            continue
        value = getattr(obj, f.name)
        if value is None:
            continue
        unit, constraint = FIELD_UNITS[f.name]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f.name, f"expected a number in SI units, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f.name, f"{format_si(value, unit)} must be finite")
        if constraint == "positive" and value <= 0:
            raise ParameterError(f.name, f"{format_si(value, unit)} must be positive")
        if constraint == "nonnegative" and value < 0:
            raise ParameterError(f.name, f"{format_si(value, unit)} must be zero or positive")
        object.__setattr__(obj, f.name, value)


def coil_spring_rate(
    wire_diameter: float, mean_diameter: float, active_coils: float, shear_modulus: float
) -> float:
    """Rate of a helical compression spring, ``K = G d^4 / (8 D^3 n)``.

    Parameters
    ----------
    wire_diameter
        Wire diameter ``d`` [m].
    mean_diameter
        Mean coil diameter ``D`` [m] (outer diameter minus one wire diameter).
    active_coils
        Number of active coils ``n`` [-].
    shear_modulus
        Shear modulus ``G`` of the wire [Pa] (spring steel: about 79.3 GPa).

    Returns
    -------
    float
        Spring rate [N/m].

    Notes
    -----
    ``d`` and ``D`` are the wire and mean coil diameters (e.g. Shigley's
    *Mechanical Engineering Design*, Eq. 10-9). They are not the coil's inner
    and outer diameters, as Palli et al. (2022) describe them.

    Examples
    --------
    >>> round(coil_spring_rate(0.012, 0.110, 6.5, 79.3e9), 1)
    23758.4
    """
    coil = Coil(wire_diameter, mean_diameter, active_coils, shear_modulus)
    return coil.rate


@dataclass(frozen=True)
class Coil:
    """Helical coil spring geometry; its rate is ``G d^4 / (8 D^3 n)``.

    Parameters
    ----------
    wire_diameter
        Wire diameter ``d`` [m], > 0.
    mean_diameter
        Mean coil diameter ``D`` [m], > ``d``.
    active_coils
        Number of active coils ``n`` [-], > 0.
    shear_modulus
        Shear modulus ``G`` [Pa], > 0.
    """

    wire_diameter: float
    mean_diameter: float
    active_coils: float
    shear_modulus: float

    def __post_init__(self) -> None:
        _check(self)
        if self.mean_diameter <= self.wire_diameter:
            raise ParameterError(
                "mean_diameter",
                f"{format_si(self.mean_diameter, 'm')} must exceed the wire diameter "
                f"{format_si(self.wire_diameter, 'm')} (D is the mean coil diameter)",
            )

    @property
    def rate(self) -> float:
        """Spring rate [N/m]."""
        d, D, n, G = self.wire_diameter, self.mean_diameter, self.active_coils, self.shear_modulus
        return G * d**4 / (8.0 * D**3 * n)


@dataclass(frozen=True)
class Body:
    """The sprung mass.

    Parameters
    ----------
    mass
        Sprung mass [kg], > 0.
    pitch_inertia
        Moment of inertia about the lateral axis through the centre of mass
        [kg·m²]; needed by ``bounce-pitch``, ``half-car`` and ``full-car``.
    roll_inertia
        Moment of inertia about the longitudinal axis [kg·m²]; ``full-car`` only.
    """

    mass: float
    pitch_inertia: float | None = None
    roll_inertia: float | None = None

    def __post_init__(self) -> None:
        _check(self)


@dataclass(frozen=True)
class Corner:
    """A suspension corner: an axle (bounce-pitch, half car) or a wheel.

    Parameters
    ----------
    spring_rate
        Suspension spring rate at the wheel [N/m], > 0.
    damping
        Suspension damping coefficient at the wheel [N·s/m], >= 0.
    distance_to_cg
        Longitudinal distance from the centre of mass to the axle [m], > 0
        (not for the quarter car).
    unsprung_mass
        Unsprung mass [kg] (quarter, half and full car).
    tire_rate
        Tyre vertical stiffness [N/m] (quarter, half and full car).
    tire_damping
        Tyre damping [N·s/m], >= 0; 0 when omitted where a tyre exists.
    track_width
        Track width of the axle [m] (full car).
    anti_roll_rate
        Roll stiffness of the axle's anti-roll bar [N·m/rad], >= 0 (full car;
        per axle, though the other full-car values are per wheel); 0 when omitted.
    coil
        The coil geometry ``spring_rate`` was computed from, kept for reports;
        when given, ``spring_rate`` must equal its rate.
    """

    spring_rate: float
    damping: float
    distance_to_cg: float | None = None
    unsprung_mass: float | None = None
    tire_rate: float | None = None
    tire_damping: float | None = None
    track_width: float | None = None
    anti_roll_rate: float | None = None
    coil: Coil | None = None

    def __post_init__(self) -> None:
        _check(self)
        if self.coil is not None and not math.isclose(
            self.coil.rate, self.spring_rate, rel_tol=1e-12
        ):
            raise ParameterError(
                "spring_rate",
                f"{format_si(self.spring_rate, 'N/m')} differs from the coil's rate "
                f"{format_si(self.coil.rate, 'N/m')}",
            )

    @classmethod
    def from_coil(cls, coil: Coil, **values: Any) -> Corner:
        """Build a corner whose spring rate comes from ``coil``."""
        return cls(spring_rate=coil.rate, coil=coil, **values)


@dataclass(frozen=True)
class TemplateSpec:
    """Which parameters a template needs.

    Attributes
    ----------
    corners
        Corner names, e.g. ``("front", "rear")``.
    body
        Required :class:`Body` fields.
    required, optional
        Required and optional :class:`Corner` fields (optional ones default to 0).
    dof
        Generalised coordinates, in order.
    summary
        One line for listings.
    wheels_per_corner
        Wheels a corner stands for: 2 where a corner is an axle (``bounce-pitch``,
        ``half-car``), 1 where it is a wheel.
    """

    corners: tuple[str, ...]
    body: tuple[str, ...]
    required: tuple[str, ...]
    optional: tuple[str, ...]
    dof: tuple[str, ...]
    summary: str
    wheels_per_corner: int = 1


_WHEEL = ("spring_rate", "damping", "unsprung_mass", "tire_rate")

#: The templates and what each needs.
TEMPLATES: dict[str, TemplateSpec] = {
    "quarter-car": TemplateSpec(
        corners=("wheel",),
        body=("mass",),
        required=_WHEEL,
        optional=("tire_damping",),
        dof=("body.bounce", "wheel.hop"),
        summary="sprung and unsprung mass on a suspension and a tyre (2 DOF)",
    ),
    "bounce-pitch": TemplateSpec(
        corners=("front", "rear"),
        body=("mass", "pitch_inertia"),
        required=("distance_to_cg", "spring_rate", "damping"),
        optional=(),
        dof=("body.bounce", "body.pitch"),
        summary="rigid body in bounce and pitch on front and rear spring-dampers (2 DOF)",
        wheels_per_corner=2,
    ),
    "half-car": TemplateSpec(
        corners=("front", "rear"),
        body=("mass", "pitch_inertia"),
        required=("distance_to_cg", *_WHEEL),
        optional=("tire_damping",),
        dof=("body.bounce", "body.pitch", "front.hop", "rear.hop"),
        summary="bounce, pitch, front and rear wheel hop (4 DOF)",
        wheels_per_corner=2,
    ),
    "full-car": TemplateSpec(
        corners=("front", "rear"),
        body=("mass", "pitch_inertia", "roll_inertia"),
        required=("distance_to_cg", *_WHEEL, "track_width"),
        optional=("tire_damping", "anti_roll_rate"),
        dof=(
            "body.bounce",
            "body.pitch",
            "body.roll",
            "front_left.hop",
            "front_right.hop",
            "rear_left.hop",
            "rear_right.hop",
        ),
        summary="bounce, pitch, roll and four wheel hops, anti-roll bars (7 DOF)",
    ),
}

_CORNER_NAMES = ("wheel", "front", "rear")


def check_template(template: object) -> None:
    """Raise a :class:`ParameterError` (field ``model``) unless ``template`` names a template."""
    if not isinstance(template, str) or template not in TEMPLATES:
        raise ParameterError(
            "model",
            f"{template!r} is not a template; expected one of "
            f"{', '.join(TEMPLATES)}{did_you_mean(str(template), list(TEMPLATES))}",
        )


_NUMERIC_CORNER = tuple(f.name for f in fields(Corner) if f.name != "coil")


@dataclass(frozen=True)
class Vehicle:
    """A vehicle: a template, a body and its corners, all SI.

    Parameters
    ----------
    template
        ``"quarter-car"``, ``"bounce-pitch"``, ``"half-car"`` or ``"full-car"``.
    body
        The sprung mass.
    front, rear
        The axles (per axle in bounce-pitch and half car, per wheel in the full car).
    wheel
        The quarter car's only corner.
    name
        Free text.
    source
        Where the numbers come from (a citation), for presets.

    Examples
    --------
    >>> car = Vehicle(
    ...     "bounce-pitch",
    ...     Body(mass=1000.0, pitch_inertia=810.0),
    ...     front=Corner(distance_to_cg=1.0, spring_rate=18e3, damping=0.0),
    ...     rear=Corner(distance_to_cg=1.5, spring_rate=22e3, damping=0.0),
    ... )
    >>> car.parameters()["front.spring_rate"]
    18000.0
    """

    template: Template
    body: Body
    front: Corner | None = None
    rear: Corner | None = None
    wheel: Corner | None = None
    name: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        check_template(self.template)
        spec = TEMPLATES[self.template]
        for name in ("pitch_inertia", "roll_inertia"):
            present = getattr(self.body, name) is not None
            if name in spec.body and not present:
                raise ParameterError(f"body.{name}", f"is required for a {self.template}")
            if name not in spec.body and present:
                raise ParameterError(f"body.{name}", f"is not a parameter of a {self.template}")
        for corner_name in _CORNER_NAMES:
            corner = getattr(self, corner_name)
            if corner_name in spec.corners and corner is None:
                raise ParameterError(corner_name, f"is required for a {self.template}")
            if corner_name not in spec.corners and corner is not None:
                raise ParameterError(corner_name, f"is not part of a {self.template}")
            if corner is None:
                continue
            updates = {}
            for name in _NUMERIC_CORNER:
                value = getattr(corner, name)
                if name in spec.required and value is None:
                    raise ParameterError(
                        f"{corner_name}.{name}", f"is required for a {self.template}"
                    )
                if name in spec.optional and value is None:
                    updates[name] = 0.0
                if name not in spec.required + spec.optional and value is not None:
                    raise ParameterError(
                        f"{corner_name}.{name}", f"is not a parameter of a {self.template}"
                    )
            if updates:
                object.__setattr__(self, corner_name, replace(corner, **updates))

    @property
    def spec(self) -> TemplateSpec:
        """The template's :class:`TemplateSpec`."""
        return TEMPLATES[self.template]

    def corners(self) -> dict[str, Corner]:
        """Return the corners by name, e.g. ``{"front": ..., "rear": ...}``."""
        return {name: getattr(self, name) for name in self.spec.corners}

    def parameters(self) -> dict[str, float]:
        """Every numeric parameter by dotted name, in SI.

        A corner's values count as the template counts a corner (per axle in
        ``bounce-pitch`` and ``half-car``, per wheel otherwise); :meth:`resolve` also takes
        the explicit ``<corner>.<field>_per_wheel`` and ``_per_axle`` names. A corner with
        a coil also has ``<corner>.coil.<field>`` for each of :data:`COIL_FIELDS`.

        Returns
        -------
        dict
            E.g. ``{"body.mass": 1500.0, "front.spring_rate": 30000.0, ...}``.
        """
        values = {
            f"body.{f.name}": getattr(self.body, f.name)
            for f in fields(Body)
            if getattr(self.body, f.name) is not None
        }
        for corner_name, corner in self.corners().items():
            for name in _NUMERIC_CORNER:
                value = getattr(corner, name)
                if value is not None:
                    values[f"{corner_name}.{name}"] = value
            if corner.coil is not None:
                for name in COIL_FIELDS:
                    values[f"{corner_name}.coil.{name}"] = getattr(corner.coil, name)
        return values

    def resolve(self, name: str) -> tuple[str, float]:
        """Return the parameter a name means and the factor from the name's value to it.

        ``front.spring_rate_per_wheel`` of a half car is ``front.spring_rate`` (per axle)
        with factor 2; ``front.spring_rate_per_axle`` of a full car is ``front.spring_rate``
        (per wheel) with factor 0.5; a name of :meth:`parameters` is itself, factor 1.

        Raises
        ------
        ParameterError
            For a name that is not a parameter of this vehicle (the closest are suggested).
        """
        known = self.parameters()
        if name in known:
            return name, 1.0
        group, _, field = name.rpartition(".")
        wheels = self.spec.wheels_per_corner
        for suffix, factor in (("_per_wheel", float(wheels)), ("_per_axle", wheels / 2.0)):
            base = f"{group}.{field.removesuffix(suffix)}"
            if field.endswith(suffix) and base in known:
                if field_of(name) == "anti_roll_rate":  # an anti-roll bar is an axle's
                    if suffix == "_per_wheel":
                        break
                    return base, 1.0
                if suffix == "_per_axle" and self.template == "quarter-car":
                    raise ParameterError(name, "a quarter car's corner is one wheel, not an axle")
                return base, factor
        # the template's own names first: the explicit ones only where none is close
        aliases = [
            f"{key}{suffix}"
            for key in known
            if field_of(key) in PER_WHEEL_FIELDS
            for suffix in _SUFFIXES
        ]
        hint = did_you_mean(name, list(known), n=3, cutoff=0.5) or did_you_mean(
            name, aliases, n=3, cutoff=0.5
        )
        raise ParameterError(name, f"is not a parameter of this {self.template}{hint}")

    def parameter(self, name: str) -> float:
        """Return a parameter's value [SI] in the meaning of its name (see :meth:`resolve`)."""
        key, factor = self.resolve(name)
        return self.parameters()[key] / factor

    def parameter_unit(self, name: str) -> str:
        """Return a parameter's SI unit, e.g. ``"N/m"`` (see :meth:`resolve`)."""
        return unit_of(self.resolve(name)[0])

    def with_parameters(self, values: Mapping[str, float | str]) -> Vehicle:
        """Return a new vehicle with some parameters changed.

        Parameters
        ----------
        values
            New values by dotted name (any name :meth:`resolve` takes), each a number in
            SI units or a string with units (``"45 kN/m"``), as in vehicle files.

        Returns
        -------
        Vehicle
            A new vehicle; this one is unchanged. A corner with a coil keeps it when a
            coil field changes (its rate follows); a changed ``spring_rate`` replaces the
            coil with that plain rate (``ridelab check`` says so beside the rate).

        Raises
        ------
        ParameterError
            For an unknown name (the closest valid names are suggested), a value with
            the wrong unit, an invalid value, or a corner's ``spring_rate`` changed with
            its coil's fields at once.
        """
        changes: dict[str, dict[str, float]] = {}
        named: dict[str, str] = {}
        for name, value in values.items():
            key, factor = self.resolve(name)
            if key in named:
                raise ParameterError(name, f"names the same parameter as {named[key]}")
            named[key] = name
            si = to_si_in(value, unit_of(key), name) if isinstance(value, str) else value
            group, field = key.split(".", 1)
            changes.setdefault(group, {})[field] = si * factor if factor != 1.0 else si
        updated: dict[str, Any] = {}
        for group, group_changes in changes.items():
            try:
                if group == "body":
                    updated["body"] = replace(self.body, **group_changes)
                else:
                    updated[group] = _changed_corner(getattr(self, group), group, group_changes)
            except ParameterError as exc:
                raise exc.within(group) from None
        return replace(self, **updated)


def _changed_corner(corner: Corner, group: str, changes: dict[str, float]) -> Corner:
    """Return ``corner`` with ``changes`` (field -> SI value; ``coil.<field>`` for the coil)."""
    coil = {k.removeprefix("coil."): v for k, v in changes.items() if k.startswith("coil.")}
    plain = {k: v for k, v in changes.items() if not k.startswith("coil.")}
    if coil and "spring_rate" in plain:
        raise ParameterError(
            "spring_rate",
            f"given with the coil's {', '.join(f'{group}.coil.{k}' for k in coil)}: the rate "
            "follows from the coil; give one or the other",
        )
    if coil:
        assert corner.coil is not None  # resolve() offers coil fields only with a coil
        try:
            new_coil = replace(corner.coil, **coil)
        except ParameterError as exc:
            raise exc.within("coil") from None
        return replace(corner, **plain, spring_rate=new_coil.rate, coil=new_coil)
    if "spring_rate" in plain:
        plain["coil"] = None  # a plain rate replaces the coil it came from
    return replace(corner, **plain)
