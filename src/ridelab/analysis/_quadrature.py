"""The quadrature of ride metrics: composite Gauss-Legendre in ``u = ln f``, graded at the poles.

RMS values are the square roots of ``integral S_y df`` over the road band
``[n_min V, n_max V]``, by composite Gauss-Legendre quadrature in ``u = ln f``
(:func:`quadrature_grid`). In ``u`` a damped pole ``lambda = -zeta wn + j wd``
of the response lies at ``ln(wn / 2 pi) + j arcsin(zeta)``: a distance ``~zeta``
from the real axis, the width of its resonance peak. Panel edges at
``0, +-delta, +-3 delta, +-9 delta, ...`` around each pole (``delta = arcsin(zeta)``)
keep it outside the Bernstein ellipse of parameter ``2 + sqrt(3) = 3.7`` of every
panel, so that 6 points per panel converge like ``3.7^(-12) ~ 1e-7`` however light
the damping (Trefethen, *Approximation Theory and Approximation Practice*, Ch. 19).
Poles farther from the axis than the widest panel (the ISO 2631-1 weightings')
need no grading; the smooth remainder (road spectrum, weighting, coherence) is
resolved by that widest panel, and the wheelbase-delay factor
``exp(-jw (tau_j - tau_k))`` by a largest phase change per panel. About 200
points give a half car's figures to ~1e-8 (tested against dense grids to 1e-6
over random vehicles); the 1236-point trapezoidal grid used before reached
3e-6, and 2e-4 on a lightly damped quarter car.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "GAUSS_POINTS",
    "GRADING",
    "MAX_PANEL_LOG",
    "MAX_PANEL_PHASE",
    "UNDAMPED_RATIO",
    "quadrature_grid",
    "quadrature_grids",
]

FloatArray = NDArray[np.float64]

#: Gauss-Legendre points per panel of :func:`quadrature_grid`.
GAUSS_POINTS = 6
#: Ratio of successive panel widths away from a pole [-]: 3 keeps the pole outside the
#: Bernstein ellipse of parameter ``2 + sqrt(3) = 3.7`` of every panel.
GRADING = 3.0
#: Widest panel in ``ln f`` [-], for the smooth parts of the integrand.
MAX_PANEL_LOG = 0.5
#: Largest change of a delay phase ``2 pi f (tau_j - tau_k)`` over one panel [rad].
MAX_PANEL_PHASE = 1.5 * np.pi
#: Damping ratio [-] below which a mode counts as undamped: its variance on a random
#: road is infinite, and the grading stops at this distance from the real axis.
UNDAMPED_RATIO = 1e-9

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(GAUSS_POINTS)
#: Grading offsets in units of a pole's offset, ``0, +-1, +-GRADING, +-GRADING^2, ...``, far
#: enough for a damping ratio of UNDAMPED_RATIO over any band (``GRADING^40 > 1e19``).
_LEVELS = 40
_STEPS = GRADING ** np.arange(_LEVELS)
_GRADED_STEPS = np.concatenate([[0.0], np.stack([_STEPS, -_STEPS], axis=1).ravel()])
#: ``MAX_PANEL_LOG, MAX_PANEL_PHASE, UNDAMPED_RATIO, log(GRADING), levels`` for the kernel.
_CONSTANTS = np.array(
    [MAX_PANEL_LOG, MAX_PANEL_PHASE, UNDAMPED_RATIO, float(np.log(GRADING)), float(_LEVELS)]
)


def quadrature_grid(
    poles: ArrayLike, low: float, high: float, lag: float = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Return the nodes [Hz] and weights [Hz] of a quadrature over ``[low, high]`` (module notes).

    ``sum(weights * g(nodes))`` approximates ``integral g(f) df`` for a ``g`` that is a
    smooth function of ``ln f`` times rational functions with poles at ``poles`` and
    factors ``exp(-j 2 pi f t)`` with ``|t| <= lag``.

    Parameters
    ----------
    poles
        Poles of the integrand in the ``s`` plane [rad/s] (the model's eigenvalues,
        a weighting's poles); those with ``Im <= 0`` are ignored (the integrand is
        real, so they mirror the others), as are zeros.
    low, high
        Band [Hz], ``0 < low < high``.
    lag
        Largest delay difference [s] in the integrand, ``>= 0``.

    Returns
    -------
    nodes, weights
        ``(K,)`` each, nodes ascending.

    Examples
    --------
    >>> f, w = quadrature_grid([-1.0 + 10.0j], 0.1, 10.0)
    >>> round(float(w @ (1.0 / f)), 12) == round(float(np.log(100.0)), 12)
    True
    """
    poles = np.ascontiguousarray(np.asarray(poles, dtype=complex).ravel())
    return _grid(
        poles,
        float(low),
        float(high),
        float(lag),
        _CONSTANTS,
        _GAUSS_NODES,
        _GAUSS_WEIGHTS,
        _GRADED_STEPS,
    )


def quadrature_grids(
    poles: ArrayLike, low: float, high: float, lag: ArrayLike = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Return :func:`quadrature_grid` for many pole sets at once.

    Parameters
    ----------
    poles
        ``(V, P)`` poles [rad/s] of each variant's integrand.
    low, high
        Band [Hz].
    lag
        Largest delay difference [s], a scalar or ``(V,)``.

    Returns
    -------
    nodes, weights
        ``(V, K)`` each, ``K`` the longest grid; each shorter grid is padded at its end
        with weights 0 (and nodes at the band's top).

    Examples
    --------
    >>> poles = np.array([[-1.0 + 10.0j], [-0.5 + 20.0j]])
    >>> f, w = quadrature_grids(poles, 0.1, 10.0)
    >>> f0, w0 = quadrature_grid(poles[0], 0.1, 10.0)
    >>> bool(np.array_equal(f[0, : f0.size], f0))
    True
    """
    poles = np.ascontiguousarray(np.atleast_2d(np.asarray(poles, dtype=complex)))
    lag = np.ascontiguousarray(np.broadcast_to(np.asarray(lag, dtype=float), poles.shape[:1]))
    return _grids(
        poles,
        float(low),
        float(high),
        lag,
        _CONSTANTS,
        _GAUSS_NODES,
        _GAUSS_WEIGHTS,
        _GRADED_STEPS,
    )


@numba.njit(cache=True, nogil=True)
def _grid(poles, low, high, lag, constants, gauss_x, gauss_w, graded_steps):  # pragma: no cover
    """Return the nodes and weights of :func:`quadrature_grid` for one set of poles ``(P,)``."""
    max_log, max_phase, undamped, log_grading = (
        constants[0],
        constants[1],
        constants[2],
        constants[3],
    )
    max_levels = int(constants[4])
    u_low, u_high = math.log(low), math.log(high)
    P = poles.size
    centres = np.empty(P)
    offsets = np.empty(P)
    count = 0
    levels = 1
    for i in range(P):
        pole = poles[i]
        if pole.imag <= 0:
            continue
        magnitude = abs(pole)
        offset = max(math.asin(abs(pole.real) / magnitude), undamped)
        if offset < max_log:
            centre = math.log(magnitude / (2.0 * math.pi))
            reach = max(abs(centre - u_low), abs(centre - u_high))
            levels = max(levels, int(math.log(reach / offset) / log_grading) + 2)
            centres[count] = centre
            offsets[count] = offset
            count += 1
    S = 2 * min(levels, max_levels) + 1
    edges = np.empty(2 + count * S)
    edges[0] = u_low
    edges[1] = u_high
    e = 2
    for i in range(count):
        for k in range(S):
            edges[e] = min(max(centres[i] + offsets[i] * graded_steps[k], u_low), u_high)
            e += 1
    edges.sort()
    E = edges.size - 1
    parts = np.empty(E, dtype=np.int64)
    total = 0
    for e in range(E):
        allowed = max_log
        if lag > 0:
            allowed = min(allowed, max_phase / (2.0 * math.pi * lag) / math.exp(edges[e + 1]))
        parts[e] = math.ceil((edges[e + 1] - edges[e]) / allowed)
        total += parts[e]
    G = gauss_x.size
    nodes = np.empty(total * G)
    weights = np.empty(total * G)
    position = 0.0  # the running sum of the parts' widths (the scalar rule's cumsum)
    k = 0
    for e in range(E):
        sub = (edges[e + 1] - edges[e]) / max(parts[e], 1)
        half = 0.5 * sub
        for _ in range(parts[e]):
            position += sub
            middle = (u_low - half) + position
            for g in range(G):
                node = math.exp(middle + half * gauss_x[g])
                nodes[k] = node
                weights[k] = half * gauss_w[g] * node
                k += 1
    return nodes, weights


@numba.njit(cache=True, nogil=True)
def _grids(poles, low, high, lag, constants, gauss_x, gauss_w, graded_steps):  # pragma: no cover
    """Return :func:`_grid` of each row of ``poles`` ``(V, P)``, padded to the longest."""
    V = poles.shape[0]
    grids = []
    longest = 0
    for v in range(V):
        grid = _grid(poles[v], low, high, lag[v], constants, gauss_x, gauss_w, graded_steps)
        grids.append(grid)
        longest = max(longest, grid[0].size)
    nodes = np.full((V, longest), high)
    weights = np.zeros((V, longest))
    for v in range(V):
        size = grids[v][0].size
        nodes[v, :size] = grids[v][0]
        weights[v, :size] = grids[v][1]
    return nodes, weights
