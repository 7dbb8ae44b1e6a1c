"""Symbolic equations of motion: Lagrange against closed forms, the paper and the numeric path."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from sympy.physics.mechanics import dynamicsymbols
from tests.conftest import TEMPLATE_NAMES, vehicles

from ridelab import ModelError, build_model, frequency_response, load_vehicle, modal_analysis
from ridelab.models import load_model, load_structure, lower
from ridelab.symbolic import TIME, derive, lagrange_equations

EXAMPLES = [  # the user-defined models among the examples (others are sweep specs, ...)
    path
    for path in sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))
    if "bodies" in tomllib.loads(path.read_text(encoding="utf-8"))
]
t = TIME


# --- the pure function --------------------------------------------------------------------------


def test_two_mass_chain_closed_form():
    # Two masses in a chain on springs and dampers to the ground (the quarter car's shape):
    # M = diag(m1, m2), K = [[k1 + k2, -k2], [-k2, k2]], C likewise (e.g. Rao, Mechanical
    # Vibrations, 6th ed., Sec. 5.3, Eq. 5.3 without forces).
    m1, m2, k1, k2, c1, c2 = sp.symbols("m1 m2 k1 k2 c1 c2", positive=True)
    x1, x2, r = dynamicsymbols("x1 x2 r")
    T = (m1 * x1.diff(t) ** 2 + m2 * x2.diff(t) ** 2) / 2
    U = (k1 * (x1 - r) ** 2 + k2 * (x2 - x1) ** 2) / 2
    D = (c1 * (x1.diff(t) - r.diff(t)) ** 2 + c2 * (x2.diff(t) - x1.diff(t)) ** 2) / 2
    eq = lagrange_equations(T, U, D, [x1, x2], [r])
    assert eq.M == sp.Matrix([[m1, 0], [0, m2]])
    assert eq.K == sp.Matrix([[k1 + k2, -k2], [-k2, k2]])
    assert eq.C == sp.Matrix([[c1 + c2, -c2], [-c2, c2]])
    assert eq.Kr == sp.Matrix([[k1], [0]]) and eq.Cr == sp.Matrix([[c1], [0]])
    assert eq.static == sp.zeros(2, 1)
    # the printed equation is the residual moved across: lhs - rhs == 0 identically
    for equation in eq.equations:
        lhs = sp.diff(T - U, x1.diff(t)).diff(t) - sp.diff(T - U, x1) + sp.diff(D, x1.diff(t))
        if equation is eq.equations[0]:
            assert sp.simplify(equation.lhs - equation.rhs - lhs) == 0


def test_gravity_appears_as_a_static_force():
    m, k, g = sp.symbols("m k g", positive=True)
    x = dynamicsymbols("x")
    eq = lagrange_equations(m * x.diff(t) ** 2 / 2, k * x**2 / 2 + m * g * x, 0, [x])
    assert eq.static == sp.Matrix([[-m * g]])
    assert eq.K == sp.Matrix([[k]])


def test_rayleigh_dissipation_gives_the_damping_force():
    # without D there is no damping: Lagrange's equations with D are not LagrangesMethod's
    m, k, c = sp.symbols("m k c", positive=True)
    x = dynamicsymbols("x")
    undamped = lagrange_equations(m * x.diff(t) ** 2 / 2, k * x**2 / 2, 0, [x])
    damped = lagrange_equations(m * x.diff(t) ** 2 / 2, k * x**2 / 2, c * x.diff(t) ** 2 / 2, [x])
    assert undamped.C == sp.Matrix([[0]]) and damped.C == sp.Matrix([[c]])


def test_non_quadratic_energy_is_refused():
    m, g, length = sp.symbols("m g l", positive=True)
    theta = dynamicsymbols("theta")
    with pytest.raises(ModelError, match="not linear"):
        lagrange_equations(
            m * length**2 * theta.diff(t) ** 2 / 2, -m * g * length * sp.cos(theta), 0, [theta]
        )


def test_energy_in_an_unknown_function_is_refused():
    m, k = sp.symbols("m k", positive=True)
    x, y = dynamicsymbols("x y")
    with pytest.raises(ModelError, match="neither a coordinate nor an input"):
        lagrange_equations(m * x.diff(t) ** 2 / 2, k * (x - y) ** 2 / 2, 0, [x])


# --- the paper's equations ----------------------------------------------------------------------


def test_bounce_pitch_is_the_corrected_form_of_palli2022_eqs_6_to_8():
    # Palli et al. (2022), Eqs. 6-8 with x -> z, l1 -> a (front), l2 -> b (rear), k1, c1 front,
    # k2, c2 rear, y1, y2 the roads; their U (Eq. 2) has the front point at x - l1 theta, the
    # rear at x + l2 theta, i.e. theta positive nose down, ridelab's convention.
    d = derive(load_vehicle("palli2022-innova"))
    m, J, a, b = sp.symbols("m J_y a b", real=True)
    kf, kr, cf, cr = sp.symbols("k_f k_r c_f c_r", real=True)
    assert d.equations.M == sp.Matrix([[m, 0], [0, J]])
    # Eq. 6 and the first rows of Eq. 8, as printed
    assert d.equations.C.row(0) == sp.Matrix([[cf + cr, b * cr - a * cf]])
    assert d.equations.K.row(0) == sp.Matrix([[kf + kr, b * kr - a * kf]])
    assert d.equations.Kr == sp.Matrix([[kf, kr], [-kf * a, kr * b]])
    assert d.equations.Cr == sp.Matrix([[cf, cr], [-cf * a, cr * b]])
    # Eq. 8 prints the pitch-pitch terms as l1^2 k1 - l2^2 k2 and l2^2 c2 - l1^2 c1 (and
    # Eq. 7 as l2 c2 + l2 c1): Lagrange's method gives sums of squares, as U and D require
    assert d.equations.K[1, 1] == a**2 * kf + b**2 * kr
    assert d.equations.C[1, 1] == a**2 * cf + b**2 * cr
    printed_k = a**2 * kf - b**2 * kr
    values = d.values
    assert float(printed_k.subs(values)) < 0 < float(d.equations.K[1, 1].subs(values))


def test_energies_of_the_bounce_pitch_model_are_the_papers_eqs_1_to_3():
    d = derive(load_vehicle("palli2022-innova"))
    z, theta, rf, rr = dynamicsymbols("z theta r_f r_r", real=True)
    m, J, a, b, kf, kr, cf, cr = sp.symbols("m J_y a b k_f k_r c_f c_r", real=True)
    T = m * z.diff(t) ** 2 / 2 + J * theta.diff(t) ** 2 / 2
    U = kf * (rf - z + a * theta) ** 2 / 2 + kr * (rr - z - b * theta) ** 2 / 2
    D = cf * (rf - z + a * theta).diff(t) ** 2 / 2 + cr * (rr - z - b * theta).diff(t) ** 2 / 2
    for mine, theirs in ((d.T, T), (d.U, U), (d.D, D)):
        assert sp.expand(mine - theirs) == 0


# --- symbolic against numeric -------------------------------------------------------------------


def _assert_same_matrices(numeric: dict, model) -> None:
    for key in ("M", "C", "K", "Kr", "Cr"):
        reference = getattr(model, key)
        scale = max(float(np.max(np.abs(reference))), 1.0)
        np.testing.assert_allclose(numeric[key], reference, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@settings(max_examples=15)
@given(data=st.data())
def test_symbolic_matrices_equal_the_numeric_assembly(template, data):
    vehicle = data.draw(vehicles(template))
    _assert_same_matrices(derive(vehicle).numeric(), build_model(vehicle))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
@settings(max_examples=10)
@given(scales=st.lists(st.floats(0.5, 2.0), min_size=40, max_size=40))
def test_symbolic_matrices_equal_the_numeric_assembly_on_the_examples(path, scales):
    structure = load_structure(path)
    values = {
        name: value * scale
        for (name, value), scale in zip(structure.parameters().items(), scales, strict=False)
    }
    variant = structure.with_parameters(values)
    _assert_same_matrices(derive(variant).numeric(), lower(variant))


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
@settings(max_examples=10)
@given(data=st.data())
def test_characteristic_polynomial_and_roots_match_the_eigenvalues(template, data):
    # two independent computations: the determinant interpolated on a circle (its
    # coefficients, and numpy.roots of them refined by Newton on the determinant) and the
    # eigenvalues of the state matrix (LAPACK)
    vehicle = data.draw(vehicles(template))
    d = derive(vehicle)
    eigenvalues = modal_analysis(build_model(vehicle)).eigenvalues
    coefficients = np.array(
        [float(c) for c in d.characteristic_polynomial(symbolic=False).all_coeffs()]
    )
    expected = np.real(np.poly(eigenvalues)) * np.linalg.det(build_model(vehicle).M)
    # a stable polynomial has positive coefficients: no cancellation, each to its own scale
    np.testing.assert_allclose(coefficients, expected, rtol=1e-9)
    roots = d.roots()
    assert roots.shape == eigenvalues.shape
    for value in eigenvalues:
        # a cluster of k roots (identical wheels) is ill-conditioned in any polynomial, to
        # about eps^(1/k), but the cluster's mean is not: compare the means
        cluster = eigenvalues[np.abs(eigenvalues - value) <= 1e-3 * abs(value)]
        nearest = roots[np.argsort(np.abs(roots - value))[: cluster.size]]
        assert abs(nearest.mean() - cluster.mean()) <= 1e-8 * abs(value)


def test_symbolic_polynomial_has_degree_2n_and_leading_det_m():
    d = derive(load_vehicle("ctms-bus"))
    poly = d.characteristic_polynomial()
    m_s, m_u, k_s, k_t = sp.symbols("m_s m_u k_s k_t", real=True)
    assert poly.degree() == 4
    assert poly.LC() == m_s * m_u
    assert poly.TC() == k_s * k_t  # det K


@pytest.mark.parametrize("preset", ["ctms-bus", "palli2022-innova"])
def test_symbolic_transfer_functions_equal_the_numeric_frequency_response(preset):
    model = build_model(load_vehicle(preset))
    d = derive(load_vehicle(preset))
    H = d.transfer_functions()
    s = sp.Symbol("s")
    omega = np.array([0.5, 3.0, 20.0, 80.0])
    response = frequency_response(model, omega, outputs=list(model.coordinates))
    for i in range(model.n_dof):
        for j in range(model.n_inputs):
            f = sp.lambdify([s], H[i, j].subs(d.values))
            np.testing.assert_allclose(f(1j * omega), response.fresp[i, j], rtol=1e-10)


def test_derivations_are_cached_by_structure():
    vehicle = load_vehicle("rao-car")
    softer = vehicle.with_parameters({"front.spring_rate": 12000.0})
    first, second = derive(vehicle), derive(softer)
    assert first.equations is second.equations
    assert first.values != second.values


@pytest.mark.filterwarnings("ignore::hypothesis.errors.NonInteractiveExampleWarning")
def test_transfer_functions_of_large_models_are_refused():
    with pytest.raises(ModelError, match="up to 2 coordinates"):
        derive(vehicles("half-car").example()).transfer_functions()


# --- user-defined models ------------------------------------------------------------------------


def test_quarter_car_by_hand_equals_the_template():
    template = build_model(load_vehicle("ctms-bus"))
    by_hand = load_model(Path(__file__).resolve().parents[2] / "examples/quarter-car-by-hand.toml")
    for key in ("M", "C", "K", "Kr", "Cr"):
        np.testing.assert_array_equal(getattr(by_hand, key), getattr(template, key))
    a, b = modal_analysis(template), modal_analysis(by_hand)
    np.testing.assert_allclose(b.eigenvalues, a.eigenvalues, rtol=1e-14)
    assert [m.label for m in b.modes] == [m.label for m in a.modes]
    omega = np.geomspace(0.5, 300.0, 50)
    channels = ["body.bounce_acceleration", "wheel.suspension_deflection", "wheel.tire_force"]
    np.testing.assert_allclose(
        frequency_response(by_hand, omega, outputs=channels).fresp,
        frequency_response(template, omega, outputs=channels).fresp,
        rtol=1e-12,
    )
