"""Mesh stiffness by the potential energy method: compliance components, faults, TVMS tables."""

from geardyn.stiffness.compliance import (
    ToothCompliance,
    foundation_compliance,
    foundation_root_angle,
    hertz_stiffness,
    involute_compliance,
    straight_root_compliance,
    tooth_compliance,
    trochoid_root_compliance,
)
from geardyn.stiffness.mesh import MeshStiffness, mesh_stiffness, natural_period_cycles, stiffness_from_config

__all__ = [
    "MeshStiffness",
    "ToothCompliance",
    "foundation_compliance",
    "foundation_root_angle",
    "hertz_stiffness",
    "involute_compliance",
    "mesh_stiffness",
    "natural_period_cycles",
    "stiffness_from_config",
    "straight_root_compliance",
    "tooth_compliance",
    "trochoid_root_compliance",
]
