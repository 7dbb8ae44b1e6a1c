"""Sweep specifications (TOML): what to vary, on which roads, what to compute and require.

A spec names a base vehicle, the parameters to vary with their ranges, how to sample
them, the scenarios (roads x speeds), the metric groups, constraints and objectives::

    vehicle = "half-car.toml"          # a file (relative to the spec) or a preset name
    seat = ["0.4 m", "0 m"]            # optional: the seat (x, y) from the centre of mass
    travel = "80 mm"                   # optional: available suspension travel
    metrics = ["ride", "modal"]        # ride (random roads), peaks (profiles), modal
    chunk_size = 2000                  # designs per task

    [sampling]
    method = "lhs"                     # grid, lhs (Latin hypercube) or random
    count = 1000                       # lhs and random; a grid takes counts per parameter
    seed = 1

    [parameters]
    "front.damping" = { low = "1 kN*s/m", high = "4 kN*s/m" }
    "front.spring_rate" = { low = "20 kN/m", high = "40 kN/m", scale = "log" }

    [[scenarios]]
    name = "C"
    road = "iso8608:class=C"
    speeds = ["40 km/h", "80 km/h", "120 km/h"]

    [[constraints]]
    metric = "*/travel_ratio.*"        # the worst of every matching result column
    max = 0.33

    objectives = ["C/*/weighted_acceleration_rms", "C/*/dynamic_tire_load_ratio_rms.*"]

(``objectives`` is a top-level key: in TOML it goes before the first table.) Values take
units; plain numbers are SI. Every design gets a stable integer id: its row in the
sampling order (C order over the parameters for a grid), the same for the same spec.
Result columns are ``<scenario>/<speed>/<metric>`` (speed as ``80kmh``) and
``modal/<metric>``; constraints and objectives name columns, with ``*`` wildcards
standing for the worst (largest) of the matching ones.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, ValidationError

from .._errors import ParameterError, RidelabError, did_you_mean
from .._units import to_si, to_si_in
from ..analysis._ride import ride_outputs
from ..models._files import load
from ..models._structure import Structure
from ..models._templates import build_model
from ..models._vehicle import Vehicle
from ..roads._random import IsoRoad
from ..roads._spec import parse_road
from ..standards import iso_2631_1

__all__ = [
    "METRIC_GROUPS",
    "Constraint",
    "OptimizeSpec",
    "ParameterRange",
    "Scenario",
    "SpecError",
    "SweepSpec",
    "design_table",
    "feasible",
    "load_spec",
    "matching",
    "metric_columns",
    "parse_spec",
    "speed_label",
    "worst",
]

FloatArray = NDArray[np.float64]

#: Metric groups a spec may ask for.
METRIC_GROUPS = ("ride", "peaks", "modal")


class SpecError(RidelabError, ValueError):
    """A sweep spec cannot be read or is invalid (one line, naming the field)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _RangeFile(_Strict):
    low: float | str
    high: float | str
    count: int | None = None
    scale: Literal["linear", "log"] = "linear"


class _SamplingFile(_Strict):
    method: Literal["grid", "lhs", "random"]
    count: int | None = None
    seed: int = 0


class _ScenarioFile(_Strict):
    name: str
    road: str
    speeds: list[float | str]
    duration: float | str | None = None
    dt: float | str | None = None


class _ConstraintFile(_Strict):
    metric: str
    max: float | None = None
    min: float | None = None


class _OptimizeFile(_Strict):
    objective: str
    method: Literal["SLSQP", "trust-constr", "COBYLA"] = "SLSQP"
    start: dict[str, float | str] | None = None
    max_iterations: int = 200


class _SpecFile(_Strict):
    vehicle: str
    seat: list[float | str] | None = None
    travel: float | str | None = None
    weighting: str = "Wk"
    metrics: list[str]
    chunk_size: int = 2000
    objectives: list[str] = []
    sampling: _SamplingFile
    parameters: dict[str, _RangeFile]
    scenarios: list[_ScenarioFile]
    constraints: list[_ConstraintFile] = []
    optimize: _OptimizeFile | None = None


@dataclass(frozen=True)
class ParameterRange:
    """One varied parameter.

    Attributes
    ----------
    name
        Dotted parameter name, e.g. ``"front.damping"``.
    low, high
        Range [SI], ``low < high``.
    count
        Grid points (grid sampling only), >= 2; None otherwise.
    scale
        ``"linear"`` or ``"log"`` (uniform in the logarithm; needs ``low > 0``).
    """

    name: str
    low: float
    high: float
    count: int | None
    scale: str

    def from_unit(self, u: FloatArray) -> FloatArray:
        """Map ``u`` in ``[0, 1]`` onto the range [SI]."""
        if self.scale == "log":
            return np.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)

    def to_unit(self, value: FloatArray) -> FloatArray:
        """Map values [SI] onto ``[0, 1]`` (the inverse of :meth:`from_unit`)."""
        value = np.asarray(value, dtype=float)
        if self.scale == "log":
            return (np.log(value) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        return (value - self.low) / (self.high - self.low)


@dataclass(frozen=True)
class Scenario:
    """A road at some speeds.

    Attributes
    ----------
    name
        Label of the result columns.
    road
        The road (an :class:`~ridelab.IsoRoad` for ride metrics, a profile for peaks).
    road_text
        The road as written in the spec.
    speeds
        Speeds [m/s], > 0.
    kind
        ``"random"`` (an ISO 8608 road: ride metrics) or ``"profile"`` (peaks).
    duration, dt
        Simulated time and step [s] of a profile scenario.
    """

    name: str
    road: Any
    road_text: str
    speeds: tuple[float, ...]
    kind: str
    duration: float | None
    dt: float | None


@dataclass(frozen=True)
class Constraint:
    """A feasibility condition on the result columns that ``metric`` matches.

    Attributes
    ----------
    metric
        A column name, or a pattern with ``*`` wildcards.
    max, min
        Bounds [SI] on the largest and on the smallest of the matching values.
    """

    metric: str
    max: float | None
    min: float | None


@dataclass(frozen=True)
class OptimizeSpec:
    """What ``ridelab optimize`` minimises, and how."""

    objective: str
    method: str
    start: dict[str, float] | None
    max_iterations: int


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep spec, everything in SI (module notes).

    Attributes
    ----------
    text
        The spec file's text, recorded in the results' metadata.
    digest
        SHA-256 (hex) of ``text`` and of the base vehicle's parameter values, identifying
        the sweep on ``--resume``.
    base
        The base vehicle (or user-defined model).
    vehicle
        The vehicle as named in the spec.
    seat, travel, weighting
        As :func:`ridelab.ride_metrics`.
    metrics
        Metric groups, a subset of :data:`METRIC_GROUPS`.
    chunk_size
        Designs per task.
    method, count, seed
        Sampling.
    parameters
        The varied parameters, in order.
    scenarios
        Roads x speeds.
    constraints
        Feasibility conditions on result columns.
    objectives
        Result columns (patterns) to minimise together (the Pareto front).
    optimize
        What ``ridelab optimize`` minimises, or None.
    """

    text: str
    digest: str
    base: Vehicle | Structure
    vehicle: str
    seat: tuple[float, float] | None
    travel: float | None
    weighting: str
    metrics: tuple[str, ...]
    chunk_size: int
    method: str
    count: int
    seed: int
    parameters: tuple[ParameterRange, ...]
    scenarios: tuple[Scenario, ...]
    constraints: tuple[Constraint, ...]
    objectives: tuple[str, ...]
    optimize: OptimizeSpec | None

    @property
    def names(self) -> tuple[str, ...]:
        """The varied parameters' names."""
        return tuple(p.name for p in self.parameters)

    @property
    def n_designs(self) -> int:
        """Number of designs."""
        return self.count

    @property
    def n_chunks(self) -> int:
        """Number of chunks (tasks)."""
        return -(-self.count // self.chunk_size)

    def chunk_ids(self, chunk: int) -> NDArray[np.int64]:
        """Return the design ids of chunk ``chunk``."""
        start = chunk * self.chunk_size
        return np.arange(start, min(start + self.chunk_size, self.count), dtype=np.int64)


def speed_label(speed: float) -> str:
    """Return the column label of a speed [m/s], in km/h: ``"80kmh"``."""
    return f"{round(speed * 3.6, 6):g}kmh"


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec file.

    Parameters
    ----------
    path
        The ``.toml`` file; a vehicle file it names is relative to its folder.

    Returns
    -------
    SweepSpec

    Raises
    ------
    SpecError
        One line naming the file and the field.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError(f"{path}: cannot read the spec ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise SpecError(f"{path}: not a UTF-8 text file") from None
    try:
        return parse_spec(text, folder=path.parent)
    except RidelabError as exc:
        raise SpecError(f"{path}: {exc}") from None


def _pydantic_message(exc: ValidationError) -> str:
    error = exc.errors()[0]
    loc = [str(part) for part in error["loc"]]
    field = ".".join(loc)
    if error["type"] == "extra_forbidden":
        parent: Any = _SpecFile
        for part in loc[:-1]:
            if part.isdigit() or parent is None:
                continue
            annotation = (
                parent.model_fields[part].annotation if part in parent.model_fields else None
            )
            parent = next(
                (
                    c
                    for c in (annotation, *getattr(annotation, "__args__", ()))
                    if isinstance(c, type) and issubclass(c, BaseModel)
                ),
                None,
            )
        choices = list(parent.model_fields) if parent is not None else []
        return f"{field}: unknown key{did_you_mean(loc[-1], choices)}"
    if error["type"] == "missing":
        return f"{field}: missing"
    return f"{field}: {error['msg']}"


def parse_spec(text: str, *, folder: str | Path = ".") -> SweepSpec:
    """Validate the text of a sweep spec (see the module notes).

    Parameters
    ----------
    text
        TOML.
    folder
        Where a vehicle file named in the spec is looked for.

    Returns
    -------
    SweepSpec

    Raises
    ------
    SpecError
        For malformed TOML or an invalid field, naming it.
    """
    data = _validated(text)
    base = _load_base(data.vehicle, folder)
    seat = _seat(data.seat)
    travel = None if data.travel is None else to_si(data.travel, "length", "travel")
    if travel is not None and not travel > 0:
        raise SpecError(f"travel: {travel:g} m must be positive")
    try:
        iso_2631_1.weighting(data.weighting)
    except RidelabError as exc:
        raise SpecError(f"weighting: {exc}") from None
    metrics = _metrics(data.metrics)
    if data.chunk_size < 1:
        raise SpecError(f"chunk_size: {data.chunk_size} must be at least 1")
    ranges = _ranges(data.parameters, data.sampling.method, base)
    count = _count(data.sampling, ranges)
    scenarios = _scenarios(data.scenarios, metrics)
    constraints = []
    for i, item in enumerate(data.constraints):
        if item.max is None and item.min is None:
            raise SpecError(f"constraints.{i}: give max, min or both")
        constraints.append(Constraint(item.metric, item.max, item.min))
    optimize = _optimize_spec(data.optimize, ranges, base)
    # the vehicle's values too: a resumed sweep must not mix two versions of its file
    identity = text + "\n" + json.dumps(base.parameters(), sort_keys=True)
    spec = SweepSpec(
        text=text,
        digest=hashlib.sha256(identity.encode()).hexdigest(),
        base=base,
        vehicle=data.vehicle,
        seat=seat,
        travel=travel,
        weighting=data.weighting,
        metrics=metrics,
        chunk_size=data.chunk_size,
        method=data.sampling.method,
        count=count,
        seed=data.sampling.seed,
        parameters=ranges,
        scenarios=scenarios,
        constraints=tuple(constraints),
        objectives=tuple(data.objectives),
        optimize=optimize,
    )
    _check_patterns(spec)
    return spec


def _validated(text: str) -> _SpecFile:
    """Return the spec's TOML, checked for its keys and their types."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"malformed TOML: {exc}") from None
    try:
        return _SpecFile.model_validate(raw)
    except ValidationError as exc:
        raise SpecError(_pydantic_message(exc)) from None


def _load_base(vehicle: str, folder: str | Path) -> Vehicle | Structure:
    """Return the spec's vehicle: a preset name, or a file relative to the spec."""
    named = Path(folder) / vehicle
    where = str(named) if named.exists() or vehicle.endswith(".toml") else vehicle
    try:
        return load(where)
    except RidelabError as exc:
        raise SpecError(f"vehicle: {exc}") from None


def _seat(seat: list[float | str] | None) -> tuple[float, float] | None:
    if seat is None:
        return None
    if len(seat) != 2:
        raise SpecError(f"seat: expected [x, y], got {len(seat)} values")
    return (to_si(seat[0], "length", "seat.x"), to_si(seat[1], "length", "seat.y"))


def _metrics(groups: list[str]) -> tuple[str, ...]:
    metrics = tuple(groups)
    if not metrics:
        raise SpecError(f"metrics: empty; expected some of {', '.join(METRIC_GROUPS)}")
    for group in metrics:
        if group not in METRIC_GROUPS:
            hint = did_you_mean(group, list(METRIC_GROUPS))
            raise SpecError(
                f"metrics: {group!r} is not a metric group{hint}; expected "
                f"{', '.join(METRIC_GROUPS)}"
            )
    return metrics


def _ranges(
    parameters: dict[str, _RangeFile], method: str, base: Vehicle | Structure
) -> tuple[ParameterRange, ...]:
    """Return the varied parameters, checked against the base and the sampling method."""
    if not parameters:
        raise SpecError("parameters: name at least one parameter to vary")
    ranges = []
    named: dict[str, str] = {}
    for name, item in parameters.items():
        field = f"parameters.{name}"
        try:
            key, unit = base.resolve(name)[0], base.parameter_unit(name)
        except ParameterError as exc:
            raise SpecError(f"{field}: {exc.problem.removeprefix('is ')}") from None
        if key in named:
            raise SpecError(f"{field}: names the same parameter as {named[key]}")
        named[key] = name
        low = to_si_in(item.low, unit, f"{field}.low")
        high = to_si_in(item.high, unit, f"{field}.high")
        if not low < high:
            raise SpecError(f"{field}: empty range: low {low:g} must be below high {high:g} (SI)")
        if item.scale == "log" and not low > 0:
            raise SpecError(f"{field}.low: {low:g} must be positive on a log scale")
        if method == "grid":
            if item.count is None:
                raise SpecError(f"{field}.count: missing; a grid needs the points per parameter")
            if item.count < 2:
                raise SpecError(f"{field}.count: {item.count}: a grid needs at least 2 points")
        elif item.count is not None:
            raise SpecError(f"{field}.count: only for grid sampling; give sampling.count")
        ranges.append(ParameterRange(name, low, high, item.count, item.scale))
    return tuple(ranges)


def _count(sampling: _SamplingFile, ranges: tuple[ParameterRange, ...]) -> int:
    """Return the number of designs: the grid's points, or ``sampling.count``."""
    if sampling.method == "grid":
        if sampling.count is not None:
            raise SpecError("sampling.count: a grid takes its counts per parameter")
        return math.prod(r.count for r in ranges if r.count is not None)
    if sampling.count is None:
        raise SpecError(
            f"sampling.count: missing; {sampling.method} sampling needs a number of designs"
        )
    if sampling.count < 1:
        raise SpecError(f"sampling.count: {sampling.count}: expected at least 1 design")
    return sampling.count


def _scenarios(items: list[_ScenarioFile], metrics: tuple[str, ...]) -> tuple[Scenario, ...]:
    """Return the scenarios, each checked, and check that each metric group has its road."""
    if not items:
        raise SpecError("scenarios: give at least one road with its speeds")
    scenarios: list[Scenario] = []
    for i, item in enumerate(items):
        field = f"scenarios.{i}"
        if not item.name or "/" in item.name or item.name == "modal":
            raise SpecError(f"{field}.name: {item.name!r}: expected a label without '/'")
        if item.name in {s.name for s in scenarios}:
            raise SpecError(f"{field}.name: {item.name!r} is used twice")
        scenarios.append(_scenario(item, field, metrics))
    for group, kind in (("ride", "random"), ("peaks", "profile")):
        if group in metrics and not any(s.kind == kind for s in scenarios):
            raise SpecError(f"metrics: {group!r} needs a {kind} road among the scenarios")
    return tuple(scenarios)


def _scenario(item: _ScenarioFile, field: str, metrics: tuple[str, ...]) -> Scenario:
    """Return one scenario: its road, its speeds and, for a profile, its time grid."""
    try:
        road = parse_road(item.road)
    except RidelabError as exc:
        raise SpecError(f"{field}.road: {exc}") from None
    if not item.speeds:
        raise SpecError(f"{field}.speeds: empty")
    speeds = tuple(to_si(v, "speed", f"{field}.speeds") for v in item.speeds)
    for v in speeds:
        if not v > 0:
            raise SpecError(f"{field}.speeds: {v:g} m/s must be positive")
    if len({speed_label(v) for v in speeds}) != len(speeds):
        raise SpecError(f"{field}.speeds: a speed is given twice")
    kind = "random" if isinstance(road, IsoRoad) else "profile"
    duration = dt = None
    if kind == "random":
        if "ride" not in metrics:
            raise SpecError(f"{field}: a random road gives ride metrics: add 'ride' to metrics")
        if item.duration is not None or item.dt is not None:
            raise SpecError(f"{field}.duration: only for profile roads (time-domain peaks)")
    else:
        if "peaks" not in metrics:
            raise SpecError(f"{field}: a profile road gives peaks: add 'peaks' to metrics")
        if item.duration is None:
            raise SpecError(f"{field}.duration: missing; a profile road needs a duration")
        duration = to_si(item.duration, "time", f"{field}.duration")
        dt = 1e-3 if item.dt is None else to_si(item.dt, "time", f"{field}.dt")
        if not (duration > 0 and dt > 0 and dt < duration):
            raise SpecError(f"{field}: need 0 < dt < duration")
    return Scenario(item.name, road, item.road, speeds, kind, duration, dt)


def _optimize_spec(
    item: _OptimizeFile | None, ranges: tuple[ParameterRange, ...], base: Vehicle | Structure
) -> OptimizeSpec | None:
    """Return the ``[optimize]`` table in SI, its start naming varied parameters only."""
    if item is None:
        return None
    start = None
    if item.start is not None:
        start = {}
        names = [r.name for r in ranges]
        for name, value in item.start.items():
            if name not in names:
                hint = did_you_mean(name, names, n=3, cutoff=0.5)
                raise SpecError(f"optimize.start.{name}: not a varied parameter{hint}")
            start[name] = to_si_in(value, base.parameter_unit(name), name)
    return OptimizeSpec(item.objective, item.method, start, item.max_iterations)


def _check_patterns(spec: SweepSpec) -> None:
    """Check that every constraint and objective matches some result column."""
    columns = metric_columns(spec)
    patterns = [(f"constraints.{i}.metric", c.metric) for i, c in enumerate(spec.constraints)]
    patterns += [(f"objectives.{i}", o) for i, o in enumerate(spec.objectives)]
    if spec.optimize is not None:
        patterns.append(("optimize.objective", spec.optimize.objective))
    for field, pattern in patterns:
        if not fnmatch.filter(columns, pattern):
            hint = did_you_mean(pattern, columns, n=2, cutoff=0.5)
            raise SpecError(f"{field}: {pattern!r} matches no result column{hint}")


def metric_columns(spec: SweepSpec) -> list[str]:
    """Return the names of the metric columns a sweep of ``spec`` writes, in order."""
    model = build_model(spec.base)
    corners = [label.removesuffix(".road") for label in model.inputs]
    ride = ["body_acceleration_rms", "weighted_acceleration_rms"]
    ride += [f"suspension_travel_rms.{c}" for c in corners]
    if spec.travel is not None:
        ride += [f"travel_ratio.{c}" for c in corners]
    ride += [f"dynamic_tire_load_ratio_rms.{c}" for c in corners]
    peaks = ["peak_acceleration"]
    peaks += [f"peak_suspension_deflection.{c}" for c in corners]
    peaks += [f"peak_dynamic_tire_load_ratio.{c}" for c in corners]
    columns = []
    for scenario in spec.scenarios:
        names = ride if scenario.kind == "random" else peaks
        for speed in scenario.speeds:
            columns += [f"{scenario.name}/{speed_label(speed)}/{m}" for m in names]
    if "modal" in spec.metrics:
        for k in range(model.n_dof):
            columns += [f"modal/mode{k + 1}.frequency_hz", f"modal/mode{k + 1}.damping_ratio"]
    ride_outputs(model, spec.seat)  # a seat the model cannot take fails here
    return columns


def design_table(spec: SweepSpec) -> FloatArray:
    """Return the designs of a spec, ``(n_designs, n_parameters)`` [SI]; row ``i`` is id ``i``.

    Grid: every combination, the last parameter varying fastest. Latin hypercube
    (:class:`scipy.stats.qmc.LatinHypercube`) and random (NumPy's default generator):
    seeded by ``sampling.seed``.

    Examples
    --------
    >>> spec = parse_spec('''
    ... vehicle = "ctms-bus"
    ... metrics = ["ride"]
    ... [sampling]
    ... method = "grid"
    ... [parameters]
    ... "wheel.damping" = { low = 1e4, high = 3e4, count = 3 }
    ... [[scenarios]]
    ... name = "C"
    ... road = "iso8608:class=C"
    ... speeds = [20]
    ... ''')
    >>> design_table(spec)[:, 0].tolist()
    [10000.0, 20000.0, 30000.0]
    """
    P = len(spec.parameters)
    if spec.method == "grid":
        axes = [np.linspace(0.0, 1.0, r.count or 2) for r in spec.parameters]
        mesh = np.meshgrid(*axes, indexing="ij")
        unit = np.stack([m.ravel() for m in mesh], axis=1)
    elif spec.method == "lhs":
        from scipy.stats import qmc  # heavy: only for a Latin hypercube

        unit = qmc.LatinHypercube(d=P, rng=np.random.default_rng(spec.seed)).random(spec.count)
    else:
        unit = np.random.default_rng(spec.seed).random((spec.count, P))
    values = np.empty_like(unit)
    for j, r in enumerate(spec.parameters):
        values[:, j] = r.from_unit(unit[:, j])
        if spec.method == "grid":  # the ends exactly, not through rounding
            values[unit[:, j] == 0.0, j] = r.low
            values[unit[:, j] == 1.0, j] = r.high
    return values


def matching(frame: Any, pattern: str) -> FloatArray:
    """Return the columns of ``frame`` that ``pattern`` matches, ``(rows, k)``.

    ``frame`` is a pandas DataFrame or a dict of equal-length arrays.

    Raises
    ------
    ParameterError
        If no column matches.
    """
    names = [str(c) for c in (frame.columns if hasattr(frame, "columns") else frame)]
    columns = fnmatch.filter(names, pattern)
    if not columns:
        hint = did_you_mean(pattern, names, n=2, cutoff=0.5)
        raise ParameterError("metric", f"{pattern!r} matches no result column{hint}")
    return np.column_stack([np.asarray(frame[c], dtype=float) for c in columns])


def worst(frame: Any, pattern: str) -> FloatArray:
    """Return the largest value, row by row, of the columns ``pattern`` matches."""
    return np.max(matching(frame, pattern), axis=1)


def feasible(frame: Any, constraints: tuple[Constraint, ...]) -> NDArray[np.bool_]:
    """Return which rows of a results table meet every constraint (NaN fails).

    A ``max`` bounds the largest of the matching columns, a ``min`` the smallest.
    """
    rows = len(frame) if hasattr(frame, "columns") else len(next(iter(frame.values())))
    ok = np.ones(rows, dtype=bool)
    for c in constraints:
        values = matching(frame, c.metric)
        if c.max is not None:
            ok &= np.max(values, axis=1) <= c.max
        if c.min is not None:
            ok &= np.min(values, axis=1) >= c.min
    return ok
