"""The seed's pitting results (Fig. 3, Tables 2 and 3) computed from the model.

The seed shows, for a pair at 100 rpm (speed does not enter a quasi-static TVMS), the healthy
mesh stiffness (Fig. 3a), pitted stiffness "under 25 % to 50 % pitting" with pits near the
root, the pitch point and the tip (Fig. 3b, c; Table 2) and series in pit depth and width
(Fig. 3d; Table 3). None of its cases is defined numerically, so geardyn fixes them here, and
every number in the tables below is computed, never typed in.

Pit positions (seed erratum 14). Table 2's "pit centre 0.00 / 0.52 / 1.05 rad" is not
defined; it stands for near the root / around the pitch point / near the tip. geardyn places
a row of pits (:func:`~geardyn.stiffness.faults.pits.pit_row`) at the physical heights

* ``root``: the lowest centre at which the pit lies wholly on the active profile,
  u = x_act + r (x_act: where contact starts on the pinion, ends on the gear);
* ``pitch``: the height of the flank point at the pitch circle;
* ``tip``: the highest centre that fits below the tip, u = x_tip − r;

and reports the phase of each centre in the tooth's meshing window
(:func:`~geardyn.stiffness.faults.pits.mesh_phase_of_height`: 0 at engagement, 1 at release).
On the driving pinion the contact climbs the flank, so root → early, tip → late; on the
driven gear it descends, so the order reverses.

Table 3's "pitting depth/width 0.10, 0.25, 0.50" is read as: depths of 0.10, 0.25 and
0.50 mm, and widths as the fraction ΔL/L of the face width lost along the row's centre line
(0.10, 0.25, 0.50), i.e. pit radius r = f·L/(2n) for a row of n pits.

Timing classes (Table 2's "early / middle / late in the meshing cycle") use the phase of the
largest local loss: early < 1/3 ≤ middle < 2/3 ≤ late.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from geardyn.errors import ParameterError
from geardyn.geometry import GearPair
from geardyn.stiffness.faults.base import GearSide
from geardyn.stiffness.faults.pits import Pit, active_band, mesh_phase_of_height, pit_row, pitch_height
from geardyn.stiffness.faults.severity import SEVERITY_LEVELS, severity_layout
from geardyn.stiffness.faults.summary import damage_summary
from geardyn.stiffness.mesh import MeshStiffness, mesh_stiffness

__all__ = [
    "DEPTHS",
    "POSITIONS",
    "SEED_PIT_CENTRE_RAD",
    "WIDTHS",
    "Fig3Data",
    "SeedCase",
    "fig3_data",
    "pitch_height",
    "position_height",
    "table2",
    "table3",
    "timing_class",
]

POSITIONS = ("root", "pitch", "tip")
SEED_PIT_CENTRE_RAD = {"root": 0.00, "pitch": 0.52, "tip": 1.05}  # Table 2's labels, undefined
DEPTHS = (0.10e-3, 0.25e-3, 0.50e-3)  # m
WIDTHS = (0.10, 0.25, 0.50)  # lost fraction ΔL/L of the face width along the row

# the reference pit row of the position study and of the series (seed Fig. 2: pits spread
# across the face width): 4 pits, radius 0.5 mm, depth 0.25 mm
ROW_PITS = 4
ROW_RADIUS = 0.5e-3
ROW_DEPTH = 0.25e-3
SERIES_RADIUS = 1.0e-3  # radius of the depth series (pits at the pitch point)


def position_height(pair: GearPair, position: str, *, radius: float, gear: GearSide = "pinion") -> float:
    """Centre height (m) of a pit of ``radius`` at ``position`` (root / pitch / tip), erratum 14.

    Parameters
    ----------
    pair
        The gear pair.
    position
        ``"root"`` (lowest centre wholly on the active profile, x_act + r), ``"pitch"`` (the
        pitch-point height) or ``"tip"`` (highest centre below the tip, x_tip − r).
    radius
        Pit mouth radius, m.
    gear
        ``"pinion"`` or ``"gear"``: whose flank.

    Returns
    -------
    float
        Height along the tooth centreline from the root section, m.

    Raises
    ------
    ParameterError
        An unknown ``position``.
    PitGeometryError
        ``gear`` is not ``"pinion"`` or ``"gear"``.
    """
    lo, hi = active_band(pair, gear=gear)
    if position == "root":
        return lo + radius
    if position == "pitch":
        return pitch_height(pair, gear=gear)
    if position == "tip":
        return hi - radius
    raise ParameterError(f"position={position!r} must be one of {', '.join(POSITIONS)}")


def timing_class(phase: float | None) -> str:
    """``early`` / ``middle`` / ``late`` for a phase in the meshing window (thirds).

    Parameters
    ----------
    phase
        Phase in the meshing window, 0 (engagement) .. 1 (release), or None.

    Returns
    -------
    str
        ``"early"`` (< 1/3), ``"middle"`` (< 2/3), ``"late"``, or ``"none"`` for None.
    """
    if phase is None:
        return "none"
    return "early" if phase < 1 / 3 else ("middle" if phase < 2 / 3 else "late")


@dataclass(frozen=True, eq=False)
class SeedCase:
    """One pitted case: its layout, full-revolution table and damage summary.

    Parameters
    ----------
    label
        Name of the case (e.g. ``"root"``, ``"25%"``, ``"depth 0.25 mm"``).
    pits
        The pit layout.
    table
        Its mesh-stiffness table with the pits (stiffness in N/m).
    summary
        :func:`~geardyn.stiffness.faults.summary.damage_summary` of ``table`` against the
        healthy table.
    """

    label: str
    pits: tuple[Pit, ...]
    table: MeshStiffness = field(repr=False)
    summary: dict[str, Any] = field(repr=False)


@dataclass(frozen=True, eq=False)
class Fig3Data:
    """Everything the seed's Fig. 3 and Tables 2–3 show, computed.

    Attributes
    ----------
    pair
        The gear pair.
    gear, tooth
        The damaged tooth of every case.
    healthy
        Healthy table over the same period as the cases (a revolution of the damaged gear).
    positions
        ``root`` / ``pitch`` / ``tip``: a row of pits at each position (Fig. 3b, c; Table 2).
    severities
        ``25%`` / ``50%``: the deterministic severity layouts (Fig. 3b, c).
    depths
        Depth series at the pitch point, keyed by depth in m (Fig. 3d; Table 3).
    widths
        Width series at the pitch point, keyed by the lost face-width fraction (Fig. 3d; Table 3).
    """

    pair: GearPair
    gear: str
    tooth: int
    healthy: MeshStiffness = field(repr=False)
    positions: dict[str, SeedCase] = field(repr=False)
    severities: dict[str, SeedCase] = field(repr=False)
    depths: dict[float, SeedCase] = field(repr=False)
    widths: dict[float, SeedCase] = field(repr=False)


def fig3_data(
    pair: GearPair, *, gear: GearSide = "pinion", tooth: int = 0, samples_per_mesh: int = 200,
    foundation: bool = True, depths=DEPTHS, widths=WIDTHS,
) -> Fig3Data:
    """Compute the seed's Fig. 3 cases on ``pair`` (the seed's: the ``classic-19-48`` preset's).

    Parameters
    ----------
    pair
        The gear pair (e.g. ``load_preset("classic-19-48").pair``; a stiffness module does
        not read presets, which sit above it).
    gear
        ``"pinion"`` or ``"gear"``: the damaged gear of every case.
    tooth
        Index of the damaged tooth.
    samples_per_mesh
        Samples per meshing cycle of every stiffness table.
    foundation
        Include the fillet-foundation compliance.
    depths
        Pit depths of the depth series, m.
    widths
        Lost face-width fractions ΔL/L of the width series, dimensionless.

    Returns
    -------
    Fig3Data

    Raises
    ------
    PitGeometryError
        If a case does not fit on the pair's teeth.
    """
    options = dict(samples_per_mesh=samples_per_mesh, foundation=foundation)
    period = pair.side(gear).n_teeth  # a revolution of it
    healthy_one = mesh_stiffness(pair, **options)
    healthy = mesh_stiffness(pair, n_mesh_cycles=period, **options)

    def case(label: str, pits) -> SeedCase:
        table = mesh_stiffness(pair, faults=pits, **options)
        return SeedCase(label, tuple(pits), table, damage_summary(table, healthy_one))

    kw = dict(gear=gear, tooth=tooth)
    positions = {
        name: case(
            name,
            pit_row(pair, height=position_height(pair, name, radius=ROW_RADIUS, gear=gear), n_pits=ROW_PITS,
                    radius=ROW_RADIUS, depth=ROW_DEPTH, **kw),
        )
        for name in POSITIONS
    }
    severities = {
        name: case(name, severity_layout(pair, s, **kw)) for name, s in SEVERITY_LEVELS.items() if s > 0
    }
    x_pitch = pitch_height(pair, gear=gear)
    depth_cases = {
        float(d): case(
            f"depth {d * 1e3:.2f} mm",
            pit_row(pair, height=x_pitch, n_pits=ROW_PITS, radius=SERIES_RADIUS, depth=d, **kw),
        )
        for d in depths
    }
    width = pair.side(gear).face_width
    width_cases = {
        float(f): case(
            f"width {f:.2f} L",
            pit_row(pair, height=x_pitch, n_pits=ROW_PITS, radius=f * width / (2 * ROW_PITS), depth=ROW_DEPTH, **kw),
        )
        for f in widths
    }
    return Fig3Data(pair, gear, tooth, healthy, positions, severities, depth_cases, width_cases)


def table2(data: Fig3Data) -> list[dict[str, Any]]:
    """The seed's Table 2 computed: when in the meshing cycle each pit position drops the stiffness.

    One row per position with the seed's label, the physical centre (height, radius from the
    axis, phase of the centre in the window), the phases (0..1) of the loss's onset, peak,
    loss-weighted centroid and release, the timing class of the peak, and the largest and the
    window-mean local loss (%).

    Parameters
    ----------
    data
        The output of :func:`fig3_data`.

    Returns
    -------
    list of dict
        One dict per position; lengths in mm (``centre_height_mm``, ``centre_radius_mm``),
        phases dimensionless, losses in %.
    """
    rows = []
    for name, c in data.positions.items():
        p = c.pits[0]
        s = c.summary
        rows.append(
            {
                "position": name,
                "seed_pit_centre_rad": SEED_PIT_CENTRE_RAD[name],
                "centre_height_mm": p.height * 1e3,
                "centre_radius_mm": p.centre_radius(data.pair) * 1e3,
                "centre_phase": mesh_phase_of_height(data.pair, p.height, gear=p.gear),
                "onset_fraction": s["loss_onset_fraction"],
                "peak_fraction": s["loss_peak_fraction"],
                "timing_fraction": s["loss_timing_fraction"],
                "release_fraction": s["loss_release_fraction"],
                "timing": timing_class(s["loss_peak_fraction"]),
                "max_loss_percent": s["max_loss_percent"],
                "window_mean_loss_percent": s["window_mean_loss_percent"],
            }
        )
    return rows


def table3(data: Fig3Data) -> list[dict[str, Any]]:
    """The seed's Table 3 computed: how much stiffness each pit depth and width removes.

    Rows: the healthy reference, then the depth series and the width series, each with the
    largest local loss, the mean local loss over the damaged tooth's window, the loss of the
    revolution mean (all %), and the minimum stiffness (N/m).

    Parameters
    ----------
    data
        The output of :func:`fig3_data`.

    Returns
    -------
    list of dict
        Keys ``series``, ``value`` (depth in mm or ΔL/L), ``unit``, ``max_loss_percent``,
        ``window_mean_loss_percent``, ``mean_loss_percent``, ``k_min_N_per_m``.
    """
    rows = [
        {
            "series": "healthy",
            "value": 0.0,
            "unit": "",
            "max_loss_percent": 0.0,
            "window_mean_loss_percent": 0.0,
            "mean_loss_percent": 0.0,
            "k_min_N_per_m": data.healthy.min,
        }
    ]
    for series, cases, unit, scale in (("depth", data.depths, "mm", 1e3), ("width", data.widths, "dL/L", 1.0)):
        for value, c in cases.items():
            s = c.summary
            rows.append(
                {
                    "series": series,
                    "value": value * scale,
                    "unit": unit,
                    "max_loss_percent": s["max_loss_percent"],
                    "window_mean_loss_percent": s["window_mean_loss_percent"],
                    "mean_loss_percent": s["mean_loss_percent"],
                    "k_min_N_per_m": s["k_min_N_per_m"],
                }
            )
    return rows
