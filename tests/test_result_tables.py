"""Every result converts to a pandas table, and the table holds the result's numbers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import ridelab
from ridelab.report import check_frequency_pair, check_inverse_eigenvalue_sum
from ridelab.standards import iso_8608
from ridelab.symbolic import derive

MODEL = ridelab.build_model(ridelab.load_vehicle("examples/half-car.toml"))
SPECTRUM = iso_8608.class_spectrum("C")


def test_a_frequency_response_table_is_long_and_holds_fresp():
    omega = np.array([1.0, 10.0, 60.0])
    response = ridelab.frequency_response(MODEL, omega, ["body.bounce", "front.tire_force"])
    table = response.to_dataframe()
    assert len(table) == 2 * MODEL.n_inputs * omega.size
    row = table[(table.output == "front.tire_force") & (table.input == "rear.road")].iloc[2]
    value = response.fresp[1, 1, 2]
    assert row.omega == 60.0 and row.real == value.real and row.imag == value.imag
    assert row.magnitude == pytest.approx(abs(value), rel=1e-15)
    batch = ridelab.frequency_response_batch([MODEL, MODEL], omega, ["body.bounce"]).to_dataframe()
    assert set(batch.variant) == {0, 1} and len(batch) == 2 * MODEL.n_inputs * omega.size


def test_time_results_are_tables_a_column_per_output():
    t = ridelab.time_grid(1.0, 1e-3)
    start = ridelab.mode_initial_state(MODEL, 1)
    result = ridelab.simulate(MODEL, t, q0=start.q0, qdot0=start.qdot0)
    table = result.to_dataframe()
    assert list(table.columns) == ["time", *result.output_labels]
    assert np.array_equal(table["body.pitch"], result["body.pitch"])
    assert list(start.to_dataframe().index) == list(MODEL.coordinates)
    batch = ridelab.simulate_batch([MODEL, MODEL], t, q0=start.q0, outputs=["body.bounce"])
    assert batch.to_dataframe()["rms.body.bounce"].tolist() == batch.rms[:, 0].tolist()
    spectrum = ridelab.psd(result["body.bounce"], fs=1000.0, window="boxcar", detrend=False)
    assert np.array_equal(spectrum.to_dataframe().density, spectrum.density)


def test_frequency_domain_results_are_tables():
    phases = np.zeros(MODEL.n_inputs)
    steady = ridelab.harmonic_steady_state(MODEL, 10.0, 0.01, phases, ["body.bounce"])
    assert steady.to_dataframe().loc["body.bounce", "amplitude"] == steady.amplitude[0]
    tf = ridelab.transfer_functions(MODEL, ["body.bounce"]).to_dataframe()
    assert set(tf.columns) == {"output", "input", "power", "numerator", "denominator"}
    road = ridelab.road_response(MODEL, SPECTRUM, 20.0, ["body.bounce"])
    assert np.array_equal(road.to_dataframe()["body.bounce"], road.psd[0])
    metrics = ridelab.ride_metrics(MODEL, SPECTRUM, 20.0).to_dataframe()
    assert metrics.loc[0, "suspension_travel_rms.front"] > 0
    car = ridelab.load_vehicle("examples/half-car.toml")
    batch = ridelab.ride_metrics_batch(car, {"front.damping": [1e3, 2e3]}, SPECTRUM, [10.0, 20.0])
    table = batch.to_dataframe()
    assert table.shape[0] == 4
    assert (
        table.loc[(1, 20.0), "weighted_acceleration_rms"] == batch.weighted_acceleration_rms[1, 1]
    )


@pytest.mark.parametrize(
    "make",
    [
        lambda: ridelab.modal_analysis(MODEL),
        lambda: derive(ridelab.load_vehicle("rao-car")),
        lambda: derive(ridelab.load_vehicle("rao-car")).equations,
        lambda: check_frequency_pair(np.array([[3e4, 2e3], [2e3, 5e4]]), 5.0, 9.0),
        lambda: check_inverse_eigenvalue_sum(
            np.diag([3e4, 5e4]), np.diag([1e3, 2e3]), [complex(-1, 5)], [[0.001, 0.001]]
        ),
        lambda: iso_8608.synthesize(SPECTRUM, 10.0, 0.05, np.random.default_rng(1)),
    ],
    ids=["modes", "derivation", "equations", "pair", "inverse-sum", "synthesis"],
)
def test_other_results_are_tables(make):
    assert isinstance(make().to_dataframe(), pd.DataFrame)
