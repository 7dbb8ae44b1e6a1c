"""Frequency responses, transfer functions and random-road responses vs peers and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from hypothesis import find
from tests.conftest import TEMPLATE_NAMES, vehicles

from ridelab import (
    Body,
    Corner,
    IsoRoad,
    Vehicle,
    build_model,
    displacement_input_form,
    frequency_response,
    input_lags,
    load_vehicle,
    modal_analysis,
    simulate,
    time_grid,
    wheel_inputs,
)
from ridelab.analysis import (
    ride_metrics,
    road_frequency_response,
    road_response,
    transfer_functions,
)
from ridelab.standards.iso_8608 import class_spectrum

control = pytest.importorskip("control")


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@pytest.mark.filterwarnings("ignore:Badly conditioned filter coefficients")  # scipy's tf detour
def test_frf_equals_python_control_and_scipy(template):
    model = build_model(find(vehicles(template), lambda v: True))
    outputs = [c for c in model.channel_labels if not c.endswith("_acceleration")][:12]
    omega = np.geomspace(0.5, 300.0, 200)
    ours = frequency_response(model, omega, outputs).fresp  # (p, m, K)
    system = displacement_input_form(model, outputs)
    sys = control.ss(system.A, system.B, system.Cy, system.Dy)
    peer = control.frequency_response(sys, omega)
    H = peer.magnitude * np.exp(1j * peer.phase)  # (p, m, K)
    H = H.reshape(len(outputs), model.n_inputs, omega.size)
    H = H + 1j * omega[None, None, :] * system.Ey[:, :, None]
    # relative to each output's largest response over inputs and frequencies
    scale = np.max(np.abs(ours), axis=(1, 2), keepdims=True)
    assert np.max(np.abs(ours - H) / np.maximum(scale, 1e-300)) < 1e-10
    # scipy.signal.freqresp, one input at a time (SISO only)
    for j in range(model.n_inputs):
        siso = (system.A, system.B[:, j : j + 1], system.Cy[:1], system.Dy[:1, j : j + 1])
        _, h = scipy.signal.freqresp(siso, omega)
        h = h + 1j * omega * system.Ey[0, j]
        assert np.max(np.abs(ours[0, j, :] - h)) < 1e-9 * np.max(np.abs(h))


def test_road_frf_with_the_delay_is_the_closed_form():
    model = build_model(load_vehicle())
    V, omega = 50 / 3.6, np.geomspace(0.5, 60, 300)
    per_wheel = frequency_response(model, omega, ["body.pitch"]).fresp[0, :, :]
    tau = input_lags(model) / V
    expected = per_wheel[0, :] + per_wheel[1, :] * np.exp(-1j * omega * tau[1])
    np.testing.assert_allclose(
        road_frequency_response(model, omega, V, ["body.pitch"]).fresp[0, 0, :], expected
    )
    # bounce-pitch with J = m a b and a = b: pure bounce of an SDOF, zeros where the delay cancels
    a, k, c, m = 1.2, 2e4, 1e3, 1000.0
    car = Vehicle(
        "bounce-pitch",
        Body(mass=m, pitch_inertia=m * a * a),
        front=Corner(distance_to_cg=a, spring_rate=k, damping=c),
        rear=Corner(distance_to_cg=a, spring_rate=k, damping=c),
    )
    s = 1j * omega
    sdof = (c * s + k) / (m * s**2 + 2 * c * s + 2 * k)
    H = road_frequency_response(build_model(car), omega, V, ["body.bounce"]).fresp[0, 0, :]
    np.testing.assert_allclose(H, sdof * (1 + np.exp(-s * 2 * a / V)), rtol=1e-12)


def test_quarter_car_transmissibility():
    model = build_model(
        load_vehicle("barton2018-quarter").with_parameters({"wheel.damping": 800.0})
    )
    f = np.geomspace(1e-3, 30, 20000)
    T = np.abs(frequency_response(model, 2 * np.pi * f, ["body.bounce"]).fresp[0, 0, :])
    assert T[0] == pytest.approx(1.0, abs=1e-5)
    body = modal_analysis(model).modes[0]
    peak = f[np.argmax(T)]
    assert peak == pytest.approx(body.natural_frequency_hz, rel=0.05)


@pytest.mark.parametrize("name", ["palli2022-innova", "ctms-bus"])
def test_transfer_function_polynomials(name):
    model = build_model(load_vehicle(name))
    outputs = ["body.bounce", "body.bounce_acceleration"]
    tf = transfer_functions(model, outputs)
    # denominator: det(M s^2 + C s + K) / det(M), the characteristic polynomial
    for s in (0.3j, 2.0 + 1.0j, 10j):
        det = np.linalg.det(model.M * s**2 + model.C * s + model.K) / np.linalg.det(model.M)
        assert np.polyval(tf.denominator, s) == pytest.approx(det, rel=1e-10)
    omega = np.geomspace(0.5, 100, 50)
    np.testing.assert_allclose(
        tf.response(1j * omega),
        frequency_response(model, omega, outputs).fresp,
        rtol=1e-8,
        atol=1e-14,
    )
    # python-control export of one entry
    sys = tf.to_control("body.bounce", model.inputs[0])
    np.testing.assert_allclose(sys(1j * omega), tf.response(1j * omega)[0, 0, :], rtol=1e-10)


def test_palli_bounce_transfer_function_has_the_papers_form():
    # Palli et al. (2022) Fig. 6: bounce per front input ~ (c1 s + k1)(J s^2 + ...) / det:
    # at s = 0 the static gain to the front road alone is the lever rule b / (a + b) (bounce)
    model = build_model(load_vehicle())
    tf = transfer_functions(model, ["body.bounce"])
    gain = np.polyval(tf.numerator("body.bounce", "front.road"), 0) / tf.denominator[-1]
    assert gain == pytest.approx(2.75 / 4.75, rel=1e-12)


def test_random_road_rms_frequency_domain_equals_time_domain():
    half = Vehicle(
        "half-car",
        Body(mass=1500.0, pitch_inertia=2500.0),
        front=Corner(
            distance_to_cg=1.2, spring_rate=3e4, damping=2e3, unsprung_mass=45.0, tire_rate=2e5
        ),
        rear=Corner(
            distance_to_cg=1.5, spring_rate=2.8e4, damping=2.2e3, unsprung_mass=40.0, tire_rate=2e5
        ),
    )
    model = build_model(half)
    spectrum, V = class_spectrum("C"), 20.0
    outputs = [
        "body.bounce_acceleration",
        "front.suspension_deflection",
        "rear.tire_force",
        "body.pitch",
    ]
    expected = road_response(model, spectrum, V, outputs).rms()
    t = time_grid(300.0, 1e-3)
    result = simulate(
        model, t, wheel_inputs(model, IsoRoad(spectrum, seed=11, dx=0.01), V, t), outputs=outputs
    )
    measured = np.sqrt(np.mean(result.outputs[:, t > 10] ** 2, axis=1))
    # the harmonic synthesis fixes every amplitude: the record's variance is nearly exact,
    # so a few per cent (the finite record and transient) bounds the difference
    np.testing.assert_allclose(measured, expected, rtol=0.03)


def test_ride_metrics_of_a_quarter_car_scale_with_road_roughness():
    model = build_model(load_vehicle("ctms-bus"))
    c = ride_metrics(model, class_spectrum("C"), 20.0, travel=0.1)
    d = ride_metrics(model, class_spectrum("D"), 20.0, travel=0.1)
    assert d.body_acceleration_rms == pytest.approx(2 * c.body_acceleration_rms, rel=1e-12)
    assert d.suspension_travel_rms["wheel"] == pytest.approx(2 * c.suspension_travel_rms["wheel"])
    assert c.travel_ratio["wheel"] == pytest.approx(c.suspension_travel_rms["wheel"] / 0.1)
    assert 0 < c.weighted_acceleration_rms < c.body_acceleration_rms
    static = (2500 + 320) * 9.80665
    tire = road_response(model, class_spectrum("C"), 20.0, ["wheel.tire_force"]).rms()[0]
    assert c.dynamic_tire_load_ratio_rms["wheel"] == pytest.approx(tire / static)


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_pole_residue_and_second_order_solve_agree(template):
    # the two evaluations inside the one frequency-response path, on the same model
    from ridelab.analysis._frequency import _direct_response
    from ridelab.models import LinearStack

    model = build_model(find(vehicles(template), lambda v: True))
    omega = np.geomspace(0.1, 500.0, 300)
    a = frequency_response(model, omega).fresp  # (p, m, K)
    b = np.moveaxis(
        _direct_response(LinearStack.from_models([model]), np.array([0]), omega)[0], 0, -1
    )  # (K, p, m) -> (p, m, K)
    scale = np.max(np.abs(b), axis=(1, 2), keepdims=True)
    assert np.max(np.abs(a - b) / np.maximum(scale, 1e-300)) < 1e-11


def test_time_domain_ride_metrics_agree_with_the_frequency_domain():
    from ridelab import ride_metrics_time_domain

    model = build_model(load_vehicle("ctms-bus"))
    spectrum = class_spectrum("C")
    fd = ride_metrics(model, spectrum, 20.0, travel=0.1)
    td = ride_metrics_time_domain(
        model, IsoRoad(spectrum, seed=4, dx=0.01), 20.0, 200.0, travel=0.1
    )
    assert td.body_acceleration_rms == pytest.approx(fd.body_acceleration_rms, rel=0.04)
    assert td.weighted_acceleration_rms == pytest.approx(fd.weighted_acceleration_rms, rel=0.04)
    assert td.suspension_travel_rms["wheel"] == pytest.approx(
        fd.suspension_travel_rms["wheel"], rel=0.04
    )
    assert td.dynamic_tire_load_ratio_rms["wheel"] == pytest.approx(
        fd.dynamic_tire_load_ratio_rms["wheel"], rel=0.04
    )


def test_time_domain_ride_metrics_with_lift_off_on_a_sine_road():
    # a sine road harsh enough for the tyre to leave it: the nonlinear path's tyre force never
    # pulls, so its dynamic load ratio is below the linear one
    from ridelab import Sine, TireLiftOff, ride_metrics_time_domain

    model = build_model(load_vehicle("ctms-bus"))
    road = Sine(0.05, 2.0)  # 10 Hz at 20 m/s, near the wheel-hop mode
    linear = ride_metrics_time_domain(model, road, 20.0, 7.0, settle=5.0)
    lifting = ride_metrics_time_domain(
        model, road, 20.0, 7.0, settle=5.0, nonlinearities=[TireLiftOff()]
    )
    assert linear.dynamic_tire_load_ratio_rms["wheel"] > 1.0  # the linear tyre would pull
    assert (
        lifting.dynamic_tire_load_ratio_rms["wheel"] < linear.dynamic_tire_load_ratio_rms["wheel"]
    )


def test_batch_frequency_response_equals_one_by_one():
    from ridelab import frequency_response_batch

    base = load_vehicle("ctms-bus")
    models = [
        build_model(base.with_parameters({"wheel.damping": 200.0 + 100 * i})) for i in range(9)
    ]
    omega = np.geomspace(0.5, 200.0, 120)
    outputs = ["body.bounce_acceleration", "wheel.tire_force"]
    fresp = frequency_response_batch(models, omega, outputs).fresp
    assert fresp.shape == (9, 2, 1, 120)
    for i in (0, 4, 8):
        single = frequency_response(models[i], omega, outputs).fresp
        np.testing.assert_allclose(fresp[i], single, rtol=1e-11, atol=1e-12 * np.abs(single).max())


def test_batch_frequency_response_of_models_with_other_channels():
    # a model with an extra channel takes its own channel lookup; the rest share one
    from ridelab import ModelError, frequency_response_batch
    from ridelab.models import make_channel

    base = load_vehicle("ctms-bus")
    models = [
        build_model(base.with_parameters({"wheel.damping": 200.0 + 100 * i})) for i in range(3)
    ]
    extra = make_channel("spread", "m", models[1].n_dof, models[1].n_inputs, displacement=[1, -1])
    models[1] = models[1].with_channels([extra])
    omega = np.geomspace(0.5, 200.0, 40)
    outputs = ["wheel.tire_force", "body.bounce_acceleration"]
    fresp = frequency_response_batch(models, omega, outputs).fresp
    for i in range(3):
        single = frequency_response(models[i], omega, outputs).fresp
        np.testing.assert_allclose(fresp[i], single, rtol=1e-11, atol=1e-12 * np.abs(single).max())
    with pytest.raises(ModelError, match="unknown channel 'spread'"):
        frequency_response_batch(models[::-1], omega, ["spread"])
