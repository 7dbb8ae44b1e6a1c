"""The equations Palli et al. (2022) print (Eqs. 2-8, Sec. 3.1's A/B) against Lagrange's method.

ridelab derives the bounce-pitch model's matrices from its energies
(:func:`ridelab.symbolic.derive`); here they are renamed to the paper's symbols and set
beside each printed equation of the paper's table (``data/palli2022.toml``, rows of kind
``"expression"``). Each check (:data:`EQUATION_CHECKS`, by a row's ``compare``) says
whether the printed equation agrees; each reason (:data:`EQUATION_REASONS`) computes
why one does not, from the derivation and the paper's own expressions.

The paper's symbols: ``x`` bounce, ``theta`` pitch, ``y1``, ``y2`` the front and rear
road inputs (dots: ``xdot`` ...), ``m``, ``J``, ``k1``, ``k2``, ``c1``, ``c2``, ``l1``,
``l2`` as in its Table 2, ``s`` the Laplace variable.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import sympy as sp

from .._errors import ParameterError
from ..models._vehicle import Vehicle
from ..symbolic._derive import derive
from ._paper_table import PaperTable, PrintedRow

__all__ = [
    "EQUATION_CHECKS",
    "EQUATION_REASONS",
    "Derivation",
    "Equations",
    "MatrixCheck",
    "Verdict",
    "check_equations",
    "derive_in_paper_symbols",
]

#: The paper's symbol of each of the preset's parameters.
PAPER_SYMBOLS = {
    "body.mass": "m",
    "body.pitch_inertia": "J",
    "front.spring_rate": "k1",
    "rear.spring_rate": "k2",
    "front.damping": "c1",
    "rear.damping": "c2",
    "front.distance_to_cg": "l1",
    "rear.distance_to_cg": "l2",
}
#: The other symbols the paper's equations use.
VARIABLES = "x theta xdot thetadot xddot thetaddot y1 y2 y1dot y2dot s"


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


@dataclass(frozen=True, eq=False)
class Derivation:
    """The model's matrices by Lagrange's method, in the paper's symbols.

    Attributes
    ----------
    matrices
        ``M``, ``C``, ``K``, ``Kr``, ``Cr`` [sympy matrices].
    symbols
        Every symbol an equation of the paper may use, by name.
    values
        The preset's value of each parameter symbol [SI].
    text
        How ridelab's symbols map to the paper's, e.g. ``"a = l1, ..."``.
    """

    matrices: Mapping[str, Any]
    symbols: Mapping[str, Any]
    values: Mapping[Any, float]
    text: str

    def parse(self, text: str, field: str) -> Any:
        """Return the paper's expression (a matrix for a nested list) in these symbols.

        Raises
        ------
        ParameterError
            For text sympy cannot read, or a symbol the paper does not use.
        """
        try:
            parsed = sp.parse_expr(text, local_dict=dict(self.symbols))
        except (SyntaxError, TypeError, sp.SympifyError) as exc:
            raise ParameterError(field, f"cannot read {text!r} as an expression: {exc}") from None
        if isinstance(parsed, list):
            parsed = sp.Matrix(parsed)
        unknown = sorted(str(s) for s in parsed.free_symbols - set(self.symbols.values()))
        if unknown:
            raise ParameterError(
                field, f"{text!r} uses {', '.join(unknown)}, not symbols of the paper"
            )
        return parsed

    def evaluate(self, expression: Any) -> Any:
        """Return an expression [float] or a matrix [ndarray] at the preset's values."""
        value = expression.subs(dict(self.values))
        if getattr(value, "is_Matrix", False):
            return np.array(value.tolist(), dtype=float)
        return float(value)


def derive_in_paper_symbols(vehicle: Vehicle) -> Derivation:
    """Derive ``vehicle``'s matrices by Lagrange's method and rename them to the paper's symbols.

    Parameters
    ----------
    vehicle
        The ``palli2022-innova`` preset (a bounce-pitch vehicle).

    Returns
    -------
    Derivation
    """
    derivation = derive(vehicle)
    symbols = {name: sp.Symbol(name) for name in PAPER_SYMBOLS.values()}
    symbols.update({name: sp.Symbol(name) for name in VARIABLES.split()})
    by_name = {name: symbols[paper] for name, paper in PAPER_SYMBOLS.items()}
    rename = {p.symbol: by_name[p.name] for p in derivation.parameters}
    params = vehicle.parameters()
    return Derivation(
        matrices=MappingProxyType(
            {name: sp.Matrix(M.subs(rename)) for name, M in derivation.matrices.items()}
        ),
        symbols=MappingProxyType(symbols),
        values=MappingProxyType({by_name[name]: params[name] for name in PAPER_SYMBOLS}),
        text=", ".join(f"{p.symbol} = {by_name[p.name]}" for p in derivation.parameters),
    )


@dataclass(frozen=True, eq=False)
class Equations:
    """The derivation and the paper's Eq. 8 checked against it.

    Attributes
    ----------
    derivation
        The matrices by Lagrange's method.
    matrices
        ``{row id: MatrixCheck}`` for the table's rows that print a matrix, in order.
    """

    derivation: Derivation
    matrices: Mapping[str, MatrixCheck]


@dataclass(frozen=True)
class Verdict:
    """Whether a printed equation agrees, and ridelab's form as shown (None: the row's)."""

    agrees: bool
    ridelab_text: str | None = None


def _matrix_check(name: str, printed: Any, derived: Any) -> MatrixCheck:
    difference = sp.simplify(printed - derived)
    rows, columns = printed.shape
    wrong = [
        f"{name}[{i + 1},{j + 1}]: printed {printed[i, j]}, Lagrange {derived[i, j]}"
        for i in range(rows)
        for j in range(columns)
        if difference[i, j] != 0
    ]
    return MatrixCheck(
        name,
        sp.pretty(printed, use_unicode=True),
        sp.pretty(derived, use_unicode=True),
        not wrong,
        "; ".join(wrong) if wrong else "equal",
        str(printed.tolist()),
        str(derived.tolist()),
    )


def _matrix_name(row: PrintedRow) -> str:
    return str(row.compare).removeprefix("matrix.")


def _expression(row: PrintedRow, derivation: Derivation) -> Any:
    """Return the row's equation as the paper prints it, parsed."""
    text = row.expression if row.expression is not None else row.printed
    return derivation.parse(text, f"{row.id}.expression")


def check_equations(table: PaperTable, vehicle: Vehicle) -> Equations:
    """Derive ``vehicle``'s matrices and check the matrices the paper prints against them.

    Parameters
    ----------
    table
        The paper's table; its rows comparing with ``"matrix.<name>"`` print a matrix.
    vehicle
        The preset reproducing the paper's vehicle.

    Returns
    -------
    Equations
    """
    derivation = derive_in_paper_symbols(vehicle)
    matrices = {
        row.id: _matrix_check(
            _matrix_name(row),
            _expression(row, derivation),
            derivation.matrices[_matrix_name(row)],
        )
        for row in table.rows
        if row.kind == "expression" and str(row.compare).startswith("matrix.")
    }
    return Equations(derivation, MappingProxyType(matrices))


def _is_zero(difference: Any) -> bool:
    simplified = sp.simplify(difference)
    return (
        bool(simplified == sp.zeros(*simplified.shape)) if simplified.is_Matrix else simplified == 0
    )


def _hessian(row: PrintedRow, equations: Equations, variables: str) -> Any:
    symbols = equations.derivation.symbols
    return sp.hessian(
        _expression(row, equations.derivation), [symbols[v] for v in variables.split()]
    )


def _check_potential_energy(row: PrintedRow, equations: Equations) -> Verdict:
    """Compare the Hessian of Eq. 2's U in (x, theta) with Lagrange's K."""
    stiffness = _hessian(row, equations, "x theta")
    return Verdict(_is_zero(stiffness - equations.derivation.matrices["K"]))


def _check_dissipation(row: PrintedRow, equations: Equations) -> Verdict:
    """Compare the Hessian of Eq. 3's Q in the rates with Lagrange's C."""
    damping = _hessian(row, equations, "xdot thetadot")
    return Verdict(_is_zero(damping - equations.derivation.matrices["C"]))


def _bounce_row(row: PrintedRow, equations: Equations) -> dict[str, Any]:
    """Return the coefficients of Eq. 6 (left side minus right) as rows of C, K, Kr, Cr."""
    expression = _expression(row, equations.derivation)
    s = equations.derivation.symbols

    def coefficients(names: str, sign: int) -> Any:
        return sp.Matrix([[sign * sp.diff(expression, s[n]) for n in names.split()]])

    return {
        "C": coefficients("xdot thetadot", 1),
        "K": coefficients("x theta", 1),
        "Kr": coefficients("y1 y2", -1),
        "Cr": coefficients("y1dot y2dot", -1),
    }


def _check_bounce_row(row: PrintedRow, equations: Equations) -> Verdict:
    """Compare Eq. 6's coefficients with the first rows of Lagrange's C, K, Kr, Cr."""
    derived = equations.derivation.matrices
    printed = _bounce_row(row, equations)
    return Verdict(all(_is_zero(printed[n] - derived[n][0, :]) for n in printed))


def _check_pitch_stiffness(row: PrintedRow, equations: Equations) -> Verdict:
    """Compare Eq. 7's pitch-pitch stiffness with Lagrange's K[2,2]."""
    derived = equations.derivation.matrices["K"][1, 1]
    printed = _expression(row, equations.derivation)
    return Verdict(_is_zero(printed - derived), str(derived))


def _check_matrix(row: PrintedRow, equations: Equations) -> Verdict:
    """Compare a matrix of Eq. 8 with Lagrange's."""
    check = equations.matrices[row.id]
    return Verdict(check.agrees, check.derived_line)


def _ratio_quotient(row: PrintedRow, equations: Equations) -> Any:
    """Return the printed A/B over the one the first row of Lagrange's equations gives."""
    M, C, K = (equations.derivation.matrices[n] for n in ("M", "C", "K"))
    s = equations.derivation.symbols["s"]
    # the first row, (M11 s^2 + C11 s + K11) A + (C12 s + K12) B = 0, gives A/B
    derived = -(C[0, 1] * s + K[0, 1]) / (M[0, 0] * s**2 + C[0, 0] * s + K[0, 0])
    return sp.simplify(_expression(row, equations.derivation) / derived)


def _check_mode_ratio_formula(row: PrintedRow, equations: Equations) -> Verdict:
    """Compare Sec. 3.1's A/B formula with the one of Lagrange's first row."""
    return Verdict(_ratio_quotient(row, equations) == 1)


#: The checks of the rows of kind ``"expression"``, by their ``compare``.
EQUATION_CHECKS: dict[str, Callable[[PrintedRow, Equations], Verdict]] = {
    "potential_energy": _check_potential_energy,
    "dissipation": _check_dissipation,
    "bounce_row": _check_bounce_row,
    "pitch_stiffness": _check_pitch_stiffness,
    **{f"matrix.{name}": _check_matrix for name in ("M", "C", "K", "Kr", "Cr")},
    "mode_ratio_formula": _check_mode_ratio_formula,
}


def potential_energy_reason(row: PrintedRow, equations: Equations) -> str:
    """Show that Eq. 2's Hessian has the wrong bounce-pitch coupling: the sign of ``l2``."""
    stiffness = _hessian(row, equations, "x theta")
    return (
        f"its Hessian gives the bounce-pitch stiffness {stiffness[0, 1]}, where Eq. 6 and "
        f"Lagrange's method give {equations.derivation.matrices['K'][0, 1]}: the rear point "
        "moves x + l2 θ, so its deflection is y2 - x - l2 θ."
    )


def dissipation_reason(row: PrintedRow, equations: Equations) -> str:
    """Show that Eq. 3's Hessian has a stiffness for a damping."""
    damping = _hessian(row, equations, "xdot thetadot")
    return (
        f"its Hessian gives the bounce damping {damping[0, 0]} where Lagrange's method gives "
        f"{equations.derivation.matrices['C'][0, 0]}: the rear term carries the stiffness k2 "
        "for the damping c2 (and the sign of l2 as in Eq. 2)."
    )


def matrix_reason(row: PrintedRow, equations: Equations) -> str:
    """List the entries of a matrix of Eq. 8 that differ from Lagrange's."""
    return equations.matrices[row.id].difference


def stiffness_matrix_reason(row: PrintedRow, equations: Equations) -> str:
    """Show that Eq. 8's K is indefinite with Table 2: an eigenvalue is real and positive."""
    derivation = equations.derivation
    paper_K = derivation.evaluate(_expression(row, derivation))
    C = derivation.evaluate(derivation.matrices["C"])
    inverse_mass = np.linalg.inv(derivation.evaluate(derivation.matrices["M"]))
    state = np.block([[np.zeros((2, 2)), np.eye(2)], [-inverse_mass @ paper_K, -inverse_mass @ C]])
    growth = max(np.linalg.eigvals(state).real)
    return (
        f"{matrix_reason(row, equations)}. With Table 2 the printed K[2,2] = l1² k1 - l2² k2 = "
        f"{paper_K[1, 1]:.6g} N·m/rad < 0, so det K = {np.linalg.det(paper_K):.4g} < 0: "
        "the stiffness is indefinite and, for any m, J > 0, one eigenvalue is real and "
        f"positive (with the preset's m, J: {growth:.4g} 1/s), an unstable "
        "vehicle, not the stable eigenvalues the paper prints."
    )


def damping_matrix_reason(row: PrintedRow, equations: Equations) -> str:
    """Show that Eq. 8's C[2,2] is a difference where a dissipation function gives a sum."""
    derivation = equations.derivation
    printed = derivation.evaluate(_expression(row, derivation)[1, 1])
    derived = derivation.evaluate(derivation.matrices["C"][1, 1])
    return (
        f"{matrix_reason(row, equations)}. With Table 2 the printed C[2,2] is {printed:.6g} "
        f"N·m·s/rad where l1² c1 + l2² c2 = {derived:.6g}: a dissipation function "
        "is a sum of squares, so every diagonal term is a sum."
    )


def mode_ratio_formula_reason(row: PrintedRow, equations: Equations) -> str:
    """Show that Sec. 3.1's A/B misses the minus sign of the first row of Eq. 6."""
    return (
        "the first row of Eq. 6, (m s² + (c1 + c2) s + k1 + k2) A + ((c2 l2 - c1 l1) s + "
        "k2 l2 - k1 l1) B = 0, gives A/B with a minus sign: printed / derived = "
        f"{_ratio_quotient(row, equations)}."
    )


#: The reasons of the rows of kind ``"expression"``, by their ``reason``.
EQUATION_REASONS: dict[str, Callable[[PrintedRow, Equations], str]] = {
    "potential_energy": potential_energy_reason,
    "dissipation": dissipation_reason,
    "matrix": matrix_reason,
    "stiffness_matrix": stiffness_matrix_reason,
    "damping_matrix": damping_matrix_reason,
    "mode_ratio_formula": mode_ratio_formula_reason,
}
