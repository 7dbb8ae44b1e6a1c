"""The displacement-input realisation of the linear form, and its exact discretisation.

Road inputs enter ``M q'' + C q' + K q = Kr r + Cr r'`` through ``r`` *and* its
rate. For time simulation ridelab removes the rate from the state equation
with the states ``x = [q, p]``, ``p = q' - G r``, ``G = M^-1 Cr``:

    x' = A x + B r,          A = [[0, I], [-M^-1 K, -M^-1 C]]
                             B = [[G], [M^-1 (Kr - C G)]]
    y  = Cy x + Dy r + Ey r'

Only the outputs keep a feedthrough of ``r'`` (accelerations of bodies tied to
the road through a damper, forces of road-side dampers). The state equation is
then driven by ``r`` alone, and the first-order hold (``r`` linear between
samples) is exact for piecewise-linear road inputs, whatever the step: a
sampled road *is* piecewise linear between its samples.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
from numpy.typing import NDArray
from threadpoolctl import ThreadpoolController

from ..models._linear import LinearModel
from ..models._stack import LinearStack

__all__ = [
    "DiscreteSystem",
    "DisplacementInputSystem",
    "Recurrence",
    "discretize_foh",
    "displacement_input_form",
    "foh_matrices",
    "recurrence_form",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class DisplacementInputSystem:
    """``x' = A x + B r``, ``y = Cy x + Dy r + Ey r'`` with ``x = [q, q' - G r]``.

    Attributes
    ----------
    A, B
        State matrices, ``(2n, 2n)`` and ``(2n, m)``.
    Cy, Dy, Ey
        Output matrices on ``x``, ``r`` and ``r'``: ``(p, 2n)``, ``(p, m)``, ``(p, m)``.
    G
        ``M^-1 Cr``, ``(n, m)``: ``q' = p + G r``.
    outputs, units
        Channel labels and SI units.
    inputs
        Road input labels.
    """

    A: FloatArray
    B: FloatArray
    Cy: FloatArray
    Dy: FloatArray
    Ey: FloatArray
    G: FloatArray
    outputs: tuple[str, ...]
    units: tuple[str, ...]
    inputs: tuple[str, ...]

    @property
    def n_states(self) -> int:
        """Number of states ``2 n``."""
        return self.A.shape[0]


def displacement_input_form(
    model: LinearModel, outputs: Sequence[str] | None = None
) -> DisplacementInputSystem:
    """Return the displacement-input realisation of a model (see the module notes).

    The single-model view of :meth:`ridelab.models.LinearStack.first_order`.

    Parameters
    ----------
    model
        The linear model.
    outputs
        Channel labels, all channels if omitted.

    Returns
    -------
    DisplacementInputSystem
    """
    form = LinearStack.from_models([model], outputs).first_order()
    A, B, Cy, Dy, Ey, G = (array[0] for array in (form.A, form.B, form.C, form.D, form.E, form.G))
    for array in (A, B, Cy, Dy, Ey, G):
        array.setflags(write=False)
    return DisplacementInputSystem(
        A=A,
        B=B,
        Cy=Cy,
        Dy=Dy,
        Ey=Ey,
        G=G,
        outputs=form.outputs,
        units=form.output_units,
        inputs=model.inputs,
    )


@lru_cache(maxsize=1)
def _blas_controller() -> ThreadpoolController:
    # inspecting the loaded libraries is the slow part of threadpoolctl: do it once
    return ThreadpoolController()


_BLAS_LOCK = threading.Lock()
_blas_users = 0
_blas_limiter: object | None = None


@contextmanager
def blas_one_thread() -> Iterator[None]:
    """Run BLAS on one thread inside the block (small matrices: more threads only wait).

    What it buys is measured in ``benchmarks/bench_simulate.py`` (``--blas-threads 2``, and
    its rows with the other core busy, where two BLAS threads stall: the trap of
    ``PERFORMANCE.md``, ``expm`` of a 22 x 22 matrix 7 ms instead of 0.09 ms).

    The limit is the process's, so overlapping blocks (nested, or in several threads)
    share one: the first to enter sets it, the last to leave restores what was there.
    (OpenBLAS does not let a thread other than the main one raise a thread count the main
    thread lowered, so a block left last by another thread may leave BLAS on one thread.)
    """
    global _blas_users, _blas_limiter
    with _BLAS_LOCK:
        if _blas_users == 0:
            _blas_limiter = _blas_controller().limit(limits=1, user_api="blas")
        _blas_users += 1
    try:
        yield
    finally:
        with _BLAS_LOCK:
            _blas_users -= 1
            if _blas_users == 0 and _blas_limiter is not None:
                _blas_limiter.restore_original_limits()  # type: ignore[attr-defined]
                _blas_limiter = None


@dataclass(frozen=True, eq=False)
class DiscreteSystem:
    """First-order-hold discretisation: ``x[k+1] = Phi x[k] + F0 u[k] + F1 u[k+1]``.

    Attributes
    ----------
    Phi, F0, F1
        ``(n, n)``, ``(n, m)``, ``(n, m)``.
    dt
        Time step [s].
    """

    Phi: FloatArray
    F0: FloatArray
    F1: FloatArray
    dt: float


def discretize_foh(A: FloatArray, B: FloatArray, dt: float) -> DiscreteSystem:
    """Discretise ``x' = A x + B u`` exactly for ``u`` linear between samples.

    With ``E = expm([[A, B, 0], [0, 0, I], [0, 0, 0]] dt) = [[Phi, G1, G2], ...]``,
    ``x[k+1] = Phi x[k] + G1 u[k] + G2 (u[k+1] - u[k]) / dt`` (Franklin, Powell &
    Workman, *Digital Control of Dynamic Systems*, 3rd ed., Sec. 6.3.2, the
    triangle-hold equivalent; scipy.signal's ``cont2discrete(method="foh")``
    gives the same map).

    Parameters
    ----------
    A, B
        Continuous state matrices.
    dt
        Time step [s], > 0.

    Returns
    -------
    DiscreteSystem
    """
    Phi, F0, F1 = foh_matrices(A, B, dt)
    return DiscreteSystem(Phi=Phi.copy(), F0=F0, F1=F1.copy(), dt=float(dt))


def foh_matrices(A: FloatArray, B: FloatArray, dt: float) -> tuple[FloatArray, ...]:
    """Return ``Phi, F0, F1`` of :func:`discretize_foh` for one system or a stack of them.

    ``A`` is ``(..., n, n)`` and ``B`` ``(..., n, m)``; a stack takes one batched ``expm``.
    ``Phi`` and ``F1`` are views of the exponential.
    """
    *stack, n, m = B.shape
    block = np.zeros((*stack, n + 2 * m, n + 2 * m))
    block[..., :n, :n] = A * dt
    block[..., :n, n : n + m] = B * dt
    block[..., n : n + m, n + m :] = np.eye(m)
    # small matrices: BLAS threads only add latency (and stall when the other core is busy)
    with blas_one_thread():
        E = scipy.linalg.expm(block)
    G1, G2 = E[..., :n, n : n + m], E[..., :n, n + m :]
    return E[..., :n, :n], G1 - G2, G2


#: Largest condition number of the modal basis for which :func:`recurrence_form` steps in
#: modal coordinates (see its notes: the modal error is then at most about 1e-10).
MODAL_CONDITION_LIMIT = 1e3

#: Largest off-block part of ``T^-1 Phi T``, relative to its largest entry, that the modal
#: recurrence may drop.
MODAL_RESIDUAL_LIMIT = 1e-12


@dataclass(frozen=True, eq=False)
class Recurrence:
    """The first-order-hold recurrence in the coordinates it is stepped in.

    ``z[k+1] = L z[k] + Gamma u[k+1]`` and ``x[k] = T z[k] + offset u[k]``. With
    ``zeta = x + Phi^-1 F0 u`` the map ``x[k+1] = Phi x[k] + F0 u[k] + F1 u[k+1]``
    of :class:`DiscreteSystem` becomes ``zeta[k+1] = Phi zeta[k] + (F1 + Phi^-1 F0)
    u[k+1]``, and ``z = T^-1 zeta``: one input product a step instead of two, and
    it is that of the same step, so that one product writes the forcing and the
    input of each step side by side, and the recurrence overwrites the forcing
    with the state in place. (``Phi = expm(A dt)`` is never singular, and for a
    step that resolves the modes it is close to the identity.)

    Attributes
    ----------
    modal
        ``True``: ``T`` holds real modal vectors and ``L`` is block diagonal
        (``pairs``, ``reals``); ``False``: ``T = I`` and ``L = Phi`` (dense).
    T, Gamma, offset
        ``(n, n)``, ``(n, m)``, ``(n, m)``; ``offset = -Phi^-1 F0``.
    pairs
        ``(P, 4)``: the 2 x 2 diagonal blocks of ``L``, row by row, one per
        complex pair of eigenvalues, acting on the states ``2 i, 2 i + 1``.
    reals
        ``(R,)``: the 1 x 1 blocks (real eigenvalues), acting on the last ``R``
        states.
    Phi
        ``(n, n)``: ``L`` of the dense form.
    condition
        2-norm condition number of the modal basis, also when it was too large and
        the dense form is used (``inf`` if singular; ``nan`` if the dense form was
        asked for and the basis not formed).
    """

    modal: bool
    T: FloatArray
    Gamma: FloatArray
    offset: FloatArray
    pairs: FloatArray
    reals: FloatArray
    Phi: FloatArray
    condition: float

    def initial_state(self, x0: FloatArray, u0: FloatArray) -> FloatArray:
        """Return ``z[0]`` from the state ``x[0]`` and the input ``u[0]``."""
        zeta = x0 - self.offset @ u0
        return np.linalg.solve(self.T, zeta) if self.modal else zeta


def recurrence_form(
    discrete: DiscreteSystem,
    eigenvalues: NDArray[np.complex128],
    eigenvectors: NDArray[np.complex128],
    *,
    modal: bool | None = None,
) -> Recurrence:
    """Return the recurrence of ``discrete`` in real modal coordinates, or dense.

    Parameters
    ----------
    discrete
        The first-order-hold discretisation of ``x' = A x + B u``.
    eigenvalues, eigenvectors
        ``np.linalg.eig(A)`` of the continuous state matrix. They are better
        determined than those of ``Phi = expm(A dt)``, whose eigenvalues crowd
        near 1 for a small step: the modal recurrence built on them agrees with
        the dense one 3 to 30 times more closely.
    modal
        ``None`` (default): modal unless its basis is ill-conditioned (notes);
        ``True`` / ``False``: that form (``True`` raises ``LinAlgError`` if the
        eigenvectors are singular).

    Returns
    -------
    Recurrence

    Notes
    -----
    Each complex pair ``lambda, conj(lambda)`` with eigenvector ``v`` spans a
    plane (that of ``Re v, Im v``) which ``Phi`` maps into itself; ``T`` holds an
    orthonormal basis of each such plane, then the real eigenvectors. In that
    basis ``L = T^-1 Phi T`` is block diagonal up to rounding, and one step
    costs 6 flops a complex pair instead of ``2 n`` a state. The
    transformation's rounding errors grow with the condition number of ``T``,
    which is unbounded near repeated or defective eigenvalues (critical
    damping, rigid-body modes). The worst case is two nearly equal real
    eigenvalues, whose modes nearly cancel: a single mass through critical
    damping differed from the dense recurrence by about ``1e-16 cond(T)^2``
    (5e-12 at ``cond(T) = 586``, 2e-9 at 5860). The dense ``Phi`` is therefore
    used when ``cond(T) > MODAL_CONDITION_LIMIT`` (at most about 1e-10), or
    when the dropped off-block part of ``L`` exceeds ``MODAL_RESIDUAL_LIMIT``
    relative to ``L``.
    """
    n = discrete.Phi.shape[0]
    offset = -np.linalg.solve(discrete.Phi, discrete.F0)
    Gamma = discrete.F1 - offset

    def dense(condition: float) -> Recurrence:
        return Recurrence(
            modal=False,
            T=np.eye(n),
            Gamma=Gamma,
            offset=offset,
            pairs=np.empty((0, 4)),
            reals=np.empty(0),
            Phi=discrete.Phi,
            condition=condition,
        )

    if modal is False:
        return dense(np.nan)
    T, P = _modal_basis(eigenvalues, eigenvectors)
    condition = float(np.linalg.cond(T))
    if modal is None and not condition <= MODAL_CONDITION_LIMIT:
        return dense(condition)
    pairs, reals, residual = _blocks(np.linalg.solve(T, discrete.Phi @ T), P)
    if modal is None and not residual <= MODAL_RESIDUAL_LIMIT:
        return dense(condition)
    return Recurrence(
        modal=True,
        T=T,
        Gamma=np.linalg.solve(T, Gamma),
        offset=offset,
        pairs=pairs,
        reals=reals,
        Phi=discrete.Phi,
        condition=condition,
    )


def _modal_basis(
    eigenvalues: NDArray[np.complex128], eigenvectors: NDArray[np.complex128]
) -> tuple[FloatArray, int]:
    """Return the real modal basis ``T`` (notes of :func:`recurrence_form`) and its pair count.

    An orthonormal basis of each pair's plane (Gram-Schmidt, twice, all pairs at once):
    ``Re v`` and ``Im v`` themselves turn parallel as the pair nears a real double
    eigenvalue (critical damping), their plane does not. Then the real eigenvectors.
    """
    n = eigenvectors.shape[0]
    upper = np.flatnonzero(eigenvalues.imag > 0)
    real = np.flatnonzero(eigenvalues.imag == 0)
    first, second = eigenvectors[:, upper].real, eigenvectors[:, upper].imag
    first = first / np.linalg.norm(first, axis=0)
    for _ in range(2):
        second = second - first * np.sum(first * second, axis=0)
    second = second / np.linalg.norm(second, axis=0)
    T = np.empty((n, n))
    T[:, 0 : 2 * upper.size : 2] = first
    T[:, 1 : 2 * upper.size : 2] = second
    T[:, 2 * upper.size :] = eigenvectors[:, real].real
    return T, upper.size


def _blocks(L: FloatArray, P: int) -> tuple[FloatArray, FloatArray, float]:
    """Return the ``P`` 2 x 2 blocks ``(P, 4)`` of ``L``, its real diagonal, and the rest.

    The rest: the largest entry off the blocks and the diagonal, relative to ``L``'s.
    """
    n = L.shape[0]
    even, odd = np.arange(0, 2 * P, 2), np.arange(1, 2 * P, 2)
    pairs = np.stack([L[even, even], L[even, odd], L[odd, even], L[odd, odd]], axis=1)
    rest = L.copy()
    rest[np.arange(n), np.arange(n)] = 0.0
    rest[even, odd] = rest[odd, even] = 0.0
    residual = float(np.max(np.abs(rest)) / np.max(np.abs(L)))
    return pairs.reshape(P, 4), np.diag(L)[2 * P :].copy(), residual
