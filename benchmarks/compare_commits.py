"""ridelab's own times at two commits, interleaved in one run: is a refactor as fast?

Run: ``.venv/bin/python benchmarks/compare_commits.py BASE [HEAD] [--rounds 5]``.

Each commit is checked out (``git worktree``) into a temporary folder, and every round runs
the timing script below once per commit, alternating, each in a fresh process with that
commit's source first on the path (a warm-up call before each timing; the numba cache is
each worktree's own, warmed by a first round that is not counted). Each timing is the
fastest of its repeats (what the code takes, with the least of what a shared machine
adds). The peers' times vary
too much between runs for a ratio of ratios, so this compares ridelab with itself: per
timing, the median over the rounds of each commit, and the median over the rounds of the
ratio HEAD / BASE within a round (the two runs of a round are adjacent in time, so a slow
spell of the machine touches both). Prints Markdown.

The timings are those of ``bench_simulate.py``, ``bench_frequency.py`` and
``bench_sweep.py`` for ridelab, through calls both commits have (a renamed attribute is
read under its former name, which the newer commit still answers).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

TIMINGS = r"""
import json, sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np
from threadpoolctl import threadpool_limits
import ridelab
from ridelab import Body, Corner, Vehicle
from ridelab.standards.iso_8608 import class_spectrum

HALF = Vehicle("half-car", Body(mass=1500.0, pitch_inertia=2500.0),
    front=Corner(distance_to_cg=1.2, spring_rate=30e3, damping=2000.0, unsprung_mass=45.0,
                 tire_rate=200e3),
    rear=Corner(distance_to_cg=1.5, spring_rate=28e3, damping=2200.0, unsprung_mass=40.0,
                tire_rate=200e3))
FULL = Vehicle("full-car", Body(mass=1500.0, pitch_inertia=2500.0, roll_inertia=600.0),
    front=Corner(distance_to_cg=1.2, spring_rate=30e3, damping=2000.0, unsprung_mass=45.0,
                 tire_rate=200e3, track_width=1.5, anti_roll_rate=1e4),
    rear=Corner(distance_to_cg=1.5, spring_rate=28e3, damping=2200.0, unsprung_mass=40.0,
                tire_rate=200e3, track_width=1.5))


CLOCK = getattr(time, sys.argv[1])


def median(function, repeats):
    # the fastest of the repeats: what the code takes, with the least of what a shared
    # machine adds (the rounds' medians below then smooth what is left)
    function()
    times = []
    for _ in range(repeats):
        start = CLOCK()
        function()
        times.append(CLOCK() - start)
    return float(np.min(times))


out = {}
spectrum = class_spectrum("C")
half, full = ridelab.build_model(HALF), ridelab.build_model(FULL)
t5 = ridelab.time_grid(100.0, 1e-3)  # 1e5 steps
road = ridelab.parse_road("iso8608:class=C,seed=1")
half_road = ridelab.wheel_inputs(half, road, 20.0, t5)
full_road = ridelab.wheel_inputs(full, road, 20.0, t5)
out["simulate, half car, 1e5 steps, all outputs"] = median(
    lambda: ridelab.simulate(half, t5, half_road), 15)
out["simulate, full car, 1e5 steps, all outputs"] = median(
    lambda: ridelab.simulate(full, t5, full_road), 15)
t4 = ridelab.time_grid(10.0, 1e-3)
variants = [ridelab.build_model(HALF.with_parameters({"front.damping": c}))
            for c in np.linspace(1000.0, 4000.0, 1000)]
road4 = ridelab.wheel_inputs(variants[0], road, 20.0, t4)
out["simulate_batch, 1000 half cars, 1e4 steps, all outputs"] = median(
    lambda: ridelab.simulate_batch(variants, t4, road4), 3)
out["simulate_batch, 1000 half cars, 1e4 steps, 3 outputs"] = median(
    lambda: ridelab.simulate_batch(variants, t4, road4, outputs=[
        "body.bounce_acceleration", "front.suspension_deflection", "front.tire_force"]), 3)
omega = 2 * np.pi * np.geomspace(0.05, 100.0, 10_000)
with threadpool_limits(1, user_api="blas"):
    out["frequency_response, full car, 1e4 frequencies"] = median(
        lambda: ridelab.frequency_response(full, omega), 7)
    out["frequency_response_batch, 200 half cars, 200 frequencies"] = median(
        lambda: ridelab.frequency_response_batch(variants[:200], omega[::50]), 7)
    out["ride_metrics, half car, warm"] = median(
        lambda: ridelab.ride_metrics(half, spectrum, 20.0), 300)
    import dataclasses
    copies = iter([dataclasses.replace(half) for _ in range(301)])
    out["ride_metrics, half car, cold"] = median(
        lambda: ridelab.ride_metrics(next(copies), spectrum, 20.0), 300)
    values = {"front.damping": np.linspace(1000, 4000, 1000),
              "rear.damping": np.linspace(1200, 3800, 1000)}
    out["ride_metrics_batch, 1000 half cars"] = median(
        lambda: ridelab.ride_metrics_batch(HALF, values, spectrum, [20.0]), 7)
    out["ride_metrics_batch, 300 full cars, correlated tracks"] = median(
        lambda: ridelab.ride_metrics_batch(
            FULL, {"front.damping": np.linspace(1000, 4000, 300)}, spectrum, [20.0],
            tracks="correlated"), 5)
    out["modal_analysis, full car"] = median(lambda: ridelab.modal_analysis(full), 200)
    out["build_model, half car"] = median(lambda: ridelab.build_model(HALF), 200)
bump = ridelab.road_function(half, ridelab.Bump(0.05, 0.5, 2.0), 10.0, t_start=0.0, t_end=1.0)
t1 = ridelab.time_grid(1.0, 1e-3)
out["simulate_nonlinear, half car, lift-off, bump, 1 s"] = median(
    lambda: ridelab.simulate_nonlinear(half, t1, [ridelab.TireLiftOff()], bump), 5)
print(json.dumps(out))
"""


def worktree(commit: str, folder: Path) -> Path:
    subprocess.run(
        ["git", "worktree", "add", "--detach", "-f", str(folder), commit],
        check=True,
        capture_output=True,
    )
    return folder


def run(source: Path, clock: str) -> dict[str, float]:
    result = subprocess.run(
        [sys.executable, "-c", TIMINGS, clock],
        check=True,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(source / "src")},
        cwd=source,
    )
    return json.loads(result.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base")
    parser.add_argument("head", nargs="?", default="HEAD")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument(
        "--clock",
        choices=("process_time", "perf_counter"),
        default="perf_counter",
        help="the wall clock (default) or the CPU time of the process (every thread's)",
    )
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {
            name: worktree(commit, Path(tmp) / name)
            for name, commit in (("base", args.base), ("head", args.head))
        }
        try:
            for tree in trees.values():  # compile and cache the kernels: not counted
                run(tree, args.clock)
            samples: dict[str, list[dict[str, float]]] = {"base": [], "head": []}
            for _ in range(args.rounds):
                for name, tree in trees.items():
                    samples[name].append(run(tree, args.clock))
        finally:
            for tree in trees.values():
                subprocess.run(["git", "worktree", "remove", "-f", str(tree)], check=False)
    print(
        f"| timing ({args.clock}, fastest of the repeats, median of {args.rounds} rounds) "
        f"| {args.base} | {args.head} "
        "| ratio of the medians | median of the paired ratios |"
    )
    print("|---|---|---|---|---|")
    for key in samples["base"][0]:
        base = statistics.median(s[key] for s in samples["base"])
        head = statistics.median(s[key] for s in samples["head"])
        paired = statistics.median(
            h[key] / b[key] for b, h in zip(samples["base"], samples["head"], strict=True)
        )
        print(
            f"| {key} | {base * 1e3:.3f} ms | {head * 1e3:.3f} ms | {head / base:.3f} "
            f"| {paired:.3f} |"
        )


if __name__ == "__main__":
    warnings.simplefilter("ignore")
    main()
