"""Fixed Gauss–Legendre rules over arrays of intervals.

The compliance integrals are evaluated for hundreds of contact positions at once, so they
use one fixed rule per sub-interval instead of adaptive quadrature in a Python loop. Each
sub-interval is mapped through a sine substitution ``x = m + h·sin(πt/2)``: it clusters nodes
at both ends, which turns the square-root edges of a circular pit (the section loss behaves
like sqrt(r² − (x − u)²) near x = u ± r) into an analytic integrand, so the rule converges
exponentially whether or not a fault edge bounds the interval.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from geardyn.errors import ParameterError

__all__ = ["gauss_legendre", "mapped_nodes"]


@lru_cache(maxsize=32)
def gauss_legendre(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the ``order``-point Gauss–Legendre rule on [−1, 1] (read-only)."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 2:
        raise ParameterError(f"quad_order={order!r} is not an integer >= 2")
    t, w = np.polynomial.legendre.leggauss(int(order))
    t.setflags(write=False)
    w.setflags(write=False)
    return t, w


def mapped_nodes(edges: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Quadrature nodes and weights on consecutive sub-intervals.

    Parameters
    ----------
    edges
        Array ``(..., n_edges)`` of non-decreasing interval edges; sub-interval j runs from
        ``edges[..., j]`` to ``edges[..., j+1]`` (zero-length ones contribute nothing).
    order
        Gauss–Legendre points per sub-interval.

    Returns
    -------
    nodes, weights
        Arrays ``(..., n_edges − 1, order)``; ``sum(weights * f(nodes))`` integrates f over
        ``[edges[..., 0], edges[..., -1]]``.
    """
    t, w = gauss_legendre(order)
    lo = edges[..., :-1, None]
    hi = edges[..., 1:, None]
    mid = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo)
    s = 0.5 * np.pi * t
    nodes = mid + half * np.sin(s)
    weights = half * (0.5 * np.pi) * np.cos(s) * w
    return nodes, weights
