"""Involute spur-gear geometry: single gears, pairs, the line of action."""

from geardyn.geometry.gear import SpurGear, involute
from geardyn.geometry.pair import GearPair

__all__ = ["GearPair", "SpurGear", "involute"]
