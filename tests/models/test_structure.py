"""Structures: kinematics, outputs, anti-roll bars and their errors."""

from __future__ import annotations

import numpy as np
import pytest
from tests.conftest import vehicles

from ridelab import (
    AntiRollBar,
    Body,
    Connection,
    Corner,
    ModelError,
    ParameterError,
    Point,
    Quantity,
    RigidBody,
    RoadPoint,
    Structure,
    Vehicle,
    build_model,
    template_structure,
)


def q(name: str, value: float, unit: str = "") -> Quantity:
    return Quantity(name, value, name.replace(".", "_"), unit)


def beam(**extra) -> Structure:
    """A body in bounce, pitch and roll on four springs to the road at (+-1, +-0.5) m."""
    corners = [("fl", 1.0, 0.5), ("fr", 1.0, -0.5), ("rl", -1.0, 0.5), ("rr", -1.0, -0.5)]
    body = RigidBody(
        "body",
        ("bounce", "pitch", "roll"),
        q("m", 1000.0),
        q("jy", 800.0),
        q("jx", 300.0),
        tuple(Point(c, q(f"x{c}", x), q(f"y{c}", y)) for c, x, y in corners),
    )
    inputs = tuple(RoadPoint(f"{c}.road") for c, _, _ in corners)
    springs = tuple(
        Connection(f"{c}.spring", "spring", f"body.{c}", f"{c}.road", q(f"k{c}", 2.0e4))
        for c, _, _ in corners
    )
    return Structure("beam", "", (body,), inputs, springs, **extra)


def test_point_kinematics_closed_form():
    # a point at (x, y) moves z - x theta + y phi (ISO 8855, pitch nose down, roll left up):
    # K = sum k a a^T with a = [-1, x, -y] (deflection r - z_point)
    model = build_model(beam())
    a = np.array([[-1.0, x, -y] for x, y in ((1, 0.5), (1, -0.5), (-1, 0.5), (-1, -0.5))])
    np.testing.assert_allclose(model.K, 2.0e4 * a.T @ a, rtol=1e-15)
    np.testing.assert_allclose(
        model.channel("body.fl.displacement").displacement, [1.0, -1.0, 0.5], rtol=1e-15
    )


def test_relative_output_is_the_difference_of_the_point_motions():
    from ridelab.models import Output

    model = build_model(beam(outputs=(Output("gap", "body.fl", "body.rr"),)))
    np.testing.assert_allclose(
        model.channel("gap.displacement").displacement,
        model.channel("body.rr.displacement").displacement
        - model.channel("body.fl.displacement").displacement,
    )
    assert model.channel("gap.acceleration").unit == "m/s^2"


def test_anti_roll_bar_twist_is_roll_minus_axle_roll():
    # the full car's bar: phi - (z_left - z_right) / t, from two connections' deflections
    axle = {
        "distance_to_cg": 1.2,
        "spring_rate": 3.0e4,
        "damping": 2.0e3,
        "unsprung_mass": 40.0,
        "tire_rate": 2.0e5,
    }
    vehicle = Vehicle(
        "full-car",
        Body(mass=1500.0, pitch_inertia=2500.0, roll_inertia=600.0),
        front=Corner(**axle, track_width=1.55, anti_roll_rate=2.0e4),
        rear=Corner(**axle, track_width=1.5),
    )
    model = build_model(vehicle)
    assert [e.label for e in model.elements if e.kind == "anti_roll"] == ["front.anti_roll_bar"]
    bar = next(e for e in model.elements if e.kind == "anti_roll")
    t = vehicle.front.track_width if bar.label.startswith("front") else vehicle.rear.track_width
    axle = bar.label.split(".")[0]
    expected = np.zeros(model.n_dof)
    expected[model.coordinates.index("body.roll")] = 1.0
    expected[model.coordinates.index(f"{axle}_left.hop")] = -1.0 / t
    expected[model.coordinates.index(f"{axle}_right.hop")] = 1.0 / t
    np.testing.assert_allclose(bar.coordinate_map, expected, rtol=1e-14, atol=1e-15)


pytestmark = pytest.mark.filterwarnings("ignore::hypothesis.errors.NonInteractiveExampleWarning")


def test_with_parameters_changes_values_and_refuses_unknown_names():
    s = template_structure(vehicles("half-car").example())
    changed = s.with_parameters({"front.spring_rate": 12345.0})
    assert changed.parameters()["front.spring_rate"] == 12345.0
    assert s.parameters()["front.spring_rate"] != 12345.0
    # one parameter system, one error type: a Vehicle's and a Structure's are both ParameterError
    with pytest.raises(ParameterError, match=r"did you mean 'front\.spring_rate'"):
        s.with_parameters({"front.spring_rat": 1.0})


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda s: Structure("x", "", s.bodies + s.bodies[:1], s.inputs, s.connections),
            "body names must be unique",
        ),
        (
            lambda s: Structure(
                "x", "", s.bodies, (*s.inputs, RoadPoint("spare.road")), s.connections
            ),
            "connected to nothing",
        ),
        (
            lambda s: Structure(
                "x",
                "",
                s.bodies,
                s.inputs,
                (*s.connections, AntiRollBar("bar", "fl.spring", "front.spring", q("kb", 1.0))),
            ),
            "'front.spring' is not a connection",
        ),
        (
            lambda s: Structure(
                "x",
                "",
                s.bodies,
                s.inputs,
                (*s.connections, AntiRollBar("bar", "fl.spring", "rl.spring", q("kb", 1.0))),
            ),
            "not apart in y",
        ),
    ],
)
def test_structure_errors(change, message):
    with pytest.raises(ModelError, match=message):
        change(beam())


def test_a_body_without_inertia_for_its_coordinate_is_refused():
    with pytest.raises(ModelError, match="pitch_inertia is needed"):
        RigidBody("cab", ("bounce", "pitch"), q("m", 100.0))
