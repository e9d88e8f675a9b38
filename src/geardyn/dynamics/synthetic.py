"""A synthetic mesh-stiffness table for solver tests, benchmarks and examples.

It mimics a TVMS without the potential-energy machinery: a smoothed square wave between a
single- and a double-contact level once per mesh cycle, and optionally a dip during the mesh
cycles of one pinion tooth (a "pit"), so that the table spans one pinion revolution. It has
the fields of :class:`geardyn.dynamics.model.StiffnessTable`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from geardyn.errors import ParameterError

__all__ = ["SyntheticStiffness", "synthetic_stiffness"]


@dataclass(frozen=True, eq=False)
class SyntheticStiffness:
    """A mesh-stiffness table (angle in rad of pinion rotation, k in N/m).

    Attributes
    ----------
    angle
        (n,) uniform pinion-rotation grid from 0, rad.
    k
        (n,) mesh stiffness there, N/m.
    period
        Pinion rotation after which the table repeats, rad.
    samples_per_mesh
        Table points per mesh cycle.
    n_mesh_cycles
        Mesh cycles per table period.
    """

    angle: np.ndarray = field(repr=False)
    k: np.ndarray = field(repr=False)
    period: float
    samples_per_mesh: int
    n_mesh_cycles: int


def synthetic_stiffness(
    n_teeth_pinion: int,
    *,
    samples_per_mesh: int = 200,
    k_single: float = 3.0e8,
    k_double: float = 4.5e8,
    contact_ratio: float = 1.6,
    edge_fraction: float = 0.05,
    dip: float = 0.0,
    dip_tooth: int = 0,
) -> SyntheticStiffness:
    """A square-ish stiffness wave, optionally with a dip once per pinion revolution.

    Parameters
    ----------
    n_teeth_pinion
        z1.
    samples_per_mesh
        Table points per mesh cycle.
    k_single, k_double
        Stiffness in single and double tooth contact, N/m.
    contact_ratio
        ε_α in (1, 2): the double-contact fraction of a mesh cycle is ε_α − 1.
    edge_fraction
        Width of the smooth (raised-cosine) transitions, as a fraction of a mesh cycle.
    dip
        Relative stiffness loss (0..1) during the double-contact phases in which tooth
        ``dip_tooth`` takes part, as a pit would cause. With ``dip > 0`` the table spans one
        pinion revolution (``n_mesh_cycles = z1``), otherwise one mesh cycle.
    dip_tooth
        Index of the "pitted" pinion tooth.

    Raises
    ------
    ParameterError
        A contact ratio outside (1, 2), a dip outside [0, 1) or transitions too wide for
        the contact ratio.
    """
    if not (1.0 < contact_ratio < 2.0):
        raise ParameterError(f"contact_ratio={contact_ratio!r} must lie in (1, 2)")
    if not (0.0 <= dip < 1.0):
        raise ParameterError(f"dip={dip!r} must lie in [0, 1)")
    if not (0.0 < edge_fraction < min(contact_ratio - 1.0, 2.0 - contact_ratio) / 2):
        raise ParameterError(f"edge_fraction={edge_fraction!r} is too wide for contact_ratio={contact_ratio!r}")
    n_cycles = n_teeth_pinion if dip > 0 else 1
    n = samples_per_mesh * n_cycles
    period = 2 * math.pi / n_teeth_pinion * n_cycles
    angle = np.arange(n) * (period / n)
    u = np.arange(n) / samples_per_mesh  # position in mesh cycles
    frac = u - np.floor(u)
    d = contact_ratio - 1.0  # double contact on frac in [0, d), single on [d, 1)

    def ramp(x):  # smooth 0 -> 1 over |x| < edge/2, raised cosine
        s = np.clip(x / edge_fraction + 0.5, 0.0, 1.0)
        return 0.5 - 0.5 * np.cos(math.pi * s)

    double = ramp(frac) * (1 - ramp(frac - d)) + ramp(frac - 1.0)
    k = k_single + (k_double - k_single) * double
    if dip > 0:
        # tooth j enters contact at cycle j and leaves at cycle j + ε_α: it takes part in the
        # double-contact phases of cycles j and j+1; scale the extra (second-pair) stiffness
        cycle = np.floor(u).astype(int)
        hit = (cycle == dip_tooth) | (cycle == (dip_tooth + 1) % n_teeth_pinion)
        k = np.where(hit, k * (1.0 - dip * double), k)
    return SyntheticStiffness(angle=angle, k=k, period=period, samples_per_mesh=samples_per_mesh,
                              n_mesh_cycles=n_cycles)
