"""ridelab frf, ride and comfort: JSON contracts, figures and one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from tests.conftest import run_cli as run

from ridelab import build_model, frequency_response, load_vehicle
from ridelab.analysis import ride_metrics
from ridelab.standards.iso_2631_1 import weighting_magnitude
from ridelab.standards.iso_8608 import class_spectrum


def test_frf_json_and_plot(capsys, tmp_path):
    plot = tmp_path / "bode.png"
    code, out, _ = run(
        capsys,
        "frf",
        "ctms-bus",
        "--input",
        "wheel",
        "--output",
        "body.bounce",
        "--fmin",
        "0.5",
        "--fmax",
        "20Hz",
        "--points",
        "50",
        "--plot",
        str(plot),
        "--json",
    )
    assert code == 0 and plot.stat().st_size > 1000
    data = json.loads(out)
    assert set(data) == {"frequency_hz", "magnitude", "phase_deg"}
    f = np.array(data["frequency_hz"])
    model = build_model(load_vehicle("ctms-bus"))
    H = frequency_response(model, 2 * np.pi * f, ["body.bounce"]).fresp[0, 0, :]
    np.testing.assert_allclose(data["magnitude"], np.abs(H), rtol=1e-12)
    np.testing.assert_allclose(data["phase_deg"], np.degrees(np.angle(H)), atol=1e-9)


def test_ride_json_contract(capsys):
    code, out, _ = run(
        capsys,
        "ride",
        "ctms-bus",
        "--road",
        "iso8608:class=C",
        "--speed",
        "72km/h",
        "--travel",
        "10cm",
        "--json",
    )
    assert code == 0
    data = json.loads(out)
    assert {
        "body_acceleration_rms",
        "weighted_acceleration_rms",
        "comfort",
        "suspension_travel_rms",
        "dynamic_tire_load_ratio_rms",
    } <= set(data)
    expected = ride_metrics(
        build_model(load_vehicle("ctms-bus")), class_spectrum("C"), 20.0, travel=0.1
    )
    assert data["weighted_acceleration_rms"] == pytest.approx(expected.weighted_acceleration_rms)
    assert data["suspension_travel_rms"]["wheel"] == pytest.approx(
        expected.suspension_travel_rms["wheel"]
    )


def test_comfort_of_a_sine_record(capsys, tmp_path):
    fs, f0 = 2000.0, 4.0
    t = np.arange(0, 20, 1 / fs)
    pd.DataFrame({"time": t, "az": 1.0 * np.sin(2 * np.pi * f0 * t)}).to_csv(
        tmp_path / "r.csv", index=False
    )
    code, out, _ = run(capsys, "comfort", str(tmp_path / "r.csv"), "--column", "az", "--json")
    assert code == 0
    data = json.loads(out)
    expected = weighting_magnitude("Wk", f0) / np.sqrt(2)
    assert data["weighting"] == "Wk"
    assert data["weighted_rms"] == pytest.approx(expected, rel=0.01)
    assert data["crest_factor"] == pytest.approx(np.sqrt(2), rel=0.05)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["frf", "--output", "body.bounse", "--speed", "10"], "unknown channel 'body.bounse'"),
        (
            ["frf", "--fmin", "10Hz", "--fmax", "1Hz", "--speed", "10"],
            "fmin: 10 Hz must be positive and below",
        ),
        (["frf", "--input", "road"], "speed: missing"),
        (["frf", "--input", "middle"], "input: 'middle': expected road or one of front, rear"),
        (
            ["ride", "--road", "sine:amplitude=1cm,wavelength=5m", "--speed", "10"],
            "need a random road",
        ),
        (["ride", "--road", "iso8608:class=C", "--speed", "0"], "speed: 0 m/s must be positive"),
    ],
)
def test_errors_one_line_exit_2(capsys, args, fragment):
    code, out, err = run(capsys, *args)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and fragment in err


@pytest.mark.parametrize(
    ("rows", "options", "fragment"),
    [
        ("time,az\n0,0\n0.001,nan\n", [], "az: sample 2 is not a number"),
        (None, ["--weighting", "Wz"], "'Wz' is not an ISO 2631-1 weighting"),
        ("time,az\n0,0\n0.001,0\n0.003,0\n", [], "uniformly spaced"),
        ("time,az\n0,0\n0.01,0\n0.02,0\n", [], "shorter than the 1 s running RMS"),
    ],
)
def test_comfort_errors(capsys, tmp_path, rows, options, fragment):
    path = tmp_path / "r.csv"
    if rows is None:
        t = np.arange(0, 5, 0.001)
        pd.DataFrame({"time": t, "az": np.sin(t)}).to_csv(path, index=False)
    else:
        path.write_text(rows)
    code, _, err = run(capsys, "comfort", str(path), "--column", "az", *options)
    assert code == 2 and len(err.strip().splitlines()) == 1 and fragment in err, err


def test_ride_time_domain_and_its_errors(capsys):
    code, out, _ = run(
        capsys,
        "ride",
        "ctms-bus",
        "--road",
        "iso8608:class=C,seed=3",
        "--speed",
        "72km/h",
        "--time-domain",
        "40s",
        "--json",
    )
    assert code == 0
    expected = ride_metrics(build_model(load_vehicle("ctms-bus")), class_spectrum("C"), 20.0)
    assert json.loads(out)["weighted_acceleration_rms"] == pytest.approx(
        expected.weighted_acceleration_rms, rel=0.1
    )
    code, _, err = run(
        capsys, "ride", "ctms-bus", "--road", "iso8608:class=C", "--speed", "20", "--lift-off"
    )
    assert code == 2 and "needs --time-domain" in err
    code, _, err = run(
        capsys,
        "ride",
        "ctms-bus",
        "--road",
        "iso8608:class=C",
        "--speed",
        "20",
        "--time-domain",
        "3s",
    )
    assert code == 2 and "must exceed the settling time" in err
