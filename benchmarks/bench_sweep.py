"""Design sweeps on Dask: the two targets of the sweep issue, and where the time goes.

1. 1e5 half-car designs x 1 road class x 3 speeds of frequency-domain ride metrics with a
   LocalCluster of 2 workers, end to end (``ridelab.design._sweep.run_sweep``, cluster
   start and shutdown, Parquet written chunk by chunk): target <= 60 s.
2. Throughput with 2 workers against 1, each on a warm cluster (workers started, ridelab
   imported and the numba kernels loaded on every worker before the clock starts), the
   same designs: target >= 1.7x.

Also: the cost of one chunk in one process by stage (section 0), the machine's own
scaling, the same chunks in 1 and 2 plain processes without Dask (section 3: the ceiling of
section 2), and the run conditions (load average, how busy the machine was, from
/proc/stat, and the CPU time the workers used).

Run from the repository root::

    .venv/bin/python benchmarks/bench_sweep.py            # full run, a few minutes
    .venv/bin/python benchmarks/bench_sweep.py --quick    # 1e4 designs
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SPEC = """\
vehicle = "{vehicle}"
seat = ["0.4 m", "0 m"]
travel = "80 mm"
metrics = ["ride"]
chunk_size = {chunk}

[sampling]
method = "lhs"
count = {count}
seed = 1

[parameters]
"front.spring_rate" = {{ low = "20 kN/m", high = "45 kN/m" }}
"rear.spring_rate" = {{ low = "20 kN/m", high = "45 kN/m" }}
"front.damping" = {{ low = "800 N*s/m", high = "4000 N*s/m" }}
"rear.damping" = {{ low = "800 N*s/m", high = "4000 N*s/m" }}

[[scenarios]]
name = "C"
road = "iso8608:class=C"
speeds = ["40 km/h", "80 km/h", "120 km/h"]
"""


def spec_for(count: int, chunk: int):
    from ridelab.design._spec import parse_spec

    text = SPEC.format(vehicle=ROOT / "examples" / "half-car.toml", count=count, chunk=chunk)
    return parse_spec(text)


def cpu_ticks() -> tuple[int, int]:
    """Return (busy, total) jiffies of the whole machine, from /proc/stat."""
    with open("/proc/stat") as stat:
        values = [int(v) for v in stat.readline().split()[1:]]
    idle = values[3] + values[4]
    return sum(values) - idle, sum(values)


def own_ticks() -> float:
    """CPU seconds of this process and its reaped children."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class Conditions:
    """The share of the machine that other processes took while a section ran."""

    def __init__(self, name: str) -> None:
        self.name = name

    def __enter__(self) -> Conditions:
        self.start = cpu_ticks()
        self.load = os.getloadavg()[0]
        self.wall = time.perf_counter()
        return self

    def __exit__(self, *exc: object) -> None:
        busy, total = cpu_ticks()
        self.busy = (busy - self.start[0]) / max(total - self.start[1], 1)  # of all CPUs
        self.seconds = time.perf_counter() - self.wall
        self.load_end = os.getloadavg()[0]


def workers_pids(client) -> list[int]:
    return list(client.run(os.getpid).values())


def proc_cpu(pids: list[int]) -> float:
    """CPU seconds used so far by the processes ``pids``."""
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as stat:
                fields = stat.read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / tick
        except OSError:
            pass
    return total


def one_process(rows: list[dict]) -> None:
    """Cost of one chunk of 2500 designs x 3 speeds in this process, by stage."""
    from ridelab.analysis import _ride_batch as rb
    from ridelab.analysis import pole_residue_form
    from ridelab.design._spec import design_table
    from ridelab.design._sweep import _family, evaluate_chunk

    spec = spec_for(2500, 2500)
    values = design_table(spec)
    ids = spec.chunk_ids(0)
    evaluate_chunk(spec, ids, values)  # warm: family, numba cache
    family = _family(spec)
    stack = family.stack(values)
    forms = pole_residue_form(stack.first_order())
    scenario = spec.scenarios[0]
    stages = {}
    for name, call in (
        ("stack matrices (affine family)", lambda: family.stack(values)),
        (
            "eigendecompositions + pole-residue forms",
            lambda: pole_residue_form(stack.first_order()),
        ),
        (
            "ride metrics, 3 speeds (grids + compiled quadrature)",
            lambda: rb.evaluate_ride(
                family,
                values,
                scenario.road.spectrum,
                scenario.speeds,
                travel=spec.travel,
                stack=stack,
                forms=forms,
            ),
        ),
        ("whole evaluate_chunk", lambda: evaluate_chunk(spec, ids, values)),
    ):
        times = []
        for _ in range(5):
            start = time.process_time()
            call()
            times.append(time.process_time() - start)
        stages[name] = float(np.median(times))
    per = stages["whole evaluate_chunk"] / (2500 * 3)
    rows.append(
        {
            "section": "0. one process",
            "stages_s": stages,
            "cpu_us_per_design_speed": per * 1e6,
        }
    )


def target_1(rows: list[dict], count: int, chunk: int) -> None:
    from ridelab.design._sweep import run_sweep

    spec = spec_for(count, chunk)
    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        with Conditions("1") as c:
            summary = run_sweep(spec, folder / "results.parquet", workers=2, progress=False)
        assert summary.evaluated == spec.n_chunks
        rows.append(
            {
                "section": f"1. {count} designs x 3 speeds, LocalCluster(2), end to end",
                "seconds": c.seconds,
                "target_s": 60.0,
                "met": c.seconds <= 60.0,
                "machine_busy_fraction": c.busy,
                "load_start": c.load,
                "load_end": c.load_end,
            }
        )
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _timed_run(n: int, spec, warm, warm_values, chunk: int) -> dict:
    """One timed sweep on a warm LocalCluster of ``n`` workers."""
    from distributed import Client

    from ridelab.design._sweep import evaluate_chunk, local_cluster, run_sweep

    # the cluster `ridelab sweep` starts (its Dask settings), kept warm across the timed run
    cluster = local_cluster(n)
    client = Client(cluster)
    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        # warm every worker: imports, numba cache, the family of this spec's vehicle
        futures = [
            client.submit(
                evaluate_chunk,
                warm,
                warm.chunk_ids(0),
                warm_values[:chunk],
                workers=[w],
                pure=False,
            )
            for w in client.scheduler_info()["workers"]
        ]
        client.gather(futures)
        pids = workers_pids(client)
        before = proc_cpu(pids)
        with Conditions(str(n)) as c:
            run_sweep(
                spec,
                folder / "results.parquet",
                scheduler=cluster.scheduler_address,
                progress=False,
            )
        cpu = proc_cpu(pids) - before
        return {
            "seconds": c.seconds,
            "designs_per_s": spec.n_designs / c.seconds,
            "worker_cpu_s": cpu,
            "cores_used": cpu / c.seconds,
            "machine_busy_fraction": c.busy,
            "load_start": c.load,
            "load_end": c.load_end,
        }
    finally:
        client.close()
        cluster.close()
        shutil.rmtree(folder, ignore_errors=True)


def target_2(rows: list[dict], count: int, chunk: int, rounds: int) -> None:
    """1 and 2 workers in turn, ``rounds`` times: a busy spell of a shared machine hits both."""
    from ridelab.design._spec import design_table

    spec = spec_for(count, chunk)
    warm = spec_for(2 * chunk, chunk)
    warm_values = design_table(warm)
    runs: dict[int, list[dict]] = {1: [], 2: []}
    for _ in range(rounds):
        for n in (1, 2):
            runs[n].append(_timed_run(n, spec, warm, warm_values, chunk))
    best = {n: max(r, key=lambda x: x["designs_per_s"]) for n, r in runs.items()}
    ratio = best[2]["designs_per_s"] / best[1]["designs_per_s"]
    rows.append(
        {
            "section": f"2. throughput, {count} designs x 3 speeds, warm clusters, "
            f"best of {rounds}",
            "one_worker": best[1],
            "two_workers": best[2],
            "runs": runs,
            "ratio": ratio,
            "target": 1.7,
            "met": ratio >= 1.7,
        }
    )


def _plain_work(args: tuple[int, int]) -> tuple[float, float]:
    """Evaluate ``chunks`` chunks of ``size`` designs in this process; return (wall, CPU) [s]."""
    from ridelab.design._spec import design_table
    from ridelab.design._sweep import evaluate_chunk

    size, chunks = args
    spec = spec_for(size, size)
    values = design_table(spec)
    evaluate_chunk(spec, spec.chunk_ids(0), values)  # warm
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(chunks):
        evaluate_chunk(spec, spec.chunk_ids(0), values)
    return time.perf_counter() - start, time.process_time() - cpu


def machine_scaling(rows: list[dict], rounds: int) -> None:
    """The machine's own scaling: the same work in 1 and in 2 plain processes, no Dask.

    On a KVM guest the two vCPUs may share a physical core with each other or with other
    guests; this is the ceiling of any 2-worker speed-up of this compute-bound work.
    """
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    best = {1: 0.0, 2: 0.0}
    cpu_per = {1: 0.0, 2: 0.0}
    with context.Pool(2) as pool:
        pool.map(_plain_work, [(1250, 1)] * 2)  # imports, numba cache
        for _ in range(rounds):
            for n in (1, 2):
                start = time.perf_counter()
                results = pool.map(_plain_work, [(1250, 8)] * n, chunksize=1)
                rate = n * 8 * 1250 / (time.perf_counter() - start)
                if rate > best[n]:
                    best[n] = rate
                    cpu_per[n] = sum(c for _, c in results) / (n * 8 * 1250 * 3) * 1e6
    rows.append(
        {
            "section": "3. the machine: the same chunks in 1 and 2 plain processes, "
            f"best of {rounds}",
            "one_process_designs_per_s": best[1],
            "two_processes_designs_per_s": best[2],
            "cpu_us_per_design_speed": cpu_per,
            "ratio": best[2] / best[1],
        }
    )


def report(rows: list[dict]) -> str:
    import platform

    import ridelab

    lines = [
        f"- {platform.processor() or platform.machine()}, os.cpu_count() = {os.cpu_count()}, "
        f"Python {platform.python_version()}, numpy {np.__version__}, ridelab "
        f"{ridelab.__version__}",
        "",
        "| benchmark | measured | target | met | conditions |",
        "|---|---|---|---|---|",
    ]
    for row in rows:
        if row["section"].startswith("0."):
            stages = "; ".join(f"{k} {v * 1e3:.1f} ms" for k, v in row["stages_s"].items())
            lines.append(
                f"| {row['section']}: one chunk of 2500 designs x 3 speeds (CPU) | "
                f"{row['cpu_us_per_design_speed']:.1f} us per design and speed | | | {stages} |"
            )
        elif row["section"].startswith("1."):
            lines.append(
                f"| {row['section']} | {row['seconds']:.1f} s | <= 60 s | "
                f"{'yes' if row['met'] else '**no**'} | machine {row['machine_busy_fraction']:.0%}"
                f" busy, load {row['load_start']:.2f} -> {row['load_end']:.2f} |"
            )
        elif row["section"].startswith("3."):
            cpu = row["cpu_us_per_design_speed"]
            lines.append(
                f"| {row['section']} | 1 process {row['one_process_designs_per_s']:.0f}/s "
                f"({cpu[1]:.0f} us CPU per design and speed), 2 processes "
                f"{row['two_processes_designs_per_s']:.0f}/s ({cpu[2]:.0f} us): "
                f"**{row['ratio']:.2f}x** | (the ceiling of section 2) | | |"
            )
        else:
            one, two = row["one_worker"], row["two_workers"]
            lines.append(
                f"| {row['section']} | 1 worker {one['designs_per_s']:.0f}/s "
                f"({one['seconds']:.1f} s, worker CPU {one['worker_cpu_s']:.1f} s), 2 workers "
                f"{two['designs_per_s']:.0f}/s ({two['seconds']:.1f} s, worker CPU "
                f"{two['worker_cpu_s']:.1f} s): **{row['ratio']:.2f}x** | >= 1.7x | "
                f"{'yes' if row['met'] else '**no**'} | workers used {one['cores_used']:.2f} / "
                f"{two['cores_used']:.2f} cores; machine {one['machine_busy_fraction']:.0%}"
                f" / {two['machine_busy_fraction']:.0%} busy, load {one['load_start']:.2f} / "
                f"{two['load_start']:.2f} at start |"
            )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1e4 designs instead of 1e5")
    parser.add_argument("--sections", default="0123", help="which sections to run")
    parser.add_argument("--json", help="also write the raw numbers here")
    parser.add_argument(
        "--chunk", type=int, default=2500, help="designs per chunk (sections 1 and 2)"
    )
    args = parser.parse_args()
    count = 10_000 if args.quick else 100_000
    rows: list[dict] = []
    if "0" in args.sections:
        one_process(rows)
    if "1" in args.sections:
        target_1(rows, count, args.chunk)
    if "2" in args.sections:
        chunk = args.chunk if not args.quick else max(count // 40, 100)
        target_2(rows, count // 2, chunk, rounds=1 if args.quick else 3)
    if "3" in args.sections:
        machine_scaling(rows, rounds=1 if args.quick else 3)
    print(report(rows))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
