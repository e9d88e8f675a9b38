"""Tooth faults as plug-ins that report section losses along the profile."""

from geardyn.stiffness.faults.base import GearSide, SectionLoss, ToothFault, section_properties
from geardyn.stiffness.faults.chip import Chip
from geardyn.stiffness.faults.crack import RootCrack
from geardyn.stiffness.faults.pits import Pit, validate_pits
from geardyn.stiffness.faults.spall import Spall
from geardyn.stiffness.faults.wear import Wear

__all__ = ["Chip", "GearSide", "Pit", "RootCrack", "SectionLoss", "Spall", "ToothFault", "Wear", "section_properties",
           "validate_pits"]
