"""One parameter system: names (per wheel, per axle, a coil's), unit strings, one error type."""

from __future__ import annotations

import numpy as np
import pytest
from tests.conftest import run_cli

import ridelab
from ridelab import Body, Coil, Corner, ParameterError, Vehicle
from ridelab.standards.iso_8608 import class_spectrum

HALF = ridelab.load_vehicle("examples/half-car.toml")
FULL = ridelab.load_vehicle("examples/full-car.toml")
COIL = Coil(0.012, 0.110, 6.5, 79.3e9)
COILED = Vehicle(
    "bounce-pitch",
    Body(mass=1000.0, pitch_inertia=810.0),
    front=Corner.from_coil(COIL, distance_to_cg=1.0, damping=500.0),
    rear=Corner(distance_to_cg=1.5, spring_rate=22e3, damping=500.0),
)


def test_with_parameters_reads_unit_strings_as_the_files_do():
    changed = HALF.with_parameters({"front.spring_rate": "45 kN/m", "body.mass": "1.6 t"})
    assert changed.front.spring_rate == pytest.approx(45e3, rel=1e-15)
    assert changed.body.mass == pytest.approx(1600.0, rel=1e-15)
    structure = ridelab.load_structure("examples/seat-driver-half-car.toml")
    assert structure.with_parameters({"seat.damping": "1.2 kN*s/m"}).parameter(
        "seat.damping"
    ) == pytest.approx(1200.0, rel=1e-15)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"front.spring_rate": "3 kg"}, r"^front\.spring_rate: '3 kg' has the wrong unit"),
        ({"front.spring_rate": -1.0}, r"^front\.spring_rate: -1 N/m must be positive"),
        ({"front.sprng_rate": 1.0}, r"did you mean 'front\.spring_rate'"),
        ({"front.spring_rate": 1.0, "front.spring_rate_per_wheel": 1.0}, r"names the same"),
    ],
)
def test_a_bad_parameter_is_one_parameter_error_line(change, message):
    with pytest.raises(ParameterError, match=message) as caught:
        HALF.with_parameters(change)
    assert "\n" not in str(caught.value)


def test_a_user_models_bad_parameter_is_a_parameter_error_too():
    structure = ridelab.load_structure("examples/seat-driver-half-car.toml")
    with pytest.raises(ParameterError, match=r"seat\.damping: -4 N\*s/m must be zero or positive"):
        structure.with_parameters({"seat.damping": -4.0})
    with pytest.raises(ParameterError, match=r"did you mean 'seat\.damping'"):
        structure.with_parameters({"seat.dampng": 1.0})
    with pytest.raises(ParameterError, match=r"wrong unit"):
        structure.with_parameters({"seat.damping": "2 m"})


def test_per_wheel_and_per_axle_names_say_which_and_keep_the_templates_own():
    # a half car's corner is an axle of two wheels; a full car's is a wheel
    axle = HALF.parameters()["front.spring_rate"]
    assert HALF.parameter("front.spring_rate_per_axle") == axle
    assert HALF.parameter("front.spring_rate_per_wheel") == axle / 2
    wheel = FULL.parameters()["front.spring_rate"]
    assert FULL.parameter("front.spring_rate_per_wheel") == wheel
    assert FULL.parameter("front.spring_rate_per_axle") == 2 * wheel
    # the anti-roll bar is an axle's in the full car, and has no per-wheel value
    assert FULL.resolve("front.anti_roll_rate_per_axle") == ("front.anti_roll_rate", 1.0)
    with pytest.raises(ParameterError, match="anti_roll_rate_per_wheel"):
        FULL.resolve("front.anti_roll_rate_per_wheel")
    with pytest.raises(ParameterError, match="one wheel, not an axle"):
        ridelab.load_vehicle("ctms-bus").resolve("wheel.damping_per_axle")


def test_a_per_wheel_value_means_the_same_wheel_in_every_template():
    half = HALF.with_parameters({"front.damping_per_wheel": 1234.0})
    full = FULL.with_parameters({"front.damping_per_wheel": 1234.0})
    assert half.front.damping == 2 * 1234.0  # the axle's two dampers
    assert full.front.damping == 1234.0
    assert full.with_parameters({"front.damping_per_axle": 1234.0}).front.damping == 617.0


def test_a_coils_geometry_is_a_parameter_and_its_rate_follows():
    assert COILED.parameter("front.coil.active_coils") == 6.5
    changed = COILED.with_parameters(
        {"front.coil.active_coils": 8.0, "front.coil.wire_diameter": "13 mm"}
    )
    d, D, n, G = 0.013, 0.110, 8.0, 79.3e9
    assert changed.front.spring_rate == pytest.approx(G * d**4 / (8 * D**3 * n), rel=1e-14)
    assert changed.front.coil.active_coils == 8.0
    assert COILED.front.coil.active_coils == 6.5  # unchanged


def test_a_changed_spring_rate_replaces_the_coil_and_check_says_so(tmp_path, capsys):
    plain = COILED.with_parameters({"front.spring_rate": 20e3})
    assert plain.front.coil is None and plain.front.spring_rate == 20e3
    with pytest.raises(ParameterError, match=r"front\.spring_rate: given with the coil's"):
        COILED.with_parameters({"front.spring_rate": 20e3, "front.coil.active_coils": 7.0})
    path = tmp_path / "coiled.toml"
    path.write_text(
        'model = "bounce-pitch"\n[body]\nmass = 1000\npitch_inertia = 810\n'
        '[front]\ndistance_to_cg = 1\ndamping = 500\n[front.coil]\nwire_diameter = "12 mm"\n'
        'mean_diameter = "110 mm"\nactive_coils = 6.5\nshear_modulus = "79.3 GPa"\n'
        "[rear]\ndistance_to_cg = 1.5\nspring_rate = 22000\ndamping = 500\n"
    )
    code, out, _ = run_cli(capsys, "check", str(path))
    assert code == 0
    # the table wraps its cells: compare without the layout
    flat = "".join(c for c in out if c.isalnum() or c in "._")
    assert "avaluegivenforfront.spring_ratereplacesthecoil" in flat
    assert "front.coil.active" in flat  # the coil's fields are rows of their own


def test_a_family_varies_a_parameter_by_any_of_its_names():
    spectrum = class_spectrum("C")
    by_axle = ridelab.ride_metrics_batch(HALF, {"front.damping": [1500.0, 3000.0]}, spectrum, 20.0)
    by_wheel = ridelab.ride_metrics_batch(
        HALF, {"front.damping_per_wheel": [750.0, 1500.0]}, spectrum, 20.0
    )
    assert np.array_equal(by_axle.weighted_acceleration_rms, by_wheel.weighted_acceleration_rms)


def test_a_sweep_spec_and_identify_take_the_explicit_names(tmp_path):
    from ridelab.cli._identify import parse_unknown
    from ridelab.design import identify, parse_spec
    from ridelab.design._sweep import evaluate_designs

    text = """\
vehicle = "{vehicle}"
metrics = ["ride"]
[sampling]
method = "grid"
[parameters]
"{name}" = {{ low = "{low}", high = "{high}", count = 2 }}
[[scenarios]]
name = "C"
road = "iso8608:class=C"
speeds = ["72 km/h"]
"""
    vehicle = (tmp_path / "half.toml").resolve()
    vehicle.write_text(open("examples/half-car.toml").read())
    axle = parse_spec(
        text.format(vehicle=vehicle, name="front.damping", low="1 kN*s/m", high="3 kN*s/m")
    )
    wheel = parse_spec(
        text.format(
            vehicle=vehicle, name="front.damping_per_wheel", low="500 N*s/m", high="1.5 kN*s/m"
        )
    )
    a = evaluate_designs(axle, np.array([[1000.0], [3000.0]]))
    w = evaluate_designs(wheel, np.array([[500.0], [1500.0]]))
    assert np.array_equal(
        a["C/72kmh/weighted_acceleration_rms"], w["C/72kmh/weighted_acceleration_rms"]
    )
    # identify --unknown reads the name's own unit and meaning
    assert parse_unknown("front.spring_rate_per_wheel:5 kN/m:30 kN/m", HALF) == (
        "front.spring_rate_per_wheel",
        (5000.0, 30000.0),
    )
    with pytest.raises(ParameterError, match=r"front\.sprng_rate"):
        parse_unknown("front.sprng_rate:1:2", HALF)
    measured = [m.eigenvalue for m in ridelab.modal_analysis(ridelab.build_model(HALF)).modes]
    start = HALF.with_parameters({"front.spring_rate_per_wheel": 12e3})
    fit = identify(start, ["front.spring_rate_per_wheel"], measured)
    assert fit.estimates["front.spring_rate_per_wheel"] == pytest.approx(15e3, rel=1e-6)
