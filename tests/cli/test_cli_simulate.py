"""ridelab road and ridelab simulate: files, the JSON summary, and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from tests.conftest import run_cli as run

from ridelab import (
    Sine,
    build_model,
    harmonic_steady_state,
    input_lags,
    load_vehicle,
    modal_analysis,
)


def test_simulate_paper_sine_road_with_rear_phase(capsys, tmp_path):
    out = tmp_path / "result.csv"
    code, stdout, _ = run(
        capsys,
        "simulate",
        "--road",
        "sine:amplitude=10mm,wavelength=5m",
        "--speed",
        "50km/h",
        "--rear-phase",
        "180deg",
        "--duration",
        "10s",
        "--out",
        str(out),
        "--json",
    )
    assert code == 0
    summary = json.loads(stdout)["channels"]
    model = build_model(load_vehicle())
    omega = Sine(0.01, 5.0).wavenumber * 50 / 3.6
    amplitude = harmonic_steady_state(
        model, omega, 0.01, [0.0, np.pi], ["body.bounce", "body.pitch"]
    ).amplitude
    assert summary["body.bounce"]["steady_state_amplitude"] == pytest.approx(
        amplitude[0], rel=1e-12
    )
    assert summary["body.pitch"]["steady_state_amplitude"] == pytest.approx(amplitude[1], rel=1e-12)
    frame = pd.read_csv(out)
    assert frame.columns[0] == "time" and "front.tire_force" in frame.columns
    assert summary["body.bounce"]["rms"] == pytest.approx(
        np.sqrt(np.mean(frame["body.bounce"] ** 2))
    )
    assert summary["front.road"]["peak"] == pytest.approx(0.01, rel=1e-6)


def test_simulate_with_exact_delay_uses_the_wheelbase(capsys, tmp_path):
    code, stdout, _ = run(
        capsys,
        "simulate",
        "--road",
        "sine:amplitude=10mm,wavelength=5m",
        "--speed",
        "50km/h",
        "--duration",
        "2s",
        "--out",
        str(tmp_path / "r.parquet"),
        "--json",
    )
    model = build_model(load_vehicle())
    road = Sine(0.01, 5.0)
    phases = road.wavenumber * input_lags(model)
    amplitude = harmonic_steady_state(
        model, road.wavenumber * 50 / 3.6, 0.01, phases, ["body.pitch"]
    ).amplitude
    assert code == 0
    assert json.loads(stdout)["channels"]["body.pitch"]["steady_state_amplitude"] == pytest.approx(
        amplitude[0]
    )
    assert pd.read_parquet(tmp_path / "r.parquet").shape[0] == 2001


def test_simulate_from_a_mode_reports_psd_peaks(capsys, tmp_path):
    code, stdout, _ = run(
        capsys,
        "simulate",
        "rao-car",
        "--initial-mode",
        "2",
        "--duration",
        "60s",
        "--out",
        str(tmp_path / "r.csv"),
        "--psd",
        "--json",
    )
    assert code == 0
    peaks = json.loads(stdout)["channels"]["body.pitch"]["psd_peaks_hz"]
    pitch = modal_analysis(build_model(load_vehicle("rao-car"))).modes[1]
    assert abs(peaks[0] - pitch.damped_frequency_hz) < 1 / 60


def test_road_command_writes_distance_and_elevation(capsys, tmp_path):
    out = tmp_path / "road.csv"
    code, _, _ = run(
        capsys,
        "road",
        "bump:height=50mm,length=0.5m,position=1m",
        "--length",
        "3m",
        "--dx",
        "1cm",
        "--out",
        str(out),
    )
    assert code == 0
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["distance", "elevation"]
    assert len(frame) == 301 and frame["elevation"].max() == pytest.approx(0.05)
    code, _, _ = run(
        capsys,
        "road",
        "iso8608:class=C,seed=1,tracks=independent",
        "--length",
        "100m",
        "--track-width",
        "1.5m",
        "--out",
        str(out),
    )
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["distance", "elevation_left", "elevation_right"]


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (
            ["simulate", "--road", "sinus:amplitude=1mm", "--speed", "10", "--duration", "1s"],
            "'sinus' is not a road kind",
        ),
        (
            [
                "simulate",
                "--road",
                "bump:height=1cm,length=1m",
                "--speed",
                "10",
                "--duration",
                "1s",
            ],
            "bump.position: missing",
        ),
        (
            [
                "simulate",
                "--road",
                "sine:amplitude=1cm,wavelength=5m",
                "--speed",
                "0",
                "--duration",
                "1s",
            ],
            "speed: 0 m/s must be positive",
        ),
        (
            [
                "simulate",
                "--road",
                "sine:amplitude=1cm,wavelength=5m",
                "--speed",
                "-3 m/s",
                "--duration",
                "1s",
            ],
            "must be positive",
        ),
        (
            ["simulate", "--road", "sine:amplitude=1cm,wavelength=5m", "--duration", "1s"],
            "speed: missing",
        ),
        (
            ["simulate", "ctms-bus", "--initial-mode", "1", "--duration", "1s", "--dt", "0.05"],
            "dt: 0.05 s is too coarse",
        ),
        (
            ["simulate", "--initial-mode", "7", "--duration", "1s"],
            "initial_mode: 7 is not a mode number",
        ),
        (
            ["simulate", "--initial-mode", "1", "--duration", "-1s"],
            "duration: -1 s must be positive",
        ),
        (
            [
                "simulate",
                "--road",
                "bump:height=1cm,length=1m,position=1m",
                "--speed",
                "10",
                "--rear-phase",
                "180deg",
                "--duration",
                "1s",
            ],
            "rear_phase: applies to sine roads only",
        ),
        (["simulate", "--duration", "1s"], "nothing to simulate"),
        (
            ["road", "sine:amplitude=1cm,wavelength=5m", "--length", "-5m"],
            "length: -5 m must be positive",
        ),
    ],
)
def test_errors_are_one_line_exit_2_and_leave_no_file(capsys, tmp_path, args, fragment):
    out = tmp_path / "out.csv"
    code, stdout, err = run(capsys, *args, "--out", str(out))
    assert code == 2 and stdout == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_bad_csv_road_gives_one_line(capsys, tmp_path):
    road = tmp_path / "road.csv"
    road.write_text("distance,elevation\n0,0\n1,nan\n2,0\n")
    code, _, err = run(
        capsys,
        "simulate",
        "--road",
        f"csv:path={road}",
        "--speed",
        "1",
        "--duration",
        "1s",
        "--out",
        str(tmp_path / "r.csv"),
    )
    assert code == 2 and "elevation is not a number at sample 2" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["road.csv"]


def test_simulate_with_lift_off_uses_the_nonlinear_path(capsys, tmp_path):
    args = [
        "simulate",
        "ctms-bus",
        "--road",
        "bump:height=10cm,length=0.5m,position=2m",
        "--speed",
        "10",
        "--duration",
        "1s",
        "--json",
    ]
    code, stdout, _ = run(capsys, *args, "--out", str(tmp_path / "a.csv"), "--lift-off")
    assert code == 0
    static = (2500 + 320) * 9.80665
    lifted = json.loads(stdout)["channels"]["wheel.tire_force"]
    frame = pd.read_csv(tmp_path / "a.csv")
    assert frame["wheel.tire_force"].min() == pytest.approx(-static, rel=1e-9)
    code, stdout, _ = run(capsys, *args, "--out", str(tmp_path / "b.csv"))
    linear = pd.read_csv(tmp_path / "b.csv")
    assert linear["wheel.tire_force"].min() < -static  # the linear tyre would pull
    assert lifted["peak"] != json.loads(stdout)["channels"]["wheel.tire_force"]["peak"]


def test_lift_off_on_a_sine_road_reports_no_linear_steady_state(capsys, tmp_path):
    # the closed-form steady state is the linear response's; with lift-off the tyre force
    # is clipped at the static load, so the summary leaves the key out
    args = ["simulate", "ctms-bus", "--road", "sine:amplitude=100mm,wavelength=1.8m"]
    args += ["--speed", "10", "--duration", "3s", "--json"]
    code, stdout, _ = run(capsys, *args, "--out", str(tmp_path / "a.csv"), "--lift-off")
    assert code == 0
    channels = json.loads(stdout)["channels"]
    assert all("steady_state_amplitude" not in entry for entry in channels.values())
    code, stdout, _ = run(capsys, *args, "--out", str(tmp_path / "b.csv"))
    linear = json.loads(stdout)["channels"]["wheel.tire_force"]
    assert linear["steady_state_amplitude"] > (2500 + 320) * 9.80665  # the tyre would pull


def test_a_run_too_large_for_memory_is_one_line(capsys, tmp_path):
    out = tmp_path / "r.csv"
    code, _, err = run(
        capsys, "simulate", "--initial-mode", "1", "--duration", "1e13s", "--out", str(out)
    )
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("ridelab: error: not enough memory (") and "shorter duration" in err
    assert not out.exists()


FULL_CAR = Path(__file__).resolve().parents[2] / "examples" / "full-car.toml"


def test_a_two_track_road_file_drives_the_full_car_as_the_spec_does(capsys, tmp_path):
    # ridelab road writes both tracks; csv:path= reads them back; the full car then sees
    # the road the spec itself gives, exactly (the rear tyres once they are past 0 m: the
    # file starts there and holds its first elevation before)
    spec = "iso8608:class=C,seed=1,tracks=correlated"
    road = tmp_path / "road.csv"
    code, _, _ = run(
        capsys, "road", spec, "--length", "120m", "--track-width", "1.5m", "--out", str(road)
    )
    assert code == 0
    runs = []
    for road_spec in (f"csv:path={road}", spec):
        out = tmp_path / f"run{len(runs)}.csv"
        args = ["simulate", str(FULL_CAR), "--road", road_spec, "--speed", "20"]
        code, _, err = run(capsys, *args, "--duration", "3s", "--out", str(out))
        assert code == 0, err
        runs.append(pd.read_csv(out))
    from_file, from_spec = runs
    past = from_file["time"] > 2.7 / 20  # the wheelbase is 2.7 m
    for corner in ("front_left", "front_right", "rear_left", "rear_right"):
        column = f"{corner}.road"
        np.testing.assert_array_equal(from_file[column][past], from_spec[column][past])
    for column in ("front_left.road", "front_right.road"):
        np.testing.assert_array_equal(from_file[column], from_spec[column])
    assert not np.allclose(from_file["front_left.road"], from_file["front_right.road"])


def test_the_road_file_at_a_finer_dx_is_the_road_simulate_drives(capsys, tmp_path):
    # an ISO 8608 road is realised at its own spacing and only sampled at --dx
    from ridelab import parse_road

    out = tmp_path / "road.csv"
    code, _, _ = run(capsys, "road", "iso8608:class=D,seed=2", "--length", "30m", "--dx", "1cm")
    assert code == 2  # --out is required
    run(
        capsys,
        "road",
        "iso8608:class=D,seed=2",
        "--length",
        "30m",
        "--dx",
        "1cm",
        "--out",
        str(out),
    )
    frame = pd.read_csv(out)
    profile = parse_road("iso8608:class=D,seed=2").realize(0.0, 30.0)
    np.testing.assert_allclose(
        frame["elevation"], profile.elevation(frame["distance"].to_numpy()), rtol=0, atol=1e-15
    )


def test_a_two_track_file_with_track_width_is_written_again(capsys, tmp_path):
    first, second = tmp_path / "two.csv", tmp_path / "again.csv"
    args = ["--track-width", "1.5m"]
    code, _, _ = run(
        capsys, "road", "iso8608:class=C,seed=1", "--length", "20m", "--out", str(first), *args
    )
    assert code == 0
    code, _, err = run(
        capsys, "road", f"csv:path={first}", "--length", "10m", "--out", str(second), *args
    )
    assert code == 0, err
    a, b = pd.read_csv(first), pd.read_csv(second)
    np.testing.assert_array_equal(b["elevation_right"], a["elevation_right"][: len(b)])


def test_a_size_beyond_the_address_space_is_one_line(capsys, tmp_path):
    out = tmp_path / "r.csv"
    code, _, err = run(capsys, "road", "iso8608:class=C", "--length", "1e30m", "--out", str(out))
    assert code == 2 and err.count("\n") == 1 and "not enough memory" in err
    assert not out.exists()
