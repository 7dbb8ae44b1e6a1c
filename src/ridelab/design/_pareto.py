"""Trade-offs of a sweep: the Pareto front, and carpet and contour plots.

A design *dominates* another when it is no worse in every objective and better in at
least one (all objectives minimised). The Pareto front is the set of designs that no
other dominates. :func:`non_dominated` finds it by sorting on the first objective: a
design can only be dominated by one that comes before it, so each design is compared
with the front found so far (``O(N F)`` for a front of ``F`` designs), in blocks.

Computing is apart from plotting: :func:`pareto_front` and :func:`grid_values` return
arrays and tables; :func:`carpet_figure` and :func:`contour_figure` import matplotlib
only when called, and return the figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import ParameterError, did_you_mean
from .._units import SI_SYMBOL
from ..models._vehicle import unit_of
from ._spec import Constraint, feasible, worst

__all__ = [
    "carpet_figure",
    "contour_figure",
    "grid_values",
    "non_dominated",
    "objective_values",
    "pareto_front",
]


def non_dominated(values: ArrayLike) -> NDArray[np.bool_]:
    """Return which rows of ``values`` no other row dominates (all columns minimised).

    Parameters
    ----------
    values
        ``(N, k)`` objective values; rows with a NaN are never on the front.

    Returns
    -------
    ndarray
        ``(N,)`` booleans. Of several identical rows on the front, every one is kept.

    Examples
    --------
    >>> non_dominated([[1.0, 3.0], [2.0, 2.0], [3.0, 3.0], [3.0, 1.0]]).tolist()
    [True, True, False, True]
    """
    points = np.asarray(values, dtype=float)
    if points.ndim != 2:
        raise ParameterError("values", f"expected an (N, k) array, got shape {points.shape}")
    N = points.shape[0]
    front = np.zeros(N, dtype=bool)
    valid = np.flatnonzero(np.all(np.isfinite(points), axis=1))
    if valid.size == 0:
        return front
    # lexicographic order: a design's dominators all sort before it. Dominance is
    # transitive, so a design is on the front when neither the front found so far nor
    # the designs of its own block dominate it.
    order = valid[np.lexsort(points[valid].T[::-1])]
    kept = np.empty((0, points.shape[1]))
    for start in range(0, order.size, _BLOCK):
        block = order[start : start + _BLOCK]
        candidates = points[block]
        beaten = _dominated_by(candidates, kept) | _dominated_by(candidates, candidates)
        front[block[~beaten]] = True
        kept = np.vstack([kept, candidates[~beaten]])
    return front


#: Designs compared at once in :func:`non_dominated`.
_BLOCK = 256


def _dominated_by(points: NDArray[np.float64], others: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Return which ``points`` some row of ``others`` dominates."""
    if others.shape[0] == 0:
        return np.zeros(points.shape[0], dtype=bool)
    no_worse = np.all(others[None, :, :] <= points[:, None, :], axis=2)
    better = np.any(others[None, :, :] < points[:, None, :], axis=2)
    return np.any(no_worse & better, axis=1)


def objective_values(results: Any, objectives: Sequence[str]) -> NDArray[np.float64]:
    """Return the objectives of every row of a results table, ``(N, k)``.

    Each objective is a column name or a pattern; a pattern stands for the largest of
    the columns it matches (the worst case over speeds, corners, scenarios).
    """
    if not objectives:
        raise ParameterError("objectives", "name at least one objective")
    return np.stack([worst(results, pattern) for pattern in objectives], axis=1)


def pareto_front(
    results: Any,
    objectives: Sequence[str],
    constraints: Sequence[Constraint] = (),
) -> Any:
    """Return the feasible designs of a results table that no other feasible one dominates.

    Parameters
    ----------
    results
        A sweep's table (:func:`ridelab.design.read_results`).
    objectives
        Column names or patterns to minimise (:func:`objective_values`).
    constraints
        Designs that fail any of them are left out first.

    Returns
    -------
    pandas.DataFrame
        The front's rows, sorted by the first objective, with one column per objective
        added (``objective.0``, ...).
    """
    values = objective_values(results, objectives)
    ok = feasible(results, tuple(constraints)) if constraints else np.ones(len(results), bool)
    values = np.where(ok[:, None], values, np.nan)
    front = non_dominated(values)
    table = results.loc[front].copy()
    for j in range(len(objectives)):
        table[f"objective.{j}"] = values[front, j]
    return table.sort_values("objective.0", kind="stable")


def grid_values(
    results: Any, x: str, y: str, metric: str
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return a metric on the grid of two parameters of a grid sweep.

    Parameters
    ----------
    results
        A grid sweep's table with exactly one row per ``(x, y)`` pair (other parameters
        fixed, or select the rows first).
    x, y
        Parameter columns.
    metric
        A metric column or pattern (the worst of the matching columns).

    Returns
    -------
    xs, ys, values
        The distinct ``x`` ``(a,)`` and ``y`` ``(b,)`` values, ascending, and the metric
        ``(b, a)`` (``values[j, i]`` at ``ys[j], xs[i]``).
    """
    for name in (x, y):
        if name not in results.columns:
            columns = [str(c) for c in results.columns]
            hint = did_you_mean(name, columns, n=2, cutoff=0.5)
            raise ParameterError("parameter", f"{name!r} is not a column of the results{hint}")
    xs, xi = np.unique(results[x].to_numpy(dtype=float), return_inverse=True)
    ys, yi = np.unique(results[y].to_numpy(dtype=float), return_inverse=True)
    if xs.size < 2 or ys.size < 2:
        raise ParameterError(
            "results", f"expected at least two values of each of {x} and {y}, a grid over them"
        )
    if len(results) != xs.size * ys.size or np.unique(xi * ys.size + yi).size != len(results):
        raise ParameterError(
            "results", f"expected one row per ({x}, {y}) pair of a grid; select the rows first"
        )
    values = np.full((ys.size, xs.size), np.nan)
    values[yi, xi] = worst(results, metric)
    return xs, ys, values


def _parameter_label(name: str) -> str:
    """``front.damping [N·s/m]``: a parameter column with its SI unit."""
    unit = unit_of(name)
    return f"{name} [{SI_SYMBOL.get(unit, unit)}]" if unit else name


def contour_figure(results: Any, x: str, y: str, metric: str, *, levels: int = 12) -> Any:
    """Return a matplotlib figure of a metric's contours over two parameters of a grid sweep.

    Parameters as :func:`grid_values`; ``levels`` filled contour levels.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib  # heavy: only when drawing

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    xs, ys, values = grid_values(results, x, y, metric)
    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    filled = ax.contourf(xs, ys, values, levels=levels)
    ax.contour(xs, ys, values, levels=levels, colors="k", linewidths=0.4)
    fig.colorbar(filled, ax=ax, label=metric)
    ax.set_xlabel(_parameter_label(x))
    ax.set_ylabel(_parameter_label(y))
    return fig


def carpet_figure(results: Any, first: str, second: str, x_metric: str, y_metric: str) -> Any:
    """Return a carpet plot: two metrics against each other over a grid of two parameters.

    Lines of constant ``first`` and of constant ``second`` form the carpet; where it
    folds, two parameter pairs give the same pair of metrics.

    Parameters
    ----------
    results
        A grid sweep's table with one row per ``(first, second)`` pair.
    first, second
        Parameter columns.
    x_metric, y_metric
        Metric columns or patterns on the axes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib  # heavy: only when drawing

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    a, b, xv = grid_values(results, first, second, x_metric)
    _, _, yv = grid_values(results, first, second, y_metric)
    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    for i, value in enumerate(a):
        ax.plot(xv[:, i], yv[:, i], color="C0", lw=1.0)
        ax.annotate(f"{value:.4g}", (xv[-1, i], yv[-1, i]), fontsize=7, color="C0")
    for j, value in enumerate(b):
        ax.plot(xv[j, :], yv[j, :], color="C1", lw=1.0)
        ax.annotate(f"{value:.4g}", (xv[j, -1], yv[j, -1]), fontsize=7, color="C1")
    ax.set_xlabel(x_metric)
    ax.set_ylabel(y_metric)
    ax.set_title(
        f"lines of constant {_parameter_label(first)} (blue) and {_parameter_label(second)} "
        "(orange)",
        fontsize=9,
    )
    return fig
