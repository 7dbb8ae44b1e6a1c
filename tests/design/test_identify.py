"""Parameter identification: recovery, uncertainty, closed forms, ordering, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st

from ridelab import Body, Corner, ParameterError, RidelabError, Vehicle, build_model, modal_analysis
from ridelab.design import Eigenvalue, FrfPoint, Mode
from ridelab.design._identify import (
    PALLI2022_EIGENVALUES,
    Unknown,
    identify,
    palli2022_mass_inertia,
)
from ridelab.models import load_vehicle

BOUNCE_PITCH = Vehicle(
    "bounce-pitch",
    Body(mass=1250.0, pitch_inertia=1700.0),
    front=Corner(distance_to_cg=1.15, spring_rate=32e3, damping=2200.0),
    rear=Corner(distance_to_cg=1.45, spring_rate=28e3, damping=1900.0),
)
HALF_CAR = Vehicle(
    "half-car",
    Body(mass=1200.0, pitch_inertia=1800.0),
    front=Corner(
        distance_to_cg=1.1,
        spring_rate=30e3,
        damping=2500.0,
        unsprung_mass=60.0,
        tire_rate=2.0e5,
    ),
    rear=Corner(
        distance_to_cg=1.5,
        spring_rate=25e3,
        damping=2000.0,
        unsprung_mass=50.0,
        tire_rate=2.2e5,
    ),
)
QUARTER_CAR = Vehicle(
    "quarter-car",
    Body(mass=400.0),
    wheel=Corner(spring_rate=22e3, damping=1500.0, unsprung_mass=45.0, tire_rate=1.9e5),
)


def eigenvalues(vehicle: Vehicle) -> list[complex]:
    return [mode.eigenvalue for mode in modal_analysis(build_model(vehicle)).modes]


def off_centre_bounds(vehicle: Vehicle, names: list[str]) -> dict[str, tuple[float, float]]:
    """Bounds whose geometric mean (the start) is 44 % above the true value."""
    true = vehicle.parameters()
    return {name: (true[name] / 2.2, true[name] * 4.5) for name in names}


# ---------------------------------------------------------------- recovery


@pytest.mark.parametrize(
    ("vehicle", "names"),
    [
        (BOUNCE_PITCH, ["body.mass", "body.pitch_inertia", "front.spring_rate", "front.damping"]),
        (
            HALF_CAR,
            [
                "body.mass",
                "body.pitch_inertia",
                "front.spring_rate",
                "rear.spring_rate",
                "front.damping",
                "rear.damping",
            ],
        ),
        (QUARTER_CAR, ["body.mass", "wheel.unsprung_mass", "wheel.spring_rate", "wheel.damping"]),
    ],
    ids=["bounce-pitch", "half-car", "quarter-car"],
)
def test_noise_free_eigenvalues_recover_the_parameters(vehicle, names):
    true = vehicle.parameters()
    fit = identify(vehicle, off_centre_bounds(vehicle, names), eigenvalues(vehicle))
    assert fit.success and fit.converged and fit.identifiable
    for name in names:
        assert fit.estimates[name] == pytest.approx(true[name], rel=1e-6)
        assert fit.vehicle.parameters()[name] == fit.estimates[name]
    assert fit.rms_relative < 1e-8
    # the start was 44 % off: the optimiser moved
    assert all(fit.initial[n] == pytest.approx(true[n] * math.sqrt(4.5 / 2.2)) for n in names)


def test_exactly_determined_data_can_have_two_exact_solutions_and_more_data_pick_one():
    """(m, J, k_f, c_r) from two eigenvalue pairs: 4 equations, 4 unknowns, 2 roots.

    From this start the fit lands on the other root, which reproduces the eigenvalues
    exactly; one FRF magnitude more tells them apart.
    """
    from ridelab import frequency_response

    names = ["body.mass", "body.pitch_inertia", "front.spring_rate", "rear.damping"]
    bounds = off_centre_bounds(BOUNCE_PITCH, names)
    other = identify(BOUNCE_PITCH, bounds, eigenvalues(BOUNCE_PITCH))
    assert other.success and other.rms_relative < 1e-10
    assert other.estimates["body.mass"] == pytest.approx(1416.19, rel=1e-5)  # not 1250 kg
    assert eigenvalues(other.vehicle) == pytest.approx(eigenvalues(BOUNCE_PITCH), rel=1e-9)
    H = frequency_response(build_model(BOUNCE_PITCH), [2 * np.pi * 1.5], ["body.bounce"]).fresp
    more = [*eigenvalues(BOUNCE_PITCH), FrfPoint("body.bounce", "front", 1.5, value=H[0, 0, 0])]
    fit = identify(BOUNCE_PITCH, bounds, more)
    for name in names:
        assert fit.estimates[name] == pytest.approx(BOUNCE_PITCH.parameters()[name], rel=1e-6)


def test_real_eigenvalues_of_an_overdamped_motion_are_matched():
    heavy = QUARTER_CAR.with_parameters({"wheel.damping": 9000.0})
    lam = modal_analysis(build_model(heavy)).eigenvalues
    data = [complex(v) for v in lam if v.imag >= 0]
    assert sum(v.imag == 0 for v in data) == 2  # more eigenvalues than modes
    names = ["body.mass", "wheel.damping"]
    fit = identify(heavy, off_centre_bounds(heavy, names), data[::-1])
    assert fit.n_residuals == 4  # 2 for the pair, 1 for each real eigenvalue
    for name in names:
        assert fit.estimates[name] == pytest.approx(heavy.parameters()[name], rel=1e-6)


def test_lever_arms_are_identified_through_a_rebuilt_model():
    """distance_to_cg enters K quadratically: the affine shortcut must not be taken."""
    names = ["body.mass", "front.distance_to_cg"]
    fit = identify(BOUNCE_PITCH, off_centre_bounds(BOUNCE_PITCH, names), eigenvalues(BOUNCE_PITCH))
    assert fit.estimates["front.distance_to_cg"] == pytest.approx(1.15, rel=1e-6)
    assert fit.estimates["body.mass"] == pytest.approx(1250.0, rel=1e-6)


def test_natural_frequencies_and_damping_ratios_recover_the_parameters():
    modes = modal_analysis(build_model(BOUNCE_PITCH)).modes
    data = [Mode(m.natural_frequency_hz, damping_ratio=m.damping_ratio) for m in modes]
    names = ["body.mass", "body.pitch_inertia", "front.spring_rate", "front.damping"]
    fit = identify(BOUNCE_PITCH, off_centre_bounds(BOUNCE_PITCH, names), data)
    for name in names:
        assert fit.estimates[name] == pytest.approx(BOUNCE_PITCH.parameters()[name], rel=1e-6)
    assert [r.quantity for r in fit.residuals] == ["frequency", "damping_ratio"] * 2


@pytest.mark.parametrize("kind", ["complex", "magnitude"])
def test_frf_points_recover_the_parameters(kind):
    from ridelab import frequency_response

    model = build_model(QUARTER_CAR)
    f = np.array([0.8, 1.5, 3.0, 8.0, 12.0])
    H = frequency_response(model, 2 * np.pi * f, ["body.bounce_acceleration"]).fresp[0, 0]
    data = [
        FrfPoint("body.bounce_acceleration", "wheel", fk, value=h)
        if kind == "complex"
        else FrfPoint("body.bounce_acceleration", "wheel.road", fk, magnitude=abs(h))
        for fk, h in zip(f, H, strict=True)
    ]
    names = ["body.mass", "wheel.spring_rate", "wheel.damping"]
    fit = identify(QUARTER_CAR, off_centre_bounds(QUARTER_CAR, names), data)
    for name in names:
        assert fit.estimates[name] == pytest.approx(QUARTER_CAR.parameters()[name], rel=1e-6)
    assert fit.n_residuals == (10 if kind == "complex" else 5)
    assert fit.residuals[0].unit == "m/s^2/m"


def test_frf_values_of_a_fit_are_those_of_the_rebuilt_model():
    """Noisy FRF data, tire-force rows that vary with the tire rate: the fit's model values
    are the direct solve (M s^2 + C s + K) Q = Kr + s Cr of the fitted vehicle, rebuilt."""
    names = ["body.mass", "wheel.tire_rate", "wheel.damping"]
    model = build_model(QUARTER_CAR)
    f = np.array([0.9, 2.0, 6.0, 11.0])
    rng = np.random.default_rng(11)
    data = []
    for output in ("body.bounce_acceleration", "wheel.tire_force"):
        i = model.channel_labels.index(output)
        for fk in f:
            h = _direct_frf(model, 2 * np.pi * fk)[i, 0] * (1 + 0.02 * rng.standard_normal())
            data.append(FrfPoint(output, "wheel", fk, value=h))
    fit = identify(QUARTER_CAR, off_centre_bounds(QUARTER_CAR, names), data)
    fitted = build_model(fit.vehicle)
    for k, datum in enumerate(data):
        i = fitted.channel_labels.index(datum.output)
        h = _direct_frf(fitted, 2 * np.pi * datum.frequency_hz)[i, 0]
        real, imag = fit.residuals[2 * k], fit.residuals[2 * k + 1]
        assert (real.quantity, imag.quantity) == ("real", "imag")
        assert complex(real.model, imag.model) == pytest.approx(h, rel=1e-9)


def _direct_frf(model, omega: float) -> np.ndarray:
    """All channels per unit road input at ``omega``, by one complex solve, ``(channels, m)``."""
    s = 1j * omega
    Q = np.linalg.solve(model.M * s**2 + model.C * s + model.K, model.Kr + s * model.Cr)
    unit = np.eye(model.n_inputs)
    # the channels' rows act on [q, q', q'', r, r']
    return model.channel_matrix @ np.concatenate([Q, s * Q, s**2 * Q, unit, s * unit])


# ---------------------------------------------------------------- uncertainty


def noisy(values: list[complex], rng: np.random.Generator, level: float) -> list[complex]:
    return [v + level * abs(v) * complex(*rng.standard_normal(2)) for v in values]


def test_known_standard_deviations_give_the_right_coverage_and_chi_square():
    """1 % noise, sigma given: the true value is within 2 standard errors in ~95 % of draws."""
    true = BOUNCE_PITCH.parameters()
    exact = eigenvalues(BOUNCE_PITCH)
    bounds = off_centre_bounds(BOUNCE_PITCH, ["body.mass", "body.pitch_inertia"])
    rng = np.random.default_rng(20220314)
    inside, chi = [], []
    for _ in range(200):
        data = [
            Eigenvalue(v, std=0.01 * abs(e))
            for v, e in zip(noisy(exact, rng, 0.01), exact, strict=True)
        ]
        fit = identify(BOUNCE_PITCH, bounds, data)
        assert fit.success and not fit.at_bounds
        inside += [abs(fit.estimates[n] - true[n]) <= 2 * fit.standard_errors[n] for n in fit.names]
        chi.append(fit.reduced_chi_square)
    rate = np.mean(inside)
    assert 0.90 <= rate <= 0.99  # 95.4 % for a Gaussian; binomial sd 1 %
    assert np.mean(chi) == pytest.approx(1.0, abs=0.2)  # chi-square with 2 dof over 2


def test_residual_variance_scaling_gives_student_t_coverage():
    """No sigma: s^2 from the residuals, and +/- t(0.975, dof) SE covers ~95 %."""
    names = ["body.mass", "body.pitch_inertia", "front.spring_rate", "rear.spring_rate"]
    true = HALF_CAR.parameters()
    exact = eigenvalues(HALF_CAR)
    bounds = off_centre_bounds(HALF_CAR, names)
    rng = np.random.default_rng(7)
    inside = []
    for _ in range(200):
        fit = identify(HALF_CAR, bounds, noisy(exact, rng, 0.01))
        assert fit.dof == 4 and fit.reduced_chi_square is None
        quantile = scipy.stats.t.ppf(0.975, fit.dof)
        inside += [
            abs(fit.estimates[n] - true[n]) <= quantile * fit.standard_errors[n] for n in names
        ]
    assert np.mean(inside) >= 0.90


def test_standard_errors_scale_with_the_noise_and_correlation_is_a_correlation():
    exact = eigenvalues(BOUNCE_PITCH)
    names = ["body.mass", "body.pitch_inertia"]
    bounds = off_centre_bounds(BOUNCE_PITCH, names)
    small = identify(BOUNCE_PITCH, bounds, [Eigenvalue(v, std=0.001) for v in exact])
    large = identify(BOUNCE_PITCH, bounds, [Eigenvalue(v, std=0.01) for v in exact])
    for name in names:
        assert large.standard_errors[name] == pytest.approx(10 * small.standard_errors[name])
    c = large.correlation
    assert np.allclose(c, c.T) and np.allclose(np.diag(c), 1.0) and np.all(np.abs(c) <= 1.0)
    assert np.linalg.eigvalsh(c)[0] > 0


# ---------------------------------------------------------------- closed forms


def test_quarter_car_masses_from_two_undamped_frequencies_match_the_analytic_solution():
    """m_s m_u w^4 - (k_s m_u + (k_s + k_t) m_s) w^2 + k_s k_t = 0 at both measured w.

    With a = 1/m_s, b = 1/m_u: k_s k_t a b = w1^2 w2^2 and k_s a + (k_s + k_t) b =
    w1^2 + w2^2, so k_s^2 k_t a^2 - k_s k_t S a + P (k_s + k_t) = 0.
    """
    ks, kt = 22e3, 1.9e5
    f1, f2 = 1.25, 10.4  # Hz, "measured"
    P, S = (
        (2 * np.pi * f1) ** 2 * (2 * np.pi * f2) ** 2,
        (2 * np.pi * f1) ** 2 + (2 * np.pi * f2) ** 2,
    )
    roots = np.roots([ks**2 * kt, -ks * kt * S, P * (ks + kt)])
    solutions = [(1 / a, (ks + kt) / (S - ks * a)) for a in roots]
    m_s, m_u = max(solutions)  # the heavier body; the other root has m_s < m_u
    assert min(solutions)[0] < 99.0 < m_s
    fit = identify(
        QUARTER_CAR,
        {"body.mass": (100.0, 2000.0), "wheel.unsprung_mass": (10.0, 99.0)},
        [Mode(f2, undamped=True), Mode(f1, undamped=True)],
    )
    assert fit.estimates["body.mass"] == pytest.approx(m_s, rel=1e-6)
    assert fit.estimates["wheel.unsprung_mass"] == pytest.approx(m_u, rel=1e-6)
    # as many residuals as unknowns: no residual variance, no standard errors
    assert fit.dof == 0 and all(math.isnan(e) for e in fit.standard_errors.values())
    assert fit.to_dict()["unknowns"][0]["standard_error"] is None


def test_palli2022_reproduces_the_preset_and_reports_the_misfit():
    fit = palli2022_mass_inertia()
    preset = load_vehicle("palli2022-innova")
    assert fit.estimates["body.mass"] == pytest.approx(preset.body.mass, abs=0.05)
    assert fit.estimates["body.pitch_inertia"] == pytest.approx(preset.body.pitch_inertia, abs=0.05)
    # the preset's comment: the fit leaves -1.4425 +/- 3.4880j and -6.8027 +/- 7.3293j
    model = [r.model for r in fit.residuals]
    assert model == pytest.approx([-1.4425, 3.4880, -6.8027, 7.3293], abs=5e-5)
    assert fit.success and 0.005 < fit.rms_relative < 0.006  # not zero: no exact (m, J)
    assert fit.dof == 2 and np.isfinite(list(fit.standard_errors.values())).all()


def test_palli2022_undamped_frequencies_admit_no_mass_and_inertia():
    """The paper's w_n = 4.2099 and 5.4298 rad/s need a negative discriminant.

    With a = 1/m, b = 1/J: a b det K = w1^2 w2^2 and K11 a + K22 b = w1^2 + w2^2 has a
    real solution only if S^2 >= 4 K11 K22 P / det K.
    """
    car = load_vehicle("palli2022-innova")
    K = build_model(car).K
    w1, w2 = 4.2099, 5.4298
    P, S = (w1 * w2) ** 2, w1**2 + w2**2
    assert S**2 < 4 * K[0, 0] * K[1, 1] * P / np.linalg.det(K)
    fit = identify(
        car,
        {"body.mass": (100.0, 1e6), "body.pitch_inertia": (100.0, 1e6)},
        [Mode(w / (2 * np.pi), undamped=True) for w in (w1, w2)],
    )
    assert not fit.success and fit.converged
    assert fit.message.startswith("no fit") and fit.rms_relative > 0.05
    assert len(fit.residuals) == 2


def test_unreachable_data_give_an_honest_no_fit_with_the_bound_flagged():
    fit = identify(
        BOUNCE_PITCH, {"body.mass": (1000.0, 1500.0)}, [complex(-1.0, 40.0), complex(-2, 60.0)]
    )
    assert not fit.success
    assert fit.at_bounds == ("body.mass",)
    assert "no fit" in fit.message and "at a bound: body.mass" in fit.message
    assert max(abs(r.relative) for r in fit.residuals) > 0.5
    assert fit.to_dict()["success"] is False


# ---------------------------------------------------------------- ordering


NOISY_HALF_CAR = noisy(eigenvalues(HALF_CAR), np.random.default_rng(3), 0.01)
HALF_CAR_NAMES = ["body.mass", "body.pitch_inertia", "front.damping", "rear.spring_rate"]
REFERENCE = identify(HALF_CAR, off_centre_bounds(HALF_CAR, HALF_CAR_NAMES), NOISY_HALF_CAR)


@settings(max_examples=20)
@given(
    order=st.permutations(range(len(NOISY_HALF_CAR))),
    conjugate=st.lists(st.booleans(), min_size=4, max_size=4),
)
def test_the_fit_does_not_depend_on_the_order_of_the_eigenvalues(order, conjugate):
    data = [
        NOISY_HALF_CAR[i].conjugate() if flip else NOISY_HALF_CAR[i]
        for i, flip in zip(order, conjugate, strict=True)
    ]
    fit = identify(HALF_CAR, off_centre_bounds(HALF_CAR, HALF_CAR_NAMES), data)
    for name in HALF_CAR_NAMES:
        assert fit.estimates[name] == pytest.approx(REFERENCE.estimates[name], rel=1e-7)
        assert fit.standard_errors[name] == pytest.approx(REFERENCE.standard_errors[name], rel=1e-4)
    assert fit.rms_relative == pytest.approx(REFERENCE.rms_relative, rel=1e-6)
    # datum k of the permuted data has the residuals of datum order[k] of the original
    for k, i in enumerate(order):
        assert fit.residuals[2 * k].relative == pytest.approx(
            REFERENCE.residuals[2 * i].relative, rel=1e-5, abs=1e-9
        )


def test_unknowns_as_a_list_of_unknown_objects_match_the_mapping_form():
    names = ["body.mass", "body.pitch_inertia"]
    bounds = off_centre_bounds(BOUNCE_PITCH, names)
    data = eigenvalues(BOUNCE_PITCH)
    a = identify(BOUNCE_PITCH, bounds, data)
    b = identify(BOUNCE_PITCH, [Unknown(n, *bounds[n]) for n in names], data)
    assert a.estimates == b.estimates


def test_default_range_is_a_factor_ten_around_the_vehicle_value():
    fit = identify(BOUNCE_PITCH, ["body.mass"], eigenvalues(BOUNCE_PITCH))
    assert fit.bounds["body.mass"] == pytest.approx((125.0, 12500.0))
    assert fit.initial["body.mass"] == 1250.0
    assert fit.estimates["body.mass"] == pytest.approx(1250.0, rel=1e-9)


# ---------------------------------------------------------------- errors


def raises(match: str):
    return pytest.raises(ParameterError, match=match)


DATA = eigenvalues(BOUNCE_PITCH)


@pytest.mark.parametrize(
    ("unknowns", "data", "match"),
    [
        (
            {n: (1.0, 1e6) for n in ["body.mass", "body.pitch_inertia", "front.damping"]},
            [DATA[0]],
            r"^unknowns: 3 unknowns .* give 2 real residuals",
        ),
        ({"body.mass": (1.0, 1e6), "front.damping": (1.0, 1e6)}, [-3.0], r"give 1 real residual "),
        ({"body.mass": (3000.0, 1000.0)}, DATA, r"^body\.mass: bounds 3000 kg to 1000 kg"),
        ({"body.mass": (0.0, 1000.0)}, DATA, r"^body\.mass: lower bound 0 kg must be positive"),
        ({"body.mass": (-5.0, 1000.0)}, DATA, r"lower bound -5 kg must be positive"),
        ({"front.spring_rate": (1e3, math.inf)}, DATA, r"upper bound inf N/m must be positive"),
        ({"body.mass": (100.0, 1000.0, 2000.0)}, DATA, r"initial value 2000 kg lies outside"),
        ({"body.mas": (100.0, 1000.0)}, DATA, r"did you mean 'body\.mass'"),
        ({"wheel.tire_rate": (1.0, 2.0)}, DATA, r"not a parameter of this bounce-pitch"),
        ({"body.mass": (1.0, 2.0)}, [], r"^data: empty"),
        ({"body.mass": (1.0, 2.0)}, [complex(math.nan, 1.0)], r"^data\[0\]\.real: nan rad/s"),
        ({"body.mass": (1.0, 2.0)}, [complex(-1.0, math.inf)], r"^data\[0\]\.imag: inf rad/s"),
        ({"body.mass": (1.0, 2.0)}, ["-1+3j"], r"^data\[0\]: expected an Eigenvalue"),
        ({}, DATA, r"^unknowns: empty"),
        ({"body.mass": (1.0, 2.0)}, [DATA[0], DATA[0].conjugate()], r"repeats eigenvalue\[1\]"),
        (
            {"body.mass": (1.0, 2.0)},
            [*DATA, -9 + 20j, -30.0, -40.0],
            r"5 eigenvalues given, but a bounce-pitch has 4",
        ),
        (
            {"body.mass": (1.0, 2.0)},
            [Eigenvalue(DATA[0], std=0.1), DATA[1]],
            r"^std: given for some data but not all",
        ),
        (
            {"body.mass": (1.0, 2.0)},
            [FrfPoint("body.bounc", "front", 1.0, magnitude=1.0)],
            r"frf\[1\]\.output: 'body\.bounc' is not a channel.*did you mean 'body\.bounce'",
        ),
        (
            {"body.mass": (1.0, 2.0)},
            [FrfPoint("body.bounce", "wheel", 1.0, magnitude=1.0)],
            r"frf\[1\]\.input: 'wheel\.road' is not a road input",
        ),
    ],
)
def test_bad_input_is_one_line_naming_the_field(unknowns, data, match):
    with raises(match) as info:
        identify(BOUNCE_PITCH, unknowns, data)
    assert isinstance(info.value, RidelabError) and isinstance(info.value, ValueError)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: Eigenvalue(0j), r"^value: 0 rad/s must be nonzero"),
        (lambda: Eigenvalue(-1 + 2j, std=-0.1), r"^std: -0.1 rad/s must be positive"),
        (lambda: Mode(math.nan), r"^frequency_hz: nan Hz must be finite"),
        (lambda: Mode(-1.0), r"^frequency_hz: -1 Hz must be positive"),
        (lambda: Mode(1.0, damping_ratio=1.5), r"^damping_ratio: 1.5 must be between 0 and 1"),
        (lambda: Mode(1.0, damping_ratio=0.2, undamped=True), r"has no damping ratio"),
        (lambda: FrfPoint("body.bounce", "front", 1.0), r"either a complex value or a magnitude"),
        (lambda: FrfPoint("body.bounce", "front", 1.0, magnitude=0.0), r"magnitude: 0 must be"),
    ],
)
def test_bad_data_are_refused_when_made(build, match):
    with raises(match):
        build()


def test_tolerance_must_be_positive():
    with raises(r"^tolerance: -1 must be a positive number"):
        identify(BOUNCE_PITCH, {"body.mass": (1.0, 2.0)}, DATA, tolerance=-1)


def test_to_dict_is_json():
    import json

    fit = palli2022_mass_inertia()
    data = json.loads(json.dumps(fit.to_dict(), allow_nan=False))
    assert [u["name"] for u in data["unknowns"]] == ["body.mass", "body.pitch_inertia"]
    assert data["unknowns"][0]["unit"] == "kg" and data["success"] is True
    assert len(data["residuals"]) == 4 and data["residuals"][0]["label"] == "bounce"
    assert data["dof"] == 2 and len(data["correlation"]) == 2


def test_palli_eigenvalues_are_the_papers():
    assert PALLI2022_EIGENVALUES == (complex(-1.4145, 3.516), complex(-6.7998, 7.366))
