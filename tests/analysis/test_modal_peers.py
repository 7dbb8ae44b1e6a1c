"""Modal analysis of every template against python-control, SciPy and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import find, given
from hypothesis import strategies as st
from tests.conftest import TEMPLATE_NAMES, vehicles

from ridelab import build_model, modal_analysis

control = pytest.importorskip("control")


def sorted_poles(values):
    values = np.asarray(values, dtype=complex)
    return values[np.lexsort((values.imag, np.round(values.real, 9)))]


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@given(data=st.data())
def test_eigenvalues_match_control_damp_and_scipy(template, data):
    model = build_model(data.draw(vehicles(template)))
    result = modal_analysis(model)
    ss = model.state_space(outputs=())
    wn, zeta, poles = control.damp(
        control.ss(ss.A, ss.B, np.zeros((1, ss.A.shape[0])), 0), doprint=False
    )
    ours = np.array(
        [m.eigenvalue for m in result.modes]
        + [np.conj(m.eigenvalue) for m in result.modes]
        + [m.eigenvalue for m in result.overdamped]
    )
    scale = np.max(np.abs(poles))
    # match each peer pole to its nearest of ours
    for pole in poles:
        assert np.min(np.abs(ours - pole)) < 1e-9 * scale
    assert len(ours) == len(poles) == 2 * model.n_dof
    # natural frequencies and damping ratios of the complex pairs
    pairs = sorted(zip(wn, zeta, poles, strict=True), key=lambda t: t[0])
    pairs = [(w, z) for w, z, p in pairs if p.imag > 1e-10 * scale]
    for mode, (w, z) in zip(result.modes, pairs, strict=True):
        assert mode.natural_frequency_rad_s == pytest.approx(w, rel=1e-9)
        assert mode.damping_ratio == pytest.approx(z, rel=1e-7, abs=1e-12)
    # SciPy's quadratic eigenvalue route: det(M s^2 + C s + K) through the generalised pencil
    n = model.n_dof
    L = np.block([[np.zeros((n, n)), np.eye(n)], [-model.K, -model.C]])
    R = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), model.M]])
    pencil = scipy.linalg.eigvals(L, R)
    for value in pencil:
        assert np.min(np.abs(ours - value)) < 1e-8 * scale


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_undamped_frequencies_match_scipy_eigvals(template):
    model = build_model(find(vehicles(template), lambda v: True))
    result = modal_analysis(model)
    w2 = np.sort(np.real(scipy.linalg.eigvals(np.linalg.solve(model.M, model.K))))
    np.testing.assert_allclose(
        [m.frequency_rad_s for m in result.undamped], np.sqrt(w2), rtol=1e-10
    )


def test_two_dof_bounce_pitch_closed_form():
    # Undamped bounce-pitch: m J w^4 - [(kf a^2 + kr b^2) m + (kf + kr) J] w^2 + kf kr (a+b)^2 = 0
    # (e.g. Rao, Mechanical Vibrations, Sec. 5.5). The node of each mode is at x = z / theta.
    from ridelab import Body, Corner, Vehicle

    m, J, a, b, kf, kr = 1350.0, 2100.0, 1.05, 1.6, 24e3, 28e3
    car = Vehicle(
        "bounce-pitch",
        Body(mass=m, pitch_inertia=J),
        front=Corner(distance_to_cg=a, spring_rate=kf, damping=0.0),
        rear=Corner(distance_to_cg=b, spring_rate=kr, damping=0.0),
    )
    result = modal_analysis(build_model(car))
    A, B, C = m * J, -((kf * a * a + kr * b * b) * m + (kf + kr) * J), kf * kr * (a + b) ** 2
    w2 = np.sort(np.roots([A, B, C]).real)
    np.testing.assert_allclose(
        [mode.frequency_rad_s for mode in result.undamped], np.sqrt(w2), rtol=1e-12
    )
    for mode, w2_i in zip(result.undamped, w2, strict=True):
        # first row of (K - w^2 M) phi = 0: (kf + kr - m w^2) z + (kr b - kf a) theta = 0
        node = -(kr * b - kf * a) / (kf + kr - m * w2_i)
        assert mode.node == pytest.approx(node, rel=1e-10)


def test_single_dof_damping_ratio_closed_form():
    # A quarter car whose tyre is nearly rigid is a 1-DOF oscillator on the suspension:
    # wn = sqrt(k/m), zeta = c / (2 sqrt(k m)).
    from ridelab import Body, Corner, Vehicle

    m, k, c = 400.0, 25e3, 1800.0
    car = Vehicle(
        "quarter-car",
        Body(mass=m),
        wheel=Corner(spring_rate=k, damping=c, unsprung_mass=1e-3, tire_rate=1e12),
    )
    body = modal_analysis(build_model(car)).modes[0]
    assert body.natural_frequency_rad_s == pytest.approx(np.sqrt(k / m), rel=1e-6)
    assert body.damping_ratio == pytest.approx(c / (2 * np.sqrt(k * m)), rel=1e-6)
