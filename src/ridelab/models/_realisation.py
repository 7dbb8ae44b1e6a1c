"""The two state-space realisations of the linear form, batch-first.

From ``M q'' + C q' + K q = Kr r + Cr r'`` and the output rows
``y = Dq q + Dv q' + Da q'' + Er r + Erd r'``, arrays shaped ``(V, ...)``:

* :func:`displacement_input`: the states ``x = [q, q' - G r]``, ``G = M^-1 Cr``, remove
  the road rate from the state equation,

      x' = A x + B r,          A = [[0, I], [-M^-1 K, -M^-1 C]]
                               B = [[G], [M^-1 (Kr - C G)]]
      y  = C x + D r + E r'

  Only the outputs keep a feedthrough ``E`` of ``r'`` (accelerations of bodies tied to
  the road through a damper, forces of road-side dampers): a first-order hold of ``r`` is
  then exact for a road that is straight between samples.
* :func:`state_space`: the states ``[q, q']`` and the inputs ``u = [r, r']``, the form of
  :meth:`ridelab.LinearModel.state_space` (every output algebraic in ``x, u``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["displacement_input", "state_matrix", "state_space"]

FloatArray = NDArray[np.float64]


def displacement_input(
    M: FloatArray,
    C: FloatArray,
    K: FloatArray,
    Kr: FloatArray,
    Cr: FloatArray,
    Dq: FloatArray,
    Dv: FloatArray,
    Da: FloatArray,
    Er: FloatArray,
    Erd: FloatArray,
) -> tuple[FloatArray, ...]:
    """Return ``A, B, C, D, E, G`` of the displacement-input realisation (module notes).

    ``M, C, K`` are ``(V, n, n)``, ``Kr, Cr`` ``(V, n, m)``; the output rows ``Dq, Dv, Da``
    ``(V, p, n)`` and ``Er, Erd`` ``(V, p, m)``.
    """
    Minv, A, Cy = _free_response(M, C, K, Dq, Dv, Da)
    G = Minv @ Cr
    H = Minv @ (Kr - C @ G)
    B = np.concatenate([G, H], axis=1)
    return A, B, Cy, Er + Dv @ G + Da @ H, Erd + Da @ G, G


def state_space(
    M: FloatArray,
    C: FloatArray,
    K: FloatArray,
    Kr: FloatArray,
    Cr: FloatArray,
    Dq: FloatArray,
    Dv: FloatArray,
    Da: FloatArray,
    Er: FloatArray,
    Erd: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Return ``A, B, C, D`` of the realisation with states ``[q, q']``, inputs ``[r, r']``.

    ``B = [[0, 0], [M^-1 Kr, M^-1 Cr]]`` and ``D = [Er + Da M^-1 Kr, Erd + Da M^-1 Cr]``;
    ``A`` and ``C`` are those of :func:`displacement_input`.
    """
    Minv, A, Cy = _free_response(M, C, K, Dq, Dv, Da)
    Minv_Kr, Minv_Cr = Minv @ Kr, Minv @ Cr
    V, n, m = Kr.shape
    B = np.zeros((V, 2 * n, 2 * m))
    B[:, n:, :m], B[:, n:, m:] = Minv_Kr, Minv_Cr
    D = np.concatenate([Er + Da @ Minv_Kr, Erd + Da @ Minv_Cr], axis=2)
    return A, B, Cy, D


def _free_response(
    M: FloatArray, C: FloatArray, K: FloatArray, Dq: FloatArray, Dv: FloatArray, Da: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Return ``M^-1``, the state matrix ``A`` and the outputs' rows ``C`` on ``[q, q']``.

    What both realisations share: ``C = [Dq - Da M^-1 K, Dv - Da M^-1 C]``.
    """
    Minv = np.linalg.inv(M)
    Minv_K, Minv_C = Minv @ K, Minv @ C
    Cy = np.concatenate([Dq - Da @ Minv_K, Dv - Da @ Minv_C], axis=2)
    return Minv, _state_matrix(Minv_K, Minv_C), Cy


def state_matrix(M: FloatArray, C: FloatArray, K: FloatArray) -> FloatArray:
    """Return ``A = [[0, I], [-M^-1 K, -M^-1 C]]`` of both realisations, ``(V, 2n, 2n)``.

    ``M, C, K`` are ``(V, n, n)``.
    """
    Minv = np.linalg.inv(M)
    return _state_matrix(Minv @ K, Minv @ C)


def _state_matrix(Minv_K: FloatArray, Minv_C: FloatArray) -> FloatArray:
    """Return ``A = [[0, I], [-M^-1 K, -M^-1 C]]``, ``(V, 2n, 2n)``."""
    V, n, _ = Minv_K.shape
    A = np.zeros((V, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -Minv_K
    A[:, n:, n:] = -Minv_C
    return A
