"""Compiled inner loops of the exponential solvers (numba, cached on disk).

The step loop is sequential (each state depends on the previous one), so it cannot be
vectorised in numpy; per step it is one small dense mat-vec, which numba runs at C speed
instead of ~1 µs of interpreter overhead per numpy call. Compilation happens on first call,
not at import (no import-time side effects); ``cache=True`` keeps it across processes.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def march_chunk(P, index, x, j0, n_out, stride, out):  # pragma: no cover - compiled
    """Write n_out states, ``stride`` steps apart, starting with ``x`` at global step j0.

    P : (n_unique, n, n) step propagators; step j uses P[index[j % len(index)]].
    x : (n,) state at step j0 (overwritten with the state after the last step taken).
    out : (n_out, n) receives the states at steps j0, j0+stride, ...
    Returns the global step index reached.
    """
    n = x.shape[0]
    period = index.shape[0]
    tmp = np.empty(n)
    j = j0
    for m in range(n_out):
        for i in range(n):
            out[m, i] = x[i]
        for _ in range(stride):
            pj = P[index[j % period]]
            for i in range(n):
                s = 0.0
                for k in range(n):
                    s += pj[i, k] * x[k]
                tmp[i] = s
            for i in range(n):
                x[i] = tmp[i]
            j += 1
    return j


@numba.njit(cache=True)
def chain_product(P, index):  # pragma: no cover - compiled
    """Φ = P[index[N−1]] ⋯ P[index[1]] P[index[0]] (the monodromy matrix of one period)."""
    n = P.shape[1]
    phi = np.eye(n)
    tmp = np.empty((n, n))
    for j in range(index.shape[0]):
        pj = P[index[j]]
        for i in range(n):
            for k in range(n):
                s = 0.0
                for m in range(n):
                    s += pj[i, m] * phi[m, k]
                tmp[i, k] = s
        phi[:, :] = tmp
    return phi


# Padé(13) coefficients b_0..b_13 and the 1-norm bound θ13 of Higham (2005), "The scaling and
# squaring method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4),
# 1179-1193, doi:10.1137/04061101X. With ‖A/2^s‖₁ ≤ θ13 the approximant is accurate to unit
# round-off; the small propagators here need s = 0..3.
_PADE13 = np.array([
    64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
    129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
    40840800.0, 960960.0, 16380.0, 182.0, 1.0,
])
_THETA13 = 5.371920351148152


@numba.njit(cache=True)
def expm_batch(A):  # pragma: no cover - compiled
    """exp(A[i]) for a stack (m, n, n) by scaling and squaring with a Padé(13) approximant.

    scipy's stacked ``expm`` spends ~0.1-0.3 ms per 11×11 matrix in per-matrix Python
    dispatch; this loop does the same arithmetic in ~20 µs.
    """
    m, n = A.shape[0], A.shape[1]
    b = _PADE13
    out = np.empty_like(A)
    eye = np.eye(n)
    for i in range(m):
        a = A[i].copy()
        norm = 0.0
        for col in range(n):
            s_col = 0.0
            for row in range(n):
                s_col += abs(a[row, col])
            norm = max(norm, s_col)
        s = 0
        if norm > _THETA13:
            s = int(np.ceil(np.log2(norm / _THETA13)))
            a = a / 2.0**s
        a2 = a @ a
        a4 = a2 @ a2
        a6 = a4 @ a2
        u = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * eye)
        v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * eye
        r = np.ascontiguousarray(np.linalg.solve(v - u, v + u))
        for _ in range(s):
            r = r @ r
        out[i] = r
    return out


@numba.njit(cache=True)
def magnus4_exponents(a_s, a_k, a_c, k, c, h):  # pragma: no cover - compiled
    """Ω_j = h/2 (A1 + A2) + (√3/12) h² [A2, A1] with A_i = a_s + k[j, i] a_k + c[j, i] a_c.

    Building the (m, n, n) stack here avoids four temporaries of that size in numpy.
    """
    m, n = k.shape[0], a_s.shape[0]
    out = np.empty((m, n, n))
    w = np.sqrt(3.0) / 12.0 * h * h
    for j in range(m):
        a1 = a_s + k[j, 0] * a_k + c[j, 0] * a_c
        a2 = a_s + k[j, 1] * a_k + c[j, 1] * a_c
        out[j] = 0.5 * h * (a1 + a2) + w * (a2 @ a1 - a1 @ a2)
    return out
