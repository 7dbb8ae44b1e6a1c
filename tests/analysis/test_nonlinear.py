"""The nonlinear path: lift-off when and only when, energy, agreement with the linear path."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab import (
    GRAVITY,
    AsymmetricDamper,
    Bump,
    BumpStop,
    ModelError,
    ParameterError,
    PiecewiseDamper,
    ProgressiveSpring,
    Sine,
    TireLiftOff,
    build_model,
    load_vehicle,
    mode_initial_state,
    road_function,
    simulate,
    simulate_nonlinear,
    static_forces,
    time_grid,
    wheel_inputs,
)


def quarter():
    return build_model(
        load_vehicle("barton2018-quarter").with_parameters({"wheel.damping": 1500.0})
    )


def test_static_forces_are_the_weights():
    model = quarter()
    forces = dict(zip([e.label for e in model.elements], static_forces(model), strict=True))
    assert forces["wheel.suspension"] == pytest.approx(317.5 * GRAVITY, rel=1e-12)
    assert forces["wheel.tire"] == pytest.approx((317.5 + 45.4) * GRAVITY, rel=1e-12)
    # half car: the axle loads split the body weight by the lever arms
    from ridelab import Body, Corner, Vehicle

    axle = {"spring_rate": 2e4, "damping": 0.0, "unsprung_mass": 40.0, "tire_rate": 2e5}
    half = build_model(
        Vehicle(
            "half-car",
            Body(mass=1000.0, pitch_inertia=810.0),
            front=Corner(distance_to_cg=1.0, **axle),
            rear=Corner(distance_to_cg=1.5, **axle),
        )
    )
    forces = dict(zip([e.label for e in half.elements], static_forces(half), strict=True))
    assert forces["front.suspension"] == pytest.approx(1000 * GRAVITY * 1.5 / 2.5, rel=1e-12)
    assert forces["rear.tire"] == pytest.approx((1000 * 1.0 / 2.5 + 40) * GRAVITY, rel=1e-12)


def run_both(model, road, V, duration, dt, nonlinearities, outputs):
    t = time_grid(duration, dt)
    linear = simulate(model, t, wheel_inputs(model, road, V, t), outputs=outputs)
    nonlinear = simulate_nonlinear(
        model,
        t,
        nonlinearities,
        road_function(model, road, V, t_start=0.0, t_end=t[-1]),
        outputs=outputs,
        rtol=1e-10,
    )
    return t, linear, nonlinear


def test_paths_agree_when_no_nonlinearity_is_active():
    model = quarter()
    outputs = [
        "body.bounce",
        "body.bounce_acceleration",
        "wheel.tire_force",
        "wheel.suspension_deflection",
    ]
    _, linear, nonlinear = run_both(
        model, Sine(0.005, 4.0), 10.0, 3.0, 2e-4, [TireLiftOff()], outputs
    )
    for i, label in enumerate(outputs):
        scale = np.max(np.abs(linear.outputs[i]))
        assert np.max(np.abs(nonlinear.outputs[i] - linear.outputs[i])) < 1e-4 * scale, label


def test_tire_lifts_off_when_and_only_when_the_dynamic_force_would_exceed_the_static_load():
    model = quarter()
    static = static_forces(model)[1]
    outputs = ["wheel.tire_force", "body.bounce"]
    # a small bump: the linear tyre force never pulls more than the static load; no lift-off
    t, linear, nonlinear = run_both(
        model, Bump(0.02, 0.5, 2.0), 10.0, 2.0, 2e-4, [TireLiftOff()], outputs
    )
    assert linear["wheel.tire_force"].min() > -static
    assert nonlinear["wheel.tire_force"].min() > -static
    np.testing.assert_allclose(
        nonlinear.outputs, linear.outputs, atol=2e-4 * np.abs(linear.outputs).max()
    )
    # a large bump: the linear force would pull; the tyre leaves the road exactly then
    t, linear, nonlinear = run_both(
        model, Bump(0.08, 0.5, 2.0), 10.0, 2.0, 2e-4, [TireLiftOff()], outputs
    )
    would_pull = np.flatnonzero(linear["wheel.tire_force"] < -static)
    airborne = np.flatnonzero(nonlinear["wheel.tire_force"] <= -static * (1 - 1e-9))
    assert would_pull.size and airborne.size
    assert abs(t[airborne[0]] - t[would_pull[0]]) <= 2 * (t[1] - t[0])
    before = slice(0, would_pull[0] - 2)
    np.testing.assert_allclose(
        nonlinear.outputs[:, before],
        linear.outputs[:, before],
        atol=2e-4 * np.abs(linear.outputs).max(),
    )
    assert nonlinear["wheel.tire_force"].min() == pytest.approx(-static, rel=1e-12)


def test_a_bump_after_a_level_lead_in_is_not_stepped_over():
    # At rest on a level road the adaptive solver's steps grow to seconds; bounded by the
    # output step, it meets a bump 2.5 s down the road as it meets one at the start: the
    # response is the same, shifted by the lead-in (the road and the model are time
    # invariant), with and without lift-off.
    model = quarter()
    outputs = ["wheel.tire_force", "body.bounce"]
    dt, shift = 1e-3, 2500
    for height in (0.02, 0.08):  # no lift-off, lift-off
        _, _, near = run_both(
            model, Bump(height, 0.5, 2.0), 10.0, 1.5, dt, [TireLiftOff()], outputs
        )
        _, linear, far = run_both(
            model, Bump(height, 0.5, 27.0), 10.0, 4.0, dt, [TireLiftOff()], outputs
        )
        for i, label in enumerate(outputs):
            scale = np.abs(near.outputs[i]).max()
            assert np.all(np.abs(far.outputs[i, :shift]) < 1e-9 * scale), label
            shifted = far.outputs[i, shift : shift + near.time.size]
            np.testing.assert_allclose(shifted, near.outputs[i], atol=1e-6 * scale)
            if height == 0.02:  # and it equals the linear path, to its road interpolation
                np.testing.assert_allclose(far.outputs[i], linear.outputs[i], atol=2e-3 * scale)


def test_a_sampled_road_bounds_the_steps_by_the_output_step():
    # a sampled profile lists no kinks: the steps are bounded by dt, and the bump 2.5 s
    # down the road is met as the analytic one is (to the sampling of the profile)
    from ridelab import Profile

    model = quarter()
    bump = Bump(0.02, 0.5, 27.0)
    x = np.arange(-1.0, 45.0, 0.005)
    sampled = Profile(x, bump.elevation(x))
    t = time_grid(4.0, 1e-3)
    runs = [
        simulate_nonlinear(
            model, t, [TireLiftOff()], road_function(model, road, 10.0, t_start=0, t_end=t[-1])
        )["body.bounce"]
        for road in (bump, sampled)
    ]
    assert np.max(np.abs(runs[0])) > 1e-3
    np.testing.assert_allclose(runs[1], runs[0], atol=1e-3 * np.max(np.abs(runs[0])))


def test_road_breakpoints_are_the_kinks_at_each_tyre():
    from ridelab import input_lags

    half = build_model(load_vehicle("thomson-car"))
    lags = input_lags(half)  # 0 at the front, the wheelbase at the rear
    assert lags[1] > 0
    road = road_function(half, Bump(0.05, 0.5, 3.0), 10.0, t_start=0.0, t_end=5.0)
    expected = np.sort(np.concatenate([(3.0 + lags) / 10, (3.5 + lags) / 10]))
    np.testing.assert_allclose(road.breakpoints(0.0, 5.0), expected, rtol=1e-15)
    assert road.breakpoints(0.0, 0.31).size == 1 + int((3.0 + lags[1]) / 10 < 0.31)
    sine = road_function(half, Sine(0.01, 5.0), 10.0, t_start=0.0, t_end=5.0)
    assert sine.breakpoints(0.0, 5.0).size == 0


def test_nonlinear_time_step_is_checked():
    with pytest.raises(ParameterError, match=r"dt: 0\.05 s is too coarse"):
        simulate_nonlinear(quarter(), time_grid(1.0, 0.05), [TireLiftOff()])
    with pytest.raises(ParameterError, match="max_step: -1 s: expected a positive step"):
        simulate_nonlinear(quarter(), time_grid(1.0, 1e-3), [TireLiftOff()], max_step=-1.0)


def test_undamped_free_vibration_conserves_energy_over_100_periods():
    model = build_model(load_vehicle("rao-car"))
    initial = mode_initial_state(model, 1, amplitude=0.02)
    q0, qdot0 = initial.q0, initial.qdot0
    period = 2 * np.pi / 5.8593
    t = time_grid(100 * period, period / 50)
    # an inactive bump stop sends the run through the nonlinear path
    stop = BumpStop("front.suspension", clearance=1.0, stiffness=1e6)
    result = simulate_nonlinear(
        model,
        t,
        [stop],
        q0=q0,
        qdot0=qdot0,
        rtol=1e-12,
        outputs=["body.bounce", "body.pitch", "body.bounce_velocity", "body.pitch_velocity"],
    )
    q = result.outputs[:2]
    v = result.outputs[2:]
    energy = 0.5 * np.einsum("it,ij,jt->t", v, model.M, v) + 0.5 * np.einsum(
        "it,ij,jt->t", q, model.K, q
    )
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-6


def test_bump_stop_stiffens_compression_beyond_the_clearance():
    model = quarter()
    outputs = ["wheel.suspension_deflection", "wheel.suspension_force"]
    road, V = Bump(0.06, 0.6, 2.0), 10.0
    t = time_grid(1.5, 2e-4)
    road_at = road_function(model, road, V, t_start=0.0, t_end=t[-1])
    free = simulate_nonlinear(model, t, [], road_at, outputs=outputs)
    stop = BumpStop("wheel.suspension", clearance=0.02, stiffness=2e5)
    stopped = simulate_nonlinear(model, t, [stop], road_at, outputs=outputs)
    assert free["wheel.suspension_deflection"].max() > 0.03
    assert stopped["wheel.suspension_deflection"].max() < free["wheel.suspension_deflection"].max()
    # where the stop is not engaged the force law is the linear one; beyond it, k + k_stop
    delta = stopped["wheel.suspension_deflection"]
    force = stopped["wheel.suspension_force"]
    rate = np.gradient(delta, t)
    spring = force - 1500.0 * rate
    engaged = delta > 0.021
    assert engaged.any()
    np.testing.assert_allclose(
        spring[engaged], 22e3 * delta[engaged] + 2e5 * (delta[engaged] - 0.02), rtol=2e-3
    )


def test_dampers_and_springs_given_as_linear_tables_equal_the_linear_path():
    model = quarter()
    road, V = Bump(0.03, 0.5, 2.0), 10.0
    t = time_grid(1.5, 5e-4)
    road_at = road_function(model, road, V, t_start=0.0, t_end=t[-1])
    reference = simulate_nonlinear(model, t, [], road_at, outputs=["body.bounce"])
    same = [
        AsymmetricDamper("wheel.suspension", compression=1500.0, rebound=1500.0),
        ProgressiveSpring("wheel.suspension", [-0.1, 0.0, 0.1], [-2200.0, 0.0, 2200.0]),
    ]
    np.testing.assert_allclose(
        simulate_nonlinear(model, t, same, road_at, outputs=["body.bounce"]).outputs,
        reference.outputs,
        atol=1e-9,
    )
    table = PiecewiseDamper("wheel.suspension", [-1.0, 0.0, 1.0], [-1500.0, 0.0, 1500.0])
    np.testing.assert_allclose(
        simulate_nonlinear(model, t, [table], road_at, outputs=["body.bounce"]).outputs,
        reference.outputs,
        atol=1e-9,
    )
    # a stiffer rebound damper changes the response, and its force follows the rebound rate
    asym = AsymmetricDamper("wheel.suspension", compression=800.0, rebound=3000.0)
    result = simulate_nonlinear(
        model,
        t,
        [asym],
        road_at,
        outputs=["body.bounce", "wheel.suspension_deflection", "wheel.suspension_force"],
    )
    assert np.max(np.abs(result["body.bounce"] - reference["body.bounce"])) > 1e-4
    delta = result["wheel.suspension_deflection"]
    rate = np.gradient(delta, t)
    damper = result["wheel.suspension_force"] - 22e3 * delta
    rebound = rate < -0.05
    np.testing.assert_allclose(damper[rebound], 3000.0 * rate[rebound], rtol=1e-2)


def test_nonlinear_input_errors():
    model = quarter()
    t = time_grid(0.1, 1e-3)
    with pytest.raises(ParameterError, match=r"did you mean 'wheel\.suspension'"):
        simulate_nonlinear(model, t, [BumpStop("wheel.suspensio", 0.02, 1e5)])
    with pytest.raises(ParameterError, match="must pass through"):
        ProgressiveSpring("wheel.suspension", [0.01, 0.1], [10.0, 100.0])
    with pytest.raises(ParameterError, match="clearance"):
        BumpStop("wheel.suspension", -0.02, 1e5)
    with pytest.raises(ParameterError, match="is not a tyre"):
        simulate_nonlinear(model, t, [TireLiftOff(("wheel.suspension",))])
    with pytest.raises(ModelError, match="has none"):
        simulate_nonlinear(build_model(load_vehicle()), t, [TireLiftOff()])


def test_a_step_under_a_damped_tyre_gives_the_dampers_impulse_in_both_paths():
    # the road jumps by dr: the tyre damper's impulse jumps the wheel's rate by
    # M^-1 Cr dr (the linear path's states q' - M^-1 Cr r are continuous across it)
    from ridelab import Step

    model = build_model(
        load_vehicle("barton2018-quarter").with_parameters(
            {"wheel.damping": 1500.0, "wheel.tire_damping": 300.0}
        )
    )
    outputs = ["body.bounce", "wheel.hop", "wheel.hop_velocity", "wheel.tire_force"]
    t, linear, nonlinear = run_both(model, Step(0.02, 5.0), 10.0, 1.5, 2e-4, [], outputs)
    after = np.flatnonzero(t > 0.5)[0]
    expected_jump = (np.linalg.solve(model.M, model.Cr) * 0.02)[1, 0]
    # one sample after the step: the impulse, plus one step of the tyre spring's push
    # (without the impulse the rate would be only that push, 0.018 m/s)
    push = 192e3 * 0.02 / 45.4 * (t[after] - 0.5)
    assert nonlinear["wheel.hop_velocity"][after] == pytest.approx(expected_jump + push, rel=0.02)
    for i, label in enumerate(outputs):
        scale = np.abs(linear.outputs[i]).max()
        # past the step, which the linear path spreads over one sample: O(dt), 0.3-0.5 %
        # here (5-7 % without the impulse)
        late = t > 0.52
        error = np.abs(nonlinear.outputs[i, late] - linear.outputs[i, late]).max()
        assert error < 1e-2 * scale, label
