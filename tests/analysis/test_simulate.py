"""Linear time simulation against scipy.signal.lsim, python-control and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from hypothesis import find
from tests.conftest import TEMPLATE_NAMES, vehicles

from ridelab import (
    ParameterError,
    Profile,
    RoadInput,
    Sine,
    build_model,
    displacement_input_form,
    harmonic_steady_state,
    input_lags,
    load_vehicle,
    modal_analysis,
    mode_initial_state,
    parse_road,
    psd,
    psd_peaks,
    simulate,
    simulate_batch,
    time_grid,
    wheel_inputs,
)

control = pytest.importorskip("control")


def asymmetric(v):
    if v.template == "quarter-car":
        return v.body.mass > 400
    return (
        v.front.distance_to_cg > v.rear.distance_to_cg + 0.2
        and v.front.spring_rate < v.rear.spring_rate
        and v.front.damping != v.rear.damping
    )


def sample_model(template):
    return build_model(find(vehicles(template), asymmetric))


def random_road(model, t, seed=3):
    return wheel_inputs(model, parse_road(f"iso8608:class=D,seed={seed}"), 15.0, t)


def relative_error(a, b):
    scale = np.maximum(np.max(np.abs(b), axis=-1, keepdims=True), 1e-300)
    return float(np.max(np.abs(a - b) / scale))


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_simulation_equals_lsim_and_forced_response(template):
    model = sample_model(template)
    t = time_grid(3.0, 1e-3)
    road = random_road(model, t)
    q0 = np.linspace(0.01, -0.005, model.n_dof)
    result = simulate(model, t, road, q0=q0)

    system = displacement_input_form(model)
    x0 = np.concatenate([q0, -system.G @ road.elevation[:, 0]])
    feedthrough = system.Ey @ road.rate
    _, y, _ = scipy.signal.lsim(
        (system.A, system.B, system.Cy, system.Dy), road.elevation.T, t, X0=x0, interp=True
    )
    assert relative_error(result.outputs, y.T + feedthrough) < 1e-9

    response = control.forced_response(
        control.ss(system.A, system.B, system.Cy, system.Dy), T=t, U=road.elevation, X0=x0
    )
    assert relative_error(result.outputs, response.outputs + feedthrough) < 1e-9


def test_first_order_hold_is_exact_for_piecewise_linear_roads():
    # The same piecewise-linear road simulated at a coarse step (its knots) and a 20x finer
    # step must agree at the coarse samples to rounding: FOH is exact, not approximate.
    model = build_model(load_vehicle("ctms-bus"))
    knots = np.arange(-1.0, 40.0, 0.1)
    rng = np.random.default_rng(0)
    road = Profile(knots, rng.normal(scale=0.01, size=knots.size))
    V = 10.0
    coarse = time_grid(3.0, 0.01)
    fine = time_grid(3.0, 0.0005)
    a = simulate(model, coarse, wheel_inputs(model, road, V, coarse), outputs=["body.bounce"])
    b = simulate(model, fine, wheel_inputs(model, road, V, fine), outputs=["body.bounce"])
    scale = np.max(np.abs(b["body.bounce"]))
    np.testing.assert_allclose(a["body.bounce"], b["body.bounce"][::20], rtol=0, atol=1e-11 * scale)


def test_ramp_response_closed_form():
    # A bounce-pitch car with kf a = kr b, cf a = cr b and J = m a b, both wheels on the same
    # ramp r = v t: pitch is not excited and bounce is m z'' + c z' + k z = c r' + k r, whose
    # error e = z - r obeys m e'' + c e' + k e = 0, e(0) = 0, e'(0) = -v, so
    # z(t) = v t - (v / wd) exp(-zeta wn t) sin(wd t). Exact at any step for a ramp.
    from ridelab import Body, Corner, Vehicle

    m, a, b, kf, cf, v = 1200.0, 1.5, 1.0, 2e4, 900.0, 0.05
    car = Vehicle(
        "bounce-pitch",
        Body(mass=m, pitch_inertia=m * a * b),
        front=Corner(distance_to_cg=a, spring_rate=kf, damping=cf),
        rear=Corner(distance_to_cg=b, spring_rate=kf * a / b, damping=cf * a / b),
    )
    model = build_model(car)
    k, c = kf * (1 + a / b), cf * (1 + a / b)
    t = time_grid(6.0, 0.02)
    ramp = np.vstack([v * t, v * t])
    road = RoadInput(t, ramp, np.full_like(ramp, v), model.inputs)
    result = simulate(model, t, road, outputs=["body.bounce", "body.pitch"])
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - zeta**2)
    exact = v * t - v / wd * np.exp(-zeta * wn * t) * np.sin(wd * t)
    np.testing.assert_allclose(result["body.bounce"], exact, rtol=0, atol=1e-13)
    np.testing.assert_allclose(result["body.pitch"], 0.0, atol=1e-15)


@pytest.mark.parametrize("name", ["rao-car", "thomson-car", "barton2018-quarter"])
def test_undamped_free_response_from_a_mode_stays_in_that_mode(name):
    # q(t) = phi cos(w t) exactly for an undamped system started at rest on mode phi.
    model = build_model(load_vehicle(name))
    for number, mode in enumerate(modal_analysis(model).undamped, start=1):
        initial = mode_initial_state(model, number, amplitude=0.01)
        q0, qdot0 = initial.q0, initial.qdot0
        t = time_grid(5.0, min(1e-3, 0.05 / mode.frequency_rad_s))
        result = simulate(model, t, q0=q0, qdot0=qdot0, outputs=list(model.coordinates))
        expected = q0[:, None] * np.cos(mode.frequency_rad_s * t)[None, :]
        np.testing.assert_allclose(result.outputs, expected, atol=1e-10)


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@pytest.mark.parametrize("rear_phase", [None, np.pi])
def test_steady_state_amplitude_under_a_sine_road(template, rear_phase):
    model = sample_model(template)
    road, V = Sine(0.01, 5.0), 50 / 3.6
    omega = road.wavenumber * V
    slowest = min(abs(e.real) for e in modal_analysis(model).eigenvalues)
    t = time_grid(12.0 / slowest + 20 * 2 * np.pi / omega, 5e-4)
    outputs = [
        "body.bounce",
        "body.bounce_acceleration",
        [c for c in model.channel_labels if c.endswith("tire_force")][-1],
    ]
    result = simulate(
        model, t, wheel_inputs(model, road, V, t, rear_phase=rear_phase), outputs=outputs
    )
    lags = input_lags(model)
    phases = road.wavenumber * lags if rear_phase is None else np.where(lags > 0, rear_phase, 0.0)
    steady = harmonic_steady_state(model, omega, road.amplitude, phases, outputs)
    amplitude, phase = steady.amplitude, steady.phase
    # closed form: the last whole periods follow amplitude * sin(omega t + phase)
    tail = t > t[-1] - 5 * 2 * np.pi / omega
    for i in range(len(outputs)):
        expected = amplitude[i] * np.sin(omega * t[tail] + phase[i])
        measured = (result.outputs[i, tail].max() - result.outputs[i, tail].min()) / 2
        assert measured == pytest.approx(amplitude[i], rel=5e-3)
        assert np.max(np.abs(result.outputs[i, tail] - expected)) < 5e-3 * amplitude[i]


def lightly_damped_models():
    for name in ("ctms-bus", "rao-car", "barton2018-quarter", "thomson-car"):
        yield name, build_model(load_vehicle(name))
    for template in TEMPLATE_NAMES:
        vehicle = find(vehicles(template), asymmetric)
        softer = vehicle.with_parameters(
            {k: 0.1 * v for k, v in vehicle.parameters().items() if k.endswith("damping")}
        )
        yield template, build_model(softer)


def test_free_response_psd_peaks_at_the_damped_frequencies():
    # The spectrum of the free response from undamped mode k peaks at that mode's damped
    # frequency within one PSD bin, for every mode with zeta <= 0.2 (for heavier damping the
    # peak of a decaying oscillation's spectrum moves off wd: see the paper-vehicle test).
    checked = 0
    for name, model in lightly_damped_models():
        modes = modal_analysis(model)
        for number, undamped in enumerate(modes.undamped, start=1):
            damped = min(
                modes.modes, key=lambda m: abs(m.natural_frequency_rad_s - undamped.frequency_rad_s)
            )
            if damped.damping_ratio > 0.2:
                continue
            initial = mode_initial_state(model, number)
            q0, qdot0 = initial.q0, initial.qdot0
            dt = min(1e-3, 0.05 / undamped.frequency_rad_s)
            t = time_grid(60.0, dt)
            result = simulate(model, t, q0=q0, qdot0=qdot0, outputs=list(model.coordinates))
            channel = model.coordinates[int(np.argmax(np.abs(undamped.normalized_shape())))]
            spectrum = psd(result[channel], 1 / dt, window="boxcar", detrend=False)
            peaks = psd_peaks(spectrum)
            assert np.min(np.abs(peaks - damped.damped_frequency_hz)) <= spectrum.resolution, (
                name,
                number,
            )
            checked += 1
    assert checked >= 12


def test_paper_vehicle_free_response_psd():
    # Palli et al. (2022) vehicle: the bounce mode (zeta = 0.38) peaks at its damped frequency
    # within one bin. The pitch mode is so heavily damped (zeta = 0.68) that the spectrum of
    # its free response does not: for a lone mode,
    # |X(jw)|^2 ~ (w^2 + 4 s^2) / ((wn^2 - w^2)^2 + 4 s^2 w^2), s = zeta wn, peaks at 0.56 wn
    # for zeta = 0.68, while wd = 0.73 wn; on the car the damping couples the modes, and the
    # pitch spectrum peaks highest at 0.19 Hz (damped frequency 1.17 Hz). The PSD follows the
    # closed-form transform of the response instead.
    model = build_model(load_vehicle("palli2022-innova"))
    modes = modal_analysis(model).modes
    t = time_grid(60.0, 1e-3)
    initial = mode_initial_state(model, 1)
    q0, qdot0 = initial.q0, initial.qdot0
    result = simulate(model, t, q0=q0, qdot0=qdot0)
    for channel in ("body.bounce", "body.pitch"):
        spectrum = psd(result[channel], 1 / result.dt, window="boxcar", detrend=False)
        assert abs(psd_peaks(spectrum)[0] - modes[0].damped_frequency_hz) <= spectrum.resolution
    # pitch: the PSD peak agrees with the Laplace transform of the simulated free response
    initial = mode_initial_state(model, 2)
    q0, qdot0 = initial.q0, initial.qdot0
    result = simulate(model, t, q0=q0, qdot0=qdot0)
    spectrum = psd(result["body.pitch"], 1 / result.dt, window="boxcar", detrend=False)
    system = displacement_input_form(model, ["body.pitch"])
    x0 = np.concatenate([q0, qdot0])
    f = np.linspace(0.05, 3.0, 30000)
    s = 2j * np.pi * f
    X = np.array([system.Cy @ np.linalg.solve(si * np.eye(4) - system.A, x0) for si in s])[:, 0]
    analytic_peak = f[np.argmax(np.abs(X))]
    assert abs(psd_peaks(spectrum)[0] - analytic_peak) <= spectrum.resolution
    assert analytic_peak < modes[1].damped_frequency_hz - 5 * spectrum.resolution


def test_batch_equals_one_by_one():
    from ridelab import load_vehicle as lv

    base = lv("ctms-bus")
    variants = [base.with_parameters({"wheel.damping": 200.0 + 50 * i}) for i in range(70)]
    models = [build_model(v) for v in variants]
    t = time_grid(2.0, 1e-3)
    road = random_road(models[0], t)
    outputs = ["body.bounce_acceleration", "wheel.tire_force"]
    batch = simulate_batch(models, t, road, outputs=outputs, store=True)
    for i in (0, 33, 69):
        single = simulate(models[i], t, road, outputs=outputs)
        # relative to each channel's largest value: the two step different recurrences (the
        # batch a dense one, simulate a modal one), so samples near zero differ by rounding
        assert relative_error(batch.outputs[i], single.outputs) < 1e-12
        np.testing.assert_allclose(
            batch.rms[i], np.sqrt(np.mean(single.outputs**2, axis=1)), rtol=1e-10
        )
        np.testing.assert_allclose(
            batch.peak[i], np.max(np.abs(single.outputs), axis=1), rtol=1e-12
        )


def test_responses_scale_linearly_with_road_amplitude():
    model = sample_model("half-car")
    t = time_grid(2.0, 1e-3)
    a = simulate(model, t, wheel_inputs(model, Sine(0.01, 4.0), 20.0, t))
    b = simulate(model, t, wheel_inputs(model, Sine(0.03, 4.0), 20.0, t))
    np.testing.assert_allclose(b.outputs, 3 * a.outputs, rtol=1e-10, atol=1e-14)


def test_time_step_too_coarse_names_the_limit():
    model = build_model(load_vehicle("ctms-bus"))
    with pytest.raises(
        ParameterError,
        match=r"dt: 0\.05 s is too coarse: the fastest mode \(6\.7\d* Hz\) needs dt <= 0\.014",
    ):
        simulate(model, time_grid(2.0, 0.05))


def test_non_uniform_time_is_rejected():
    model = build_model(load_vehicle("ctms-bus"))
    with pytest.raises(ParameterError, match="uniformly spaced"):
        simulate(model, np.array([0.0, 0.001, 0.003, 0.004]))


def test_result_writes_csv_and_parquet(tmp_path):
    model = build_model(load_vehicle("ctms-bus"))
    result = simulate(model, time_grid(0.5, 1e-3), q0=[0.01, 0.0])
    import pandas as pd

    csv = pd.read_csv(result.write(tmp_path / "r.csv"))
    parquet = pd.read_parquet(result.write(tmp_path / "r.parquet"))
    assert list(csv.columns) == ["time", *result.output_labels]
    np.testing.assert_array_equal(csv["body.bounce"].to_numpy(), result["body.bounce"])
    np.testing.assert_array_equal(
        parquet["wheel.tire_force"].to_numpy(), result["wheel.tire_force"]
    )
    with pytest.raises(ParameterError, match=r"expected a \.csv or \.parquet"):
        result.write(tmp_path / "r.xlsx")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.parquet"]


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_batch_equals_one_by_one_on_every_template_and_channel(template):
    # every channel, so every kind of output row (a state, a few states, a dense acceleration,
    # road and road-rate feedthroughs) goes through the batch kernel's sparse rows; some
    # variants have tyre damping and some none, so a row's entries differ between variants
    base = find(vehicles(template), lambda v: True)
    corner = "wheel" if template == "quarter-car" else "front"
    names = [n for n in base.parameters() if n.startswith(corner + ".")]
    damping, tire = f"{corner}.damping", f"{corner}.tire_damping"
    variants = [
        base.with_parameters(
            {damping: base.parameters()[damping] * (0.6 + 0.1 * i)}
            | ({tire: 50.0 * i} if tire in names else {})
        )
        for i in range(70)
    ]
    models = [build_model(v) for v in variants]
    t = time_grid(1.0, 1e-3)
    # two tracks for the full car: on one track its roll channels are zero to rounding
    spec = "iso8608:class=D,seed=3" + (",tracks=correlated" if template == "full-car" else "")
    road = wheel_inputs(models[0], parse_road(spec), 15.0, t)
    batch = simulate_batch(models, t, road, store=True)
    assert batch.output_labels == models[0].channel_labels
    for i in (0, 1, 37, 69):
        single = simulate(models[i], t, road)
        assert relative_error(batch.outputs[i], single.outputs) < 1e-11
        np.testing.assert_allclose(
            batch.peak[i], np.max(np.abs(single.outputs), axis=1), rtol=1e-11, atol=1e-300
        )


def test_batch_of_different_structures_is_rejected():
    from ridelab import ModelError
    from ridelab.models import make_channel

    bus = build_model(load_vehicle("ctms-bus"))
    t = time_grid(0.1, 1e-3)
    extra = make_channel("spread", "m", bus.n_dof, bus.n_inputs, displacement=[1, -1])
    for other in (build_model(load_vehicle("palli2022-innova")), bus.with_channels([extra])):
        with pytest.raises(ModelError, match="same coordinates, inputs and channels"):
            simulate_batch([bus, other], t)
    with pytest.raises(ParameterError, match="models: the batch is empty"):
        simulate_batch([], t)


def transform_peak_hz(model, channel, x0, dt, f_max, resolution):
    """Frequency of the largest |X(f)| of a sampled free response, from its poles and residues.

    The response is y(t) = sum_i r_i exp(lambda_i t) (eigenvalues and residues of
    Cy exp(A t) x0), so the transform of its samples y(k dt), which the periodogram of a
    long record measures, is X(f) = dt sum_i r_i / (1 - exp((lambda_i - j 2 pi f) dt)):
    the Laplace transform X(s) = sum_i r_i / (s - lambda_i) as seen through the sampling
    (a heavily damped, broad peak moves by a bin between the two at dt = 1 ms). Evaluated
    on a grid twenty times finer than the PSD's bins.
    """
    system = displacement_input_form(model, [channel])
    eigenvalues, vectors = np.linalg.eig(system.A)
    residues = (system.Cy @ vectors)[0] * np.linalg.solve(vectors, x0)
    f = np.arange(0.0, f_max, resolution / 20)
    X = dt * (residues / (1 - np.exp((eigenvalues - 2j * np.pi * f[:, None]) * dt))).sum(axis=1)
    return f[np.argmax(np.abs(X))]


def test_free_response_psd_peak_is_where_the_transform_peaks():
    # For every mode of the paper's vehicle and of every template, at its own damping and at
    # five times that: the
    # PSD of the free response from undamped mode k peaks where the closed-form transform of
    # that response does, within one bin. For light damping that is the damped frequency
    # (test above); for heavy damping the peak moves below it, and this test covers those.
    models = [("palli2022-innova", build_model(load_vehicle("palli2022-innova")))]
    for template in TEMPLATE_NAMES:
        vehicle = find(vehicles(template), asymmetric)
        stiffer = vehicle.with_parameters(
            {k: 5 * v for k, v in vehicle.parameters().items() if k.endswith("damping")}
        )
        models += [(template, build_model(vehicle)), (f"{template} x5", build_model(stiffer))]
    heavy = 0
    for name, model in models:
        modes = modal_analysis(model)
        for number, undamped in enumerate(modes.undamped, start=1):
            initial = mode_initial_state(model, number)
            q0, qdot0 = initial.q0, initial.qdot0
            dt = min(1e-3, 0.05 / undamped.frequency_rad_s)
            result = simulate(model, time_grid(60.0, dt), q0=q0, qdot0=qdot0)
            channel = model.coordinates[int(np.argmax(np.abs(undamped.normalized_shape())))]
            spectrum = psd(result[channel], 1 / dt, window="boxcar", detrend=False)
            expected = transform_peak_hz(
                model,
                channel,
                np.concatenate([q0, qdot0]),
                dt,
                4 * undamped.frequency_hz,
                spectrum.resolution,
            )
            assert abs(psd_peaks(spectrum)[0] - expected) <= spectrum.resolution, (name, number)
            damped = min(
                modes.modes, key=lambda m: abs(m.natural_frequency_rad_s - undamped.frequency_rad_s)
            )
            heavy += damped.damping_ratio > 0.2
    assert heavy >= 8


def test_fastest_mode_bound_is_above_every_eigenvalue():
    # |lambda| <= max(sqrt(lambda_max(K, M)), lambda_max(C, M)) for M > 0, C, K >= 0, from
    # light damping to far overdamped and with none; equality for one undamped mass
    from ridelab.analysis._simulate import fastest_bound

    checked = 0
    for template in TEMPLATE_NAMES:
        vehicle = find(vehicles(template), asymmetric)
        for scale in (0.0, 0.01, 1.0, 10.0, 100.0):
            varied = vehicle.with_parameters(
                {k: scale * v for k, v in vehicle.parameters().items() if k.endswith("damping")}
            )
            model = build_model(varied)
            system = displacement_input_form(model)
            exact = np.max(np.abs(np.linalg.eigvals(system.A)))
            bound = fastest_bound(model.M[None], model.C[None], model.K[None])[0]
            assert exact <= bound * (1 + 1e-12), (template, scale)
            checked += 1
    assert checked == 20
    one = fastest_bound(np.array([[[2.0]]]), np.array([[[0.0]]]), np.array([[[800.0]]]))
    assert one[0] == pytest.approx(20.0, rel=1e-14)


def test_batch_time_step_too_coarse_names_the_limit():
    models = [build_model(load_vehicle("ctms-bus"))] * 2
    with pytest.raises(
        ParameterError,
        match=r"dt: 0\.05 s is too coarse: the fastest mode \(6\.7\d* Hz\) needs dt <= 0\.014",
    ):
        simulate_batch(models, time_grid(2.0, 0.05))
    # 0.014 s passes the exact check (limit 0.0149 s) though the bound alone would refuse it
    from ridelab.analysis._simulate import fastest_bound

    bound = fastest_bound(models[0].M[None], models[0].C[None], models[0].K[None])[0]
    assert 0.014 * 10 * bound > 2 * np.pi
    assert simulate_batch(models, time_grid(2.0, 0.014)).rms.shape[0] == 2
