"""Solvers of the 6-DOF model, registered in :mod:`geardyn.dynamics.solvers.registry`.

Every public module of this package (a name without a leading underscore) is imported here
and registers its solvers with :func:`~geardyn.dynamics.solvers.registry.register_solver`;
``"auto"`` is resolved by :func:`~geardyn.dynamics.solvers.registry.resolve_solver`. Adding a
solver means adding one module (docs/dynamics.md, "Adding a solver").
"""

from __future__ import annotations

import importlib
import pkgutil

from geardyn.dynamics.solvers.registry import SOLVERS, SolverSpec, register_solver, resolve_solver, solver_names

__all__ = ["SOLVERS", "SolverSpec", "register_solver", "resolve_solver", "solver_names"]

for _info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
    if not _info.name.startswith("_") and _info.name != "registry":
        importlib.import_module(f"{__name__}.{_info.name}")
del _info
