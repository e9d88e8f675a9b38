"""Batched small-matrix kernels of the exponential solvers, in plain numpy (no JIT).

Everything here works on stacks of small (11×11) matrices with batched ``@``, so a first
run costs no compilation: the sequential parts (chaining propagators over a period) are
blocked so that each Python-level step multiplies a whole batch.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["chain_product", "expm_batch", "prefix_states"]

# Taylor coefficients 1/i!, i = 0..19. With ‖A/2^s‖₁ ≤ 1 the truncation error of the degree-19
# polynomial is below 1/20! ≈ 4e-19 relative (Moler & Van Loan, "Nineteen dubious ways to
# compute the exponential of a matrix, twenty-five years later", SIAM Review 45(1), 2003,
# doi:10.1137/S00361445024180, method 3 with scaling and squaring).
_TAYLOR = np.array([1.0 / math.factorial(i) for i in range(20)])


def expm_batch(a: np.ndarray) -> np.ndarray:
    """exp(a[i]) for a stack (m, n, n) by scaling, a degree-19 Taylor polynomial and squaring.

    The polynomial is evaluated as Σ_i B_i (A⁴)^i with B_i cubic in A (Paterson–Stockmeyer):
    7 batched products, plus one squaring per halving. Only products, no solves: batched
    ``@`` on 11×11 matrices costs ~2 µs each, a batched ``solve`` ~25 µs.

    Parameters
    ----------
    a
        (m, n, n) real matrices.

    Returns
    -------
    numpy.ndarray
        (m, n, n) exponentials.
    """
    a = np.asarray(a, dtype=float)
    m, n = a.shape[0], a.shape[-1]
    if m == 0:
        return a.copy()
    norm = np.max(np.sum(np.abs(a), axis=1), axis=1)  # 1-norm of each matrix
    s = np.zeros(m, dtype=np.int64)
    big = norm > 1.0
    s[big] = np.ceil(np.log2(norm[big])).astype(np.int64)
    a = a / np.exp2(s)[:, None, None]
    eye = np.broadcast_to(np.eye(n), a.shape)
    a2 = a @ a
    a3 = a2 @ a
    a4 = a2 @ a2
    c = _TAYLOR

    def block(i):
        return c[4 * i] * eye + c[4 * i + 1] * a + c[4 * i + 2] * a2 + c[4 * i + 3] * a3

    r = block(4)
    for i in (3, 2, 1, 0):
        r = r @ a4 + block(i)
    for level in range(int(s.max())):
        sel = s > level
        if sel.all():
            r = r @ r
        else:
            r[sel] = r[sel] @ r[sel]
    return r


def chain_product(p: np.ndarray, index: np.ndarray) -> np.ndarray:
    """P[index[N−1]] ⋯ P[index[1]] P[index[0]] (the product of a sequence of propagators).

    Blocked: the sequence is cut into ~√N blocks whose products are formed side by side
    (one batched product per position in a block), then the block products are chained.

    Parameters
    ----------
    p
        (m, n, n) propagators.
    index
        (N,) integer indices into ``p``.

    Returns
    -------
    numpy.ndarray
        (n, n).
    """
    n = p.shape[-1]
    steps = np.asarray(index, dtype=np.int64)
    if steps.size == 0:
        return np.eye(n)
    blocks = _block_products(p, steps)
    out = blocks[0]
    for b in blocks[1:]:
        out = b @ out
    return out


def _block_products(p: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Products of consecutive blocks of ~√N steps, (n_blocks, n, n)."""
    total = steps.size
    length = max(1, int(math.isqrt(total)))
    n_blocks = -(-total // length)
    pad = n_blocks * length - total
    grid = np.concatenate([steps, np.full(pad, -1, dtype=np.int64)]).reshape(n_blocks, length)
    n = p.shape[-1]
    out = np.broadcast_to(np.eye(n), (n_blocks, n, n)).copy()
    for col in range(length):
        idx = grid[:, col]
        live = idx >= 0
        if live.all():
            out = p[idx] @ out
        else:
            out[live] = p[idx[live]] @ out[live]
    return out


def prefix_states(p: np.ndarray, index: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """States x_0 = x0, x_{j+1} = P[index[j]] x_j for j < N, as an (N + 1, n) array.

    Blocked like :func:`chain_product`: block products, then the block start states in
    sequence, then all blocks side by side (one batched mat-vec per position in a block).
    ``x0`` may also be (n, c), a set of c start states, giving (N + 1, n, c).

    Parameters
    ----------
    p
        (m, n, n) propagators.
    index
        (N,) integer indices into ``p``.
    x0
        (n,) or (n, c) start state(s).

    Returns
    -------
    numpy.ndarray
        (N + 1, n) or (N + 1, n, c).
    """
    steps = np.asarray(index, dtype=np.int64)
    x0 = np.asarray(x0, dtype=float)
    vec = x0.ndim == 1
    x = x0[:, None] if vec else x0
    total = steps.size
    if total == 0:
        out = x[None].copy()
        return out[..., 0] if vec else out
    length = max(1, int(math.isqrt(total)))
    n_blocks = -(-total // length)
    pad = n_blocks * length - total
    grid = np.concatenate([steps, np.full(pad, -1, dtype=np.int64)]).reshape(n_blocks, length)
    blocks = _block_products(p, steps)
    starts = np.empty((n_blocks,) + x.shape)
    starts[0] = x
    for b in range(1, n_blocks):
        starts[b] = blocks[b - 1] @ starts[b - 1]
    out = np.empty((n_blocks, length + 1) + x.shape)
    out[:, 0] = starts
    cur = starts
    for col in range(length):
        idx = grid[:, col]
        live = idx >= 0
        nxt = cur.copy()
        nxt[live] = p[idx[live]] @ cur[live]
        out[:, col + 1] = nxt
        cur = nxt
    # block b's last state is block b+1's first: keep each block's first `length` states
    states = np.concatenate([out[:, :length].reshape((-1,) + x.shape)[:total], out[-1:, length - pad]])
    return states[..., 0] if vec else states
