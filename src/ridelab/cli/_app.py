"""The ``ridelab`` command line.

User errors (a :class:`~ridelab.RidelabError`) print one line on stderr,
``ridelab: error: <message>``, and exit with code 2; no traceback. Each command parses
its options, calls one library function and prints. The core (models, roads,
analyses, standards) is imported here, as ``import ridelab`` loads it anyway; pandas,
SymPy (``derive``) and matplotlib (``frf --plot``) are imported inside the command
that needs them, for start-up time.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Any, NoReturn

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from .._errors import ParameterError, RidelabError
from .._io import write_table
from .._units import SI_SYMBOL, to_si
from ..analysis._comfort import comfort_summary, read_acceleration_record
from ..analysis._frequency import frequency_response, road_frequency_response
from ..analysis._modal import modal_analysis
from ..analysis._ride import RideMetrics
from ..analysis._runs import RoadRun, ride_on_road, simulate_on_road
from ..models._files import (
    DEFAULT_PRESET,
    list_presets,
    load,
    load_model,
    load_structure,
    lowered,
)
from ..models._structure import Structure, lower
from ..models._vehicle import PER_WHEEL_FIELDS, TEMPLATES, unit_of
from ..roads._random import IsoRoad
from ..roads._spec import parse_road
from ..roads._wheel_inputs import TrackPair
from ._identify import identify_command
from ._report import report_command, reproduce_command
from ._sweep import carpet_command, contour_command, optimize_command, sweep_command

app = typer.Typer(
    name="ridelab",
    help="Vehicle ride dynamics: suspension models, modal analysis, road response, comfort.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

VehicleArgument = Annotated[
    str | None,
    typer.Argument(
        help="A vehicle file (.toml) or a preset name; the default preset if omitted.",
        show_default=False,
    ),
]


def _console() -> Console:
    return Console(highlight=False, soft_wrap=True)


def _g(value: float, digits: int = 6) -> str:
    return f"{value:.{digits}g}"


@app.command("models")
def models_command() -> None:
    """List the vehicle templates and the presets."""
    console = _console()
    templates = Table(title="Templates", title_justify="left")
    for column in ("template", "coordinates", "description"):
        templates.add_column(column, overflow="fold")
    for name, spec in TEMPLATES.items():
        templates.add_row(name, ", ".join(spec.dof), spec.summary)
    console.print(templates)

    presets = Table(title="Presets", title_justify="left")
    for column in ("preset", "template", "vehicle", "source"):
        presets.add_column(column, overflow="fold")
    for name, vehicle in list_presets().items():
        marker = " (default)" if name == DEFAULT_PRESET else ""
        presets.add_row(name + marker, vehicle.template, vehicle.name, vehicle.source)
    console.print(presets)


@app.command("check")
def check_command(
    file: Annotated[str, typer.Argument(help="The vehicle file (.toml) or a preset name.")],
) -> None:
    """Validate a vehicle file and print its parameters in SI units."""
    loaded = load(file)
    console = _console()
    if isinstance(loaded, Structure):  # a user-defined model: its parts and parameters
        structure, model = loaded, lowered(loaded, file)
        console.print(
            f"{file}: valid user-defined model" + (f", {structure.name}" if structure.name else "")
        )
        console.print(f"coordinates: {', '.join(model.coordinates)}")
        console.print(f"road inputs: {', '.join(model.inputs) or 'none'}")
        table = Table(title_justify="left")
        for column in ("parameter", "value", "unit", "symbol"):
            table.add_column(column, overflow="fold")
        for q in structure.quantities():
            table.add_row(q.name, repr(q.value), q.unit, q.symbol)
        console.print(table)
        return
    vehicle = loaded
    console.print(
        f"{file}: valid {vehicle.template}" + (f", {vehicle.name}" if vehicle.name else "")
    )
    if vehicle.source:
        console.print(f"source: {vehicle.source}")
    table = Table(title_justify="left")
    for column in ("parameter", "value", "unit", "note"):
        table.add_column(column, overflow="fold")
    corners = vehicle.corners()
    for key, value in vehicle.parameters().items():
        group, name = key.split(".", 1)
        unit = SI_SYMBOL[unit_of(key)]
        note = ""
        corner = corners.get(group)
        if name in PER_WHEEL_FIELDS and vehicle.template != "quarter-car":
            wheels = vehicle.spec.wheels_per_corner
            other, per = ("wheel", value / wheels) if wheels == 2 else ("axle", 2 * value)
            note = f"per {'axle' if wheels == 2 else 'wheel'} ({key}_per_{other} = {_g(per)})"
        if name == "spring_rate" and corner is not None and corner.coil is not None:
            c = corner.coil
            note = (
                f"coil: G d^4 / (8 D^3 n), d = {_g(c.wire_diameter)} m, "
                f"D = {_g(c.mean_diameter)} m, n = {_g(c.active_coils)}, "
                f"G = {_g(c.shear_modulus)} Pa; a value given for {key} replaces the coil; " + note
            )
        table.add_row(key, repr(value), unit, note)
    console.print(table)


@app.command("derive")
def derive_command(
    vehicle: VehicleArgument = None,
    latex: Annotated[bool, typer.Option("--latex", help="Print LaTeX (amsmath).")] = False,
    matrices: Annotated[
        bool, typer.Option("--matrices", help="Also print M, C, K, Kr and Cr.")
    ] = False,
    polynomial: Annotated[
        bool,
        typer.Option(
            "--polynomial",
            help="Also print det(M s^2 + C s + K), its roots and (up to 2 DOF) the "
            "transfer functions.",
        ),
    ] = False,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the matrices as SymPy strings, as JSON.")
    ] = False,
) -> None:
    """Equations of motion by Lagrange's method (T, U, D), symbolically."""
    from ..symbolic._derive import derive
    from ..symbolic._format import to_latex, to_text

    structure = load_structure(vehicle)
    derivation = derive(structure)
    try:
        lower(structure)
    except RidelabError as exc:  # e.g. a rigid-body mode: the equations still hold
        sys.stderr.write(f"ridelab: note: {exc}\n")
    if as_json:
        data = derivation.to_dict()
        if polynomial:
            poly = derivation.characteristic_polynomial(symbolic=False)
            data["characteristic_polynomial"] = [float(c) for c in poly.all_coeffs()]
            data["roots"] = [[r.real, r.imag] for r in derivation.roots()]
        sys.stdout.write(json.dumps(data, indent=2) + "\n")
    elif latex:
        sys.stdout.write(to_latex(derivation, matrices=matrices, polynomial=polynomial))
    else:
        sys.stdout.write(to_text(derivation, matrices=matrices, polynomial=polynomial))


def _phasor(magnitude: float, phase: float) -> str:
    return f"{magnitude:.4g} ∠ {phase:+.1f}°"


@app.command("modes")
def modes_command(
    vehicle: VehicleArgument = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """Eigenvalues, natural frequencies, damping ratios, mode shapes and nodes."""
    result = modal_analysis(load_model(vehicle))
    if as_json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2) + "\n")
        return
    console = _console()
    title = result.name or result.template
    console.print(
        f"{title} ({result.template or 'user-defined'}): "
        f"{'stable' if result.stable else 'NOT asymptotically stable'}, "
        f"{'proportional' if result.proportional_damping else 'non-proportional'} damping"
    )
    damped = Table(title="Damped modes (state-space eigenvalues)", title_justify="left")
    for column in ("mode", "eigenvalue [1/s]", "ωn [rad/s]", "fn [Hz]", "ωd [rad/s]", "ζ", "shape"):
        damped.add_column(column, overflow="fold")
    for mode in result.modes:
        shape = ", ".join(
            f"{label} {_phasor(*polar)}" for label, polar in mode.shape_polar().items()
        )
        value = mode.eigenvalue
        damped.add_row(
            mode.label,
            f"{value.real:.5g} ± {abs(value.imag):.5g}j",
            f"{mode.natural_frequency_rad_s:.5g}",
            f"{mode.natural_frequency_hz:.4g}",
            f"{mode.damped_frequency_rad_s:.5g}",
            f"{mode.damping_ratio:.4g}",
            shape,
        )
    console.print(damped)
    if result.overdamped:
        real = Table(title="Real (overdamped) eigenvalues", title_justify="left")
        for column in ("motion", "eigenvalue [1/s]", "time constant [s]"):
            real.add_column(column)
        for mode in result.overdamped:
            real.add_row(mode.label, f"{mode.eigenvalue:.5g}", f"{mode.time_constant:.4g}")
        console.print(real)
    undamped = Table(title="Undamped modes (K φ = ω² M φ)", title_justify="left")
    for column in ("mode", "ω [rad/s]", "f [Hz]", "node [m]", "shape (largest = 1)"):
        undamped.add_column(column, overflow="fold")
    for mode in result.undamped:
        shape = ", ".join(
            f"{label} {value:+.4g}"
            for label, value in zip(result.coordinates, mode.normalized_shape(), strict=True)
        )
        node = "—" if mode.node is None else f"{mode.node:+.4g}"
        undamped.add_row(
            mode.label, f"{mode.frequency_rad_s:.5g}", f"{mode.frequency_hz:.4g}", node, shape
        )
    console.print(undamped)
    console.print("node: from the centre of mass, positive forward; pitch positive nose down")


def _quantity(text: str | None, kind: str, field: str) -> float | None:

    if text is None:
        return None
    return to_si(text.strip(), kind, field)


@app.command("road")
def road_command(
    spec: Annotated[str, typer.Argument(help="Road, e.g. 'iso8608:class=C,seed=1'.")],
    length: Annotated[str, typer.Option("--length", help="Profile length, e.g. 200m.")],
    out: Annotated[str, typer.Option("--out", help="Output file (.csv or .parquet).")],
    dx: Annotated[str, typer.Option("--dx", help="Sample spacing (default 0.05 m).")] = "0.05 m",
    track_width: Annotated[
        str | None,
        typer.Option(
            "--track-width",
            help="Write left and right tracks this far apart (elevation_left, "
            "elevation_right; csv:path= reads them back for a full car).",
        ),
    ] = None,
) -> None:
    r"""Sample a road profile from distance 0 to LENGTH and write distance and elevation \[m].

    An ISO 8608 road is realised at its own spacing (the spec's dx, 0.05 m unless
    given) and sampled at --dx, so the file holds the road ridelab simulate drives.
    """
    import pandas as pd

    road = parse_road(spec)
    total = _quantity(length, "length", "length")
    step = _quantity(dx, "length", "dx")
    width = _quantity(track_width, "length", "track_width")
    if not total > 0:
        raise ParameterError("length", f"{total:g} m must be positive")
    if not step > 0 or step > total:
        raise ParameterError("dx", f"{step:g} m must be positive and at most the length")
    if width is not None and not width > 0:
        raise ParameterError("track_width", f"{width:g} m must be positive")
    x = np.arange(int(np.floor(total / step + 1e-9)) + 1) * step
    if isinstance(road, IsoRoad):
        road = road.realize(0.0, total, track_width=width)
    elif width is not None and not isinstance(road, TrackPair):
        road = TrackPair(road, road)
    if x[-1] > _road_end(road):
        raise ParameterError(
            "length", f"{total:g} m runs past the profile's end, {_road_end(road):g} m"
        )
    if isinstance(road, TrackPair):
        frame = pd.DataFrame(
            {
                "distance": x,
                "elevation_left": road.left.elevation(x),
                "elevation_right": road.right.elevation(x),
            }
        )
    else:
        frame = pd.DataFrame({"distance": x, "elevation": road.elevation(x)})
    path = write_table(frame, out)
    _console().print(f"wrote {len(x)} samples to {path}")


def _road_end(road: Any) -> float:
    """Return the last distance a profile (or both tracks of a pair) is defined at [m]."""
    if hasattr(road, "left"):
        return min(road.left.end, road.right.end)
    return road.end


@app.command("simulate")
def simulate_command(
    vehicle: VehicleArgument = None,
    duration: Annotated[str, typer.Option("--duration", help="Simulated time, e.g. 10s.")] = "",
    out: Annotated[str, typer.Option("--out", help="Result file (.csv or .parquet).")] = "",
    road_spec: Annotated[
        str | None, typer.Option("--road", help="Road, e.g. 'sine:amplitude=10mm,wavelength=5m'.")
    ] = None,
    speed: Annotated[str | None, typer.Option("--speed", help="Speed, e.g. 50km/h.")] = None,
    initial_mode: Annotated[
        int | None, typer.Option("--initial-mode", help="Start from undamped mode K (1 = lowest).")
    ] = None,
    rear_phase: Annotated[
        str | None,
        typer.Option(
            "--rear-phase",
            help="Sine roads: rear phase lag instead of the delay, e.g. 180deg "
            "(a plain number is radians).",
        ),
    ] = None,
    dt: Annotated[
        str | None, typer.Option("--dt", help="Time step (default 1 ms or finer).")
    ] = None,
    lift_off: Annotated[
        bool,
        typer.Option(
            "--lift-off", help="Tyres cannot pull: the nonlinear path (adaptive, slower)."
        ),
    ] = False,
    with_psd: Annotated[
        bool, typer.Option("--psd", help="PSD peak frequencies in the summary.")
    ] = False,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print a JSON summary on stdout.")
    ] = False,
) -> None:
    """Simulate a vehicle from an undamped mode, on a road, or both; write every channel."""
    if not duration:
        raise ParameterError("duration", "missing; give --duration, e.g. 10s")
    if not out:
        raise ParameterError("out", "missing; give --out result.csv or result.parquet")
    if not out.lower().endswith((".csv", ".parquet")):
        raise ParameterError("out", f"{out!r}: expected a .csv or .parquet file")
    model = load_model(vehicle)
    T = _quantity(duration, "time", "duration")
    step = _quantity(dt, "time", "dt")
    road = parse_road(road_spec) if road_spec is not None else None
    V = _quantity(speed, "speed", "speed")
    if road is not None and V is None:
        raise ParameterError("speed", "missing; a road needs --speed, e.g. 50km/h")
    if road is None and V is not None:
        raise ParameterError("speed", "given without --road")
    if road is None and initial_mode is None:
        raise ParameterError(
            "simulate", "nothing to simulate: give --road and --speed, --initial-mode, or both"
        )
    run = simulate_on_road(
        model,
        road,
        V,
        T,
        step,
        rear_phase=_quantity(rear_phase, "angle", "rear_phase"),
        lift_off=lift_off,
        initial_mode=initial_mode,
        psd=with_psd,
    )
    path = run.result.write(out)
    if as_json:
        sys.stdout.write(json.dumps(run.to_dict(), indent=2) + "\n")
    else:
        _print_run(run, path)


def _print_run(run: RoadRun, path: Path) -> None:
    """Print where a run was written and its summary, one row per channel."""
    console = _console()
    console.print(f"{run.result.time.size} steps of {run.result.dt:g} s written to {path}")
    table = Table(title_justify="left")
    for column in ("channel", "rms", "peak", "steady-state amplitude", "PSD peaks [Hz]"):
        table.add_column(column, overflow="fold")
    for label, entry in run.summary.items():
        steady = entry.steady_state_amplitude
        table.add_row(
            label,
            f"{entry.rms:.4g}",
            f"{entry.peak:.4g}",
            "" if steady is None else f"{steady:.4g}",
            ", ".join(f"{f:.4g}" for f in entry.psd_peaks_hz or ()),
        )
    console.print(table)


@app.command("frf")
def frf_command(
    vehicle: VehicleArgument = None,
    input_: Annotated[
        str, typer.Option("--input", help="A corner (front, rear, wheel, front_left, ...) or road.")
    ] = "road",
    output: Annotated[str, typer.Option("--output", help="Output channel.")] = "body.bounce",
    speed: Annotated[str | None, typer.Option("--speed", help="Speed (for --input road).")] = None,
    fmin: Annotated[str, typer.Option("--fmin", help="Lowest frequency.")] = "0.1 Hz",
    fmax: Annotated[str, typer.Option("--fmax", help="Highest frequency.")] = "30 Hz",
    points: Annotated[int, typer.Option("--points", help="Frequencies, log-spaced.")] = 400,
    plot: Annotated[
        str | None, typer.Option("--plot", help="Save a Bode plot (.png, .svg).")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """Frequency response from a road input (one tyre, or the road with the wheelbase delay)."""
    model = load_model(vehicle)
    model.channel(output)
    low = _quantity(fmin, "frequency", "fmin")
    high = _quantity(fmax, "frequency", "fmax")
    if not 0 < low < high:
        raise ParameterError("fmin", f"{low:g} Hz must be positive and below fmax = {high:g} Hz")
    if points < 2:
        raise ParameterError("points", f"{points} must be at least 2")
    f = np.geomspace(low, high, points)
    if input_ == "road":
        V = _quantity(speed, "speed", "speed")
        if V is None:
            raise ParameterError("speed", "missing; --input road needs --speed, e.g. 50km/h")
        H = road_frequency_response(model, 2 * np.pi * f, V, [output]).fresp[0, 0]
    else:
        label = f"{input_}.road"
        if label not in model.inputs:
            corners = [i.removesuffix(".road") for i in model.inputs]
            raise ParameterError(
                "input", f"{input_!r}: expected road or one of {', '.join(corners)}"
            )
        H = frequency_response(model, 2 * np.pi * f, [output]).fresp[0, model.inputs.index(label)]
    unit = model.channel(output).unit
    if plot is not None:
        from ..plotting import bode_figure

        bode_figure(f, H, label=f"{output} / {input_}", unit=f"{unit}/m", path=plot)
    data = {
        "frequency_hz": f.tolist(),
        "magnitude": np.abs(H).tolist(),
        "phase_deg": np.degrees(np.angle(H)).tolist(),
    }
    if as_json:
        sys.stdout.write(json.dumps(data) + "\n")
        return
    peak = int(np.argmax(np.abs(H)))
    _console().print(
        f"{output} / {input_}: peak {np.abs(H)[peak]:.4g} {unit}/m at {f[peak]:.4g} Hz"
        + (f"; plot written to {plot}" if plot else "")
    )


def _seat(text: str | None) -> tuple[float, float] | None:

    if text is None:
        return None
    parts = [p for p in text.split(",") if p.strip()]
    if len(parts) not in (1, 2):
        raise ParameterError("seat", f"{text!r}: expected X or X,Y, e.g. 0.4m,0.35m")
    values = [_quantity(p, "length", "seat") for p in parts]
    return (values[0], values[1] if len(values) == 2 else 0.0)


@app.command("ride")
def ride_command(
    vehicle: VehicleArgument = None,
    road_spec: Annotated[
        str, typer.Option("--road", help="A random road, e.g. iso8608:class=C.")
    ] = "",
    speed: Annotated[str, typer.Option("--speed", help="Speed, e.g. 80km/h.")] = "",
    seat: Annotated[str | None, typer.Option("--seat", help="Seat point X,Y from the CG.")] = None,
    travel: Annotated[
        str | None, typer.Option("--travel", help="Available suspension travel.")
    ] = None,
    time_domain: Annotated[
        str | None,
        typer.Option("--time-domain", help="Estimate from a simulation of this duration instead."),
    ] = None,
    lift_off: Annotated[
        bool, typer.Option("--lift-off", help="With --time-domain: tyres cannot pull (nonlinear).")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """Ride comfort (ISO 2631-1), suspension travel and road holding on an ISO 8608 road."""
    if not road_spec:
        raise ParameterError("road", "missing; give --road iso8608:class=C")
    if not speed:
        raise ParameterError("speed", "missing; give --speed, e.g. 80km/h")
    V = _quantity(speed, "speed", "speed")
    model = load_model(vehicle)
    if lift_off and time_domain is None:
        raise ParameterError("lift_off", "needs --time-domain DURATION (a nonlinear simulation)")
    metrics = ride_on_road(
        model,
        road_spec,
        V,
        seat=_seat(seat),
        travel=_quantity(travel, "length", "travel"),
        time_domain=_quantity(time_domain, "time", "time_domain"),
        lift_off=lift_off,
    )
    if as_json:
        sys.stdout.write(json.dumps(metrics.to_dict(), indent=2) + "\n")
    else:
        _print_ride(metrics)


def _print_ride(metrics: RideMetrics) -> None:
    """Print the comfort line and the table of corners."""
    console = _console()
    console.print(
        f"weighted RMS acceleration ({metrics.weighting}) "
        f"{metrics.weighted_acceleration_rms:.4g} m/s² ({metrics.comfort}); "
        f"unweighted {metrics.body_acceleration_rms:.4g} m/s²"
    )
    table = Table(title_justify="left")
    for column in (
        "corner",
        "suspension travel RMS [m]",
        "travel ratio",
        "dynamic tyre load RMS / static",
    ):
        table.add_column(column)
    for corner, value in metrics.suspension_travel_rms.items():
        ratio = metrics.travel_ratio[corner] if metrics.travel_ratio else None
        table.add_row(
            corner,
            f"{value:.4g}",
            "" if ratio is None else f"{ratio:.3g}",
            f"{metrics.dynamic_tire_load_ratio_rms[corner]:.3g}",
        )
    console.print(table)


@app.command("comfort")
def comfort_command(
    record: Annotated[
        str, typer.Argument(help="CSV file with a time column and accelerations [m/s²].")
    ],
    column: Annotated[str, typer.Option("--column", help="The acceleration column.")] = "",
    time_column: Annotated[
        str, typer.Option("--time-column", help="The time column [s].")
    ] = "time",
    weighting_name: Annotated[
        str, typer.Option("--weighting", help="Wk, Wd, Wf, Wc, We or Wj.")
    ] = "Wk",
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")] = False,
) -> None:
    """ISO 2631-1 evaluation of an acceleration record: a_w, VDV, MTVV, crest factor."""
    if not column:
        raise ParameterError("column", "missing; give --column NAME")
    summary = comfort_summary(
        read_acceleration_record(record, column, time_column=time_column), weighting_name
    )
    if as_json:
        sys.stdout.write(json.dumps(summary.to_dict(), indent=2) + "\n")
        return
    _console().print(
        f"{column} ({summary.weighting}): a_w = {summary.weighted_rms:.4g} m/s² "
        f"({summary.comfort}), VDV = {summary.vdv:.4g} m/s^1.75, "
        f"MTVV = {summary.mtvv:.4g} m/s², crest factor {summary.crest_factor:.3g}"
    )


app.command("identify")(identify_command)
app.command("sweep")(sweep_command)
app.command("optimize")(optimize_command)
app.command("contour")(contour_command)
app.command("carpet")(carpet_command)
app.command("report")(report_command)
app.command("reproduce")(reproduce_command)


def _too_large(exc: Exception) -> NoReturn:
    sys.stderr.write(
        f"ridelab: error: not enough memory ({' '.join(str(exc).split())}); "
        "use a shorter duration or length, or a coarser step\n"
    )
    raise SystemExit(2) from None


def main(argv: list[str] | None = None) -> Any:
    """Run the command line; user errors exit with code 2 and one line on stderr."""
    try:
        result = app(args=argv, standalone_mode=False)
    except RidelabError as exc:
        sys.stderr.write(f"ridelab: error: {exc}\n")
        raise SystemExit(2) from None
    except MemoryError as exc:  # e.g. a duration or length far beyond what was meant
        _too_large(exc)
    except ValueError as exc:  # numpy's refusal of an array beyond its address space
        if "Maximum allowed size exceeded" not in str(exc):
            raise
        _too_large(exc)
    except typer.Abort:
        sys.stderr.write("ridelab: aborted\n")
        raise SystemExit(130) from None
    except typer.exceptions.TyperException as exc:  # usage: unknown command or option, ...
        if type(exc).__name__ == "NoArgsIsHelpError":
            app(args=["--help"], standalone_mode=False)
            raise SystemExit(2) from None
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        sys.stderr.write(f"ridelab: error: {' '.join(message.split())} (see ridelab --help)\n")
        raise SystemExit(2) from None
    if isinstance(result, int) and result != 0:
        raise SystemExit(result)
    return None
