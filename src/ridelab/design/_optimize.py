"""Optimisation over a sweep spec's parameters: ``scipy.optimize.minimize`` with constraints.

The variables are the spec's parameters, each mapped onto ``[0, 1]`` over its range (on
its scale: linear, or logarithmic), which are the bounds; the objective is
``[optimize] objective`` (a result column, or a pattern standing for the worst of the
matching columns) and the constraints are the spec's ``[[constraints]]``: one
``(max - y) / |max| >= 0`` or ``(y - min) / |min| >= 0`` for each column ``y`` a
constraint matches, of order one whatever the metric's size. Every evaluation is one
batch through the sweep's evaluator (:func:`ridelab.design._sweep.evaluate_designs`): the
point and its forward-difference neighbours together, so a gradient costs about one
evaluation.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._errors import ParameterError
from ._spec import SweepSpec, matching, metric_columns
from ._sweep import evaluate_designs

__all__ = ["OptimizationResult", "optimize"]

FloatArray = NDArray[np.float64]

#: Forward-difference step on the unit scale of each parameter [-].
STEP = 1e-5


@dataclass(frozen=True)
class OptimizationResult:
    """The outcome of :func:`optimize`.

    Attributes
    ----------
    parameters
        The best design's parameters [SI] by name.
    objective
        Its objective value, and ``objective_name`` the objective's column or pattern.
    constraints
        Each constrained column with its bound (``"C/80kmh/travel_ratio.front <= 0.33"``),
        and the column's value.
    feasible
        True when the design meets every constraint (to 1e-9 of each bound).
    success, message, iterations, evaluations
        From SciPy; ``evaluations`` counts batches (each the point and its neighbours).
    method
        The SciPy method.
    """

    parameters: dict[str, float]
    objective: float
    objective_name: str
    constraints: dict[str, float]
    feasible: bool
    success: bool
    message: str
    iterations: int
    evaluations: int
    method: str

    def to_dataframe(self) -> Any:
        """Return the optimum as a one-row :class:`pandas.DataFrame`.

        A column per parameter, ``objective`` (named in ``objective_name``), a column per
        constraint, and ``feasible``, ``success``, ``iterations``, ``evaluations``.
        """
        import pandas as pd  # heavy: only when a table is asked for

        row: dict[str, Any] = dict(self.parameters)
        row["objective"] = self.objective
        row["objective_name"] = self.objective_name
        row |= {f"constraint.{k}": v for k, v in self.constraints.items()}
        row |= {
            "feasible": self.feasible,
            "success": self.success,
            "iterations": self.iterations,
            "evaluations": self.evaluations,
        }
        return pd.DataFrame([row])

    def to_dict(self) -> dict[str, Any]:
        """Return the ``ridelab optimize --json`` contract."""
        return {
            "parameters": dict(self.parameters),
            "objective": {"name": self.objective_name, "value": self.objective},
            "constraints": dict(self.constraints),
            "feasible": self.feasible,
            "success": self.success,
            "message": self.message,
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "method": self.method,
        }


class _Problem:
    """Objective, constraints and their gradients on the unit cube, evaluated in batches.

    A pattern stands for the worst of several columns, a maximum that is not smooth where
    two columns cross. So each matched constraint column is a constraint of its own, and
    an objective over several columns ``f_i`` becomes the smooth epigraph problem: minimise
    ``t`` subject to ``t - f_i >= 0``, with ``t`` an extra variable.
    """

    def __init__(self, spec: SweepSpec, objective: str, names: list[str]) -> None:
        self.spec = spec
        self.objective_name = objective
        self.ranges = spec.parameters
        self.evaluations = 0
        self.objectives = fnmatch.filter(names, objective)
        if not self.objectives:
            matching(names, objective)  # raises, naming the closest columns
        self.bounds: list[tuple[str, float, float]] = []  # column, bound, sign
        for c in spec.constraints:
            columns = fnmatch.filter(names, c.metric)
            if not columns:
                matching(names, c.metric)
            for column in columns:
                if c.max is not None:
                    self.bounds.append((column, c.max, -1.0))
                if c.min is not None:
                    self.bounds.append((column, c.min, 1.0))
        self._cache: dict[tuple[float, ...], tuple[FloatArray, FloatArray, FloatArray]] = {}

    @property
    def epigraph(self) -> bool:
        """True when the objective is the worst of several columns (module notes)."""
        return len(self.objectives) > 1

    def to_si(self, u: FloatArray) -> FloatArray:
        return np.array([r.from_unit(float(x)) for r, x in zip(self.ranges, u, strict=True)])

    def evaluate(self, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return the objective columns, the constraints and their gradients at ``u``.

        The objective columns ``f`` ``(k,)``, the constraints ``g >= 0`` ``(c,)`` scaled by
        their bounds, and the gradient of ``[f, g]``, ``(k + c, P)``.
        """
        import pandas as pd  # heavy: only when the optimiser evaluates

        u = np.clip(np.asarray(u, dtype=float)[: len(self.ranges)], 0.0, 1.0)
        key = tuple(u.tolist())
        if key in self._cache:
            return self._cache[key]
        P = u.size
        steps = np.where(u + STEP <= 1.0, STEP, -STEP)
        points = np.repeat(u[None], P + 1, axis=0)
        points[1:] += np.diag(steps)
        frame = pd.DataFrame(evaluate_designs(self.spec, np.stack([self.to_si(p) for p in points])))
        rows = [frame[c].to_numpy(dtype=float) for c in self.objectives]
        for column, bound, sign in self.bounds:
            rows.append(sign * (frame[column].to_numpy(dtype=float) - bound) / abs(bound or 1.0))
        values = np.stack(rows, axis=1)  # (P + 1, k + c)
        self.evaluations += 1
        k = len(self.objectives)
        result = values[0, :k], values[0, k:], ((values[1:] - values[0]) / steps[:, None]).T
        self._cache[key] = result
        return result

    @property
    def n_constraints(self) -> int:
        """Number of constraints ``>= 0``: the bounds, and the epigraph's."""
        return len(self.bounds) + (len(self.objectives) if self.epigraph else 0)

    def fun(self, x: FloatArray) -> float:
        """Return the minimised value: the objective column, or the epigraph's ``t``."""
        P = len(self.ranges)
        return float(x[P]) if self.epigraph else float(self.evaluate(x)[0][0])

    def jac(self, x: FloatArray) -> FloatArray:
        """Return the gradient of :meth:`fun`."""
        P = len(self.ranges)
        if self.epigraph:
            return np.eye(P + 1)[P]
        return self.evaluate(x)[2][0]

    def cons(self, x: FloatArray) -> FloatArray:
        """Return the constraints, each ``>= 0`` when met."""
        f, g, _ = self.evaluate(x)
        return np.concatenate([g, x[len(self.ranges)] - f]) if self.epigraph else g

    def cons_jac(self, x: FloatArray) -> FloatArray:
        """Return the Jacobian of :meth:`cons`."""
        P, k = len(self.ranges), len(self.objectives)
        gradient = self.evaluate(x)[2]
        if not self.epigraph:
            return gradient[k:]
        rows = np.zeros((gradient.shape[0], P + 1))
        rows[: -k or None, :P] = gradient[k:]
        rows[-k:, :P] = -gradient[:k]
        rows[-k:, P] = 1.0
        return rows


def optimize(spec: SweepSpec, *, method: str | None = None) -> OptimizationResult:
    """Minimise the spec's ``[optimize] objective`` over its parameters, within its constraints.

    Parameters
    ----------
    spec
        A sweep spec with an ``[optimize]`` table (module notes); the start is
        ``optimize.start`` or the middle of each range.
    method
        ``"SLSQP"``, ``"trust-constr"`` or ``"COBYLA"``; the spec's if None.

    Returns
    -------
    OptimizationResult

    Raises
    ------
    ParameterError
        If the spec has no ``[optimize]`` table or names an unknown method.
    """
    if spec.optimize is None:
        raise ParameterError(
            "optimize", 'the spec has no [optimize] table; give objective = "<column>"'
        )
    method = method or spec.optimize.method
    if method not in ("SLSQP", "trust-constr", "COBYLA"):
        raise ParameterError("method", f"{method!r}: expected SLSQP, trust-constr or COBYLA")
    start = _start(spec)
    # the result columns follow from the spec alone: no evaluation needed to name them
    problem = _Problem(spec, spec.optimize.objective, metric_columns(spec))
    bounds: list[tuple[float | None, float | None]] = [(0.0, 1.0)] * len(spec.parameters)
    if problem.epigraph:
        start = np.append(start, np.max(problem.evaluate(start)[0]))
        bounds.append((None, None))
    result = _minimize(problem, method, start, bounds, spec.optimize.max_iterations)
    return _outcome(spec, problem, result, method)


def _start(spec: SweepSpec) -> FloatArray:
    """Return the start on the unit scale: ``optimize.start``, or the middle of each range."""
    assert spec.optimize is not None  # optimize checked it
    start = np.full(len(spec.parameters), 0.5)
    if spec.optimize.start:
        for j, r in enumerate(spec.parameters):
            if r.name in spec.optimize.start:
                start[j] = float(r.to_unit(spec.optimize.start[r.name]))
        if np.any((start < 0) | (start > 1)):
            raise ParameterError("optimize.start", "lies outside the parameters' ranges")
    return start


def _minimize(
    problem: _Problem,
    method: str,
    start: FloatArray,
    bounds: list[tuple[float | None, float | None]],
    maxiter: int,
) -> Any:
    """Run ``scipy.optimize.minimize`` with ``method``; return SciPy's result."""
    import scipy.optimize  # heavy: only when optimising

    fun, jac, cons, cons_jac = problem.fun, problem.jac, problem.cons, problem.cons_jac
    if method == "SLSQP":
        constraints: Any = (
            [{"type": "ineq", "fun": cons, "jac": cons_jac}] if problem.n_constraints else []
        )
        return scipy.optimize.minimize(
            fun,
            start,
            jac=jac,
            bounds=bounds,
            constraints=constraints,
            method="SLSQP",
            options={"maxiter": maxiter, "ftol": 1e-12},
        )
    if method == "trust-constr":
        constraints = (
            [scipy.optimize.NonlinearConstraint(cons, 0.0, np.inf, jac=cons_jac)]
            if problem.n_constraints
            else []
        )
        return scipy.optimize.minimize(
            fun,
            start,
            jac=jac,
            bounds=scipy.optimize.Bounds(
                [b[0] if b[0] is not None else -np.inf for b in bounds],
                [b[1] if b[1] is not None else np.inf for b in bounds],
            ),
            constraints=constraints,
            method="trust-constr",
            options={"maxiter": maxiter, "gtol": 1e-10, "xtol": 1e-10},
        )
    constraints = [{"type": "ineq", "fun": cons}] if problem.n_constraints else []
    return scipy.optimize.minimize(
        fun,
        start,
        bounds=bounds,
        constraints=constraints,
        method="COBYLA",
        options={"maxiter": maxiter, "rhobeg": 0.1, "tol": 1e-10},
    )


def _outcome(spec: SweepSpec, problem: _Problem, result: Any, method: str) -> OptimizationResult:
    """Evaluate the optimiser's best design and assemble the result."""
    P = len(spec.parameters)
    best = np.clip(result.x[:P], 0.0, 1.0)
    f, g, _ = problem.evaluate(best)
    reported: dict[str, float] = {}
    for value, (column, bound, sign) in zip(g, problem.bounds, strict=True):
        # undo the scaling of _Problem.evaluate: the constrained metric itself
        reported[f"{column} {'<=' if sign < 0 else '>='} {bound:g}"] = float(
            bound + sign * value * abs(bound or 1.0)
        )
    return OptimizationResult(
        parameters=dict(zip(spec.names, problem.to_si(best).tolist(), strict=True)),
        objective=float(np.max(f)),
        objective_name=problem.objective_name,
        constraints=reported,
        feasible=bool(np.all(g >= -1e-9)),
        success=bool(result.success),
        message=str(result.message),
        iterations=int(getattr(result, "nit", 0) or 0),
        evaluations=problem.evaluations,
        method=method,
    )
