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
eigenvalues by :func:`ridelab.design.palli2022_mass_inertia`. Each printed number is a
:class:`ReproductionRow`; where it differs from ridelab's by more than the tolerance, its
reason is computed here (the checks of :mod:`ridelab.report._checks`, the symbolic
equations of :func:`ridelab.symbolic.derive`, the paper's own other numbers), never
written by hand.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..models._files import load_vehicle
from ._checks import (
    FrequencyPairCheck,
    check_frequency_pair,
    check_inverse_eigenvalue_sum,
    mode_ratio_inertia_ratio,
)
from ._data import RIDE_SPEEDS, ReportData, report_data

__all__ = [
    "PALLI2022",
    "REPRODUCE_STEPS",
    "MatrixCheck",
    "Reproduction",
    "ReproductionRow",
    "reproduce_palli2022",
]

PRESET = "palli2022-innova"
#: The paper's road (Sec. 3.2): 10 mm amplitude, 5 m wavelength, at 50 km/h.
ROAD = "sine:amplitude=10mm,wavelength=5m"
SPEED = 50.0 / 3.6
#: Relative difference [-] within which a number agrees: the accuracy of the m, J fit.
TOLERANCE = 0.01

#: The numbers as printed, by where they are printed.
PALLI2022: dict[str, Any] = {
    "damped_frequency": (3.516, 7.366),  # Eq. 9 [rad/s]
    "real_part": (-1.4145, -6.7998),  # Eq. 10, -zeta wn [1/s]
    "natural_frequency": (4.0299, 5.4298),  # Sec. 3.1, after Eq. 10 [rad/s]
    "damping_ratio": (0.270, 0.3263),  # Sec. 3.1, after Eq. 10
    "mode_ratio": (-2.0963, 0.5963),  # Sec. 3.1, A1/B1 and A2/B2 [m/rad]
    "natural_frequency_eq11_12": (4.2099, 5.4298),  # Eqs. 11-12, Fig. 2 [rad/s]
    "initial_state_bounce": (1.0, -2.0963),  # Sec. 3.2, "[1, -2.0963]^T", integrator 3
    "initial_state_pitch": (1.0, 1.0),  # Sec. 3.2, "[1, 1]^T", integrator 1
    "psd_peak": (4.2, 5.4),  # Sec. 3.2, Figs. 4 and 5 [rad/s]
    "road_amplitude": 0.010,  # Sec. 3.2, 10 mm [m]
    "wavelength": 5.0,  # [m]
    "speed_km_h": 50.0,
    "period": 0.36,  # T = lambda / V [s]
    "omega": 17.453,  # [rad/s]
    "phi": 17.453,  # "phi = l1/l2 2 3.14 = 17.453 rad/s"
    "rear_phase": 3.14,  # Y2 = 0.01 sin(17.453 t - 3.14) [rad]
    "bounce_amplitude": 0.004,  # "nearly 4 mm" [m]
    "pitch_amplitude": 1.6e-3,  # [rad]
    # Table 2 (Sec. 2): per axle
    "stiffness": (13498.7, 25793.7),  # [N/m]
    "damping": (3000.0, 3000.0),  # [N s/m]
    "lever_arm": (2.0, 2.75),  # [m]
}

#: The steps :func:`reproduce_palli2022` reports to its ``progress`` callback, after the
#: report's own (:data:`ridelab.report.REPORT_STEPS`).
REPRODUCE_STEPS = ("identification", "symbolic check", "paper's numbers")

#: Range of the (m, J) search behind the steady-state reasons [kg], [kg m^2].
MASS_RANGE = (100.0, 10000.0)
INERTIA_RANGE = (100.0, 20000.0)
SEARCH_POINTS = 24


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
class MatrixCheck:
    """One matrix of the paper's Eq. 8 against Lagrange's method."""

    name: str
    paper: str
    derived: str
    agrees: bool
    difference: str
    paper_line: str = ""
    derived_line: str = ""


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
        from ..models._vehicle import unit_of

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
            "tolerance": TOLERANCE,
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
        import pandas as pd

        return pd.DataFrame([row.to_dict() for row in self.rows])

    @property
    def figure_names(self) -> tuple[str, ...]:
        """File stems of :meth:`figures_dict`, in order."""
        return ("coupling_bound",)

    def figures_dict(self) -> dict[str, Any]:
        """Return the reproduction's figures by file stem."""
        return {"coupling_bound": _coupling_figure(self)}


def _relative(ours: float, printed: float) -> float:
    return (ours - printed) / abs(printed)


def _g(value: float, digits: int = 5) -> str:
    return f"{value:.{digits}g}"


class _Rows:
    """Collects rows; a numeric row's status follows from its relative difference."""

    def __init__(self) -> None:
        self.rows: list[ReproductionRow] = []

    def number(
        self,
        row_id: str,
        quantity: str,
        where: str,
        published_text: str,
        unit: str,
        published: float,
        ours: float,
        reason: str | Callable[[], str],
        *,
        tolerance: float = TOLERANCE,
        note: str = "",
        digits: int = 5,
    ) -> None:
        relative = _relative(ours, published)
        agrees = abs(relative) <= tolerance
        text = reason() if callable(reason) else reason
        self.rows.append(
            ReproductionRow(
                row_id,
                quantity,
                where,
                published_text,
                unit,
                published,
                ours,
                _g(ours, digits),
                relative,
                "agrees" if agrees else "differs",
                note if agrees else text,
            )
        )

    def expression(
        self,
        row_id: str,
        quantity: str,
        where: str,
        published_text: str,
        ours_text: str,
        agrees: bool,
        reason: str,
        *,
        note: str = "",
    ) -> None:
        self.rows.append(
            ReproductionRow(
                row_id,
                quantity,
                where,
                published_text,
                "",
                None,
                None,
                ours_text,
                None,
                "agrees" if agrees else "differs",
                note if agrees else reason,
            )
        )


def _symbolic(vehicle: Any) -> tuple[tuple[MatrixCheck, ...], dict[str, Any], str]:
    """Return Eq. 8 against Lagrange's method, and the energies of Eqs. 2-3 checked."""
    import sympy as sp

    from ..symbolic._derive import derive

    derivation = derive(vehicle)
    m, J, k1, k2, c1, c2, l1, l2 = sp.symbols("m J k1 k2 c1 c2 l1 l2")
    by_name = {
        "body.mass": m,
        "body.pitch_inertia": J,
        "front.spring_rate": k1,
        "rear.spring_rate": k2,
        "front.damping": c1,
        "rear.damping": c2,
        "front.distance_to_cg": l1,
        "rear.distance_to_cg": l2,
    }
    rename = {p.symbol: by_name[p.name] for p in derivation.parameters}
    derived = {name: sp.Matrix(M.subs(rename)) for name, M in derivation.matrices.items()}
    symbols = ", ".join(f"{p.symbol} = {by_name[p.name]}" for p in derivation.parameters)
    # Eq. 8 as printed (x = bounce, theta = pitch, y1, y2 the front and rear road inputs)
    paper = {
        "M": sp.Matrix([[m, 0], [0, J]]),
        "C": sp.Matrix(
            [[c1 + c2, l2 * c2 - l1 * c1], [l2 * c2 - l1 * c1, l2**2 * c2 - l1**2 * c1]]
        ),
        "K": sp.Matrix(
            [[k1 + k2, k2 * l2 - k1 * l1], [k2 * l2 - k1 * l1, l1**2 * k1 - l2**2 * k2]]
        ),
        "Kr": sp.Matrix([[k1, k2], [-k1 * l1, k2 * l2]]),
        "Cr": sp.Matrix([[c1, c2], [-c1 * l1, c2 * l2]]),
    }
    checks = []
    for name, printed in paper.items():
        difference = sp.simplify(printed - derived[name])
        wrong = [
            f"{name}[{i + 1},{j + 1}]: printed {printed[i, j]}, Lagrange {derived[name][i, j]}"
            for i in range(2)
            for j in range(2)
            if difference[i, j] != 0
        ]
        checks.append(
            MatrixCheck(
                name,
                sp.pretty(printed, use_unicode=True),
                sp.pretty(derived[name], use_unicode=True),
                not wrong,
                "; ".join(wrong) if wrong else "equal",
                str(printed.tolist()),
                str(derived[name].tolist()),
            )
        )
    x, th, y1, y2, xd, thd, y1d, y2d = sp.symbols("x theta y1 y2 xdot thetadot y1dot y2dot")
    # Eq. 2 as printed: both deflections with +l theta
    U = (
        sp.Rational(1, 2) * k1 * (y1 - x + l1 * th) ** 2
        + sp.Rational(1, 2) * k2 * (y2 - x + l2 * th) ** 2
    )
    # Eq. 3 as printed: k2 in the rear term of the dissipation function
    Q = (
        sp.Rational(1, 2) * c1 * (y1d - xd + l1 * thd) ** 2
        + sp.Rational(1, 2) * k2 * (y2d - xd + l2 * thd) ** 2
    )
    extra = {
        "paper": paper,
        "derived": derived,
        "U_K": sp.hessian(U, (x, th)),
        "Q_C": sp.hessian(Q, (xd, thd)),
        "eq6": {  # the bounce row of Eq. 6 as printed: coefficients of x, theta and inputs
            "C": [c1 + c2, l2 * c2 - l1 * c1],
            "K": [k1 + k2, l2 * k2 - l1 * k1],
            "Kr": [k1, k2],
            "Cr": [c1, c2],
        },
        "eq7_K22": l1**2 * k1 + l2**2 * k2,  # Eq. 7 as printed: the pitch-pitch stiffness
        "symbols": (m, J, k1, k2, c1, c2, l1, l2),
        # the first row of Eq. 6 gives A/B = -(C12 s + K12) / (m s^2 + C11 s + K11)
        "ratio_paper": lambda s: (
            ((c2 * l2 - c1 * l1) * s + k2 * l2 - k1 * l1) / (m * s**2 + (c1 + c2) * s + k1 + k2)
        ),
        "ratio_derived": lambda s: (
            -(derived["C"][0, 1] * s + derived["K"][0, 1])
            / (derived["M"][0, 0] * s**2 + derived["C"][0, 0] * s + derived["K"][0, 0])
        ),
    }
    return tuple(checks), extra, symbols


def _amplitude_search(
    vehicle: Any, omega: float, amplitude: float, phase_sets: dict[str, np.ndarray]
) -> dict[str, dict[str, np.ndarray]]:
    """Return the steady bounce and pitch amplitudes over a grid of (m, J), per phasing.

    The grid's responses are computed once; each phasing only weights them differently.
    """
    from ..analysis._frequency import frequency_response_batch
    from ..models._templates import build_model

    masses = np.geomspace(*MASS_RANGE, SEARCH_POINTS)
    inertias = np.geomspace(*INERTIA_RANGE, SEARCH_POINTS)
    models = [
        build_model(vehicle.with_parameters({"body.mass": m, "body.pitch_inertia": J}))
        for m in masses
        for J in inertias
    ]
    H = frequency_response_batch(models, [omega], ["body.bounce", "body.pitch"])[:, 0]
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


def _steady_reason(
    search: dict[str, np.ndarray], which: str, printed: float, ours: float, phasing: str
) -> str:
    other = "pitch" if which == "bounce" else "bounce"
    printed_other = PALLI2022[f"{other}_amplitude"]
    misfit = np.maximum(
        np.abs(search[which] / printed - 1), np.abs(search[other] / printed_other - 1)
    )
    best = np.unravel_index(np.argmin(misfit), misfit.shape)
    unit = "m" if which == "bounce" else "rad"
    lo, hi = float(search[which].min()), float(search[which].max())
    reach = (
        f"over m = {MASS_RANGE[0]:g} to {MASS_RANGE[1]:g} kg and J = {INERTIA_RANGE[0]:g} to "
        f"{INERTIA_RANGE[1]:g} kg·m² it spans {_g(lo, 3)} to {_g(hi, 3)} {unit}"
    )
    verdict = "so no mass and inertia give it" if not lo <= printed <= hi else "so it is reachable"
    return (
        f"|H(jω)|·A at 17.453 rad/s with {phasing} is {_g(ours, 4)} {unit} for the fitted m, J; "
        f"{reach}, {verdict}; but the closest any (m, J) there comes to both printed amplitudes "
        f"(4 mm and 1.6e-3 rad) is {100 * float(misfit[best]):.0f} % off (m = "
        f"{search['mass'][best[0]]:.0f} kg, J = {search['inertia'][best[1]]:.0f} kg·m²)."
    )


def _free_spectrum_peak(eigenvalue: complex) -> float:
    """Return the frequency [rad/s] where a one-mode free response from rest peaks.

    ``x(t)`` released at rest from ``x0`` has ``X(s) = x0 (s + 2 sigma) / (s^2 + 2 sigma s
    + wn^2)`` with ``sigma = -Re(lambda)`` and ``wn = |lambda|``.
    """
    sigma, wn2 = -eigenvalue.real, abs(eigenvalue) ** 2
    w = np.linspace(0.0, 4.0 * abs(eigenvalue), 400001)
    power = (w**2 + 4 * sigma**2) / ((wn2 - w**2) ** 2 + 4 * sigma**2 * w**2)
    return float(w[np.argmax(power)])


def _coupling_figure(reproduction: Reproduction) -> Any:
    from matplotlib.figure import Figure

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
    undamped = [m.frequency for m in data.modes.undamped]
    damped = [m.natural_frequency for m in data.modes.modes]
    points = [
        (PALLI2022["natural_frequency"], "paper, Sec. 3.1 (4.0299, 5.4298)", "tab:red", "o"),
        (
            PALLI2022["natural_frequency_eq11_12"],
            "paper, Eqs. 11-12 (4.2099, 5.4298)",
            "tab:red",
            "s",
        ),
        (
            tuple(
                abs(complex(s, w))
                for s, w in zip(PALLI2022["real_part"], PALLI2022["damped_frequency"], strict=True)
            ),
            "|λ| of the paper's Eqs. 9-10",
            "tab:orange",
            "D",
        ),
        (tuple(undamped), "ridelab, undamped K φ = ω² M φ", "tab:blue", "^"),
        (tuple(damped), "ridelab, |λ| of the damped modes", "tab:purple", "v"),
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
    from ..design._identify import palli2022_mass_inertia
    from ..roads._wheel_inputs import input_lags

    step = progress or (lambda name: None)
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
    fit = palli2022_mass_inertia()
    step("symbolic check")
    vehicle = load_vehicle(PRESET)
    matrices, sym, symbols = _symbolic(vehicle)
    step("paper's numbers")

    P = PALLI2022
    model, modes = data.model, data.modes
    K, C = np.asarray(model.K), np.asarray(model.C)
    k11, k12, k22 = float(K[0, 0]), float(K[0, 1]), float(K[1, 1])
    params = vehicle.parameters()
    l1, l2 = params["front.distance_to_cg"], params["rear.distance_to_cg"]
    k1, k2 = params["front.spring_rate"], params["rear.spring_rate"]
    c1, c2 = params["front.damping"], params["rear.damping"]
    m, J = params["body.mass"], params["body.pitch_inertia"]
    damped = {mode.label: mode for mode in modes.modes}
    undamped = {mode.label: mode for mode in modes.undamped}
    bounce, pitch = damped["bounce"], damped["pitch"]
    printed = [complex(s, w) for s, w in zip(P["real_part"], P["damped_frequency"], strict=True)]
    printed_wn = [abs(v) for v in printed]
    printed_zeta = [-v.real / abs(v) for v in printed]
    pairs = {
        "Sec. 3.1 (4.0299, 5.4298)": check_frequency_pair(K, *P["natural_frequency"]),
        "Eqs. 11-12 (4.2099, 5.4298)": check_frequency_pair(K, *P["natural_frequency_eq11_12"]),
    }
    pair = pairs["Sec. 3.1 (4.0299, 5.4298)"]
    pair11 = pairs["Eqs. 11-12 (4.2099, 5.4298)"]
    invariant = check_inverse_eigenvalue_sum(K, C, printed, [[0.5e-4, 0.5e-3], [0.5e-4, 0.5e-3]])
    ratio_J_m = [mode_ratio_inertia_ratio(K, r) for r in P["mode_ratio"]]
    orthogonal_J_m = -P["mode_ratio"][0] * P["mode_ratio"][1]
    rows = _Rows()

    # Table 2 (Sec. 2): the inputs
    for i, (axle, number) in enumerate((("front", "1"), ("rear", "2"))):
        rows.number(
            f"t2.k{number}",
            f"{axle} axle stiffness k{number}",
            "Table 2",
            f"{P['stiffness'][i]} N/m",
            "N/m",
            P["stiffness"][i],
            params[f"{axle}.spring_rate"],
            "",
            note="input (the preset is Table 2)",
            digits=6,
        )
        rows.number(
            f"t2.c{number}",
            f"{axle} axle damping c{number}",
            "Table 2",
            f"{P['damping'][i]:g} Ns/m",
            "N·s/m",
            P["damping"][i],
            params[f"{axle}.damping"],
            "",
            note="input",
        )
        rows.number(
            f"t2.l{number}",
            f"{axle} axle from the centre of mass l{number}",
            "Table 2",
            f"{P['lever_arm'][i]:g} m",
            "m",
            P["lever_arm"][i],
            params[f"{axle}.distance_to_cg"],
            "",
            note="input",
        )

    # Eqs. 2-8 against Lagrange's method
    U_K = sym["U_K"]
    rows.expression(
        "eq2.U",
        "potential energy U",
        "Eq. 2",
        "U = 1/2 k1 (y1 - x + l1 θ)² + 1/2 k2 (y2 - x + l2 θ)²",
        "U = 1/2 k_f (r_f - z + a θ)² + 1/2 k_r (r_r - z - b θ)²",
        False,
        f"its Hessian gives the bounce-pitch stiffness {U_K[0, 1]}, where Eq. 6 and Lagrange's "
        f"method give {sym['derived']['K'][0, 1]}: the rear point moves x + l2 θ, so its "
        "deflection is y2 - x - l2 θ.",
    )
    Q_C = sym["Q_C"]
    rows.expression(
        "eq3.Q",
        "Rayleigh dissipation function",
        "Eq. 3",
        "Q = 1/2 c1 (ẏ1 - ẋ + l1 θ̇)² + 1/2 k2 (ẏ2 - ẋ + l2 θ̇)²",
        "D = 1/2 c_f (ṙ_f - ż + a θ̇)² + 1/2 c_r (ṙ_r - ż - b θ̇)²",
        False,
        f"its Hessian gives the bounce damping {Q_C[0, 0]} where Lagrange's method gives "
        f"{sym['derived']['C'][0, 0]}: the rear term carries the stiffness k2 for the damping c2 "
        "(and the sign of l2 as in Eq. 2).",
    )
    import sympy as sp

    eq6_ok = all(
        sp.simplify(sp.Matrix([sym["eq6"][name]]) - sym["derived"][name][0, :]) == sp.zeros(1, 2)
        for name in ("C", "K", "Kr", "Cr")
    )
    rows.expression(
        "eq6",
        "bounce equation of motion",
        "Eq. 6",
        "m ẍ + (c1 + c2) ẋ + (l2 c2 - l1 c1) θ̇ + (k1 + k2) x + (l2 k2 - l1 k1) θ"
        " = k1 y1 + k2 y2 + c1 ẏ1 + c2 ẏ2",
        "first rows of M, C, K, Kr, Cr (ridelab derive)",
        eq6_ok,
        "the printed bounce row differs from the first rows of the derived matrices.",
        note="equal to the first rows of the derived C, K, Kr, Cr (their difference simplifies "
        "to 0)",
    )
    eq7_ok = sp.simplify(sym["eq7_K22"] - sym["derived"]["K"][1, 1]) == 0
    rows.expression(
        "eq7.K22",
        "pitch-pitch stiffness in the pitch equation",
        "Eq. 7",
        "(l1² k1 + l2² k2) θ",
        str(sym["derived"]["K"][1, 1]),
        eq7_ok,
        "the printed coefficient differs from the derived K[2,2].",
        note="equal to the derived K[2,2]; Eq. 8 prints it otherwise",
    )
    paper_K = np.array([[k1 + k2, k2 * l2 - k1 * l1], [k2 * l2 - k1 * l1, l1**2 * k1 - l2**2 * k2]])
    paper_eigs = np.linalg.eigvals(
        np.block(
            [
                [np.zeros((2, 2)), np.eye(2)],
                [-np.diag([1 / m, 1 / J]) @ paper_K, -np.diag([1 / m, 1 / J]) @ C],
            ]
        )
    )
    for check in matrices:
        if check.name == "K":
            reason = (
                f"{check.difference}. With Table 2 the printed K[2,2] = l1² k1 - l2² k2 = "
                f"{paper_K[1, 1]:.6g} N·m/rad < 0, so det K = {np.linalg.det(paper_K):.4g} < 0: "
                "the stiffness is indefinite and, for any m, J > 0, one eigenvalue is real and "
                f"positive (with the preset's m, J: {max(paper_eigs.real):.4g} 1/s), an unstable "
                "vehicle, not the stable eigenvalues the paper prints."
            )
        elif check.name == "C":
            paper_C22 = l2**2 * c2 - l1**2 * c1
            reason = (
                f"{check.difference}. With Table 2 the printed C[2,2] is {paper_C22:.6g} N·m·s/rad "
                f"where l1² c1 + l2² c2 = {l1**2 * c1 + l2**2 * c2:.6g}: a dissipation function "
                "is a sum of squares, so every diagonal term is a sum."
            )
        else:
            reason = check.difference
        rows.expression(
            f"eq8.{check.name}",
            f"matrix {check.name} of the matrix equation",
            "Eq. 8",
            check.paper_line,
            check.derived_line,
            check.agrees,
            reason,
            note="equal to Lagrange's (ridelab derive)",
        )
    s = sp.Symbol("s")
    ratio_quotient = sp.simplify(sym["ratio_paper"](s) / sym["ratio_derived"](s))
    rows.expression(
        "s31.ratio_formula",
        "mode-shape ratio formula A/B",
        "Sec. 3.1",
        "A/B = ((c2 l2 - c1 l1) s + k2 l2 - k1 l1) / (m s² + (c1 + c2) s + k1 + k2)",
        "A/B = -((c2 l2 - c1 l1) s + k2 l2 - k1 l1) / (m s² + (c1 + c2) s + k1 + k2)",
        ratio_quotient == 1,
        f"the first row of Eq. 6, (m s² + (c1 + c2) s + k1 + k2) A + ((c2 l2 - c1 l1) s + "
        f"k2 l2 - k1 l1) B = 0, gives A/B with a minus sign: printed / derived = {ratio_quotient}.",
    )

    # Eqs. 9-10: the damped eigenvalues
    fit_note = "within 1 %: the preset's m and J are fitted to Eqs. 9-10"
    invariant_reason = (
        f"for any m and J the eigenvalues satisfy -Σ 1/λ = tr(K⁻¹C) = {invariant.model:.5f} s "
        f"(Table 2), but the printed Eqs. 9-10 give {invariant.printed:.5f} s "
        f"({invariant.low:.5f}-{invariant.high:.5f} s over the rounding of their digits): no "
        "mass and inertia give all four printed numbers, and the least-squares fit leaves this "
        "one off."
    )
    for i, (label, mode) in enumerate((("bounce", bounce), ("pitch", pitch))):
        n = i + 1
        rows.number(
            f"eq9.wd{n}",
            f"damped frequency ωd{n} ({label})",
            "Eq. 9",
            f"{P['damped_frequency'][i]} rad/sec",
            "rad/s",
            P["damped_frequency"][i],
            mode.damped_frequency,
            invariant_reason,
            note=fit_note,
        )
    for i, (label, mode) in enumerate((("bounce", bounce), ("pitch", pitch))):
        n = i + 1
        rows.number(
            f"eq10.sigma{n}",
            f"real part -ζ{n} ωn{n} ({label})",
            "Eq. 10",
            f"{P['real_part'][i]} rad/sec",
            "1/s",
            P["real_part"][i],
            float(mode.eigenvalue.real),
            invariant_reason,
            note=fit_note,
        )
    rows.expression(
        "eq9-10.invariant",
        "-Σ 1/λ of the printed eigenvalues (for any m, J: tr(K⁻¹C))",
        "Eqs. 9-10 vs Table 2",
        f"{invariant.printed:.5f} s (from -1.4145 ± 3.516j, -6.7998 ± 7.366j)",
        f"{invariant.model:.5f} s",
        invariant.consistent,
        invariant_reason,
        note="the printed eigenvalues are consistent with Table 2 for some mass matrix",
    )

    # Sec. 3.1: natural frequencies, damping ratios, mode shapes
    def wn_reason(
        i: int, value: float, check: FrequencyPairCheck, prefix: str = ""
    ) -> Callable[[], str]:
        def text() -> str:
            parts = [prefix] if prefix else []
            parts += [
                f"its own eigenvalue gives ωn{i + 1} = |λ| = √({abs(P['real_part'][i])}² + "
                f"{P['damped_frequency'][i]}²) = {printed_wn[i]:.4f} rad/s, not {value}"
            ]
            if value < P["damped_frequency"][i]:
                parts.append(
                    f"{value} is below its own damped frequency ωd{i + 1} = "
                    f"{P['damped_frequency'][i]} rad/s, impossible since ωd = ωn √(1 - ζ²) ≤ ωn"
                )
            parts.append(
                f"read as the undamped frequencies of K φ = ω² M φ, the pair's ratio "
                f"{check.ratio:.4f} is below the coupling bound √((1 + κ)/(1 - κ)) = "
                f"{check.bound:.4f} (κ = {check.kappa:.4f} from Table 2's stiffnesses and lever "
                "arms), which every m, J > 0 obey"
            )
            ours = undamped[("bounce", "pitch")[i]].frequency
            return "; ".join(parts) + f". ridelab's undamped frequency: {ours:.4f} rad/s."

        return text

    modes_by_index = (bounce, pitch)
    for i in range(2):
        value = P["natural_frequency"][i]
        rows.number(
            f"s31.wn{i + 1}",
            f"natural frequency ωn{i + 1} ({('bounce', 'pitch')[i]})",
            "Sec. 3.1, after Eq. 10",
            f"{value} rad/sec",
            "rad/s",
            value,
            modes_by_index[i].natural_frequency,
            wn_reason(i, value, pair),
        )
    for i in range(2):
        value = P["damping_ratio"][i]
        wn = P["natural_frequency"][i]
        rows.number(
            f"s31.zeta{i + 1}",
            f"damping ratio ζ{i + 1} ({('bounce', 'pitch')[i]})",
            "Sec. 3.1, after Eq. 10",
            f"{value}",
            "",
            value,
            modes_by_index[i].damping_ratio,
            f"its own eigenvalue gives ζ{i + 1} = -Re λ / |λ| = {abs(P['real_part'][i])} / "
            f"{printed_wn[i]:.4f} = {printed_zeta[i]:.4f}; with its own ωn{i + 1} = {wn}, "
            f"ζ{i + 1} ωn{i + 1} = {value * wn:.4f}, not the {abs(P['real_part'][i])} of Eq. 10.",
        )
    for i in range(2):
        value = P["mode_ratio"][i]
        label = ("bounce", "pitch")[i]
        rows.number(
            f"s31.ratio{i + 1}",
            f"mode-shape ratio A{i + 1}/B{i + 1} = x/θ ({label})",
            "Sec. 3.1",
            f"{value}",
            "m/rad",
            value,
            float(undamped[label].node),
            f"a mode with x/θ = r needs J/m = r (k12 r + k22) / (k11 r + k12) whatever its "
            f"frequency (k11 = {k11:.6g}, k12 = {k12:.6g}, k22 = {k22:.6g}): {P['mode_ratio'][0]} "
            f"needs {ratio_J_m[0]:.4f} m², {P['mode_ratio'][1]} needs {ratio_J_m[1]:.4f} m², and "
            f"M-orthogonality r1 r2 = -J/m needs {orthogonal_J_m:.4f} m²: no single m and J have "
            f"both printed shapes (the preset's J/m = {J / m:.4f} m², its undamped shapes "
            f"{undamped['bounce'].node:.4f} and {undamped['pitch'].node:.4f} m/rad, the nodes).",
        )
    twice = (
        f"the paper prints two values for ωn1, {P['natural_frequency'][0]} after Eq. 10 and "
        f"{P['natural_frequency_eq11_12'][0]} in Eq. 11"
    )
    for i, eq in enumerate(("eq11", "eq12")):
        value = P["natural_frequency_eq11_12"][i]
        rows.number(
            f"{eq}.wn{i + 1}",
            f"natural frequency ωn{i + 1} from eig (Fig. 2)",
            f"Eq. {11 + i}, Fig. 2",
            f"{value} rad/s",
            "rad/s",
            value,
            modes_by_index[i].natural_frequency,
            wn_reason(i, value, pair11, twice if i == 0 else ""),
        )

    # Sec. 3.2: the Simulink runs
    lags = input_lags(model)
    for key, row_id, where, label, number in (
        ("initial_state_bounce", "s32.ic1", "Sec. 3.2, integrator 3", "bounce", 0),
        ("initial_state_pitch", "s32.ic2", "Sec. 3.2, integrator 1", "pitch", 1),
    ):
        x0, th0 = P[key]
        ratio = x0 / th0
        needs = mode_ratio_inertia_ratio(K, ratio)
        eigvec = P["mode_ratio"][number]
        rows.number(
            row_id,
            f"initial state of the {label} run, x/θ",
            where,
            f"[{x0:g}, {th0:g}]T (x/θ = {ratio:.4g})",
            "m/rad",
            ratio,
            float(undamped[label].node),
            f"as printed, (x, θ) = ({x0:g}, {th0:g}) has x/θ = {ratio:.4f} m, not the "
            f"eigenvector (A, B) = ({eigvec}, 1) of Sec. 3.1; a mode with x/θ = {ratio:.4f} "
            f"would need J/m = {needs:.4f} m²"
            + (" < 0, which no vehicle has" if needs < 0 else "")
            + f" (ridelab starts from its undamped {label} shape, x/θ = "
            f"{undamped[label].node:.4f} m).",
        )
    for i, (label, coordinate) in enumerate((("bounce", "body.bounce"), ("pitch", "body.pitch"))):
        free = data.free[i]
        # a coordinate's spectrum also carries the other, lighter-damped mode: the peak that
        # belongs to this mode is the one nearest its damped frequency
        found = [2 * np.pi * f for f in free.peaks_hz[coordinate]]
        peak = min(found, key=lambda w: abs(w - modes_by_index[i].damped_frequency))
        listed = ", ".join(f"{w:.3f}" for w in found)
        matched = (
            f"{P['natural_frequency'][0]}, {P['natural_frequency_eq11_12'][0]}",
            f"{P['natural_frequency'][1]}",
        )
        paper_peak = _free_spectrum_peak(printed[i])
        rows.number(
            f"fig{4 + i}.peak",
            f"PSD peak of the {label} free response",
            f"Sec. 3.2, Fig. {4 + i}",
            f"{P['psd_peak'][i]} rad/s",
            "rad/s",
            P["psd_peak"][i],
            peak,
            f"the spectrum of a free response from rest of one mode with the paper's own "
            f"eigenvalue {printed[i].real} ± {printed[i].imag}j peaks at {paper_peak:.3f} rad/s "
            f"(|X(jω)|², X(s) = (s + 2σ) / (s² + 2σ s + ωn²)), below its ωd = "
            f"{printed[i].imag} and |λ| = {printed_wn[i]:.3f} rad/s: with ζ = "
            f"{printed_zeta[i]:.3f} a spectral peak is not a natural frequency: "
            f"{P['psd_peak'][i]} rad/s confirms none of the ωn{i + 1} it is said to match "
            f"({matched[i]} rad/s); ridelab's "
            f"{free.time[-1]:.0f} s free response from its undamped {label} shape has {coordinate} "
            f"peaks at {listed} rad/s, {peak:.3f} nearest the mode's ωd = "
            f"{modes_by_index[i].damped_frequency:.3f} rad/s.",
            tolerance=max(TOLERANCE, 0.05 / P["psd_peak"][i]),  # read to 2 digits off a figure
            note=f"within the 2 digits read off the figure; the paper's own eigenvalue gives "
            f"{paper_peak:.3f} rad/s",
        )
    road = data.road
    omega = float(road.frequency or 0.0)
    rows.number(
        "s32.A",
        "road amplitude A",
        "Sec. 3.2",
        "10 mm",
        "m",
        P["road_amplitude"],
        0.01,
        "",
        note="input: Y1 = 0.01 sin 17.453t",
    )
    rows.number(
        "s32.lambda",
        "road wavelength λ",
        "Sec. 3.2",
        "5 m",
        "m",
        P["wavelength"],
        5.0,
        "",
        note="input",
    )
    rows.number(
        "s32.V",
        "speed V",
        "Sec. 3.2",
        "50 km/hr",
        "km/h",
        P["speed_km_h"],
        road.speed * 3.6,
        "",
        note="input",
    )
    period = P["wavelength"] / road.speed
    rows.number(
        "s32.T",
        "period T = λ/V",
        "Sec. 3.2",
        "T = 5/(50*1000) = 0.36 S",
        "s",
        P["period"],
        period,
        "",
        note=f"λ/V = 5 m / {road.speed:.4f} m/s = {period:.5f} s; the printed 5/(50·1000) "
        "omits the /3600 of km/h to m/s",
    )
    rows.number(
        "s32.omega",
        "forcing frequency ω = 2π/T",
        "Sec. 3.2",
        "17.453 rad/s",
        "rad/s",
        P["omega"],
        omega,
        "",
        note=f"2πV/λ = {omega:.4f} rad/s (the printed 2·3.14/0.36 = {2 * 3.14 / 0.36:.3f})",
    )
    exact_phase = float(road.input_phases[int(np.argmax(lags))])
    phi_formula = l1 / l2 * 2 * 3.14
    rows.number(
        "s32.phi",
        "phase ∅ of the rear input",
        "Sec. 3.2",
        "∅ = (l1/l2)·2·3.14 = 17.453 rad/s",
        "rad",
        P["phi"],
        exact_phase,
        f"(l1/l2)·2·3.14 = {l1:g}/{l2:g}·6.28 = {phi_formula:.4f}, not 17.453 (the forcing "
        f"frequency, repeated), and a phase is not in rad/s; the rear tyre meets the road "
        f"(l1 + l2)/V = {(l1 + l2) / road.speed:.4f} s later, a lag of 2π (l1 + l2)/λ = "
        f"{exact_phase:.4f} rad ({np.degrees(exact_phase):.1f}°, {(l1 + l2) / P['wavelength']:.2f} "
        "of a wavelength).",
    )
    rows.number(
        "s32.Y2",
        "rear input lag used, Y2 = 0.01 sin(17.453t - ∅)",
        "Sec. 3.2",
        "Y2 = 0.01 sin(17.453t - 3.14)",
        "rad",
        P["rear_phase"],
        exact_phase,
        f"a 180° lag needs a wheelbase of an odd number of half wavelengths, λ = 2 (l1 + l2) / "
        f"(2n + 1) = {2 * (l1 + l2):.3g}, {2 * (l1 + l2) / 3:.4g}, {2 * (l1 + l2) / 5:.4g} m ..., "
        f"not 5 m; with 5 m the exact lag is {exact_phase:.4f} rad, nearly in phase. ridelab "
        "shows both (the report's road section).",
    )
    exact = np.asarray(road.input_phases)
    explicit = np.where(lags > 0, np.pi, 0.0)
    searches = _amplitude_search(
        vehicle,
        omega,
        0.01,
        {"the paper's 180° rear phase": explicit, "the exact wheelbase delay": exact},
    )
    assert road.steady is not None and road.steady_rear_phase is not None
    for which, coordinate, text, unit in (
        ("bounce", "body.bounce", "nearly 4 mm", "m"),
        ("pitch", "body.pitch", "1.6x10^-3 rad", "rad"),
    ):
        printed_amplitude = P[f"{which}_amplitude"]
        for suffix, phasing, steady in (
            ("180", "the paper's 180° rear phase", road.steady_rear_phase),
            ("delay", "the exact wheelbase delay", road.steady),
        ):
            ours = steady[coordinate][0]
            rows.number(
                f"s32.{which}_{suffix}",
                f"steady {which} amplitude, with {phasing}",
                "Sec. 3.2",
                text,
                unit,
                printed_amplitude,
                ours,
                _steady_reason(searches[phasing], which, printed_amplitude, ours, phasing),
                tolerance=0.1,  # "nearly": a reading off a scope
                note="within 10 %",
                digits=4,
            )

    return Reproduction(
        paper="palli2022",
        title="Palli et al. (2022) reproduced",
        citation=(
            "S. Palli, A. Duppala, R. C. Sharma, L. V. V. Gopala Rao, Dynamic Simulation of "
            "Automotive Vehicle Suspension Using MATLAB Simulink, Int. J. Vehicle Structures & "
            "Systems 14(3), 310-314 (2022), doi:10.4273/ijvss.14.3.04."
        ),
        summary=(
            "Every number the paper prints in Secs. 3.1-3.2 (and its Table 2 inputs) beside "
            f"ridelab's for the preset {PRESET}: Table 2's springs, dampers and lever arms with "
            "the mass and inertia the paper omits, fitted to its eigenvalues. A number agrees "
            f"within {100 * TOLERANCE:g} % (2 digits for values read off a figure, 10 % for "
            "'nearly'); "
            "each that differs carries a reason computed from the model, the paper's other "
            "numbers or its equations. ridelab's values below use the exact wheelbase delay "
            "unless a row says otherwise."
        ),
        preset=PRESET,
        rows=tuple(rows.rows),
        identification=fit,
        matrices=matrices,
        symbols=symbols,
        frequency_pairs=pairs,
        report=data,
        captions={
            "coupling_bound": (
                "Pairs of undamped frequencies (ω1, ω2) that some m, J > 0 give with Table 2's "
                "springs and lever arms lie on or above the coupling bound (shaded); the paper's "
                "pairs lie below it."
            )
        },
    )
