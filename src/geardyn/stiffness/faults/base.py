"""The fault plug-in protocol.

A tooth fault (a pit now; spalls and cracks later) tells the stiffness code how it reduces
the tooth's section along the profile. The stiffness code never special-cases a fault type:
it asks each fault on a tooth for its :class:`SectionLoss` at the quadrature heights, adds
the losses up (faults on one tooth must not overlap, so their losses are additive) and
recomputes contact width, area and second moment.

Coordinates: ``height`` x is measured along the tooth centreline from the root section;
``half_thickness`` h_x is the local half chordal thickness; the loaded flank is at +h_x.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np

from geardyn.geometry import SpurGear

__all__ = ["GearSide", "SectionLoss", "ToothFault", "section_properties"]

GearSide = Literal["pinion", "gear"]


@dataclass(frozen=True, eq=False)
class SectionLoss:
    """Material a fault removes from the tooth section at given heights (arrays, SI).

    Attributes
    ----------
    width
        ΔL: face width lost by the contact line at that height on the loaded flank, m.
    area
        ΔA: section area removed, m².
    first_moment
        ΔS: first moment of the removed area about the tooth centreline, m³ (positive towards
        the loaded flank).
    second_moment
        ΔJ: second moment of the removed area about the tooth centreline, m⁴.
    """

    width: np.ndarray
    area: np.ndarray
    first_moment: np.ndarray
    second_moment: np.ndarray

    def __add__(self, other: "SectionLoss") -> "SectionLoss":
        return SectionLoss(
            self.width + other.width,
            self.area + other.area,
            self.first_moment + other.first_moment,
            self.second_moment + other.second_moment,
        )


@runtime_checkable
class ToothFault(Protocol):
    """What the stiffness code needs from a fault.

    Attributes
    ----------
    gear
        ``"pinion"`` or ``"gear"``: which gear carries the fault.
    tooth
        Index of the faulted tooth on that gear (0 ≤ tooth < n_teeth); tooth pair i of the
        mesh couples pinion tooth ``i mod z1`` with gear tooth ``i mod z2``.
    """

    gear: GearSide
    tooth: int

    def validate(self, gear: SpurGear) -> None:
        """Raise :class:`~geardyn.errors.PitGeometryError` if the fault does not fit."""
        ...

    def breakpoints(self, gear: SpurGear) -> np.ndarray:
        """Heights (m) where the section loss is not smooth, e.g. a pit's lower/upper edge.

        They must include both ends of the fault's support: the section loss is zero below
        the lowest and above the highest breakpoint (the stiffness code relies on it and
        evaluates a fault only between them).
        """
        ...

    def section_loss(self, gear: SpurGear, height: np.ndarray, half_thickness: np.ndarray) -> SectionLoss:
        """The section loss at ``height`` (m) where the intact half thickness is ``half_thickness``."""
        ...

    # Optional hook ``contact_gaps(gear, height) -> (z_lo, z_hi)``: the face-width interval
    # (m, from the face both gears share as reference) lost by the contact line; with it the
    # Hertz width of a pair is L minus the union of both teeth's gaps, without it the faults'
    # ``width`` losses are added.
    #
    # Optional set-level hook, looked up on the fault's class: ``validate_together(faults,
    # gear)`` receives all faults of that class on one tooth and raises PitGeometryError if
    # they cannot coexist (e.g. overlapping pits, whose losses would be counted twice).


def section_properties(
    half_thickness: np.ndarray, face_width: float, loss: SectionLoss | None
) -> tuple[np.ndarray, np.ndarray]:
    """Area A_x (m²) and second moment I_x (m⁴, about the section's own centroid).

    The intact section is a rectangle 2h_x × L: A⁰ = 2h_xL, J⁰ = (2/3)h_x³L. With a loss
    (ΔA, ΔS, ΔJ about the centreline), the remaining section has A = A⁰ − ΔA, centroid
    ȳ = −ΔS/A and I = J⁰ − ΔJ − Aȳ². For one pit of width ΔL and depth δ this is the seed's
    Eq. 12 corrected (seed erratum 8): ΔI = ΔLδ³/12 + ΔA·A⁰·e²/(A⁰ − ΔA), e = h_x − δ/2.

    Parameters
    ----------
    half_thickness
        Intact half thickness h_x of the section, m (array).
    face_width
        Face width L, m.
    loss
        Section loss of the faults (about the centreline), or None for the intact section.

    Returns
    -------
    tuple of numpy.ndarray
        (A_x in m², I_x in m⁴), of the shape of ``half_thickness``.
    """
    h = half_thickness
    area0 = 2.0 * h * face_width
    inertia0 = (2.0 / 3.0) * h**3 * face_width
    if loss is None:
        return area0, inertia0
    area = area0 - loss.area
    ybar = -loss.first_moment / area
    inertia = inertia0 - loss.second_moment - area * ybar**2
    return area, inertia
