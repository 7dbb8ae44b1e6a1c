"""Time-simulation benchmarks: ridelab against scipy.signal.lsim and python-control.

Run from the repository root::

    .venv/bin/python benchmarks/bench_simulate.py            # full run, a few minutes
    .venv/bin/python benchmarks/bench_simulate.py --quick    # smoke run, small sizes

Everything is timed in one process, as medians of repeated runs, with the
contenders of each comparison run round-robin (so a slow spell of a shared
machine hits them alike), on the same system and the same input:

1. one simulation, half car (8 states) and full car (14 states), 1e5 steps,
   all outputs: ``ridelab.simulate`` vs ``scipy.signal.lsim`` (first-order hold)
   and ``control.forced_response``, with the largest relative difference of the
   outputs, and a stage-by-stage breakdown of ridelab's call;
2. a batch of 1000 half-car variants, 1e4 steps: ``ridelab.simulate_batch``
   throughput (state x steps / s) vs looping ``lsim`` over a sample of 20,
   extrapolated, with a breakdown of the batch call;
3. peak memory of a 1e6-step full-car run vs the size of its outputs:
   tracemalloc in this process for ridelab (numpy reports its allocations to
   tracemalloc), and the RSS high-water mark of a fresh subprocess for all
   three (tracemalloc slows the peers' Python step loops too much);
4. numba compile time on first use, in fresh subprocesses, with a cold and a
   warm on-disk cache (a private ``NUMBA_CACHE_DIR``, so the project's own
   cache files are left alone), and the import time of ridelab.

BLAS is pinned to one thread for sections 1-3 (threadpoolctl; all matrices
are small, and two BLAS threads stall when the other core is busy, see
``/work/shared/PERFORMANCE.md``). Extra rows repeat ``ridelab.simulate`` with
the BLAS threads the process started with, and with the other core kept busy
by a spinning subprocess. The CPU time used by other processes during each
section is reported, as the machine may be shared.

The breakdowns replicate ridelab's internal stages with its private functions
(``ridelab.analysis._simulate`` and friends); they are diagnostics, and are
skipped with a note if those internals change.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import inspect
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import control
import numba
import numpy as np
import scipy
import scipy.linalg
import scipy.signal
import threadpoolctl
from threadpoolctl import threadpool_limits

import ridelab
from ridelab import Body, Corner, Vehicle, build_model

DT = 1e-3  # time step [s]
SPEED = 20.0  # forward speed [m/s]
ROAD_SPEC = "iso8608:class=C,seed=1"
# The full car is left-right symmetric: on identical tracks its roll is zero to rounding, and a
# difference relative to a channel's max |y| means nothing there. Its road has two tracks with
# the coherence of an isotropic surface instead (same class, same seed).
ROAD_SPEC_FULL = ROAD_SPEC + ",tracks=correlated"
FEW_OUTPUTS = ("body.bounce_acceleration", "front.suspension_deflection", "front.tire_force")

# Targets set by the developers.
TARGET_SINGLE_SPEEDUP = 50.0  # ridelab.simulate vs lsim (FOH), whole call
TARGET_REL_DIFF = 1e-9  # max |y - y_lsim| / max |y_lsim| per channel
TARGET_BATCH_THROUGHPUT = 2e8  # state * steps / s
TARGET_BATCH_SPEEDUP = 200.0  # vs looping lsim
TARGET_MEMORY = 2.0  # peak growth of a 1e6-step full-car simulate / its outputs array

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Sizes:
    """Problem sizes and repeat counts of one run."""

    single_steps: int
    single_repeats: int
    peer_repeats: int
    batch_variants: int
    batch_steps: int
    batch_repeats: int
    lsim_sample: int
    lsim_repeats: int
    memory_steps: int
    memory_peers: bool
    cold_runs: int
    warm_runs: int


FULL = Sizes(
    single_steps=100_000,
    single_repeats=15,
    peer_repeats=5,
    batch_variants=1000,
    batch_steps=10_000,
    batch_repeats=3,
    lsim_sample=20,
    lsim_repeats=3,
    memory_steps=1_000_000,
    memory_peers=True,
    cold_runs=1,
    warm_runs=3,
)
QUICK = Sizes(
    single_steps=2_000,
    single_repeats=3,
    peer_repeats=2,
    batch_variants=100,
    batch_steps=1_000,
    batch_repeats=2,
    lsim_sample=3,
    lsim_repeats=1,
    memory_steps=20_000,
    memory_peers=True,
    cold_runs=1,
    warm_runs=1,
)


# ----------------------------------------------------------------------------- vehicles


def half_car() -> Vehicle:
    return Vehicle(
        "half-car",
        Body(mass=1500.0, pitch_inertia=2500.0),
        front=Corner(
            distance_to_cg=1.2,
            spring_rate=30e3,
            damping=2000.0,
            unsprung_mass=45.0,
            tire_rate=200e3,
        ),
        rear=Corner(
            distance_to_cg=1.5,
            spring_rate=28e3,
            damping=2200.0,
            unsprung_mass=40.0,
            tire_rate=200e3,
        ),
    )


def full_car() -> Vehicle:
    return Vehicle(
        "full-car",
        Body(mass=1500.0, pitch_inertia=2500.0, roll_inertia=600.0),
        front=Corner(
            distance_to_cg=1.2,
            spring_rate=30e3,
            damping=2000.0,
            unsprung_mass=45.0,
            tire_rate=200e3,
            track_width=1.5,
            anti_roll_rate=1e4,
        ),
        rear=Corner(
            distance_to_cg=1.5,
            spring_rate=28e3,
            damping=2200.0,
            unsprung_mass=40.0,
            tire_rate=200e3,
            track_width=1.5,
        ),
    )


# ----------------------------------------------------------------------------- timing


@dataclass(frozen=True)
class Timing:
    """Median, min and max wall time [s] of ``n`` runs."""

    median: float
    low: float
    high: float
    n: int

    def ms(self) -> str:
        return f"{1e3 * self.median:.4g} ms"


def measure(fn: Callable[[], object], repeats: int, warmup: Callable[[], object] | None = None):
    """Return the timing of ``fn`` over ``repeats`` runs and its last result.

    ``warmup`` (default ``fn``) runs once first, untimed. The garbage collector
    is off during each timed run, as in :mod:`timeit`.
    """
    (warmup or fn)()
    times, result = [], None
    for _ in range(repeats):
        result = None
        gc.collect()
        gc.disable()
        try:
            start = time.perf_counter()
            result = fn()
            times.append(time.perf_counter() - start)
        finally:
            gc.enable()
    return Timing(statistics.median(times), min(times), max(times), repeats), result


@dataclass(frozen=True)
class Contender:
    """One timed call: ``fn`` run ``repeats`` times inside ``context`` (not timed)."""

    name: str
    fn: Callable[[], object]
    repeats: int
    warmup: Callable[[], object] | None = None
    context: Callable[[], contextlib.AbstractContextManager] = contextlib.nullcontext


def measure_interleaved(contenders: list[Contender]) -> dict[str, tuple[Timing, object]]:
    """Time the contenders round-robin, so that a slow spell of the machine hits all alike.

    Returns each one's timing and last result (see :func:`measure`).
    """
    times: dict[str, list[float]] = {c.name: [] for c in contenders}
    results: dict[str, object] = {}
    for c in contenders:
        with c.context():
            (c.warmup or c.fn)()
    for round_ in range(max(c.repeats for c in contenders)):
        for c in contenders:
            if round_ >= c.repeats:
                continue
            results[c.name] = None
            with c.context():
                gc.collect()
                gc.disable()
                try:
                    start = time.perf_counter()
                    results[c.name] = c.fn()
                    times[c.name].append(time.perf_counter() - start)
                finally:
                    gc.enable()
    return {
        name: (Timing(statistics.median(t), min(t), max(t), len(t)), results[name])
        for name, t in times.items()
    }


@contextlib.contextmanager
def other_core_busy():
    """Keep one core busy with a spinning subprocess (ended by its own handle afterwards)."""
    spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.2)  # let it start spinning
        yield
    finally:
        spinner.kill()
        spinner.wait()


def max_rel_diff(Y: np.ndarray, Y_ref: np.ndarray, channels) -> tuple[float, str]:
    """Largest over channels of ``max |Y - Y_ref| / max |Y_ref|`` (rows are channels)."""
    Y, Y_ref = np.asarray(Y), np.asarray(Y_ref)
    assert Y.shape == Y_ref.shape, (Y.shape, Y_ref.shape)
    scale = np.max(np.abs(Y_ref), axis=-1)
    err = np.max(np.abs(Y - Y_ref), axis=-1)
    # a channel that is identically zero in the reference is compared absolutely
    rel = np.where(scale > 0, err / np.where(scale > 0, scale, 1.0), err)
    i = int(np.argmax(rel))
    return float(rel[i]), channels[i]


def forced_response_keywords() -> tuple[str, str, str]:
    """The installed python-control's names for time, input and initial state."""
    names = inspect.signature(control.forced_response).parameters
    if "timepts" in names:
        return "timepts", "inputs", "initial_state"
    return "T", "U", "X0"


FR_T, FR_U, FR_X0 = forced_response_keywords()


def lsim_outputs(system, time_, road, x0) -> np.ndarray:
    """``(p, N)`` outputs of ``system`` by ``scipy.signal.lsim`` (FOH) plus the ``r'`` term."""
    _, y, _ = scipy.signal.lsim(
        (system.A, system.B, system.Cy, system.Dy), U=road.elevation.T, T=time_, X0=x0, interp=True
    )
    y = np.asarray(y).reshape(time_.size, -1)
    return (y + road.rate.T @ system.Ey.T).T


def control_outputs(system, time_, road, x0) -> np.ndarray:
    """``(p, N)`` outputs of ``system`` by ``control.forced_response`` plus the ``r'`` term."""
    response = control.forced_response(
        control.ss(system.A, system.B, system.Cy, system.Dy),
        squeeze=False,
        **{FR_T: time_, FR_U: road.elevation, FR_X0: x0},
    )
    return np.asarray(response.outputs) + system.Ey @ road.rate


@contextlib.contextmanager
def blas_threads(n: int | None):
    """Limit BLAS to ``n`` threads inside the block (``None``: leave as is)."""
    if n is None:
        yield
    else:
        with threadpool_limits(n, user_api="blas"):
            yield


@contextlib.contextmanager
def numba_threads(n: int):
    """Run numba's parallel loops on ``n`` threads inside the block."""
    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def blas_info() -> list[dict]:
    return [
        {k: lib.get(k) for k in ("internal_api", "version", "architecture", "num_threads")}
        | {"library": Path(lib["filepath"]).name}
        for lib in threadpoolctl.threadpool_info()
        if lib.get("user_api") == "blas"
    ]


# ----------------------------------------------------------------------------- results


@dataclass
class Row:
    """One line of the results table."""

    benchmark: str
    ridelab: str
    peer: str = ""
    ratio: str = ""
    accuracy: str = ""
    target: str = ""
    met: str = ""


@dataclass
class Report:
    """Rows of the main table and of the detail tables, in order."""

    rows: list[Row] = field(default_factory=list)
    details: dict[str, list[list[str]]] = field(default_factory=dict)
    raw: dict = field(default_factory=dict)
    conditions: list[list[str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def detail(self, title: str, header: list[str]) -> list[list[str]]:
        table = self.details.setdefault(title, [header])
        return table


def _busy_seconds() -> tuple[float, float]:
    """CPU time of the whole machine (busy, steal) [s], from /proc/stat."""
    fields = [int(f) for f in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
    user, nice, system, _idle, _iowait, irq, softirq, steal = fields
    tick = os.sysconf("SC_CLK_TCK")
    return (user + nice + system + irq + softirq) / tick, steal / tick


def _own_seconds() -> float:
    """CPU time of this process and its finished subprocesses [s]."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


@contextlib.contextmanager
def run_conditions(report: Report, name: str):
    """Record the wall time, and the CPU used by this benchmark and by everything else."""
    busy0, steal0 = _busy_seconds()
    own0, start = _own_seconds(), time.perf_counter()
    yield
    wall = time.perf_counter() - start
    busy1, steal1 = _busy_seconds()
    own = _own_seconds() - own0
    other = max(0.0, busy1 - busy0 - own)
    report.conditions.append(
        [name, f"{wall:.0f} s", f"{own / wall:.2f}", f"{other / wall:.2f}",
         f"{(steal1 - steal0) / wall:.2f}"]
    )  # fmt: skip


def verdict(ok: bool) -> str:
    return "yes" if ok else "**no**"


def markdown(table: list[list[str]]) -> str:
    header, *body = table
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(lines)


# ----------------------------------------------------------------------------- section 1


def initial_state(model) -> tuple[np.ndarray, np.ndarray]:
    """A small body bounce from rest, to exercise the initial-state path as well."""
    q0, qdot0 = np.zeros(model.n_dof), np.zeros(model.n_dof)
    q0[model.coordinates.index("body.bounce")] = 0.01
    return q0, qdot0


def single_breakdown(model, time_, road, q0, qdot0, repeats: int) -> list[tuple[str, Timing]]:
    """Time each stage of ``ridelab.simulate`` by replicating it with the private functions."""
    from ridelab.analysis import _simulate as sim
    from ridelab.analysis._discrete import (
        discretize_foh,
        displacement_input_form,
        recurrence_form,
    )
    from ridelab.analysis._kernels import dense_recurrence, modal_recurrence

    prepared = sim._prepare(model, time_, road, None)
    system, dt, U = prepared.system, prepared.dt, prepared.elevation
    n, (m, N) = system.n_states, U.shape
    x0 = np.concatenate([q0, qdot0 - system.G @ U[:, 0]])
    discrete = discretize_foh(system.A, system.B, dt)
    modal = recurrence_form(discrete, prepared.eigenvalues, prepared.eigenvectors)
    dense = recurrence_form(discrete, prepared.eigenvalues, prepared.eigenvectors, modal=False)
    if not modal.modal:
        raise RuntimeError("the modal recurrence was not chosen for this model")
    rate = road.rate if np.any(system.Ey) else None
    if rate is not None:
        raise RuntimeError("the breakdown covers roads without a rate feedthrough")
    G = np.hstack([system.Cy @ modal.T, system.Cy @ modal.offset + system.Dy])
    block = min(sim._BLOCK, N)
    blocks = [(start, min(start + block, N)) for start in range(0, N, block)]
    forcing_matrix = np.hstack([modal.Gamma.T, np.eye(m)])
    Z = np.empty((N, G.shape[1]))
    Y = np.empty((N, G.shape[0]))
    G_T = np.ascontiguousarray(G.T)

    def forcing():
        for start, stop in blocks:
            np.matmul(U[:, start:stop].T, forcing_matrix, out=Z[start:stop])
        Z[0, :n] = modal.initial_state(x0, U[:, 0])

    def recurrence(form):
        def run():
            # in place: rerun on the forcing each time
            forcing()
            for start, stop in blocks:
                rows = Z[max(start - 1, 0) : stop]
                if form.modal:
                    modal_recurrence(form.pairs, form.reals, rows)
                else:
                    dense_recurrence(form.Phi, rows)

        return run

    def outputs():
        for start, stop in blocks:
            np.matmul(Z[start:stop], G_T, out=Y[start:stop])

    def outputs_in_cache():
        # the same products into one block-sized array: what is left without the memory traffic
        # and first-touch page faults of the (p, N) result
        for start, stop in blocks:
            np.matmul(Z[start:stop], G_T, out=Y[: stop - start])

    def fresh_outputs():
        fresh = np.empty((N, G.shape[0]))
        for start, stop in blocks:
            np.matmul(Z[start:stop], G_T, out=fresh[start:stop])
        return fresh

    def step(threads):
        return lambda: sim._step(system, modal, x0, U, None, threads)

    forcing()
    recurrence(modal)()
    forcing_alone = measure(forcing, repeats)[0]
    stages = [
        (
            "_prepare (checks, displacement-input form, eig)",
            lambda: sim._prepare(model, time_, road, None),
        ),
        ("  of which displacement_input_form", lambda: displacement_input_form(model)),
        ("  of which np.linalg.eig(A)", lambda: np.linalg.eig(system.A)),
        ("discretize_foh (expm)", lambda: discretize_foh(system.A, system.B, dt)),
        (
            "recurrence_form (modal basis, blocks)",
            lambda: recurrence_form(discrete, prepared.eigenvalues, prepared.eigenvectors),
        ),
        ("forcing products ([w u] = u' [Gamma' I], by blocks)", forcing),
        ("modal recurrence (numba, in place, by blocks)", recurrence(modal)),
        ("  for comparison: dense recurrence (fallback)", recurrence(dense)),
        ("output products (Y = [z u] G', by blocks, into Y)", outputs),
        ("  same, into one cache-sized block", outputs_in_cache),
        ("  same, into a fresh (N, p) array (as simulate does)", fresh_outputs),
        ("forcing, recurrence and outputs (_step), 1 thread", step(1)),
        ("forcing, recurrence and outputs (_step), 2 threads", step(2)),
    ]
    # the recurrence works in place, so its runs redo the forcing: its median is taken out
    recurrences = {stages[6][0], stages[7][0]}
    timed = [(label, measure(fn, repeats)[0]) for label, fn in stages]
    return [
        (label, Timing(t.median - forcing_alone.median, t.low, t.high, t.n))
        if label in recurrences
        else (label, t)
        for label, t in timed
    ]


def bench_single(report: Report, sizes: Sizes) -> None:
    time_ = ridelab.time_grid(sizes.single_steps * DT, DT)
    short = ridelab.time_grid(200 * DT, DT)
    steps = time_.size - 1
    breakdown = report.detail(
        f"Breakdown of one ridelab.simulate call ({steps:.0e} steps, all outputs, BLAS 1 thread)",
        ["stage", "half car", "full car"],
    )
    columns: list[list[tuple[str, str]]] = []
    for label, vehicle, spec in (
        ("half car", half_car(), ROAD_SPEC),
        ("full car", full_car(), ROAD_SPEC_FULL),
    ):
        road_spec = ridelab.parse_road(spec)
        model = build_model(vehicle)
        road = ridelab.wheel_inputs(model, road_spec, SPEED, time_)
        road_short = ridelab.wheel_inputs(model, road_spec, SPEED, short)
        q0, qdot0 = initial_state(model)
        system = ridelab.displacement_input_form(model)
        x0 = np.concatenate([q0, qdot0 - system.G @ road.elevation[:, 0]])
        x0_short = np.concatenate([q0, qdot0 - system.G @ road_short.elevation[:, 0]])
        states, p = system.n_states, len(system.outputs)
        tag = f"{label} ({states} states, {p} outputs, {steps:.0e} steps)"

        def ours(m=model, r=road, a=q0, b=qdot0):
            return ridelab.simulate(m, time_, r, q0=a, qdot0=b)

        def ours_1(m=model, r=road, a=q0, b=qdot0):
            return ridelab.simulate(m, time_, r, q0=a, qdot0=b, threads=1)

        timed = measure_interleaved(
            [
                Contender("ridelab", ours, sizes.single_repeats),
                Contender(
                    "lsim",
                    lambda s=system, r=road, x=x0: lsim_outputs(s, time_, r, x),
                    sizes.peer_repeats,
                    warmup=lambda s=system, r=road_short, x=x0_short: lsim_outputs(s, short, r, x),
                ),
                Contender(
                    "forced_response",
                    lambda s=system, r=road, x=x0: control_outputs(s, time_, r, x),
                    sizes.peer_repeats,
                    warmup=lambda s=system, r=road_short, x=x0_short: control_outputs(
                        s, short, r, x
                    ),
                ),
                Contender("ridelab, 1 thread", ours_1, sizes.single_repeats),
            ]
        )
        t_rl, result = timed["ridelab"]
        t_ls, y_ls = timed["lsim"]
        t_fr, y_fr = timed["forced_response"]
        t_rl_1, result_1 = timed["ridelab, 1 thread"]
        with other_core_busy():
            busy = measure_interleaved(
                [
                    Contender("default", ours, sizes.single_repeats),
                    Contender("1 thread", ours_1, sizes.single_repeats),
                ]
            )
        t_busy, t_busy_1 = busy["default"][0], busy["1 thread"][0]
        assert result.output_labels == system.outputs
        d_ls, ch_ls = max_rel_diff(result.outputs, y_ls, result.output_labels)
        d_fr, ch_fr = max_rel_diff(result.outputs, y_fr, result.output_labels)
        d_peers, ch_peers = max_rel_diff(y_fr, y_ls, result.output_labels)
        speed_ls = t_ls.median / t_rl.median
        speed_fr = t_fr.median / t_rl.median
        report.rows.append(
            Row(
                f"1. simulate, {tag}, vs lsim FOH",
                t_rl.ms(),
                f"{t_ls.ms()} ({1e6 * t_ls.median / steps:.1f} us/step)",
                f"{speed_ls:.1f}x",
                f"{d_ls:.1e} ({ch_ls})",
                f">= {TARGET_SINGLE_SPEEDUP:g}x, <= {TARGET_REL_DIFF:.0e}",
                verdict(speed_ls >= TARGET_SINGLE_SPEEDUP and d_ls <= TARGET_REL_DIFF),
            )
        )
        report.rows.append(
            Row(
                f"1. simulate, {label}, vs control.forced_response",
                t_rl.ms(),
                f"{t_fr.ms()} ({1e6 * t_fr.median / steps:.1f} us/step)",
                f"{speed_fr:.1f}x",
                f"{d_fr:.1e} ({ch_fr})",
                f"<= {TARGET_REL_DIFF:.0e}",
                verdict(d_fr <= TARGET_REL_DIFF),
            )
        )
        same = np.array_equal(result_1.outputs, result.outputs)
        report.rows.append(
            Row(
                f"1. simulate, {label}, threads=1 (no helper thread)",
                t_rl_1.ms(),
                t_ls.ms(),
                f"{t_ls.median / t_rl_1.median:.1f}x",
                f"{'identical to' if same else 'DIFFERS from'} the default; "
                f"forced_response vs lsim: {d_peers:.1e} ({ch_peers})",
            )
        )
        report.rows.append(
            Row(
                f"1. simulate, {label}, other core busy (a spinning process): default / threads=1",
                f"{t_busy.ms()} / {t_busy_1.ms()}",
                f"{t_ls.ms()} (lsim, idle core)",
                f"{t_ls.median / t_busy.median:.1f}x / {t_ls.median / t_busy_1.median:.1f}x",
            )
        )
        report.raw[f"single/{label}"] = {
            "ridelab_other_core_busy_s": t_busy.__dict__,
            "ridelab_threads_1_other_core_busy_s": t_busy_1.__dict__,
            "steps": steps,
            "states": states,
            "outputs": p,
            "ridelab_s": t_rl.__dict__,
            "lsim_s": t_ls.__dict__,
            "forced_response_s": t_fr.__dict__,
            "ridelab_threads_1_s": t_rl_1.__dict__,
            "rel_diff_lsim": d_ls,
            "rel_diff_forced_response": d_fr,
            "rel_diff_peers": d_peers,
        }
        try:
            stages = single_breakdown(model, time_, road, q0, qdot0, sizes.single_repeats)
        except Exception as error:  # private internals changed: keep the public results
            report.notes.append(f"single-run breakdown skipped ({label}): {error!r}")
            continue
        loop = dict(stages)["modal recurrence (numba, in place, by blocks)"]
        stages += [("whole ridelab.simulate call", t_rl), ("lsim FOH whole call", t_ls)]
        columns.append(
            [(name, f"{1e3 * t.median:.3f} ms") for name, t in stages]
            + [("lsim / modal recurrence alone", f"{t_ls.median / loop.median:.0f}x")]
        )
    if len(columns) == 2:
        for (name, a), (_, b) in zip(*columns, strict=True):
            breakdown.append([name, a, b])


# ----------------------------------------------------------------------------- section 2


def batch_variants(n: int, rng: np.random.Generator) -> list[dict[str, float]]:
    """Front/rear damping [N s/m] and spring rates [N/m], uniform around the base car."""
    return [
        {
            "front.damping": rng.uniform(1200.0, 3500.0),
            "rear.damping": rng.uniform(1200.0, 3500.0),
            "front.spring_rate": rng.uniform(20e3, 40e3),
            "rear.spring_rate": rng.uniform(20e3, 40e3),
        }
        for _ in range(n)
    ]


def lsim_rms_peak(model, time_, road, outputs) -> tuple[np.ndarray, np.ndarray]:
    system = ridelab.displacement_input_form(model, outputs)
    x0 = np.concatenate([np.zeros(model.n_dof), -system.G @ road.elevation[:, 0]])
    y = lsim_outputs(system, time_, road, x0)
    return np.sqrt(np.mean(y**2, axis=1)), np.max(np.abs(y), axis=1)


def batch_breakdown(models, time_, road, outputs, repeats: int) -> list[tuple[str, Timing]]:
    """Time each stage of ``ridelab.simulate_batch`` with the private functions."""
    from ridelab.analysis import _simulate as sim
    from ridelab.analysis._discrete import foh_matrices
    from ridelab.analysis._kernels import LANES, batch_kernel
    from ridelab.models import LinearStack

    dt = float(time_[1] - time_[0])
    model = models[0]
    n_var = len(models)
    t_prepare, prepared = measure(lambda: sim._prepare(model, time_, road, outputs), repeats)
    labels = prepared.system.outputs
    U, Ud = prepared.elevation, prepared.rate
    t_stack, (stack, form) = measure(
        lambda: (s := LinearStack.from_models(models, labels), s.first_order()),
        max(1, repeats // 2),
    )
    t_eig = measure(lambda: sim._check_batch_time_step(stack, form, dt), repeats)[0]
    t_disc, (Phi_all, F0_all, F1_all) = measure(lambda: foh_matrices(form.A, form.B, dt), repeats)
    n_chunks = -(-n_var // LANES)
    x0 = np.concatenate([np.zeros((n_var, model.n_dof)), -(form.G @ U[:, 0])], axis=1)

    def chunk_all():
        rates = np.concatenate([form.D, form.E], axis=2)
        return [
            sim._chunked(Phi_all, n_chunks),
            sim._chunked(F0_all, n_chunks),
            sim._chunked(F1_all, n_chunks),
            *sim._sparse_rows(form.C, n_chunks),
            *sim._sparse_rows(rates, n_chunks),
            sim._chunked(x0, n_chunks),
        ]

    t_chunk, arrays = measure(chunk_all, repeats)
    p = len(labels)
    dense = p * (form.C.shape[2] + form.D.shape[2] + form.E.shape[2])
    nonzero = arrays[3].shape[1] + arrays[6].shape[1]
    sumsq = np.empty((n_chunks, p, LANES))
    peak = np.empty((n_chunks, p, LANES))
    Y = np.empty((1, 1, 1, LANES))

    def kernel():
        batch_kernel(*arrays, U, Ud, sumsq, peak, Y, False)

    threads = numba.get_num_threads()
    t_kernel = measure(kernel, repeats)[0]
    with numba_threads(1):
        t_kernel_1 = measure(kernel, repeats)[0]
    with other_core_busy():
        t_kernel_busy = measure(kernel, repeats)[0]
        with numba_threads(1):
            t_kernel_busy_1 = measure(kernel, repeats)[0]
    return [
        ("_prepare (first model: checks, labels, road)", t_prepare),
        (f"LinearStack.from_models + first_order ({n_var} models)", t_stack),
        ("time-step check (a bound on the fastest mode, fastest_bound)", t_eig),
        ("foh_matrices of the stack (one batched expm)", t_disc),
        (
            f"chunk the matrices, output rows by their nonzeros ({nonzero} of {dense} entries)",
            t_chunk,
        ),
        (f"batch_kernel ({threads} numba threads)", t_kernel),
        ("batch_kernel (1 numba thread)", t_kernel_1),
        (f"batch_kernel ({threads} numba threads), other core busy", t_kernel_busy),
        ("batch_kernel (1 numba thread), other core busy", t_kernel_busy_1),
    ]


def _scaled(t: Timing, factor: float) -> Timing:
    return Timing(t.median * factor, t.low * factor, t.high * factor, t.n)


def bench_batch(report: Report, sizes: Sizes) -> None:
    base = half_car()
    rng = np.random.default_rng(20261213)
    params = batch_variants(sizes.batch_variants, rng)
    start = time.perf_counter()
    models = [build_model(base.with_parameters(values)) for values in params]
    t_build = time.perf_counter() - start
    time_ = ridelab.time_grid(sizes.batch_steps * DT, DT)
    steps = time_.size - 1
    road = ridelab.wheel_inputs(models[0], ridelab.parse_road(ROAD_SPEC), SPEED, time_)
    states = 2 * models[0].n_dof
    work = len(models) * states * steps
    threads = numba.get_num_threads()
    sample = models[: sizes.lsim_sample]
    breakdown = report.detail(
        f"Breakdown of one ridelab.simulate_batch call ({len(models)} half-car variants x "
        f"{steps:.0e} steps)",
        ["stage", "all outputs", "3 outputs"],
    )
    stage_columns = []
    for label, outputs in (("all outputs", None), ("3 outputs", FEW_OUTPUTS)):
        p = len(models[0].channels) if outputs is None else len(outputs)
        small = models[:2]

        def ours(o=outputs):
            return ridelab.simulate_batch(models, time_, road, outputs=o)

        timed = measure_interleaved(
            [
                Contender(
                    "ridelab",
                    ours,
                    sizes.batch_repeats,
                    warmup=lambda o=outputs, s=small: ridelab.simulate_batch(
                        s, time_, road, outputs=o
                    ),
                ),
                Contender(
                    "lsim",
                    lambda o=outputs: [lsim_rms_peak(mod, time_, road, o) for mod in sample],
                    sizes.lsim_repeats,
                    warmup=lambda o=outputs: lsim_rms_peak(sample[0], time_, road, o),
                ),
                Contender(
                    "ridelab, 1 thread",
                    ours,
                    max(1, sizes.batch_repeats - 2),
                    warmup=lambda o=outputs, s=small: ridelab.simulate_batch(
                        s, time_, road, outputs=o
                    ),
                    context=lambda: numba_threads(1),
                ),
            ]
        )
        t_rl, result = timed["ridelab"]
        t_ls, rp = timed["lsim"]
        t_rl_1 = timed["ridelab, 1 thread"][0]
        lsim_total = t_ls.median / len(sample) * len(models)
        rms_ref = np.array([r for r, _ in rp])
        peak_ref = np.array([k for _, k in rp])
        n_s = len(sample)
        d_rms = float(np.max(np.abs(result.rms[:n_s] - rms_ref) / rms_ref))
        d_peak = float(np.max(np.abs(result.peak[:n_s] - peak_ref) / peak_ref))
        throughput = work / t_rl.median
        speedup = lsim_total / t_rl.median
        ok = throughput >= TARGET_BATCH_THROUGHPUT and speedup >= TARGET_BATCH_SPEEDUP
        report.rows.append(
            Row(
                f"2. simulate_batch, {len(models)} half cars x {steps:.0e} steps, {label} ({p}), "
                f"{threads} numba threads",
                f"{t_rl.ms()} = {throughput:.2e} state*steps/s",
                f"{1e3 * lsim_total:.4g} ms (lsim x{len(sample)}, extrapolated)",
                f"{speedup:.0f}x",
                f"RMS {d_rms:.1e}, peak {d_peak:.1e}",
                f">= {TARGET_BATCH_THROUGHPUT:.0e}/s, >= {TARGET_BATCH_SPEEDUP:g}x",
                verdict(ok),
            )
        )
        report.rows.append(
            Row(
                f"2. simulate_batch, {label}, 1 numba thread",
                f"{t_rl_1.ms()} = {work / t_rl_1.median:.2e} state*steps/s",
                f"{1e3 * lsim_total:.4g} ms",
                f"{lsim_total / t_rl_1.median:.0f}x",
            )
        )
        report.raw[f"batch/{label}"] = {
            "variants": len(models),
            "steps": steps,
            "states": states,
            "outputs": p,
            "numba_threads": threads,
            "ridelab_s": t_rl.__dict__,
            "ridelab_1_thread_s": t_rl_1.__dict__,
            "lsim_sample_s": t_ls.__dict__,
            "lsim_sample": len(sample),
            "lsim_extrapolated_s": lsim_total,
            "throughput": throughput,
            "rel_diff_rms": d_rms,
            "rel_diff_peak": d_peak,
            "build_models_s": t_build,
        }
        try:
            stages = batch_breakdown(models, time_, road, outputs, sizes.batch_repeats)
        except Exception as error:  # private internals changed: keep the public results
            stages = []
            report.notes.append(f"batch breakdown skipped ({label}): {error!r}")
        if stages:
            kernel = dict(stages)[f"batch_kernel ({threads} numba threads)"]
            kernel_1 = dict(stages)["batch_kernel (1 numba thread)"]
            stages.append(("whole simulate_batch call", t_rl))
            stages.append((f"kernel alone: {work / kernel.median:.2e} state*steps/s", None))
            stages.append((f"kernel alone, 1 thread: {work / kernel_1.median:.2e}", None))
        stage_columns.append(stages)
    if all(stage_columns):
        for (name, a), (name_b, b) in zip(stage_columns[0], stage_columns[1], strict=True):
            if a is None:
                breakdown.append([name.split(":")[0], name.split(": ")[1], name_b.split(": ")[1]])
            else:
                breakdown.append([name, f"{1e3 * a.median:.1f} ms", f"{1e3 * b.median:.1f} ms"])
    report.raw["batch/build_models_s"] = t_build


# ----------------------------------------------------------------------------- section 3


def traced_peak(fn: Callable[[], object]) -> tuple[int, object]:
    """Peak traced allocation [bytes] above the level before ``fn``, and its result."""
    gc.collect()
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        result = fn()
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    return peak, result


def available_bytes() -> int:
    return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


#: tracemalloc hooks every small allocation of the peers' Python step loops and slows them
#: about 15x (some 150 us a step): above this many steps they are measured by RSS only.
TRACEMALLOC_PEER_MAX_STEPS = 100_000

MEMORY_RETURNS = {
    "ridelab.simulate": "outputs (p, N)",
    "scipy.signal.lsim (FOH)": "outputs (N, p), states (N, n)",
    "control.forced_response": "outputs (p, N), states (n, N), inputs (m, N)",
}


def _clip(road, n: int):
    """The first ``n`` samples of a road input."""
    return ridelab.RoadInput(road.time[:n], road.elevation[:, :n], road.rate[:, :n], road.inputs)


def memory_setup(steps: int):
    model = build_model(full_car())
    time_ = ridelab.time_grid(steps * DT, DT)
    road = ridelab.wheel_inputs(model, ridelab.parse_road(ROAD_SPEC_FULL), SPEED, time_)
    return model, time_, road


def memory_contenders(model, time_, road) -> dict[str, Callable[[], object]]:
    """The bare calls, all outputs; the peers without the (here zero) ``r'`` term."""
    system = ridelab.displacement_input_form(model)
    x0 = np.concatenate([np.zeros(model.n_dof), -system.G @ road.elevation[:, 0]])
    abcd = (system.A, system.B, system.Cy, system.Dy)
    return {
        "ridelab.simulate": lambda: ridelab.simulate(model, time_, road),
        "scipy.signal.lsim (FOH)": lambda: scipy.signal.lsim(
            abcd, U=road.elevation.T, T=time_, X0=x0, interp=True
        ),
        "control.forced_response": lambda: control.forced_response(
            control.ss(*abcd), squeeze=False, **{FR_T: time_, FR_U: road.elevation, FR_X0: x0}
        ),
    }


def _status_kib(key: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"{key} not in /proc/self/status")


def memory_child(name: str, steps: int) -> None:
    """Print the RSS high-water growth of one contender's call, run in a fresh process."""
    with threadpool_limits(1, user_api="blas"):
        model, time_, road = memory_setup(steps)
        short = memory_contenders(model, time_[:200], _clip(road, 200))[name]
        short()  # compiled (or loaded) and warmed before measuring
        fn = memory_contenders(model, time_, road)[name]
        gc.collect()
        base = _status_kib("VmRSS")
        Path("/proc/self/clear_refs").write_text("5")  # reset VmHWM to the current RSS
        start = time.perf_counter()
        result = fn()
        wall = time.perf_counter() - start
        peak = _status_kib("VmHWM") - base
    del result
    print(json.dumps({"peak_bytes": 1024 * peak, "wall_s": wall}))


def bench_memory(report: Report, sizes: Sizes) -> None:
    model, time_, road = memory_setup(sizes.memory_steps)
    n_states, p, m = 2 * model.n_dof, len(model.channels), model.n_inputs
    N = time_.size
    mib = 2.0**20
    out_bytes = N * p * 8
    table = report.detail(
        f"Peak memory, full car ({n_states} states, {p} outputs), {N - 1:.0e} steps: growth "
        f"during the call (outputs array {out_bytes / mib:.0f} MiB, states "
        f"{N * n_states * 8 / mib:.0f} MiB, road input {2 * road.elevation.nbytes / mib:.0f} MiB)",
        ["contender", "tracemalloc peak", "x outputs", "RSS high-water (subprocess)", "x outputs",
         "returns", "wall time (RSS run)"],
    )  # fmt: skip
    contenders = memory_contenders(model, time_, road)
    contenders["ridelab.simulate"]()  # warm
    traced: dict[str, int] = {}
    for name, fn in contenders.items():
        if name != "ridelab.simulate" and N - 1 > TRACEMALLOC_PEER_MAX_STEPS:
            continue
        traced[name] = traced_peak(fn)[0]
    del contenders
    # lsim holds states, outputs and a couple of temporaries of that size
    estimate = 8 * N * (3 * n_states + 3 * p + 4 * m)
    feasible = estimate < min(4 * 2**30, available_bytes() // 2)
    for name in MEMORY_RETURNS:
        rss = None
        if name == "ridelab.simulate" or (sizes.memory_peers and feasible):
            done = subprocess.run(
                [sys.executable, __file__, "--memory-child", name, str(N - 1)],
                cwd=REPO,
                capture_output=True,
                text=True,
                check=True,
            )
            rss = json.loads(done.stdout.strip().splitlines()[-1])
        t_peak = traced.get(name)
        table.append(
            [
                name,
                f"{t_peak / mib:.0f} MiB" if t_peak is not None else "not run (too slow)",
                f"{t_peak / out_bytes:.2f}x" if t_peak is not None else "",
                f"{rss['peak_bytes'] / mib:.0f} MiB"
                if rss
                else f"skipped: about {estimate / 2**30:.1f} GiB",
                f"{rss['peak_bytes'] / out_bytes:.2f}x" if rss else "",
                MEMORY_RETURNS[name],
                f"{rss['wall_s']:.2f} s" if rss else "",
            ]
        )
        report.raw[f"memory/{name}"] = {
            "tracemalloc_peak_bytes": t_peak,
            "rss": rss,
            "outputs_bytes": out_bytes,
        }
    ours = report.raw["memory/ridelab.simulate"]
    lsim = report.raw["memory/scipy.signal.lsim (FOH)"]["rss"]
    # simulate steps block by block into the result: only a block's forcing and states besides it
    ratio = ours["rss"]["peak_bytes"] / out_bytes
    report.rows.append(
        Row(
            f"3. peak memory growth, full car, {N - 1:.0e} steps, all {p} outputs "
            "(x outputs array)",
            f"{ours['tracemalloc_peak_bytes'] / out_bytes:.2f}x traced, {ratio:.2f}x RSS",
            f"lsim {lsim['peak_bytes'] / out_bytes:.2f}x RSS" if lsim else "lsim skipped",
            target=f"<= {TARGET_MEMORY:g}x (one pass 1.00x)",
            met=verdict(max(ratio, ours["tracemalloc_peak_bytes"] / out_bytes) <= TARGET_MEMORY),
        )
    )


# ----------------------------------------------------------------------------- section 4

COMPILE_SNIPPET = r"""
import json, sys, time
t0 = time.perf_counter()
import ridelab
t1 = time.perf_counter()
from ridelab import Body, Corner, Vehicle, build_model
car = Vehicle("half-car", Body(mass=1500.0, pitch_inertia=2500.0),
    front=Corner(distance_to_cg=1.2, spring_rate=30e3, damping=2000.0, unsprung_mass=45.0,
                 tire_rate=200e3),
    rear=Corner(distance_to_cg=1.5, spring_rate=28e3, damping=2200.0, unsprung_mass=40.0,
                tire_rate=200e3))
model = build_model(car)
grid = ridelab.time_grid(1.0, 1e-3)
road = ridelab.wheel_inputs(model, ridelab.parse_road("iso8608:class=C,seed=1"), 20.0, grid)
kernel = 0.0
if sys.argv[1:] == ["kernel-first"]:  # load (or compile) the modal recurrence alone, first
    import numpy as np
    from ridelab.analysis._kernels import modal_recurrence
    tk = time.perf_counter()
    modal_recurrence(np.zeros((4, 4)), np.zeros(0), np.zeros((3, 10)))
    kernel = time.perf_counter() - tk
t2 = time.perf_counter()
ridelab.simulate(model, grid, road)
t3 = time.perf_counter()
ridelab.simulate(model, grid, road)
t4 = time.perf_counter()
ridelab.simulate_batch([model, model], grid, road)
t5 = time.perf_counter()
ridelab.simulate_batch([model, model], grid, road)
t6 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "setup": t2 - t1, "first_simulate": t3 - t2,
                  "second_simulate": t4 - t3, "first_batch": t5 - t4, "second_batch": t6 - t5,
                  "import_to_first_simulate": t3 - t0, "recurrence_alone": kernel}))
"""


def run_snippet(cache_dir: str | None, *args: str) -> dict[str, float]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    env.pop("NUMBA_CACHE_DIR", None)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    done = subprocess.run(
        [sys.executable, "-c", COMPILE_SNIPPET, *args],
        env=env,
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


IMPORT_MODULES = ("ridelab", "scipy.signal", "scipy.stats", "scipy.linalg", "numba", "pandas")


def import_times() -> dict[str, float]:
    """Cumulative import time [s] of ridelab and its heaviest dependencies (-X importtime)."""
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", "import ridelab"],
        env=dict(os.environ, OPENBLAS_NUM_THREADS="1"),
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )
    times = {}
    for line in done.stderr.splitlines():
        fields = [f.strip() for f in line.removeprefix("import time:").split("|")]
        if len(fields) == 3 and fields[2] in IMPORT_MODULES and fields[1].isdigit():
            times.setdefault(fields[2], 1e-6 * int(fields[1]))
    return times


def bench_compile(report: Report, sizes: Sizes) -> None:
    # A private NUMBA_CACHE_DIR stands in for deleting src/ridelab/analysis/__pycache__/
    # _kernels.*.nbi/.nbc: numba then looks only there, so an empty one is a cold cache,
    # and the project's tree is left untouched.
    cold, warm = [], []
    for _ in range(sizes.cold_runs):
        with tempfile.TemporaryDirectory(prefix="ridelab-numba-") as cache:
            cold.append(run_snippet(cache))
            files = sorted(p.name for p in Path(cache).rglob("*") if p.is_file())
            warm += [run_snippet(cache) for _ in range(sizes.warm_runs)]
    in_tree = run_snippet(None)  # the project's own cache, as a user's second session sees it
    # where the first call's time goes: the recurrence loaded or compiled alone, then simulate
    with tempfile.TemporaryDirectory(prefix="ridelab-numba-") as cache:
        kernel_cold = run_snippet(cache, "kernel-first")
        kernel_warm = run_snippet(cache, "kernel-first")

    def med(runs, key):
        return statistics.median(r[key] for r in runs)

    table = report.detail(
        "Numba compile and cache load, fresh process, half car, 1e3 steps "
        f"(medians of {len(cold)} cold and {len(warm)} warm runs)",
        ["cache", "import ridelab", "recurrence alone", "1st simulate", "2nd simulate",
         "1st simulate_batch", "2nd simulate_batch", "import -> end of 1st simulate"],
    )  # fmt: skip
    for name, runs in (
        ("cold (empty cache dir)", cold),
        ("warm (same cache dir)", warm),
        ("warm, project's __pycache__", [in_tree]),
        ("cold, recurrence called alone first", [kernel_cold]),
        ("warm, recurrence called alone first", [kernel_warm]),
    ):
        table.append(
            [name]
            + [
                f"{med(runs, key):.3f} s" if med(runs, key) > 0 else "-"
                for key in (
                    "import",
                    "recurrence_alone",
                    "first_simulate",
                    "second_simulate",
                    "first_batch",
                    "second_batch",
                    "import_to_first_simulate",
                )
            ]
        )
    imports = import_times()
    report.raw["import_times"] = imports
    table = report.detail(
        "Cumulative import times within `import ridelab` (python -X importtime, one run; "
        "nested: scipy.signal includes scipy.stats)",
        ["module", "cumulative import time"],
    )
    table += [[name, f"{t:.3f} s"] for name, t in imports.items()]
    report.raw["compile"] = {
        "cold": cold,
        "warm": warm,
        "in_tree": in_tree,
        "kernel_first": [kernel_cold, kernel_warm],
        "files": files,
    }
    report.rows.append(
        Row(
            "4. import + first simulate, fresh process (cold / warm numba cache)",
            f"{med(cold, 'import_to_first_simulate'):.2f} s / "
            f"{med(warm, 'import_to_first_simulate'):.2f} s",
            "first simulate_batch: "
            f"{med(cold, 'first_batch'):.2f} s / {med(warm, 'first_batch'):.2f} s",
            target="(none set)",
        )
    )


# ----------------------------------------------------------------------------- main


def machine(start_blas: list[dict]) -> list[str]:
    model = ""
    flags: set[str] = set()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and not model:
                model = value.strip()
            if key.strip() == "flags" and not flags:
                flags = set(value.split())
    simd = ", ".join(f for f in ("avx2", "fma", "avx512f") if f in flags) or "none of avx2/avx512"
    blas = "; ".join(
        f"{b['library']} ({b['internal_api']} {b['version']}, {b['architecture']}): "
        f"{b['num_threads']} threads at start" for b in start_blas
    )  # fmt: skip
    return [
        f"- CPU: {model} ({simd}); os.cpu_count() = {os.cpu_count()}, "
        f"usable = {len(os.sched_getaffinity(0))}",
        f"- Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"numba {numba.__version__}, python-control {control.__version__}, "
        f"threadpoolctl {threadpoolctl.__version__}, ridelab {ridelab.__version__}",
        f"- BLAS: {blas}",
        f"- numba: {numba.get_num_threads()} threads (numba.get_num_threads()), "
        f"threading layer {_threading_layer()}",
        f"- python-control forced_response keywords: {FR_T}, {FR_U}, {FR_X0}",
        f"- ridelab source: {_revision()}",
    ]


def _revision() -> str:
    """The commit of the working tree (read-only git queries), and whether it has changes."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "src"], cwd=REPO, capture_output=True, text=True
        ).stdout.strip()
    except OSError:
        return "not a git checkout"
    return f"commit {commit or '?'}" + (" with uncommitted changes in src/" if dirty else "")


def _threading_layer() -> str:
    try:
        return numba.threading_layer()
    except ValueError:  # no parallel function has run yet
        return f"not yet chosen (config: {numba.config.THREADING_LAYER})"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="small sizes: a smoke run")
    parser.add_argument(
        "--sections", default="1234", help="which sections to run, e.g. 12 (default 1234)"
    )
    parser.add_argument("--json", type=Path, help="also write the raw numbers to this file")
    parser.add_argument(
        "--blas-threads", type=int, default=1, help="BLAS threads for the run (default 1)"
    )
    parser.add_argument("--memory-child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.memory_child:
        memory_child(args.memory_child[0], int(args.memory_child[1]))
        return 0
    sizes = QUICK if args.quick else FULL
    report = Report()
    start_blas = blas_info()
    load_start = os.getloadavg()
    started = time.strftime("%Y-%m-%d %H:%M:%S %Z")
    wall = time.perf_counter()
    with threadpool_limits(args.blas_threads, user_api="blas"):
        pinned = blas_info()
        if "1" in args.sections:
            with run_conditions(report, "1. single simulation"):
                bench_single(report, sizes)
        if "2" in args.sections:
            with run_conditions(report, "2. batch"):
                bench_batch(report, sizes)
        if "3" in args.sections:
            with run_conditions(report, "3. memory"):
                bench_memory(report, sizes)
    if "4" in args.sections:
        with run_conditions(report, "4. compile (subprocesses)"):
            bench_compile(report, sizes)
    wall = time.perf_counter() - wall
    load_end = os.getloadavg()

    print(f"# ridelab time-simulation benchmarks ({'quick' if args.quick else 'full'} run)\n")
    print("\n".join(machine(start_blas)))
    print(
        f"- BLAS pinned to {args.blas_threads} thread(s) for sections 1-3 with threadpoolctl "
        f"(now {[b['num_threads'] for b in pinned]}); section 4's subprocesses run with "
        "OPENBLAS_NUM_THREADS=1"
    )
    print(
        f"- load average at start {load_start[0]:.2f}, at end {load_end[0]:.2f} "
        f"(1 min); started {started}, benchmark wall time {wall:.0f} s"
    )
    print(
        f"- inputs: {ROAD_SPEC!r} (half car), {ROAD_SPEC_FULL!r} (full car) at {SPEED:g} m/s, "
        f"dt = {DT:g} s; times are medians "
        "(ratios are peer / ridelab)\n"
    )
    header = ["benchmark", "ridelab", "peer", "speed-up", "max rel. diff", "target", "met"]
    rows = [[getattr(r, k) for k in Row.__dataclass_fields__] for r in report.rows]
    print(markdown([header, *rows]))
    for title, table in report.details.items():
        if len(table) > 1:
            print(f"\n### {title}\n")
            print(markdown(table))
    for note in report.notes:
        print(f"\nNote: {note}")
    print("\n### Run conditions (CPU use in cores, averaged over each section)\n")
    print(
        markdown(
            [
                ["section", "wall time", "this benchmark", "other processes", "steal"],
                *report.conditions,
            ]
        )
    )
    if args.json:
        report.raw["conditions"] = report.conditions
        report.raw["machine"] = machine(start_blas)
        report.raw["load"] = [load_start, load_end]
        args.json.write_text(json.dumps(report.raw, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
