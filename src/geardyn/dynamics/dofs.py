"""The degrees of freedom of the 6-DOF model, in the order of every state vector.

``y1``, ``y2``: lateral displacements of pinion and gear along the line of action (m);
``theta1``, ``theta2``, ``theta_m``, ``theta_L``: rotations of pinion, gear, motor and load
(rad, deviations from the nominal rotation). A module of its own so that the model and the
analyses of it (:mod:`geardyn.dynamics.modal`) share one definition without importing each
other.
"""

from __future__ import annotations

__all__ = ["DOF_NAMES", "DOF_UNITS"]

DOF_NAMES = ("y1", "y2", "theta1", "theta2", "theta_m", "theta_L")
DOF_UNITS = ("m", "m", "rad", "rad", "rad", "rad")
