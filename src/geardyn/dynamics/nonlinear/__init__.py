"""Nonlinear mesh: backlash and contact loss, periodic solutions, frequency sweeps, run-ups.

See :mod:`~geardyn.dynamics.nonlinear.mesh_force` for the contact law and the coast-flank
stiffness, :mod:`~geardyn.dynamics.nonlinear.reference` (event-located scipy) and
:mod:`~geardyn.dynamics.nonlinear.piecewise` (the fast path) for the solvers, and
:mod:`~geardyn.dynamics.nonlinear.solvers` for their registry entries.

The solvers' names are loaded on first use (PEP 562): the dispatch imports
:mod:`~geardyn.dynamics.nonlinear.solvers` to register the contact solvers, and a linear run
then pays for neither solver module (nor for scipy, which they import).
"""

from __future__ import annotations

from geardyn.dynamics.nonlinear.mesh_force import (
    COAST, DRIVE, SEPARATED, ContactModel, backlash_from_mapping, check_backlash, coast_shift, coast_stiffness, contact_state,
    geometric_backlash, mesh_force,
)

_PIECEWISE = ("PiecewiseSystem", "solve_piecewise")
_REFERENCE = ("solve_events",)

__all__ = [
    "COAST", "DRIVE", "SEPARATED", "ContactModel", "PiecewiseSystem", "backlash_from_mapping", "check_backlash", "coast_shift",
    "coast_stiffness", "contact_state", "geometric_backlash", "mesh_force", "solve_events", "solve_piecewise",
]


def __getattr__(name: str):
    if name in _PIECEWISE:
        from geardyn.dynamics.nonlinear import piecewise as module
    elif name in _REFERENCE:
        from geardyn.dynamics.nonlinear import reference as module
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(module, name)
    globals()[name] = value  # once loaded, an ordinary attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
