"""Consistency checks of published modal data against a model's stiffness and damping.

Each check holds for *any* mass and inertia, so it can show that no choice of the
unknown ``m`` and ``J`` reproduces a set of printed numbers. All are for the
bounce-pitch model ``M = diag(m, J)``, ``K = [[k11, k12], [k12, k22]]`` unless said
otherwise, with pitch positive nose down (a point ``x`` ahead of the centre of mass
moves ``z - x theta``).

The coupling bound
------------------
The undamped frequencies are the roots ``w^2`` of
``m J w^4 - (k11 J + k22 m) w^2 + det K = 0``. With the uncoupled frequencies
``a = k11 / m`` and ``d = k22 / J`` and the coupling coefficient
``kappa^2 = k12^2 / (k11 k22)`` (fixed by the springs and lever arms alone),

    w1^2 + w2^2 = a + d,    w1^2 w2^2 = a d (1 - kappa^2),

so ``(w1^2 + w2^2)^2 / (w1^2 w2^2) = (a + d)^2 / (a d (1 - kappa^2)) >= 4 / (1 - kappa^2)``
(``(a + d)^2 >= 4 a d``), which is

    w2 / w1 >= sqrt((1 + kappa) / (1 - kappa)),

with equality when ``a = d``. Conversely every pair above the bound is reached by
exactly two ``(m, J)`` (:func:`mass_inertia_for_frequencies`): the bound is the whole
story.

The eigenvalue invariant
------------------------
For any ``n``-DOF model the characteristic polynomial ``det(M s^2 + C s + K)`` has
``p(0) = det K`` and ``p'(0) = det K tr(K^-1 C)``, so its roots satisfy

    -sum_i 1 / lambda_i = tr(K^-1 C)  [s],

whatever ``M`` is.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._errors import ParameterError


def one_row(result: Any) -> Any:
    """Return a dataclass's fields as a one-row :class:`pandas.DataFrame`."""
    import pandas as pd  # heavy: only when a table is asked for

    return pd.DataFrame([asdict(result)])


__all__ = [
    "FrequencyPairCheck",
    "InverseSumCheck",
    "check_frequency_pair",
    "check_inverse_eigenvalue_sum",
    "coupling_coefficient",
    "mass_inertia_for_frequencies",
    "mode_ratio_inertia_ratio",
]


def _stiffness(K: ArrayLike) -> tuple[float, float, float]:
    K = np.asarray(K, dtype=float)
    if K.shape != (2, 2) or not np.allclose(K, K.T) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ParameterError("K", "expected a symmetric 2 x 2 stiffness with positive diagonal")
    return float(K[0, 0]), float(K[0, 1]), float(K[1, 1])


def coupling_coefficient(K: ArrayLike) -> float:
    """Return ``kappa = |k12| / sqrt(k11 k22)`` [-] of a 2 x 2 stiffness matrix.

    Examples
    --------
    >>> round(coupling_coefficient([[2.0, 1.0], [1.0, 2.0]]), 3)
    0.5
    """
    k11, k12, k22 = _stiffness(K)
    return abs(k12) / float(np.sqrt(k11 * k22))


@dataclass(frozen=True)
class FrequencyPairCheck:
    """Whether two undamped frequencies can come from one stiffness matrix.

    Attributes
    ----------
    kappa
        Coupling coefficient [-].
    bound
        ``sqrt((1 + kappa) / (1 - kappa))``: the smallest ratio ``w2 / w1`` any
        ``m, J > 0`` give [-].
    ratio
        The pair's ``w2 / w1`` [-] (larger over smaller).
    attainable
        ``ratio >= bound``.
    """

    kappa: float
    bound: float
    ratio: float
    attainable: bool

    def to_dataframe(self) -> Any:
        """Return the check as a one-row :class:`pandas.DataFrame`."""
        return one_row(self)


def check_frequency_pair(K: ArrayLike, w1: float, w2: float) -> FrequencyPairCheck:
    """Check a pair of undamped frequencies against the coupling bound (module notes).

    Parameters
    ----------
    K
        Bounce-pitch stiffness matrix [N/m, N/rad, N·m/rad], ``(2, 2)``.
    w1, w2
        The two undamped frequencies [rad/s], in either order.

    Returns
    -------
    FrequencyPairCheck

    Examples
    --------
    >>> check = check_frequency_pair([[2.0, 1.0], [1.0, 2.0]], 1.0, 1.5)
    >>> round(check.bound, 4), check.attainable
    (1.7321, False)
    """
    kappa = coupling_coefficient(K)
    low, high = sorted((float(w1), float(w2)))
    if not low > 0:
        raise ParameterError("w1", f"{low:g} rad/s must be positive")
    bound = float(np.sqrt((1.0 + kappa) / (1.0 - kappa))) if kappa < 1 else float("inf")
    ratio = high / low
    # a rounding margin, so that a pair computed from an (m, J) at the bound passes
    return FrequencyPairCheck(kappa, bound, ratio, bool(ratio >= bound * (1 - 1e-12)))


def mass_inertia_for_frequencies(
    K: ArrayLike, w1: float, w2: float
) -> tuple[tuple[float, float], ...]:
    """Return every ``(m, J)`` whose undamped frequencies with ``K`` are ``w1`` and ``w2``.

    Parameters
    ----------
    K
        Bounce-pitch stiffness matrix, ``(2, 2)``.
    w1, w2
        Undamped frequencies [rad/s].

    Returns
    -------
    tuple
        Two ``(m [kg], J [kg·m²])`` pairs (the uncoupled frequencies swapped; they
        coincide at the bound), or none below the bound.

    Examples
    --------
    >>> sols = mass_inertia_for_frequencies([[2.0, 1.0], [1.0, 2.0]], 1.0, 2.0)
    >>> [tuple(round(v, 4) for v in s) for s in sols]
    [(0.5785, 1.2965), (1.2965, 0.5785)]
    """
    k11, _, k22 = _stiffness(K)
    check = check_frequency_pair(K, w1, w2)
    if not check.attainable:
        return ()
    s = w1**2 + w2**2
    p = w1**2 * w2**2 / (1.0 - check.kappa**2)  # = a d
    root = float(np.sqrt(max(s * s - 4.0 * p, 0.0)))
    a_values = ((s + root) / 2.0, (s - root) / 2.0)
    return tuple((k11 / a, k22 / (s - a)) for a in a_values)


def mode_ratio_inertia_ratio(K: ArrayLike, ratio: float) -> float:
    """Return the ``J / m`` [m²] an undamped mode with shape ratio ``z / theta`` needs.

    The two rows of ``(K - w^2 M) phi = 0`` with ``phi = (r, 1)`` give
    ``w^2 m = k11 + k12 / r`` and ``w^2 J = k12 r + k22``, so
    ``J / m = r (k12 r + k22) / (k11 r + k12)``, whatever ``w``. Two modes of one
    vehicle must need the same ``J / m``, and M-orthogonality adds ``r1 r2 = -J / m``.

    Parameters
    ----------
    K
        Bounce-pitch stiffness matrix, ``(2, 2)``.
    ratio
        ``z / theta`` [m/rad] of the mode (its node position).

    Returns
    -------
    float
        ``J / m`` [m²]; a negative value means no ``m, J > 0`` has the mode.

    Raises
    ------
    ParameterError
        For ``k11 r + k12 = 0`` (a pure pitch mode of an uncoupled vehicle).

    Examples
    --------
    >>> round(mode_ratio_inertia_ratio([[2.0, 1.0], [1.0, 2.0]], -1.0), 6)
    1.0
    """
    k11, k12, k22 = _stiffness(K)
    denominator = k11 * ratio + k12
    if abs(denominator) <= 1e-12 * k11 * max(1.0, abs(ratio)):
        # w^2 m = 0 by the first row: only an uncoupled pure pitch mode, which fixes no J/m
        raise ParameterError("ratio", f"{ratio:g} m/rad fixes no J/m (an uncoupled pitch mode)")
    return float(ratio * (k12 * ratio + k22) / denominator)


@dataclass(frozen=True)
class InverseSumCheck:
    """``-sum 1/lambda`` of printed eigenvalues against ``tr(K^-1 C)`` of the model.

    Attributes
    ----------
    model
        ``tr(K^-1 C)`` [s], the same for every mass matrix.
    printed
        ``-sum 1/lambda`` over the printed eigenvalues and their conjugates [s].
    low, high
        Range of ``printed`` over the printed values rounded by half a unit of
        their last digit [s].
    consistent
        ``low <= model <= high``.
    """

    model: float
    printed: float
    low: float
    high: float
    consistent: bool

    def to_dataframe(self) -> Any:
        """Return the check as a one-row :class:`pandas.DataFrame`."""
        return one_row(self)


def check_inverse_eigenvalue_sum(
    K: ArrayLike, C: ArrayLike, eigenvalues: ArrayLike, half_units: ArrayLike
) -> InverseSumCheck:
    """Check printed eigenvalues against the mass-independent invariant (module notes).

    Parameters
    ----------
    K, C
        Stiffness and damping matrices, ``(n, n)``.
    eigenvalues
        One eigenvalue of each printed complex pair [1/s], ``(n,)``.
    half_units
        Half a unit of the last printed digit of the real and imaginary parts,
        ``(n, 2)``, for the rounding range.

    Returns
    -------
    InverseSumCheck

    Examples
    --------
    >>> import numpy as np
    >>> K, C = np.diag([4.0, 9.0]), np.diag([0.4, 0.6])
    >>> lam = [complex(-0.2, np.sqrt(3.96)), complex(-0.3, np.sqrt(8.91))]
    >>> check_inverse_eigenvalue_sum(K, C, lam, [[1e-9, 1e-9]] * 2).consistent
    True
    """
    K = np.asarray(K, dtype=float)
    C = np.asarray(C, dtype=float)
    values = np.asarray(eigenvalues, dtype=complex)
    half = np.asarray(half_units, dtype=float).reshape(values.size, 2)

    def invariant(lam: np.ndarray) -> float:
        both = np.concatenate([lam, lam.conj()])
        return float(-np.sum(1.0 / both).real)

    # over so small a box the invariant is linear to first order: its corners bound the range
    corners = []
    for signs in itertools.product((-1.0, 1.0), repeat=2 * values.size):
        delta = np.reshape(signs, (values.size, 2)) * half
        corners.append(invariant(values + delta[:, 0] + 1j * delta[:, 1]))
    model = float(np.trace(np.linalg.solve(K, C)))
    low, high = min(corners), max(corners)
    return InverseSumCheck(model, invariant(values), low, high, bool(low <= model <= high))
