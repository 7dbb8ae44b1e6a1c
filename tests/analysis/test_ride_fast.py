"""The ride-metrics quadrature and delayed-sum PSDs against dense grids and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import find, given, settings
from tests.conftest import TEMPLATE_NAMES, vehicles

from ridelab import (
    Element,
    Inertia,
    ModelError,
    assemble,
    build_model,
    frequency_response,
    load_vehicle,
)
from ridelab.analysis import quadrature_grid, ride_metrics, road_response
from ridelab.models._linear import element_channels
from ridelab.roads import input_lags, isotropic_coherence
from ridelab.standards.iso_2631_1 import weighting_magnitude
from ridelab.standards.iso_8608 import N0, RoughnessSpectrum, class_spectrum

#: Bound on the quadrature's relative RMS error [-]. The worst seen over the templates, the
#: presets, speeds and tracks is about 1e-7; the time-domain estimate it stands for is 2e-2.
RMS_TOLERANCE = 1e-6


def ride_outputs(model):
    corners = [label.removesuffix(".road") for label in model.inputs]
    return [
        "body.bounce_acceleration",
        *(f"{c}.suspension_deflection" for c in corners),
        *(f"{c}.tire_force" for c in corners),
    ]


def dense_rms(model, spectrum, speed, outputs, tracks, weighting=None, points=100_001):
    """Return RMS values from a dense logarithmic grid: trapezoids in ln f, Richardson step."""
    f = np.geomspace(spectrum.n_min * speed, spectrum.n_max * speed, points)  # odd: halves nest
    psd = road_response(model, spectrum, speed, outputs, tracks=tracks, frequency_hz=f).psd
    if weighting is not None:
        psd = psd[:1] * weighting_magnitude(weighting, f) ** 2
    u, g = np.log(f), psd * f
    fine = np.trapezoid(g, u, axis=-1)
    coarse = np.trapezoid(g[:, ::2], u[::2], axis=-1)
    return np.sqrt((4 * fine - coarse) / 3)


def assert_quadrature_matches_dense_grid(model, speeds=(4.0, 60.0)):
    spectrum = class_spectrum("C")
    outputs = ride_outputs(model)
    two_track = model.template == "full-car"
    for speed in speeds:
        for tracks in ("identical", "correlated") if two_track else ("identical",):
            quadrature = road_response(model, spectrum, speed, outputs, tracks=tracks)
            assert quadrature.weights is not None
            reference = dense_rms(model, spectrum, speed, outputs, tracks)
            np.testing.assert_allclose(quadrature.rms(), reference, rtol=RMS_TOLERANCE)
            # ride_metrics' weighted acceleration, against |W(f)| from the Annex A polynomials
            metrics = ride_metrics(model, spectrum, speed, tracks=tracks)
            weighted = dense_rms(model, spectrum, speed, outputs, tracks, "Wk")[0]
            assert metrics.weighted_acceleration_rms == pytest.approx(weighted, rel=RMS_TOLERANCE)
            assert metrics.body_acceleration_rms == pytest.approx(reference[0], rel=RMS_TOLERANCE)


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_quadrature_equals_a_dense_grid_over_templates(template):
    # the simplest vehicle of each template (lightest damping the strategy allows) ...
    assert_quadrature_matches_dense_grid(build_model(find(vehicles(template), lambda v: True)))

    # ... and a few random ones
    @settings(max_examples=3)
    @given(vehicles(template))
    def random_vehicles(vehicle):
        assert_quadrature_matches_dense_grid(build_model(vehicle), speeds=(15.0,))

    random_vehicles()


@pytest.mark.parametrize("preset", ["ctms-bus", "palli2022-innova"])
def test_quadrature_equals_a_dense_grid_on_presets(preset):
    assert_quadrature_matches_dense_grid(build_model(load_vehicle(preset)))


def sdof(mass, stiffness, damping):
    """Return a mass on a spring and damper whose base is the road, with its deflection."""
    spring = Element("s", "suspension", stiffness, damping, np.array([-1.0]), np.array([1.0]))
    channels = element_channels(spring, 1, 1, "s.deflection", "s.force")
    return assemble(
        ["z"],
        ["m"],
        ["road"],
        [Inertia("m", mass, np.array([1.0]))],
        [spring],
        channels,
        input_positions=[(0.0, 0.0)],
    )


@pytest.mark.parametrize("zeta", [0.3, 1e-3, 1e-6])
def test_deflection_of_a_mass_on_a_spring_is_the_closed_form(zeta):
    # ISO waviness 2 makes the road velocity white, (2 pi)^2 Gd(n0) n0^2 V [m^2/s^2/Hz], and
    # the deflection per velocity m s / (m s^2 + c s + k) has integral m / (4 c) over f > 0
    # (Newland, Table of integrals I_2). A band wide enough leaves out < 1e-8 of it.
    m, k = 400.0, 2.0e4
    c = 2 * zeta * np.sqrt(k * m)
    spectrum = RoughnessSpectrum(gd0=256e-6, n_min=1e-7, n_max=1e6)
    V = 20.0
    variance = (2 * np.pi) ** 2 * spectrum.gd0 * N0**2 * V * m / (4 * c)
    rms = road_response(sdof(m, k, c), spectrum, V, ["s.deflection"]).rms()[0]
    assert rms == pytest.approx(np.sqrt(variance), rel=RMS_TOLERANCE)


@pytest.mark.parametrize("zeta", [0.5, 0.05, 1e-4, 1e-8])
def test_grid_integrates_a_resonance_exactly(zeta):
    # |1 / (jw - lambda)|^2 integrates to atan differences: grading the panels by the pole
    # keeps the error near the Bernstein bound 3.7^-12 however narrow the peak
    wn = 2 * np.pi * 7.0
    pole = -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2)
    f, w = quadrature_grid([pole, np.conj(pole)], 0.2, 60.0)
    a, b = -pole.real, pole.imag

    def antiderivative(f):
        return np.arctan((2 * np.pi * f - b) / a) / (2 * np.pi * a)

    exact = antiderivative(60.0) - antiderivative(0.2)
    value = w @ (1.0 / np.abs(2j * np.pi * f - pole) ** 2)
    assert value == pytest.approx(exact, rel=RMS_TOLERANCE)
    assert np.all(np.diff(f) > 0) and np.all(w > 0)
    assert f.size < 600


def test_grid_resolves_the_delay_factor():
    # |1 + exp(-jw tau)|^2 = 2 + 2 cos(w tau) over many periods: closed form
    tau, low, high = 0.3, 0.1, 80.0
    f, w = quadrature_grid([], low, high, lag=tau)
    value = w @ (2 + 2 * np.cos(2 * np.pi * f * tau))
    exact = 2 * (high - low) + (np.sin(2 * np.pi * high * tau) - np.sin(2 * np.pi * low * tau)) / (
        np.pi * tau
    )
    assert value == pytest.approx(exact, rel=1e-9)


@pytest.mark.parametrize("tracks", ["identical", "independent", "correlated"])
@pytest.mark.parametrize("template", ["half-car", "full-car"])
def test_delayed_sums_equal_the_cross_spectral_matrix(template, tracks):
    # S_y = sum_jk H_j S_jk conj(H_k) with S_jk = G gamma_jk exp(-jw (tau_j - tau_k)), built
    # term by term (Newland, Sec. 7.3)
    model = build_model(find(vehicles(template), lambda v: True))
    spectrum, V = class_spectrum("D"), 15.0
    f = np.geomspace(0.3, 40.0, 97)
    outputs = ride_outputs(model)
    ours = road_response(model, spectrum, V, outputs, tracks=tracks, frequency_hz=f).psd
    H = frequency_response(model, 2 * np.pi * f, outputs).fresp  # (p, m, K)
    tau = input_lags(model) / V
    y = np.array([position[1] for position in model.input_positions])
    n = f / V
    gamma = {
        "identical": np.ones_like(n),
        "independent": np.zeros_like(n),
        "correlated": isotropic_coherence(n, float(np.ptp(y)), 2.0) if np.ptp(y) else 1.0 + 0 * n,
    }[tracks]
    expected = np.zeros_like(ours)
    for j in range(model.n_inputs):
        for k in range(model.n_inputs):
            coherence = gamma if y[j] * y[k] < 0 else np.ones_like(n)
            S = spectrum.psd(n) / V * coherence * np.exp(-2j * np.pi * f * (tau[j] - tau[k]))
            expected += np.real(H[:, j, :] * S[None, :] * np.conj(H[:, k, :]))
    np.testing.assert_allclose(ours, expected, rtol=1e-10, atol=1e-12 * np.abs(expected).max())


def test_an_undamped_mode_in_the_road_band_is_an_error():
    # the variance is infinite: no grid can return it
    model = build_model(load_vehicle("rao-car"))  # a textbook model without dampers
    with pytest.raises(ModelError, match="damping ratio"):
        ride_metrics(model, class_spectrum("C"), 20.0)
    # sampled on a given grid the PSD is finite, and integrated by trapezoids
    response = road_response(model, class_spectrum("C"), 20.0, frequency_hz=[0.5, 2.0, 3.0])
    assert response.weights is None and np.all(np.isfinite(response.rms()))


def test_repeated_calls_and_seats_give_the_same_metrics():
    # the per-model pole-residue forms and seat channels kept between calls change nothing
    model = build_model(load_vehicle("palli2022-innova"))
    spectrum = class_spectrum("C")
    first = ride_metrics(model, spectrum, 20.0, seat=(0.4, 0.0)).to_dict()
    again = ride_metrics(model, spectrum, 20.0, seat=(0.4, 0.0)).to_dict()
    other = ride_metrics(model, spectrum, 20.0, seat=(-0.6, 0.0)).to_dict()
    assert first == again
    assert other["weighted_acceleration_rms"] != first["weighted_acceleration_rms"]
    fresh = ride_metrics(
        build_model(load_vehicle("palli2022-innova")), spectrum, 20.0, seat=(0.4, 0.0)
    )
    assert fresh.to_dict() == first
