"""Compiled kernels (numba, cached on disk) for the time-stepping recurrences.

A linear simulation is two matrix products over all steps (the forcing from
the road, and the outputs) around a recurrence ``z[k] = L z[k-1] + w[k]``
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
def _four_pairs(pairs, i, Z):  # pragma: no cover - compiled
    """Step pairs ``i`` to ``i + 3`` over the block, their states held in registers."""
    j = 2 * i
    z = Z[0]
    a0, b0, a1, b1 = z[j], z[j + 1], z[j + 2], z[j + 3]
    a2, b2, a3, b3 = z[j + 4], z[j + 5], z[j + 6], z[j + 7]
    p00, p01, p02, p03 = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    p10, p11, p12, p13 = pairs[i + 1, 0], pairs[i + 1, 1], pairs[i + 1, 2], pairs[i + 1, 3]
    p20, p21, p22, p23 = pairs[i + 2, 0], pairs[i + 2, 1], pairs[i + 2, 2], pairs[i + 2, 3]
    p30, p31, p32, p33 = pairs[i + 3, 0], pairs[i + 3, 1], pairs[i + 3, 2], pairs[i + 3, 3]
    for k in range(1, Z.shape[0]):
        w = Z[k]
        a0, b0 = p00 * a0 + p01 * b0 + w[j], p02 * a0 + p03 * b0 + w[j + 1]
        a1, b1 = p10 * a1 + p11 * b1 + w[j + 2], p12 * a1 + p13 * b1 + w[j + 3]
        a2, b2 = p20 * a2 + p21 * b2 + w[j + 4], p22 * a2 + p23 * b2 + w[j + 5]
        a3, b3 = p30 * a3 + p31 * b3 + w[j + 6], p32 * a3 + p33 * b3 + w[j + 7]
        w[j], w[j + 1], w[j + 2], w[j + 3] = a0, b0, a1, b1
        w[j + 4], w[j + 5], w[j + 6], w[j + 7] = a2, b2, a3, b3


@numba.njit(cache=True, nogil=True, fastmath=False)
def _two_pairs(pairs, i, Z):  # pragma: no cover - compiled
    """Step pairs ``i`` and ``i + 1`` over the block."""
    j = 2 * i
    z = Z[0]
    a0, b0, a1, b1 = z[j], z[j + 1], z[j + 2], z[j + 3]
    p00, p01, p02, p03 = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    p10, p11, p12, p13 = pairs[i + 1, 0], pairs[i + 1, 1], pairs[i + 1, 2], pairs[i + 1, 3]
    for k in range(1, Z.shape[0]):
        w = Z[k]
        a0, b0 = p00 * a0 + p01 * b0 + w[j], p02 * a0 + p03 * b0 + w[j + 1]
        a1, b1 = p10 * a1 + p11 * b1 + w[j + 2], p12 * a1 + p13 * b1 + w[j + 3]
        w[j], w[j + 1], w[j + 2], w[j + 3] = a0, b0, a1, b1


@numba.njit(cache=True, nogil=True, fastmath=False)
def _one_pair(pairs, i, Z):  # pragma: no cover - compiled
    """Step pair ``i`` over the block."""
    j = 2 * i
    a0, b0 = Z[0, j], Z[0, j + 1]
    p00, p01, p02, p03 = pairs[i, 0], pairs[i, 1], pairs[i, 2], pairs[i, 3]
    for k in range(1, Z.shape[0]):
        a0, b0 = p00 * a0 + p01 * b0 + Z[k, j], p02 * a0 + p03 * b0 + Z[k, j + 1]
        Z[k, j] = a0
        Z[k, j + 1] = b0


@numba.njit(cache=True, nogil=True, fastmath=False)
def modal_recurrence(pairs, reals, Z):  # pragma: no cover - compiled
    """Step ``z[k] = L z[k-1] + w[k]`` in place, ``L`` block diagonal.

    ``L`` has ``P`` 2 x 2 blocks on its diagonal (one per complex pair of
    eigenvalues, acting on the states ``2 i, 2 i + 1``), then ``R`` 1 x 1 blocks
    (the real eigenvalues, acting on the last ``R`` states).

    The blocks are independent, so the rows are stepped pair-major: four pairs
    at a time through all the steps (then two, then one), their states held in
    registers. Each step's chain of dependent flops is then one pair's (a
    multiply and two adds), and the four chains overlap; stepping all pairs
    step by step instead goes through memory every step and runs 2-4 times
    slower.

    Parameters
    ----------
    pairs : (P, 4) float64
        Each 2 x 2 block, row by row.
    reals : (R,) float64
        The 1 x 1 blocks.
    Z : (count + 1, n + ...) float64
        ``Z[0, :n]`` is the state before the first step, ``n = 2 P + R``, and
        ``Z[k, :n]`` the forcing ``w[k]`` of step ``k``, overwritten with the
        state ``z[k]``. Further columns (the inputs) are left alone.
    """
    n_pairs = pairs.shape[0]
    i = 0
    while i + 4 <= n_pairs:
        _four_pairs(pairs, i, Z)
        i += 4
    if i + 2 <= n_pairs:
        _two_pairs(pairs, i, Z)
        i += 2
    if i < n_pairs:
        _one_pair(pairs, i, Z)
    base = 2 * n_pairs
    for r in range(reals.shape[0]):
        s = base + r
        value, factor = Z[0, s], reals[r]
        for k in range(1, Z.shape[0]):
            value = factor * value + Z[k, s]
            Z[k, s] = value


@numba.njit(cache=True, nogil=True, fastmath=False)
def dense_recurrence(Phi, Z):  # pragma: no cover - compiled
    """Step ``z[k] = Phi z[k-1] + w[k]`` in place, ``Phi`` dense.

    Parameters as :func:`modal_recurrence`, with ``Phi : (n, n) float64``.
    """
    n = Phi.shape[0]
    for k in range(1, Z.shape[0]):
        z = Z[k - 1]
        out = Z[k]
        for i in range(n):
            acc = out[i]
            for j in range(n):
                acc += Phi[i, j] * z[j]
            out[i] = acc


@numba.njit(cache=True, nogil=True, parallel=True, fastmath={"contract"})
def batch_kernel(
    Phi, F0, F1, Cv, c_ptr, c_col, Dv, d_ptr, d_col, x0, U, Ud, sumsq, peak, Y, store
):  # pragma: no cover - compiled
    """Step ``n_chunks * LANES`` variants under one shared input, reducing outputs on the fly.

    The output matrices are passed by their nonzero entries (the union over the variants, row
    by row, as in CSR): most channels are a few states and inputs (a displacement is one
    state, a deflection two to four), and only the accelerations are dense rows. The half
    car's 22 channels have 66 such entries of 264. Multiply-adds are contracted to FMAs (one
    rounding instead of two, 10-15% faster); the order of the sums is kept.

    Parameters
    ----------
    Phi : (c, n, n, LANES)
    F0, F1 : (c, n, m, LANES)
    Cv : (c, nnz_c, LANES)
        The entries of ``Cy``; those of output ``o`` are ``c_ptr[o]:c_ptr[o + 1]``, on the
        states ``c_col``.
    c_ptr : (p + 1,) int64
    c_col : (nnz_c,) int64
    Dv : (c, nnz_d, LANES)
        The entries of ``[Dy, Ey]``, on the inputs ``d_col`` (``j < m``: ``u[j]``, else
        the rate ``u'[j - m]``).
    d_ptr : (p + 1,) int64
    d_col : (nnz_d,) int64
    x0 : (c, n, LANES)
    U, Ud : (m, N) shared input and its rate
    sumsq, peak : (c, p, LANES), written: sum of y^2 and max |y|
    Y : (c, p, N, LANES) when ``store``, else any array (unused)
    store : bool
    """
    n_chunks = Phi.shape[0]
    n = Phi.shape[1]
    m = F0.shape[2]
    p = c_ptr.shape[0] - 1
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
                for q in range(c_ptr[o], c_ptr[o + 1]):
                    j = c_col[q]
                    for v in range(LANES):
                        y[v] += Cv[c, q, v] * x[j, v]
                for q in range(d_ptr[o], d_ptr[o + 1]):
                    j = d_col[q]
                    u = U[j, k] if j < m else Ud[j - m, k]
                    for v in range(LANES):
                        y[v] += Dv[c, q, v] * u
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
