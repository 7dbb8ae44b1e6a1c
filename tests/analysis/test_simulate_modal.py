"""The modal (block-diagonal) recurrence of the time simulation, and its dense fallback."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
from hypothesis import find
from tests.conftest import TEMPLATE_NAMES, vehicles

from ridelab import (
    Element,
    Inertia,
    RoadInput,
    assemble,
    build_model,
    displacement_input_form,
    load_vehicle,
    parse_road,
    simulate,
    time_grid,
    wheel_inputs,
)
from ridelab.analysis._discrete import (
    MODAL_CONDITION_LIMIT,
    discretize_foh,
    recurrence_form,
)
from ridelab.analysis._simulate import _step
from ridelab.models import make_channel


def relative_error(a, b):
    """Largest over channels of max |a - b| / max |b|."""
    scale = np.maximum(np.max(np.abs(b), axis=-1, keepdims=True), 1e-300)
    return float(np.max(np.abs(a - b) / scale))


def forms(model, dt):
    system = displacement_input_form(model)
    discrete = discretize_foh(system.A, system.B, dt)
    eigenvalues, eigenvectors = np.linalg.eig(system.A)
    chosen = recurrence_form(discrete, eigenvalues, eigenvectors)
    dense = recurrence_form(discrete, eigenvalues, eigenvectors, modal=False)
    return system, discrete, chosen, dense


def asymmetric(v):
    if v.template == "quarter-car":
        return v.body.mass > 400 and v.wheel.tire_damping > 0
    return v.front.distance_to_cg > v.rear.distance_to_cg + 0.2 and (
        v.front.spring_rate < v.rear.spring_rate
    )


def models():
    for template in TEMPLATE_NAMES:
        yield template, build_model(find(vehicles(template), asymmetric))
    # the simplest vehicle hypothesis finds is symmetric: front and rear modes coincide, a
    # repeated (but not defective) eigenvalue whose eigenvectors still span its plane
    yield "symmetric full car", build_model(find(vehicles("full-car"), lambda v: True))
    for name in ("ctms-bus", "rao-car", "palli2022-innova"):
        yield name, build_model(load_vehicle(name))


@pytest.mark.parametrize(("name", "model"), list(models()), ids=lambda v: getattr(v, "name", v))
def test_modal_and_dense_recurrences_agree(name, model):
    # 20 s of a class D road from a displaced start: both forms step the same discretisation,
    # so they differ only by the rounding of the modal transformation
    dt = 1e-3
    t = time_grid(20.0, dt)
    road = wheel_inputs(model, parse_road("iso8608:class=D,seed=5"), 15.0, t)
    system, _, modal, dense = forms(model, dt)
    assert modal.modal and modal.condition < 1e3, name
    assert not dense.modal
    x0 = np.concatenate([np.linspace(0.01, -0.005, model.n_dof), -system.G @ road.elevation[:, 0]])
    rate = road.rate if np.any(system.Ey) else None
    y_modal = _step(system, modal, x0, road.elevation, rate)
    y_dense = _step(system, dense, x0, road.elevation, rate)
    assert relative_error(y_modal, y_dense) < 1e-12


@pytest.mark.parametrize("template", TEMPLATE_NAMES)
def test_modal_blocks_are_a_similarity_of_the_transition_matrix(template):
    model = build_model(find(vehicles(template), asymmetric))
    system, discrete, modal, _ = forms(model, 1e-3)
    n = system.n_states
    L = np.zeros((n, n))
    for i, block in enumerate(modal.pairs):
        L[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = block.reshape(2, 2)
    P = len(modal.pairs)
    L[np.arange(2 * P, n), np.arange(2 * P, n)] = modal.reals
    np.testing.assert_allclose(modal.T @ L @ np.linalg.inv(modal.T), discrete.Phi, atol=1e-14)
    # each block's eigenvalues are exp(lambda dt) of the continuous modes
    expected = np.exp(np.linalg.eigvals(system.A) * 1e-3)
    found = np.linalg.eigvals(L)
    assert np.max(np.min(np.abs(found[:, None] - expected[None, :]), axis=1)) < 1e-14
    assert np.max(np.min(np.abs(expected[:, None] - found[None, :]), axis=1)) < 1e-14


def single_dof(zeta, mass=300.0, stiffness=2.0e4):
    """A mass on a spring and damper to the road, damping ratio ``zeta``."""
    damping = 2.0 * zeta * np.sqrt(stiffness * mass)
    spring = Element("mount", "suspension", stiffness, damping, np.array([-1.0]), np.array([1.0]))
    channels = [
        make_channel("mass.bounce", "m", 1, 1, displacement=[1.0]),
        make_channel("mass.bounce_velocity", "m/s", 1, 1, velocity=[1.0]),
    ]
    model = assemble(
        ["mass.bounce"], ["m"], ["road"], [Inertia("mass", mass, np.array([1.0]))], [spring],
        channels, input_positions=[(0.0, 0.0)],
    )  # fmt: skip
    return model, np.sqrt(stiffness / mass)


def test_critical_damping_falls_back_to_the_dense_recurrence():
    # zeta = 1: a double, defective eigenvalue -w; the eigenvectors are (nearly) parallel
    model, w = single_dof(1.0)
    _, _, chosen, _ = forms(model, 1e-3)
    assert not chosen.modal
    assert not chosen.condition <= MODAL_CONDITION_LIMIT
    # free response, closed form: z = (z0 + (v0 + w z0) t) exp(-w t)
    t = time_grid(3.0, 1e-3)
    z0, v0 = 0.01, -0.3
    result = simulate(model, t, q0=[z0], qdot0=[v0])
    exact = (z0 + (v0 + w * z0) * t) * np.exp(-w * t)
    np.testing.assert_allclose(result["mass.bounce"], exact, rtol=0, atol=1e-14)
    # under a road input it still equals lsim
    road = wheel_inputs(model, parse_road("iso8608:class=D,seed=2"), 15.0, t)
    system = displacement_input_form(model)
    x0 = np.concatenate([[z0], [v0] - system.G @ road.elevation[:, 0]])
    _, y, _ = scipy.signal.lsim(
        (system.A, system.B, system.Cy, system.Dy), road.elevation.T, t, X0=x0, interp=True
    )
    result = simulate(model, t, road, q0=[z0], qdot0=[v0])
    assert relative_error(result.outputs, y.T + system.Ey @ road.rate) < 1e-9


def test_overdamped_modes_step_as_real_blocks():
    # zeta = 3: two real eigenvalues s1, s2, so the modal form has 1 x 1 blocks only;
    # free response z = (s2 z0 - v0) / (s2 - s1) exp(s1 t) + (v0 - s1 z0) / (s2 - s1) exp(s2 t)
    zeta = 3.0
    model, w = single_dof(zeta)
    _, _, chosen, _ = forms(model, 1e-3)
    assert chosen.modal and chosen.pairs.shape == (0, 4) and chosen.reals.shape == (2,)
    s1, s2 = -w * (zeta - np.sqrt(zeta**2 - 1)), -w * (zeta + np.sqrt(zeta**2 - 1))
    t = time_grid(3.0, 1e-3)
    z0, v0 = 0.01, 0.2
    result = simulate(model, t, q0=[z0], qdot0=[v0])
    exact = ((s2 * z0 - v0) * np.exp(s1 * t) + (v0 - s1 * z0) * np.exp(s2 * t)) / (s2 - s1)
    np.testing.assert_allclose(result["mass.bounce"], exact, rtol=0, atol=1e-13 * z0)


def test_blocks_join_seamlessly():
    # more steps than one block, and a last block of one step
    from ridelab.analysis._simulate import _BLOCK

    model = build_model(load_vehicle("ctms-bus"))
    t = time_grid(2 * _BLOCK * 1e-3, 1e-3)
    assert t.size == 2 * _BLOCK + 1
    road = wheel_inputs(model, parse_road("iso8608:class=C,seed=4"), 20.0, t)
    result = simulate(model, t, road)
    assert result.outputs.shape == (len(result.output_labels), t.size)
    assert not result.outputs.flags.writeable
    n = _BLOCK + 2
    head = simulate(
        model, t[:n], RoadInput(t[:n], road.elevation[:, :n], road.rate[:, :n], road.inputs)
    )
    assert relative_error(head.outputs, result.outputs[:, :n]) < 1e-12


@pytest.mark.parametrize("name", ["ctms-bus", "palli2022-innova"])
def test_the_helper_thread_gives_the_one_thread_result_bit_for_bit(name):
    # the helper thread computes the outputs of blocks the recurrence has finished: a block
    # handed out too early, twice or never shows as a difference in some of many runs (a
    # wrong hand-over at the end of the recurrence showed in 12 of 200 runs of this test)
    from ridelab.analysis._simulate import _BLOCK

    model = build_model(load_vehicle(name))
    q0 = np.full(model.n_dof, 0.01)
    for blocks in (2, 3, 5, 12):
        t = time_grid(blocks * _BLOCK * 1e-3, 1e-3)
        road = wheel_inputs(model, parse_road("iso8608:class=C,seed=4"), 20.0, t)
        one = simulate(model, t, road, q0=q0, threads=1)
        for _ in range(60):
            assert np.array_equal(simulate(model, t, road, q0=q0, threads=2).outputs, one.outputs)
    # the default takes the helper thread for records this long
    assert np.array_equal(simulate(model, t, road, q0=q0).outputs, one.outputs)


def test_a_block_taken_by_the_helper_is_computed_even_if_the_call_ends_first():
    # the helper has taken block 0 and waits for it; the recurrence finishes every block, this
    # thread takes the others from the back and the call stops, all before the helper wakes
    # (the condition's lock is held throughout): the helper must still compute block 0
    import threading
    import time

    from ridelab.analysis._simulate import _Blocks

    blocks, done = _Blocks(3), []
    helper = threading.Thread(target=blocks.drain_front, args=(done.append,))
    helper.start()
    while blocks._front == 0:
        time.sleep(1e-4)
    with blocks._condition:
        for b in range(3):
            blocks.finished(b)
        while (b := blocks.take_back()) is not None:
            done.append(b)
        blocks.stop()
    helper.join(timeout=10)
    assert not helper.is_alive()
    assert sorted(done) == [0, 1, 2]


def test_a_failing_recurrence_stops_the_helper_thread(monkeypatch):
    from ridelab.analysis import _simulate
    from ridelab.analysis._simulate import _BLOCK

    model = build_model(load_vehicle("ctms-bus"))
    t = time_grid(8 * _BLOCK * 1e-3, 1e-3)
    road = wheel_inputs(model, parse_road("iso8608:class=C,seed=4"), 20.0, t)
    expected = simulate(model, t, road, threads=1)
    real, calls = _simulate.modal_recurrence, []

    def failing(*args):
        calls.append(1)
        if len(calls) == 3:
            raise FloatingPointError("injected")
        real(*args)

    monkeypatch.setattr(_simulate, "modal_recurrence", failing)
    with pytest.raises(FloatingPointError, match="injected"):
        simulate(model, t, road, threads=2)
    monkeypatch.setattr(_simulate, "modal_recurrence", real)
    # the helper thread is free again, not waiting for a block that never came
    assert np.array_equal(simulate(model, t, road, threads=2).outputs, expected.outputs)


@pytest.mark.parametrize("threads", [0, 3, 1.5])
def test_threads_must_be_one_or_two(threads):
    from ridelab import ParameterError

    model = build_model(load_vehicle("ctms-bus"))
    with pytest.raises(ParameterError, match=r"threads.*is not 1 or 2"):
        simulate(model, time_grid(1.0, 1e-3), threads=threads)


def _simulate_in_child(queue):
    # in a forked child: the parent's helper thread is not there; a new one must be made
    import threading

    from ridelab.analysis._simulate import _BLOCK

    model = build_model(load_vehicle("ctms-bus"))
    t = time_grid(6 * _BLOCK * 1e-3, 1e-3)
    one = simulate(model, t, q0=np.full(model.n_dof, 0.01), threads=1)
    two = simulate(model, t, q0=np.full(model.n_dof, 0.01), threads=2)
    helpers = [th.name for th in threading.enumerate() if th.name.startswith("ridelab-simulate")]
    queue.put((np.array_equal(one.outputs, two.outputs), len(helpers)))


def test_a_forked_child_makes_its_own_helper_thread():
    import multiprocessing

    from ridelab.analysis._simulate import _BLOCK

    model = build_model(load_vehicle("ctms-bus"))
    simulate(model, time_grid(6 * _BLOCK * 1e-3, 1e-3), threads=2)  # the parent's helper
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_simulate_in_child, args=(queue,))
    child.start()
    same, helpers = queue.get(timeout=60)
    child.join(timeout=60)
    assert child.exitcode == 0
    assert same and helpers == 1


def test_few_outputs_do_not_keep_every_state():
    # the default takes the helper thread (which needs the states of every step) only when
    # the outputs outweigh the states, so a long record of one channel stays small
    import tracemalloc

    model = build_model(load_vehicle("palli2022-innova"))
    t = time_grid(200.0, 1e-3)
    tracemalloc.start()
    result = simulate(model, t, q0=np.full(model.n_dof, 0.01), outputs=["body.bounce"])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert result.outputs.nbytes == 8 * t.size
    assert peak < 3 * result.outputs.nbytes + 2 * t.nbytes


def test_overlapping_blas_limits_restore_only_when_the_last_one_leaves():
    # a simulation in another thread leaves while this one is still inside: BLAS stays at one
    # thread until this one leaves too, and then gets back what it had
    import threading

    import threadpoolctl

    from ridelab.analysis._discrete import blas_one_thread

    def blas_threads():
        info = threadpoolctl.threadpool_info()
        return [i["num_threads"] for i in info if i["user_api"] == "blas"]

    before = blas_threads()

    def other():
        with blas_one_thread():
            pass

    with blas_one_thread():
        assert set(blas_threads()) == {1}
        thread = threading.Thread(target=other)
        thread.start()
        thread.join(10)
        assert set(blas_threads()) == {1}  # the other call's end did not restore
    assert blas_threads() == before
