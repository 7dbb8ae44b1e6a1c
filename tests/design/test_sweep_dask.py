"""Sweeps on real Dask processes: a worker killed mid-run, and a sweep interrupted by SIGINT.

Both compare with a single-process run of the same spec: every design exactly once,
with the same values.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from ridelab.design import parse_spec, read_results, run_sweep

DASK = str(Path(sys.executable).parent / "dask")
SPEC = """\
vehicle = "{vehicle}"
seat = ["0.4 m", "0 m"]
travel = "80 mm"
metrics = ["ride", "modal"]
chunk_size = {chunk}

[sampling]
method = "lhs"
count = {count}
seed = 5

[parameters]
"front.spring_rate" = {{ low = "20 kN/m", high = "45 kN/m" }}
"rear.damping" = {{ low = "800 N*s/m", high = "4000 N*s/m", scale = "log" }}

[[scenarios]]
name = "C"
road = "iso8608:class=C"
speeds = ["40 km/h", "100 km/h"]

[[constraints]]
metric = "C/*/travel_ratio.*"
max = 0.3
"""
VEHICLE = str(Path(__file__).resolve().parents[2] / "examples" / "half-car.toml")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(10)


@pytest.fixture
def dask_processes(tmp_path):
    """A scheduler and two workers (no nannies: a killed worker is gone) on loopback."""
    from distributed import Client

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "dask.log", "wb")  # closed in the finally below
    processes: list[subprocess.Popen] = []
    try:
        processes.append(
            subprocess.Popen(
                [DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                stdout=log,
                stderr=log,
            )
        )
        for i in range(2):
            processes.append(
                subprocess.Popen(
                    [
                        DASK,
                        "worker",
                        address,
                        "--nthreads",
                        "1",
                        "--no-dashboard",
                        "--no-nanny",
                        "--host",
                        "127.0.0.1",
                        "--name",
                        f"worker-{i}",
                    ],
                    stdout=log,
                    stderr=log,
                    env={**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
                )
            )
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, processes[1:]
    finally:
        for process in reversed(processes):
            _stop(process)
        log.close()


def test_worker_killed_mid_run_every_design_once_same_values(tmp_path, dask_processes):
    from distributed import Client

    address, workers = dask_processes
    spec = parse_spec(SPEC.format(vehicle=VEHICLE, chunk=25, count=1000))
    killed = threading.Event()

    def kill_one(chunk: int) -> None:
        if not killed.is_set():  # mid-run: one chunk written, 39 to go
            workers[1].send_signal(signal.SIGKILL)
            workers[1].wait(10)
            killed.set()

    summary = run_sweep(
        spec, tmp_path / "dask.parquet", scheduler=address, progress=False, on_chunk=kill_one
    )
    assert killed.is_set() and workers[1].returncode == -signal.SIGKILL
    assert summary.evaluated == spec.n_chunks == 40
    with Client(address, timeout="10s") as client:
        assert len(client.scheduler_info()["workers"]) == 1  # the kill did take a worker
    distributed = read_results(tmp_path / "dask.parquet")
    assert distributed["design_id"].tolist() == list(range(1000))  # each exactly once
    run_sweep(spec, tmp_path / "local.parquet", scheduler="synchronous", progress=False)
    single = read_results(tmp_path / "local.parquet")
    assert list(single.columns) == list(distributed.columns)
    np.testing.assert_allclose(
        distributed.drop(columns="feasible").to_numpy(float),
        single.drop(columns="feasible").to_numpy(float),
        rtol=1e-12,
        atol=0,
    )
    assert distributed["feasible"].tolist() == single["feasible"].tolist()


def test_sigint_then_resume_equals_an_uninterrupted_run(tmp_path, capsys):
    from tests.conftest import run_cli

    spec_file = tmp_path / "spec.toml"
    spec_file.write_text(SPEC.format(vehicle=VEHICLE, chunk=10, count=600))
    out = tmp_path / "results.parquet"
    command = [sys.executable, "-m", "ridelab", "sweep", str(spec_file), "--out", str(out)]
    process = subprocess.Popen(
        [*command, "--workers", "1", "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own group: the cleanup reaches its workers too
        env={**os.environ, "OPENBLAS_NUM_THREADS": "1"},
    )
    try:
        _wait_for(lambda: any(out.glob("part-*.parquet")), 60, "the first chunk")
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(10)
    written = len(list(out.glob("part-*.parquet")))
    assert process.returncode == 130, stderr.decode()
    assert 1 <= written < 60, "the sweep was not interrupted mid-run"
    assert stderr.decode().strip().endswith("run the same command with --resume to finish")
    assert not list(out.glob(".*.tmp"))  # no half-written part
    code, stdout, err = run_cli(
        capsys,
        "sweep",
        str(spec_file),
        "--out",
        str(out),
        "--resume",
        "--scheduler",
        "synchronous",
        "--no-progress",
    )
    assert code == 0, err
    assert f"{60 - written} evaluated now, {written} already there" in stdout
    resumed = read_results(out)
    assert resumed["design_id"].tolist() == list(range(600))
    spec = parse_spec(spec_file.read_text())
    run_sweep(spec, tmp_path / "whole.parquet", scheduler="synchronous", progress=False)
    whole = read_results(tmp_path / "whole.parquet")
    np.testing.assert_allclose(
        resumed.drop(columns="feasible").to_numpy(float),
        whole.drop(columns="feasible").to_numpy(float),
        rtol=1e-12,
        atol=0,
    )


def test_the_local_cluster_runs_without_the_profiler_and_with_slow_ticks():
    # the settings reach the worker processes (through their nannies), not only this one
    import dask
    from distributed import Client

    from ridelab.design._sweep import _LOCAL_CLUSTER_CONFIG, local_cluster

    def settings():
        return {key: dask.config.get(key) for key in _LOCAL_CLUSTER_CONFIG}

    cluster = local_cluster(1)
    try:
        with Client(cluster) as client:
            (found,) = client.run(settings).values()
    finally:
        cluster.close()
    assert found == _LOCAL_CLUSTER_CONFIG
    assert found["distributed.worker.profile.enabled"] is False
    assert dask.config.get("distributed.worker.profile.enabled") is True  # this process's own
