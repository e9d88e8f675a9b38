"""Periodic solutions of the backlash model: Poincaré test, shooting, Floquet multipliers.

Superposition does not hold with contact loss, so the linear ``steady`` solver's (I − Φ)⁻¹g
has no counterpart. Instead, at one speed:

1. march a transient (continuing from a given state) with the fast path;
2. sample the Poincaré map (the state at every stiffness-table period T) over
   ``poincare_periods`` periods and look for the smallest m ≤ ``max_multiple`` with
   P_{k+m} = P_k (to ``poincare_tol`` of the orbit's size): m = 1 is the periodic response,
   m > 1 a sub-harmonic of order m; none is an aperiodic response (quasi-periodic or
   chaotic, or a transient slower than the run), which is reported, not hidden;
3. for a periodic (or sub-harmonic) response, refine the orbit by shooting: Newton on
   F(x) = Φ_{mT}(x) − x for the 10-state x of the reduced system, with the Jacobian of the
   m-period map by forward differences (10 extra periods per iteration). The eigenvalues of
   that Jacobian at the converged orbit are the Floquet multipliers (the contact switches
   included, because the differences are taken through the switched map); the orbit is
   stable when all have |μ| < 1.

References
----------
Nayfeh, A. H., Balachandran, B. (1995). Applied Nonlinear Dynamics, ch. 3 and 7 (shooting,
Floquet theory, Poincaré maps). Wiley. doi:10.1002/9783527617548
Kahraman, A., Singh, R. (1990). Non-linear dynamics of a spur gear pair. J. Sound Vib.
142(1), 49–75 (the same steps for the gear pair with backlash).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from geardyn.dynamics.nonlinear.piecewise import PiecewiseSystem
from geardyn.dynamics.nonlinear.reference import initial_contact_state
from geardyn.errors import ParameterError

__all__ = ["PeriodicSearch", "find_periodic", "state_of"]


def state_of(system: PiecewiseSystem, x: np.ndarray) -> int:
    """The contact state of a scaled reduced state x (11,) from its δ and δ̇.

    Parameters
    ----------
    system
        The piecewise system (its mesh vector and scaling).
    x
        Scaled state [z, ż/ω0, 1].
    """
    pr, w0 = system.drive.mesh_vector, system.drive.omega0
    return initial_contact_state(float(pr @ x[:5]), float(w0 * pr @ x[5:10]), system.contact.backlash)


@dataclass(frozen=True, eq=False)
class PeriodicSearch:
    """The outcome of :func:`find_periodic` at one speed.

    Attributes
    ----------
    kind
        ``"periodic"`` (period T of the table), ``"subharmonic"`` (period m T, m > 1) or
        ``"aperiodic"`` (no repetition within ``max_multiple`` periods).
    multiple
        m (0 when aperiodic).
    x0
        The orbit's scaled state at a period boundary (after shooting), or the last state.
    state0
        Its contact state.
    floquet
        Floquet multipliers of the m-period map (empty when aperiodic or not converged).
    newton_iterations, residual
        Shooting iterations and the final ‖Φ(x) − x‖/‖x‖.
    note
        One line for the user (what was found, and why an orbit is not trusted).
    """

    kind: str
    multiple: int
    x0: np.ndarray = field(repr=False)
    state0: int
    floquet: np.ndarray = field(repr=False)
    newton_iterations: int
    residual: float
    note: str

    @property
    def floquet_radius(self) -> float:
        """max |μ| (NaN when none were computed)."""
        return float(np.max(np.abs(self.floquet))) if self.floquet.size else float("nan")

    @property
    def stable(self) -> bool:
        """All Floquet multipliers inside the unit circle."""
        return bool(self.floquet.size) and self.floquet_radius < 1.0


def _period_map(system: PiecewiseSystem, x: np.ndarray, n_samples: int) -> np.ndarray:
    y = x.copy()
    system.march(y, state_of(system, y), n_samples, event_capacity=16)
    return y


def find_periodic(system: PiecewiseSystem, x: np.ndarray, state: int, *, transient_periods: int,
                  poincare_periods: int = 24, max_multiple: int = 8, poincare_tol: float = 1e-3,
                  newton_tol: float = 1e-10, max_newton: int = 12) -> tuple[PeriodicSearch, np.ndarray, int]:
    """Transient, Poincaré test and shooting at one speed (module docstring).

    Parameters
    ----------
    system
        The piecewise system of the speed (its sampling's record length is not used).
    x, state
        Scaled start state (11,) at a period boundary and its contact state (not modified).
    transient_periods
        Periods marched before the Poincaré test.
    poincare_periods
        Periods sampled for the test (≥ 2 max_multiple).
    max_multiple
        Largest sub-harmonic order looked for.
    poincare_tol
        Repetition tolerance, relative to the orbit's size.
    newton_tol
        Shooting stops when ‖Φ(x) − x‖ ≤ newton_tol ‖x‖.
    max_newton
        Newton iterations at most.

    Returns
    -------
    search : PeriodicSearch; x_end, state_end : the state after the marched periods (for the
    next speed of a sweep).

    Raises
    ------
    ParameterError
        Counts below 1, or fewer Poincaré periods than 2 max_multiple.
    """
    if transient_periods < 0 or max_multiple < 1 or poincare_periods < 2 * max_multiple:
        raise ParameterError("need transient_periods >= 0, max_multiple >= 1 and poincare_periods >= 2 max_multiple")
    sp = system.sampling.samples_per_period
    y = np.array(x, dtype=float)
    if transient_periods:
        _, state, _, _, _ = system.march(y, state, transient_periods * sp, event_capacity=16)
    points = np.empty((poincare_periods + 1, 11))
    points[0] = y
    for k in range(poincare_periods):
        _, state, _, _, _ = system.march(y, state, sp, event_capacity=16)
        points[k + 1] = y
    x_end, state_end = y.copy(), state
    z = points[:, :10]
    size = max(float(np.max(np.ptp(z, axis=0))), float(np.max(np.abs(z))) * 1e-6, 1e-300)
    multiple = 0
    for m in range(1, max_multiple + 1):
        if np.max(np.abs(z[m:] - z[:-m])) <= poincare_tol * max(size, float(np.max(np.abs(z)))):
            multiple = m
            break
    if multiple == 0:
        note = (f"aperiodic: the Poincaré points do not repeat within {max_multiple} periods after "
                f"{transient_periods} periods of transient (quasi-periodic or chaotic response)")
        return PeriodicSearch("aperiodic", 0, x_end, state_end, np.empty(0), 0, float("nan"), note), x_end, state_end
    # shooting on the m-period map from the last Poincaré point
    n_map = multiple * sp
    xs = points[-1].copy()
    scale = np.maximum(np.abs(z).max(axis=0), 1e-12 * np.abs(z).max())
    residual = float("inf")
    jac = None
    it = 0
    for it in range(1, max_newton + 1):
        fx = _period_map(system, xs, n_map)
        r = fx[:10] - xs[:10]
        residual = float(np.linalg.norm(r) / max(np.linalg.norm(xs[:10]), 1e-300))
        jac = np.empty((10, 10))
        for i in range(10):
            e = 1e-7 * scale[i]
            xp = xs.copy()
            xp[i] += e
            jac[:, i] = (_period_map(system, xp, n_map)[:10] - fx[:10]) / e
        if residual <= newton_tol:
            break
        try:
            dx = np.linalg.solve(jac - np.eye(10), -r)
        except np.linalg.LinAlgError:
            break
        xs[:10] += dx
    mu = np.linalg.eigvals(jac) if jac is not None else np.empty(0)
    kind = "periodic" if multiple == 1 else "subharmonic"
    rho = float(np.max(np.abs(mu))) if mu.size else float("nan")
    if residual > max(newton_tol, 1e-7):
        note = f"{kind} by the Poincaré test (m = {multiple}); shooting did not converge (residual {residual:.2g})"
    elif rho >= 1.0:
        note = f"{kind} orbit found by shooting but unstable (max |mu| = {rho:.4g}); the attracting response differs"
    else:
        note = f"{kind} (period {multiple} T), stable: max |mu| = {rho:.4g}"
    return (PeriodicSearch(kind, multiple, xs, state_of(system, xs), mu, it, residual, note),
            x_end, state_end)
