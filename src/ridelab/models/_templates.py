"""The vehicle templates, each lowered to the linear form by :func:`assemble`.

Conventions (ISO 8855 axes: x forward, y left, z up)
-----------------------------------------------------
* ``body.bounce`` ``z`` [m]: vertical displacement of the centre of mass from
  static equilibrium, positive up. Wheel hops ``<corner>.hop`` [m] likewise.
* ``body.pitch`` ``theta`` [rad]: rotation about the y axis (pointing left) by
  the right-hand rule, so **positive pitch is nose down**.
* ``body.roll`` ``phi`` [rad]: rotation about the x axis (pointing forward), so
  **positive roll lifts the left side**.
* A body point at ``(x, y)`` from the centre of mass moves ``z - x theta + y phi``.
* Suspension and tyre deflections are **positive in compression**:
  ``suspension_deflection = z_wheel - z_body_point`` (or ``r - z_body_point``
  without a wheel) and ``tire_deflection = r - z_wheel``.
* Forces (``<corner>.tire_force``, ``<corner>.suspension_force``) are the
  dynamic parts (the static load excluded), positive in compression.
* Road inputs ``<corner>.road`` [m] are road elevations under each tyre,
  positive up.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from .._errors import ModelError
from ._linear import LinearModel, make_channel
from ._structure import (
    AntiRollBar,
    Connection,
    Point,
    Quantity,
    RigidBody,
    RoadPoint,
    Structure,
    lower,
)
from ._vehicle import FIELD_UNITS, Vehicle

__all__ = ["body_point_channels", "build_model", "template_structure"]


def _quantity(values: dict[str, float], name: str, symbol: str, factor: float = 1.0) -> Quantity:
    """Return the parameter ``name`` (``"front.spring_rate"``) of ``values`` as a Quantity."""
    return Quantity(name, values[name], symbol, FIELD_UNITS[name.split(".")[1]][0], factor)


def _axle(
    values: dict[str, float],
    corner: str,
    params: str,
    symbols: tuple[str, str, str, str],
    *,
    body_point: str,
    wheel: str | None,
) -> list[Connection]:
    """Return the suspension (and tyre, with a wheel) of ``corner``, parameters of ``params``.

    ``values`` are the vehicle's parameters; ``symbols`` names the spring rate, damping,
    tyre rate and tyre damping.
    """
    q = functools.partial(_quantity, values)
    k, c, kt, ct = symbols
    parts = [
        Connection(
            f"{corner}.suspension",
            "suspension",
            body_point,
            wheel or f"{corner}.road",
            q(f"{params}.spring_rate", k),
            q(f"{params}.damping", c),
            (f"{corner}.suspension_deflection", f"{corner}.suspension_force"),
            ground_force="" if wheel else f"{corner}.tire_force",
        )
    ]
    if wheel is not None:
        tire_damping = values.get(f"{params}.tire_damping", 0.0)
        parts.append(
            Connection(
                f"{corner}.tire",
                "tire",
                wheel,
                f"{corner}.road",
                q(f"{params}.tire_rate", kt),
                q(f"{params}.tire_damping", ct) if tire_damping > 0 else None,
                (f"{corner}.tire_deflection", f"{corner}.tire_force"),
            )
        )
    return parts


def _on_axles(
    vehicle: Vehicle,
    values: dict[str, float],
    points: list[Point],
    wheels: list[RigidBody],
    inputs: list[RoadPoint],
    connections: list[Connection | AntiRollBar],
    coordinate_symbols: dict[str, str],
    input_symbols: dict[str, str],
) -> Structure:
    """Return the structure of a body (bounce, pitch and, in the full car, roll) on its axles."""
    q = functools.partial(_quantity, values)
    roll = vehicle.body.roll_inertia is not None
    body = RigidBody(
        "body",
        ("bounce", "pitch", "roll") if roll else ("bounce", "pitch"),
        mass=q("body.mass", "m"),
        pitch_inertia=q("body.pitch_inertia", "J_y"),
        roll_inertia=q("body.roll_inertia", "J_x") if roll else None,
        points=tuple(points),
    )
    return Structure(
        vehicle.name,
        vehicle.template,
        (body, *wheels),
        tuple(inputs),
        tuple(connections),
        coordinate_symbols=coordinate_symbols,
        input_symbols=input_symbols,
    )


def _pitch_plane(vehicle: Vehicle, *, wheels: bool) -> Structure:
    """Return the bounce-pitch (``wheels=False``) or half car: a body on two axles."""
    values = vehicle.parameters()
    q = functools.partial(_quantity, values)
    points, bodies, inputs, connections = [], [], [], []
    coordinate_symbols = {"body.bounce": "z", "body.pitch": "theta"}
    input_symbols = {}
    for axle, symbol, sign in (("front", "a", 1.0), ("rear", "b", -1.0)):
        s = axle[0]
        x = q(f"{axle}.distance_to_cg", symbol, sign)
        points.append(Point(axle, x))
        inputs.append(RoadPoint(f"{axle}.road", x))
        input_symbols[f"{axle}.road"] = f"r_{s}"
        if wheels:
            bodies.append(RigidBody(axle, ("hop",), mass=q(f"{axle}.unsprung_mass", f"m_u{s}")))
            coordinate_symbols[f"{axle}.hop"] = f"z_u{s}"
        connections += _axle(
            values,
            axle,
            axle,
            (f"k_{s}", f"c_{s}", f"k_t{s}", f"c_t{s}"),
            body_point=f"body.{axle}",
            wheel=axle if wheels else None,
        )
    return _on_axles(
        vehicle, values, points, bodies, inputs, connections, coordinate_symbols, input_symbols
    )


def quarter_car(vehicle: Vehicle) -> Structure:
    r"""Lower a ``quarter-car`` vehicle.

    ::

              ^ z_s  body.bounce
         +---------+
         |   m_s   |   body.mass
         +---------+
           |     |
          k_s   c_s    wheel.spring_rate, wheel.damping
           |     |
         +---------+
         |   m_u   |   wheel.unsprung_mass      ^ z_u  wheel.hop
         +---------+
           |     |
          k_t   c_t    wheel.tire_rate, wheel.tire_damping
           |     |
        ~~~~~~~~~~~~~  road r (wheel.road)

    Equations: ``m_s z_s'' = k_s (z_u - z_s) + c_s (z_u' - z_s')`` and
    ``m_u z_u'' = -k_s (z_u - z_s) - c_s (z_u' - z_s') + k_t (r - z_u) + c_t (r' - z_u')``.
    """
    values = vehicle.parameters()
    q = functools.partial(_quantity, values)
    return Structure(
        vehicle.name,
        vehicle.template,
        (
            RigidBody("body", ("bounce",), mass=q("body.mass", "m_s")),
            RigidBody("wheel", ("hop",), mass=q("wheel.unsprung_mass", "m_u")),
        ),
        (RoadPoint("wheel.road"),),
        tuple(
            _axle(
                values,
                "wheel",
                "wheel",
                ("k_s", "c_s", "k_t", "c_t"),
                body_point="body",
                wheel="wheel",
            )
        ),
        coordinate_symbols={"body.bounce": "z_s", "wheel.hop": "z_u"},
        input_symbols={"wheel.road": "r"},
    )


def bounce_pitch(vehicle: Vehicle) -> Structure:
    r"""Lower a ``bounce-pitch`` vehicle (Palli et al. 2022's half car, no wheel masses).

    ::

          rear                 CG                 front     -> x (forward)
            |<------ b -------->|<------ a ------->|
        +---+-------------------o------------------+---+
        |         m, J_y       z up, theta nose-down   |
        +---+--------------------------------------+---+
            |    |                                 |    |
           k_r  c_r                               k_f  c_f
            |    |                                 |    |
        ~~~~~~~~~~~~ r_r                      ~~~~~~~~~~~~ r_f

    ``a`` = ``front.distance_to_cg``, ``b`` = ``rear.distance_to_cg``; the axle
    points move ``z - a theta`` (front) and ``z + b theta`` (rear). Each axle's
    spring-damper acts between its body point and the road, so the
    ``<corner>.tire_force`` channel is the suspension force.
    """
    return _pitch_plane(vehicle, wheels=False)


def half_car(vehicle: Vehicle) -> Structure:
    r"""Lower a ``half-car`` vehicle: bounce, pitch and two wheel hops (4 DOF).

    ::

          rear                 CG                 front     -> x (forward)
            |<------ b -------->|<------ a ------->|
        +---+-------------------o------------------+---+
        |         m, J_y       z up, theta nose-down   |
        +---+--------------------------------------+---+
            |    |                                 |    |
           k_r  c_r                               k_f  c_f
            |    |                                 |    |
          [m_ur]  rear.hop                       [m_uf]  front.hop
            |    |                                 |    |
          k_tr  c_tr                              k_tf  c_tf
        ~~~~~~~~~~~~ r_r                      ~~~~~~~~~~~~ r_f

    Values are per axle (both wheels together). The axle points move
    ``z - a theta`` (front) and ``z + b theta`` (rear).
    """
    return _pitch_plane(vehicle, wheels=True)


def full_car(vehicle: Vehicle) -> Structure:
    r"""Lower a ``full-car`` vehicle: bounce, pitch, roll and four wheel hops (7 DOF).

    ::

        top view                 y (left)
                                  ^
           rear_left  o-----------|-----------o  front_left
                      |           |  t_f/2    |
                      |      CG   +-----------|--> x (forward)
                      |                       |
          rear_right  o-----------------------o  front_right
                      |<--- b --->|<--- a --->|

    Each wheel has its own spring, damper, unsprung mass and tyre (values per
    wheel, left and right alike), and each axle an optional anti-roll bar of
    roll stiffness ``anti_roll_rate`` [N·m/rad] acting on the angle between the
    body and the axle, ``phi - (z_left - z_right) / t``. The corner at
    ``(x, y)`` moves ``z - x theta + y phi`` with ``y = +t/2`` on the left.
    """
    values = vehicle.parameters()
    q = functools.partial(_quantity, values)
    points, bodies, inputs, connections = [], [], [], []
    coordinate_symbols = {"body.bounce": "z", "body.pitch": "theta", "body.roll": "phi"}
    input_symbols = {}
    for axle, sign_x in (("front", 1.0), ("rear", -1.0)):
        s = axle[0]
        x = q(f"{axle}.distance_to_cg", "a" if axle == "front" else "b", sign_x)
        for side, sign_y in (("left", 1.0), ("right", -1.0)):
            name, tag = f"{axle}_{side}", f"{s}{side[0]}"
            y = q(f"{axle}.track_width", f"t_{s}", sign_y / 2.0)
            points.append(Point(name, x, y))
            bodies.append(RigidBody(name, ("hop",), mass=q(f"{axle}.unsprung_mass", f"m_u{s}")))
            inputs.append(RoadPoint(f"{name}.road", x, y))
            coordinate_symbols[f"{name}.hop"] = f"z_u{tag}"
            input_symbols[f"{name}.road"] = f"r_{tag}"
            connections += _axle(
                values,
                name,
                axle,
                (f"k_{s}", f"c_{s}", f"k_t{s}", f"c_t{s}"),
                body_point=f"body.{name}",
                wheel=name,
            )
        if values[f"{axle}.anti_roll_rate"] > 0:
            connections.append(
                AntiRollBar(
                    f"{axle}.anti_roll_bar",
                    f"{axle}_left.suspension",
                    f"{axle}_right.suspension",
                    q(f"{axle}.anti_roll_rate", f"k_ar{s}"),
                )
            )
    return _on_axles(
        vehicle, values, points, bodies, inputs, connections, coordinate_symbols, input_symbols
    )


_BUILDERS: dict[str, Callable[[Vehicle], Structure]] = {
    "quarter-car": quarter_car,
    "bounce-pitch": bounce_pitch,
    "half-car": half_car,
    "full-car": full_car,
}


def build_model(vehicle: Vehicle | Structure) -> LinearModel:
    """Lower a vehicle or a user-defined model to its :class:`LinearModel`.

    The linear form is ``M q'' + C q' + K q = Kr r + Cr r'``.

    Parameters
    ----------
    vehicle
        Any :class:`Vehicle`, or a :class:`~ridelab.Structure` (a user-defined
        model, e.g. from :func:`ridelab.load_structure`).

    Returns
    -------
    LinearModel
        With the template's coordinates, road inputs and channels: for each
        coordinate its displacement, ``_velocity`` and ``_acceleration``; for
        each corner ``.road``, ``.suspension_deflection``, ``.suspension_force``,
        ``.tire_force`` and (with a wheel) ``.tire_deflection``. A structure's
        channels are those of :func:`ridelab.models._structure.lower`.

    Raises
    ------
    ModelError
        If the model has a rigid-body mode (a coordinate nothing restores).

    Examples
    --------
    >>> from ridelab import load_vehicle
    >>> model = build_model(load_vehicle("palli2022-innova"))
    >>> model.coordinates
    ('body.bounce', 'body.pitch')
    """
    if isinstance(vehicle, Structure):
        return lower(vehicle)
    return lower(template_structure(vehicle))


#: Vehicle parameter fields that enter the linear form linearly (masses, inertias, rates and
#: damping coefficients); distances and track widths place the points, and so do not.
LINEAR_FIELDS = frozenset(
    {
        "mass",
        "pitch_inertia",
        "roll_inertia",
        "spring_rate",
        "damping",
        "unsprung_mass",
        "tire_rate",
        "tire_damping",
        "anti_roll_rate",
    }
)


def linear_parameters(base: Vehicle | Structure) -> frozenset[str]:
    """Return the parameters of a vehicle or model that its linear form is affine in.

    For a vehicle, the fields of :data:`LINEAR_FIELDS` (a tyre damping of 0 included,
    though its damper is then absent); for a user model,
    :meth:`~ridelab.Structure.linear_parameters`.
    """
    if isinstance(base, Structure):
        return base.linear_parameters()
    return frozenset(name for name in base.parameters() if name.split(".", 1)[-1] in LINEAR_FIELDS)


def template_structure(vehicle: Vehicle) -> Structure:
    """Return a vehicle's parts: its bodies, points, road inputs and connections.

    Parameters are :class:`~ridelab.models._structure.Quantity` objects named as
    in :meth:`Vehicle.parameters` (``"front.spring_rate"`` ...), with the
    symbols of the template's docstring (``k_f``, ``c_f``, ``a``, ``b`` ...).

    Returns
    -------
    Structure
    """
    return _BUILDERS[vehicle.template](vehicle)


def body_point_channels(model: LinearModel, name: str, x: float, y: float = 0.0) -> LinearModel:
    """Add the vertical motion of a body point (a seat, say) to a model's channels.

    Parameters
    ----------
    model
        A model whose body coordinates are ``body.bounce`` and optionally
        ``body.pitch`` and ``body.roll``.
    name
        Channel prefix: adds ``<name>.displacement`` [m], ``<name>.velocity``
        [m/s] and ``<name>.acceleration`` [m/s²], positive up.
    x, y
        Position of the point from the centre of mass [m], x forward, y left.

    Returns
    -------
    LinearModel
        A new model with the three channels added.

    Raises
    ------
    ModelError
        If the model has no body bounce, or the point is off an axis the model
        cannot rotate about.
    """
    if "body.bounce" not in model.coordinates:
        raise ModelError("a body point needs a body.bounce coordinate")
    row = np.zeros(model.n_dof)
    row[model.coordinates.index("body.bounce")] = 1.0
    for label, coefficient, offset, axis in (
        ("body.pitch", -x, x, "x"),
        ("body.roll", y, y, "y"),
    ):
        if label in model.coordinates:
            row[model.coordinates.index(label)] = coefficient
        elif offset != 0.0:
            raise ModelError(f"{name}: {axis} = {offset} m, but the model has no {label}")
    n, m = model.n_dof, model.n_inputs
    where = f"body point ({x:g} m, {y:g} m)"
    return model.with_channels(
        [
            make_channel(f"{name}.displacement", "m", n, m, displacement=row, description=where),
            make_channel(f"{name}.velocity", "m/s", n, m, velocity=row, description=where),
            make_channel(
                f"{name}.acceleration", "m/s^2", n, m, acceleration=row, description=where
            ),
        ]
    )
