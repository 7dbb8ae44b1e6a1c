"""The numbers of a vehicle report, computed apart from any figure or page.

:func:`report_data` runs every analysis a report shows on one model (modes, the
free response from each undamped mode and its spectrum, the response to a road,
frequency responses and transfer functions of the body, ride metrics on ISO 8608
roads over a range of speeds, and the published values the preset carries) and
returns them in one frozen :class:`ReportData`. Its :meth:`ReportData.to_dict`
is ``report.json``: every number the report prints (the sampled signals behind
the figures are not included).
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._compat import renamed
from .._errors import ParameterError, RidelabError, VehicleFileError, did_you_mean
from ..analysis._frequency import (
    frequency_response,
    harmonic_steady_state,
    road_frequency_response,
    transfer_functions,
)
from ..analysis._modal import ModalAnalysis, modal_analysis
from ..analysis._ride import ride_metrics
from ..analysis._simulate import default_time_step, mode_initial_state, simulate, time_grid
from ..analysis._spectra import psd, psd_peaks
from ..models._files import (
    DEFAULT_PRESET,
    Published,
    PublishedValue,
    _preset_files,
    load_model,
    load_structure,
    load_vehicle,
    published_values,
)
from ..models._linear import LinearModel
from ..models._structure import Structure, lower
from ..models._templates import template_structure
from ..models._vehicle import Vehicle
from ..roads._profiles import Sine
from ..roads._random import IsoRoad
from ..roads._spec import parse_road
from ..roads._wheel_inputs import input_lags, wheel_inputs
from ..standards.iso_8608 import class_spectrum

__all__ = [
    "DEFAULT_ROAD",
    "DEFAULT_SPEED",
    "REPORT_STEPS",
    "RIDE_CLASSES",
    "RIDE_SPEEDS",
    "FreeResponse",
    "FrequencySection",
    "ParameterRow",
    "PublishedRow",
    "ReportData",
    "RideRow",
    "RideSection",
    "RoadSection",
    "report_data",
]

FloatArray = NDArray[np.float64]

#: The road of a report when none is given: Palli et al. (2022)'s sine, Sec. 3.2.
DEFAULT_ROAD = "sine:amplitude=10mm,wavelength=5m"
#: The speed of a report when none is given [m/s] (50 km/h, Palli et al. 2022, Sec. 3.2).
DEFAULT_SPEED = 50.0 / 3.6
#: ISO 8608 road classes of the ride-metrics table.
RIDE_CLASSES = ("A", "B", "C", "D")
#: Speeds of the ride-metrics table [m/s] (20 to 140 km/h).
RIDE_SPEEDS = tuple(v / 3.6 for v in (20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 140.0))
#: The steps :func:`report_data` reports to its ``progress`` callback, in order.
REPORT_STEPS = (
    "modes",
    "free responses",
    "road response",
    "frequency responses",
    "ride metrics",
)
#: Highest frequency of the frequency responses [Hz], raised to 3x the fastest mode.
BODE_MAX_HZ = 30.0
BODE_MIN_HZ = 0.1


@dataclass(frozen=True)
class ParameterRow:
    """One parameter of the model: name, value [SI], unit and symbol."""

    name: str
    value: float
    unit: str
    symbol: str = ""


@dataclass(frozen=True, eq=False)
class FreeResponse:
    """The free response from one undamped mode shape, at rest, and its spectrum.

    Attributes
    ----------
    mode
        Undamped mode number, 1 = lowest.
    label
        The mode's label.
    frequency
        Its undamped frequency [rad/s].
    dominant
        The coordinate of the shape's largest component (the one whose PSD is shown).
    initial
        Initial displacements [m or rad], ``(n_dof,)``: the shape scaled to 0.01.
    time
        ``(N,)`` [s].
    outputs
        ``(n_dof, N)``: each coordinate [m or rad].
    spectrum_hz, spectrum
        Frequencies [Hz] ``(K,)`` and one-sided PSDs ``(n_dof, K)`` [unit²/Hz]
        (boxcar window, whole record), up to a few times the fastest mode.
    peaks_hz
        PSD peak frequencies [Hz] of each coordinate, highest first.
    """

    mode: int
    label: str
    frequency: float
    dominant: str
    initial: tuple[float, ...]
    time: FloatArray
    outputs: FloatArray
    spectrum_hz: FloatArray
    spectrum: FloatArray
    peaks_hz: dict[str, tuple[float, ...]]

    def to_dict(self) -> dict[str, Any]:
        """Return the numbers (not the signals)."""
        return {
            "mode": self.mode,
            "label": self.label,
            "undamped_frequency_rad_s": self.frequency,
            "dominant": self.dominant,
            "initial_state": list(self.initial),
            "duration_s": float(self.time[-1]),
            "time_step_s": float(self.time[1] - self.time[0]),
            "psd_peaks_hz": {k: list(v) for k, v in self.peaks_hz.items()},
            "psd_peaks_rad_s": {k: [2 * np.pi * f for f in v] for k, v in self.peaks_hz.items()},
        }


@dataclass(frozen=True, eq=False)
class RoadSection:
    """The response to a road at one speed, in time and (sine roads) in steady state.

    Attributes
    ----------
    spec
        The road, as a spec or a description.
    kind
        ``"sine"``, ``"random"`` or ``"profile"``.
    speed
        [m/s].
    frequency
        Forcing frequency of a sine road [rad/s], else None.
    rear_phase
        The explicit rear phase lag [rad] also computed (sine roads), else None.
    input_phases
        Phase lag of each road input with the exact wheelbase delay [rad] (sine roads).
    coordinates, units
        Labels and units of ``outputs``.
    time, outputs
        ``(N,)`` [s] and ``(n_dof, N)`` with the exact delay.
    outputs_rear_phase
        The same with ``rear_phase``, or None.
    steady
        ``{coordinate: (amplitude, phase [rad])}`` with the exact delay (sine roads).
    steady_rear_phase
        The same with ``rear_phase``, or None.
    rms, peak
        Per coordinate over the second half of the record (the exact delay).
    ride
        Ride metrics on this road at this speed (random roads), else None.
    """

    spec: str
    kind: str
    speed: float
    frequency: float | None
    rear_phase: float | None
    input_phases: tuple[float, ...]
    coordinates: tuple[str, ...]
    units: tuple[str, ...]
    time: FloatArray
    outputs: FloatArray
    outputs_rear_phase: FloatArray | None
    steady: dict[str, tuple[float, float]] | None
    steady_rear_phase: dict[str, tuple[float, float]] | None
    rms: dict[str, float]
    peak: dict[str, float]
    ride: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        """Return the numbers (not the signals)."""

        def steady(values: dict[str, tuple[float, float]] | None) -> Any:
            if values is None:
                return None
            return {k: {"amplitude": a, "phase_rad": p} for k, (a, p) in values.items()}

        return {
            "road": self.spec,
            "kind": self.kind,
            "speed_m_s": self.speed,
            "speed_km_h": self.speed * 3.6,
            "forcing_frequency_rad_s": self.frequency,
            "rear_phase_rad": self.rear_phase,
            "input_phases_rad": list(self.input_phases) if self.input_phases else None,
            "duration_s": float(self.time[-1]),
            "units": dict(zip(self.coordinates, self.units, strict=True)),
            "steady_state": steady(self.steady),
            "steady_state_rear_phase": steady(self.steady_rear_phase),
            "rms_second_half": dict(self.rms),
            "peak_second_half": dict(self.peak),
            "ride_metrics": self.ride,
        }


@dataclass(frozen=True, eq=False)
class FrequencySection:
    """Frequency responses and transfer functions of the body's coordinates.

    Attributes
    ----------
    frequency_hz
        ``(K,)`` [Hz], log-spaced.
    output_labels, output_units
        The body coordinates and their units (formerly ``outputs`` and ``units``).
    input_labels
        Each road input, then ``"road"`` (all tyres on one profile, delayed) when the
        model knows where its tyres are (formerly ``inputs``).
    fresp
        ``(p, len(input_labels), K)`` complex, per metre of road: output, input,
        frequency (formerly ``H``, frequency first).
    speed
        The speed of the ``"road"`` column [m/s].
    peaks
        ``{output: {input: (peak magnitude, frequency [Hz])}}``.
    numerators, denominator
        Transfer-function coefficients in ``s``, highest power first:
        ``{output: {input: [...]}}`` and the monic characteristic polynomial.
    """

    frequency_hz: FloatArray
    output_labels: tuple[str, ...]
    output_units: tuple[str, ...]
    input_labels: tuple[str, ...]
    fresp: NDArray[np.complex128]
    speed: float
    peaks: dict[str, dict[str, tuple[float, float]]]
    numerators: dict[str, dict[str, tuple[float, ...]]]
    denominator: tuple[float, ...]

    outputs = renamed("output_labels")
    units = renamed("output_units")
    inputs = renamed("input_labels")
    H = renamed(
        "fresp", lambda fresp: np.moveaxis(fresp, -1, 0), " (axes output, input, frequency)"
    )

    def to_dict(self) -> dict[str, Any]:
        """Return the peaks and the transfer functions (not the sampled responses)."""
        return {
            "frequency_range_hz": [float(self.frequency_hz[0]), float(self.frequency_hz[-1])],
            "points": int(self.frequency_hz.size),
            "outputs": list(self.output_labels),
            "inputs": list(self.input_labels),
            "road_speed_m_s": self.speed,
            "peaks": {
                out: {
                    inp: {"magnitude": mag, "frequency_hz": f, "unit": f"{unit}/m"}
                    for inp, (mag, f) in row.items()
                }
                for (out, row), unit in zip(self.peaks.items(), self.output_units, strict=True)
            },
            "transfer_functions": {
                "denominator": list(self.denominator),
                "numerators": {
                    out: {inp: list(c) for inp, c in row.items()}
                    for out, row in self.numerators.items()
                },
            },
        }


@dataclass(frozen=True)
class RideRow:
    """Ride metrics on one ISO 8608 class at one speed."""

    road_class: str
    speed: float
    metrics: dict[str, Any]


@dataclass(frozen=True)
class RideSection:
    """Ride metrics over ISO 8608 classes and speeds, or why there are none.

    Attributes
    ----------
    rows
        One per class and speed.
    unavailable
        The reason the model has no ride metrics (empty when it has).
    """

    rows: tuple[RideRow, ...]
    unavailable: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Return the table as JSON-ready data."""
        return {
            "unavailable": self.unavailable or None,
            "rows": [
                {
                    "class": r.road_class,
                    "speed_m_s": r.speed,
                    "speed_km_h": r.speed * 3.6,
                    **r.metrics,
                }
                for r in self.rows
            ],
        }

    def table(self, key: str) -> dict[str, list[float]]:
        """Return ``{class: [metric at each speed]}`` for a scalar metric."""
        out: dict[str, list[float]] = {}
        for row in self.rows:
            out.setdefault(row.road_class, []).append(float(row.metrics[key]))
        return out

    @property
    def speeds(self) -> tuple[float, ...]:
        """The speeds [m/s], in order."""
        seen: list[float] = []
        for row in self.rows:
            if row.speed not in seen:
                seen.append(row.speed)
        return tuple(seen)


@dataclass(frozen=True)
class PublishedRow:
    """A published value beside ridelab's.

    Attributes
    ----------
    quantity, where, note, unit
        As in the file's ``[published]`` table.
    published
        The printed value.
    ridelab
        ridelab's value, None where the model has none (a mode without a node).
    relative_difference
        ``(ridelab - published) / |published|`` [-], None without a value.
    status
        ``"agrees"`` within the table's tolerance, else ``"differs"``.
    """

    quantity: str
    where: str
    note: str
    unit: str
    published: float
    ridelab: float | None
    relative_difference: float | None
    status: str


@dataclass(frozen=True, eq=False)
class ReportData:
    """Every number of a vehicle report (see :func:`report_data`).

    Attributes
    ----------
    name, template, source, description
        Of the vehicle (``template`` is ``""`` for a user-defined model).
    parameters
        The model's parameters with units and symbols.
    model
        The linear model analysed.
    structure
        Its parts (bodies, points, connections), for the drawings; None for a bare
        :class:`~ridelab.LinearModel`.
    modes
        The modal analysis.
    free
        The free response from each undamped mode.
    road
        The road response.
    frequency
        Frequency responses and transfer functions of the body.
    ride
        Ride metrics on ISO 8608 roads.
    published
        Published values beside ridelab's (empty without a ``[published]`` table).
    published_source, published_tolerance
        Their citation and the relative tolerance of "agrees".
    """

    name: str
    template: str
    source: str
    description: str
    parameters: tuple[ParameterRow, ...]
    model: LinearModel
    structure: Structure | None
    modes: ModalAnalysis
    free: tuple[FreeResponse, ...]
    road: RoadSection
    frequency: FrequencySection
    ride: RideSection
    published: tuple[PublishedRow, ...] = field(default=())
    published_source: str = ""
    published_tolerance: float = 0.0

    @property
    def title(self) -> str:
        """The report's title: the vehicle's name, or its template."""
        return self.name or self.template or "user-defined model"

    def to_dataframe(self) -> Any:
        """Return the published values beside ridelab's, a row each (empty without any).

        Columns ``quantity``, ``where``, ``unit``, ``published``, ``ridelab``,
        ``relative_difference``, ``status``, ``note``.
        """
        import pandas as pd  # heavy: only when a table is asked for

        columns = ["quantity", "where", "unit", "published", "ridelab"]
        columns += ["relative_difference", "status", "note"]
        rows = [[getattr(row, c) for c in columns] for row in self.published]
        return pd.DataFrame(rows, columns=columns)

    def to_dict(self) -> dict[str, Any]:
        """Return every number of the report as JSON-ready data (``report.json``)."""
        return {
            "vehicle": {
                "name": self.name,
                "model": self.template or "user-defined",
                "source": self.source,
                "description": self.description,
                "coordinates": list(self.model.coordinates),
                "inputs": list(self.model.inputs),
            },
            "parameters": [
                {"name": p.name, "value": p.value, "unit": p.unit, "symbol": p.symbol}
                for p in self.parameters
            ],
            "modes": self.modes.to_dict(),
            "free_responses": [f.to_dict() for f in self.free],
            "road_response": self.road.to_dict(),
            "frequency_response": self.frequency.to_dict(),
            "ride_metrics": self.ride.to_dict(),
            "published": {
                "source": self.published_source or None,
                "tolerance": self.published_tolerance if self.published else None,
                "values": [
                    {
                        "quantity": r.quantity,
                        "where": r.where,
                        "note": r.note,
                        "unit": r.unit,
                        "published": r.published,
                        "ridelab": r.ridelab,
                        "relative_difference": r.relative_difference,
                        "status": r.status,
                    }
                    for r in self.published
                ],
            },
        }


@dataclass(frozen=True, eq=False)
class _Subject:
    """What a report is of: the model, its parts, its published values, its citation."""

    model: LinearModel
    structure: Structure | None
    published: Published = field(default_factory=Published)
    source: str = ""
    description: str = ""


def _resolve(model_or_vehicle: Any) -> _Subject:
    """Return the model, its structure, its published values and its description."""
    if model_or_vehicle is None or isinstance(model_or_vehicle, str | Path):
        structure = load_structure(model_or_vehicle)
        model = load_model(model_or_vehicle)
        published = published_values(model_or_vehicle)
        if not structure.template:
            return _Subject(model, structure, published)
        vehicle = load_vehicle(model_or_vehicle)
        return _Subject(model, structure, published, vehicle.source, _description(model_or_vehicle))
    if isinstance(model_or_vehicle, Vehicle):
        structure = template_structure(model_or_vehicle)
        return _Subject(lower(structure), structure, source=model_or_vehicle.source)
    if isinstance(model_or_vehicle, Structure):
        return _Subject(lower(model_or_vehicle), model_or_vehicle)
    if isinstance(model_or_vehicle, LinearModel):
        return _Subject(model_or_vehicle, None)
    raise ParameterError(
        "vehicle",
        f"cannot report on a {type(model_or_vehicle).__name__}: expected a preset name, a "
        "file, a Vehicle, a Structure or a LinearModel",
    )


def _description(name_or_path: str | Path | None) -> str:
    """Return a vehicle file's ``description`` (the Vehicle does not keep it)."""
    text = DEFAULT_PRESET if name_or_path is None else str(name_or_path)
    presets = _preset_files()
    try:
        raw = presets[text].read_text(encoding="utf-8") if text in presets else None
        if raw is None:
            raw = Path(text).read_text(encoding="utf-8-sig")
        value = tomllib.loads(raw).get("description", "")
    except (OSError, tomllib.TOMLDecodeError):
        return ""
    return value if isinstance(value, str) else ""


def _parameters(model: LinearModel, structure: Structure | None) -> tuple[ParameterRow, ...]:
    if structure is None:
        return ()
    return tuple(ParameterRow(q.name, q.value, q.unit, q.symbol) for q in structure.quantities())


def _free_responses(
    model: LinearModel, modes: ModalAnalysis, duration: float
) -> tuple[FreeResponse, ...]:
    dt = default_time_step(model)
    t = time_grid(duration, dt)
    fastest = max(
        [m.natural_frequency_hz for m in modes.modes] + [m.frequency_hz for m in modes.undamped]
    )
    shown = max(3.0 * fastest, 2.0)  # the spectra shown reach past the fastest mode
    coordinates = model.coordinates
    responses = []
    for number, mode in enumerate(modes.undamped, start=1):
        if not mode.frequency_rad_s > 0:
            continue
        start = mode_initial_state(model, number, modes=modes)
        q0, qdot0 = start.q0, start.qdot0
        result = simulate(model, t, q0=q0, qdot0=qdot0, outputs=coordinates)
        spectra, peaks = [], {}
        frequency = None
        for label, y in zip(coordinates, result.outputs, strict=True):
            # a free response is a transient: a boxcar keeps its energy, no detrending
            spectrum = psd(y, 1.0 / dt, window="boxcar", detrend=False)
            frequency = spectrum.frequency_hz
            spectra.append(spectrum.density)
            peaks[label] = tuple(float(f) for f in psd_peaks(spectrum))
        assert frequency is not None
        keep = frequency <= shown
        shape = mode.normalized_shape()
        responses.append(
            FreeResponse(
                mode=number,
                label=mode.label,
                frequency=mode.frequency_rad_s,
                dominant=coordinates[int(np.argmax(np.abs(shape)))],
                initial=tuple(float(v) for v in q0),
                time=result.time,
                outputs=result.outputs,
                spectrum_hz=frequency[keep],
                spectrum=np.array(spectra)[:, keep],
                peaks_hz=peaks,
            )
        )
    return tuple(responses)


def _road_section(
    model: LinearModel,
    road_spec: Any,
    speed: float,
    rear_phase: float | None,
    duration: float,
) -> RoadSection:
    road = parse_road(road_spec) if isinstance(road_spec, str) else road_spec
    spec = road_spec if isinstance(road_spec, str) else repr(road_spec)
    if not model.input_positions:
        raise ParameterError("road", "the model does not say where its tyres are")
    if rear_phase is not None and not isinstance(road, Sine):
        raise ParameterError("rear_phase", "applies to sine roads only")
    coordinates = model.coordinates
    units = model.coordinate_units
    t = time_grid(duration, default_time_step(model))
    result = simulate(model, t, wheel_inputs(model, road, speed, t), outputs=coordinates)
    second_half = t >= t[-1] / 2
    rms = {
        c: float(np.sqrt(np.mean(y[second_half] ** 2)))
        for c, y in zip(coordinates, result.outputs, strict=True)
    }
    peak = {
        c: float(np.max(np.abs(y[second_half])))
        for c, y in zip(coordinates, result.outputs, strict=True)
    }
    frequency = None
    phases: tuple[float, ...] = ()
    steady = steady_rear = None
    outputs_rear = None
    ride = None
    kind = "profile"
    if isinstance(road, Sine):
        kind = "sine"
        frequency = road.wavenumber * speed
        lags = input_lags(model)
        exact = road.wavenumber * lags  # a tyre d behind the front one: k d later in phase
        phases = tuple(float(p) for p in exact)
        state = harmonic_steady_state(model, frequency, road.amplitude, exact, coordinates)
        steady = {
            c: (float(a), float(p))
            for c, a, p in zip(coordinates, state.amplitude, state.phase, strict=True)
        }
        if rear_phase is not None:
            explicit = np.where(lags > 0, rear_phase, 0.0)
            state = harmonic_steady_state(model, frequency, road.amplitude, explicit, coordinates)
            steady_rear = {
                c: (float(a), float(p))
                for c, a, p in zip(coordinates, state.amplitude, state.phase, strict=True)
            }
            inputs = wheel_inputs(model, road, speed, t, rear_phase=rear_phase)
            outputs_rear = simulate(model, t, inputs, outputs=coordinates).outputs
    elif isinstance(road, IsoRoad):
        kind = "random"
        try:
            ride = ride_metrics(model, road.spectrum, speed, tracks=road.tracks).to_dict()
        except RidelabError as exc:
            ride = {"unavailable": str(exc)}
    return RoadSection(
        spec=spec,
        kind=kind,
        speed=speed,
        frequency=frequency,
        rear_phase=rear_phase,
        input_phases=phases,
        coordinates=coordinates,
        units=units,
        time=result.time,
        outputs=result.outputs,
        outputs_rear_phase=outputs_rear,
        steady=steady,
        steady_rear_phase=steady_rear,
        rms=rms,
        peak=peak,
        ride=ride,
    )


def body_outputs(model: LinearModel) -> tuple[str, ...]:
    """Return the coordinates whose frequency responses a report shows.

    The body's (``body.*``: bounce, pitch, roll) when the model has them, else the
    first body's coordinates.
    """
    body = tuple(c for c in model.coordinates if c.startswith("body."))
    if body:
        return body
    first = model.coordinates[0].split(".")[0]
    return tuple(c for c in model.coordinates if c.split(".")[0] == first)


def _frequency_section(
    model: LinearModel, modes: ModalAnalysis, speed: float, points: int
) -> FrequencySection:
    fastest = max([m.natural_frequency_hz for m in modes.modes] + [0.0])
    f = np.geomspace(BODE_MIN_HZ, max(BODE_MAX_HZ, 3.0 * fastest), points)
    omega = 2.0 * np.pi * f
    outputs = body_outputs(model)
    response = frequency_response(model, omega, outputs)
    fresp = response.fresp
    inputs = tuple(model.inputs)
    if model.input_positions and model.n_inputs > 1:
        road = road_frequency_response(model, omega, speed, outputs)
        fresp = np.concatenate([fresp, road.fresp], axis=1)
        inputs = (*inputs, "road")
    magnitude = np.abs(fresp)
    peaks = {
        out: {
            inp: (
                float(magnitude[i, j, np.argmax(magnitude[i, j])]),
                float(f[np.argmax(magnitude[i, j])]),
            )
            for j, inp in enumerate(inputs)
        }
        for i, out in enumerate(outputs)
    }
    tf = transfer_functions(model, outputs)
    numerators = {
        out: {inp: tuple(float(c) for c in tf.numerator(out, inp)) for inp in model.inputs}
        for out in outputs
    }
    units = tuple(model.coordinate_units[model.coordinates.index(c)] for c in outputs)
    return FrequencySection(
        frequency_hz=f,
        output_labels=outputs,
        output_units=units,
        input_labels=inputs,
        fresp=fresp,
        speed=speed,
        peaks=peaks,
        numerators=numerators,
        denominator=tuple(float(c) for c in tf.denominator),
    )


def _ride_section(
    model: LinearModel, classes: Sequence[str], speeds: Sequence[float]
) -> RideSection:
    tracks = "identical"
    rows = []
    try:
        for road_class in classes:
            spectrum = class_spectrum(road_class)
            for speed in speeds:
                metrics = ride_metrics(model, spectrum, speed, tracks=tracks).to_dict()
                rows.append(RideRow(road_class, float(speed), metrics))
    except RidelabError as exc:  # e.g. a user model without a body.bounce to sit on
        return RideSection((), str(exc))
    return RideSection(tuple(rows))


def published_value(modes: ModalAnalysis, value: PublishedValue) -> float | None:
    """Return ridelab's value of a published quantity (None: the mode has no node).

    Raises
    ------
    VehicleFileError
        If the model has no mode with that label, or no such coordinate.
    """
    group, label, what = value.parts
    candidates = modes.modes if group == "damped" else modes.undamped
    labels = [m.label for m in candidates]
    if label not in labels:
        raise VehicleFileError(
            f"published: {value.quantity!r}: the model has no {group} mode {label!r}"
            f"{did_you_mean(label, labels)}; its {group} modes are {', '.join(labels)}"
        )
    mode: Any = candidates[labels.index(label)]
    if group == "damped":
        return {
            "real_part": float(mode.eigenvalue.real),
            "damped_frequency": mode.damped_frequency_rad_s,
            "natural_frequency": mode.natural_frequency_rad_s,
            "natural_frequency_hz": mode.natural_frequency_hz,
            "damping_ratio": mode.damping_ratio,
        }[what]
    if what.startswith("shape."):
        coordinate = what.removeprefix("shape.")
        if coordinate not in modes.coordinates:
            raise VehicleFileError(
                f"published: {value.quantity!r}: no coordinate {coordinate!r}"
                f"{did_you_mean(coordinate, list(modes.coordinates))}"
            )
        return float(mode.normalized_shape()[modes.coordinates.index(coordinate)])
    return {
        "frequency": mode.frequency_rad_s,
        "frequency_hz": mode.frequency_hz,
        "node": mode.node,
    }[what]


def compare_published(modes: ModalAnalysis, published: Published) -> tuple[PublishedRow, ...]:
    """Return each published value beside ridelab's, with the relative difference.

    Returns
    -------
    tuple of PublishedRow
    """
    rows = []
    for value in published.values:
        ours = published_value(modes, value)
        relative = None
        if ours is not None:
            scale = abs(value.value) if value.value != 0 else 1.0
            relative = (ours - value.value) / scale
        status = (
            "agrees" if relative is not None and abs(relative) <= published.tolerance else "differs"
        )
        rows.append(
            PublishedRow(
                value.quantity,
                value.where,
                value.note,
                value.unit,
                value.value,
                ours,
                relative,
                status,
            )
        )
    return tuple(rows)


def report_data(
    model_or_vehicle: Any = None,
    road: Any = None,
    speed: float | None = None,
    *,
    rear_phase: float | None = None,
    free_duration: float = 30.0,
    road_duration: float = 10.0,
    points: int = 300,
    ride_classes: Sequence[str] = RIDE_CLASSES,
    ride_speeds: Sequence[float] = RIDE_SPEEDS,
    progress: Callable[[str], None] | None = None,
) -> ReportData:
    """Run every analysis of a vehicle report and gather the numbers.

    Parameters
    ----------
    model_or_vehicle
        A preset name or a vehicle or model file (its ``[published]`` values are
        compared), a :class:`~ridelab.Vehicle`, a :class:`~ridelab.Structure` or a
        :class:`~ridelab.LinearModel`; the default preset if None.
    road
        A road spec (``"sine:amplitude=10mm,wavelength=5m"``) or profile;
        :data:`DEFAULT_ROAD` if neither ``road`` nor ``speed`` is given.
    speed
        Forward speed [m/s]; :data:`DEFAULT_SPEED` if neither is given.
    rear_phase
        Sine roads: also compute the response with this rear phase lag [rad] in place
        of the exact wheelbase delay (Palli et al. assume pi).
    free_duration
        Length of each free response [s] (its PSD resolution is ``1 / free_duration``).
    road_duration
        Length of the road response [s].
    points
        Frequencies of the frequency responses (log-spaced).
    ride_classes, ride_speeds
        ISO 8608 classes and speeds [m/s] of the ride-metrics table.
    progress
        Called with each step's name (:data:`REPORT_STEPS`) as it starts.

    Returns
    -------
    ReportData

    Raises
    ------
    ParameterError
        A road without a speed or the reverse, a speed that is not positive, too few
        points or a duration too short.
    VehicleFileError
        A bad vehicle file or ``[published]`` table.

    Examples
    --------
    >>> data = report_data("ctms-bus", free_duration=4.0, road_duration=2.0, points=20,
    ...                    ride_speeds=[20.0])
    >>> [m.label for m in data.modes.modes], data.road.kind
    (['bounce', 'wheel hop'], 'sine')
    >>> [row.status for row in data.published]
    ['agrees', 'agrees', 'agrees', 'agrees']
    """
    step = progress or (lambda name: None)
    if road is None and speed is None:
        road, speed = DEFAULT_ROAD, DEFAULT_SPEED
    _check_request(road, speed, points, free_duration, road_duration)
    step("modes")
    subject = _resolve(model_or_vehicle)
    model, modes = subject.model, modal_analysis(subject.model)
    rows = compare_published(modes, subject.published)  # a bad table fails before the work
    step("free responses")
    free = _free_responses(model, modes, free_duration)
    step("road response")
    road_section = _road_section(model, road, float(speed), rear_phase, road_duration)
    step("frequency responses")
    frequency = _frequency_section(model, modes, float(speed), points)
    step("ride metrics")
    ride = _ride_section(model, ride_classes, ride_speeds)
    return _gathered(subject, modes, rows, free, road_section, frequency, ride)


def _check_request(
    road: Any, speed: float | None, points: int, free_duration: float, road_duration: float
) -> None:
    """Check a report's road, speed, points and durations before any work (see report_data).

    Raises
    ------
    ParameterError
        Naming the first bad one.
    """
    if speed is None:
        raise ParameterError("speed", "missing; a road needs a speed, e.g. 50km/h")
    if road is None:
        raise ParameterError("speed", "given without a road")
    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError("speed", f"{speed:g} m/s must be positive")
    if points < 2:
        raise ParameterError("points", f"{points} must be at least 2")
    for name, value in (("free_duration", free_duration), ("road_duration", road_duration)):
        if not (np.isfinite(value) and value >= 1.0):
            raise ParameterError(name, f"{value:g} s must be at least 1 s")
    if isinstance(road, str):
        parse_road(road)  # a bad spec fails before any work


def _gathered(
    subject: _Subject,
    modes: ModalAnalysis,
    published: tuple[PublishedRow, ...],
    free: tuple[FreeResponse, ...],
    road: RoadSection,
    frequency: FrequencySection,
    ride: RideSection,
) -> ReportData:
    """Return the report's numbers: the subject's description beside each section."""
    model = subject.model
    return ReportData(
        name=model.name,
        template=model.template,
        source=subject.source,
        description=subject.description,
        parameters=_parameters(model, subject.structure),
        model=model,
        structure=subject.structure,
        modes=modes,
        free=free,
        road=road,
        frequency=frequency,
        ride=ride,
        published=published,
        published_source=subject.published.source,
        published_tolerance=subject.published.tolerance if subject.published.values else 0.0,
    )
