"""The consistency checks behind the reproduction's reasons, on cases that can fail."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from tests.conftest import positive, vehicles

from ridelab import build_model, load_vehicle, modal_analysis
from ridelab.report import (
    check_frequency_pair,
    check_inverse_eigenvalue_sum,
    coupling_coefficient,
    mass_inertia_for_frequencies,
    mode_ratio_inertia_ratio,
)


def palli_matrices():
    model = build_model(load_vehicle("palli2022-innova"))
    return np.asarray(model.K), np.asarray(model.C)


def undamped(K, m, J):
    return np.sqrt(scipy.linalg.eigh(K, np.diag([m, J]), eigvals_only=True))


def test_paper_pairs_violate_the_coupling_bound():
    K, _ = palli_matrices()
    # kappa from the stiffnesses and lever arms alone: k12 / sqrt(k11 k22)
    k1, k2, l1, l2 = 13498.7, 25793.7, 2.0, 2.75
    k11, k12, k22 = k1 + k2, k2 * l2 - k1 * l1, k1 * l1**2 + k2 * l2**2
    assert coupling_coefficient(K) == pytest.approx(k12 / np.sqrt(k11 * k22), rel=1e-12)
    for pair in ((4.0299, 5.4298), (4.2099, 5.4298)):
        check = check_frequency_pair(K, *pair)
        assert not check.attainable
        assert check.ratio < check.bound
        assert mass_inertia_for_frequencies(K, *pair) == ()


def test_a_consistent_pair_passes_and_its_mass_and_inertia_are_recovered():
    K, _ = palli_matrices()
    m, J = 1800.0, 2900.0  # synthetic: any vehicle with Table 2's springs
    w1, w2 = undamped(K, m, J)
    check = check_frequency_pair(K, w1, w2)
    assert check.attainable and check.ratio >= check.bound
    solutions = mass_inertia_for_frequencies(K, w1, w2)
    assert any(np.allclose(s, (m, J), rtol=1e-9) for s in solutions)
    for mass, inertia in solutions:  # both give the pair back
        assert undamped(K, mass, inertia) == pytest.approx([w1, w2], rel=1e-9)


@given(mass=positive(100.0, 1e4), inertia=positive(100.0, 2e4))
def test_every_mass_and_inertia_obeys_the_bound(mass, inertia):
    K, _ = palli_matrices()
    check = check_frequency_pair(K, *undamped(K, mass, inertia))
    assert check.attainable


def test_the_bound_is_reached_when_the_uncoupled_frequencies_are_equal():
    K, _ = palli_matrices()
    m = 2000.0
    J = m * K[1, 1] / K[0, 0]  # k11 / m = k22 / J
    check = check_frequency_pair(K, *undamped(K, m, J))
    assert check.ratio == pytest.approx(check.bound, rel=1e-9)


@given(vehicles("bounce-pitch"))
def test_inverse_eigenvalue_sum_is_independent_of_the_mass(vehicle):
    model = build_model(vehicle)
    modes = modal_analysis(model)
    if len(modes.modes) != 2:  # an overdamped vehicle has real eigenvalues
        return
    values = [mode.eigenvalue for mode in modes.modes]
    check = check_inverse_eigenvalue_sum(model.K, model.C, values, [[1e-9, 1e-9]] * 2)
    assert check.model == pytest.approx(check.printed, rel=1e-8)
    assert check.consistent


def test_the_papers_eigenvalues_fail_the_invariant():
    K, C = palli_matrices()
    printed = [complex(-1.4145, 3.516), complex(-6.7998, 7.366)]
    check = check_inverse_eigenvalue_sum(K, C, printed, [[0.5e-4, 0.5e-3]] * 2)
    assert not check.consistent
    assert check.model > check.high  # tr(K^-1 C) is outside the rounding range


@given(vehicles("bounce-pitch"))
def test_mode_ratios_give_the_vehicles_inertia_ratio(vehicle):
    modes = modal_analysis(build_model(vehicle))
    K = build_model(vehicle).K
    J_over_m = vehicle.body.pitch_inertia / vehicle.body.mass
    for mode in modes.undamped:
        # an uncoupled vehicle's pure pitch mode (k11 r + k12 = 0) fixes no J/m
        if mode.node is not None and abs(K[0, 0] * mode.node + K[0, 1]) > 1e-6 * K[0, 0]:
            assert mode_ratio_inertia_ratio(K, mode.node) == pytest.approx(J_over_m, rel=1e-6)
    nodes = [mode.node for mode in modes.undamped]
    if None not in nodes:  # M-orthogonality
        assert nodes[0] * nodes[1] == pytest.approx(-J_over_m, rel=1e-6)


def test_the_papers_mode_ratios_need_different_inertia_ratios():
    K, _ = palli_matrices()
    needs = [mode_ratio_inertia_ratio(K, r) for r in (-2.0963, 0.5963)]
    assert abs(needs[0] - needs[1]) > 0.5 * min(needs)


@pytest.mark.parametrize("bad", [np.eye(3), [[1.0, 2.0], [3.0, 1.0]], [[-1.0, 0.0], [0.0, 1.0]]])
def test_bad_stiffness_matrices_are_refused(bad):
    from ridelab import ParameterError

    with pytest.raises(ParameterError):
        coupling_coefficient(bad)


def test_frequency_must_be_positive():
    from ridelab import ParameterError

    K, _ = palli_matrices()
    with pytest.raises(ParameterError):
        check_frequency_pair(K, 0.0, 3.0)
