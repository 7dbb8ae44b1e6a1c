"""Reproduction of Palli et al. (2022): every number of its Secs. 3.1-3.2 beside ridelab's.

S. Palli, A. Duppala, R. C. Sharma, L. V. V. Gopala Rao, "Dynamic Simulation of
Automotive Vehicle Suspension Using MATLAB Simulink", Int. J. Vehicle Structures &
Systems 14(3), 310-314 (2022), doi:10.4273/ijvss.14.3.04: a bounce-pitch model of a
Toyota Innova (no wheel masses), its equations of motion (Eqs. 1-8), eigenvalues
(Eqs. 9-10), natural frequencies, damping ratios and mode shapes (Sec. 3.1,
Eqs. 11-12), the spectra of its free responses (Figs. 4-5) and its steady response
to a sine road (Sec. 3.2).

ridelab's values come from the ``palli2022-innova`` preset: Table 2's springs,
dampers and lever arms with the mass and pitch inertia the paper omits, fitted to its
eigenvalues by :func:`ridelab.design.palli2022_mass_inertia`.

The reproduction is table-driven. The paper's numbers and equations, where it prints
them and what each is compared with, are a data file (``data/palli2022.toml``, read by
:func:`palli2022_table`). :func:`reproduce_palli2022` computes ridelab's quantities once
(the report's analyses, the fit, the symbolic derivation, the steady amplitudes over a
grid of masses), then turns each row of the table into a :class:`ReproductionRow` by
the comparison rule its ``kind`` names (:data:`RULES`). Where a row differs, its reason
is computed by the function it names (:data:`REASONS`: the checks of
:mod:`ridelab.report._checks`, the symbolic equations of :func:`ridelab.symbolic.derive`,
the paper's own other numbers), never written by hand.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from types import MappingProxyType
from typing import Any

import numpy as np

from ..analysis._frequency import frequency_response_batch
from ..design._identify import Identification, palli2022_mass_inertia
from ..models._files import load_vehicle
from ..models._templates import build_model
from ..models._vehicle import Vehicle, unit_of
from ..roads._spec import parse_road
from ..roads._wheel_inputs import input_lags
from ._checks import (
    FrequencyPairCheck,
    InverseSumCheck,
    check_frequency_pair,
    check_inverse_eigenvalue_sum,
    mode_ratio_inertia_ratio,
)
from ._data import RIDE_SPEEDS, ReportData, report_data
from ._palli2022_equations import (
    EQUATION_CHECKS,
    EQUATION_REASONS,
    Equations,
    MatrixCheck,
    check_equations,
)
from ._paper_table import PaperTable, PrintedRow, TableSpec, load_paper_table

__all__ = [
    "NOTES",
    "QUANTITIES",
    "REASONS",
    "REPRODUCE_STEPS",
    "RULES",
    "TABLE_SPEC",
    "Evidence",
    "MatrixCheck",
    "Reproduction",
    "ReproductionRow",
    "palli2022_table",
    "printed_inverse_sum",
    "printed_pairs",
    "reproduce_palli2022",
]

PRESET = "palli2022-innova"
#: The paper's road (Sec. 3.2): 10 mm amplitude, 5 m wavelength, at 50 km/h.
ROAD = "sine:amplitude=10mm,wavelength=5m"
SPEED = 50.0 / 3.6

#: The steps :func:`reproduce_palli2022` reports to its ``progress`` callback, after the
#: report's own (:data:`ridelab.report.REPORT_STEPS`).
REPRODUCE_STEPS = ("identification", "symbolic check", "paper's numbers")

#: Range of the (m, J) search behind the steady-state reasons [kg], [kg m^2].
MASS_RANGE = (100.0, 10000.0)
INERTIA_RANGE = (100.0, 20000.0)
SEARCH_POINTS = 24

MODES = ("bounce", "pitch")
#: The two phasings of the rear road input of the steady rows, by their key.
PHASINGS = {
    "rear_phase_180": "the paper's 180° rear phase",
    "wheelbase_delay": "the exact wheelbase delay",
}

#: The ridelab quantities the table's rows compare with, and their units.
QUANTITIES: dict[str, str] = {
    **{f"{axle}.spring_rate": "N/m" for axle in ("front", "rear")},
    **{f"{axle}.damping": "N·s/m" for axle in ("front", "rear")},
    **{f"{axle}.distance_to_cg": "m" for axle in ("front", "rear")},
    **{
        f"{prefix}.{mode}.{name}": unit
        for mode in MODES
        for prefix, name, unit in (
            ("damped", "damped_frequency", "rad/s"),
            ("damped", "real_part", "1/s"),
            ("damped", "natural_frequency", "rad/s"),
            ("damped", "damping_ratio", ""),
            ("undamped", "node", "m/rad"),
            ("free", "psd_peak", "rad/s"),
        )
    },
    "road.amplitude": "m",
    "road.wavelength": "m",
    "road.speed": "km/h",
    "road.period": "s",
    "road.frequency": "rad/s",
    "road.rear_lag": "rad",
    **{
        f"steady.{phasing}.body.{mode}": unit
        for phasing in PHASINGS
        for mode, unit in (("bounce", "m"), ("pitch", "rad"))
    },
}


@dataclass(frozen=True)
class ReproductionRow:
    """One printed number beside ridelab's.

    Attributes
    ----------
    id
        Stable identifier, e.g. ``"eq9.wd1"``.
    quantity
        What it is.
    where
        Where the paper prints it.
    published_text
        As printed (ASCII minus signs).
    unit
        Unit of ``published`` and ``ridelab``.
    published, ridelab
        The values compared, None for a row that compares expressions.
    ridelab_text
        ridelab's value or expression, as shown.
    relative_difference
        ``(ridelab - published) / |published|`` [-], None without values.
    status
        ``"agrees"`` or ``"differs"``.
    reason
        Why it differs, computed (non-empty for every ``"differs"``); a note otherwise.
    """

    id: str
    quantity: str
    where: str
    published_text: str
    unit: str
    published: float | None
    ridelab: float | None
    ridelab_text: str
    relative_difference: float | None
    status: str
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """Return the row as JSON-ready data."""
        return {
            "id": self.id,
            "quantity": self.quantity,
            "where": self.where,
            "published_text": self.published_text,
            "unit": self.unit,
            "published": self.published,
            "ridelab": self.ridelab,
            "ridelab_text": self.ridelab_text,
            "relative_difference": self.relative_difference,
            "status": self.status,
            "reason": self.reason,
        }


@dataclass(frozen=True)
class _IdentificationRow:
    name: str
    estimate: float
    error: float
    unit: str
    low: float
    high: float


@dataclass(frozen=True, eq=False)
class Reproduction:
    """A paper's numbers beside ridelab's, with the report of its vehicle.

    Attributes
    ----------
    paper
        The paper's id, e.g. ``"palli2022"``.
    title, citation, summary
        For the page.
    preset
        The preset reproducing the paper's vehicle.
    rows
        Every printed number, in the paper's order.
    identification
        Where the preset's m and J come from.
    matrices
        Eq. 8 against the derived matrices.
    symbols
        How the paper's symbols map to ridelab's.
    frequency_pairs
        The coupling-bound check of each printed pair of undamped frequencies.
    report
        The preset's report (the paper's road, also with its 180° rear phase).
    captions
        Captions of :meth:`figures_dict`.
    tolerance
        Relative difference [-] within which a number agrees, unless its row says.
    """

    paper: str
    title: str
    citation: str
    summary: str
    preset: str
    rows: tuple[ReproductionRow, ...]
    identification: Any
    matrices: tuple[MatrixCheck, ...]
    symbols: str
    frequency_pairs: dict[str, FrequencyPairCheck]
    report: ReportData
    captions: dict[str, str] = field(default_factory=dict)
    tolerance: float = 0.01

    def count(self, status: str) -> int:
        """Return how many rows have ``status``."""
        return sum(row.status == status for row in self.rows)

    def row(self, row_id: str) -> ReproductionRow:
        """Return the row called ``row_id``."""
        for row in self.rows:
            if row.id == row_id:
                return row
        raise KeyError(row_id)

    @property
    def identification_rows(self) -> tuple[_IdentificationRow, ...]:
        """The fitted m and J with their standard errors and bounds."""
        fit = self.identification
        return tuple(
            _IdentificationRow(
                name,
                fit.estimates[name],
                fit.standard_errors[name],
                unit_of(name),
                *fit.bounds[name],
            )
            for name in fit.names
        )

    @property
    def identification_text(self) -> str:
        """One paragraph on the fit."""
        fit = self.identification
        return (
            "The paper gives no mass or pitch inertia. ridelab.design.palli2022_mass_inertia() "
            "fits both to the printed eigenvalues (Eqs. 9-10) by bounded least squares, Table 2 "
            f"held fixed: {fit.message}. The preset carries these values."
        )

    def to_dict(self) -> dict[str, Any]:
        """Return the reproduction's numbers as JSON-ready data."""
        fit = self.identification
        return {
            "paper": self.paper,
            "title": self.title,
            "citation": self.citation,
            "preset": self.preset,
            "tolerance": self.tolerance,
            "counts": {"agrees": self.count("agrees"), "differs": self.count("differs")},
            "rows": [row.to_dict() for row in self.rows],
            "identification": fit.to_dict(),
            "equations": [
                {"matrix": m.name, "paper": m.paper, "lagrange": m.derived, "agrees": m.agrees}
                for m in self.matrices
            ],
            "coupling_bound": {
                name: {
                    "kappa": c.kappa,
                    "bound": c.bound,
                    "ratio": c.ratio,
                    "attainable": c.attainable,
                }
                for name, c in self.frequency_pairs.items()
            },
        }

    def to_dataframe(self) -> Any:
        """Return the rows as a :class:`pandas.DataFrame` (``reproduction.csv``)."""
        import pandas as pd  # pandas only for this export, as in ridelab's other results

        return pd.DataFrame([row.to_dict() for row in self.rows])

    @property
    def figure_names(self) -> tuple[str, ...]:
        """File stems of :meth:`figures_dict`, in order."""
        return ("coupling_bound",)

    def figures_dict(self) -> dict[str, Any]:
        """Return the reproduction's figures by file stem."""
        return {"coupling_bound": _coupling_figure(self)}


# --- ridelab's side, computed once --------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Evidence:
    """Everything ridelab computes for the reproduction, once, for the rules and reasons.

    Attributes
    ----------
    table
        The paper's numbers.
    data
        The preset's report (modes, free responses, the road's steady state).
    params
        The preset's parameters [SI], by dotted name.
    K, C
        The model's stiffness and damping matrices, ``(2, 2)``.
    damped, undamped
        The model's damped and undamped modes, by label.
    free_peaks
        ``{mode: PSD peaks [rad/s]}`` of the free response from that mode's shape.
    ours
        ridelab's value of each quantity of :data:`QUANTITIES`, in its unit.
    pairs
        The coupling-bound check of each printed pair of frequencies, by its label.
    invariant
        The printed eigenvalues against ``tr(K^-1 C)``.
    equations
        The symbolic derivation and the paper's Eq. 8 checked against it.
    searches
        ``{phasing: {"mass", "inertia", "bounce", "pitch"}}``: the steady amplitudes over
        a grid of (m, J) [kg, kg m², m, rad].
    """

    table: PaperTable
    data: ReportData
    params: Mapping[str, float]
    K: np.ndarray
    C: np.ndarray
    damped: Mapping[str, Any]
    undamped: Mapping[str, Any]
    free_peaks: Mapping[str, tuple[float, ...]]
    ours: Mapping[str, float]
    pairs: Mapping[str, FrequencyPairCheck]
    invariant: InverseSumCheck
    equations: Equations
    searches: Mapping[str, Mapping[str, np.ndarray]]

    def pair_of(self, row: PrintedRow) -> FrequencyPairCheck:
        """Return the coupling-bound check of the printed pair ``row`` is part of."""
        pair = next(p for p in self.table.frequency_pairs if row.id in p.rows)
        return self.pairs[self.table.pair_name(pair)]


def _half_unit(text: str) -> float:
    """Return half a unit of the last digit of the number ``text`` starts with."""
    match = re.match(r"\s*[-+]?\d+(?:\.(\d+))?", text)
    if match is None:
        raise ValueError(f"{text!r} does not start with a number")
    return float(f"5e-{len(match.group(1) or '') + 1}")


def _free_peaks(data: ReportData) -> dict[str, tuple[float, ...]]:
    """Return the PSD peaks [rad/s] of each mode's coordinate in the free response from it."""
    return {
        mode: tuple(2 * np.pi * f for f in data.free[i].peaks_hz[f"body.{mode}"])
        for i, mode in enumerate(MODES)
    }


def _ridelab_values(
    data: ReportData,
    params: Mapping[str, float],
    damped: Mapping[str, Any],
    undamped: Mapping[str, Any],
    free_peaks: Mapping[str, tuple[float, ...]],
) -> dict[str, float]:
    """Return ridelab's value of every quantity of :data:`QUANTITIES`."""
    road, sine = data.road, parse_road(data.road.spec)
    # the paper's road is a sine: it has a forcing frequency and both steady states
    assert road.frequency is not None
    assert road.steady is not None and road.steady_rear_phase is not None
    ours = {name: params[name] for name in QUANTITIES if name in params}
    for mode in MODES:
        found = free_peaks[mode]
        ours |= {
            f"damped.{mode}.damped_frequency": damped[mode].damped_frequency_rad_s,
            f"damped.{mode}.real_part": float(damped[mode].eigenvalue.real),
            f"damped.{mode}.natural_frequency": damped[mode].natural_frequency_rad_s,
            f"damped.{mode}.damping_ratio": damped[mode].damping_ratio,
            f"undamped.{mode}.node": float(undamped[mode].node),
            # a coordinate's spectrum also carries the other, lighter-damped mode: the peak
            # that belongs to this mode is the one nearest its damped frequency
            f"free.{mode}.psd_peak": min(
                found, key=lambda w: abs(w - damped[mode].damped_frequency_rad_s)
            ),
        }
    lags = input_lags(data.model)
    ours |= {
        "road.amplitude": sine.amplitude,
        "road.wavelength": sine.wavelength,
        "road.speed": road.speed * 3.6,
        "road.period": sine.wavelength / road.speed,
        "road.frequency": float(road.frequency),
        "road.rear_lag": float(road.input_phases[int(np.argmax(lags))]),
    }
    for phasing, steady in (
        ("rear_phase_180", road.steady_rear_phase),
        ("wheelbase_delay", road.steady),
    ):
        ours |= {f"steady.{phasing}.body.{m}": steady[f"body.{m}"][0] for m in MODES}
    return ours


def _amplitude_search(
    vehicle: Vehicle, omega: float, amplitude: float, phase_sets: dict[str, np.ndarray]
) -> dict[str, dict[str, np.ndarray]]:
    """Return the steady bounce and pitch amplitudes over a grid of (m, J), per phasing.

    The grid's responses are computed once; each phasing only weights them differently.
    """
    masses = np.geomspace(*MASS_RANGE, SEARCH_POINTS)
    inertias = np.geomspace(*INERTIA_RANGE, SEARCH_POINTS)
    models = [
        build_model(vehicle.with_parameters({"body.mass": m, "body.pitch_inertia": J}))
        for m in masses
        for J in inertias
    ]
    H = frequency_response_batch(models, [omega], ["body.bounce", "body.pitch"]).fresp[..., 0]
    shape = (masses.size, inertias.size)
    searches = {}
    for name, phases in phase_sets.items():
        steady = amplitude * np.abs(H @ np.exp(-1j * phases))  # (variants, 2)
        searches[name] = {
            "mass": masses,
            "inertia": inertias,
            "bounce": steady[:, 0].reshape(shape),
            "pitch": steady[:, 1].reshape(shape),
        }
    return searches


def printed_pairs(table: PaperTable, K: np.ndarray) -> dict[str, FrequencyPairCheck]:
    """Return the coupling-bound check of each printed pair of frequencies, by its label.

    Parameters
    ----------
    table
        The paper's numbers.
    K
        The bounce-pitch stiffness matrix, ``(2, 2)``.

    Returns
    -------
    dict
        ``{label: FrequencyPairCheck}``, e.g. ``"Sec. 3.1 (4.0299, 5.4298)"``.
    """
    return {
        table.pair_name(p): check_frequency_pair(K, *(table.value(r) for r in p.rows))
        for p in table.frequency_pairs
    }


def printed_inverse_sum(table: PaperTable, K: np.ndarray, C: np.ndarray) -> InverseSumCheck:
    """Check the printed eigenvalues against ``tr(K^-1 C)``, over the rounding of their digits.

    Parameters
    ----------
    table
        The paper's numbers; the rounding is half a unit of each printed last digit.
    K, C
        The stiffness and damping matrices, ``(n, n)``.

    Returns
    -------
    InverseSumCheck
    """
    printed = [table.eigenvalue(e.mode) for e in table.eigenvalues]
    half_units = [
        [_half_unit(table.row(e.real).printed), _half_unit(table.row(e.imaginary).printed)]
        for e in table.eigenvalues
    ]
    return check_inverse_eigenvalue_sum(K, C, printed, half_units)


def _evidence(
    table: PaperTable, data: ReportData, vehicle: Vehicle, equations: Equations
) -> Evidence:
    """Compute ridelab's side of every row: the quantities and the reasons' evidence."""
    model = data.model
    K, C = np.asarray(model.K), np.asarray(model.C)
    params = vehicle.parameters()
    damped = {mode.label: mode for mode in data.modes.modes}
    undamped = {mode.label: mode for mode in data.modes.undamped}
    free_peaks = _free_peaks(data)
    ours = _ridelab_values(data, params, damped, undamped, free_peaks)
    lags = input_lags(model)
    phases = {
        "rear_phase_180": np.where(lags > 0, np.pi, 0.0),
        "wheelbase_delay": np.asarray(data.road.input_phases),
    }
    return Evidence(
        table=table,
        data=data,
        params=MappingProxyType(params),
        K=K,
        C=C,
        damped=MappingProxyType(damped),
        undamped=MappingProxyType(undamped),
        free_peaks=MappingProxyType(free_peaks),
        ours=MappingProxyType(ours),
        pairs=MappingProxyType(printed_pairs(table, K)),
        invariant=printed_inverse_sum(table, K, C),
        equations=equations,
        searches=MappingProxyType(
            _amplitude_search(vehicle, ours["road.frequency"], ours["road.amplitude"], phases)
        ),
    )


# --- the reasons: each computes why a row differs from ridelab's --------------------------


def _g(value: float, digits: int = 5) -> str:
    return f"{value:.{digits}g}"


def _number(row: PrintedRow) -> int:
    """Return the mode number (1 bounce, 2 pitch) of a row about one mode."""
    return MODES.index(row.about()) + 1


def _printed_wn_zeta(ev: Evidence, mode: str) -> tuple[complex, float, float]:
    lam = ev.table.eigenvalue(mode)
    return lam, abs(lam), -lam.real / abs(lam)


def inverse_sum_reason(row: PrintedRow, ev: Evidence) -> str:
    """Show that no mass matrix gives the printed eigenvalues: ``-sum 1/lambda != tr(K^-1 C)``."""
    check = ev.invariant
    return (
        f"for any m and J the eigenvalues satisfy -Σ 1/λ = tr(K⁻¹C) = {check.model:.5f} s "
        f"(Table 2), but the printed Eqs. 9-10 give {check.printed:.5f} s "
        f"({check.low:.5f}-{check.high:.5f} s over the rounding of their digits): no "
        "mass and inertia give all four printed numbers, and the least-squares fit leaves this "
        "one off."
    )


def natural_frequency_reason(row: PrintedRow, ev: Evidence, prefix: str = "") -> str:
    """Set a printed ``wn`` against its own eigenvalue and the coupling bound of its pair."""
    n, value, check = _number(row), row.number(), ev.pair_of(row)
    lam, wn, _ = _printed_wn_zeta(ev, row.about())
    parts = [prefix] if prefix else []
    parts.append(
        f"its own eigenvalue gives ωn{n} = |λ| = √({abs(lam.real)}² + {lam.imag}²) = "
        f"{wn:.4f} rad/s, not {value}"
    )
    if value < lam.imag:
        parts.append(
            f"{value} is below its own damped frequency ωd{n} = {lam.imag} rad/s, impossible "
            "since ωd = ωn √(1 - ζ²) ≤ ωn"
        )
    parts.append(
        f"read as the undamped frequencies of K φ = ω² M φ, the pair's ratio "
        f"{check.ratio:.4f} is below the coupling bound √((1 + κ)/(1 - κ)) = "
        f"{check.bound:.4f} (κ = {check.kappa:.4f} from Table 2's stiffnesses and lever "
        "arms), which every m, J > 0 obey"
    )
    ours = ev.undamped[row.about()].frequency_rad_s
    return "; ".join(parts) + f". ridelab's undamped frequency: {ours:.4f} rad/s."


def natural_frequency_printed_twice_reason(row: PrintedRow, ev: Evidence) -> str:
    """Explain as :func:`natural_frequency_reason`, after the paper's other value of ``wn``."""
    n = _number(row)
    twice = (
        f"the paper prints two values for ωn{n}, {ev.table.value(f's31.wn{n}')} after Eq. 10 "
        f"and {row.number()} in Eq. 11"
    )
    return natural_frequency_reason(row, ev, twice)


def damping_ratio_reason(row: PrintedRow, ev: Evidence) -> str:
    """Set a printed ``zeta`` against its own eigenvalue and its own ``wn``."""
    n, value = _number(row), row.number()
    lam, wn, zeta = _printed_wn_zeta(ev, row.about())
    own_wn = ev.table.value(f"s31.wn{n}")
    return (
        f"its own eigenvalue gives ζ{n} = -Re λ / |λ| = {abs(lam.real)} / {wn:.4f} = "
        f"{zeta:.4f}; with its own ωn{n} = {own_wn}, ζ{n} ωn{n} = {value * own_wn:.4f}, not "
        f"the {abs(lam.real)} of Eq. 10."
    )


def mode_ratio_reason(row: PrintedRow, ev: Evidence) -> str:
    """Show that the printed mode shapes need two different ``J/m`` (M-orthogonality a third)."""
    r1, r2 = ev.table.value("s31.ratio1"), ev.table.value("s31.ratio2")
    k11, k12, k22 = float(ev.K[0, 0]), float(ev.K[0, 1]), float(ev.K[1, 1])
    J_m = ev.params["body.pitch_inertia"] / ev.params["body.mass"]
    bounce, pitch = ev.undamped["bounce"].node, ev.undamped["pitch"].node
    return (
        f"a mode with x/θ = r needs J/m = r (k12 r + k22) / (k11 r + k12) whatever its "
        f"frequency (k11 = {k11:.6g}, k12 = {k12:.6g}, k22 = {k22:.6g}): {r1} needs "
        f"{mode_ratio_inertia_ratio(ev.K, r1):.4f} m², {r2} needs "
        f"{mode_ratio_inertia_ratio(ev.K, r2):.4f} m², and M-orthogonality r1 r2 = -J/m needs "
        f"{-r1 * r2:.4f} m²: no single m and J have both printed shapes (the preset's J/m = "
        f"{J_m:.4f} m², its undamped shapes {bounce:.4f} and {pitch:.4f} m/rad, the nodes)."
    )


def initial_state_reason(row: PrintedRow, ev: Evidence) -> str:
    """Show that a printed initial state is not the printed eigenvector, nor a vehicle's mode."""
    x0, th0 = row.components()
    ratio = x0 / th0
    needs = mode_ratio_inertia_ratio(ev.K, ratio)
    eigenvector = ev.table.value(f"s31.ratio{_number(row)}")
    node = ev.undamped[row.about()].node
    return (
        f"as printed, (x, θ) = ({x0:g}, {th0:g}) has x/θ = {ratio:.4f} m, not the "
        f"eigenvector (A, B) = ({eigenvector}, 1) of Sec. 3.1; a mode with x/θ = {ratio:.4f} "
        f"would need J/m = {needs:.4f} m²"
        + (" < 0, which no vehicle has" if needs < 0 else "")
        + f" (ridelab starts from its undamped {row.about()} shape, x/θ = {node:.4f} m)."
    )


def free_spectrum_peak(eigenvalue: complex) -> float:
    """Return the frequency [rad/s] where a one-mode free response from rest peaks.

    ``x(t)`` released at rest from ``x0`` has ``X(s) = x0 (s + 2 sigma) / (s^2 + 2 sigma s
    + wn^2)`` with ``sigma = -Re(lambda)`` and ``wn = |lambda|``; its ``|X(j w)|^2`` is
    searched on a grid of 400001 points up to ``4 |lambda|``.

    Examples
    --------
    >>> round(free_spectrum_peak(complex(-0.01, 1.0)), 3)  # light damping: at wn
    1.0
    """
    sigma, wn2 = -eigenvalue.real, abs(eigenvalue) ** 2
    w = np.linspace(0.0, 4.0 * abs(eigenvalue), 400001)
    power = (w**2 + 4 * sigma**2) / ((wn2 - w**2) ** 2 + 4 * sigma**2 * w**2)
    return float(w[np.argmax(power)])


def psd_peak_reason(row: PrintedRow, ev: Evidence) -> str:
    """Show that a heavily damped free response's spectral peak is not a natural frequency."""
    n, mode = _number(row), row.about()
    lam, wn, zeta = _printed_wn_zeta(ev, mode)
    matched = dict.fromkeys(
        r.value for r in ev.table.rows if r.compare == f"damped.{mode}.natural_frequency"
    )
    found, peak = ev.free_peaks[mode], ev.ours[str(row.compare)]
    coordinate, duration = f"body.{mode}", ev.data.free[n - 1].time[-1]
    spectral = free_spectrum_peak(lam)
    return (
        f"the spectrum of a free response from rest of one mode with the paper's own "
        f"eigenvalue {lam.real} ± {lam.imag}j peaks at {spectral:.3f} rad/s "
        f"(|X(jω)|², X(s) = (s + 2σ) / (s² + 2σ s + ωn²)), {_placed(spectral, lam.imag, wn)}: "
        f"with ζ = {zeta:.3f} a spectral peak is not a "
        f"natural frequency: {row.number()} rad/s confirms none of the ωn{n} it is said to match "
        f"({', '.join(str(v) for v in matched)} rad/s); ridelab's {duration:.0f} s free "
        f"response from its undamped {mode} shape has {coordinate} peaks at "
        f"{', '.join(f'{w:.3f}' for w in found)} rad/s, {peak:.3f} nearest the mode's ωd = "
        f"{ev.damped[mode].damped_frequency_rad_s:.3f} rad/s."
    )


def _placed(peak: float, wd: float, wn: float) -> str:
    """Say where a spectral peak [rad/s] lies against a mode's ``wd`` and ``wn = |lambda|``."""
    lower, upper = sorted((wd, wn))
    if peak < lower:
        where = "below its"
    elif peak > upper:
        where = "above its"
    else:
        return f"between its ωd = {wd} and |λ| = {wn:.3f} rad/s"
    return f"{where} ωd = {wd} and |λ| = {wn:.3f} rad/s"


def phase_formula_reason(row: PrintedRow, ev: Evidence) -> str:
    """Show that the printed phase formula gives neither the printed value nor a phase."""
    l1, l2 = ev.params["front.distance_to_cg"], ev.params["rear.distance_to_cg"]
    speed, lag = ev.data.road.speed, ev.ours["road.rear_lag"]
    wavelength = ev.table.value("s32.lambda")
    return (
        f"(l1/l2)·2·3.14 = {l1:g}/{l2:g}·6.28 = {l1 / l2 * 2 * 3.14:.4f}, not {row.number()} (the "
        f"forcing frequency, repeated), and a phase is not in rad/s; the rear tyre meets the "
        f"road (l1 + l2)/V = {(l1 + l2) / speed:.4f} s later, a lag of 2π (l1 + l2)/λ = "
        f"{lag:.4f} rad ({np.degrees(lag):.1f}°, {(l1 + l2) / wavelength:.2f} of a wavelength)."
    )


def half_wavelength_lag_reason(row: PrintedRow, ev: Evidence) -> str:
    """Show that a 180° rear lag needs a wavelength the paper's road does not have."""
    wheelbase = ev.params["front.distance_to_cg"] + ev.params["rear.distance_to_cg"]
    wavelength, lag = ev.table.value("s32.lambda"), ev.ours["road.rear_lag"]
    return (
        f"a 180° lag needs a wheelbase of an odd number of half wavelengths, λ = 2 (l1 + l2) / "
        f"(2n + 1) = {2 * wheelbase:.3g}, {2 * wheelbase / 3:.4g}, {2 * wheelbase / 5:.4g} m "
        f"..., not {wavelength:g} m; with {wavelength:g} m the exact lag is {lag:.4f} rad, "
        "nearly in phase. ridelab shows both (the report's road section)."
    )


def steady_amplitude_reason(row: PrintedRow, ev: Evidence) -> str:
    """Show how close any (m, J) comes to both printed steady amplitudes with one phasing."""
    phasing = str(row.compare).split(".")[1]
    search, which = ev.searches[phasing], row.about()
    other = "pitch" if which == "bounce" else "bounce"
    printed = row.number()
    printed_other = next(
        r.number() for r in ev.table.rows if r.compare == f"steady.{phasing}.body.{other}"
    )
    misfit = np.maximum(
        np.abs(search[which] / printed - 1), np.abs(search[other] / printed_other - 1)
    )
    best = np.unravel_index(np.argmin(misfit), misfit.shape)
    unit, ours = QUANTITIES[str(row.compare)], ev.ours[str(row.compare)]
    lo, hi = float(search[which].min()), float(search[which].max())
    reach = (
        f"over m = {MASS_RANGE[0]:g} to {MASS_RANGE[1]:g} kg and J = {INERTIA_RANGE[0]:g} to "
        f"{INERTIA_RANGE[1]:g} kg·m² it spans {_g(lo, 3)} to {_g(hi, 3)} {unit}"
    )
    verdict = "so no mass and inertia give it" if not lo <= printed <= hi else "so it is reachable"
    return (
        f"|H(jω)|·A at 17.453 rad/s with {PHASINGS[phasing]} is {_g(ours, 4)} {unit} for the "
        f"fitted m, J; {reach}, {verdict}; but the closest any (m, J) there comes to both "
        f"printed amplitudes (4 mm and 1.6e-3 rad) is {100 * float(misfit[best]):.0f} % off "
        f"(m = {search['mass'][best[0]]:.0f} kg, J = {search['inertia'][best[1]]:.0f} kg·m²)."
    )


def _on_equations(reason: Callable[[PrintedRow, Equations], str]) -> Callable[..., str]:
    def on_evidence(row: PrintedRow, ev: Evidence) -> str:
        return reason(row, ev.equations)

    on_evidence.__doc__ = reason.__doc__
    return on_evidence


#: The reason functions a row may name: ``(row, evidence) -> why it differs``.
REASONS: dict[str, Callable[[PrintedRow, Evidence], str]] = {
    **{name: _on_equations(reason) for name, reason in EQUATION_REASONS.items()},
    "inverse_sum": inverse_sum_reason,
    "natural_frequency": natural_frequency_reason,
    "natural_frequency_printed_twice": natural_frequency_printed_twice_reason,
    "damping_ratio": damping_ratio_reason,
    "mode_ratio": mode_ratio_reason,
    "initial_state": initial_state_reason,
    "psd_peak": psd_peak_reason,
    "phase_formula": phase_formula_reason,
    "half_wavelength_lag": half_wavelength_lag_reason,
    "steady_amplitude": steady_amplitude_reason,
}


# --- the notes: shown where a row agrees --------------------------------------------------


def psd_peak_note(row: PrintedRow, ev: Evidence) -> str:
    """Note the peak of the paper's own eigenvalue beside a reading that agrees."""
    peak = free_spectrum_peak(ev.table.eigenvalue(row.about()))
    return (
        "within the 2 digits read off the figure; the paper's own eigenvalue gives "
        f"{peak:.3f} rad/s"
    )


def period_note(row: PrintedRow, ev: Evidence) -> str:
    """Note the period of ridelab's road and the unit slip in the printed formula."""
    speed = ev.data.road.speed
    return (
        f"λ/V = {ev.table.value('s32.lambda'):g} m / {speed:.4f} m/s = "
        f"{ev.ours['road.period']:.5f} s; the printed 5/(50·1000) omits the /3600 of km/h to m/s"
    )


def forcing_frequency_note(row: PrintedRow, ev: Evidence) -> str:
    """Note the forcing frequency of ridelab's road and the paper's arithmetic."""
    period = ev.table.value("s32.T")
    return (
        f"2πV/λ = {ev.ours['road.frequency']:.4f} rad/s (the printed 2·3.14/{period} = "
        f"{2 * 3.14 / period:.3f})"
    )


#: The note functions a row may name: ``(row, evidence) -> a note where it agrees``.
NOTES: dict[str, Callable[[PrintedRow, Evidence], str]] = {
    "psd_peak": psd_peak_note,
    "period": period_note,
    "forcing_frequency": forcing_frequency_note,
}


# --- the comparison rules, by a row's kind ------------------------------------------------


def _explain(row: PrintedRow, ev: Evidence, agrees: bool) -> str:
    """Return the row's note where it agrees, else its computed (or fixed) reason."""
    if agrees:
        return NOTES[row.note_from](row, ev) if row.note_from else row.note
    return REASONS[row.reason](row, ev) if row.reason else row.reason_text


def _numeric_row(
    row: PrintedRow, ev: Evidence, published: float, published_text: str, tolerance: float
) -> ReproductionRow:
    ours = ev.ours[str(row.compare)]
    relative = (ours - published) / abs(published)
    agrees = abs(relative) <= tolerance
    return ReproductionRow(
        row.id,
        row.quantity,
        row.where,
        published_text,
        row.unit,
        published,
        ours,
        _g(ours, row.digits),
        relative,
        "agrees" if agrees else "differs",
        _explain(row, ev, agrees),
    )


def number_rule(row: PrintedRow, ev: Evidence) -> ReproductionRow:
    """Compare a printed value with ridelab's, within the row's tolerance or the table's."""
    tolerance = row.tolerance if row.tolerance is not None else ev.table.tolerance
    return _numeric_row(row, ev, row.number(), row.printed, tolerance)


def reading_rule(row: PrintedRow, ev: Evidence) -> ReproductionRow:
    """Compare a value read off a figure, within half a unit of its last printed digit."""
    value = row.number()
    tolerance = max(ev.table.tolerance, _half_unit(row.printed) / abs(value))
    return _numeric_row(row, ev, value, row.printed, tolerance)


def vector_ratio_rule(row: PrintedRow, ev: Evidence) -> ReproductionRow:
    """Compare the ratio x/theta of a printed vector (x, theta) with ridelab's."""
    x0, th0 = row.components()
    ratio = x0 / th0
    text = f"{row.printed} (x/θ = {ratio:.4g})"
    return _numeric_row(row, ev, ratio, text, ev.table.tolerance)


def _expression_row(
    row: PrintedRow, ev: Evidence, published_text: str, ridelab_text: str, agrees: bool
) -> ReproductionRow:
    return ReproductionRow(
        row.id,
        row.quantity,
        row.where,
        published_text,
        "",
        None,
        None,
        ridelab_text,
        None,
        "agrees" if agrees else "differs",
        _explain(row, ev, agrees),
    )


def expression_rule(row: PrintedRow, ev: Evidence) -> ReproductionRow:
    """Compare a printed equation with Lagrange's method, by the check the row names."""
    verdict = EQUATION_CHECKS[str(row.compare)](row, ev.equations)
    ridelab_text = verdict.ridelab_text if verdict.ridelab_text is not None else row.ridelab_text
    return _expression_row(row, ev, row.printed, str(ridelab_text), verdict.agrees)


def invariant_rule(row: PrintedRow, ev: Evidence) -> ReproductionRow:
    """Compare ``-sum 1/lambda`` of the printed eigenvalues with ``tr(K^-1 C)`` (any m, J)."""
    check = ev.invariant
    printed = ", ".join(
        f"{lam.real} ± {lam.imag}j"
        for lam in (ev.table.eigenvalue(e.mode) for e in ev.table.eigenvalues)
    )
    text = f"{check.printed:.5f} s (from {printed})"
    return _expression_row(row, ev, text, f"{check.model:.5f} s", check.consistent)


#: The comparison rule of each kind of row (:data:`ridelab.report._paper_table.KINDS`).
RULES: dict[str, Callable[[PrintedRow, Evidence], ReproductionRow]] = {
    "number": number_rule,
    "reading": reading_rule,
    "vector_ratio": vector_ratio_rule,
    "expression": expression_rule,
    "invariant": invariant_rule,
}


@cache
def palli2022_table() -> PaperTable:
    """Return the numbers Palli et al. (2022) print, from ``data/palli2022.toml``.

    Returns
    -------
    PaperTable
        Validated against :data:`QUANTITIES`, the expression checks, :data:`REASONS` and
        :data:`NOTES`.

    Examples
    --------
    >>> table = palli2022_table()
    >>> table.row("eq9.wd1").value, table.row("eq9.wd1").where
    (3.516, 'Eq. 9')
    """
    return load_paper_table("palli2022", TABLE_SPEC)


#: The names the table may use.
TABLE_SPEC = TableSpec(
    quantities=QUANTITIES,
    checks=frozenset(EQUATION_CHECKS),
    reasons=frozenset(REASONS),
    notes=frozenset(NOTES),
)


def _coupling_figure(reproduction: Reproduction) -> Any:
    from matplotlib.figure import Figure  # plotting only: matplotlib loads when drawn

    table = palli2022_table()
    pairs = reproduction.frequency_pairs
    bound = next(iter(pairs.values())).bound
    figure = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax = figure.subplots()
    w1 = np.linspace(0.0, 12.0, 50)
    ax.fill_between(
        w1, bound * w1, 30.0, color="tab:green", alpha=0.12, label="reachable by some m, J > 0"
    )
    ax.plot(w1, bound * w1, color="tab:green", label=f"coupling bound ω2 = {bound:.4f} ω1")
    ax.plot(w1, w1, color="0.6", linestyle=":", linewidth=0.8)
    data = reproduction.report
    markers = ("o", "s")
    points = [
        (
            tuple(table.value(r) for r in pair.rows),
            f"paper, {table.pair_name(pair)}",
            "tab:red",
            markers[i % 2],
        )
        for i, pair in enumerate(table.frequency_pairs)
    ]
    points += [
        (
            tuple(abs(table.eigenvalue(e.mode)) for e in table.eigenvalues),
            "|λ| of the paper's Eqs. 9-10",
            "tab:orange",
            "D",
        ),
        (
            tuple(m.frequency_rad_s for m in data.modes.undamped),
            "ridelab, undamped K φ = ω² M φ",
            "tab:blue",
            "^",
        ),
        (
            tuple(m.natural_frequency_rad_s for m in data.modes.modes),
            "ridelab, |λ| of the damped modes",
            "tab:purple",
            "v",
        ),
    ]
    for (a, b), label, colour, marker in points:
        ax.plot([a], [b], marker=marker, color=colour, linestyle="none", markersize=8, label=label)
    ax.set_xlim(0.0, 12.0)
    ax.set_ylim(0.0, 20.0)
    ax.set_xlabel("ω1 [rad/s]")
    ax.set_ylabel("ω2 [rad/s]")
    ax.set_title(
        "Undamped frequency pairs Table 2's springs and lever arms allow (κ = "
        f"{next(iter(pairs.values())).kappa:.4f})",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return figure


def _summary(table: PaperTable) -> str:
    return (
        "Every number the paper prints in Secs. 3.1-3.2 (and its Table 2 inputs) beside "
        f"ridelab's for the preset {PRESET}: Table 2's springs, dampers and lever arms with "
        "the mass and inertia the paper omits, fitted to its eigenvalues. A number agrees "
        f"within {100 * table.tolerance:g} % (2 digits for values read off a figure, 10 % for "
        "'nearly'); each that differs carries a reason computed from the model, the paper's "
        "other numbers or its equations. ridelab's values below use the exact wheelbase delay "
        "unless a row says otherwise."
    )


def reproduce_palli2022(
    *,
    free_duration: float = 60.0,
    road_duration: float = 10.0,
    points: int = 300,
    ride_speeds: Sequence[float] = RIDE_SPEEDS,
    progress: Callable[[str], None] | None = None,
) -> Reproduction:
    """Reproduce Palli et al. (2022), Secs. 3.1-3.2, number by number (module notes).

    Parameters
    ----------
    free_duration
        Length of the free responses whose PSDs stand for Figs. 4-5 [s].
    road_duration
        Length of the road response [s].
    points
        Frequencies of the transfer-function plots.
    ride_speeds
        Speeds of the ride-metrics table [m/s].
    progress
        Called with each step's name as it starts: :data:`ridelab.report.REPORT_STEPS`,
        then :data:`REPRODUCE_STEPS`.

    Returns
    -------
    Reproduction
    """
    step = progress or (lambda name: None)
    table = palli2022_table()
    data = report_data(
        PRESET,
        ROAD,
        SPEED,
        rear_phase=np.pi,
        free_duration=free_duration,
        road_duration=road_duration,
        points=points,
        ride_speeds=ride_speeds,
        progress=progress,
    )
    step("identification")
    fit: Identification = palli2022_mass_inertia()
    step("symbolic check")
    vehicle = load_vehicle(PRESET)
    equations = check_equations(table, vehicle)
    step("paper's numbers")
    evidence = _evidence(table, data, vehicle, equations)
    return Reproduction(
        paper=table.paper,
        title=table.title,
        citation=table.citation,
        summary=_summary(table),
        preset=PRESET,
        rows=tuple(RULES[row.kind](row, evidence) for row in table.rows),
        identification=fit,
        matrices=tuple(evidence.equations.matrices.values()),
        symbols=evidence.equations.derivation.text,
        frequency_pairs=dict(evidence.pairs),
        report=data,
        captions={
            "coupling_bound": (
                "Pairs of undamped frequencies (ω1, ω2) that some m, J > 0 give with Table 2's "
                "springs and lever arms lie on or above the coupling bound (shaded); the paper's "
                "pairs lie below it."
            )
        },
        tolerance=table.tolerance,
    )
