"""Sweeps in one process: the batch ride metrics against ``ride_metrics``, specs and their
errors, the Pareto front against brute force, and the optimiser against a dense scan."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.conftest import run_cli, vehicles

import ridelab
from ridelab import Body, Corner, ParameterError, Vehicle
from ridelab.analysis import ride_metrics_batch
from ridelab.design import optimize
from ridelab.design._pareto import grid_values, non_dominated, pareto_front
from ridelab.design._spec import design_table, load_spec, parse_spec
from ridelab.design._sweep import evaluate_designs, read_metadata, read_results, run_sweep
from ridelab.standards.iso_8608 import class_spectrum

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
HALF_CAR = Vehicle(
    "half-car",
    Body(mass=1500.0, pitch_inertia=2500.0),
    front=Corner(
        distance_to_cg=1.2, spring_rate=30e3, damping=2000.0, unsprung_mass=45.0, tire_rate=200e3
    ),
    rear=Corner(
        distance_to_cg=1.5, spring_rate=28e3, damping=2200.0, unsprung_mass=40.0, tire_rate=200e3
    ),
)


def _compare(batch, base, parameters, spectrum, speeds, **options) -> float:
    """Return the largest relative difference between the batch and ride_metrics."""
    worst = 0.0
    n = len(next(iter(parameters.values())))
    for v in range(n):
        model = ridelab.build_model(
            base.with_parameters({k: float(values[v]) for k, values in parameters.items()})
        )
        for s, speed in enumerate(speeds):
            ref = ridelab.ride_metrics(model, spectrum, speed, **options)
            pairs = [
                (batch.weighted_acceleration_rms[v, s], ref.weighted_acceleration_rms),
                (batch.body_acceleration_rms[v, s], ref.body_acceleration_rms),
            ]
            for i, corner in enumerate(batch.corners):
                pairs.append(
                    (batch.suspension_travel_rms[v, s, i], ref.suspension_travel_rms[corner])
                )
                pairs.append(
                    (
                        batch.dynamic_tire_load_ratio_rms[v, s, i],
                        ref.dynamic_tire_load_ratio_rms[corner],
                    )
                )
                if ref.travel_ratio is not None:
                    pairs.append((batch.travel_ratio[v, s, i], ref.travel_ratio[corner]))
            for got, expected in pairs:
                worst = max(worst, abs(got - expected) / abs(expected))
    return worst


def test_batch_equals_ride_metrics_half_car_springs_dampers_seat():
    rng = np.random.default_rng(3)
    parameters = {
        "front.spring_rate": rng.uniform(15e3, 50e3, 12),
        "rear.spring_rate": rng.uniform(15e3, 50e3, 12),
        "front.damping": rng.uniform(300.0, 5000.0, 12),
        "rear.damping": rng.uniform(300.0, 5000.0, 12),
    }
    speeds = [8.0, 22.0, 35.0]
    options = {"seat": (0.4, 0.0), "travel": 0.08}
    batch = ride_metrics_batch(HALF_CAR, parameters, class_spectrum("D"), speeds, **options)
    assert _compare(batch, HALF_CAR, parameters, class_spectrum("D"), speeds, **options) < 1e-9


def test_batch_equals_ride_metrics_masses_and_geometry():
    # masses move the static tyre loads; a distance makes the family non-affine
    rng = np.random.default_rng(4)
    spectrum = class_spectrum("C")
    affine = {
        "body.mass": rng.uniform(900.0, 2000.0, 5),
        "rear.unsprung_mass": [30, 40, 50, 60, 70],
    }
    batch = ride_metrics_batch(HALF_CAR, affine, spectrum, [20.0])
    assert _compare(batch, HALF_CAR, affine, spectrum, [20.0]) < 1e-9
    geometry = {"front.distance_to_cg": rng.uniform(0.9, 1.6, 4), "front.damping": [1e3] * 4}
    batch = ride_metrics_batch(HALF_CAR, geometry, spectrum, [20.0])
    assert _compare(batch, HALF_CAR, geometry, spectrum, [20.0]) < 1e-9


@settings(max_examples=6, deadline=None)
@given(vehicle=vehicles("full-car"), tracks=st.sampled_from(["independent", "correlated"]))
def test_batch_equals_ride_metrics_full_car_two_tracks(vehicle, tracks):
    parameters = {"front.damping": [800.0, 2500.0], "rear.anti_roll_rate": [0.0, 2e4]}
    spectrum = class_spectrum("C")
    batch = ride_metrics_batch(vehicle, parameters, spectrum, [15.0], tracks=tracks)
    assert _compare(batch, vehicle, parameters, spectrum, [15.0], tracks=tracks) < 1e-9


@settings(max_examples=8, deadline=None)
@given(vehicle=st.sampled_from(["quarter-car", "bounce-pitch"]).flatmap(vehicles))
def test_batch_equals_ride_metrics_other_templates(vehicle):
    name = "wheel.damping" if vehicle.template == "quarter-car" else "rear.spring_rate"
    value = vehicle.parameters()[name]
    parameters = {name: [0.5 * value, value, 2.0 * value]}
    spectrum = class_spectrum("B")
    batch = ride_metrics_batch(vehicle, parameters, spectrum, [12.0, 30.0])
    assert _compare(batch, vehicle, parameters, spectrum, [12.0, 30.0]) < 1e-9


def test_undamped_design_is_infinite_not_an_error():
    car = ridelab.load_vehicle("ctms-bus")
    # no suspension or tyre damping: the body mode is undamped, its variance infinite
    parameters = {"wheel.damping": [0.0, 350.0], "wheel.tire_damping": [0.0, 15020.0]}
    batch = ride_metrics_batch(car, parameters, class_spectrum("C"), [20.0])
    assert np.isinf(batch.weighted_acceleration_rms[0, 0])
    assert np.isfinite(batch.weighted_acceleration_rms[1, 0])


SPEC = """\
vehicle = "ctms-bus"
metrics = ["ride", "modal"]
chunk_size = 4
objectives = ["C/*/weighted_acceleration_rms", "C/*/suspension_travel_rms.wheel"]

[sampling]
method = "grid"

[parameters]
"wheel.damping" = {{ low = "2 kN*s/m", high = "30 kN*s/m", count = {n} }}
"wheel.spring_rate" = {{ low = "40 kN/m", high = "120 kN/m", count = 3 }}

[[scenarios]]
name = "C"
road = "iso8608:class=C"
speeds = ["36 km/h", "72 km/h"]
"""


def sampled_spec(method: str, count: int) -> str:
    """SPEC with ``count`` designs drawn by ``method`` instead of the grid."""
    return (
        SPEC.format(n=5)
        .replace('method = "grid"', f'method = "{method}"\ncount = {count}')
        .replace(", count = 5", "")
        .replace(", count = 3", "")
    )


def test_spec_designs_ids_and_columns():
    spec = parse_spec(SPEC.format(n=5))
    values = design_table(spec)
    assert values.shape == (15, 2) and spec.n_chunks == 4
    assert values[0].tolist() == [2000.0, 40000.0] and values[-1].tolist() == [30000.0, 120000.0]
    assert values[1].tolist() == [2000.0, 80000.0]  # the last parameter varies fastest
    lhs = parse_spec(
        SPEC.format(n=5)
        .replace('method = "grid"', 'method = "lhs"\ncount = 50\nseed = 7')
        .replace(", count = 5", "")
        .replace(", count = 3", "")
    )
    a, b = design_table(lhs), design_table(lhs)
    assert np.array_equal(a, b)
    # one design per stratum of each parameter
    for j, r in enumerate(lhs.parameters):
        strata = np.floor((a[:, j] - r.low) / (r.high - r.low) * 50).astype(int)
        assert sorted(strata.tolist()) == list(range(50))


def test_sweep_synchronous_writes_metadata_and_pareto_matches_brute_force(tmp_path):
    spec = parse_spec(SPEC.format(n=5))
    out = tmp_path / "r.parquet"
    summary = run_sweep(spec, out, scheduler="synchronous", progress=False)
    assert (summary.evaluated, summary.skipped) == (4, 0)
    results = read_results(out)
    assert results["design_id"].tolist() == list(range(15))
    info = read_metadata(out)
    assert info["spec"] == spec.text and info["ridelab_version"] == ridelab.__version__
    # the sweep's numbers are ride_metrics' numbers
    row = results.iloc[7]
    model = ridelab.build_model(spec.base.with_parameters({n: float(row[n]) for n in spec.names}))
    ref = ridelab.ride_metrics(model, class_spectrum("C"), 20.0)
    assert row["C/72kmh/weighted_acceleration_rms"] == pytest.approx(
        ref.weighted_acceleration_rms, rel=1e-12
    )
    modes = ridelab.modal_analysis(model).modes
    assert sorted(m.natural_frequency_hz for m in modes)[0] == pytest.approx(
        row["modal/mode1.frequency_hz"], rel=1e-12
    )
    front = pareto_front(results, spec.objectives)
    objectives = front[["objective.0", "objective.1"]].to_numpy()
    values = np.stack(
        [
            results[["C/36kmh/weighted_acceleration_rms", "C/72kmh/weighted_acceleration_rms"]].max(
                axis=1
            ),
            results[
                ["C/36kmh/suspension_travel_rms.wheel", "C/72kmh/suspension_travel_rms.wheel"]
            ].max(axis=1),
        ],
        axis=1,
    )
    brute = [
        i for i, p in enumerate(values) if not any(np.all(q <= p) and np.any(q < p) for q in values)
    ]
    assert sorted(front["design_id"].tolist()) == brute
    assert np.allclose(np.sort(objectives[:, 0]), np.sort(values[brute, 0]))
    xs, ys, grid = grid_values(results, "wheel.damping", "wheel.spring_rate", "C/36kmh/*accel*")
    assert grid.shape == (3, 5) and xs[0] == 2000.0 and ys[-1] == 120000.0


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 6), st.integers(0, 6), st.integers(0, 3)), min_size=1, max_size=60
    )
)
def test_non_dominated_matches_brute_force(points):
    values = np.array(points, dtype=float)  # small integers: many ties
    expected = [not any(np.all(q <= p) and np.any(q < p) for q in values) for p in values]
    assert non_dominated(values).tolist() == expected
    assert non_dominated(values[:, :2]).tolist() == [
        not any(np.all(q <= p) and np.any(q < p) for q in values[:, :2]) for p in values[:, :2]
    ]


def test_non_dominated_leaves_out_nan():
    assert non_dominated([[1.0, np.nan], [2.0, 2.0], [3.0, 3.0]]).tolist() == [False, True, False]


def _scan(objective, low, high, n=2001):
    grid = np.linspace(low, high, n)
    values = np.array([objective(c) for c in grid])
    return grid, values


QUARTER = """\
vehicle = "ctms-bus"
metrics = ["ride"]
{extra}
[sampling]
method = "random"
count = 1

[parameters]
"wheel.damping" = {{ low = "1 kN*s/m", high = "60 kN*s/m" }}

[[scenarios]]
name = "C"
road = "iso8608:class=C"
speeds = ["72 km/h"]

[optimize]
objective = "C/72kmh/weighted_acceleration_rms"
"""


def test_optimize_finds_the_damping_a_dense_scan_finds():
    spec = parse_spec(QUARTER.format(extra=""))
    result = optimize(spec)
    car = ridelab.load_vehicle("ctms-bus")

    def weighted(c):
        model = ridelab.build_model(car.with_parameters({"wheel.damping": c}))
        return ridelab.ride_metrics(model, class_spectrum("C"), 20.0).weighted_acceleration_rms

    grid, values = _scan(weighted, 1e3, 6e4, 600)
    k = int(np.argmin(values))
    assert 0 < k < grid.size - 1  # an interior optimum
    fine, fine_values = _scan(weighted, grid[k - 1], grid[k + 1], 401)
    best = fine[int(np.argmin(fine_values))]
    assert result.success and result.feasible
    assert result.parameters["wheel.damping"] == pytest.approx(best, rel=2e-3)
    # a flat minimum: a small error in the damping is a far smaller one in the objective
    assert result.objective <= fine_values.min() * (1 + 1e-7)


def test_optimize_with_a_travel_limit_stops_on_the_limit():
    from scipy.optimize import brentq

    extra = 'travel = "30 mm"\n\n[[constraints]]\nmetric = "C/*/travel_ratio.*"\nmax = 0.5'
    spec = parse_spec(QUARTER.format(extra=extra))
    car = ridelab.load_vehicle("ctms-bus")

    def travel_ratio(c):
        model = ridelab.build_model(car.with_parameters({"wheel.damping": c}))
        metrics = ridelab.ride_metrics(model, class_spectrum("C"), 20.0, travel=0.03)
        return metrics.travel_ratio["wheel"]

    unconstrained = optimize(parse_spec(QUARTER.format(extra='travel = "30 mm"')))
    assert travel_ratio(unconstrained.parameters["wheel.damping"]) > 0.5  # the limit binds
    limit = brentq(lambda c: travel_ratio(c) - 0.5, 1e3, 6e4, xtol=1e-6)
    result = optimize(spec)
    assert result.feasible
    assert result.parameters["wheel.damping"] == pytest.approx(limit, rel=1e-4)


def test_example_spec_loads():
    spec = load_spec(EXAMPLES / "sweep-half-car.toml")
    assert spec.count == 2000 and spec.base.template == "half-car"


BAD = [
    (
        ('"wheel.damping"', '"wheel.dampng"'),
        "parameters.wheel.dampng: not a parameter of this quarter-car "
        "(did you mean 'wheel.damping'",
    ),
    (('low = "2 kN*s/m"', 'low = "40 kN*s/m"'), "empty range: low 40000 must be below high 30000"),
    (("count = 3", "count = 0"), "a grid needs at least 2 points"),
    (('method = "grid"', 'method = "gird"'), "sampling.method"),
    (("chunk_size = 4", "chunk_sise = 4"), "chunk_sise: unknown key (did you mean 'chunk_size'?)"),
    (('speeds = ["36 km/h", "72 km/h"]', 'speeds = ["36 kg"]'), "scenarios.0.speeds"),
]


@pytest.mark.parametrize(("change", "message"), BAD)
def test_bad_specs_one_line_exit_2_nothing_written(tmp_path, capsys, change, message):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.format(n=5).replace(*change))
    out = tmp_path / "r.parquet"
    code, _, stderr = run_cli(capsys, "sweep", str(spec), "--out", str(out))
    assert code == 2
    assert stderr.count("\n") == 1 and stderr.startswith(f"ridelab: error: {spec}: ")
    assert message in stderr
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["spec.toml"]


def test_zero_designs_and_bad_options(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(sampled_spec("random", 0))
    code, _, stderr = run_cli(capsys, "sweep", str(spec), "--out", str(tmp_path / "r.parquet"))
    assert code == 2 and "sampling.count: 0: expected at least 1 design" in stderr
    spec.write_text(SPEC.format(n=5))
    code, _, stderr = run_cli(capsys, "sweep", str(spec))
    assert code == 2 and "out: missing" in stderr
    code, _, stderr = run_cli(capsys, "optimize", str(spec))
    assert code == 2 and "[optimize]" in stderr


def test_unreachable_scheduler_one_line_exit_2_nothing_written(tmp_path, capsys):
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.format(n=5))
    out = tmp_path / "r.parquet"
    code, _, stderr = run_cli(
        capsys, "sweep", str(spec), "--out", str(out), "--scheduler", f"tcp://127.0.0.1:{port}"
    )
    assert code == 2 and stderr.count("\n") == 1
    assert stderr.startswith("ridelab: error: scheduler: cannot reach")
    assert not out.exists()


def test_existing_results_need_resume_and_the_same_spec(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.format(n=5))
    out = tmp_path / "r.parquet"
    args = ("sweep", str(spec), "--out", str(out), "--scheduler", "synchronous", "--no-progress")
    assert run_cli(capsys, *args)[0] == 0
    code, _, stderr = run_cli(capsys, *args)
    assert code == 2 and "exists; pass --resume" in stderr
    code, stdout, _ = run_cli(capsys, *args, "--resume")
    assert code == 0 and "0 evaluated now, 4 already there" in stdout
    spec.write_text(SPEC.format(n=6))
    code, _, stderr = run_cli(capsys, *args, "--resume")
    assert code == 2 and "holds a sweep of another spec" in stderr


PEAKS = """\
vehicle = "{vehicle}"
seat = ["0.4 m", "0 m"]
metrics = ["peaks", "modal"]

[sampling]
method = "grid"

[parameters]
"front.damping" = {{ low = "800 N*s/m", high = "4000 N*s/m", count = 3 }}
"{second}" = {{ low = {low}, high = {high}, count = 2 }}

[[scenarios]]
name = "bump"
road = "bump:height=40mm,length=1m,position=3m"
speeds = ["30 km/h"]
duration = "2 s"
dt = "1 ms"
"""


@pytest.mark.parametrize(
    ("second", "low", "high"),
    [("rear.spring_rate", 2e4, 4e4), ("front.distance_to_cg", 1.0, 1.4)],  # affine, not
)
def test_peaks_equal_a_simulation_per_design(second, low, high):
    from ridelab.analysis import static_forces

    vehicle = EXAMPLES / "half-car.toml"
    spec = parse_spec(PEAKS.format(vehicle=vehicle, second=second, low=low, high=high))
    values = design_table(spec)
    columns = evaluate_designs(spec, values)
    road = ridelab.parse_road("bump:height=40mm,length=1m,position=3m")
    t = ridelab.time_grid(2.0, 1e-3)
    for v, row in enumerate(values):
        model = ridelab.build_model(
            spec.base.with_parameters(dict(zip(spec.names, row, strict=True)))
        )
        seat = ridelab.body_point_channels(model, "seat", 0.4)
        outputs = ["seat.acceleration", "rear.suspension_deflection", "front.tire_force"]
        run = ridelab.simulate(
            seat, t, ridelab.wheel_inputs(seat, road, 30 / 3.6, t), outputs=outputs
        )
        peaks = np.max(np.abs(run.outputs), axis=1)
        statics = dict(zip([e.label for e in model.elements], static_forces(model), strict=True))
        prefix = "bump/30kmh/"
        assert columns[prefix + "peak_acceleration"][v] == pytest.approx(peaks[0], rel=1e-9)
        assert columns[prefix + "peak_suspension_deflection.rear"][v] == pytest.approx(
            peaks[1], rel=1e-9
        )
        assert columns[prefix + "peak_dynamic_tire_load_ratio.front"][v] == pytest.approx(
            peaks[2] / statics["front.tire"], rel=1e-9
        )


def test_batch_equals_ride_metrics_on_a_user_model():
    structure = ridelab.load_structure(EXAMPLES / "seat-driver-half-car.toml")
    spectrum = class_spectrum("C")
    affine = {
        "seat.damping": [600.0, 1200.0, 2400.0],
        "front.suspension.stiffness": [2e4, 3e4, 4e4],
    }
    batch = ride_metrics_batch(structure, affine, spectrum, [15.0, 30.0], seat=(0.4, 0.0))
    assert _compare(batch, structure, affine, spectrum, [15.0, 30.0], seat=(0.4, 0.0)) < 1e-9
    geometry = {"bodies.body.points.front.x": [1.1, 1.3], "roads.front.x": [1.1, 1.3]}
    batch = ride_metrics_batch(structure, geometry, spectrum, [20.0])
    assert _compare(batch, structure, geometry, spectrum, [20.0]) < 1e-9


def test_resume_evaluates_a_torn_part_again(tmp_path):
    spec = parse_spec(SPEC.format(n=5))
    out = tmp_path / "r.parquet"
    run_sweep(spec, out, scheduler="synchronous", progress=False)
    whole = read_results(out)
    part = out / "part-000002.parquet"
    part.write_bytes(part.read_bytes()[:100])  # as an OS crash may leave it: no footer
    summary = run_sweep(spec, out, scheduler="synchronous", progress=False, resume=True)
    assert (summary.skipped, summary.evaluated) == (3, 1)
    assert read_results(out).equals(whole)


def test_batch_slope_from_a_tiny_base_value():
    # a base value of 5e-324 N m/rad once made the finite-difference step denormal, and the
    # slope of the affine family pure rounding (21 % off on the tyre loads)
    axle = dict(
        spring_rate=1e4, damping=200.0, distance_to_cg=1.0, unsprung_mass=20.0, tire_rate=1e5
    )
    car = Vehicle(
        "full-car",
        Body(mass=300.0, pitch_inertia=300.0, roll_inertia=75.0),
        front=Corner(**axle, track_width=1.5),
        rear=Corner(**axle, track_width=1.5, anti_roll_rate=5e-324),
    )
    parameters = {"front.damping": [800.0, 2500.0], "rear.anti_roll_rate": [0.0, 2e4]}
    spectrum = class_spectrum("C")
    batch = ride_metrics_batch(car, parameters, spectrum, [15.0], tracks="independent")
    assert _compare(batch, car, parameters, spectrum, [15.0], tracks="independent") < 1e-9


def test_contour_and_carpet_figures_show_the_results_grid(tmp_path, capsys):
    # the figures draw exactly the table's numbers: each carpet line is one parameter held,
    # each contour field the metric at the grid's (x, y) pairs, from the results as written
    spec_file = tmp_path / "grid.toml"
    spec_file.write_text(SPEC.format(n=4))
    out = tmp_path / "r.parquet"
    code, _, err = run_cli(
        capsys, "sweep", str(spec_file), "--out", str(out), "--scheduler", "synchronous"
    )
    assert code == 0, err
    results = read_results(out)
    a, v = "C/36kmh/weighted_acceleration_rms", "C/36kmh/suspension_travel_rms.wheel"
    pivot_a = results.pivot(index="wheel.spring_rate", columns="wheel.damping", values=a)
    pivot_v = results.pivot(index="wheel.spring_rate", columns="wheel.damping", values=v)
    xs, ys, grid = grid_values(results, "wheel.damping", "wheel.spring_rate", a)
    assert np.array_equal(grid, pivot_a.to_numpy())
    assert np.array_equal(xs, pivot_a.columns) and np.array_equal(ys, pivot_a.index)

    from ridelab.design import carpet_figure, contour_figure

    carpet = carpet_figure(results, "wheel.damping", "wheel.spring_rate", a, v)
    lines = carpet.axes[0].lines
    assert len(lines) == 4 + 3  # one per damping value, one per spring rate
    for i, line in enumerate(lines[:4]):  # constant damping xs[i], over the spring rates
        assert np.array_equal(line.get_xdata(), pivot_a.to_numpy()[:, i])
        assert np.array_equal(line.get_ydata(), pivot_v.to_numpy()[:, i])
    contour = contour_figure(results, "wheel.damping", "wheel.spring_rate", "C/*/weighted*")
    (filled, _lines) = [c for c in contour.axes[0].collections if hasattr(c, "levels")]
    worst = np.maximum(
        pivot_a.to_numpy(),
        results.pivot(
            index="wheel.spring_rate", columns="wheel.damping", values=a.replace("36", "72")
        ).to_numpy(),
    )  # the pattern's columns: the worst of the two speeds
    assert filled.levels[0] <= worst.min() < filled.levels[1]
    assert filled.levels[-2] < worst.max() <= filled.levels[-1]
    assert contour.axes[0].get_xlabel() == "wheel.damping [N·s/m]"

    # from the command line
    png, svg = tmp_path / "c.png", tmp_path / "k.svg"
    code, stdout, err = run_cli(
        capsys, "contour", str(out), "wheel.damping", "wheel.spring_rate", "C/*/weighted*",
        "--out", str(png),
    )  # fmt: skip
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"figure: {png}" in stdout
    code, _, err = run_cli(
        capsys, "carpet", str(out), "wheel.damping", "wheel.spring_rate", a, v, "--out", str(svg)
    )
    assert code == 0, err
    assert svg.read_text().lstrip().startswith("<?xml")
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["wheel.dampng", "wheel.spring_rate", "C/*/weighted*"], "parameter: 'wheel.dampng' is"),
        (["wheel.damping", "wheel.spring_rate", "C/*/nothing"], "metric: 'C/*/nothing' matches"),
        (["wheel.damping", "wheel.spring_rate", "C/*/weighted*", "--levels", "1"], "levels: 1"),
    ],
)
def test_bad_figure_requests_one_line_exit_2_no_file(tmp_path, capsys, args, message):
    spec_file = tmp_path / "grid.toml"
    spec_file.write_text(SPEC.format(n=2))
    out = tmp_path / "r.parquet"
    assert run_cli(capsys, "sweep", str(spec_file), "--out", str(out), "--scheduler",
                   "synchronous")[0] == 0  # fmt: skip
    figure = tmp_path / "f.png"
    code, _, err = run_cli(capsys, "contour", str(out), *args, "--out", str(figure))
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    for bad, text in (
        (tmp_path / "f.jpg", "expected a .png, .svg or .pdf file"),
        (tmp_path / "none" / "f.png", "does not exist"),
    ):
        code, _, err = run_cli(
            capsys, "contour", str(out), "wheel.damping", "wheel.spring_rate", "C/*/weighted*",
            "--out", str(bad),
        )  # fmt: skip
        assert code == 2 and text in err, err
    # an LHS sweep is no grid
    lhs = tmp_path / "lhs.toml"
    lhs.write_text(sampled_spec("lhs", 6))
    assert run_cli(capsys, "sweep", str(lhs), "--out", str(tmp_path / "l.parquet"),
                   "--scheduler", "synchronous")[0] == 0  # fmt: skip
    code, _, err = run_cli(
        capsys, "carpet", str(tmp_path / "l.parquet"), "wheel.damping", "wheel.spring_rate",
        "C/36kmh/weighted_acceleration_rms", "C/36kmh/suspension_travel_rms.wheel",
        "--out", str(figure),
    )  # fmt: skip
    assert code == 2 and "one row per (wheel.damping, wheel.spring_rate) pair" in err, err
    assert not figure.exists() and not list(tmp_path.glob(".*.tmp"))


def test_a_grid_needs_two_values_of_each_parameter():
    import pandas as pd

    one = pd.DataFrame({"a": [1.0], "b": [2.0], "m": [3.0]})
    with pytest.raises(ParameterError, match="at least two values of each of a and b"):
        grid_values(one, "a", "b", "m")
    line = pd.DataFrame({"a": [1.0, 2.0], "b": [2.0, 2.0], "m": [3.0, 4.0]})
    with pytest.raises(ParameterError, match="at least two values"):
        grid_values(line, "a", "b", "m")
