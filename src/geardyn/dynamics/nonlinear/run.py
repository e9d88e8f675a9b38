"""What a contact run's result is made of (:func:`model_of`, :func:`tacho_channel`, the
contact solvers' names); the run itself is ``simulate`` on the model that carries the contact
law (:func:`geardyn.dynamics.contact_runs.simulate_backlash` for a :class:`ContactModel`).

The result is a :class:`~geardyn.dynamics.results.SimulationResult` (the same channels, the
same NetCDF layout) with the contact channels: the contact state per sample, the
coast-flank stiffness, the loaded static transmission error and the switch instants, and
the contact figures in its summary (contact-loss fraction, impacts per pinion revolution,
mesh-force range). ``simulate(model_from_config(cfg), ...)`` of a config with ``[dynamics]
backlash`` gives the same result: the model carries its contact law.
"""

from __future__ import annotations

import numpy as np

from geardyn.dynamics.model import GearDynamicsModel
from geardyn.dynamics.nonlinear.mesh_force import ContactModel
from geardyn.dynamics.results import SimulationResult, contact_summary

__all__ = ["NonlinearResult", "contact_summary", "model_of", "tacho_channel"]

SOLVERS = ("piecewise", "scipy-events")


# one result type: a contact run is a SimulationResult with its contact channels
NonlinearResult = SimulationResult


def model_of(contact: ContactModel) -> GearDynamicsModel:
    """The model that carries the contact law ``contact``: its own model when that is the
    linear law of a linear model (play 0, k_c = k_d), else the model with the play and the
    coast table (:meth:`GearDynamicsModel.with_backlash`).

    Parameters
    ----------
    contact
        The contact law.
    """
    m = contact.model
    if m.backlash is None and contact.backlash == 0.0 and np.array_equal(contact.coast_table, m.stiffness):
        return m
    return m.with_backlash(contact.backlash, contact.coast_table)


def tacho_channel(angle: np.ndarray) -> np.ndarray:
    """1 in each sample whose nominal angle first reaches a new multiple of 2π (0 at t = 0).

    Parameters
    ----------
    angle
        Nominal pinion angle per sample, rad (non-decreasing).
    """
    rev = np.floor(np.asarray(angle) / (2 * np.pi) + 1e-12)
    out = np.zeros(rev.size, dtype=np.int8)
    out[0] = 1
    out[1:] = rev[1:] > rev[:-1]
    return out


