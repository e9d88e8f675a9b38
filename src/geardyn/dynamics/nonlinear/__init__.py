"""Nonlinear mesh: backlash and contact loss, periodic solutions, frequency sweeps, run-ups.

See :mod:`~geardyn.dynamics.nonlinear.mesh_force` for the contact law and the coast-flank
stiffness, :mod:`~geardyn.dynamics.nonlinear.reference` (event-located scipy) and
:mod:`~geardyn.dynamics.nonlinear.piecewise` (the fast path) for the solvers.
"""

from geardyn.dynamics.nonlinear.mesh_force import (
    COAST, DRIVE, SEPARATED, ContactModel, backlash_from_mapping, check_backlash, coast_shift, coast_stiffness, contact_state,
    geometric_backlash, mesh_force,
)
from geardyn.dynamics.nonlinear.piecewise import PiecewiseSystem, solve_piecewise
from geardyn.dynamics.nonlinear.reference import solve_events

__all__ = [
    "COAST", "DRIVE", "SEPARATED", "ContactModel", "PiecewiseSystem", "backlash_from_mapping", "check_backlash", "coast_shift",
    "coast_stiffness", "contact_state", "geometric_backlash", "mesh_force", "solve_events", "solve_piecewise",
]
