"""A table of the numbers ridelab computes, to hold a refactor to "every number unchanged".

``collect()`` computes, through ridelab's public API only (``ridelab``, ``ridelab.design``,
``ridelab.report``, ``ridelab.symbolic``, ``ridelab.standards``), several ten thousand numbers
over every preset and every example model: modes and shapes, the linear form and its state
spaces, frequency responses and transfer functions at fixed frequencies, random-road responses
and ride metrics, time simulations (linear, batched, nonlinear), spectra, the ISO 2631-1 and
ISO 8608 functions, road profiles, the symbolic matrices, the paper's reproduction, a report's
numbers, and the iterative solvers (identification, optimisation) and a sweep.

Each number is a :class:`Row` ``(group, key, value, rtol)``. ``group`` names one quantity (a
channel, a mode shape, an FRF column, a matrix row): the largest ``|value|`` in a group scales
its tolerance, ``1e-12`` of it. ``key`` is unique and readable and begins with the group.
``rtol`` is empty except for the outputs of iterative solvers (groups ``iterative/...``), which
carry the solver's own tolerance. ``tests/test_core_numbers.py`` compares ``collect()`` with the
table kept in ``tests/data/core_numbers.csv.gz``, written at commit 29c68e2 (the commit before
the "One core" refactor of issue 13) by::

    python scripts/core_numbers.py --write tests/data/core_numbers.csv.gz

**Keys are the contract, extraction is not.** Every number is read from a result object by a
small named function below (``_damped_modes``, ``_frf``, ``_batch_frf`` ...). When a public
name changes (a result field renamed, an axis order changed), change only that function, so
that it hands back the same quantities under the same keys; never change a key to follow an
API.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import io
import math
import sys
import tempfile
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

import ridelab
from ridelab import design, report, symbolic
from ridelab.standards import iso_2631_1, iso_8608

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
TABLE = ROOT / "tests" / "data" / "core_numbers.csv.gz"
MADE_AT = "29c68e2"
HEADER = ("group", "key", "value", "rtol")

# fixed evaluation points
FREQUENCIES_HZ = np.geomspace(0.05, 40.0, 12)
ROAD_SPEED = 20.0  # m/s
RIDE_SPEEDS = (15.0, 30.0)  # m/s
TRAVEL = 0.08  # m
SEAT = (0.4, 0.0)  # m from the centre of mass
ROAD_PSD_HZ = np.array([0.5, 1.0, 2.0, 5.0, 10.0, 20.0])
TF_POINTS = np.array([-1.0 + 2.0j, 0.3 + 10.0j, -5.0 + 60.0j, 8.0j])
HARMONIC_HZ = (0.8, 1.5, 9.0)
SIM_DURATION = 2.0  # s
FREE_DURATION = 8.0  # s, for the PSD of a free response
N_SAMPLES = 6  # samples kept from each simulated channel
VARIANT_FACTORS = (0.8, 1.0, 1.25)

# Iterative solvers, each to its stated tolerance. The identification's least_squares and the
# optimiser's SLSQP stop on ftol = 1e-12 (on the cost): near a minimum the cost is quadratic
# in the parameters, so the parameters (and what follows from them) hold to sqrt(ftol).
IDENTIFY_RTOL = 1e-6
OPTIMIZE_RTOL = 1e-6
# The nonlinear path's DOP853 holds rtol = 1e-9 per step; over a run with event restarts the
# global error is larger: 1e-6 of a channel's largest value.
NONLINEAR_RTOL = 1e-6
DEFAULT_RTOL = 1e-12
# The transfer functions' numerator coefficients are ill-conditioned: a change of one ulp in
# every parameter moves them by up to 4e-5 of a polynomial's largest coefficient (ctms-bus's
# tyre force), so their values are held to 1e-3. The denominators hold to 1e-12.
TF_NUMERATOR_RTOL = 1e-3
# A channel whose largest value is below this fraction of the largest of its unit in the same
# analysis is zero but for rounding (the full car's roll on identical tracks): its tolerance is
# then its unit's, and a phase of it is undefined (nan).
NEGLIGIBLE = 1e-9
# ISO 8608 roads at the vehicles are sampled at a dx that divides no wheelbase: a rear tyre's
# level lead-in holds the first sample behind it, which flips by one sample where the wheelbase
# is a multiple of dx (4.75 m at the default 0.05 m).
ROAD_DX = 0.0437
ABSOLUTE_FLOOR = 1e-300


@dataclass(frozen=True, slots=True)
class Row:
    """One number of the table.

    Attributes
    ----------
    group
        The quantity whose largest ``|value|`` scales the tolerance.
    key
        A unique, readable label, beginning with the group.
    value
        The number (``nan`` where the quantity is undefined, e.g. a mode without a node).
    rtol
        The tolerance relative to the group's largest value; ``None`` for the default 1e-12.
    """

    group: str
    key: str
    value: float
    rtol: float | None = None


@dataclass
class _Table:
    """Collects rows, refusing a key twice."""

    rows: list[Row] = field(default_factory=list)
    keys: set[str] = field(default_factory=set)
    families: dict[str, str] = field(default_factory=dict)

    def add(
        self,
        group: str,
        label: str,
        value: Any,
        rtol: float | None = None,
        family: str | None = None,
    ) -> None:
        """Add a row; ``family`` names the quantity of the same unit a negligible group joins."""
        key = f"{group}/{label}"
        if key in self.keys:
            raise ValueError(f"key {key!r} is made twice")
        self.keys.add(key)
        self.rows.append(Row(group, key, math.nan if value is None else float(value), rtol))
        if family is not None:
            self.families[group] = family

    def finished(self) -> list[Row]:
        """Return the rows, each negligible group (see ``NEGLIGIBLE``) moved into its family.

        A family that takes a group gets a row ``<family>/largest``, its largest |value|, so
        that the moved rows are held to 1e-12 of it.
        """
        largest: dict[str, float] = {}
        for row in self.rows:
            if math.isfinite(row.value):
                for name in (row.group, self.families.get(row.group)):
                    if name is not None:
                        largest[name] = max(largest.get(name, 0.0), abs(row.value))
        moved = {
            group: family
            for group, family in self.families.items()
            if largest.get(group, 0.0) <= NEGLIGIBLE * largest.get(family, 0.0)
        }
        rows = [replace(row, group=moved.get(row.group, row.group)) for row in self.rows]
        for family in sorted(set(moved.values())):
            rows.append(Row(family, f"{family}/largest", largest[family]))
        return rows

    def values(self, group: str, labels: Iterable[Any], values: Iterable[Any], **kw: Any) -> None:
        for label, value in zip(labels, values, strict=True):
            self.add(group, str(label), value, **kw)

    def complex(self, group: str, label: str, value: complex, **kw: Any) -> None:
        self.add(group, f"{label}.re", np.real(value), **kw)
        self.add(group, f"{label}.im", np.imag(value), **kw)

    def matrix(self, prefix: str, rows: Sequence[str], columns: Sequence[str], a: Any) -> None:
        """One group per row of ``a``, keyed by the column labels."""
        a = np.asarray(a)
        for i, row in enumerate(rows):
            if np.iscomplexobj(a):
                for j, column in enumerate(columns):
                    self.complex(f"{prefix}/{row}", column, a[i, j])
            else:
                self.values(f"{prefix}/{row}", columns, a[i])


# ----------------------------------------------------------------------------- the models


def _models() -> dict[str, Any]:
    """Every preset and every example model file, by a short name: the vehicle or structure."""
    sources: dict[str, Any] = {name: ridelab.load_vehicle(name) for name in ridelab.list_presets()}
    for path in sorted(EXAMPLES.glob("*.toml")):
        if "sweep" in path.stem:  # a sweep spec, not a model: see _iterative
            continue
        try:
            sources[path.stem] = ridelab.load_vehicle(path)
        except ridelab.VehicleFileError:  # a user-defined model ([bodies])
            sources[path.stem] = ridelab.load_structure(path)
    return sources


def _parameters(source: Any) -> dict[str, float]:
    """Return the SI parameters of a vehicle or a structure, by name."""
    values = source.parameters()
    return {name: float(getattr(value, "value", value)) for name, value in values.items()}


def _variant_parameters(source: Any) -> dict[str, np.ndarray]:
    """Return a stiffness and a damping (a mass if undamped), each scaled by ``VARIANT_FACTORS``."""
    values = _parameters(source)
    chosen = {}
    for words in (("spring_rate", "stiffness"), ("damping", "mass")):
        name = next(n for w in words for n in sorted(values) if n.endswith(w) and values[n] > 0)
        chosen[name] = values[name] * np.asarray(VARIANT_FACTORS)
    return chosen


def _variants(source: Any) -> list[Any]:
    """Three variants of ``source`` made with ``with_parameters``."""
    chosen = _variant_parameters(source)
    return [
        ridelab.build_model(source.with_parameters({n: float(v[i]) for n, v in chosen.items()}))
        for i in range(len(VARIANT_FACTORS))
    ]


def _is_damped(model: Any) -> bool:
    return bool(np.any(model.C))


def _time_step(model: Any) -> float:
    return ridelab.default_time_step(model, 1e-3)


# ----------------------------------------------------------------------------- modal analysis


def _damped_modes(analysis: Any) -> Iterator[tuple[str, complex, float, float, float, Any]]:
    """(label, eigenvalue, natural and damped frequency [rad/s], damping ratio, shape)."""
    for mode in analysis.modes:
        yield (
            mode.label,
            mode.eigenvalue,
            mode.natural_frequency_rad_s,
            mode.damped_frequency_rad_s,
            mode.damping_ratio,
            mode.shape,
        )


def _overdamped_modes(analysis: Any) -> Iterator[tuple[str, float, Any]]:
    """(label, real eigenvalue [1/s], shape)."""
    for mode in analysis.overdamped:
        yield mode.label, mode.eigenvalue, mode.shape


def _undamped_modes(analysis: Any) -> Iterator[tuple[str, float, Any, Any, float | None]]:
    """(label, frequency [rad/s], shape, M-normalised shape, node [m] or None)."""
    for mode in analysis.undamped:
        yield mode.label, mode.frequency_rad_s, mode.shape, mode.normalized_shape(), mode.node


def _canonical(shape: Any) -> np.ndarray:
    """Return ``shape`` over its largest component, ties going to the first coordinate.

    The API scales a shape by its largest component; where two are equal by symmetry (a
    tramp mode's two wheels) rounding picks one. The magnitudes are kept as they come.
    """
    shape = np.asarray(shape)
    magnitude = np.abs(shape)
    k = int(np.argmax(magnitude >= (1 - 1e-9) * magnitude.max()))
    return shape / (shape[k] / abs(shape[k]))


def _modal(table: _Table, name: str, model: Any) -> None:
    analysis = ridelab.modal_analysis(model)
    coordinates = model.coordinates
    eigenvalues = np.asarray(analysis.eigenvalues)
    for i, k in enumerate(np.lexsort((eigenvalues.imag, np.abs(eigenvalues)))):
        table.complex(f"modes/{name}/eigenvalues", str(i), eigenvalues[k])
    for i, (label, value, wn, wd, zeta, shape) in enumerate(_damped_modes(analysis), 1):
        mode = f"{i} {label}"
        table.complex(f"modes/{name}/damped_eigenvalues", mode, value)
        table.add(f"modes/{name}/natural_frequency", mode, wn)
        table.add(f"modes/{name}/damped_frequency", mode, wd)
        table.add(f"modes/{name}/damping_ratio", mode, zeta)
        table.values(f"shape/{name}/damped_magnitude/{mode}", coordinates, np.abs(shape))
        for coordinate, z in zip(coordinates, _canonical(shape), strict=True):
            table.complex(f"shape/{name}/damped/{mode}", coordinate, z)
    for i, (label, value, shape) in enumerate(_overdamped_modes(analysis), 1):
        mode = f"{i} {label}"
        table.add(f"modes/{name}/real_eigenvalues", mode, value)
        table.values(f"shape/{name}/overdamped/{mode}", coordinates, _canonical(shape))
    for i, (label, w, shape, normalised, node) in enumerate(_undamped_modes(analysis), 1):
        mode = f"{i} {label}"
        table.add(f"modes/{name}/undamped_frequency", mode, w)
        table.values(f"shape/{name}/undamped_magnitude/{mode}", coordinates, np.abs(shape))
        table.values(f"shape/{name}/undamped/{mode}", coordinates, _canonical(shape))
        table.values(f"shape/{name}/undamped_m/{mode}", coordinates, _canonical(normalised))
        table.add(f"modes/{name}/node/{mode}", "node", node)
    table.add(f"modes/{name}/flags", "stable", analysis.stable)
    table.add(f"modes/{name}/flags", "proportional_damping", analysis.proportional_damping)


# ----------------------------------------------------------------------------- linear forms


def _linear_form(model: Any) -> dict[str, Any]:
    """M, C, K, Kr, Cr and the channel matrix of the linear form."""
    return {
        "M": model.M,
        "C": model.C,
        "K": model.K,
        "Kr": model.Kr,
        "Cr": model.Cr,
        "channels": model.channel_matrix,
    }


def _state_space(model: Any) -> tuple[dict[str, Any], Sequence[str], Sequence[str], Sequence[str]]:
    """Return the state space's A, B, C, D, and its state, input and output labels."""
    ss = model.state_space()
    return {"A": ss.A, "B": ss.B, "C": ss.C, "D": ss.D}, ss.states, ss.inputs, ss.outputs


def _displacement_form(model: Any) -> tuple[dict[str, Any], int, Sequence[str], Sequence[str]]:
    """Return the displacement-input form's matrices, its state count, input and output labels."""
    form = ridelab.displacement_input_form(model)
    matrices = {"A": form.A, "B": form.B, "Cy": form.Cy, "Dy": form.Dy, "Ey": form.Ey}
    matrices["G"] = form.G
    return matrices, form.n_states, form.inputs, form.outputs


def _linear(table: _Table, name: str, model: Any) -> None:
    form = _linear_form(model)
    coordinates, inputs = model.coordinates, model.inputs
    for key in ("M", "C", "K"):
        table.matrix(f"linear/{name}/{key}", coordinates, coordinates, form[key])
    for key in ("Kr", "Cr"):
        table.matrix(f"linear/{name}/{key}", coordinates, inputs, form[key])
    labels = model.channel_labels
    columns = [f"col{j}" for j in range(np.shape(form["channels"])[1])]
    table.matrix(f"linear/{name}/channels", labels, columns, form["channels"])

    matrices, states, ss_inputs, outputs = _state_space(model)
    table.matrix(f"ss/{name}/A", states, states, matrices["A"])
    table.matrix(f"ss/{name}/B", states, ss_inputs, matrices["B"])
    table.matrix(f"ss/{name}/C", outputs, states, matrices["C"])
    table.matrix(f"ss/{name}/D", outputs, ss_inputs, matrices["D"])

    matrices, n, d_inputs, outputs = _displacement_form(model)
    states = [f"x{i}" for i in range(n)]
    table.matrix(f"dform/{name}/A", states, states, matrices["A"])
    table.matrix(f"dform/{name}/B", states, d_inputs, matrices["B"])
    table.matrix(f"dform/{name}/Cy", outputs, states, matrices["Cy"])
    table.matrix(f"dform/{name}/Dy", outputs, d_inputs, matrices["Dy"])
    table.matrix(f"dform/{name}/Ey", outputs, d_inputs, matrices["Ey"])
    g = np.atleast_2d(matrices["G"])
    table.matrix(f"dform/{name}/G", [f"r{i}" for i in range(g.shape[0])], d_inputs, g)


# ----------------------------------------------------------------------------- frequency domain


def _frf(model: Any, omega: np.ndarray) -> tuple[np.ndarray, Sequence[str], Sequence[str]]:
    """H as (output, input, frequency), with the output and input labels."""
    response = ridelab.frequency_response(model, omega)
    return response.fresp, response.output_labels, response.input_labels


def _road_frf(model: Any, omega: np.ndarray) -> tuple[np.ndarray, Sequence[str], Sequence[str]]:
    """Return the road FRF (tyres summed with their delays) as (output, input, frequency)."""
    response = ridelab.road_frequency_response(model, omega, ROAD_SPEED)
    return response.fresp, response.output_labels, response.input_labels


def _batch_frf(models: Sequence[Any], omega: np.ndarray) -> np.ndarray:
    """Return the batch FRF as (variant, output, input, frequency)."""
    return ridelab.frequency_response_batch(models, omega).fresp


def _transfer_at(
    model: Any, s: np.ndarray
) -> tuple[np.ndarray, np.ndarray, Sequence[str], Sequence[str]]:
    """Return the numerators (output, input, point) and the denominator (point) at ``s``."""
    tf = ridelab.transfer_functions(model)
    numerators = np.asarray(tf.numerators)  # (output, input, coefficient), highest power first
    values = np.apply_along_axis(lambda c: np.polyval(c, s), -1, numerators)
    return values, np.polyval(tf.denominator, s), tf.output_labels, tf.input_labels


def _units(model: Any) -> dict[str, str]:
    """Return each channel's unit, by label."""
    ss = model.state_space()
    return dict(zip(ss.outputs, ss.output_units, strict=True))


def _harmonic(model: Any, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Steady amplitudes and phases of every channel under a 10 mm sine with the delays."""
    phases = omega / ROAD_SPEED * ridelab.input_lags(model)
    steady = ridelab.harmonic_steady_state(model, omega, 0.01, phases)
    return np.asarray(steady.amplitude), np.asarray(steady.phase)


def _frf_table(
    table: _Table, prefix: str, H: Any, outputs: Any, inputs: Any, points: Any, **kw: Any
) -> None:
    """One group per (output, input), joining its input's and unit's family if negligible."""
    units = kw.pop("units", {})
    for i, output in enumerate(outputs):
        for j, input_ in enumerate(inputs):
            family = f"{prefix}/*/{input_}/[{units[output]}]" if output in units else None
            for k, point in enumerate(points):
                table.complex(f"{prefix}/{output}/{input_}", point, H[i, j, k], family=family, **kw)


def _frequency(table: _Table, name: str, model: Any, variants: list[Any]) -> None:
    omega = 2 * np.pi * FREQUENCIES_HZ
    points = [f"{f:.6g}Hz" for f in FREQUENCIES_HZ]
    units = _units(model)
    _frf_table(table, f"frf/{name}", *_frf(model, omega), points, units=units)
    _frf_table(table, f"road_frf/{name}", *_road_frf(model, omega), points, units=units)
    H = _batch_frf(variants, omega)
    outputs, inputs = _frf(model, omega)[1:]
    for v in range(H.shape[0]):
        _frf_table(table, f"batch_frf/{name}/v{v}", H[v], outputs, inputs, points, units=units)
    labels = [f"s={s:.6g}" for s in TF_POINTS]
    numerators, denominator, outputs, inputs = _transfer_at(model, TF_POINTS)
    _frf_table(table, f"tf_num/{name}", numerators, outputs, inputs, labels, rtol=TF_NUMERATOR_RTOL)
    for label, value in zip(labels, denominator, strict=True):
        table.complex(f"tf_den/{name}", label, value)
    for f in HARMONIC_HZ:
        amplitude, phase = _harmonic(model, 2 * np.pi * f)
        largest: dict[str, float] = {}
        for channel, a in zip(model.channel_labels, amplitude, strict=True):
            largest[units[channel]] = max(largest.get(units[channel], 0.0), a)
        for channel, a, p in zip(model.channel_labels, amplitude, phase, strict=True):
            family = f"harmonic/{name}/*/amplitude/[{units[channel]}]"
            table.add(f"harmonic/{name}/{channel}/amplitude", f"{f}Hz", a, family=family)
            negligible = a <= NEGLIGIBLE * largest[units[channel]]
            table.add(f"harmonic/{name}/{channel}/phase", f"{f}Hz", None if negligible else p)


# ----------------------------------------------------------------------------- ride


def _metrics(metrics: Any) -> dict[str, float]:
    """Return a RideMetrics as flat numbers: scalar metrics and one per corner."""
    values = {
        "body_acceleration_rms": metrics.body_acceleration_rms,
        "weighted_acceleration_rms": metrics.weighted_acceleration_rms,
    }
    for field_name in ("suspension_travel_rms", "travel_ratio", "dynamic_tire_load_ratio_rms"):
        for corner, value in (getattr(metrics, field_name) or {}).items():
            values[f"{field_name}.{corner}"] = value
    return values


def _batch_metrics(batch: Any) -> dict[str, np.ndarray]:
    """Return a ride-metrics batch as (variant, speed) arrays, one per scalar metric and corner."""
    values = {
        "body_acceleration_rms": batch.body_acceleration_rms,
        "weighted_acceleration_rms": batch.weighted_acceleration_rms,
    }
    for field_name in ("suspension_travel_rms", "travel_ratio", "dynamic_tire_load_ratio_rms"):
        array = getattr(batch, field_name)
        if array is not None:
            for c, corner in enumerate(batch.corners):
                values[f"{field_name}.{corner}"] = array[:, :, c]
    return values


def _seat(model: Any) -> tuple[float, float] | None:
    """Return the seat where the template has a pitching body, else the centre of mass."""
    return SEAT if "body.pitch" in model.coordinates else None


def _road_response(model: Any) -> tuple[np.ndarray, np.ndarray, Sequence[str]]:
    """PSD (output, frequency) at ``ROAD_PSD_HZ`` and RMS per output on class C."""
    spectrum = iso_8608.class_spectrum("C")
    response = ridelab.road_response(model, spectrum, ROAD_SPEED, frequency_hz=ROAD_PSD_HZ)
    full = ridelab.road_response(model, spectrum, ROAD_SPEED)
    return np.asarray(response.psd), np.asarray(full.rms()), response.output_labels


def _ride(table: _Table, name: str, model: Any, source: Any) -> None:
    spectrum = iso_8608.class_spectrum("C")
    seat = _seat(model)
    for speed in RIDE_SPEEDS:
        metrics = ridelab.ride_metrics(model, spectrum, speed, seat=seat, travel=TRAVEL)
        for metric, value in _metrics(metrics).items():
            table.add(f"ride/{name}/{metric}", f"{speed}m/s", value)
    batch = ridelab.ride_metrics_batch(
        source, _variant_parameters(source), spectrum, RIDE_SPEEDS, seat=seat, travel=TRAVEL
    )
    for metric, values in _batch_metrics(batch).items():
        for v, s in np.ndindex(values.shape):
            table.add(f"ride_batch/{name}/{metric}", f"v{v}/{RIDE_SPEEDS[s]}m/s", values[v, s])
    psd, rms, outputs = _road_response(model)
    units = _units(model)
    for i, output in enumerate(outputs):
        family = f"[{units[output]}]"
        for f, value in zip(ROAD_PSD_HZ, psd[i], strict=True):
            table.add(
                f"road_psd/{name}/{output}", f"{f}Hz", value, family=f"road_psd/{name}/{family}"
            )
        table.add(f"road_rms/{name}/{output}", "rms", rms[i], family=f"road_rms/{name}/{family}")
    road = ridelab.IsoRoad(spectrum, seed=1, dx=ROAD_DX)
    timed = ridelab.ride_metrics_time_domain(
        model, road, ROAD_SPEED, 3.0, dt=_time_step(model), seat=seat, travel=TRAVEL, settle=1.0
    )
    for metric, value in _metrics(timed).items():
        table.add(f"ride_time/{name}/{metric}", "3s", value)


# ----------------------------------------------------------------------------- time domain


def _channels(result: Any, labels: Sequence[str]) -> Iterator[tuple[str, np.ndarray]]:
    """Each channel of a simulation result as (label, samples)."""
    for label in labels:
        yield label, np.asarray(result[label])


def _signal_rows(table: _Table, group: str, x: np.ndarray, **kw: Any) -> None:
    """RMS, peak and a few samples of one channel."""
    table.add(group, "rms", np.sqrt(np.mean(x**2)), **kw)
    table.add(group, "peak", np.max(np.abs(x)), **kw)
    for k in np.linspace(0, x.size - 1, N_SAMPLES).astype(int):
        table.add(group, f"t{k}", x[k], **kw)


def _batch_stats(batch: Any) -> tuple[np.ndarray, np.ndarray, Sequence[str]]:
    """RMS and peak as (variant, channel), with the channel labels."""
    return np.asarray(batch.rms), np.asarray(batch.peak), batch.output_labels


def _nonlinearities(model: Any) -> list[Any]:
    """Tyre lift-off where the model has tyres, and a bump stop on its first suspension."""
    kinds = {element.kind for element in model.elements}
    suspension = next(e.label for e in model.elements if e.kind == "suspension")
    stops: list[Any] = [ridelab.TireLiftOff()] if "tire" in kinds else []
    return [*stops, ridelab.BumpStop(suspension, clearance=0.01, stiffness=5e5)]


def _simulation(table: _Table, name: str, model: Any, variants: list[Any]) -> None:
    dt = _time_step(model)
    t = ridelab.time_grid(SIM_DURATION, dt)
    labels, units = model.channel_labels, _units(model)
    roads = {
        "sine": ridelab.Sine(0.01, 5.0),
        "iso_c": ridelab.IsoRoad(iso_8608.class_spectrum("C"), seed=1, dx=ROAD_DX),
    }
    for road_name, road in roads.items():
        inputs = ridelab.wheel_inputs(model, road, ROAD_SPEED, t)
        result = ridelab.simulate(model, t, inputs)
        for label, x in _channels(result, labels):
            family = f"sim/{name}/{road_name}/[{units[label]}]"
            _signal_rows(table, f"sim/{name}/{road_name}/{label}", x, family=family)
    initial = ridelab.mode_initial_state(model, 1)
    q0, qdot0 = initial.q0, initial.qdot0
    free_t = ridelab.time_grid(FREE_DURATION, dt)
    free = ridelab.simulate(model, free_t, q0=q0, qdot0=qdot0)
    table.values(f"free/{name}/q0", model.coordinates, q0)
    table.values(f"free/{name}/qdot0", model.coordinates, qdot0)
    for label, x in _channels(free, labels):
        _signal_rows(table, f"free/{name}/{label}", x, family=f"free/{name}/[{units[label]}]")
    _spectrum(table, f"free_psd/{name}", free["body.bounce"], 1.0 / dt)

    inputs = ridelab.wheel_inputs(model, roads["iso_c"], ROAD_SPEED, t)
    rms, peak, channels = _batch_stats(ridelab.simulate_batch(variants, t, inputs))
    for c, label in enumerate(channels):
        family = f"sim_batch/{name}/[{units[label]}]"
        for v in range(rms.shape[0]):
            table.add(f"sim_batch/{name}/{label}", f"v{v}.rms", rms[v, c], family=family)
            table.add(f"sim_batch/{name}/{label}", f"v{v}.peak", peak[v, c], family=family)

    t_nl = ridelab.time_grid(1.0, dt)
    bump = ridelab.road_function(model, ridelab.Bump(0.08, 0.5, 2.0), 10.0, t_start=0.0, t_end=1.0)
    result = ridelab.simulate_nonlinear(model, t_nl, _nonlinearities(model), bump)
    for label, x in _channels(result, labels):
        family = f"iterative/nonlinear/{name}/[{units[label]}]"
        _signal_rows(
            table, f"iterative/nonlinear/{name}/{label}", x, rtol=NONLINEAR_RTOL, family=family
        )
    table.values(f"static/{name}", range(len(model.elements)), ridelab.static_forces(model))


def _spectrum(table: _Table, group: str, x: np.ndarray, fs: float) -> None:
    """Welch PSD (boxcar, no detrend) at a few bins, its power and its peaks."""
    spectrum = ridelab.psd(x, fs=fs, window="boxcar", detrend=False)
    frequency, density = np.asarray(spectrum.frequency_hz), np.asarray(spectrum.density)
    for k in np.linspace(0, frequency.size // 8, 7).astype(int):
        table.add(f"{group}/density", f"bin{k}", density[k])
        table.add(f"{group}/frequency", f"bin{k}", frequency[k])
    table.add(f"{group}/resolution", "df", spectrum.resolution)
    table.values(f"{group}/peaks", range(5), _padded(ridelab.psd_peaks(spectrum), 5))


def _padded(values: Any, n: int) -> list[float]:
    """``values`` then nan up to ``n`` (so that a lost or new peak shows as a changed value)."""
    values = [float(v) for v in np.asarray(values)]
    return values + [math.nan] * (n - len(values))


# ----------------------------------------------------------------------------- symbolic


def _symbolic_matrices(source: Any) -> dict[str, np.ndarray]:
    """Return the derived M, C, K, Kr, Cr with the model's values substituted."""
    return {
        key: np.asarray(value, dtype=float)
        for key, value in symbolic.derive(source).numeric().items()
    }


def _symbolic(table: _Table, name: str, source: Any) -> None:
    for key, a in _symbolic_matrices(source).items():
        a = np.atleast_2d(a)
        rows = [f"r{i}" for i in range(a.shape[0])]
        table.matrix(f"symbolic/{name}/{key}", rows, [f"c{j}" for j in range(a.shape[1])], a)


def _model_section(table: _Table, name: str, source: Any) -> None:
    model = ridelab.build_model(source)
    variants = _variants(source)
    _modal(table, name, model)
    _linear(table, name, model)
    _frequency(table, name, model, variants)
    if _is_damped(model):  # an undamped model's variance on a random road is infinite
        _ride(table, name, model, source)
    _simulation(table, name, model, variants)
    _symbolic(table, name, source)


# ----------------------------------------------------------------------------- standards, roads


def _record() -> tuple[np.ndarray, float]:
    """Return a synthetic acceleration record [m/s^2]: 20 s at 1 kHz, sines, a shock and noise."""
    fs = 1000.0
    t = np.arange(int(20 * fs)) / fs
    rng = np.random.default_rng(7)
    a = 0.5 * np.sin(2 * np.pi * 1.2 * t) + 0.3 * np.sin(2 * np.pi * 6.0 * t + 0.4)
    a += 2.0 * np.exp(-(((t - 12.0) / 0.05) ** 2)) + 0.1 * rng.standard_normal(t.size)
    return a, fs


def _iso_2631(table: _Table) -> None:
    frequency_hz = np.geomspace(0.05, 400.0, 16)
    record, fs = _record()
    labels = [f"{f:.6g}Hz" for f in frequency_hz]
    for name in iso_2631_1.WEIGHTINGS:
        magnitude = iso_2631_1.weighting_magnitude(name, frequency_hz)
        table.values(f"iso2631/{name}/magnitude", labels, magnitude)
        weighted = iso_2631_1.weighted_acceleration(record, fs, name)
        table.add(f"iso2631/{name}/weighted_rms", "rms", iso_2631_1.weighted_rms(record, fs, name))
        table.add(f"iso2631/{name}/vdv", "vdv", iso_2631_1.vdv(weighted, fs))
        table.add(f"iso2631/{name}/mtvv", "mtvv", iso_2631_1.mtvv(weighted, fs))
        table.add(f"iso2631/{name}/crest", "crest", iso_2631_1.crest_factor(weighted))
        running = iso_2631_1.running_rms(weighted, fs)
        table.values(f"iso2631/{name}/running_rms", range(0, running.size, 2000), running[::2000])
        table.values(f"iso2631/{name}/weighted", range(0, weighted.size, 1250), weighted[::1250])
    axes = {"x": 0.2, "y": 0.1, "z": 0.5}
    for purpose in ("comfort", "health"):
        value = iso_2631_1.vibration_total_value(axes, purpose)
        table.add("iso2631/total_value", purpose, value)


def _iso_8608(table: _Table) -> None:
    n = np.array([0.011, 0.05, 0.1, 0.5, 1.0, 2.83])
    for road_class in iso_8608.CLASSES:
        spectrum = iso_8608.class_spectrum(road_class)
        table.values(f"iso8608/{road_class}/psd", [f"n={v}" for v in n], spectrum.psd(n))
        table.add(f"iso8608/{road_class}/variance", "variance", spectrum.variance())
        table.add(f"iso8608/{road_class}/rms", "rms", spectrum.rms())
    synthesis = iso_8608.synthesize(
        iso_8608.class_spectrum("C"), 100.0, 0.05, np.random.default_rng(1)
    )
    arrays = (synthesis.x, synthesis.z, synthesis.amplitudes, synthesis.phases)
    for i, a in enumerate(arrays):
        a = np.asarray(a)
        table.values(
            f"iso8608/synthesize/{i}",
            range(0, a.size, max(1, a.size // 16)),
            a[:: max(1, a.size // 16)],
        )


def _profiles() -> dict[str, Any]:
    """Road profiles: the classes and the README's road specs."""
    specs = [
        "sine:amplitude=10mm,wavelength=5m,phase=90deg",
        "bump:height=50mm,length=0.5m,position=10m",
        "bump:height=50mm,length=0.5m,position=10m,shape=half-sine",
        "pothole:depth=40mm,length=0.6m,position=10m",
        "step:height=20mm,position=5m",
        "ramp:height=0.1m,length=2m,position=5m",
    ]
    profiles: dict[str, Any] = {
        "Sine": ridelab.Sine(0.01, 5.0),
        "Bump": ridelab.Bump(0.05, 0.5, 3.0),
        "Pothole": ridelab.Pothole(0.04, 0.6, 4.0),
        "Step": ridelab.Step(0.02, 5.0),
        "Ramp": ridelab.Ramp(0.1, 2.0, 5.0),
    }
    profiles.update({spec: ridelab.parse_road(spec) for spec in specs})
    return profiles


def _roads(table: _Table) -> None:
    x = np.linspace(-1.0, 12.0, 27)
    labels = [f"x={v:.6g}" for v in x]
    for name, profile in _profiles().items():
        table.values(f"road/{name}/elevation", labels, profile.elevation(x))
        table.values(f"road/{name}/slope", labels, profile.slope(x))
    spectrum = iso_8608.class_spectrum("C")
    for spec in ("iso8608:class=C,seed=1", "iso8608:gd0=256e-6,waviness=2,seed=2"):
        table.values(
            f"road/{spec}/elevation",
            labels,
            ridelab.parse_road(spec).realize(-1.0, 60.0).elevation(x),
        )
    pair = ridelab.IsoRoad(spectrum, seed=3, tracks="correlated").realize(
        -1.0, 60.0, track_width=1.5
    )
    table.values("road/iso_correlated/left", labels, pair.left.elevation(x))
    table.values("road/iso_correlated/right", labels, pair.right.elevation(x))
    n = np.geomspace(0.011, 2.83, 9)
    table.values("road/coherence", [f"n={v:.6g}" for v in n], ridelab.isotropic_coherence(n, 1.5))


# ----------------------------------------------------------------------------- reports


def _reproduction_rows() -> Iterator[tuple[str, float | None, float | None, float | None]]:
    """(id, published, ridelab, relative difference) of each row of the paper's reproduction."""
    result = report.reproduce_palli2022()
    for row in result.rows:
        yield row.id, row.published, row.ridelab, row.relative_difference
    for name, check in result.frequency_pairs.items():
        yield f"pair {name} kappa", None, check.kappa, None
        yield f"pair {name} bound", None, check.bound, None
        yield f"pair {name} ratio", None, check.ratio, None


def _reproduction(table: _Table) -> None:
    for id_, published, value, difference in _reproduction_rows():
        if published is None and value is None:  # an equation, in words
            continue
        table.add(f"repro/{id_}", "published", published)
        table.add(f"repro/{id_}", "ridelab", value)
        table.add(f"repro/{id_}/relative_difference", "relative_difference", difference)


def _flat(value: Any, path: str) -> Iterator[tuple[str, float]]:
    """Every float in a nested dict/list, by its path."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            yield from _flat(item, f"{path}/{key}")
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            yield from _flat(item, f"{path}/{i}")
    elif isinstance(value, float):
        yield path, value


def _report(table: _Table) -> None:
    data = report.report_data(
        "rao-car",
        free_duration=5.0,
        road_duration=2.0,
        points=40,
        ride_classes=("C",),
        ride_speeds=(20.0,),
    )
    for path, value in _flat(data.to_dict(), "report/rao-car"):
        group = "/".join("*" if part.isdigit() else part for part in path.split("/"))
        table.add(group, path.removeprefix("report/rao-car/"), value)


# ----------------------------------------------------------------------------- iterative


def _fit_rows(table: _Table, group: str, fit: Any) -> None:
    """Estimates, standard errors and residuals of an identification."""
    for name in fit.names:
        table.add(f"{group}/{name}", "estimate", fit.estimates[name], IDENTIFY_RTOL)
        table.add(f"{group}/{name}/standard_error", "se", fit.standard_errors[name], IDENTIFY_RTOL)
    for i, residual in enumerate(fit.residuals):
        label = f"{i} {residual.datum} {residual.quantity}"
        table.add(f"{group}/residual_model", label, residual.model, IDENTIFY_RTOL)
        table.add(f"{group}/residual_relative", label, residual.relative, IDENTIFY_RTOL)
    table.add(f"{group}/rms_relative", "rms", fit.rms_relative, IDENTIFY_RTOL)
    table.add(f"{group}/flags", "success", fit.success)


IDENTIFY_CASE = ridelab.Vehicle(
    "quarter-car",
    ridelab.Body(mass=400.0),
    wheel=ridelab.Corner(spring_rate=22e3, damping=1500.0, unsprung_mass=45.0, tire_rate=1.9e5),
)

OPTIMIZE_SPEC = """\
vehicle = "ctms-bus"
metrics = ["ride"]
travel = "30 mm"
[sampling]
method = "random"
count = 1
[parameters]
"wheel.damping" = { low = "1 kN*s/m", high = "60 kN*s/m" }
[[scenarios]]
name = "C"
road = "iso8608:class=C"
speeds = ["72 km/h"]
[[constraints]]
metric = "C/*/travel_ratio.*"
max = 0.5
[optimize]
objective = "C/72kmh/weighted_acceleration_rms"
"""

SWEEP_SPEC = """\
vehicle = "ctms-bus"
metrics = ["ride", "modal"]
travel = "80 mm"
[sampling]
method = "grid"
[parameters]
"wheel.damping" = { low = "2 kN*s/m", high = "8 kN*s/m", count = 2 }
"wheel.spring_rate" = { low = "60 kN/m", high = "100 kN/m", count = 2 }
[[scenarios]]
name = "C"
road = "iso8608:class=C"
speeds = ["40 km/h", "80 km/h"]
"""


def _optimum(spec: Any) -> dict[str, float]:
    """Return the optimiser's parameters, objective and constraint values, by name."""
    result = design.optimize(spec)
    values = {f"parameter {k}": v for k, v in result.parameters.items()}
    values["objective"] = result.objective
    values.update({f"constraint {k}": v for k, v in result.constraints.items()})
    return values


def _sweep_results(spec: Any) -> Any:
    """Return the sweep's results table, written to a temporary folder and read back."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "results.parquet"
        design.run_sweep(spec, out, scheduler="synchronous", progress=False)
        return design.read_results(out)


def _iterative(table: _Table) -> None:
    _fit_rows(table, "iterative/palli2022_mass_inertia", design.palli2022_mass_inertia())
    truth = IDENTIFY_CASE.parameters()
    names = ["body.mass", "wheel.spring_rate"]
    bounds = {n: (truth[n] / 2.2, truth[n] * 4.5) for n in names}
    modes = ridelab.modal_analysis(ridelab.build_model(IDENTIFY_CASE)).modes
    # measured values off the model by fixed amounts, so that the residuals and standard
    # errors are the fit's and not rounding's
    data = [m.eigenvalue * f for m, f in zip(modes, (1.01 - 0.02j, 0.985 + 0.01j), strict=True)]
    _fit_rows(table, "iterative/identify/quarter-car", design.identify(IDENTIFY_CASE, bounds, data))
    for key, value in _optimum(design.parse_spec(OPTIMIZE_SPEC)).items():
        table.add(f"iterative/optimize/ctms-bus/{key}", "value", value, OPTIMIZE_RTOL)
    for key, value in _optimum(design.load_spec(EXAMPLES / "sweep-half-car.toml")).items():
        table.add(f"iterative/optimize/sweep-half-car/{key}", "value", value, OPTIMIZE_RTOL)
    results = _sweep_results(design.parse_spec(SWEEP_SPEC))
    for column in results.columns:
        values = results[column].to_numpy()
        if np.issubdtype(values.dtype, np.floating):
            table.values(
                f"sweep/ctms-bus/{column}", [f"design{i}" for i in range(values.size)], values
            )


# ----------------------------------------------------------------------------- the table


def collect() -> list[Row]:
    """Compute every number of the table.

    Returns
    -------
    list of Row
        In a fixed order, each key once.
    """
    table = _Table()
    for name, source in _models().items():
        _model_section(table, name, source)
    _iso_2631(table)
    _iso_8608(table)
    _roads(table)
    _reproduction(table)
    _report(table)
    _iterative(table)
    return table.finished()


def write(rows: Sequence[Row], path: Path) -> None:
    """Write ``rows`` as CSV (gzip-compressed for ``.gz``), floats in full precision."""
    text = io.StringIO()
    text.write(f"# ridelab core numbers, made at commit {MADE_AT} by scripts/core_numbers.py\n")
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(HEADER)
    for row in rows:
        writer.writerow(
            [row.group, row.key, repr(row.value), "" if row.rtol is None else repr(row.rtol)]
        )
    data = text.getvalue().encode()
    if path.suffix == ".gz":
        data = gzip.compress(data, mtime=0)
    path.write_bytes(data)


def read(path: Path) -> list[Row]:
    """Read a table written by :func:`write`."""
    data = path.read_bytes()
    if path.suffix == ".gz":
        data = gzip.decompress(data)
    lines = [line for line in data.decode().splitlines() if not line.startswith("#")]
    reader = csv.reader(lines)
    if tuple(next(reader)) != HEADER:
        raise ValueError(f"{path}: the header must be {','.join(HEADER)}")
    return [Row(g, k, float(v), float(r) if r else None) for g, k, v, r in reader]


def _tolerances(expected: Sequence[Row]) -> dict[str, float]:
    """Return each key's tolerance: its rtol (default 1e-12) times its group's largest |value|."""
    scale: dict[str, float] = {}
    for row in expected:
        if math.isfinite(row.value):
            scale[row.group] = max(scale.get(row.group, 0.0), abs(row.value))
    return {
        row.key: (DEFAULT_RTOL if row.rtol is None else row.rtol) * scale.get(row.group, 0.0)
        + ABSOLUTE_FLOOR
        for row in expected
    }


def _mismatch(old: float, new: float, tolerance: float) -> float:
    """How far ``new`` is from ``old`` in units of ``tolerance`` (0 where they agree)."""
    if math.isnan(old) or math.isnan(new) or math.isinf(old) or math.isinf(new):
        same = (math.isnan(old) and math.isnan(new)) or old == new
        return 0.0 if same else math.inf
    error = abs(new - old)
    return 0.0 if error <= tolerance else error / tolerance


def compare(expected: Sequence[Row], actual: Sequence[Row], *, worst: int = 3) -> list[str]:
    """Compare two tables; return one line per problem (none where they agree).

    Every key must be in both; each value must be within its tolerance of the expected one:
    ``rtol`` (default 1e-12) times the largest ``|value|`` of its group in ``expected``, plus
    an absolute floor of 1e-300 for all-zero groups. ``nan`` equals only ``nan``.

    Parameters
    ----------
    expected, actual
        The kept table and a new one.
    worst
        How many offenders to show per failing group, the worst first.

    Returns
    -------
    list of str
        The missing and the extra keys, then each failing group with its worst offenders.
    """
    old = {row.key: row for row in expected}
    new = {row.key: row.value for row in actual}
    problems = []
    missing = [key for key in old if key not in new]
    extra = [key for key in new if key not in old]
    if missing:
        problems.append(f"{len(missing)} keys missing: " + ", ".join(missing[:20]))
    if extra:
        problems.append(f"{len(extra)} keys extra: " + ", ".join(extra[:20]))
    tolerances = _tolerances(expected)
    failing: dict[str, list[tuple[float, str]]] = {}
    for key, row in old.items():
        if key in new:
            ratio = _mismatch(row.value, new[key], tolerances[key])
            if ratio > 0:
                line = f"{key}: {new[key]!r}, expected {row.value!r} (± {tolerances[key]:.3g})"
                failing.setdefault(row.group, []).append((ratio, line))
    for group, offenders in sorted(failing.items(), key=lambda item: -max(item[1])[0]):
        offenders.sort(reverse=True)
        shown = "; ".join(line for _, line in offenders[:worst])
        problems.append(f"{group}: {len(offenders)} out of tolerance, worst {shown}")
    return problems


def main(argv: Sequence[str] | None = None) -> int:
    """Compute the table; write it (``--write PATH``) or compare it (``--check PATH``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="write the table here (.csv or .csv.gz)")
    parser.add_argument("--check", type=Path, help="compare with the table kept here")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    rows = collect()
    elapsed = time.perf_counter() - start
    print(f"{len(rows)} numbers in {len({r.group for r in rows})} groups, {elapsed:.1f} s")
    if args.write:
        write(rows, args.write)
    if args.check:
        problems = compare(read(args.check), rows)
        print("\n".join(problems) or f"every number agrees with {args.check}")
        return 1 if problems else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
