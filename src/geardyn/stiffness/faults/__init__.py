"""Tooth faults as plug-ins that report section losses along the profile."""

from geardyn.stiffness.faults.base import GearSide, SectionLoss, ToothFault, section_properties

__all__ = ["GearSide", "SectionLoss", "ToothFault", "section_properties"]
