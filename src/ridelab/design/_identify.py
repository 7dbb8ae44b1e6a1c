"""Identification of vehicle parameters from measured modal data.

:func:`identify` estimates any subset of a vehicle's parameters (the dotted names of
:meth:`Vehicle.parameters <ridelab.Vehicle.parameters>`, e.g. ``body.mass``,
``front.spring_rate``) from measured eigenvalues, natural frequencies and damping
ratios, or frequency-response points (:mod:`ridelab.design._measured`), by bounded
nonlinear least squares.

Method
------
* **Unknowns in logarithms.** The optimiser (:func:`scipy.optimize.least_squares`,
  ``trf``, bounded) works on ``x = ln p``, so kilograms and newtons per metre are
  equally scaled and a step is a relative change.
* **Relative residuals.** Each datum gives one or two residuals
  ``(model - measured) / scale``: an eigenvalue's real and imaginary parts over
  ``|lambda|``, a natural frequency over itself, a damping ratio as the plain
  difference (its scale is critical damping, 1; for ``zeta`` this is the same as
  ``Re(lambda) / |lambda|``), an FRF value's parts (or magnitude) over ``|H|``.
  With measurement standard deviations the fit minimises
  ``sum ((model - measured) / std)^2`` instead.
* **Matching that ignores order.** Measured eigenvalues (taken in the upper half-plane)
  are assigned to the model's ``2 n`` eigenvalues by the Hungarian method
  (:func:`scipy.optimize.linear_sum_assignment`) on the same weighted squared
  distance the fit minimises, at every evaluation; so the data may come in any
  order, and the cost is continuous when two modes swap. Modes are matched to the
  model's ``(|lambda|, zeta)`` likewise (a real eigenvalue counts as ``zeta = 1``),
  undamped frequencies to ``K phi = w^2 M phi``.
* **Uncertainty from the Jacobian.** With ``J`` the Jacobian of the weighted
  residuals in ``x`` at the solution (central differences), the covariance of ``x``
  is ``s^2 (J^T J)^-1``: ``s^2 = SSR / (N - n)``, the residual variance, when no
  standard deviations are given (``N`` real residuals, ``n`` unknowns, ``N > n``),
  1 when they are (then ``SSR / (N - n)`` is reported as the reduced chi-square).
  The standard error of ``p = exp(x)`` is ``p`` times that of ``x`` (first order).
* **An honest "no fit".** When the optimiser stops with an RMS relative residual
  above ``tolerance`` (default :data:`NO_FIT_TOLERANCE`, 5 %), no parameters in the
  bounds explain the data: the result has ``success=False`` and the residuals.
  Nothing is raised: a bad fit is a result, not an input error.

Scale is not identifiable from eigenvalues or road-input FRFs alone: multiplying
every mass, stiffness and damping by the same factor leaves them unchanged. Keep at
least one such parameter known.

Examples
--------
Recover a bounce-pitch vehicle's mass and pitch inertia from its own eigenvalues:

>>> from ridelab import build_model, load_vehicle, modal_analysis
>>> car = load_vehicle("rao-car")
>>> measured = [mode.eigenvalue for mode in modal_analysis(build_model(car)).modes]
>>> fit = identify(
...     car, {"body.mass": (500.0, 5000.0), "body.pitch_inertia": (500.0, 5000.0)}, measured
... )
>>> fit.success, round(fit.estimates["body.mass"] / car.body.mass, 6)
(True, 1.0)
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray
from scipy.optimize import least_squares, linear_sum_assignment

from .._errors import ModelError, ParameterError, did_you_mean
from .._units import SI_SYMBOL, format_si
from ..analysis._frequency import stack_response
from ..analysis._ride_batch import VariantFamily
from ..models._files import load_vehicle
from ..models._linear import LinearModel
from ..models._realisation import state_matrix
from ..models._stack import LinearStack
from ..models._templates import build_model
from ..models._vehicle import Vehicle, unit_of
from ._measured import Datum, Eigenvalue, FrfPoint, Mode

__all__ = [
    "DEFAULT_RANGE_FACTOR",
    "NO_FIT_TOLERANCE",
    "Identification",
    "Residual",
    "Unknown",
    "identify",
    "palli2022_mass_inertia",
]

#: RMS relative residual above which a fit is reported as "no fit" [-].
NO_FIT_TOLERANCE = 0.05

#: An unknown without bounds is searched within the vehicle's value divided and
#: multiplied by this factor, starting from the value.
DEFAULT_RANGE_FACTOR = 10.0

#: Smallest singular value of the Jacobian, relative to the largest, below which the
#: unknowns are not separately determined by the data.
RANK_TOLERANCE = 1e-8


@dataclass(frozen=True)
class Unknown:
    """A parameter to identify, with its search bounds.

    Parameters
    ----------
    name
        Dotted parameter name, e.g. ``"body.mass"``.
    lower, upper
        Bounds in SI, ``0 < lower < upper``; both omitted: the vehicle's value
        divided and multiplied by :data:`DEFAULT_RANGE_FACTOR`.
    initial
        Starting value in SI, within the bounds; omitted: the geometric mean of the
        bounds (the vehicle's value when the bounds are omitted too).
    """

    name: str
    lower: float | None = None
    upper: float | None = None
    initial: float | None = None


@dataclass(frozen=True)
class Residual:
    """One real residual of a fit.

    Attributes
    ----------
    datum
        Which datum, numbered from 1 within its kind, e.g. ``"eigenvalue[2]"``.
    label
        The datum's label, if it has one.
    quantity
        ``"real"``, ``"imag"``, ``"frequency"``, ``"damping_ratio"`` or ``"magnitude"``.
    unit
        Unit of ``measured`` and ``model``: ``"rad/s"`` (eigenvalues), ``"Hz"``,
        ``""`` (damping ratios) or the FRF's unit per metre.
    measured, model
        The measured and the fitted model's values.
    relative
        ``(model - measured) / scale`` (see the module notes) [-].
    weighted
        ``(model - measured) / std`` with a standard deviation, else ``relative``.
    """

    datum: str
    label: str
    quantity: str
    unit: str
    measured: float
    model: float
    relative: float
    weighted: float


def _plain(value: float | None) -> float | None:
    """JSON has no NaN or infinity: report them as null."""
    return value if value is not None and math.isfinite(value) else None


@dataclass(frozen=True, eq=False)
class Identification:
    """Result of :func:`identify`.

    Attributes
    ----------
    names
        The unknowns, in order.
    estimates
        Identified values by name [SI].
    standard_errors
        One standard error of each estimate [SI]; NaN when there are as many
        residuals as unknowns and no standard deviations, infinite when the data do
        not determine the unknowns separately (see ``identifiable``).
    covariance
        Covariance of the estimates [SI squared], shape ``(n, n)``.
    correlation
        Correlation matrix of the estimates, shape ``(n, n)``.
    bounds, initial
        The search bounds and starting values by name [SI].
    at_bounds
        Unknowns whose estimate lies on a bound (their standard error is not
        meaningful: the optimum may lie beyond).
    identifiable
        False when the Jacobian is rank-deficient at the solution.
    residuals
        Every real residual, per datum.
    residual_norm
        Euclidean norm of the weighted residuals.
    rms_relative
        RMS of the relative residuals, ``sqrt(sum(relative^2) / N)`` [-].
    reduced_chi_square
        ``sum(weighted^2) / (N - n)`` when every datum has a standard deviation and
        ``N > n``; else None.
    n_residuals
        ``N``: real residuals (a complex eigenvalue counts 2, a real one 1).
    dof
        ``N - n``.
    tolerance
        The "no fit" threshold on ``rms_relative``.
    converged
        The optimiser met its convergence test.
    success
        ``converged`` and ``rms_relative <= tolerance``: the data are fitted.
    message
        One line on the outcome.
    n_evaluations
        Model evaluations by the optimiser.
    vehicle
        The vehicle with the estimates substituted.
    """

    names: tuple[str, ...]
    estimates: dict[str, float]
    standard_errors: dict[str, float]
    covariance: NDArray[np.float64]
    correlation: NDArray[np.float64]
    bounds: dict[str, tuple[float, float]]
    initial: dict[str, float]
    at_bounds: tuple[str, ...]
    identifiable: bool
    residuals: tuple[Residual, ...]
    residual_norm: float
    rms_relative: float
    reduced_chi_square: float | None
    n_residuals: int
    dof: int
    tolerance: float
    converged: bool
    success: bool
    message: str
    n_evaluations: int
    vehicle: Vehicle

    def to_dataframe(self) -> Any:
        """Return the estimates as a :class:`pandas.DataFrame`, a row per unknown.

        Columns ``parameter``, ``estimate``, ``standard_error``, ``lower``, ``upper``,
        ``initial``, ``at_bound`` and ``unit`` (SI).
        """
        import pandas as pd  # heavy: only when a table is asked for

        return pd.DataFrame(
            {
                "parameter": list(self.names),
                "estimate": [self.estimates[n] for n in self.names],
                "standard_error": [self.standard_errors[n] for n in self.names],
                "lower": [self.bounds[n][0] for n in self.names],
                "upper": [self.bounds[n][1] for n in self.names],
                "initial": [self.initial[n] for n in self.names],
                "at_bound": [n in self.at_bounds for n in self.names],
                "unit": [unit_of(n) for n in self.names],
            }
        )

    def to_dict(self) -> dict[str, Any]:
        """Return the result as plain JSON-ready data (non-finite numbers as null)."""

        def matrix(values: NDArray[np.float64]) -> list[list[float | None]]:
            return [[_plain(float(v)) for v in row] for row in values]

        return {
            "vehicle": self.vehicle.name,
            "model": self.vehicle.template,
            "success": self.success,
            "converged": self.converged,
            "identifiable": self.identifiable,
            "message": self.message,
            "unknowns": [
                {
                    "name": name,
                    "unit": unit_of(name),
                    "estimate": self.estimates[name],
                    "standard_error": _plain(self.standard_errors[name]),
                    "lower": self.bounds[name][0],
                    "upper": self.bounds[name][1],
                    "initial": self.initial[name],
                    "at_bound": name in self.at_bounds,
                }
                for name in self.names
            ],
            "correlation": matrix(self.correlation),
            "residual_norm": self.residual_norm,
            "rms_relative": self.rms_relative,
            "reduced_chi_square": _plain(self.reduced_chi_square),
            "n_residuals": self.n_residuals,
            "dof": self.dof,
            "tolerance": self.tolerance,
            "n_evaluations": self.n_evaluations,
            "residuals": [
                {
                    "datum": r.datum,
                    "label": r.label,
                    "quantity": r.quantity,
                    "unit": r.unit,
                    "measured": r.measured,
                    "model": r.model,
                    "relative": r.relative,
                    "weighted": r.weighted,
                }
                for r in self.residuals
            ],
        }


# ---------------------------------------------------------------------------- inputs


def _unknowns(vehicle: Vehicle, unknowns: Any) -> list[Unknown]:
    if isinstance(unknowns, Mapping):
        items = []
        for name, spec in unknowns.items():
            if spec is None:
                items.append(Unknown(name))
            elif isinstance(spec, Unknown):
                items.append(spec)
            elif isinstance(spec, Sequence) and not isinstance(spec, str) and len(spec) in (2, 3):
                items.append(Unknown(name, *spec))
            else:
                raise ParameterError(
                    str(name),
                    f"expected bounds (lower, upper) or (lower, upper, initial), got {spec!r}",
                )
    elif isinstance(unknowns, Sequence) and not isinstance(unknowns, str):
        items = [u if isinstance(u, Unknown) else Unknown(u) for u in unknowns]
    else:
        raise ParameterError("unknowns", f"expected a mapping or a list of names, got {unknowns!r}")
    if not items:
        raise ParameterError("unknowns", "empty; name at least one parameter to identify")
    checked, seen = [], set()
    for item in items:
        name = item.name
        if not isinstance(name, str):
            raise ParameterError("unknowns", f"{name!r} is not a parameter name")
        try:
            key = vehicle.resolve(name)[0]
        except ParameterError as exc:
            raise ParameterError("unknowns", f"{name!r} {exc.problem}") from None
        if key in seen:
            raise ParameterError("unknowns", f"{name!r} is named twice")
        seen.add(key)
        checked.append(_bounded(item, vehicle.parameter(name)))
    return checked


def _bounded(item: Unknown, value: float) -> Unknown:
    name, unit = item.name, unit_of(item.name)
    lower, upper, initial = item.lower, item.upper, item.initial
    if (lower is None) != (upper is None):
        raise ParameterError(name, "give both bounds or neither")
    if lower is None:
        if not value > 0:
            raise ParameterError(
                name,
                f"{format_si(value, unit)} gives no default search range (a factor "
                f"{DEFAULT_RANGE_FACTOR:g} either side); give bounds",
            )
        lower, upper = value / DEFAULT_RANGE_FACTOR, value * DEFAULT_RANGE_FACTOR
        initial = value if initial is None else initial
    numbers = {}
    for what, number in (
        ("lower bound", lower),
        ("upper bound", upper),
        ("initial value", initial),
    ):
        if number is None:
            continue
        if isinstance(number, bool) or not isinstance(number, int | float | np.floating):
            raise ParameterError(name, f"{what}: expected a number in SI units, got {number!r}")
        number = float(number)
        if not math.isfinite(number) or number <= 0:
            raise ParameterError(
                name, f"{what} {format_si(number, unit)} must be positive and finite"
            )
        numbers[what] = number
    lower, upper = numbers["lower bound"], numbers["upper bound"]
    if not lower < upper:
        raise ParameterError(
            name,
            f"bounds {format_si(lower, unit)} to {format_si(upper, unit)}: expected lower < upper",
        )
    initial = numbers.get("initial value", math.sqrt(lower * upper))
    if not lower <= initial <= upper:
        raise ParameterError(
            name,
            f"initial value {format_si(initial, unit)} lies outside the bounds "
            f"{format_si(lower, unit)} to {format_si(upper, unit)}",
        )
    return Unknown(name, lower, upper, initial)


def _data(data: Any) -> list[Datum]:
    if isinstance(data, Eigenvalue | Mode | FrfPoint | complex):
        data = [data]
    if isinstance(data, str | bytes | Mapping) or not isinstance(data, Iterable):
        raise ParameterError("data", f"expected a list of data, got {type(data).__name__}")
    items = list(data)
    if not items:
        raise ParameterError("data", "empty; expected at least one eigenvalue, mode or FRF point")
    checked: list[Datum] = []
    for i, item in enumerate(items):
        if isinstance(item, Eigenvalue | Mode | FrfPoint):
            checked.append(item)
        elif isinstance(item, int | float | complex | np.number) and not isinstance(item, bool):
            try:
                checked.append(Eigenvalue(complex(item)))
            except ParameterError as exc:
                raise exc.within(f"data[{i}]") from None
        else:
            raise ParameterError(
                f"data[{i}]",
                f"expected an Eigenvalue, Mode, FrfPoint or complex eigenvalue [rad/s], "
                f"got {type(item).__name__}",
            )
    return checked


# ---------------------------------------------------------------------------- model


@functools.lru_cache(maxsize=16)
def _family(vehicle: Vehicle, names: tuple[str, ...], outputs: tuple[str, ...]) -> VariantFamily:
    """Return the variants of ``vehicle`` in the unknowns ``names``, stacked on ``outputs``.

    When ``M``, ``C``, ``K``, the input matrices and the channels' rows are affine in the
    unknowns (masses, inertias, rates and dampings are; lever arms are not), the family
    assembles a variant from a few models built up front, which makes an evaluation an
    eigenvalue solve instead of a vehicle build; otherwise it builds each variant.
    :func:`identify` passes the vehicle at the start of the fit, so that the start is a
    built model. Cached: repeated fits of one vehicle from one start (Monte Carlo,
    bootstrap) build the family only once.
    """
    return VariantFamily.build(vehicle, names, outputs=outputs)


# ---------------------------------------------------------------------------- residuals


@dataclass
class _Entry:
    datum: str
    label: str
    quantity: str
    unit: str
    measured: float
    scale: float
    std: float | None


class _Problem:
    """The residual layout of a data set and the model values that go with it."""

    def __init__(self, vehicle: Vehicle, data: list[Datum]) -> None:
        self.entries: list[_Entry] = []
        self.eigen: list[tuple[int, Eigenvalue]] = []
        self.damped: list[tuple[int, Mode]] = []
        self.undamped: list[tuple[int, Mode]] = []
        self.frf: list[tuple[int, FrfPoint]] = []
        self.n_info = 0
        self._lay_out(vehicle, data)
        self._check_counts(vehicle)
        self._check_duplicates()
        self._weigh()
        self.omegas = np.unique([2 * np.pi * d.frequency_hz for _, d in self.frf])
        self.outputs = tuple(dict.fromkeys(d.output for _, d in self.frf))

    def _lay_out(self, vehicle: Vehicle, data: list[Datum]) -> None:
        """Append the entries of every datum, in order, and file each datum by its kind."""
        counts = {"eigenvalue": 0, "mode": 0, "frf": 0}
        model = build_model(vehicle) if any(isinstance(d, FrfPoint) for d in data) else None
        for datum in data:
            kind = {Eigenvalue: "eigenvalue", Mode: "mode", FrfPoint: "frf"}[type(datum)]
            counts[kind] += 1
            where = f"{kind}[{counts[kind]}]"
            start = len(self.entries)
            if isinstance(datum, Eigenvalue):
                self._add_eigenvalue(datum, where)
                self.eigen.append((start, datum))
            elif isinstance(datum, Mode):
                self._add_mode(datum, where)
                (self.undamped if datum.undamped else self.damped).append((start, datum))
            else:
                assert model is not None  # built above for FRF data
                self._check_frf(model, vehicle, datum, where)
                si = model.channel(datum.output).unit
                self._add_frf(datum, where, f"{SI_SYMBOL.get(si, si)}/m")
                self.frf.append((start, datum))

    def _add_eigenvalue(self, datum: Eigenvalue, where: str) -> None:
        lam = datum.value
        for part, value in (("real", lam.real), ("imag", lam.imag)):
            self.entries.append(
                _Entry(where, datum.label, part, "rad/s", value, abs(lam), datum.std)
            )
        self.n_info += 2 if datum.is_complex else 1

    def _add_mode(self, datum: Mode, where: str) -> None:
        f = datum.frequency_hz
        self.entries.append(
            _Entry(where, datum.label, "frequency", "Hz", f, f, datum.frequency_std_hz)
        )
        if datum.damping_ratio is not None:
            self.entries.append(
                _Entry(
                    where,
                    datum.label,
                    "damping_ratio",
                    "",
                    datum.damping_ratio,
                    1.0,
                    datum.damping_ratio_std,
                )
            )
        self.n_info += 1 if datum.damping_ratio is None else 2

    def _add_frf(self, datum: FrfPoint, where: str, unit: str) -> None:
        if datum.value is not None:
            H = datum.value
            for part, value in (("real", H.real), ("imag", H.imag)):
                self.entries.append(
                    _Entry(where, datum.label, part, unit, value, abs(H), datum.std)
                )
            self.n_info += 2
        else:
            self.entries.append(
                _Entry(
                    where,
                    datum.label,
                    "magnitude",
                    unit,
                    datum.magnitude,
                    datum.magnitude,
                    datum.std,
                )
            )
            self.n_info += 1

    def _check_counts(self, vehicle: Vehicle) -> None:
        """Refuse more eigenvalues or modes than the model has."""
        n_dof = len(vehicle.spec.dof)
        if len(self.eigen) > 2 * n_dof:
            raise ParameterError(
                "data",
                f"{len(self.eigen)} eigenvalues given, but a {vehicle.template} has "
                f"{2 * n_dof} ({n_dof} conjugate pairs, or real ones when overdamped)",
            )
        for group, what in ((self.damped, "damped modes"), (self.undamped, "undamped modes")):
            if len(group) > n_dof:
                raise ParameterError(
                    "data", f"{len(group)} {what} given, but a {vehicle.template} has {n_dof}"
                )

    def _weigh(self) -> None:
        """Set the measured values, scales and weights (standard deviations for all or none)."""
        stds = [e.std is not None for e in self._informative()]
        if any(stds) and not all(stds):
            raise ParameterError(
                "std",
                "given for some data but not all; give a standard deviation for every "
                "value (frequency and damping ratio alike) or for none",
            )
        self.absolute = all(stds)
        self.measured = np.array([e.measured for e in self.entries])
        self.scale = np.array([e.scale for e in self.entries])
        # weighted residual = relative residual * scale / std: (model - measured) / std
        self.weight = np.array(
            [e.scale / e.std if e.std is not None else 1.0 for e in self.entries]
        )
        if not self.absolute:
            self.weight[:] = 1.0

    def _informative(self) -> list[_Entry]:
        """Return the entries that count as residuals (not a real eigenvalue's imaginary part)."""
        skip = {start + 1 for start, datum in self.eigen if not datum.is_complex}
        return [e for i, e in enumerate(self.entries) if i not in skip]

    def _check_duplicates(self) -> None:
        values = [d.value for _, d in self.eigen]
        for i, a in enumerate(values):
            for j in range(i):
                if abs(a - values[j]) <= 1e-12 * abs(a):
                    raise ParameterError(
                        f"eigenvalue[{i + 1}]",
                        f"{a:.6g} rad/s repeats eigenvalue[{j + 1}] (give one of each "
                        "conjugate pair once)",
                    )

    @staticmethod
    def _check_frf(model: LinearModel, vehicle: Vehicle, datum: FrfPoint, where: str) -> None:
        if datum.output not in model.channel_labels:
            hint = did_you_mean(datum.output, list(model.channel_labels), n=3, cutoff=0.5)
            raise ParameterError(
                f"{where}.output",
                f"{datum.output!r} is not a channel of a {vehicle.template}{hint}",
            )
        if datum.input not in model.inputs:
            raise ParameterError(
                f"{where}.input",
                f"{datum.input!r} is not a road input of a {vehicle.template}; expected one of "
                f"{', '.join(model.inputs)}",
            )

    def model_values(self, family: VariantFamily, p: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the model's value for every entry, matched to the data, at parameters ``p``."""
        values = np.zeros(len(self.entries))
        stack = family.stack(p[None])
        if self.eigen or self.damped:
            lam = np.linalg.eigvals(state_matrix(stack.M, stack.C, stack.K))[0]
        if self.eigen:
            self._match_eigenvalues(values, lam)
        if self.damped:
            upper = lam[lam.imag >= 0]  # one of each conjugate pair, and the real ones
            size = np.abs(upper)
            zeta = np.where(size > 0, -upper.real / np.where(size > 0, size, 1.0), 1.0)
            self._match_modes(values, self.damped, size / (2 * np.pi), zeta)
        if self.undamped:
            w2 = scipy.linalg.eigh(stack.K[0], stack.M[0], eigvals_only=True)
            self._match_modes(
                values, self.undamped, np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi), None
            )
        if self.frf:
            self._frf_values(values, stack)
        return values

    def _match_eigenvalues(self, values: NDArray[np.float64], lam: NDArray[np.complex128]) -> None:
        """Assign the data to the model's eigenvalues ``lam`` ``(2n,)``, at the least cost."""
        # all 2n, so that an overdamped model (more real eigenvalues) can be matched too;
        # a datum (upper half-plane) never prefers a lower conjugate to a free upper one
        starts = np.array([s for s, _ in self.eigen])
        data = np.array([d.value for _, d in self.eigen])
        w = self.weight[starts][:, None] / self.scale[starts][:, None]
        cost = (w * (lam.real[None, :] - data.real[:, None])) ** 2 + (
            w * (lam.imag[None, :] - data.imag[:, None])
        ) ** 2
        rows, cols = linear_sum_assignment(cost)
        values[starts[rows]] = lam.real[cols]
        values[starts[rows] + 1] = lam.imag[cols]

    def _match_modes(
        self,
        values: NDArray[np.float64],
        group: list[tuple[int, Mode]],
        frequency: NDArray[np.float64],
        zeta: NDArray[np.float64] | None,
    ) -> None:
        cost = np.zeros((len(group), len(frequency)))
        for row, (start, datum) in enumerate(group):
            w = self.weight[start] / self.scale[start]
            cost[row] = (w * (frequency - datum.frequency_hz)) ** 2
            if datum.damping_ratio is not None:
                cost[row] += (self.weight[start + 1] * (zeta - datum.damping_ratio)) ** 2
        rows, cols = linear_sum_assignment(cost)
        for row, col in zip(rows, cols, strict=True):
            start, datum = group[row]
            values[start] = frequency[col]
            if datum.damping_ratio is not None:
                values[start + 1] = zeta[col]

    def _frf_values(self, values: NDArray[np.float64], stack: LinearStack) -> None:
        """Set the FRF entries from the responses of ``stack`` (a batch of one, on ``outputs``)."""
        H = stack_response(stack, self.omegas)[0]  # (frequency, output, input)
        for start, datum in self.frf:
            k = int(np.searchsorted(self.omegas, 2 * np.pi * datum.frequency_hz))
            h = H[k, stack.outputs.index(datum.output), stack.inputs.index(datum.input)]
            if datum.value is not None:
                values[start], values[start + 1] = h.real, h.imag
            else:
                values[start] = abs(h)

    def relative(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        return (values - self.measured) / self.scale

    def weighted(self, family: VariantFamily, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the weighted residuals at ``x = ln p`` (what the optimiser minimises)."""
        return self.relative(self.model_values(family, np.exp(x))) * self.weight


# ---------------------------------------------------------------------------- the fit


def identify(
    vehicle: Vehicle,
    unknowns: Mapping[str, Any] | Sequence[Unknown | str],
    data: Sequence[Datum | complex],
    *,
    tolerance: float = NO_FIT_TOLERANCE,
    scale_covariance: bool | None = None,
) -> Identification:
    """Estimate vehicle parameters from measured modal data by bounded least squares.

    Parameters
    ----------
    vehicle
        The vehicle; its other parameters are taken as known.
    unknowns
        The parameters to identify: a mapping ``{name: (lower, upper)}`` or
        ``{name: (lower, upper, initial)}`` (SI; ``None`` for the default range), or
        a list of names or :class:`Unknown` objects. Names as in
        :meth:`Vehicle.parameters <ridelab.Vehicle.parameters>`.
    data
        :class:`~ridelab.design._measured.Eigenvalue`,
        :class:`~ridelab.design._measured.Mode` and
        :class:`~ridelab.design._measured.FrfPoint` objects, in any mix and order;
        a plain complex number is an eigenvalue [rad/s].
    tolerance
        RMS relative residual above which the result is "no fit" (``success=False``)
        [-], > 0.
    scale_covariance
        Scale the covariance by the residual variance ``s^2``; by default only when no
        standard deviations are given (as :func:`scipy.optimize.curve_fit` with
        ``absolute_sigma``).

    Returns
    -------
    Identification
        Estimates, standard errors, correlation, residuals, goodness of fit and the
        vehicle with the estimates substituted.

    Raises
    ------
    ParameterError
        For an unknown parameter name (the closest is suggested), missing, inverted or
        non-positive bounds, an initial value outside them, an empty data set, a
        non-finite datum, more unknowns than real residuals, more eigenvalues or
        modes than the model has, or an unknown FRF channel or input.

    Examples
    --------
    >>> from ridelab import load_vehicle
    >>> car = load_vehicle("palli2022-innova")
    >>> fit = identify(car, {"body.mass": (1000.0, 5000.0)}, [-1.4145 + 3.516j])
    >>> round(fit.estimates["body.mass"]), fit.n_residuals, fit.dof
    (2185, 2, 1)
    """
    _check_tolerance(tolerance)
    items = _unknowns(vehicle, unknowns)
    problem = _Problem(vehicle, _data(data))
    names = tuple(u.name for u in items)
    _check_enough(problem, names)
    start = vehicle.with_parameters({u.name: float(u.initial) for u in items})
    family = _family(start, names, problem.outputs)
    lower, upper, x0 = _logarithms(items)
    solution = _solve(functools.partial(problem.weighted, family), x0, lower, upper)
    return _result(vehicle, items, problem, family, solution, tolerance, scale_covariance)


def _logarithms(items: list[Unknown]) -> tuple[NDArray[np.float64], ...]:
    """Return the logarithms of the unknowns' lower bounds, upper bounds and initial values."""
    return tuple(np.log([getattr(u, f) for u in items]) for f in ("lower", "upper", "initial"))


def _check_tolerance(tolerance: Any) -> None:
    if (
        isinstance(tolerance, bool)
        or not isinstance(tolerance, int | float)
        or not (math.isfinite(tolerance) and tolerance > 0)
    ):
        raise ParameterError("tolerance", f"{tolerance!r} must be a positive number")


def _check_enough(problem: _Problem, names: tuple[str, ...]) -> None:
    """Refuse more unknowns than real residuals."""
    n = len(names)
    if problem.n_info < n:
        raise ParameterError(
            "unknowns",
            f"{n} unknowns ({', '.join(names)}) but the data give {problem.n_info} real "
            f"residual{'s' if problem.n_info != 1 else ''} (a complex eigenvalue counts 2, a mode "
            "1, or 2 with its damping ratio); expected at most as many unknowns",
        )


def _solve(
    weighted: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    x0: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
) -> Any:
    """Run the bounded least squares in ``x = ln p``; return SciPy's result."""
    try:
        return least_squares(
            weighted,
            x0,
            bounds=(lower, upper),
            method="trf",
            x_scale=1.0,
            ftol=1e-12,
            xtol=1e-12,
            gtol=1e-12,
            max_nfev=200 * (len(x0) + 1),
        )
    except (np.linalg.LinAlgError, ModelError) as exc:
        raise ParameterError(
            "unknowns", f"the model cannot be evaluated in the bounds ({exc})"
        ) from None


def _result(
    vehicle: Vehicle,
    items: list[Unknown],
    problem: _Problem,
    family: VariantFamily,
    solution: Any,
    tolerance: float,
    scale_covariance: bool | None,
) -> Identification:
    """Evaluate the fit at the optimiser's solution and assemble the result."""
    names = tuple(u.name for u in items)
    lower, upper, _ = _logarithms(items)
    x = np.clip(solution.x, lower, upper)
    p = np.exp(x)
    values = problem.model_values(family, p)
    rel = problem.relative(values)
    w = rel * problem.weight
    ssr = float(np.sum(w**2))
    dof = problem.n_info - len(names)
    jac = _jacobian(functools.partial(problem.weighted, family), x, lower, upper)
    scale = (not problem.absolute) if scale_covariance is None else bool(scale_covariance)
    factor = (ssr / dof if dof > 0 else math.nan) if scale else 1.0
    covariance, correlation, identifiable = _uncertainty(jac, p, factor)
    on_bound = tuple(
        name
        for name, xi, lo, hi in zip(names, x, lower, upper, strict=True)
        if min(xi - lo, hi - xi) < 1e-7
    )
    rms = math.sqrt(float(np.sum(rel**2)) / problem.n_info)
    converged = solution.status > 0
    success = converged and rms <= tolerance
    estimates = dict(zip(names, map(float, p), strict=True))
    return Identification(
        names=names,
        estimates=estimates,
        standard_errors=dict(zip(names, map(float, np.sqrt(np.diag(covariance))), strict=True)),
        covariance=covariance,
        correlation=correlation,
        bounds={u.name: (float(u.lower), float(u.upper)) for u in items},
        initial={u.name: float(u.initial) for u in items},
        at_bounds=on_bound,
        identifiable=identifiable,
        residuals=tuple(
            Residual(
                e.datum,
                e.label,
                e.quantity,
                e.unit,
                float(e.measured),
                float(v),
                float(r),
                float(wr),
            )
            for e, v, r, wr in zip(problem.entries, values, rel, w, strict=True)
        ),
        residual_norm=math.sqrt(ssr),
        rms_relative=rms,
        reduced_chi_square=ssr / dof if problem.absolute and dof > 0 else None,
        n_residuals=problem.n_info,
        dof=dof,
        tolerance=float(tolerance),
        converged=converged,
        success=success,
        message=_message(converged, success, rms, tolerance, identifiable, on_bound, solution),
        n_evaluations=int(solution.nfev),
        vehicle=vehicle.with_parameters(estimates),
    )


def _uncertainty(
    jac: NDArray[np.float64], p: NDArray[np.float64], factor: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], bool]:
    """Return the covariance and correlation of ``p``, read-only, and whether ``jac`` has full rank.

    ``jac`` is the Jacobian of the weighted residuals in ``x = ln p``; ``factor`` scales
    ``(J^T J)^-1`` (the residual variance, or 1 with standard deviations).
    """
    n = len(p)
    singular = np.linalg.svd(jac, compute_uv=False)
    identifiable = bool(singular[-1] > RANK_TOLERANCE * singular[0]) if singular[0] > 0 else False
    if identifiable:
        cov_x = np.linalg.inv(jac.T @ jac)
        spread = np.sqrt(np.diag(cov_x))
        correlation = cov_x / np.outer(spread, spread)
        covariance = factor * cov_x * np.outer(p, p)
    else:
        correlation = np.full((n, n), math.nan)
        covariance = np.full((n, n), math.inf)
    np.fill_diagonal(correlation, 1.0)
    for matrix in (covariance, correlation):
        matrix.setflags(write=False)
    return covariance, correlation, identifiable


def _jacobian(
    fun: Any,
    x: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    step: float = 1e-6,
) -> NDArray[np.float64]:
    """Central differences in ``x = ln p`` (one-sided at a bound)."""
    columns = []
    for i in range(len(x)):
        up, down = x.copy(), x.copy()
        up[i] = min(x[i] + step, upper[i])
        down[i] = max(x[i] - step, lower[i])
        columns.append((fun(up) - fun(down)) / (up[i] - down[i]))
    return np.column_stack(columns)


def _message(
    converged: bool,
    success: bool,
    rms: float,
    tolerance: float,
    identifiable: bool,
    on_bound: tuple[str, ...],
    solution: Any,
) -> str:
    if not converged:
        text = (
            f"no fit: the optimiser stopped after {solution.nfev} evaluations ({solution.message})"
        )
    elif success:
        text = f"fit: RMS relative residual {100 * rms:.3g} % (tolerance {100 * tolerance:.3g} %)"
    else:
        text = (
            f"no fit: RMS relative residual {100 * rms:.3g} % exceeds the tolerance "
            f"{100 * tolerance:.3g} %; "
            "no parameters within the bounds explain the data"
        )
    if on_bound:
        text += f"; at a bound: {', '.join(on_bound)}"
    if not identifiable:
        text += "; the data do not determine the unknowns separately (rank-deficient Jacobian)"
    return text


# ---------------------------------------------------------------------------- the paper

#: Damped eigenvalues printed by Palli et al. (2022), Eqs. 9-10 [rad/s]: real parts
#: ``-zeta wn`` and damped frequencies ``wd``.
PALLI2022_EIGENVALUES = (complex(-1.4145, 3.516), complex(-6.7998, 7.366))


def palli2022_mass_inertia() -> Identification:
    """Identify the Toyota Innova's mass and pitch inertia from Palli et al. (2022).

    S. Palli, A. Duppala, R. C. Sharma, L. V. V. Gopala Rao, "Dynamic Simulation of
    Automotive Vehicle Suspension Using MATLAB Simulink", Int. J. Vehicle Structures &
    Systems 14(3), 310-314 (2022) give the bounce-pitch model's stiffnesses, dampings
    and lever arms (Table 2) and its damped eigenvalues (Eqs. 9-10,
    :data:`PALLI2022_EIGENVALUES`), but no mass or pitch inertia. This fits both to
    the eigenvalues, the rest of the ``palli2022-innova`` preset held fixed, from
    the geometric mean of the bounds 1000-5000 kg and 1000-5000 kg·m².

    No mass and inertia reproduce both eigenvalue pairs: the best fit leaves real
    parts about 0.74 % of ``|lambda|`` off (RMS 0.55 %), within the "no fit"
    tolerance. The paper's undamped frequencies (4.0299 or 4.2099 and 5.4298 rad/s)
    do not follow from its own eigenvalues (``|lambda|`` = 3.79 and 10.02 rad/s) and
    are not used.

    Returns
    -------
    Identification
        ``body.mass`` and ``body.pitch_inertia``, the values the preset carries.

    Examples
    --------
    >>> fit = palli2022_mass_inertia()
    >>> round(fit.estimates["body.mass"], 1), round(fit.estimates["body.pitch_inertia"], 1)
    (2184.9, 2523.8)
    >>> fit.success, f"{fit.rms_relative:.2%}"
    (True, '0.55%')
    >>> [f"{r.datum} {r.quantity} {r.relative:+.2%}" for r in fit.residuals]
    ['eigenvalue[1] real -0.74%', 'eigenvalue[1] imag -0.74%', 'eigenvalue[2] real -0.03%', \
'eigenvalue[2] imag -0.37%']
    """
    return identify(
        load_vehicle("palli2022-innova"),
        {"body.mass": (1000.0, 5000.0), "body.pitch_inertia": (1000.0, 5000.0)},
        [
            Eigenvalue(value, label=label)
            for value, label in zip(PALLI2022_EIGENVALUES, ("bounce", "pitch"), strict=True)
        ],
    )
