"""geardyn: spur-gear dynamics with tooth pitting.

The pipeline runs geometry → stiffness (healthy and faulted) → dynamics → signals →
sensitivity/sweeps → report. Import the pieces from their sub-packages, e.g.
``from geardyn.geometry import SpurGear, GearPair``.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
