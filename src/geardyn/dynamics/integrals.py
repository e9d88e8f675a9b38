"""Time averages of a simulated record as integrals of the piecewise solution.

The record's samples can skip table nodes (at 3000 rpm the output takes every second node),
and the mesh stiffness changes by up to ~50 % inside one table interval, so sample means are
biased (the sample mean of the mesh force misses T_m/r_b1 by 7.8e-4 there). The exponential
solvers therefore hand over the states at every integration step and at its midpoint; each
step lies inside one table interval, where every channel is smooth (the kinks of k(t) are at
the step ends), and Simpson's rule on each step,

    ∫_step g dt = h/6 (g(t_j) + 4 g(t_j + h/2) + g(t_j + h)) + O(h⁵ g⁗),

integrates every channel to O(h⁴) overall with the kinks exactly at panel ends. Summing the
steps of one period gives the steady state's averages; sums over pieces of a record add up.

Reference: Davis, P. J., Rabinowitz, P. (1984). Methods of Numerical Integration, 2nd ed.,
Academic Press, §2.1 (Simpson's rule and its error term).
"""

from __future__ import annotations

import numpy as np

from geardyn.dynamics.model import GearDynamicsModel

__all__ = ["average", "channels", "simpson_sums"]


def channels(model: GearDynamicsModel, angle: np.ndarray, q: np.ndarray, qd: np.ndarray) -> dict:
    """The written channels from the states at given pinion angles.

    Parameters
    ----------
    model
        The model.
    angle
        (n,) pinion angles at which k is read (Ω t, or the simulated angle), rad.
    q, qd
        (n, 6) deviation displacements (m, rad) and velocities (m/s, rad/s).

    Returns
    -------
    dict
        ``q``, ``qd``, ``qdd`` (n, 6) in m, rad and their rates; ``dte`` (m),
        ``mesh_force`` (N), ``mesh_stiffness`` (N/m), (n,).
    """
    k = model.mesh_stiffness_at(angle)
    c = model.mesh_damping_at(k)
    p = model.mesh_vector
    dte, dte_dot = q @ p, qd @ p
    force = k * dte + c * dte_dot
    # M q̈ = f − C_s q̇ − K_s q − p F   (exact, with the same k(t) the solvers used)
    acc = (model.forcing - qd @ model.structural_damping - q @ model.structural_stiffness
           - np.outer(force, p)) / np.diag(model.mass_matrix)
    return {"q": q, "qd": qd, "qdd": acc, "dte": dte, "mesh_force": force, "mesh_stiffness": k}


_AVERAGED = ("q", "qd", "qdd", "dte", "mesh_force")


def simpson_sums(model: GearDynamicsModel, speed: float, t0: float, h: float, q: np.ndarray, qd: np.ndarray,
                 q_mid: np.ndarray, qd_mid: np.ndarray) -> dict:
    """Integrals of each channel and of its square over consecutive steps (Simpson per step).

    Parameters
    ----------
    model
        The model.
    speed
        Pinion speed Ω, rad/s.
    t0
        Time of the first node, s.
    h
        Step, s.
    q, qd
        (N + 1, 6) states at the nodes t0 + j h, j = 0..N.
    q_mid, qd_mid
        (N, 6) states at the step midpoints t0 + (j + ½) h.

    Returns
    -------
    dict
        ``{channel: (∫ g dt, ∫ g² dt)}`` for ``q``, ``qd``, ``qdd``, ``dte``, ``mesh_force``
        (units of the channel times s, and squared times s), and ``span_s`` = N h.
    """
    n = q_mid.shape[0]
    nodes = channels(model, speed * (t0 + h * np.arange(n + 1)), q, qd)
    mids = channels(model, speed * (t0 + h * (np.arange(n) + 0.5)), q_mid, qd_mid)
    w = np.full(n + 1, 2.0)
    w[0] = w[-1] = 1.0
    out: dict = {"span_s": n * h}
    for name in _AVERAGED:
        a, b = nodes[name], mids[name]
        out[name] = tuple(h / 6.0 * (np.tensordot(w, f(a), axes=1) + 4.0 * np.sum(f(b), axis=0))
                          for f in (lambda x: x, np.square))
    return out


def average(sums: list[dict]) -> dict:
    """Means and mean squares from the sums of consecutive pieces of a record.

    Parameters
    ----------
    sums
        Results of :func:`simpson_sums` for consecutive pieces.

    Returns
    -------
    dict
        ``{channel: (mean, mean_square)}`` and ``span_s``, the length averaged over, s.
    """
    span = float(sum(s["span_s"] for s in sums))
    out: dict = {"span_s": span}
    for name in _AVERAGED:
        out[name] = tuple(sum(s[name][i] for s in sums) / span for i in (0, 1))
    return out
