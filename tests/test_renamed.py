"""The analysis results' former names: read-only, the new value, and a warning naming the new name.

Each renamed attribute reads the new one (in the former axis order where that changed); each
former tuple still unpacks; each warns with a :class:`DeprecationWarning` that names what to
use instead, attributed to the caller's line (so that the project's warning filter turns a use
left inside ridelab into an error).
"""

from __future__ import annotations

import dataclasses
import re
import warnings

import numpy as np
import pytest

import ridelab
from ridelab.standards.iso_8608 import class_spectrum

OMEGA = np.geomspace(0.5, 100.0, 7)  # [rad/s]
SPEED = 20.0  # [m/s]


@pytest.fixture(scope="module")
def models() -> list[ridelab.LinearModel]:
    """A quarter car and a variant with other damping (two members for the batch results)."""
    bus = ridelab.load_vehicle("ctms-bus")
    return [
        ridelab.build_model(bus),
        ridelab.build_model(bus.with_parameters({"wheel.damping": 500.0})),
    ]


@pytest.fixture(scope="module")
def results(models) -> dict[str, object]:
    """One of each result type with renamed attributes, by a short name."""
    model = models[0]
    t = ridelab.time_grid(1.0, 1e-3)
    road = ridelab.wheel_inputs(model, ridelab.Sine(0.01, 5.0), SPEED, t)
    modes = ridelab.modal_analysis(model)
    signal = np.sin(2 * np.pi * 3.0 * np.arange(4096) / 100.0)
    return {
        "frequency": ridelab.frequency_response(model, OMEGA),
        "road frequency": ridelab.road_frequency_response(model, OMEGA, SPEED),
        "batch frequency": ridelab.frequency_response_batch(models, OMEGA),
        "road": ridelab.road_response(model, class_spectrum("C"), SPEED),
        "transfer": ridelab.transfer_functions(model),
        "simulation": ridelab.simulate(model, t, road),
        "batch simulation": ridelab.simulate_batch(models, t, road),
        "damped mode": modes.modes[0],
        "undamped mode": modes.undamped[0],
        "spectrum": ridelab.psd(signal, 100.0),
    }


# (result, former name, new name): the value is the same, only the name changed
RENAMED = [
    ("frequency", "outputs", "output_labels"),
    ("frequency", "inputs", "input_labels"),
    ("frequency", "units", "output_units"),
    ("road frequency", "outputs", "output_labels"),
    ("road frequency", "inputs", "input_labels"),
    ("road frequency", "units", "output_units"),
    ("batch frequency", "outputs", "output_labels"),
    ("batch frequency", "inputs", "input_labels"),
    ("batch frequency", "units", "output_units"),
    ("road", "outputs", "output_labels"),
    ("road", "units", "output_units"),
    ("transfer", "outputs", "output_labels"),
    ("transfer", "inputs", "input_labels"),
    ("simulation", "channels", "output_labels"),
    ("simulation", "units", "output_units"),
    ("batch simulation", "channels", "output_labels"),
    ("batch simulation", "units", "output_units"),
    ("damped mode", "natural_frequency", "natural_frequency_rad_s"),
    ("damped mode", "damped_frequency", "damped_frequency_rad_s"),
    ("undamped mode", "frequency", "frequency_rad_s"),
    ("spectrum", "frequency", "frequency_hz"),
]


def _renamed_message(obj: object, old: str, new: str) -> str:
    cls = type(obj).__name__
    return "^" + re.escape(f"{cls}.{old} is renamed {cls}.{new}")


@pytest.mark.parametrize(("result", "old", "new"), RENAMED, ids=[" ".join(r) for r in RENAMED])
def test_a_former_name_reads_the_new_attribute_and_warns(results, result, old, new):
    obj = results[result]
    with pytest.warns(DeprecationWarning, match=_renamed_message(obj, old, new)) as caught:
        value = getattr(obj, old)
    assert caught[0].filename == __file__  # the caller's line, not ridelab's
    expected = getattr(obj, new)
    assert np.size(expected) > 0
    assert type(value) is type(expected)
    np.testing.assert_array_equal(np.asarray(value), np.asarray(expected))


@pytest.mark.parametrize(("result", "old", "new"), RENAMED, ids=[" ".join(r) for r in RENAMED])
def test_a_former_name_is_read_only(results, result, old, new):
    obj = results[result]
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(obj, old, getattr(obj, new))


@pytest.mark.parametrize("result", ["frequency", "road frequency"])
def test_H_is_fresp_with_frequency_first(results, result):
    response = results[result]
    p, m, K = response.fresp.shape
    with pytest.warns(DeprecationWarning, match=_renamed_message(response, "H", "fresp")):
        H = response.H
    assert H.shape == (K, p, m)
    for k in range(K):
        for i in range(p):
            for j in range(m):
                assert H[k, i, j] == response.fresp[i, j, k]


def test_road_frequency_response_has_one_input_the_road(results):
    response = results["road frequency"]
    assert response.fresp.shape == (len(response.output_labels), 1, OMEGA.size)
    assert response.input_labels == ("road",)


def test_the_batch_frequency_response_indexes_as_the_former_array(results, models):
    batch = results["batch frequency"]
    V, p, m, K = batch.fresp.shape
    assert (V, K) == (len(models), OMEGA.size)
    former = np.empty((V, K, p, m), dtype=complex)  # H[v, k, i, j], written out
    for v in range(V):
        for k in range(K):
            former[v, k] = batch.fresp[v, :, :, k]
    message = re.escape("index .fresp[v, i, j, k]")
    with pytest.warns(DeprecationWarning, match=message) as caught:
        np.testing.assert_array_equal(batch[1], former[1])
    assert caught[0].filename == __file__
    with pytest.warns(DeprecationWarning, match=message):
        assert batch[1, 3, 2, 0] == former[1, 3, 2, 0]
    with pytest.warns(DeprecationWarning, match=message):
        np.testing.assert_array_equal(batch[:, 2], former[:, 2])
    with pytest.warns(DeprecationWarning, match=_renamed_message(batch, "H", "fresp")):
        np.testing.assert_array_equal(batch.H, former)


def test_calling_a_transfer_function_is_response_with_frequency_first(results):
    tf = results["transfer"]
    s = 1j * OMEGA
    new = tf.response(s)
    p, m, K = new.shape
    assert (p, m, K) == (len(tf.output_labels), len(tf.input_labels), s.size)
    with pytest.warns(DeprecationWarning, match=re.escape("use .response(s)")) as caught:
        old = tf(s)
    assert caught[0].filename == __file__
    assert old.shape == (K, p, m)
    for k in range(K):
        np.testing.assert_array_equal(old[k], new[:, :, k])


def test_harmonic_steady_state_still_unpacks_as_amplitude_and_phase(models):
    model = models[0]
    omega = 2 * np.pi * 1.5
    steady = ridelab.harmonic_steady_state(model, omega, 0.01, [0.0])
    assert steady.amplitude.shape == steady.phase.shape == (len(model.channel_labels),)
    with pytest.warns(DeprecationWarning, match=re.escape("use .amplitude and .phase")) as caught:
        amplitude, phase = steady
    assert caught[0].filename == __file__
    np.testing.assert_array_equal(amplitude, steady.amplitude)
    np.testing.assert_array_equal(phase, steady.phase)


def test_mode_initial_state_still_unpacks_as_q0_and_qdot0(models):
    model = models[0]
    initial = ridelab.mode_initial_state(model, 2, amplitude=0.02)
    assert np.max(np.abs(initial.q0)) == pytest.approx(0.02)
    with pytest.warns(DeprecationWarning, match=re.escape("use .q0 and .qdot0")) as caught:
        q0, qdot0 = initial
    assert caught[0].filename == __file__
    np.testing.assert_array_equal(q0, initial.q0)
    np.testing.assert_array_equal(qdot0, initial.qdot0)


def test_the_new_names_and_the_models_own_names_do_not_warn(results, models):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for result, _, new in RENAMED:
            getattr(results[result], new)
        for name in ("frequency", "road frequency", "batch frequency"):
            results[name].fresp  # noqa: B018 - reading is the test
        results["transfer"].response(1j * OMEGA)
        results["simulation"].outputs  # noqa: B018 - the data, not renamed
        # the model's labels are its own, not a result's: not renamed
        model = models[0]
        model.inputs, model.channels, model.channel_labels  # noqa: B018
