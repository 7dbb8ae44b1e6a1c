"""Linear time simulation, exact for piecewise-linear road inputs.

The model is put in its displacement-input form (see
:mod:`ridelab.analysis._discrete`) and discretised once with a first-order
hold through the matrix exponential. The recurrence is stepped in real modal
coordinates (2 x 2 blocks, a few flops a state and step) by a compiled kernel,
or with the dense matrix when the modal basis is ill-conditioned. The road
forcing and the outputs are matrix products, computed block by block of time
steps while the block's states are in cache, straight into the returned array.
The result equals ``scipy.signal.lsim`` (``interp=True``) on the same system
and input to rounding, at a fraction of the cost.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._compat import renamed, warn_renamed
from .._errors import ModelError, ParameterError, unknown_name
from .._io import write_table
from ..models._linear import LinearModel
from ..models._stack import FirstOrderForm, LinearStack
from ..roads._wheel_inputs import RoadInput
from ._discrete import (
    DisplacementInputSystem,
    Recurrence,
    blas_one_thread,
    discretize_foh,
    displacement_input_form,
    foh_matrices,
    recurrence_form,
)
from ._kernels import LANES, batch_kernel, dense_recurrence, modal_recurrence
from ._modal import ModalAnalysis, modal_analysis

__all__ = [
    "BatchResult",
    "InitialState",
    "RoadInput",
    "SimulationResult",
    "check_time_step",
    "default_time_step",
    "mode_initial_state",
    "simulate",
    "simulate_batch",
    "simulate_stack",
    "time_grid",
]

FloatArray = NDArray[np.float64]

#: The fewest samples per period of the fastest mode a simulation accepts.
SAMPLES_PER_PERIOD = 10

#: Time steps per block of the forcing, recurrence and output products: the block's forcing,
#: states and outputs (1.2 MiB for the full car) stay in the L2 cache between the three.
_BLOCK = 2048


def time_grid(duration: float, dt: float) -> FloatArray:
    """Uniform time samples ``0, dt, ..., duration`` [s].

    Raises
    ------
    ParameterError
        If ``duration`` or ``dt`` is not positive and finite, or ``dt > duration``.
    """
    for name, value in (("duration", duration), ("dt", dt)):
        if not (np.isfinite(value) and value > 0):
            raise ParameterError(name, f"{value:g} s must be positive")
    if dt > duration:
        raise ParameterError("dt", f"{dt:g} s exceeds the duration {duration:g} s")
    steps = int(np.floor(duration / dt + 1e-9))
    return np.arange(steps + 1) * dt


def _uniform_step(time: FloatArray) -> float:
    time = np.asarray(time, dtype=float)
    if time.ndim != 1 or time.size < 2:
        raise ParameterError("time", "needs at least two samples")
    # three passes over the grid (it can hold millions of samples): the steps, their extremes
    steps = np.diff(time)
    low, high = float(steps.min()), float(steps.max())
    dt = float(time[-1] - time[0]) / steps.size
    if not (np.isfinite(time[0]) and np.isfinite(low) and np.isfinite(high) and dt > 0):
        raise ParameterError("time", "must be finite and increasing")
    if max(high - dt, dt - low) > 1e-9 * max(dt, abs(time[-1])):
        raise ParameterError("time", "samples must be uniformly spaced")
    return dt


def _fastest(model: LinearModel) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(model.state_space(outputs=()).A))))


def default_time_step(model: LinearModel, preferred: float = 1e-3) -> float:
    """Return ``preferred`` [s], or the largest 1-2-5 step below it that resolves every mode.

    The step resolves a mode when it gives at least ``2 * SAMPLES_PER_PERIOD``
    samples a period of the fastest mode.
    """
    omega = _fastest(model)
    if omega == 0:
        return preferred
    limit = 2.0 * np.pi / (2 * SAMPLES_PER_PERIOD * omega)
    if preferred <= limit:
        return preferred
    exponent = np.floor(np.log10(limit))
    for mantissa in (5.0, 2.0, 1.0):
        if mantissa * 10**exponent <= limit:
            return float(mantissa * 10**exponent)
    return float(10**exponent)


def check_time_step(model: LinearModel, dt: float) -> None:
    """Reject a time step too coarse to resolve the model's fastest mode.

    Requires ``dt <= 2 pi / (SAMPLES_PER_PERIOD * w_max)`` with ``w_max`` the
    largest ``|lambda|`` of the state matrix [rad/s].

    Raises
    ------
    ParameterError
        Naming the fastest mode's frequency and the largest acceptable step.
    """
    _check_omega(_fastest(model), dt)


def _check_omega(omega: float, dt: float) -> None:
    """Raise the :func:`check_time_step` error if ``dt`` cannot resolve ``omega`` [rad/s]."""
    if omega == 0:
        return
    limit = 2.0 * np.pi / (SAMPLES_PER_PERIOD * omega)
    if dt > limit * (1 + 1e-12):
        raise ParameterError(
            "dt",
            f"{dt:g} s is too coarse: the fastest mode ({omega / (2 * np.pi):.4g} Hz) needs "
            f"dt <= {limit:.4g} s ({SAMPLES_PER_PERIOD} samples a period)",
        )


def fastest_bound(M: FloatArray, C: FloatArray, K: FloatArray) -> FloatArray:
    """Return an upper bound on the largest ``|lambda|`` [rad/s] of each of stacked models.

    With ``M`` positive definite and ``C``, ``K`` positive semi-definite (as every model
    is), an eigenvalue with mode ``x`` solves ``lambda^2 m + lambda c + k = 0``, with the
    Rayleigh quotients ``m = x*Mx``, ``c = x*Cx``, ``k = x*Kx`` real and ``c, k >= 0``:
    complex roots have ``|lambda|^2 = k / m``, real ones lie in ``[-c / m, 0]``. Hence
    ``|lambda| <= max(sqrt(k_max), c_max)``, the largest generalised eigenvalues of
    ``(K, M)`` and ``(C, M)``: symmetric problems, much cheaper than the full spectrum.
    """
    L = np.linalg.cholesky(M)

    def largest(S: FloatArray) -> FloatArray:
        half = np.linalg.solve(L, S)  # L^-1 S
        symmetric = np.linalg.solve(L, np.swapaxes(half, -1, -2))  # L^-1 S L^-T
        return np.linalg.eigvalsh(symmetric)[..., -1]

    return np.maximum(np.sqrt(np.maximum(largest(K), 0.0)), largest(C))


def _check_batch_time_step(stack: LinearStack, form: FirstOrderForm, dt: float) -> None:
    """Check ``dt`` against every model's fastest mode: by the bound, exactly if that fails."""
    bound = float(np.max(fastest_bound(stack.M, stack.C, stack.K)))
    if dt * SAMPLES_PER_PERIOD * bound > 2.0 * np.pi:
        # the bound may be loose: the exact spectrum decides, and names the mode
        _check_omega(float(np.max(np.abs(np.linalg.eigvals(form.A)))), dt)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Output channels of a time simulation.

    Attributes
    ----------
    time
        ``(N,)`` [s].
    outputs
        ``(p, N)``, one row per channel, SI units.
    output_labels, output_units
        Labels and SI units of the rows (formerly ``channels`` and ``units``).
    """

    time: FloatArray
    outputs: FloatArray
    output_labels: tuple[str, ...]
    output_units: tuple[str, ...]

    channels = renamed("output_labels")
    units = renamed("output_units")

    def __getitem__(self, label: str) -> FloatArray:
        """Return the samples of channel ``label``."""
        try:
            return self.outputs[self.output_labels.index(label)]
        except ValueError:
            raise ModelError(unknown_name("channel", label, self.output_labels)) from None

    @property
    def dt(self) -> float:
        """Time step [s]."""
        return float(self.time[1] - self.time[0])

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame` with a ``time`` column and one per channel."""
        import pandas as pd  # heavy: only when a table is asked for

        frame = pd.DataFrame(self.outputs.T, columns=list(self.output_labels))
        frame.insert(0, "time", self.time)
        return frame

    def write(self, path: str | Path) -> Path:
        """Write the result as CSV (full precision) or Parquet, by the file's suffix.

        The file is written to a temporary name and renamed, so a failure leaves
        no partial file.
        """
        return write_table(self.to_dataframe(), path)


@dataclass(frozen=True, eq=False)
class InitialState:
    """Initial displacements and rates from static equilibrium.

    Attributes
    ----------
    q0, qdot0
        ``(n_dof,)`` displacements [m, rad] and rates [m/s, rad/s].
    coordinates
        Their labels.
    """

    q0: FloatArray
    qdot0: FloatArray
    coordinates: tuple[str, ...]

    def __iter__(self) -> Iterator[FloatArray]:
        """Unpack as ``q0, qdot0`` (the former tuple; use the attributes)."""
        warn_renamed("mode_initial_state returns an InitialState: use .q0 and .qdot0")
        return iter((self.q0, self.qdot0))

    def to_dataframe(self) -> Any:
        """Return a :class:`pandas.DataFrame` indexed by coordinate, columns ``q0``, ``qdot0``."""
        import pandas as pd  # heavy: only when a table is asked for

        return pd.DataFrame(
            {"q0": self.q0, "qdot0": self.qdot0},
            index=pd.Index(self.coordinates, name="coordinate"),
        )


def mode_initial_state(
    model: LinearModel, number: int, amplitude: float = 0.01, *, modes: ModalAnalysis | None = None
) -> InitialState:
    """Return initial displacements along undamped mode ``number`` (1 = lowest), at rest.

    Parameters
    ----------
    model
        The model.
    number
        Mode number, 1-based, ascending by undamped frequency.
    amplitude
        Value of the largest shape component [m or rad].
    modes
        The model's :class:`~ridelab.ModalAnalysis`, if the caller already has it.

    Returns
    -------
    InitialState
        Displacements along the mode's shape and zero rates, ``(n_dof,)`` each.
    """
    undamped = (modal_analysis(model) if modes is None else modes).undamped
    if not 1 <= number <= len(undamped):
        raise ParameterError(
            "initial_mode", f"{number} is not a mode number; expected 1 to {len(undamped)}"
        )
    shape = undamped[number - 1].normalized_shape()
    return InitialState(amplitude * shape, np.zeros(model.n_dof), model.coordinates)


@dataclass(frozen=True, eq=False)
class _Prepared:
    """A model's displacement-input form, checked against the time grid and the road."""

    system: DisplacementInputSystem
    time: FloatArray
    dt: float
    #: ``r`` and ``r'`` at the tyres, ``(m, N)`` (the road's own arrays, or zeros).
    elevation: FloatArray
    rate: FloatArray
    #: ``np.linalg.eig(system.A)``.
    eigenvalues: NDArray[np.complex128]
    eigenvectors: NDArray[np.complex128]


def _prepare(
    model: LinearModel,
    time: ArrayLike,
    road: RoadInput | None,
    outputs: Sequence[str] | None,
) -> _Prepared:
    time, dt, elevation, rate = _road_arrays(model.inputs, time, road)
    system = displacement_input_form(model, outputs)
    # one eigendecomposition serves the time-step check and the modal recurrence
    eigenvalues, eigenvectors = np.linalg.eig(system.A)
    _check_omega(float(np.max(np.abs(eigenvalues))), dt)
    return _Prepared(system, time, dt, elevation, rate, eigenvalues, eigenvectors)


def _road_arrays(
    inputs: tuple[str, ...], time: ArrayLike, road: RoadInput | None
) -> tuple[FloatArray, float, FloatArray, FloatArray]:
    """Return the time grid, its step, and ``r`` and ``r'`` at the tyres ``(m, N)``, checked.

    The road's own arrays, or read-only zeros without a road.
    """
    time = np.asarray(time, dtype=float)
    dt = _uniform_step(time)
    if road is None:
        elevation = np.zeros((len(inputs), time.size))
        # read-only like a road's arrays: the compiled kernels then need one signature, not two
        elevation.setflags(write=False)
        return time, dt, elevation, elevation
    if road.inputs != inputs:
        raise ModelError(f"road inputs {road.inputs} do not match the model's {inputs}")
    if road.time.shape != time.shape or np.max(np.abs(road.time - time)) > 1e-9 * dt:
        raise ModelError("the road input is sampled at other times than the simulation")
    return time, dt, road.elevation, road.rate


def simulate(
    model: LinearModel,
    time: ArrayLike,
    road: RoadInput | None = None,
    *,
    q0: ArrayLike | None = None,
    qdot0: ArrayLike | None = None,
    outputs: Sequence[str] | None = None,
    threads: int | None = None,
) -> SimulationResult:
    """Simulate a linear model from an initial state, under road input, or both.

    Parameters
    ----------
    model
        The linear model.
    time
        Uniform sample times [s], shape ``(N,)``, e.g. from :func:`time_grid`.
    road
        Road input at the tyres (zero if omitted), e.g. from
        :func:`ridelab.wheel_inputs`.
    q0, qdot0
        Initial displacements and rates from static equilibrium, shape ``(n_dof,)``
        (zero if omitted).
    outputs
        Channel labels to compute, all if omitted.
    threads
        1: all in the calling thread; 2: a second thread computes the outputs
        beside the recurrence (the same result, 1.3-1.6 times faster for the half
        and full car with all channels). The default is 2 for records of more than
        ``4 * 2048`` steps with at least as many channels as states and inputs, when
        the process may run on two or more CPUs, else 1. Pass 1 where the caller
        already keeps every core busy (e.g. one simulation per core).

    Returns
    -------
    SimulationResult
        Outputs at the sample times.

    Notes
    -----
    Exact (to rounding) for road inputs linear between samples: the state
    equation is discretised with a first-order hold through the matrix
    exponential. Between samples the road is taken as the straight line through
    its samples, and outputs with a feedthrough of the road rate use the rate
    given in ``road``.

    Examples
    --------
    >>> from ridelab import build_model, load_vehicle
    >>> model = build_model(load_vehicle("ctms-bus"))
    >>> result = simulate(model, time_grid(5.0, 1e-3), q0=[0.01, 0.0])
    >>> round(float(result["body.bounce"][0]), 6)
    0.01
    """
    # small matrices and thin products: a second BLAS thread only adds latency (and stalls
    # when the other core is busy), so the whole call runs BLAS on one thread
    if threads is not None and threads not in (1, 2):
        raise ParameterError("threads", f"{threads!r} is not 1 or 2")
    with blas_one_thread():
        return _simulate(model, time, road, q0, qdot0, outputs, threads)


def _simulate(
    model: LinearModel,
    time: ArrayLike,
    road: RoadInput | None,
    q0: ArrayLike | None,
    qdot0: ArrayLike | None,
    outputs: Sequence[str] | None,
    threads: int | None,
) -> SimulationResult:
    prepared = _prepare(model, time, road, outputs)
    system, U = prepared.system, prepared.elevation
    n = model.n_dof
    q0 = np.zeros(n) if q0 is None else np.asarray(q0, dtype=float)
    qdot0 = np.zeros(n) if qdot0 is None else np.asarray(qdot0, dtype=float)
    if q0.shape != (n,) or qdot0.shape != (n,):
        raise ModelError(f"initial displacements and rates need shape ({n},)")
    x0 = np.concatenate([q0, qdot0 - system.G @ U[:, 0]])
    discrete = discretize_foh(system.A, system.B, prepared.dt)
    form = recurrence_form(discrete, prepared.eigenvalues, prepared.eigenvectors)
    # the r' term only where an output has it (accelerations and forces of road-side dampers)
    rate = prepared.rate if road is not None and np.any(system.Ey) else None
    if threads is None:
        # the helper pays when the outputs are most of the work, and then the states it needs
        # kept (n + m or n + 2 m columns a step) are no larger than the outputs
        wide = len(system.outputs) >= system.n_states + 2 * model.n_inputs
        threads = 2 if wide and U.shape[1] > 4 * _BLOCK and _usable_cpus() > 1 else 1
    Y = _step(system, form, x0, U, rate, threads)
    Y.setflags(write=False)
    prepared.time.setflags(write=False)
    return SimulationResult(prepared.time, Y, system.outputs, system.units)


def _step(
    system: DisplacementInputSystem,
    form: Recurrence,
    x0: FloatArray,
    U: FloatArray,
    rate: FloatArray | None,
    threads: int = 1,
) -> FloatArray:
    """Return the outputs ``(p, N)`` (a view of a time-major array) from ``x[0] = x0``.

    ``U`` ``(m, N)`` holds the inputs, and ``rate`` their rates ``r'``, or ``None``
    if no output has an ``r'`` term. Block by block of time steps: one product
    writes the forcing ``Gamma u`` and the inputs ``u`` side by side into the
    block's rows of ``[z, u, u']``, the recurrence (compiled) overwrites the
    forcing with the states, and the outputs ``[z, u, u'] [Cy T, Cy offset + Dy,
    Ey]^T`` are written into their rows of the result.

    With ``threads=2`` a second thread computes the outputs of the blocks the
    recurrence has finished, while it goes on; once the recurrence is done, this
    thread takes the remaining blocks from the end. The outputs (and the first
    touch of the fresh result's pages) are most of the work, so the call takes
    a little more than half as long.
    """
    stepper = _Stepper(system, form, x0, U, rate)
    if threads < 2 or stepper.n_blocks < 2:
        return stepper.serial()
    return stepper.threaded()


class _Stepper:
    """The block-by-block work of :func:`_step`: forcing, recurrence and outputs of a block."""

    def __init__(
        self,
        system: DisplacementInputSystem,
        form: Recurrence,
        x0: FloatArray,
        U: FloatArray,
        rate: FloatArray | None,
    ) -> None:
        self.form, self.U, self.rate = form, U, rate
        self.n, (self.m, self.N) = form.T.shape[0], U.shape
        G = np.hstack(
            [system.Cy @ form.T, system.Cy @ form.offset + system.Dy]
            + ([system.Ey] if rate is not None else [])
        )
        self.width = G.shape[1]
        # time-major: each block's outputs are one contiguous stretch of memory
        self.Y = np.empty((self.N, G.shape[0]))
        self.G_T = np.ascontiguousarray(G.T)
        self.block = min(_BLOCK, self.N)
        self.n_blocks = -(-self.N // self.block)
        self.forcing = np.hstack([form.Gamma.T, np.eye(self.m)])
        self.z0 = form.initial_state(x0, U[:, 0])

    def span(self, b: int) -> tuple[int, int]:
        """Return the first and one-past-last step of block ``b``."""
        return b * self.block, min((b + 1) * self.block, self.N)

    def fill(self, b: int, rows: FloatArray) -> None:
        """Write block ``b``'s ``[w, u, u']`` into ``rows`` (one per step of the block)."""
        start, stop = self.span(b)
        n, m = self.n, self.m
        np.matmul(self.U[:, start:stop].T, self.forcing, out=rows[:, : n + m])
        if self.rate is not None:
            rows[:, n + m :] = self.rate[:, start:stop].T
        if b == 0:
            rows[0, :n] = self.z0

    def recur(self, rows: FloatArray) -> None:
        """Overwrite the forcing of ``rows[1:]`` with the states, from the state ``rows[0]``."""
        if self.form.modal:
            modal_recurrence(self.form.pairs, self.form.reals, rows)
        else:
            dense_recurrence(self.form.Phi, rows)

    def serial(self) -> FloatArray:
        """Return the outputs ``(p, N)``, one block of ``[z, u, u']`` at a time."""
        # the state before the block in row 0
        Z = np.empty((self.block + 1, self.width))
        for b in range(self.n_blocks):
            start, stop = self.span(b)
            rows = Z[1 : stop - start + 1]
            self.fill(b, rows)
            self.recur(rows if b == 0 else Z[: stop - start + 1])
            np.matmul(rows, self.G_T, out=self.Y[start:stop])
            Z[0] = Z[stop - start]
        return self.Y.T

    def threaded(self) -> FloatArray:
        """Return the outputs ``(p, N)``, a helper thread computing them behind the recurrence."""
        # [z, u, u'] of every step: the helper thread reads blocks behind the recurrence
        Z = np.empty((self.N, self.width))

        def output(b: int) -> None:
            start, stop = self.span(b)
            np.matmul(Z[start:stop], self.G_T, out=self.Y[start:stop])

        blocks = _Blocks(self.n_blocks)
        helper = None
        try:
            try:
                helper = _helper().submit(blocks.drain_front, output)
            except RuntimeError:  # the interpreter is shutting down: no new threads
                pass
            for b in range(self.n_blocks):
                start, stop = self.span(b)
                self.fill(b, Z[start:stop])
                self.recur(Z[max(start - 1, 0) : stop])
                blocks.finished(b)
            while (b := blocks.take_back()) is not None:
                output(b)
        finally:
            blocks.stop()
            # not started (the helper thread is busy with another call): nothing to wait for
            if helper is not None and not helper.cancel():
                helper.result()
        return self.Y.T


class _Blocks:
    """Hands out the blocks whose outputs are due, from the front and from the back."""

    def __init__(self, count: int) -> None:
        self._ready = 0
        self._front = 0
        self._back = count
        self._stopped = False
        self._condition = threading.Condition()

    def finished(self, block: int) -> None:
        """Record that the recurrence has finished ``block`` (in order)."""
        with self._condition:
            self._ready = block + 1
            self._condition.notify()

    def stop(self) -> None:
        """Hand out nothing more (the call is done, or failed)."""
        with self._condition:
            self._stopped = True
            self._condition.notify()

    def drain_front(self, output: Callable[[int], None]) -> None:
        """Compute the outputs of the lowest blocks not yet taken, as they are finished."""
        while True:
            with self._condition:
                if self._stopped or self._front >= self._back:
                    return
                block = self._front
                self._front += 1
                while self._ready <= block and not self._stopped:
                    self._condition.wait()
                if self._ready <= block:
                    # stopped before the block was finished: the call failed
                    return
            output(block)

    def take_back(self) -> int | None:
        """Take the highest block not yet taken (all finished), or ``None``."""
        with self._condition:
            if self._front >= self._back:
                return None
            self._back -= 1
            return self._back


def _usable_cpus() -> int:
    """CPUs this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


_HELPER_LOCK = threading.Lock()
_helpers: dict[int, ThreadPoolExecutor] = {}


def _helper() -> ThreadPoolExecutor:
    """Return the thread that computes outputs beside the recurrence (made on first use).

    What it buys is measured in ``benchmarks/README.md`` (section 1: the default against
    ``threads=1``, 1.3-1.6 times faster on 1e5 steps of the half and full car with all
    outputs); the default takes it only where the outputs outweigh the states.

    One per process: a child forked after a call makes its own (a fork copies the
    executor but not its thread).
    """
    pid = os.getpid()
    with _HELPER_LOCK:
        executor = _helpers.get(pid)
        if executor is None:
            _helpers.clear()
            executor = _helpers[pid] = ThreadPoolExecutor(
                max_workers=1, thread_name_prefix="ridelab-simulate"
            )
        return executor


@dataclass(frozen=True, eq=False)
class BatchResult:
    """RMS and peak of each output channel for each variant of a batch.

    Attributes
    ----------
    rms, peak
        ``(n_variants, p)``: root mean square and maximum absolute value over
        the record.
    outputs
        ``(n_variants, p, N)`` when stored, else ``None``.
    time
        ``(N,)`` [s].
    output_labels, output_units
        Labels and SI units (formerly ``channels`` and ``units``).
    """

    rms: FloatArray
    peak: FloatArray
    outputs: FloatArray | None
    time: FloatArray
    output_labels: tuple[str, ...]
    output_units: tuple[str, ...]

    channels = renamed("output_labels")
    units = renamed("output_units")

    def to_dataframe(self) -> Any:
        """Return a pandas DataFrame, a row per variant: ``rms.<label>``, ``peak.<label>``."""
        import pandas as pd  # heavy: only when a table is asked for

        columns = {f"rms.{label}": self.rms[:, i] for i, label in enumerate(self.output_labels)}
        columns |= {f"peak.{label}": self.peak[:, i] for i, label in enumerate(self.output_labels)}
        return pd.DataFrame(columns, index=pd.RangeIndex(len(self.rms), name="variant"))


def _chunked(arrays: FloatArray, n_chunks: int) -> FloatArray:
    """Rearrange ``(n_variants, ...)`` into ``(chunk, ..., LANES)``, padding with the last."""
    arrays = np.asarray(arrays)
    pad = n_chunks * LANES - arrays.shape[0]
    stacked = np.concatenate([arrays, np.repeat(arrays[-1:], pad, axis=0)]) if pad else arrays
    shape = stacked.shape[1:]
    return np.ascontiguousarray(np.moveaxis(stacked.reshape(n_chunks, LANES, *shape), 1, -1))


def simulate_batch(
    models: Sequence[LinearModel],
    time: ArrayLike,
    road: RoadInput | None = None,
    *,
    q0: ArrayLike | None = None,
    outputs: Sequence[str] | None = None,
    store: bool = False,
) -> BatchResult:
    """Simulate many variants of one model structure under the same road, in one call.

    Parameters
    ----------
    models
        Models with the same coordinates, inputs and channels (e.g. one template
        with different parameters).
    time
        Uniform sample times [s], shape ``(N,)``.
    road
        Road input shared by every variant (zero if omitted).
    q0
        Initial displacements, ``(n_dof,)`` for all or ``(n_variants, n_dof)``;
        the variants start at rest.
    outputs
        Channel labels, all if omitted.
    store
        Keep every trajectory (``n_variants x p x N`` floats) besides RMS and peak.

    Returns
    -------
    BatchResult
    """
    if not models:
        raise ParameterError("models", "the batch is empty")
    first = models[0]
    for model in models[1:]:
        if (
            model.coordinates != first.coordinates
            or model.inputs != first.inputs
            or model.channel_labels != first.channel_labels
        ):
            raise ModelError(
                "every model of a batch needs the same coordinates, inputs and channels"
            )
    return simulate_stack(LinearStack.from_models(models, outputs), time, road, q0=q0, store=store)


def simulate_stack(
    stack: LinearStack,
    time: ArrayLike,
    road: RoadInput | None = None,
    *,
    q0: ArrayLike | None = None,
    store: bool = False,
) -> BatchResult:
    """Simulate stacked variants of one model under the same road: :func:`simulate_batch`'s core.

    Parameters
    ----------
    stack
        The variants' linear forms and output rows.
    time, road, q0, store
        As :func:`simulate_batch`.

    Returns
    -------
    BatchResult
    """
    time_array, dt, U, Ud = _road_arrays(stack.inputs, time, road)
    form = stack.first_order()
    _check_batch_time_step(stack, form, dt)
    Phi_all, F0_all, F1_all = foh_matrices(form.A, form.B, dt)
    n_var, n, N = len(stack), stack.n_dof, time_array.size
    q_init = (
        np.zeros((n_var, n)) if q0 is None else np.broadcast_to(np.asarray(q0, float), (n_var, n))
    )
    x0 = np.concatenate([q_init, -(form.G @ U[:, 0])], axis=1)
    n_chunks = -(-n_var // LANES)
    Phi = _chunked(Phi_all, n_chunks)
    F0 = _chunked(F0_all, n_chunks)
    F1 = _chunked(F1_all, n_chunks)
    Cv, c_ptr, c_col = _sparse_rows(form.C, n_chunks)
    Dv, d_ptr, d_col = _sparse_rows(np.concatenate([form.D, form.E], axis=2), n_chunks)
    X0 = _chunked(x0, n_chunks)
    p = len(stack.outputs)
    sumsq = np.empty((n_chunks, p, LANES))
    peak = np.empty((n_chunks, p, LANES))
    Y = np.empty((n_chunks, p, N, LANES)) if store else np.empty((1, 1, 1, LANES))
    batch_kernel(Phi, F0, F1, Cv, c_ptr, c_col, Dv, d_ptr, d_col, X0, U, Ud, sumsq, peak, Y, store)

    def unchunk(array: FloatArray) -> FloatArray:
        moved = np.moveaxis(array, -1, 1)
        return moved.reshape(n_chunks * LANES, *moved.shape[2:])[:n_var]

    rms = np.sqrt(unchunk(sumsq) / N)
    stored = np.ascontiguousarray(unchunk(Y)) if store else None
    return BatchResult(
        rms=rms,
        peak=unchunk(peak),
        outputs=stored,
        time=time_array,
        output_labels=stack.outputs,
        output_units=stack.output_units,
    )


def _sparse_rows(
    stack: FloatArray, n_chunks: int
) -> tuple[FloatArray, NDArray[np.int64], NDArray[np.int64]]:
    """Return the entries of a ``(V, p, q)`` stack nonzero in any variant, row by row (CSR).

    Returns the values chunked ``(chunk, nnz, LANES)``, the row pointers ``(p + 1,)`` and the
    column of each entry ``(nnz,)``.
    """
    rows, cols = np.nonzero(np.any(stack != 0.0, axis=0))  # row-major order
    pointers = np.searchsorted(rows, np.arange(stack.shape[1] + 1)).astype(np.int64)
    return _chunked(stack[:, rows, cols], n_chunks), pointers, cols.astype(np.int64)
