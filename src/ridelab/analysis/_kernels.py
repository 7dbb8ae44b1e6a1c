"""Compiled kernels (numba, cached on disk) for the time-stepping recurrences.

A linear simulation is two matrix products over all steps (the forcing from
the road, and the outputs) around a recurrence ``z[k+1] = L z[k] + w[k]``
that is inherently sequential. The products are BLAS calls; the recurrence is
the part compiled here, in two forms: block-diagonal ``L`` (real modal
coordinates, a few flops a state) and dense ``L`` (the fallback). The batch
kernel steps many variants at once in a chunk-major layout (``LANES`` variants
side by side in the innermost, contiguous axis) so that each step vectorises
across variants, and reduces the outputs to RMS and peak values on the fly.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["LANES", "batch_kernel", "dense_recurrence", "modal_recurrence"]

#: Variants stepped side by side in the batch kernel (a compile-time constant).
LANES = 64


@numba.njit(cache=True, nogil=True, fastmath=False)
def _copy_inputs(U, Ud, start, count, n, Z):  # pragma: no cover - compiled
    """Copy ``U[:, start + k]``, and ``Ud[:, start + k]`` if there is room, into ``Z[k, n:]``.

    Done here rather than by a strided NumPy copy of each block: it is nearly free in
    the loop that has just written the block's states.
    """
    m = U.shape[0]
    rate = Z.shape[1] >= n + 2 * m
    for k in range(count):
        row = Z[k]
        for j in range(m):
            row[n + j] = U[j, start + k]
        if rate:
            for j in range(m):
                row[n + m + j] = Ud[j, start + k]


@numba.njit(cache=True, nogil=True, fastmath=False)
def modal_recurrence(pairs, reals, W, U, Ud, start, Z):  # pragma: no cover - compiled
    """Step one block of ``z[k+1] = L z[k] + W[k]``, ``L`` block diagonal, into ``[z, u, u']``.

    ``L`` has ``P`` 2 x 2 blocks on its diagonal (one per complex pair of
    eigenvalues, acting on the states ``2 i, 2 i + 1``), then ``R`` 1 x 1 blocks
    (the real eigenvalues, acting on the last ``R`` states).

    Parameters
    ----------
    pairs : (P, 4) float64
        Each 2 x 2 block, row by row.
    reals : (R,) float64
        The 1 x 1 blocks.
    W : (count, n) float64
        Forcing of each step of the block, ``n = 2 P + R``.
    U, Ud : (m, N) float64
        The inputs and their rates; the block starts at step ``start``.
    start : int
    Z : (count + 1, n + m or n + 2 m) float64
        ``Z[0, :n]`` is the state at the block's first step. Written: the states
        of the next ``count`` steps (``Z[count, :n]`` is the next block's first),
        and ``u`` (and ``u'`` if there are columns for it) beside the states of
        the block's steps.
    """
    n_pairs = pairs.shape[0]
    base = 2 * n_pairs
    count = W.shape[0]
    for k in range(count):
        z = Z[k]
        w = W[k]
        out = Z[k + 1]
        for i in range(n_pairs):
            a = z[2 * i]
            b = z[2 * i + 1]
            out[2 * i] = pairs[i, 0] * a + pairs[i, 1] * b + w[2 * i]
            out[2 * i + 1] = pairs[i, 2] * a + pairs[i, 3] * b + w[2 * i + 1]
        for i in range(reals.shape[0]):
            out[base + i] = reals[i] * z[base + i] + w[base + i]
    _copy_inputs(U, Ud, start, count, base + reals.shape[0], Z)


@numba.njit(cache=True, nogil=True, fastmath=False)
def dense_recurrence(Phi, W, U, Ud, start, Z):  # pragma: no cover - compiled
    """Step one block of ``z[k+1] = Phi z[k] + W[k]``, ``Phi`` dense, into ``[z, u, u']``.

    Parameters as :func:`modal_recurrence`, with ``Phi : (n, n) float64``.
    """
    n = Phi.shape[0]
    count = W.shape[0]
    for k in range(count):
        z = Z[k]
        w = W[k]
        out = Z[k + 1]
        for i in range(n):
            acc = w[i]
            for j in range(n):
                acc += Phi[i, j] * z[j]
            out[i] = acc
    _copy_inputs(U, Ud, start, count, n, Z)


@numba.njit(cache=True, nogil=True, parallel=True, fastmath=False)
def batch_kernel(Phi, F0, F1, Cy, Dy, Ey, x0, U, Ud, sumsq, peak, Y, store):  # pragma: no cover
    """Step ``n_chunks * LANES`` variants under one shared input, reducing outputs on the fly.

    Parameters
    ----------
    Phi : (c, n, n, LANES)
    F0, F1 : (c, n, m, LANES)
    Cy : (c, p, n, LANES)
    Dy, Ey : (c, p, m, LANES)
    x0 : (c, n, LANES)
    U, Ud : (m, N) shared input and its rate
    sumsq, peak : (c, p, LANES), written: sum of y^2 and max |y|
    Y : (c, p, N, LANES) when ``store``, else any array (unused)
    store : bool
    """
    n_chunks = Phi.shape[0]
    n = Phi.shape[1]
    m = F0.shape[2]
    p = Cy.shape[1]
    N = U.shape[1]
    for c in numba.prange(n_chunks):
        x = np.empty((n, LANES))
        xn = np.empty((n, LANES))
        y = np.empty(LANES)
        for i in range(n):
            for v in range(LANES):
                x[i, v] = x0[c, i, v]
        for o in range(p):
            for v in range(LANES):
                sumsq[c, o, v] = 0.0
                peak[c, o, v] = 0.0
        for k in range(N):
            # outputs at step k
            for o in range(p):
                for v in range(LANES):
                    y[v] = 0.0
                for j in range(n):
                    for v in range(LANES):
                        y[v] += Cy[c, o, j, v] * x[j, v]
                for j in range(m):
                    u = U[j, k]
                    ud = Ud[j, k]
                    for v in range(LANES):
                        y[v] += Dy[c, o, j, v] * u + Ey[c, o, j, v] * ud
                for v in range(LANES):
                    sumsq[c, o, v] += y[v] * y[v]
                    a = abs(y[v])
                    if a > peak[c, o, v]:
                        peak[c, o, v] = a
                if store:
                    for v in range(LANES):
                        Y[c, o, k, v] = y[v]
            if k == N - 1:
                break
            # state update to step k + 1
            for i in range(n):
                for v in range(LANES):
                    xn[i, v] = 0.0
                for j in range(n):
                    for v in range(LANES):
                        xn[i, v] += Phi[c, i, j, v] * x[j, v]
                for j in range(m):
                    u0 = U[j, k]
                    u1 = U[j, k + 1]
                    for v in range(LANES):
                        xn[i, v] += F0[c, i, j, v] * u0 + F1[c, i, j, v] * u1
            for i in range(n):
                for v in range(LANES):
                    x[i, v] = xn[i, v]
