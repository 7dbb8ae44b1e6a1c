"""Lagrange's equations with Rayleigh dissipation, symbolically.

For coordinates ``q(t)`` and road inputs ``r(t)``, with kinetic energy ``T``,
potential energy ``U`` and Rayleigh's dissipation function ``D``,

    d/dt (dL/dq_i') - dL/dq_i + dD/dq_i' = 0,    L = T - U,

which for quadratic energies is the linear form ``M q'' + C q' + K q = Kr r + Cr r'``.
SymPy's ``LagrangesMethod`` has no dissipation argument; this is the method
with ``D`` in it, as a pure function.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.physics.mechanics import dynamicsymbols

from .._errors import ModelError

__all__ = ["TIME", "LagrangeEquations", "lagrange_equations"]

#: The time symbol ``t`` of every derivation (that of ``dynamicsymbols``).
TIME = dynamicsymbols._t


@dataclass(frozen=True)
class LagrangeEquations:
    """Equations of motion in the linear form, symbolic.

    Attributes
    ----------
    coordinates, inputs
        The functions of time ``q_i(t)`` and ``r_j(t)``, in the order of the
        matrices' rows and columns.
    equations
        Lagrange's equation of each coordinate, ``lhs = rhs`` with the
        coordinate terms on the left and the road terms on the right.
    M, C, K
        ``(n, n)`` mass, damping and stiffness matrices.
    Kr, Cr
        ``(n, m)`` road stiffness and damping matrices.
    static
        ``(n, 1)`` constant generalised forces (gravity, preloads), zero for
        energies measured from the static equilibrium.
    """

    coordinates: tuple[sp.Function, ...]
    inputs: tuple[sp.Function, ...]
    equations: tuple[sp.Eq, ...]
    M: sp.ImmutableMatrix
    C: sp.ImmutableMatrix
    K: sp.ImmutableMatrix
    Kr: sp.ImmutableMatrix
    Cr: sp.ImmutableMatrix
    static: sp.ImmutableMatrix

    def to_dataframe(self) -> Any:
        """Return every matrix entry as a :class:`pandas.DataFrame`, a row per entry.

        Columns ``matrix`` (``M, C, K, Kr, Cr, static``), ``row`` and ``column`` (the
        coordinates' and inputs' names) and ``expression`` (SymPy's text).
        """
        import pandas as pd  # heavy: only when a table is asked for

        rows = [str(q.func) for q in self.coordinates]
        columns = {"Kr": [str(r.func) for r in self.inputs], "static": [""]}
        entries = []
        for name in ("M", "C", "K", "Kr", "Cr", "static"):
            matrix = getattr(self, name)
            names = columns.get(name, columns["Kr"] if name == "Cr" else rows)
            for i, row in enumerate(rows):
                for j, column in enumerate(names):
                    entries.append((name, row, column, str(matrix[i, j])))
        return pd.DataFrame(entries, columns=["matrix", "row", "column", "expression"])


def lagrange_equations(
    T: sp.Expr,
    U: sp.Expr,
    D: sp.Expr,
    coordinates: Sequence[sp.Function],
    inputs: Sequence[sp.Function] = (),
    time: sp.Symbol = TIME,
) -> LagrangeEquations:
    """Apply Lagrange's equations with Rayleigh dissipation and return the linear form.

    Parameters
    ----------
    T, U, D
        Kinetic energy, potential energy and Rayleigh dissipation function,
        SymPy expressions in the coordinates, the inputs and their first time
        derivatives.
    coordinates
        Generalised coordinates, functions of ``time`` (e.g. from
        ``sympy.physics.mechanics.dynamicsymbols``).
    inputs
        Prescribed inputs (road elevations), functions of ``time``.
    time
        The time symbol.

    Returns
    -------
    LagrangeEquations
        ``M q'' + C q' + K q = Kr r + Cr r' + static``.

    Raises
    ------
    ModelError
        If the equations are not linear in ``q, q', q'', r, r'`` (energies that
        are not quadratic forms), or an energy depends on something else of
        time.

    Examples
    --------
    A mass on a spring and damper whose base follows the road ``r``:

    >>> import sympy as sp
    >>> from sympy.physics.mechanics import dynamicsymbols
    >>> m, k, c = sp.symbols("m k c", positive=True)
    >>> x, r = dynamicsymbols("x r")
    >>> t = TIME
    >>> T = m * x.diff(t) ** 2 / 2
    >>> U = k * (r - x) ** 2 / 2
    >>> D = c * (r.diff(t) - x.diff(t)) ** 2 / 2
    >>> eq = lagrange_equations(T, U, D, [x], [r])
    >>> eq.M, eq.C, eq.K, eq.Kr, eq.Cr
    (Matrix([[m]]), Matrix([[c]]), Matrix([[k]]), Matrix([[k]]), Matrix([[c]]))
    """
    q = [sp.sympify(f) for f in coordinates]
    r = [sp.sympify(f) for f in inputs]
    n, m = len(q), len(r)
    if n == 0:
        raise ModelError("Lagrange's equations need at least one coordinate")
    stand_in = _stand_ins(q, r)
    residual = _residual(T - U, D, q, _replacements(q, r, stand_in, time), time)
    variables = [*stand_in["a"], *stand_in["v"], *stand_in["q"], *stand_in["w"], *stand_in["r"]]
    blocks = _linear_blocks(residual, stand_in, variables, time)
    static = -residual.subs(dict.fromkeys(variables, 0))
    M, C, K = blocks["a"], blocks["v"], blocks["q"]
    Kr, Cr = -blocks["r"], -blocks["w"]
    if m == 0:
        Kr = Cr = sp.zeros(n, 0)
    return LagrangeEquations(
        coordinates=tuple(q),
        inputs=tuple(r),
        equations=_equations(q, r, (M, C, K, Kr, Cr), static, time),
        M=sp.ImmutableMatrix(M),
        C=sp.ImmutableMatrix(C),
        K=sp.ImmutableMatrix(K),
        Kr=sp.ImmutableMatrix(Kr),
        Cr=sp.ImmutableMatrix(Cr),
        static=sp.ImmutableMatrix(static),
    )


def _stand_ins(q: list[sp.Expr], r: list[sp.Expr]) -> dict[str, tuple[sp.Symbol, ...]]:
    """Return plain symbols that stand for q, q', q'' (q, v, a) and r, r', r'' (r, w, x).

    They replace the functions of time while the linear form is read off.
    """
    return {
        name: sp.symbols(f"_{name}0:{len(funcs)}", real=True)
        for name, funcs in (("q", q), ("v", q), ("a", q), ("r", r), ("w", r), ("x", r))
    }


def _replacements(
    q: list[sp.Expr], r: list[sp.Expr], stand_in: dict[str, tuple[sp.Symbol, ...]], time: sp.Symbol
) -> dict[sp.Expr, sp.Symbol]:
    """Map each coordinate and input, and their first two derivatives, to its stand-in."""
    replacements = {}
    for f, a, v, s in zip(q, stand_in["a"], stand_in["v"], stand_in["q"], strict=True):
        replacements[f.diff(time, 2)] = a
        replacements[f.diff(time)] = v
        replacements[f] = s
    for f, x, w, s in zip(r, stand_in["x"], stand_in["w"], stand_in["r"], strict=True):
        replacements[f.diff(time, 2)] = x
        replacements[f.diff(time)] = w
        replacements[f] = s
    return replacements


def _residual(
    L: sp.Expr, D: sp.Expr, q: list[sp.Expr], replacements: dict, time: sp.Symbol
) -> sp.Matrix:
    """Return ``d/dt (dL/dq') - dL/dq + dD/dq'`` of each coordinate, in the stand-ins."""
    residuals = []
    for f in q:
        rate = f.diff(time)
        lhs = sp.diff(L, rate).diff(time) - sp.diff(L, f) + sp.diff(D, rate)
        residuals.append(sp.expand(_replace(lhs, replacements)))
    return sp.Matrix(residuals)


def _linear_blocks(
    residual: sp.Matrix,
    stand_in: dict[str, tuple[sp.Symbol, ...]],
    variables: list[sp.Symbol],
    time: sp.Symbol,
) -> dict[str, sp.Matrix]:
    """Return the Jacobian of the residual in each group of stand-ins, checked to be constant.

    Raises
    ------
    ModelError
        If the residual holds another function of time, needs ``r''``, is not linear, or
        its mass, damping or stiffness block depends on time.
    """
    strangers = residual.atoms(AppliedUndef)
    if strangers:
        raise ModelError(
            f"the energies depend on {', '.join(sorted(map(str, strangers)))}, "
            "which is neither a coordinate nor an input"
        )
    for leftover in residual.free_symbols - set(variables):
        if leftover in stand_in["x"]:
            raise ModelError("an energy depends on a road input's rate in a way that needs r''")
    blocks = {}
    for name in ("a", "v", "q", "w", "r"):
        block = residual.jacobian(sp.Matrix(stand_in[name])) if stand_in[name] else None
        blocks[name] = block if block is not None else sp.zeros(residual.rows, 0)
        if blocks[name].free_symbols & set(variables):
            raise ModelError(
                "the equations of motion are not linear in the coordinates and inputs: "
                "the energies must be quadratic forms (linearise about the equilibrium first)"
            )
    if any(blocks[name].free_symbols & {time} for name in ("a", "q", "v")):
        raise ModelError("the energies depend on time other than through the coordinates")
    return blocks


def _equations(
    q: list[sp.Expr],
    r: list[sp.Expr],
    matrices: tuple[sp.Matrix, ...],
    static: sp.Matrix,
    time: sp.Symbol,
) -> tuple[sp.Eq, ...]:
    """Return ``M q'' + C q' + K q = Kr r + Cr r' + static``, row by row, unevaluated."""
    M, C, K, Kr, Cr = matrices
    qq, vv, aa = (
        sp.Matrix(q),
        sp.Matrix([f.diff(time) for f in q]),
        sp.Matrix([f.diff(time, 2) for f in q]),
    )
    rr, ww = sp.Matrix(r), sp.Matrix([f.diff(time) for f in r])
    lhs = M * aa + C * vv + K * qq
    rhs = (Kr * rr + Cr * ww if r else sp.zeros(len(q), 1)) + static
    return tuple(sp.Eq(lhs[i], rhs[i], evaluate=False) for i in range(len(q)))


def _replace(expression: sp.Expr, replacements: dict) -> sp.Expr:
    """Substitute second derivatives, then first derivatives, then the functions."""
    ordered = sorted(replacements.items(), key=lambda item: -_order(item[0]))
    for old, new in ordered:
        expression = expression.subs(old, new)
    return expression


def _order(expression: sp.Expr) -> int:
    return (
        int(sum(count for _, count in expression.variable_count))
        if isinstance(expression, sp.Derivative)
        else 0
    )
