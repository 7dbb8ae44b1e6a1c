"""simulate_on_road and ride_on_road: what ridelab simulate and ride do, from Python."""

from __future__ import annotations

import json

import numpy as np
import pytest
from tests.conftest import run_cli

from ridelab import (
    GRAVITY,
    ParameterError,
    RoadRun,
    Sine,
    TireLiftOff,
    load_model,
    load_vehicle,
    parse_road,
    ride_metrics,
    ride_on_road,
    road_function,
    simulate_nonlinear,
    simulate_on_road,
    time_grid,
)

SINE = "sine:amplitude=10mm,wavelength=5m"


def _cli_json(capsys, tmp_path, *args: str) -> dict:
    code, stdout, err = run_cli(capsys, *args, "--out", str(tmp_path / "r.csv"), "--json")
    assert code == 0, err
    return json.loads(stdout)


def test_the_summary_is_what_simulate_json_prints(capsys, tmp_path):
    run = simulate_on_road(load_model(), SINE, 50 / 3.6, 10.0, rear_phase=np.pi)
    args = ["simulate", "--road", SINE, "--speed", "50km/h", "--rear-phase", "180deg"]
    assert run.to_dict() == _cli_json(capsys, tmp_path, *args, "--duration", "10s")
    assert not run.nonlinear
    assert all(entry.steady_state_amplitude is not None for entry in run.summary.values())


def test_a_free_response_with_psd_is_what_simulate_json_prints(capsys, tmp_path):
    run = simulate_on_road(load_model("rao-car"), None, None, 20.0, initial_mode=2, psd=True)
    args = ["simulate", "rao-car", "--initial-mode", "2", "--duration", "20s", "--psd"]
    assert run.to_dict() == _cli_json(capsys, tmp_path, *args)
    assert run.summary["body.pitch"].psd_peaks_hz


def test_the_steady_state_amplitude_is_where_the_simulation_settles():
    run = simulate_on_road(load_model(), Sine(0.01, 5.0), 10.0, 20.0)  # the paper's car
    late = run.result.time > 15.0  # the slowest mode decays as exp(-1.4 t): long gone
    for label in ("body.bounce", "body.pitch"):
        settled = np.max(np.abs(run.result[label][late]))
        assert run.summary[label].steady_state_amplitude == pytest.approx(settled, rel=1e-3)
        assert run.summary[label].rms == pytest.approx(
            np.sqrt(np.mean(run.result[label] ** 2)), rel=1e-12
        )


def test_lift_off_takes_the_nonlinear_path_without_a_steady_state():
    model = load_model("ctms-bus")
    road = Sine(0.1, 1.8)
    run = simulate_on_road(model, road, 10.0, 3.0, lift_off=True)
    assert run.nonlinear
    assert all(entry.steady_state_amplitude is None for entry in run.summary.values())
    assert all(
        "steady_state_amplitude" not in entry for entry in run.to_dict()["channels"].values()
    )
    t = time_grid(3.0, run.result.dt)
    direct = simulate_nonlinear(
        model, t, [TireLiftOff()], road_function(model, road, 10.0, t_start=0.0, t_end=3.0)
    )
    np.testing.assert_array_equal(run.result.outputs, direct.outputs)
    linear = simulate_on_road(model, road, 10.0, 3.0)
    static = (2500 + 320) * GRAVITY  # the bus's sprung and unsprung masses [kg]
    # the tyre leaves the road: its dynamic force stops at minus the static load
    assert run.result["wheel.tire_force"].min() == pytest.approx(-static, rel=1e-9)
    assert linear.result["wheel.tire_force"].min() < -1.1 * static  # the linear tyre pulls


def test_a_vehicle_and_its_model_give_the_same_run():
    by_vehicle = simulate_on_road(load_vehicle("ctms-bus"), SINE, 10.0, 2.0)
    by_model = simulate_on_road(load_model("ctms-bus"), parse_road(SINE), 10.0, 2.0)
    assert by_vehicle.to_dict() == by_model.to_dict()


def test_the_summary_table_has_a_row_per_channel():
    run = simulate_on_road(load_model("ctms-bus"), SINE, 10.0, 2.0, outputs=["body.bounce"])
    assert isinstance(run, RoadRun)
    frame = run.to_dataframe()
    assert list(frame.index) == ["body.bounce"]
    assert list(frame.columns) == ["unit", "rms", "peak", "steady_state_amplitude"]
    assert frame.loc["body.bounce", "unit"] == "m"


@pytest.mark.parametrize(
    ("road", "speed", "options", "fragment"),
    [
        (SINE, None, {}, "speed: missing"),
        (None, 10.0, {"initial_mode": 1}, "speed: 10 m/s given without a road"),
        ("step:height=1cm,position=1m", 10.0, {"rear_phase": 1.0}, "rear_phase: applies to sine"),
        (None, None, {}, "nothing to simulate"),
    ],
)
def test_run_errors_are_one_line(road, speed, options, fragment):
    with pytest.raises(ParameterError) as error:
        simulate_on_road(load_model("ctms-bus"), road, speed, 1.0, **options)
    assert fragment in str(error.value) and "\n" not in str(error.value)


def test_ride_on_road_is_what_ride_json_prints(capsys):
    metrics = ride_on_road(load_model("ctms-bus"), "iso8608:class=C", 20.0, travel=0.1)
    direct = ride_metrics(load_model("ctms-bus"), parse_road("iso8608:class=C").spectrum, 20.0)
    assert metrics.weighted_acceleration_rms == direct.weighted_acceleration_rms
    args = ["ride", "ctms-bus", "--road", "iso8608:class=C", "--speed", "72km/h"]
    code, stdout, _ = run_cli(capsys, *args, "--travel", "10cm", "--json")
    assert code == 0 and json.loads(stdout) == json.loads(json.dumps(metrics.to_dict()))


@pytest.mark.parametrize(
    ("road", "options", "fragment"),
    [
        (SINE, {}, "ride metrics need a random road"),
        ("iso8608:class=C", {"lift_off": True}, "lift_off: needs a time_domain"),
    ],
)
def test_ride_errors_are_one_line(road, options, fragment):
    with pytest.raises(ParameterError) as error:
        ride_on_road(load_model("ctms-bus"), road, 20.0, **options)
    assert fragment in str(error.value) and "\n" not in str(error.value)
