"""Critically damped models: a defective state matrix, where a pole-residue form fails.

A critically damped mode has a double eigenvalue with one eigenvector: the state matrix is
defective and its computed eigenvectors are parallel to within the square root of the
roundoff. Every path that computes a frequency response (one model and a batch) must then
fall back on the direct solve ``(M s^2 + C s + K)^-1 (Kr + s Cr)``; the references here
are that solve written out in the test, and the ride metrics integrated from it on the
same quadrature grid.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import ridelab
from ridelab import Body, Corner, Element, Inertia, Vehicle, assemble
from ridelab.analysis import quadrature_grid
from ridelab.models._linear import element_channels
from ridelab.standards.iso_2631_1 import weighting_magnitude
from ridelab.standards.iso_8608 import class_spectrum

OMEGA = np.geomspace(0.05, 400.0, 157)


def one_mass() -> ridelab.LinearModel:
    """1 kg on 1 N/m and 2 N s/m to a road point: zeta = c / (2 sqrt(k m)) = 1."""
    element = Element("s", "suspension", 1.0, 2.0, np.array([-1.0]), np.array([1.0]))
    channels = element_channels(element, 1, 1, "s.deflection", "s.force")
    return assemble(
        ["z"],
        ["m"],
        ["road"],
        [Inertia("m", 1.0, np.array([1.0]))],
        [element],
        channels,
        input_positions=[(0.0, 0.0)],
    )


HALF = Vehicle(
    "half-car",
    Body(mass=1500.0, pitch_inertia=2500.0),
    front=Corner(
        distance_to_cg=1.2, spring_rate=30e3, damping=2000.0, unsprung_mass=45.0, tire_rate=200e3
    ),
    rear=Corner(
        distance_to_cg=1.5, spring_rate=28e3, damping=2200.0, unsprung_mass=40.0, tire_rate=200e3
    ),
)


def _hop_split(damping: float) -> float:
    """The front wheel-hop pair's half separation: Im(lambda) when complex, -|dl|/2 when real.

    Continuous through zero at the double eigenvalue (like a square root of the discriminant).
    """
    near = _front_hop(ridelab.build_model(HALF.with_parameters({"front.damping": damping})))
    if abs(near[0].imag) > 0:
        return abs(near[0].imag)
    return -abs(near[0].real - near[1].real) / 2.0


def _front_hop(model: ridelab.LinearModel) -> np.ndarray:
    """The front wheel-hop pair: for a front damping of 4-6 kN s/m, the two eigenvalues of most
    negative real part (the rear hop stays at -27.9 +- 69.1j, the body modes near -2 +- 6j)."""
    lam = np.linalg.eigvals(model.state_space(outputs=()).A)
    return lam[np.argsort(lam.real)[:2]]


def critical_half_car() -> ridelab.LinearModel:
    """The half car with its front suspension damping root-found to the double eigenvalue."""
    c = brentq(_hop_split, 4000.0, 6000.0, xtol=1e-12, rtol=4 * np.finfo(float).eps)
    return ridelab.build_model(HALF.with_parameters({"front.damping": c}))


def direct(model: ridelab.LinearModel, omega: np.ndarray) -> np.ndarray:
    """Every channel per unit road input by the direct solve, written out: ``(p, m, K)``."""
    n, m = model.n_dof, model.n_inputs
    rows = model.channel_matrix
    Dq, Dv, Da = rows[:, :n], rows[:, n : 2 * n], rows[:, 2 * n : 3 * n]
    Er, Erd = rows[:, 3 * n : 3 * n + m], rows[:, 3 * n + m :]
    H = np.empty((omega.size, rows.shape[0], m), dtype=complex)
    for k, w in enumerate(omega):
        s = 1j * w
        Q = np.linalg.solve(model.M * s**2 + model.C * s + model.K, model.Kr + s * model.Cr)
        H[k] = (Dq + s * Dv + s**2 * Da) @ Q + Er + s * Erd
    return np.moveaxis(H, 0, -1)


def relative(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference relative to the largest value of the same channel and input."""
    scale = np.max(np.abs(b), axis=-1, keepdims=True)
    return float(np.max(np.abs(a - b) / np.maximum(scale, 1e-300)))


@pytest.fixture(scope="module")
def critical() -> ridelab.LinearModel:
    return critical_half_car()


def test_the_root_found_half_car_has_a_double_eigenvalue(critical):
    near = _front_hop(critical)
    # a double root found to rounding splits by ~sqrt(eps) of its size
    assert abs(near[0] - near[1]) < 1e-6 * abs(near[0])
    one = np.linalg.eigvals(one_mass().state_space(outputs=()).A)
    assert np.allclose(one, -1.0, atol=1e-7)


@pytest.mark.parametrize("make", [one_mass, critical_half_car], ids=["one-mass", "half-car"])
def test_every_frequency_response_path_equals_the_direct_solve(make):
    model = make()
    reference = direct(model, OMEGA)
    one = ridelab.frequency_response(model, OMEGA).fresp
    assert relative(one, reference) < 1e-9
    batch = ridelab.frequency_response_batch([model, model], OMEGA).fresp
    assert relative(batch[0], reference) < 1e-9
    assert relative(batch[1], reference) < 1e-9
    # the road with its delays, and the harmonic steady state, are sums of the same columns
    speed = 15.0
    delays = ridelab.input_lags(model) / speed
    road = ridelab.road_frequency_response(model, OMEGA, speed).fresp[:, 0, :]
    expected = np.einsum("pmk,km->pk", reference, np.exp(-1j * OMEGA[:, None] * delays))
    assert relative(road, expected) < 1e-9
    w = float(OMEGA[60])
    steady = ridelab.harmonic_steady_state(model, w, 0.01, w * delays)
    phasor = reference[:, :, 60] @ np.exp(-1j * w * delays)
    expected = 0.01 * phasor
    got = steady.amplitude * np.exp(1j * steady.phase)
    assert np.max(np.abs(got - expected)) < 1e-9 * np.max(np.abs(expected))


def test_a_well_damped_batch_member_is_unaffected_by_a_defective_one(critical):
    # the fallback is per variant: the ordinary half car keeps its pole-residue numbers
    ordinary = ridelab.build_model(HALF)
    alone = ridelab.frequency_response(ordinary, OMEGA).fresp
    batch = ridelab.frequency_response_batch([critical, ordinary], OMEGA).fresp
    assert relative(batch[1], alone) < 1e-13
    assert relative(batch[0], direct(critical, OMEGA)) < 1e-9


def ride_reference(model, spectrum, speed: float) -> dict[str, float]:
    """The ride metrics from the direct-solve FRF on ridelab's quadrature grid, written out."""
    outputs = [
        "body.bounce_acceleration",
        "front.suspension_deflection",
        "rear.suspension_deflection",
        "front.tire_force",
        "rear.tire_force",
    ]
    lam = np.linalg.eigvals(model.state_space(outputs=()).A)
    wk = np.roots(ridelab.standards.iso_2631_1.weighting("Wk").analog()[1])
    delays = ridelab.input_lags(model) / speed
    f, weights = quadrature_grid(
        np.concatenate([lam, wk]), spectrum.n_min * speed, spectrum.n_max * speed, np.ptp(delays)
    )
    H = direct(model, 2 * np.pi * f)
    index = [model.channel_labels.index(o) for o in outputs]
    T = np.einsum("pmk,km->pk", H[index], np.exp(-1j * 2 * np.pi * f[:, None] * delays))
    psd = spectrum.psd(f / speed) / speed * np.abs(T) ** 2
    rms = np.sqrt(psd @ weights)
    weighted = np.sqrt((psd[0] * weighting_magnitude("Wk", f) ** 2) @ weights)
    statics = dict(
        zip([e.label for e in model.elements], ridelab.static_forces(model), strict=True)
    )
    return {
        "body_acceleration_rms": rms[0],
        "weighted_acceleration_rms": weighted,
        "front.travel": rms[1],
        "rear.travel": rms[2],
        "front.load": rms[3] / statics["front.tire"],
        "rear.load": rms[4] / statics["rear.tire"],
    }


def test_ride_metrics_of_the_critical_half_car_equal_the_direct_solve(critical):
    spectrum, speed = class_spectrum("C"), 20.0
    expected = ride_reference(critical, spectrum, speed)
    one = ridelab.ride_metrics(critical, spectrum, speed)
    got = {
        "body_acceleration_rms": one.body_acceleration_rms,
        "weighted_acceleration_rms": one.weighted_acceleration_rms,
        "front.travel": one.suspension_travel_rms["front"],
        "rear.travel": one.suspension_travel_rms["rear"],
        "front.load": one.dynamic_tire_load_ratio_rms["front"],
        "rear.load": one.dynamic_tire_load_ratio_rms["rear"],
    }
    for key, value in expected.items():
        assert got[key] == pytest.approx(value, rel=1e-9), key
    c = critical_damping_value(critical)
    batch = ridelab.ride_metrics_batch(HALF, {"front.damping": [c, 2000.0]}, spectrum, speed)
    assert batch.body_acceleration_rms[0, 0] == pytest.approx(
        expected["body_acceleration_rms"], rel=1e-9
    )
    assert batch.weighted_acceleration_rms[0, 0] == pytest.approx(
        expected["weighted_acceleration_rms"], rel=1e-9
    )
    assert batch.suspension_travel_rms[0, 0, 0] == pytest.approx(expected["front.travel"], rel=1e-9)
    assert batch.dynamic_tire_load_ratio_rms[0, 0, 1] == pytest.approx(
        expected["rear.load"], rel=1e-9
    )


def critical_damping_value(model: ridelab.LinearModel) -> float:
    """The front suspension damping of a model built from HALF [N s/m]."""
    element = next(e for e in model.elements if e.label == "front.suspension")
    return element.damping
