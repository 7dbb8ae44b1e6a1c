"""The linear core: assembly by Lagrange's method and the state-space form."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab import Element, Inertia, ModelError, assemble
from ridelab.models import make_channel


def two_mass_chain(k1=1000.0, c1=20.0, k2=5000.0, c2=3.0, m1=2.0, m2=0.5):
    """Mass m1 on spring-damper (k1, c1) to mass m2, which sits on (k2, c2) to the road."""
    top = Element("top", "suspension", k1, c1, np.array([-1.0, 1.0]), np.array([0.0]))
    bottom = Element("bottom", "tire", k2, c2, np.array([0.0, -1.0]), np.array([1.0]))
    inertias = [Inertia("m1", m1, np.array([1.0, 0.0])), Inertia("m2", m2, np.array([0.0, 1.0]))]
    return assemble(["z1", "z2"], ["m", "m"], ["road"], inertias, [top, bottom])


def test_assembly_matches_hand_derived_lagrange_equations():
    # T = (m1 z1'^2 + m2 z2'^2)/2, U = k1 (z2 - z1)^2/2 + k2 (r - z2)^2/2, D likewise:
    # m1 z1'' + c1 (z1' - z2') + k1 (z1 - z2) = 0
    # m2 z2'' - c1 (z1' - z2') - k1 (z1 - z2) + c2 z2' + k2 z2 = k2 r + c2 r'
    k1, c1, k2, c2, m1, m2 = 1000.0, 20.0, 5000.0, 3.0, 2.0, 0.5
    model = two_mass_chain(k1, c1, k2, c2, m1, m2)
    np.testing.assert_array_equal(model.M, np.diag([m1, m2]))
    np.testing.assert_array_equal(model.K, [[k1, -k1], [-k1, k1 + k2]])
    np.testing.assert_array_equal(model.C, [[c1, -c1], [-c1, c1 + c2]])
    np.testing.assert_array_equal(model.Kr, [[0.0], [k2]])
    np.testing.assert_array_equal(model.Cr, [[0.0], [c2]])


def test_mass_matrix_of_an_offset_inertia_is_coupled():
    # a point mass m at x = d on a body with coordinates (z, theta): v = z' - d theta'
    d, m = 0.7, 3.0
    model = assemble(
        ["z", "theta"],
        ["m", "rad"],
        [],
        [
            Inertia("m", m, np.array([1.0, -d])),
            Inertia("J", 1.0, np.array([0.0, 1.0])),
        ],
        [Element("s", "spring", 10.0, 0.0, np.array([1.0, 0.0]), np.zeros(0))],
    )
    np.testing.assert_allclose(model.M, [[m, -m * d], [-m * d, m * d * d + 1.0]])


def test_state_space_reproduces_the_second_order_equations():
    model = two_mass_chain()
    rng = np.random.default_rng(1)
    q, qd, r, rd = rng.normal(size=2), rng.normal(size=2), rng.normal(size=1), rng.normal(size=1)
    ss = model.state_space()
    xdot = ss.A @ np.concatenate([q, qd]) + ss.B @ np.concatenate([r, rd])
    qdd = np.linalg.solve(model.M, model.Kr @ r + model.Cr @ rd - model.K @ q - model.C @ qd)
    np.testing.assert_allclose(xdot, np.concatenate([qd, qdd]), rtol=1e-13)
    assert ss.states == ("z1", "z2", "z1_velocity", "z2_velocity")
    assert ss.inputs == ("road", "road_rate")


def test_acceleration_channel_is_algebraic_in_states_and_inputs():
    model = two_mass_chain()
    channel = make_channel("z2_acc", "m/s^2", 2, 1, acceleration=[0.0, 1.0])
    ss = model.with_channels([channel]).state_space(["z2_acc"])
    rng = np.random.default_rng(2)
    x, u = rng.normal(size=4), rng.normal(size=2)
    xdot = ss.A @ x + ss.B @ u
    np.testing.assert_allclose(ss.C @ x + ss.D @ u, xdot[3:4], rtol=1e-13)


def test_exports_to_scipy_and_control_keep_matrices():
    control = pytest.importorskip("control")
    ss = two_mass_chain().state_space(outputs=())
    np.testing.assert_array_equal(ss.to_scipy().A, ss.A)
    sys = ss.to_control()
    assert isinstance(sys, control.StateSpace)
    np.testing.assert_array_equal(sys.A, ss.A)
    assert sys.input_labels == ["road", "road_rate"]


def test_arrays_are_read_only():
    model = two_mass_chain()
    with pytest.raises(ValueError):
        model.K[0, 0] = 1.0


def test_a_coordinate_without_inertia_is_rejected():
    spring = Element("s", "spring", 1.0, 0.0, np.array([1.0, 0.0]), np.zeros(0))
    with pytest.raises(ModelError, match="not positive definite"):
        assemble(["a", "b"], ["m", "m"], [], [Inertia("m", 1.0, np.array([1.0, 0.0]))], [spring])


def test_negative_element_and_wrong_shapes_are_rejected():
    with pytest.raises(ModelError, match="stiffness"):
        Element("s", "spring", -1.0, 0.0, np.array([1.0]), np.zeros(0))
    with pytest.raises(ModelError, match="shape"):
        assemble(
            ["a"],
            ["m"],
            [],
            [Inertia("m", 1.0, np.array([1.0, 0.0]))],
            [],
        )


def test_unknown_channel_suggests_the_closest():
    model = two_mass_chain().with_channels(
        [make_channel("front.tire_force", "N", 2, 1, displacement=[0.0, 1.0])]
    )
    with pytest.raises(ModelError, match=r"did you mean 'front\.tire_force'"):
        model.channel("front.tyre_force")


def test_control_export_of_a_template_keeps_dotted_labels_readable():
    pytest.importorskip("control")
    from ridelab import build_model, load_vehicle

    ss = build_model(load_vehicle("ctms-bus")).state_space(["body.bounce_acceleration"])
    sys = ss.to_control()
    assert sys.output_labels == ["body/bounce_acceleration"]
    assert sys.input_labels == ["wheel/road", "wheel/road_rate"]


def test_channel_matrix_holds_every_channel_row_in_order():
    base = two_mass_chain()
    extra = make_channel("spread", "m", 2, 1, displacement=[1.0, -1.0], road_rate=[0.5])
    model = base.with_channels([extra])
    assert model.channel_labels == (*base.channel_labels, "spread")
    assert model.channel_matrix.shape == (len(model.channels), 3 * 2 + 2 * 1)
    for row, channel in zip(model.channel_matrix, model.channels, strict=True):
        np.testing.assert_array_equal(
            row,
            np.concatenate(
                [
                    channel.displacement,
                    channel.velocity,
                    channel.acceleration,
                    channel.road,
                    channel.road_rate,
                ]
            ),
        )
    np.testing.assert_array_equal(model.channel_matrix[-1], [1, -1, 0, 0, 0, 0, 0, 0.5])
    with pytest.raises(ValueError):
        model.channel_matrix[0, 0] = 1.0
