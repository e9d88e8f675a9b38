"""Tooth faults as plug-ins that report section losses along the profile."""

from geardyn.stiffness.faults.base import GearSide, SectionLoss, ToothFault, section_properties
from geardyn.stiffness.faults.pits import Pit, validate_pits

__all__ = ["GearSide", "Pit", "SectionLoss", "ToothFault", "section_properties", "validate_pits"]
