"""Invariants of the linear form and of modal analysis over random valid vehicles."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.conftest import TEMPLATE_NAMES, positive, vehicles

from ridelab import Body, Corner, Vehicle, build_model, modal_analysis


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@given(data=st.data())
def test_matrices_symmetric_and_definite(template, data):
    model = build_model(data.draw(vehicles(template)))
    for matrix in (model.M, model.C, model.K):
        np.testing.assert_array_equal(matrix, matrix.T)
    assert np.linalg.eigvalsh(model.M).min() > 0
    assert np.linalg.eigvalsh(model.K).min() > 0
    assert np.linalg.eigvalsh(model.C).min() > -1e-9 * np.abs(model.C).max()


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@given(data=st.data())
def test_positive_dampers_make_every_mode_decay(template, data):
    result = modal_analysis(build_model(data.draw(vehicles(template))))
    assert result.stable
    assert np.all(result.eigenvalues.real < 0)
    for mode in result.modes:
        assert 0 < mode.damping_ratio < 1
        assert mode.damped_frequency_rad_s == pytest.approx(
            mode.natural_frequency_rad_s * np.sqrt(1 - mode.damping_ratio**2), rel=1e-9
        )


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@given(data=st.data())
def test_undamped_shapes_are_mass_and_stiffness_orthogonal(template, data):
    model = build_model(data.draw(vehicles(template)))
    result = modal_analysis(model)
    phi = np.column_stack([mode.shape for mode in result.undamped])
    np.testing.assert_allclose(phi.T @ model.M @ phi, np.eye(model.n_dof), atol=1e-10)
    w2 = np.array([mode.frequency_rad_s**2 for mode in result.undamped])
    np.testing.assert_allclose(phi.T @ model.K @ phi, np.diag(w2), atol=1e-8 * w2.max())


@given(
    m=positive(600.0, 2500.0),
    a=positive(0.8, 1.8),
    b=positive(0.8, 1.8),
    data=st.data(),
)
def test_half_car_with_dynamic_index_one_splits_into_two_quarter_cars(m, a, b, data):
    # J = m a b: the body is dynamically equivalent to masses m b/L over the front axle and
    # m a/L over the rear (Gillespie, Fundamentals of Vehicle Dynamics, Ch. 5, Olley's
    # dynamic index), so the modes are those of two independent quarter cars.
    front = replace(data.draw(vehicles("half-car")).front, distance_to_cg=a)
    rear = replace(data.draw(vehicles("half-car")).rear, distance_to_cg=b)
    half = Vehicle("half-car", Body(mass=m, pitch_inertia=m * a * b), front=front, rear=rear)
    expected = []
    for corner, sprung in ((front, m * b / (a + b)), (rear, m * a / (a + b))):
        wheel = replace(corner, distance_to_cg=None)
        quarter = Vehicle("quarter-car", Body(mass=sprung), wheel=wheel)
        expected += list(modal_analysis(build_model(quarter)).eigenvalues)
    got = modal_analysis(build_model(half)).eigenvalues
    assert len(got) == len(expected) == 8
    for value in expected:
        assert np.min(np.abs(got - value)) < 1e-8 * abs(value)


@given(data=st.data())
def test_half_car_with_very_stiff_tyres_tends_to_bounce_pitch(data):
    half = data.draw(vehicles("half-car"))
    stiff = half.with_parameters(
        {
            "front.tire_rate": 1e4 * half.front.tire_rate,
            "rear.tire_rate": 1e4 * half.rear.tire_rate,
            "front.tire_damping": 0.0,
            "rear.tire_damping": 0.0,
        }
    )
    bp = Vehicle(
        "bounce-pitch",
        half.body,
        front=Corner(
            distance_to_cg=half.front.distance_to_cg,
            spring_rate=half.front.spring_rate,
            damping=half.front.damping,
        ),
        rear=Corner(
            distance_to_cg=half.rear.distance_to_cg,
            spring_rate=half.rear.spring_rate,
            damping=half.rear.damping,
        ),
    )
    target = modal_analysis(build_model(bp))
    low = [m for m in modal_analysis(build_model(stiff)).modes if "hop" not in m.label]
    # overdamped body modes (real eigenvalues) are compared through all eigenvalues
    got = np.sort_complex(modal_analysis(build_model(stiff)).eigenvalues)
    for value in target.eigenvalues:
        assert np.min(np.abs(got - value)) < 2e-3 * abs(value)
    assert len(low) == len(target.modes)


@given(data=st.data())
def test_symmetric_full_car_has_the_half_car_modes_plus_roll_modes(data):
    full = data.draw(vehicles("full-car"))
    f, r = full.front, full.rear
    per_axle = {
        name: Corner(
            distance_to_cg=c.distance_to_cg,
            spring_rate=2 * c.spring_rate,
            damping=2 * c.damping,
            unsprung_mass=2 * c.unsprung_mass,
            tire_rate=2 * c.tire_rate,
            tire_damping=2 * c.tire_damping,
        )
        for name, c in (("front", f), ("rear", r))
    }
    half = Vehicle(
        "half-car", Body(mass=full.body.mass, pitch_inertia=full.body.pitch_inertia), **per_axle
    )
    # the antisymmetric motions by hand: q = (phi, w_f, w_r), z_left = w, z_right = -w
    M = np.diag([full.body.roll_inertia, 2 * f.unsprung_mass, 2 * r.unsprung_mass])
    K = np.zeros((3, 3))
    C = np.zeros((3, 3))
    for i, c in ((1, f), (2, r)):
        t = c.track_width
        # two suspensions deflecting +/-(w - t phi / 2): U = k (w - t phi/2)^2
        row = np.zeros(3)
        row[i], row[0] = 1.0, -t / 2
        K += 2 * c.spring_rate * np.outer(row, row)
        C += 2 * c.damping * np.outer(row, row)
        K[i, i] += 2 * c.tire_rate
        C[i, i] += 2 * c.tire_damping
        bar = np.zeros(3)
        bar[0], bar[i] = 1.0, -2.0 / t
        K += c.anti_roll_rate * np.outer(bar, bar)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    expected = np.concatenate([modal_analysis(build_model(half)).eigenvalues, np.linalg.eigvals(A)])
    got = modal_analysis(build_model(full)).eigenvalues
    assert len(got) == len(expected) == 14
    for value in expected:
        assert np.min(np.abs(got - value)) < 1e-7 * abs(value)


def test_full_car_mode_labels():
    full = Vehicle(
        "full-car",
        Body(mass=1400.0, pitch_inertia=2100.0, roll_inertia=500.0),
        front=Corner(
            distance_to_cg=1.1,
            spring_rate=2.4e4,
            damping=1.5e3,
            unsprung_mass=40.0,
            tire_rate=2e5,
            track_width=1.5,
            anti_roll_rate=1e4,
        ),
        rear=Corner(
            distance_to_cg=1.5,
            spring_rate=2.2e4,
            damping=1.5e3,
            unsprung_mass=45.0,
            tire_rate=2e5,
            track_width=1.5,
        ),
    )
    labels = sorted(mode.label for mode in modal_analysis(build_model(full)).undamped)
    assert labels == sorted(
        ["bounce", "pitch", "roll", "front hop", "front tramp", "rear hop", "rear tramp"]
    )


def test_proportional_damping_is_detected_and_gives_real_shapes():
    # c/k equal at both axles: C = (c/k) K, classical damping
    car = Vehicle(
        "bounce-pitch",
        Body(mass=1200.0, pitch_inertia=1700.0),
        front=Corner(distance_to_cg=1.1, spring_rate=2e4, damping=1e3),
        rear=Corner(distance_to_cg=1.4, spring_rate=3e4, damping=1.5e3),
    )
    result = modal_analysis(build_model(car))
    assert result.proportional_damping
    for mode in result.modes:
        assert np.allclose(np.abs(np.sin(np.angle(mode.shape))), 0.0, atol=1e-9)
    skewed = car.with_parameters({"rear.damping": 3e3})
    result = modal_analysis(build_model(skewed))
    assert not result.proportional_damping
    assert max(abs(np.sin(np.angle(v))) for m in result.modes for v in m.shape) > 1e-3


def test_overdamped_modes_are_reported_as_real_eigenvalues():
    car = Vehicle(
        "bounce-pitch",
        Body(mass=1000.0, pitch_inertia=1000.0),
        front=Corner(distance_to_cg=1.0, spring_rate=1e4, damping=2e4),
        rear=Corner(distance_to_cg=1.0, spring_rate=1e4, damping=2e4),
    )
    result = modal_analysis(build_model(car))
    assert result.modes == ()
    assert len(result.overdamped) == 4
    assert all(mode.eigenvalue < 0 and mode.time_constant > 0 for mode in result.overdamped)
    assert result.to_dict()["real_eigenvalues"] == [m.eigenvalue for m in result.overdamped]
