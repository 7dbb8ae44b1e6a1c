"""Symbolic equations of motion of a model, from its parts by Lagrange's method.

:func:`derive` writes the kinetic energy ``T``, the potential energy ``U`` and
Rayleigh's dissipation function ``D`` of a :class:`~ridelab.models._structure.Structure`
(a template vehicle or a user-defined model) in SymPy, and applies
:func:`lagrange_equations`. The numeric path (:func:`ridelab.build_model`)
starts from the same parts but never differentiates anything; the two agree
to rounding, which the tests check on every template.

Symbols: each parameter has the symbol of its :class:`Quantity` (the
templates use ``m, J_y, J_x, k_f, c_f, k_tf, c_tf, m_uf, a, b, t_f, k_arf``
and their rear counterparts; user models ``m_<body>``, ``k_<connection>`` ...);
each coordinate is a function of time (``z``, ``theta``, ``phi``, ``z_uf`` ...;
``z_<body>``, ``theta_<body>``, ``phi_<body>`` in user models) and each road
input ``r_<corner>``.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp
from sympy.physics.mechanics import dynamicsymbols

from .._errors import ModelError
from ..models._structure import Connection, Quantity, Structure
from ..models._templates import template_structure
from ..models._vehicle import Vehicle
from ._lagrange import TIME, LagrangeEquations, lagrange_equations

__all__ = ["Derivation", "derive"]

_COORDINATE_SYMBOL = {"bounce": "z", "hop": "z", "vertical": "z", "pitch": "theta", "roll": "phi"}
#: Above this many coordinates the symbolic determinant and transfer functions get
#: too long to read (and slow); the numeric polynomial is given for every model.
SYMBOLIC_POLYNOMIAL_MAX_DOF = 4
SYMBOLIC_TRANSFER_MAX_DOF = 2


def _identifier(text: str) -> str:
    return re.sub(r"\W+", "_", text).strip("_")


@dataclass(frozen=True)
class Parameter:
    """A parameter's symbol and value."""

    name: str
    symbol: sp.Symbol
    value: float
    unit: str


@dataclass(frozen=True)
class _Skeleton:
    """What a derivation depends on: the structure without its values."""

    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    symbols: tuple[tuple[str, sp.Symbol, str], ...]  # (parameter name, symbol, unit)
    T: sp.Expr
    U: sp.Expr
    D: sp.Expr
    equations: LagrangeEquations


@dataclass(frozen=True)
class Derivation:
    """Energies, equations and matrices of a model, symbolic, with its parameter values.

    Attributes
    ----------
    name, template
        The model's name and template (``""`` for a user-defined model).
    coordinates, inputs
        Labels, in the order of the matrices' rows and columns.
    parameters
        Every parameter: its name (e.g. ``"front.spring_rate"``), symbol,
        value [SI] and unit.
    T, U, D
        Kinetic energy, potential energy (from the static equilibrium) and
        Rayleigh's dissipation function.
    equations
        The :class:`LagrangeEquations`: ``M, C, K, Kr, Cr`` and the equations.
    """

    name: str
    template: str
    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    parameters: tuple[Parameter, ...]
    T: sp.Expr
    U: sp.Expr
    D: sp.Expr
    equations: LagrangeEquations

    @property
    def matrices(self) -> dict[str, sp.ImmutableMatrix]:
        """``{"M": ..., "C": ..., "K": ..., "Kr": ..., "Cr": ...}``."""
        e = self.equations
        return {"M": e.M, "C": e.C, "K": e.K, "Kr": e.Kr, "Cr": e.Cr}

    @property
    def values(self) -> dict[sp.Symbol, float]:
        """Each parameter's symbol and value [SI]."""
        return {p.symbol: p.value for p in self.parameters}

    def to_dataframe(self) -> Any:
        """Return every matrix entry as a :class:`pandas.DataFrame`, a row per entry.

        Columns ``matrix`` (``M, C, K, Kr, Cr``), ``row`` (a coordinate), ``column`` (a
        coordinate or a road input), ``expression`` (SymPy's text) and ``value`` [SI].
        """
        import pandas as pd  # heavy: only when a table is asked for

        numeric = self.numeric()
        rows = []
        for name, matrix in self.matrices.items():
            columns = self.inputs if name in ("Kr", "Cr") else self.coordinates
            for i, row in enumerate(self.coordinates):
                for j, column in enumerate(columns):
                    rows.append((name, row, column, str(matrix[i, j]), numeric[name][i, j]))
        return pd.DataFrame(rows, columns=["matrix", "row", "column", "expression", "value"])

    def numeric(self) -> dict[str, np.ndarray]:
        """Return the matrices with the parameter values substituted.

        Returns
        -------
        dict
            ``M, C, K`` of shape ``(n, n)`` and ``Kr, Cr`` of shape ``(n, m)``, floats.
        """
        functions = _lambdified(self.equations, tuple(p.symbol for p in self.parameters))
        args = [p.value for p in self.parameters]
        n, m = len(self.coordinates), len(self.inputs)
        shapes = {"M": (n, n), "C": (n, n), "K": (n, n), "Kr": (n, m), "Cr": (n, m)}
        return {
            key: np.array(f(*args), dtype=float).reshape(shapes[key])
            for key, f in functions.items()
        }

    def characteristic_polynomial(self, *, symbolic: bool | None = None) -> sp.Poly:
        """Return ``det(M s^2 + C s + K)`` as a polynomial in ``s``.

        Parameters
        ----------
        symbolic
            Keep the parameters as symbols (default: for up to
            ``SYMBOLIC_POLYNOMIAL_MAX_DOF`` coordinates), or substitute their values.

        Returns
        -------
        sympy.Poly
            Of degree ``2 n``; its roots are the eigenvalues of the model.
        """
        s = sp.Symbol("s")
        if symbolic is None:
            symbolic = len(self.coordinates) <= SYMBOLIC_POLYNOMIAL_MAX_DOF
        e = self.equations
        if symbolic:
            P = e.M * s**2 + e.C * s + e.K
            return sp.Poly(sp.expand(P.det(method="berkowitz")), s)
        return sp.Poly(list(_numeric_polynomial(self.numeric())), s)

    def roots(self) -> np.ndarray:
        """Return the roots of the characteristic polynomial [rad/s], numerically.

        Returns
        -------
        ndarray
            ``(2 n,)`` complex, sorted by magnitude then imaginary part.
        """
        numeric = self.numeric()
        roots = np.roots(_numeric_polynomial(numeric))
        roots = _polished(roots, numeric)
        return roots[np.lexsort((roots.imag, np.abs(roots)))]

    def transfer_functions(self) -> sp.ImmutableMatrix:
        """Return ``H(s) = (M s^2 + C s + K)^-1 (Kr + Cr s)``, coordinates by inputs.

        Returns
        -------
        sympy.ImmutableMatrix
            ``(n, m)`` rational functions of ``s``, numerator and denominator
            collected in powers of ``s``.

        Raises
        ------
        ModelError
            For more than ``SYMBOLIC_TRANSFER_MAX_DOF`` coordinates (the
            expressions would fill pages; use :func:`ridelab.transfer_functions`).
        """
        n = len(self.coordinates)
        if n > SYMBOLIC_TRANSFER_MAX_DOF:
            raise ModelError(
                f"symbolic transfer functions are given for up to {SYMBOLIC_TRANSFER_MAX_DOF} "
                f"coordinates, this model has {n}; use the numeric transfer functions"
            )
        s = sp.Symbol("s")
        e = self.equations
        P = e.M * s**2 + e.C * s + e.K
        det = sp.collect(sp.expand(P.det(method="berkowitz")), s, sp.factor)
        numerators = P.adjugate() * (e.Kr + e.Cr * s)
        return sp.ImmutableMatrix(
            n,
            len(self.inputs),
            lambda i, j: sp.collect(sp.expand(numerators[i, j]), s, sp.factor) / det,
        )

    def to_dict(self) -> dict[str, Any]:
        """Return the derivation as JSON-ready data; expressions are SymPy strings."""
        e = self.equations
        return {
            "model": self.name,
            "template": self.template,
            "coordinates": list(self.coordinates),
            "coordinate_symbols": [str(f.func) for f in e.coordinates],
            "inputs": list(self.inputs),
            "input_symbols": [str(f.func) for f in e.inputs],
            "parameters": {
                p.name: {"symbol": str(p.symbol), "value": p.value, "unit": p.unit}
                for p in self.parameters
            },
            "T": str(self.T),
            "U": str(self.U),
            "D": str(self.D),
            "matrices": {
                key: [[str(x) for x in matrix.row(i)] for i in range(matrix.rows)]
                for key, matrix in self.matrices.items()
            },
        }


@functools.cache
def _lambdified(equations: LagrangeEquations, symbols: tuple[sp.Symbol, ...]) -> dict[str, Any]:
    matrices = {
        "M": equations.M,
        "C": equations.C,
        "K": equations.K,
        "Kr": equations.Kr,
        "Cr": equations.Cr,
    }
    return {key: sp.lambdify(symbols, matrix, modules="numpy") for key, matrix in matrices.items()}


def _numeric_polynomial(matrices: dict[str, np.ndarray]) -> np.ndarray:
    """Coefficients of ``det(M s^2 + C s + K)``, highest power first, by interpolation.

    The determinant is a polynomial of degree ``2 n``: sampled at ``2 n + 1``
    points on a circle of radius ``R`` its coefficients are a discrete Fourier
    transform away. ``R`` is the geometric mean of the roots' magnitudes, so
    that every coefficient is sampled on its own scale.
    """
    M, C, K = matrices["M"], matrices["C"], matrices["K"]
    n = M.shape[0]
    count = 2 * n + 1
    det_m, det_k = abs(np.linalg.det(M)), abs(np.linalg.det(K))
    radius = (det_k / det_m) ** (1.0 / (2 * n)) if det_k > 0 else 1.0
    s = radius * np.exp(2j * np.pi * np.arange(count) / count)
    samples = np.array([np.linalg.det(M * si**2 + C * si + K) for si in s])
    coefficients = np.fft.fft(samples) / count / radius ** np.arange(count)
    return coefficients.real[: 2 * n + 1][::-1]


def _polished(roots: np.ndarray, matrices: dict[str, np.ndarray]) -> np.ndarray:
    """Refine roots of ``det P(s)``, ``P = M s^2 + C s + K``, by Newton's method on ``det P``.

    Jacobi's formula gives ``(det P)' / det P = tr(P^-1 P')``, so a step is
    ``s -= 1 / tr(P(s)^-1 (2 M s + C))``: it works on the determinant itself, not
    on the rounded coefficients, and recovers the digits ``numpy.roots`` loses
    on clustered roots (the left and right wheels of a symmetric car).
    """
    M, C, K = matrices["M"], matrices["C"], matrices["K"]
    refined = roots.astype(complex)
    for i, s in enumerate(refined):
        for _ in range(8):
            P = M * s**2 + C * s + K
            try:
                trace = np.trace(np.linalg.solve(P, 2.0 * M * s + C))
            except np.linalg.LinAlgError:  # s is a root to working precision
                break
            if trace == 0:
                break
            step = 1.0 / trace
            s = s - step
            if abs(step) <= 1e-15 * abs(s):
                break
        others = np.delete(roots, i)
        spacing = np.min(np.abs(others - roots[i])) if others.size else np.inf
        # a step towards a neighbour's root is a cluster Newton cannot separate
        refined[i] = s if abs(s - roots[i]) < spacing / 2 else roots[i]
    return refined


def _symbol(quantity: Quantity | None) -> sp.Expr:
    if quantity is None:
        return sp.Integer(0)
    return sp.nsimplify(quantity.factor) * sp.Symbol(quantity.symbol, real=True)


@functools.cache
def _derive_skeleton(structure: Structure) -> _Skeleton:
    coordinates = structure.coordinates
    q = {}
    for body in structure.bodies:
        for c in body.coordinates:
            label = f"{body.name}.{c}"
            default = _COORDINATE_SYMBOL[c]
            if body.name != "body":  # the main body's coordinates are plain z, theta, phi
                default += f"_{_identifier(body.name)}"
            name = structure.coordinate_symbols.get(label, default)
            q[label] = dynamicsymbols(name, real=True)
    r = {
        i.name: dynamicsymbols(
            structure.input_symbols.get(i.name, f"r_{_identifier(i.name.removesuffix('.road'))}"),
            real=True,
        )
        for i in structure.inputs
    }
    clash = _first_clash(list(q.values()) + list(r.values()))
    if clash:
        raise ModelError(f"two coordinates or inputs share the symbol {clash}")
    seen: dict[str, str] = {}
    for quantity in structure.quantities():
        if seen.setdefault(quantity.symbol, quantity.name) != quantity.name:
            raise ModelError(
                f"{quantity.name} and {seen[quantity.symbol]} share the symbol {quantity.symbol}"
            )
    t = TIME

    def height(reference: str) -> sp.Expr:
        if reference in r:
            return r[reference]
        body, point = structure.point(reference)
        z = sp.Integer(0)
        if body.vertical is not None:
            z += q[f"{body.name}.{body.vertical}"]
        if "pitch" in body.coordinates:
            z -= _symbol(point.x) * q[f"{body.name}.pitch"]
        if "roll" in body.coordinates:
            z += _symbol(point.y) * q[f"{body.name}.roll"]
        return z

    T = sp.Integer(0)
    for body in structure.bodies:
        for coordinate, inertia in (
            (body.vertical, body.mass),
            ("pitch", body.pitch_inertia),
            ("roll", body.roll_inertia),
        ):
            if coordinate in body.coordinates and inertia is not None:
                T += _symbol(inertia) * q[f"{body.name}.{coordinate}"].diff(t) ** 2 / 2
    deflections: dict[str, sp.Expr] = {}
    U, D = sp.Integer(0), sp.Integer(0)
    for c in structure.connections:
        if isinstance(c, Connection):
            delta = height(c.lower) - height(c.upper)
            deflections[c.name] = delta
            damping = c.damping
        else:
            left, right = (structure.connection(name) for name in (c.left, c.right))
            track = _symbol(structure.point(left.upper)[1].y) - _symbol(
                structure.point(right.upper)[1].y
            )
            delta = (deflections[c.right] - deflections[c.left]) / track
            damping = None
        if c.stiffness is not None:
            U += _symbol(c.stiffness) * delta**2 / 2
        if damping is not None:
            D += _symbol(damping) * delta.diff(t) ** 2 / 2
    equations = lagrange_equations(
        T, U, D, [q[c] for c in coordinates], [r[i.name] for i in structure.inputs]
    )
    symbols = tuple(
        (quantity.name, sp.Symbol(quantity.symbol, real=True), quantity.unit)
        for quantity in structure.quantities()
    )
    return _Skeleton(coordinates, tuple(r), symbols, T, U, D, equations)


def _first_clash(functions: list[Any]) -> str:
    names = [str(f.func) for f in functions]
    for name in names:
        if names.count(name) > 1:
            return name
    return ""


def derive(model: Any) -> Derivation:
    """Derive a model's equations of motion symbolically, by Lagrange's method.

    Parameters
    ----------
    model
        A :class:`~ridelab.Vehicle` (a template) or a
        :class:`~ridelab.models._structure.Structure` (a user-defined model, see
        :func:`ridelab.load_structure`).

    Returns
    -------
    Derivation
        ``T``, ``U``, ``D``, the equations and ``M, C, K, Kr, Cr``, with the
        parameter values. Derivations are cached by the model's structure:
        variants that differ only in their values are derived once.

    Examples
    --------
    The bounce-pitch car of Palli et al. (2022), whose Eq. 8 this is (with
    ``l1 = a``, ``l2 = b`` and the pitch-pitch terms corrected):

    >>> from ridelab import load_vehicle
    >>> d = derive(load_vehicle("palli2022-innova"))
    >>> d.equations.K[0, :]
    Matrix([[k_f + k_r, -a*k_f + b*k_r]])
    >>> d.equations.K[1, 1]
    a**2*k_f + b**2*k_r
    """
    if isinstance(model, Vehicle):
        structure = template_structure(model)
    elif isinstance(model, Structure):
        structure = model
    else:
        raise ModelError(f"cannot derive {type(model).__name__}: expected a Vehicle or a Structure")
    skeleton = _derive_skeleton(structure.skeleton())
    values = structure.parameters()
    parameters = tuple(
        Parameter(name, symbol, values[name], unit) for name, symbol, unit in skeleton.symbols
    )
    return Derivation(
        name=structure.name,
        template=structure.template,
        coordinates=skeleton.coordinates,
        inputs=skeleton.inputs,
        parameters=parameters,
        T=skeleton.T,
        U=skeleton.U,
        D=skeleton.D,
        equations=skeleton.equations,
    )
