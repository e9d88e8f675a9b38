"""Solver registry: each entry maps a solver name to ``solve(model, sampling, *, initial,
progress, **options) -> (q, qd, info)`` with q, qd the (n, 6) deviation displacements and
velocities on the output grid. ``"auto"`` is resolved by :func:`resolve_solver`."""

from __future__ import annotations

from functools import partial
from typing import Literal

from geardyn.dynamics.solvers.exponential import solve_march, solve_steady
from geardyn.dynamics.solvers.reference import solve_scipy
from geardyn.errors import ParameterError

__all__ = ["SOLVERS", "SolverName", "resolve_solver"]

SolverName = Literal["auto", "steady", "march", "scipy-rk45", "scipy-radau"]

SOLVERS = {
    "steady": solve_steady,
    "march": solve_march,
    "scipy-rk45": partial(solve_scipy, method="RK45"),
    "scipy-radau": partial(solve_scipy, method="Radau"),
}

# options each solver accepts besides initial and progress
SOLVER_OPTIONS = {
    "steady": frozenset(),
    "march": frozenset(),
    "scipy-rk45": frozenset({"rtol", "atol", "max_steps", "max_step", "stiffness_angle"}),
    "scipy-radau": frozenset({"rtol", "atol", "max_step", "stiffness_angle"}),
}


def resolve_solver(solver: str, *, initial, stiffness_angle: str | None = None) -> str:
    """``"auto"``: the periodic steady state for a constant-speed run without an initial
    state, else the Magnus march; with ``stiffness_angle="simulated"`` (a nonlinear model,
    which the fast solvers cannot take) ``scipy-radau``, stiff-safe. Never an explicit
    method, which a stiff set could hang."""
    if solver == "auto":
        if stiffness_angle == "simulated":
            return "scipy-radau"
        return "steady" if initial is None else "march"
    if solver not in SOLVERS:
        raise ParameterError(f"solver={solver!r} is not one of auto, {', '.join(SOLVERS)}")
    return solver
