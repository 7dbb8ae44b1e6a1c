"""Modal analysis against published worked examples (printed answers, cited)."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab import Body, Corner, Vehicle, build_model, load_vehicle, modal_analysis

FT = 0.3048


def modes_of(name_or_vehicle):
    vehicle = load_vehicle(name_or_vehicle) if isinstance(name_or_vehicle, str) else name_or_vehicle
    return modal_analysis(build_model(vehicle))


def test_rao_automobile_frequencies_and_nodes():
    # S. S. Rao, Mechanical Vibrations, 5th ed. (Prentice Hall, 2011), Sec. 5.5, worked example
    # "Frequencies and Modes of an Automobile": omega_1 = 5.8593 rad/s, omega_2 = 9.4341 rad/s;
    # amplitude ratios -2.6461 m and 0.3061 m, i.e. nodes 2.6461 m behind and 0.3061 m ahead
    # of the C.G. (the data quoted verbatim in a tutorial sheet copying the example).
    result = modes_of("rao-car")
    bounce, pitch = result.undamped
    assert (bounce.label, pitch.label) == ("bounce", "pitch")
    assert bounce.frequency_rad_s == pytest.approx(5.8593, abs=5e-5)
    assert pitch.frequency_rad_s == pytest.approx(9.4341, abs=5e-5)
    assert bounce.node == pytest.approx(-2.6461, abs=5e-5)
    assert pitch.node == pytest.approx(+0.3061, abs=5e-5)
    assert result.proportional_damping  # no damping at all
    assert not result.stable  # undamped: marginally stable only


def test_thomson_example_5_3_2_frequencies_and_amplitude_ratio():
    # W. T. Thomson, Theory of Vibration with Applications, Example 5.3-2, pp. 140-141:
    # omega_1 = 6.90 rad/s (1.10 cps), omega_2 = 9.06 rad/s (1.44 cps); (x/theta)_1 = -14.6 ft/rad.
    # The printed 9.06 is a rounding slip (the data give 9.0515; 1.44 cps agrees), so the
    # second frequency is checked to the book's 1.44 cps.
    result = modes_of("thomson-car")
    bounce, pitch = result.undamped
    assert bounce.frequency_rad_s == pytest.approx(6.90, abs=0.005)
    assert bounce.frequency_hz == pytest.approx(1.10, abs=0.005)
    assert pitch.frequency_hz == pytest.approx(1.44, abs=0.005)
    assert pitch.frequency_rad_s == pytest.approx(9.06, abs=0.01)
    # x/theta in the book's convention equals our node position (spring 1 at the front)
    assert bounce.node / FT == pytest.approx(-14.6, abs=0.05)


def test_edwards_penney_two_axle_car():
    # C. H. Edwards, D. E. Penney, Differential Equations and Linear Algebra, 2nd ed.,
    # Sec. 7.4, Problem 24 (as worked in the University of Utah Math 2250 FAQ
    # "faq-7.4-24"): m = 100 slug, I = 1000 slug ft^2, k1 = k2 = 2000 lb/ft at 6 ft and
    # 4 ft from the C.G.; "the frequencies are 6.13, 10.31, approximately".
    slug, lbf_ft = 14.593902937206364, 4.4482216152605 / FT
    car = Vehicle(
        "bounce-pitch",
        Body(mass=100 * slug, pitch_inertia=1000 * slug * FT**2),
        front=Corner(distance_to_cg=6 * FT, spring_rate=2000 * lbf_ft, damping=0.0),
        rear=Corner(distance_to_cg=4 * FT, spring_rate=2000 * lbf_ft, damping=0.0),
    )
    low, high = modes_of(car).undamped
    assert low.frequency_rad_s == pytest.approx(6.13, abs=0.005)
    assert high.frequency_rad_s == pytest.approx(10.31, abs=0.01)


def test_ctms_quarter_bus_poles_and_damping():
    # Control Tutorials for MATLAB and Simulink (Univ. of Michigan), Suspension:
    # Root Locus Controller Design: roots(denp) = -23.9758 +/- 35.1869i, -0.1098 +/- 5.2504i,
    # for the System Modeling page's M1 = 2500 kg, M2 = 320 kg, K1 = 80000 N/m,
    # K2 = 500000 N/m, b1 = 350 N s/m, b2 = 15020 N s/m.
    result = modes_of("ctms-bus")
    body, wheel = result.modes
    assert body.label == "bounce" and wheel.label == "wheel hop"
    assert body.eigenvalue.real == pytest.approx(-0.1098, abs=5e-5)
    assert body.eigenvalue.imag == pytest.approx(5.2504, abs=5e-5)
    assert wheel.eigenvalue.real == pytest.approx(-23.9758, abs=5e-5)
    assert wheel.eigenvalue.imag == pytest.approx(35.1869, abs=5e-5)
    # damping ratio and natural frequency follow from the printed poles
    printed = complex(-0.1098, 5.2504)
    assert body.damping_ratio == pytest.approx(-printed.real / abs(printed), rel=1e-3)
    assert body.natural_frequency_rad_s == pytest.approx(abs(printed), rel=1e-4)
    assert result.stable and not result.proportional_damping


def test_barton_fieldhouse_quarter_car():
    # D. C. Barton, J. D. Fieldhouse, Automotive Chassis Engineering, Springer (2018),
    # Sec. 3.13, p. 209: omega_1 = 7.87 rad/s (1.25 Hz), omega_2 = 68.73 rad/s (10.9 Hz),
    # A1/A2 = 0.104 (unsprung over sprung amplitude) in mode 1. The book's frequency
    # equation has 4786 for the exact 4782.95, so its roots are off in the 4th digit.
    result = modes_of("barton2018-quarter")
    body, wheel = result.undamped
    assert body.frequency_rad_s == pytest.approx(7.87, rel=2e-3)
    assert wheel.frequency_rad_s == pytest.approx(68.73, rel=2e-3)
    assert body.frequency_hz == pytest.approx(1.25, abs=0.005)
    assert wheel.frequency_hz == pytest.approx(10.9, abs=0.05)
    shape = dict(zip(result.coordinates, body.shape, strict=True))
    assert shape["wheel.hop"] / shape["body.bounce"] == pytest.approx(0.104, abs=5e-4)


def test_palli_preset_is_the_least_squares_fit_to_the_papers_eigenvalues():
    # Palli et al. (2022), Eqs. 9-10: -1.4145 +/- 3.516j and -6.7998 +/- 7.366j. The paper
    # gives no mass or inertia; the preset's m and J are the least-squares fit of the real
    # and imaginary parts (relative to |lambda|). No (m, J) reproduces both pairs exactly:
    # the fit leaves about 1 % of |lambda|.
    printed = np.array([complex(-1.4145, 3.516), complex(-6.7998, 7.366)])
    vehicle = load_vehicle("palli2022-innova")

    def residual(mass, inertia):
        car = vehicle.with_parameters({"body.mass": mass, "body.pitch_inertia": inertia})
        values = np.array([mode.eigenvalue for mode in modes_of(car).modes])
        r = (values - printed) / np.abs(printed)
        return float(np.sum(r.real**2 + r.imag**2))

    m, J = vehicle.body.mass, vehicle.body.pitch_inertia
    best = residual(m, J)
    assert np.sqrt(best / 2) < 0.011
    for dm, dJ in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1)):
        assert best <= residual(m * (1 + 2e-3 * dm), J * (1 + 2e-3 * dJ))
    assert [mode.label for mode in modes_of(vehicle).modes] == ["bounce", "pitch"]
