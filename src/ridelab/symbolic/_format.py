"""A derivation as plain text or LaTeX: energies, equations, matrices, polynomial."""

from __future__ import annotations

import numpy as np
import sympy as sp
from sympy.physics.vector.printing import vlatex, vsprint

from ._derive import SYMBOLIC_POLYNOMIAL_MAX_DOF, SYMBOLIC_TRANSFER_MAX_DOF, Derivation

__all__ = ["to_latex", "to_text"]


def _lhs_rhs(derivation: Derivation, i: int) -> tuple[sp.Expr, sp.Expr]:
    equation = derivation.equations.equations[i]
    return equation.lhs, equation.rhs


def _polynomial(derivation: Derivation) -> tuple[sp.Poly, bool]:
    symbolic = len(derivation.coordinates) <= SYMBOLIC_POLYNOMIAL_MAX_DOF
    return derivation.characteristic_polynomial(symbolic=symbolic), symbolic


def _collected(poly: sp.Poly) -> sp.Expr:
    """Return the polynomial as a sum of powers of ``s`` with factored coefficients."""
    s = poly.gens[0]
    return sp.Add(*[sp.factor(c) * s**k for (k,), c in poly.terms()])


def _roots_text(derivation: Derivation) -> list[str]:
    lines = []
    for root in derivation.roots():
        if root.imag < 0:
            continue
        if abs(root.imag) > 0:
            wn = abs(root)
            lines.append(
                f"  {root.real:.6g} ± {root.imag:.6g}j rad/s   "
                f"(wn = {wn:.6g} rad/s = {wn / (2 * np.pi):.6g} Hz, zeta = {-root.real / wn:.4g})"
            )
        else:
            lines.append(f"  {root.real:.6g} rad/s (real)")
    return lines


def _symbols_text(derivation: Derivation) -> list[str]:
    e = derivation.equations
    lines = [
        "coordinates: "
        + ", ".join(
            f"{vsprint(f)} = {label}"
            for f, label in zip(e.coordinates, derivation.coordinates, strict=True)
        )
    ]
    if e.inputs:
        lines.append(
            "road inputs: "
            + ", ".join(
                f"{vsprint(f)} = {label}"
                for f, label in zip(e.inputs, derivation.inputs, strict=True)
            )
        )
    lines.append("parameters:")
    lines += [f"  {p.symbol} = {p.name} = {p.value:.6g} {p.unit}" for p in derivation.parameters]
    return lines


def to_text(derivation: Derivation, *, matrices: bool = False, polynomial: bool = False) -> str:
    """Return the derivation as plain text (``z'`` for a rate, ``z''`` for an acceleration).

    Parameters
    ----------
    derivation
        From :func:`ridelab.symbolic.derive`.
    matrices
        Also print ``M, C, K, Kr, Cr``.
    polynomial
        Also print ``det(M s^2 + C s + K)``, its roots with the parameter values,
        and (for up to two coordinates) the transfer functions.

    Returns
    -------
    str
    """
    title = derivation.name or derivation.template or "model"
    kind = f" ({derivation.template})" if derivation.template else " (user-defined)"
    lines = [f"{title}{kind}: Lagrange's equations with Rayleigh dissipation", ""]
    lines += _symbols_text(derivation)
    lines += [
        "",
        f"kinetic energy        T = {vsprint(derivation.T)}",
        f"potential energy      U = {vsprint(derivation.U)}",
        f"dissipation function  D = {vsprint(derivation.D)}",
        "",
        "d/dt(dL/dq') - dL/dq + dD/dq' = 0 with L = T - U gives:",
    ]
    for i in range(len(derivation.coordinates)):
        lhs, rhs = _lhs_rhs(derivation, i)
        lines.append(f"  ({i + 1}) {vsprint(lhs)} = {vsprint(rhs)}")
    if matrices:
        lines += ["", "M q'' + C q' + K q = Kr r + Cr r' with"]
        for key, matrix in derivation.matrices.items():
            lines += ["", f"{key} =", sp.pretty(matrix, use_unicode=False)]
    if polynomial:
        poly, symbolic = _polynomial(derivation)
        what = "" if symbolic else " (with the parameter values)"
        lines += [
            "",
            f"characteristic polynomial det(M s^2 + C s + K){what}:",
            f"  {sp.sstr(_collected(poly))}",
            "roots (eigenvalues) with the parameter values:",
            *_roots_text(derivation),
        ]
        if len(derivation.coordinates) <= SYMBOLIC_TRANSFER_MAX_DOF and derivation.inputs:
            H = derivation.transfer_functions()
            lines += ["", "transfer functions (coordinate / road input):"]
            for i, q in enumerate(derivation.coordinates):
                for j, r in enumerate(derivation.inputs):
                    lines.append(f"  {q} / {r} = {sp.sstr(H[i, j])}")
    return "\n".join(lines) + "\n"


def to_latex(derivation: Derivation, *, matrices: bool = False, polynomial: bool = False) -> str:
    """Return the derivation as LaTeX ``align*`` blocks (amsmath), for a report.

    Parameters
    ----------
    derivation
        From :func:`ridelab.symbolic.derive`.
    matrices, polynomial
        As for :func:`to_text`.

    Returns
    -------
    str
    """
    blocks = [
        "% "
        + (derivation.name or derivation.template or "model")
        + ": Lagrange's equations with Rayleigh dissipation",
        "\\begin{align*}",
        f"T &= {vlatex(derivation.T)} \\\\",
        f"U &= {vlatex(derivation.U)} \\\\",
        f"D &= {vlatex(derivation.D)}",
        "\\end{align*}",
        "\\begin{align}",
    ]
    n = len(derivation.coordinates)
    for i in range(n):
        lhs, rhs = _lhs_rhs(derivation, i)
        end = " \\\\" if i < n - 1 else ""
        blocks.append(f"{vlatex(lhs)} &= {vlatex(rhs)}{end}")
    blocks.append("\\end{align}")
    if matrices:
        blocks.append("\\begin{align*}")
        items = list(derivation.matrices.items())
        for k, (key, matrix) in enumerate(items):
            end = " \\\\" if k < len(items) - 1 else ""
            name = {"Kr": "K_r", "Cr": "C_r"}.get(key, key)
            blocks.append(f"{name} &= {sp.latex(matrix)}{end}")
        blocks.append("\\end{align*}")
    if polynomial:
        poly, _ = _polynomial(derivation)
        blocks += [
            "\\begin{equation*}",
            f"\\det(M s^2 + C s + K) = {sp.latex(_collected(poly))}",
            "\\end{equation*}",
        ]
        if n <= SYMBOLIC_TRANSFER_MAX_DOF and derivation.inputs:
            H = derivation.transfer_functions()
            blocks.append("\\begin{align*}")
            pairs = [(i, j) for i in range(n) for j in range(len(derivation.inputs))]
            for k, (i, j) in enumerate(pairs):
                q = vlatex(derivation.equations.coordinates[i]).replace("(t)", "")
                r = vlatex(derivation.equations.inputs[j]).replace("(t)", "")
                end = " \\\\" if k < len(pairs) - 1 else ""
                blocks.append(f"\\frac{{{q}}}{{{r}}}(s) &= {sp.latex(H[i, j])}{end}")
            blocks.append("\\end{align*}")
    return "\n".join(blocks) + "\n"
