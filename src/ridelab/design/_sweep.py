"""Design sweeps: chunks of designs evaluated vectorised, on Dask, written chunk by chunk.

Evaluation
    :func:`evaluate_chunk` evaluates one chunk of a spec's designs in one go: the
    variants' matrices from one :class:`~ridelab.analysis._ride_batch.VariantFamily`
    (built once per process and spec), one batched eigendecomposition for the modes and
    the pole-residue forms, the frequency-domain ride metrics of every random-road
    scenario and speed (:func:`~ridelab.analysis._ride_batch.evaluate_ride`), and the
    time-domain peaks of every profile scenario (:func:`ridelab.simulate_batch`).

Execution
    :func:`run_sweep` submits one task per chunk to a Dask cluster (a
    ``distributed.LocalCluster`` of worker processes by default, or an existing scheduler
    by address) and collects them with ``as_completed``. A task carries its spec and its
    designs by value, so that the scheduler can rerun it anywhere: when a worker dies,
    Dask reschedules the tasks it held on the others.

Results and exactly-once
    The results are a Parquet dataset: a folder (``results.parquet``) of one file per
    chunk, ``part-000000.parquet`` ..., each holding the design ids, parameters, metrics
    and a ``feasible`` flag of its chunk, and in its metadata the spec's text, its digest
    and the ridelab version. Only this process writes, and each part is written to a
    temporary file and renamed into place: a part is there whole or not at all. A chunk
    is written once, under a name fixed by its index, however many times a task ran; a
    resumed sweep (``resume=True``, the same spec) skips the chunks whose parts exist.
    ``pandas.read_parquet(folder)`` reads the whole table; :func:`read_results` also sorts
    it by design id.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._errors import ParameterError, RidelabError
from .._io import atomic_write
from .._version import __version__
from ..analysis._frequency import pole_residue_form
from ..analysis._ride import modal_metrics
from ..analysis._ride_batch import VariantFamily, evaluate_ride
from ..analysis._simulate import simulate_stack, time_grid
from ..models._stack import LinearStack
from ..roads._wheel_inputs import wheel_inputs
from ._spec import SweepSpec, design_table, feasible, speed_label

# pyarrow, pandas, dask, distributed and rich are imported in the functions that use them:
# each is heavy, and what a worker runs (evaluate_chunk) needs none of them

__all__ = [
    "SweepInterruptedError",
    "SweepSummary",
    "evaluate_chunk",
    "evaluate_designs",
    "read_metadata",
    "read_results",
    "run_sweep",
]

FloatArray = NDArray[np.float64]

#: Seconds to wait for a scheduler named by address.
CONNECT_TIMEOUT = 5.0
_PART = "part-{:06d}.parquet"
_METADATA_KEY = b"ridelab.sweep"


class SweepInterruptedError(RidelabError):
    """A sweep stopped by an interrupt (SIGINT); the chunks written so far are kept.

    Attributes
    ----------
    written, total
        Chunks in the results, and in the sweep.
    out
        The results folder.
    """

    def __init__(self, written: int, total: int, out: Path) -> None:
        self.written, self.total, self.out = written, total, out
        super().__init__(
            f"interrupted: {written} of {total} chunks are in {out}; "
            "run the same command with --resume to finish"
        )


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did.

    Attributes
    ----------
    out
        The results folder.
    n_designs, n_chunks
        Designs and chunks in the sweep.
    skipped
        Chunks already in the results (``resume``).
    evaluated
        Chunks evaluated by this run.
    """

    out: Path
    n_designs: int
    n_chunks: int
    skipped: int
    evaluated: int

    def to_dataframe(self) -> Any:
        """Return the sweep's results as a :class:`pandas.DataFrame` (read from ``out``)."""
        return read_results(self.out)


#: Families by spec digest, kept per process: a worker builds each once.
_FAMILIES: dict[str, Any] = {}


def _family(spec: SweepSpec) -> Any:
    family = _FAMILIES.get(spec.digest)
    if family is None:
        if len(_FAMILIES) >= 4:
            _FAMILIES.pop(next(iter(_FAMILIES)))
        family = _FAMILIES[spec.digest] = VariantFamily.build(spec.base, spec.names, seat=spec.seat)
    return family


def evaluate_designs(spec: SweepSpec, values: FloatArray) -> dict[str, FloatArray]:
    """Return every metric column of a spec for the designs ``values`` ``(V, P)`` [SI].

    Returns
    -------
    dict
        Column name (:func:`ridelab.design._spec.metric_columns`) to ``(V,)`` values.
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    family = _family(spec)
    stack = family.stack(values)
    forms = pole_residue_form(stack.first_order())
    columns: dict[str, FloatArray] = {}
    static: FloatArray | None = None
    for scenario in spec.scenarios:
        if scenario.kind == "random":
            batch = evaluate_ride(
                family,
                values,
                scenario.road.spectrum,
                scenario.speeds,
                travel=spec.travel,
                weighting=spec.weighting,
                tracks=scenario.road.tracks,
                stack=stack,
                forms=forms,
            )
            metrics = batch.columns()
            for s, speed in enumerate(scenario.speeds):
                for name, data in metrics.items():
                    columns[f"{scenario.name}/{speed_label(speed)}/{name}"] = data[:, s]
        else:
            if static is None:  # the designs' static tyre loads, once for every profile
                static = stack.static_outputs()[:, 1 + len(family.corners) :]
            for speed in scenario.speeds:
                peaks = _peaks(family, stack, values, static, scenario, speed)
                for name, data in peaks.items():
                    columns[f"{scenario.name}/{speed_label(speed)}/{name}"] = data
    if "modal" in spec.metrics:
        for name, data in modal_metrics(forms, family.origin.n_dof).items():
            columns[f"modal/{name}"] = data
    return columns


def _peaks(
    family: Any,
    stack: LinearStack,
    values: FloatArray,
    static: FloatArray,
    scenario: Any,
    speed: float,
) -> dict[str, FloatArray]:
    """Return the time-domain peaks of a profile scenario at one speed, ``(V,)`` each.

    ``stack`` holds the designs ``values`` on the ride channels, ``static`` each design's
    static tyre loads ``(V, corners)`` [N].
    """
    t = time_grid(scenario.duration, scenario.dt)
    peak = np.empty((len(stack), len(family.outputs)))
    # designs that put the tyres at different places see different inputs: group them
    lags = np.round(stack.input_lags(), 12)
    for key in np.unique(lags, axis=0):
        rows = np.flatnonzero(np.all(lags == key, axis=1))
        road = wheel_inputs(family.model(values[rows[0]]), scenario.road, speed, t)
        peak[rows] = simulate_stack(stack.take(rows), t, road).peak
    c = len(family.corners)
    data = {"peak_acceleration": peak[:, 0]}
    for i, corner in enumerate(family.corners):
        data[f"peak_suspension_deflection.{corner}"] = peak[:, 1 + i]
    for i, corner in enumerate(family.corners):
        data[f"peak_dynamic_tire_load_ratio.{corner}"] = peak[:, 1 + c + i] / static[:, i]
    return data


def evaluate_chunk(
    spec: SweepSpec, ids: NDArray[np.int64], values: FloatArray
) -> dict[str, NDArray[Any]]:
    """Return the results of one chunk: ids, parameters, metrics and ``feasible``.

    Parameters
    ----------
    spec
        The sweep.
    ids
        Design ids ``(V,)``.
    values
        Their parameters ``(V, P)`` [SI].

    Returns
    -------
    dict
        Column name to ``(V,)`` array, in the results' column order: ``design_id``, the
        parameters, the metrics (:func:`ridelab.design._spec.metric_columns`), ``feasible``.
    """
    data: dict[str, NDArray[Any]] = {"design_id": np.asarray(ids, dtype=np.int64)}
    for j, name in enumerate(spec.names):
        data[name] = np.ascontiguousarray(values[:, j])
    data.update(evaluate_designs(spec, values))
    data["feasible"] = feasible(data, spec.constraints)
    return data


def _metadata(spec: SweepSpec) -> dict[bytes, bytes]:
    info = {
        "ridelab_version": __version__,
        "spec_digest": spec.digest,
        "n_designs": spec.n_designs,
        "chunk_size": spec.chunk_size,
        "n_chunks": spec.n_chunks,
        "parameters": list(spec.names),
        "vehicle": spec.vehicle,
    }
    return {
        _METADATA_KEY: json.dumps(info).encode(),
        b"ridelab.spec": spec.text.encode(),
        b"ridelab.version": __version__.encode(),
    }


def _write_part(
    out: Path, chunk: int, columns: dict[str, NDArray[Any]], metadata: dict[bytes, bytes]
) -> Path:
    """Write one chunk's part atomically (temporary file, rename)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table(columns).replace_schema_metadata(metadata)
    # No fsync: it costs the writing process about 20 ms of CPU a part here, taken from the
    # workers. The rename alone makes a part whole or absent for any end of this process
    # (SIGINT, SIGKILL); after an OS crash a part may be torn, which resume detects (no
    # Parquet footer) and evaluates again. No dictionary encoding: the metrics are floats
    # that never repeat, and trying it tripled the write's CPU (8.6 against 2.8 ms a part of
    # 2500 designs).
    return atomic_write(
        out / _PART.format(chunk),
        lambda temporary: pq.write_table(table, temporary, use_dictionary=False),
    )


def _written(out: Path, spec: SweepSpec) -> set[int]:
    """Return the chunks whose parts are in ``out``, checking they belong to ``spec``."""
    import pyarrow.parquet as pq

    done = set()
    for part in sorted(out.glob("part-*.parquet")):
        try:
            metadata = pq.read_schema(part).metadata or {}
        except (OSError, ValueError):  # torn by an OS crash (no footer): evaluate it again
            part.unlink()
            continue
        try:
            chunk = int(part.stem.removeprefix("part-"))
            info = json.loads(metadata[_METADATA_KEY])
        except (ValueError, KeyError):
            raise ParameterError(
                "out", f"{str(out)!r}: {part.name} is not a part of a ridelab sweep"
            ) from None
        if info.get("spec_digest") != spec.digest:
            raise ParameterError(
                "out",
                f"{str(out)!r} holds a sweep of another spec; resume needs the same spec file "
                "(or choose another --out)",
            )
        done.add(chunk)
    return done


def _prepare_out(out: Path, spec: SweepSpec, resume: bool) -> tuple[set[int], bool]:
    """Check the results folder; return the chunks done and whether the folder is new."""
    if out.suffix.lower() != ".parquet":
        raise ParameterError("out", f"{str(out)!r}: expected a .parquet results folder")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise ParameterError("out", f"{str(out)!r}: the folder {str(parent)!r} does not exist")
    if out.exists() and not out.is_dir():
        raise ParameterError("out", f"{str(out)!r} is a file, not a sweep's results folder")
    if not out.exists():
        return set(), True
    if not resume:
        raise ParameterError(
            "out", f"{str(out)!r} exists; pass --resume to continue it, or choose another path"
        )
    for stale in out.glob(".part-*.tmp"):  # left by a killed process mid-write
        stale.unlink(missing_ok=True)
    return _written(out, spec), False


def _connect(scheduler: str | None, workers: int | None, timeout: float) -> tuple[Any, Any]:
    """Return a ``distributed.Client`` and the ``LocalCluster`` it owns (None for an address)."""
    from distributed import Client

    if scheduler is not None:
        if workers is not None:
            raise ParameterError("workers", "only for a local cluster, not with --scheduler")
        try:
            return Client(scheduler, timeout=f"{timeout}s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ParameterError(
                "scheduler", f"cannot reach {scheduler!r} within {timeout:g} s ({reason})"
            ) from None
    if workers is not None and workers < 1:
        raise ParameterError("workers", f"{workers}: expected at least 1 worker process")
    cluster = local_cluster(workers or os.cpu_count() or 1)
    return Client(cluster), cluster


def local_cluster(workers: int) -> Any:
    """Start the ``LocalCluster`` of a sweep: ``workers`` processes of one thread each."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(_LOCAL_CLUSTER_CONFIG):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )


#: Dask settings of the local cluster (its scheduler, nannies and workers): fewer periodic
#: callbacks that take CPU and the GIL from the evaluating threads. Dask's defaults suit a
#: dashboard-watched cluster (a 10 ms statistical profiler in every worker, a 20 ms event-loop
#: tick and a 100 ms memory poll in every process); there is no dashboard here. On the 2-core
#: benchmark machine, the defaults' slow rounds (workers waiting, not working) went away, and
#: 2 workers gave 1.74-1.82x the throughput of 1 (``benchmarks/README.md``).
_LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    progress: bool = True,
    connect_timeout: float = CONNECT_TIMEOUT,
    on_chunk: Callable[[int], None] | None = None,
) -> SweepSummary:
    """Evaluate every design of a spec on Dask, writing the results chunk by chunk.

    Parameters
    ----------
    spec
        The sweep.
    out
        The results folder, ``*.parquet`` (module notes).
    scheduler
        A Dask scheduler's address (``tcp://host:port``); a ``LocalCluster`` if None;
        ``"synchronous"`` to evaluate in this process without Dask.
    workers
        Worker processes of the local cluster (one thread each); the CPU count if None.
    resume
        Continue the sweep already in ``out`` (the same spec): skip its chunks.
    progress
        Show a progress bar on stderr.
    connect_timeout
        Seconds to wait for ``scheduler``.
    on_chunk
        Called with each chunk's index once its part is written.

    Returns
    -------
    SweepSummary

    Raises
    ------
    ParameterError
        For a results folder that exists (without ``resume``) or holds another spec's
        sweep, or a scheduler that cannot be reached; nothing is written then.
    SweepInterruptedError
        On SIGINT (``KeyboardInterrupt``), after cancelling the tasks; every chunk
        written so far is whole.
    """
    out = Path(out)
    done, fresh = _prepare_out(out, spec, resume)
    todo = [k for k in range(spec.n_chunks) if k not in done]
    client, cluster = _client(scheduler, workers, connect_timeout, bool(todo))
    designs = design_table(spec)
    metadata = _metadata(spec)
    _import_writer()
    written = len(done)
    futures: list[Any] = []
    bar = _progress(progress, spec.n_chunks, written)
    try:
        out.mkdir(exist_ok=True)
        for k, frame in _chunk_results(spec, todo, designs, client, futures):
            _write_part(out, k, frame, metadata)
            written += 1
            if bar is not None:
                bar.update(bar.task_ids[0], completed=written)
            if on_chunk is not None:
                on_chunk(k)
    except KeyboardInterrupt:
        raise SweepInterruptedError(written, spec.n_chunks, out) from None
    except BaseException:
        if fresh and written == 0 and out.is_dir() and not any(out.iterdir()):
            out.rmdir()  # nothing was written: leave nothing behind
        raise
    finally:
        _shut_down(bar, client, cluster, futures)
    return SweepSummary(out, spec.n_designs, spec.n_chunks, len(done), len(todo))


def _client(
    scheduler: str | None, workers: int | None, timeout: float, needed: bool
) -> tuple[Any, Any]:
    """Return the Dask client and the cluster it owns, both None when none is needed."""
    if needed and scheduler != "synchronous":
        return _connect(scheduler, workers, timeout)
    if scheduler == "synchronous" and workers is not None:
        raise ParameterError("workers", "only for a local cluster, not with synchronous")
    return None, None


def _import_writer() -> None:
    """Import what the first write needs, before the workers compute."""
    # pyarrow imports pandas on first use: here, not in the first write, while workers compute
    import pandas  # noqa: F401
    import pyarrow.parquet  # noqa: F401


def _chunk_results(
    spec: SweepSpec, todo: list[int], designs: FloatArray, client: Any, futures: list[Any]
) -> Iterator[tuple[int, Any]]:
    """Return the ``(chunk, columns)`` of each chunk as it completes, here or on ``client``."""
    if client is None:
        return (
            (k, evaluate_chunk(spec, spec.chunk_ids(k), designs[spec.chunk_ids(k)])) for k in todo
        )
    from distributed import as_completed

    index = {}
    for k in todo:
        ids = spec.chunk_ids(k)
        future = client.submit(
            evaluate_chunk,
            spec,
            ids,
            designs[ids],
            key=f"ridelab-sweep-{spec.digest[:12]}-{k}",
            pure=False,
        )
        index[future.key] = k
        futures.append(future)
    return ((index[f.key], _result(f, index[f.key])) for f in as_completed(futures))


def _shut_down(bar: Any, client: Any, cluster: Any, futures: list[Any]) -> None:
    """Stop the progress bar, cancel what is left, close the client and its cluster."""
    if bar is not None:
        bar.stop()
    if client is not None:
        if futures:
            client.cancel(futures)
        client.close()
    if cluster is not None:
        cluster.close()


def _result(future: Any, chunk: int) -> Any:
    """Return a task's result; a task whose workers kept dying is a one-line error."""
    from distributed import KilledWorker

    try:
        return future.result()
    except KilledWorker:
        raise RidelabError(
            f"chunk {chunk}: the workers running it died {_ALLOWED_FAILURES} times or more "
            "(out of memory?); the chunks written so far are kept, --resume continues"
        ) from None


#: Dask's ``distributed.scheduler.allowed-failures`` default, for the message above.
_ALLOWED_FAILURES = 3


def _progress(enabled: bool, total: int, completed: int) -> Any:
    if not enabled:
        return None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    bar = Progress(
        "chunks",
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
    )
    bar.add_task("sweep", total=total, completed=completed)
    bar.start()
    return bar


def read_results(out: str | Path) -> Any:
    """Return a sweep's results as one table sorted by design id.

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    out = Path(out)
    if not out.is_dir() or not any(out.glob("part-*.parquet")):
        raise ParameterError("results", f"{str(out)!r}: no sweep results there")
    frame = pd.read_parquet(out)
    return frame.sort_values("design_id", kind="stable").reset_index(drop=True)


def read_metadata(out: str | Path) -> dict[str, Any]:
    """Return a sweep's metadata: the spec text, its digest, the ridelab version, the sizes.

    Returns
    -------
    dict
        ``spec``, ``ridelab_version``, ``spec_digest``, ``n_designs``, ``chunk_size``,
        ``n_chunks``, ``parameters``, ``vehicle``, and ``chunks_written``.
    """
    import pyarrow.parquet as pq

    out = Path(out)
    parts = sorted(out.glob("part-*.parquet"))
    if not parts:
        raise ParameterError("results", f"{str(out)!r}: no sweep results there")
    metadata = pq.read_schema(parts[0]).metadata or {}
    info = json.loads(metadata[_METADATA_KEY])
    info["spec"] = metadata[b"ridelab.spec"].decode()
    info["chunks_written"] = len(parts)
    return info
