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
