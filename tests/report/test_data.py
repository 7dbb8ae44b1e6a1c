"""report.json against independent recomputations, and reports of every kind of model."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from tests.conftest import TEMPLATE_NAMES

from ridelab import (
    Body,
    Corner,
    ParameterError,
    Vehicle,
    VehicleFileError,
    build_model,
    load_model,
    load_vehicle,
    ride_metrics,
)
from ridelab.report import report_data
from ridelab.standards.iso_8608 import class_spectrum

SHORT = {"free_duration": 4.0, "road_duration": 2.0, "points": 20, "ride_speeds": [20.0]}


def _model():
    return build_model(load_vehicle("palli2022-innova"))


def _state_matrix(model):
    n = model.n_dof
    Minv = np.linalg.inv(model.M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ model.K, -Minv @ model.C]])


def test_eigenvalues_in_json_are_those_of_the_state_matrix(document):
    eigenvalues = np.linalg.eigvals(_state_matrix(_model()))
    upper = np.sort_complex(eigenvalues[eigenvalues.imag > 0])
    reported = [complex(*mode["eigenvalue"]) for mode in document["modes"]["modes"]]
    assert np.allclose(np.sort_complex(reported), upper, rtol=1e-10)
    for mode, value in zip(document["modes"]["modes"], reported, strict=True):
        assert mode["damping_ratio"] == pytest.approx(-value.real / abs(value), rel=1e-10)


def test_steady_state_amplitudes_solve_the_dynamic_stiffness(document):
    model = _model()
    road = document["road_response"]
    omega = road["forcing_frequency_rad_s"]
    assert omega == pytest.approx(2 * np.pi * (50 / 3.6) / 5.0, rel=1e-12)
    x = np.array([p[0] for p in model.input_positions])
    lags = x.max() - x  # distance behind the front tyre
    dynamic = model.K - omega**2 * model.M + 1j * omega * model.C
    forcing = model.Kr + 1j * omega * model.Cr
    for key, phases in (
        ("steady_state", 2 * np.pi / 5.0 * lags),  # the exact delay
        ("steady_state_rear_phase", np.where(lags > 0, np.pi, 0.0)),  # the paper's 180 deg
    ):
        Q = 0.01 * np.linalg.solve(dynamic, forcing @ np.exp(-1j * phases))
        for i, label in enumerate(model.coordinates):
            assert road[key][label]["amplitude"] == pytest.approx(abs(Q[i]), rel=1e-9)


def test_frequency_response_peaks_and_denominator(document, reproduction):
    model = _model()
    section = document["frequency_response"]
    f = np.geomspace(*section["frequency_range_hz"], section["points"])
    w = 2 * np.pi * f
    H = np.array(
        [
            np.linalg.solve(
                model.K - wk**2 * model.M + 1j * wk * model.C, model.Kr + 1j * wk * model.Cr
            )
            for wk in w
        ]
    )  # (K, n, m)
    for i, out in enumerate(model.coordinates):
        for j, inp in enumerate(model.inputs):
            peak = section["peaks"][out][inp]
            k = int(np.argmax(np.abs(H[:, i, j])))
            assert peak["magnitude"] == pytest.approx(abs(H[k, i, j]), rel=1e-9)
            assert peak["frequency_hz"] == pytest.approx(f[k], rel=1e-12)
    poly = np.real(np.poly(np.linalg.eigvals(_state_matrix(model))))
    assert section["transfer_functions"]["denominator"] == pytest.approx(poly.tolist(), rel=1e-8)


def test_free_response_psd_peaks_match_lsim_and_welch(document, reproduction):
    model = _model()
    A = _state_matrix(model)
    for free, entry in zip(reproduction.report.free, document["free_responses"], strict=True):
        t = free.time
        x0 = np.concatenate([free.initial, np.zeros(model.n_dof)])
        system = scipy.signal.StateSpace(A, np.zeros((4, 1)), np.eye(4), np.zeros((4, 1)))
        _, y, _ = scipy.signal.lsim(system, np.zeros(t.size), t, X0=x0)
        dominant = model.coordinates.index(entry["dominant"])
        fs = 1.0 / (t[1] - t[0])
        f, P = scipy.signal.welch(
            y[:, dominant], fs=fs, window="boxcar", nperseg=t.size, detrend=False
        )
        # the largest bin of the independent spectrum is within a bin of the reported peak
        top = f[np.argmax(P[1:]) + 1] if np.argmax(P) == 0 else f[np.argmax(P)]
        assert min(abs(p - top) for p in entry["psd_peaks_hz"][entry["dominant"]]) <= f[1]


def test_ride_metrics_in_json_are_the_analysis(document):
    model = _model()
    rows = document["ride_metrics"]["rows"]
    assert {r["class"] for r in rows} == {"A", "B", "C", "D"}
    for row in rows:
        metrics = ride_metrics(model, class_spectrum(row["class"]), row["speed_m_s"])
        assert row["weighted_acceleration_rms"] == pytest.approx(
            metrics.weighted_acceleration_rms, rel=1e-12
        )
        assert row["comfort"] == metrics.comfort


def test_parameters_carry_units(document):
    units = {p["name"]: p["unit"] for p in document["parameters"]}
    assert units["body.mass"] == "kg"
    assert units["front.spring_rate"] == "N/m"
    assert units["rear.damping"] == "N*s/m"


def _vehicle(template):
    wheel = template in ("quarter-car", "half-car", "full-car")
    corner = {"spring_rate": 30e3, "damping": 2000.0}
    if wheel:
        corner |= {"unsprung_mass": 40.0, "tire_rate": 200e3}
    if template == "quarter-car":
        return Vehicle(template, Body(mass=400.0), wheel=Corner(**corner))
    full = {"track_width": 1.5} if template == "full-car" else {}
    return Vehicle(
        template,
        Body(mass=1400.0, pitch_inertia=2200.0, roll_inertia=500.0 if full else None),
        front=Corner(distance_to_cg=1.2, **corner, **full),
        rear=Corner(distance_to_cg=1.5, **corner, **full),
    )


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_every_template_reports(template):
    vehicle = _vehicle(template)
    data = report_data(vehicle, **SHORT)
    assert len(data.free) == build_model(vehicle).n_dof
    pitch = "body.pitch" in data.model.coordinates
    assert ("body.pitch" in data.frequency.output_labels) == pitch
    modes = [m for m in data.modes.undamped if m.node is not None]
    assert bool(modes) == pitch  # only a pitching body has a node
    assert data.to_dict()["vehicle"]["model"] == template


def test_a_user_model_without_a_body_skips_the_ride_metrics(tmp_path):
    path = tmp_path / "two-masses.toml"
    path.write_text(
        """
name = "Two masses"
[bodies.upper]
coordinates = ["vertical"]
mass = "300 kg"
[bodies.lower]
coordinates = ["vertical"]
mass = "40 kg"
[roads.ground]
[[connections]]
name = "spring"
upper = "upper"
lower = "lower"
stiffness = "20 kN/m"
damping = "1 kN*s/m"
[[connections]]
name = "tyre"
upper = "lower"
lower = "ground.road"
stiffness = "200 kN/m"
""",
        encoding="utf-8",
    )
    data = report_data(str(path), **SHORT)
    assert data.ride.rows == () and data.ride.unavailable
    assert data.frequency.output_labels == ("upper.vertical",)
    assert data.template == ""


def test_user_models_from_examples_report():
    data = report_data("examples/cab-on-frame-truck.toml", **SHORT)
    assert data.model.coordinates == load_model("examples/cab-on-frame-truck.toml").coordinates
    assert data.ride.rows  # it has a body.bounce


def test_published_values_beside_ridelab():
    data = report_data("barton2018-quarter", **SHORT)
    rows = {r.quantity: r for r in data.published}
    shape = rows["undamped.bounce.shape.wheel.hop"]
    assert shape.ridelab == pytest.approx(0.104, abs=5e-4)
    assert all(r.status == "agrees" for r in data.published)
    palli = report_data("palli2022-innova", **SHORT)
    statuses = {r.quantity + r.where: r.status for r in palli.published}
    assert statuses["damped.pitch.natural_frequencySec. 3.1, after Eq. 10"] == "differs"
    assert statuses["damped.bounce.damped_frequencyEq. 9"] == "agrees"


def test_bad_inputs_are_refused():
    with pytest.raises(ParameterError, match="speed"):
        report_data("ctms-bus", road="sine:amplitude=10mm,wavelength=5m", **SHORT)
    with pytest.raises(ParameterError):
        report_data("ctms-bus", road="sine:amplitude=10mm", speed=10.0, **SHORT)
    with pytest.raises(ParameterError, match="rear_phase"):
        report_data(
            "ctms-bus", road="step:height=1cm,position=1m", speed=10.0, rear_phase=1.0, **SHORT
        )


def test_a_bad_published_table_is_one_clear_error(tmp_path):
    path = tmp_path / "car.toml"
    text = open("src/ridelab/presets/rao-car.toml", encoding="utf-8").read()
    path.write_text(text.replace('unit = "rad/s"', 'unit = "Hz"', 1), encoding="utf-8")
    with pytest.raises(VehicleFileError, match=r"published.values\[0\].unit: 'Hz'"):
        load_vehicle(str(path))
    path.write_text(text.replace("undamped.bounce.frequency", "undamped.bounce.frequncy", 1))
    with pytest.raises(VehicleFileError, match="did you mean 'frequency'"):
        load_vehicle(str(path))
    path.write_text(text.replace("undamped.bounce.frequency", "undamped.roll.frequency", 1))
    with pytest.raises(VehicleFileError, match="no undamped mode 'roll'"):
        report_data(str(path), **SHORT)
