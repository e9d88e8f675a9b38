"""A scalar pitting severity, the seed's "25 % / 50 % pitting" levels and a pitting evolution.

Definition (seed erratum 15: the seed never says what "25 % pitting" means). The **pitting
severity** of a tooth is the pitted fraction of its active flank area:

    s = Σ_i (area of pit i's mouth inside the active band) / (L · (x_tip − x_act)),

where the active band is the part of the flank the mate touches, from the height x_act at
which contact starts (pinion) or ends (gear) up to the tip height x_tip
(:func:`~geardyn.stiffness.faults.pits.active_band`), L is the face width and areas are
taken in the same (centreline height, face width) plane the pit model uses.
:func:`pitting_severity` evaluates s for any layout.

Deterministic layout for a given s (:func:`severity_layout`). The active band is divided
into ``n_rows`` equal rows (default 3) and each row into ``n_cols = floor(L / row height)``
equal columns, so cells are nearly square. A full-grown pit has radius
r_max = ``fill`` · min(cell height, cell width)/2 (default fill 0.9, so neighbours never
touch) and sits in the middle of its cell; its depth follows the rule δ = ``depth_ratio`` · r
(default 0.5). Cells are filled in a fixed order that mimics where pitting starts on a
driving tooth: the row nearest the pitch line first, then rows by their distance from it
(lower row first on a tie); in a row, from mid-face outwards (the smaller z first on a tie).
The target pitted area s·L·(x_tip − x_act) is reached by full-grown pits in that order and,
for the remainder, one smaller pit (radius from its area, depth by the same rule) in the next
cell. Layouts are therefore nested: a higher severity keeps every pit of a lower one and only
adds or grows pits, so the stiffness can only fall as s grows. The largest reachable severity
is N·π·r_max²/(L·(x_tip − x_act)) for N cells (≈ 0.6 for the classic 19/48 pinion).

The levels ``healthy`` (s = 0), ``25%`` and ``50%`` (:data:`SEVERITY_LEVELS`) stand for the
seed's unspecified levels; :func:`pitting_evolution` gives the ordered sequence of growing
layouts from the first pit to severe pitting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geardyn.errors import PitGeometryError
from geardyn.geometry import GearPair
from geardyn.stiffness.faults.base import GearSide
from geardyn.stiffness.faults.pits import Pit, active_band, mesh_phase_of_height, pitch_height, validate_pits
from geardyn.units import PLAUSIBLE_RANGES

__all__ = [
    "DEFAULT_EVOLUTION",
    "SEVERITY_LEVELS",
    "PittingStage",
    "SeverityGrid",
    "layout_phases",
    "max_severity",
    "parse_severity",
    "pitting_evolution",
    "pitting_severity",
    "severity_grid",
    "severity_layout",
    "severity_levels",
]

SEVERITY_LEVELS: dict[str, float] = {"healthy": 0.0, "25%": 0.25, "50%": 0.5}
DEFAULT_EVOLUTION = (0.01, 0.03, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5)


def parse_severity(value) -> float:
    """A severity from a number in [0, 1] or a string such as ``"0.25"`` or ``"25%"``.

    Parameters
    ----------
    value
        A number in [0, 1], or a string holding one or a percentage (``"25%"`` is 0.25).

    Returns
    -------
    float
        The severity, dimensionless, in [0, 1].

    Raises
    ------
    PitGeometryError
        Unreadable, not a number (a bool counts as not a number), non-finite, or outside [0, 1].
    """
    text = value
    if isinstance(value, str):
        t = value.strip()
        try:
            out = float(t[:-1]) / 100.0 if t.endswith("%") else float(t)
        except ValueError:
            raise PitGeometryError(f"severity={value!r} is not a number in [0, 1] or a percentage like '25%'") from None
    elif isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise PitGeometryError(f"severity={value!r} is not a number")
    else:
        out = float(value)
    if not math.isfinite(out) or not 0.0 <= out <= 1.0:
        raise PitGeometryError(f"severity={text!r} must lie in [0, 1] (0 % .. 100 %)")
    return out


def _disc_area_below(t, r):
    """Area of a disc of radius r below a chord at signed offset t from its centre."""
    t = np.clip(t, -r, r)
    return t * np.sqrt(np.maximum(r * r - t * t, 0.0)) + r * r * (np.arcsin(t / r) + 0.5 * math.pi)


def pitting_severity(pits, pair: GearPair, *, gear: GearSide = "pinion", tooth: int = 0) -> float:
    """Pitted fraction of the active flank area of one tooth (see the module docstring).

    Only pits on ``gear``/``tooth`` count, and only the part of each mouth inside the active
    band. Pits are assumed not to overlap (:func:`validate_pits` rejects overlaps).

    Parameters
    ----------
    pits
        The pits (any iterable of :class:`Pit`); pits on other teeth are ignored.
    pair
        The gear pair.
    gear
        ``"pinion"`` or ``"gear"``: the tooth's gear.
    tooth
        Index of the tooth.

    Returns
    -------
    float
        The severity, dimensionless (0 for no pits on that tooth).

    Raises
    ------
    PitGeometryError
        ``gear`` is not ``"pinion"`` or ``"gear"`` (from :func:`active_band`).
    """
    lo, hi = active_band(pair, gear=gear)
    width = pair.side(gear).face_width
    area = 0.0
    for p in pits:
        if p.gear == gear and p.tooth == tooth:
            area += float(_disc_area_below(hi - p.height, p.radius) - _disc_area_below(lo - p.height, p.radius))
    return area / (width * (hi - lo))


@dataclass(frozen=True, eq=False)
class SeverityGrid:
    """The cell grid of the deterministic severity layout (all lengths m).

    Attributes
    ----------
    band
        (lower, upper) height of the active band.
    rows, cols
        Cell centres: heights of the rows (bottom to top) and z of the columns.
    cell_height, cell_width
        Cell size.
    max_radius
        Radius of a full-grown pit.
    order
        ``(N, 2)`` (row, column) indices in fill order.
    """

    band: tuple[float, float]
    rows: np.ndarray
    cols: np.ndarray
    cell_height: float
    cell_width: float
    max_radius: float
    order: np.ndarray

    @property
    def active_area(self) -> float:
        """Active flank area L·(x_tip − x_act), m²."""
        return (self.band[1] - self.band[0]) * self.cols.size * self.cell_width


def _check_options(n_rows, fill, depth_ratio):
    if isinstance(n_rows, bool) or not isinstance(n_rows, (int, np.integer)) or n_rows < 1:
        raise PitGeometryError(f"n_rows={n_rows!r} must be an integer >= 1")
    if not (isinstance(fill, (int, float)) and 0.0 < fill <= 1.0):
        raise PitGeometryError(f"fill={fill!r} must lie in (0, 1]")
    if not (isinstance(depth_ratio, (int, float)) and 0.0 < depth_ratio and math.isfinite(depth_ratio)):
        raise PitGeometryError(f"depth_ratio={depth_ratio!r} must be a finite number > 0")


def _grid(pair: GearPair, gear: str, n_rows: int, fill: float) -> SeverityGrid:
    lo, hi = active_band(pair, gear=gear)
    width = pair.side(gear).face_width
    ch = (hi - lo) / n_rows
    n_cols = max(1, math.floor(width / ch * (1 + 1e-12)))
    cw = width / n_cols
    rows = lo + ch * (np.arange(n_rows) + 0.5)
    cols = cw * (np.arange(n_cols) + 0.5)
    # pitting starts near the pitch line: rows by distance from the pitch-point height
    x_pitch = pitch_height(pair, gear=gear)
    row_rank = sorted(range(n_rows), key=lambda i: (round(abs(rows[i] - x_pitch) / ch, 9), i))
    col_rank = sorted(range(n_cols), key=lambda j: (round(abs(cols[j] - 0.5 * width) / cw, 9), j))
    order = np.array([(i, j) for i in row_rank for j in col_rank], dtype=int)
    rows.setflags(write=False)
    cols.setflags(write=False)
    order.setflags(write=False)
    return SeverityGrid((lo, hi), rows, cols, ch, cw, fill * 0.5 * min(ch, cw), order)


def severity_grid(pair: GearPair, *, gear: GearSide = "pinion", n_rows: int = 3, fill: float = 0.9) -> SeverityGrid:
    """The cell grid and fill order used by :func:`severity_layout`.

    Parameters
    ----------
    pair
        The gear pair.
    gear
        ``"pinion"`` or ``"gear"``: whose active band.
    n_rows
        Rows of cells over the active band (integer ≥ 1).
    fill
        Diameter of a full-grown pit as a fraction of the smaller cell side, in (0, 1].

    Returns
    -------
    SeverityGrid

    Raises
    ------
    PitGeometryError
        Bad ``n_rows`` or ``fill``, or an unknown ``gear``.
    """
    _check_options(n_rows, fill, 0.5)
    if gear not in ("pinion", "gear"):
        raise PitGeometryError(f"gear={gear!r} must be 'pinion' or 'gear'")
    return _grid(pair, gear, int(n_rows), float(fill))


def max_severity(pair: GearPair, *, gear: GearSide = "pinion", n_rows: int = 3, fill: float = 0.9) -> float:
    """Largest severity the deterministic layout can reach (every cell holds a full pit).

    Parameters
    ----------
    pair
        The gear pair.
    gear
        ``"pinion"`` or ``"gear"``: whose active band.
    n_rows
        Rows of cells over the active band (integer ≥ 1).
    fill
        Diameter of a full-grown pit as a fraction of the smaller cell side, in (0, 1].

    Returns
    -------
    float
        N·π·r_max²/(L·(x_tip − x_act)), dimensionless.

    Raises
    ------
    PitGeometryError
        Bad options or an unknown ``gear`` (see :func:`severity_grid`).
    """
    grid = severity_grid(pair, gear=gear, n_rows=n_rows, fill=fill)
    return grid.order.shape[0] * math.pi * grid.max_radius**2 / grid.active_area


def severity_layout(
    pair: GearPair, severity, *, gear: GearSide = "pinion", tooth: int = 0, n_rows: int = 3,
    fill: float = 0.9, depth_ratio: float = 0.5,
) -> tuple[Pit, ...]:
    """The deterministic pit layout of a given severity (see the module docstring).

    Parameters
    ----------
    pair
        The gear pair.
    severity
        Pitted fraction of the active flank area, 0..1 (or ``"25%"``); 0 gives no pits.
    gear, tooth
        The damaged tooth.
    n_rows
        Rows of cells over the active band.
    fill
        Diameter of a full-grown pit as a fraction of the smaller cell side.
    depth_ratio
        Depth rule δ = depth_ratio · r.

    Returns
    -------
    tuple of Pit
        In fill order (the first pit is the first to appear).

    Raises
    ------
    PitGeometryError
        Severity beyond :func:`max_severity`, a positive severity below the smallest
        realisable layout (one pit of 1 µm radius), bad options, or a pit deeper than the
        tooth is thick (a large ``depth_ratio`` on a thin tip).
    """
    s = parse_severity(severity)
    _check_options(n_rows, fill, depth_ratio)
    grid = severity_grid(pair, gear=gear, n_rows=n_rows, fill=fill)
    s_max = grid.order.shape[0] * math.pi * grid.max_radius**2 / grid.active_area
    if s > s_max * (1 + 1e-12):
        raise PitGeometryError(
            f"severity={s:.6g} exceeds the largest reachable {s_max:.6g} "
            f"({grid.order.shape[0]} cells of the {gear} active band, fill={fill})"
        )
    # the smallest pit geardyn models (geardyn.units.PLAUSIBLE_RANGES["pit_size"], 1 µm)
    r_min = PLAUSIBLE_RANGES["pit_size"][0]
    s_min = math.pi * r_min**2 / grid.active_area
    if 0.0 < s < s_min:
        raise PitGeometryError(
            f"severity={s:.3g} is below the smallest realisable layout: one pit of radius "
            f"{r_min * 1e6:.3g} um already covers {s_min:.3g} of the {gear}'s active flank; "
            f"give 0 for a healthy tooth or at least {s_min:.3g}"
        )
    target = s * grid.active_area
    full = math.pi * grid.max_radius**2
    n_full = min(int(math.floor(target / full * (1 + 1e-12))), grid.order.shape[0])
    radii = [grid.max_radius] * n_full
    rest = target - n_full * full
    # a remainder smaller than a 1 µm pit (less than s_min of severity; round-off of the pit
    # area gives ~1e-11 m) is dropped rather than modelled as a sub-micrometre pit
    if rest > 0 and n_full < grid.order.shape[0] and math.sqrt(rest / math.pi) >= r_min:
        radii.append(math.sqrt(rest / math.pi))
    pits = tuple(
        Pit(gear, tooth, float(grid.rows[i]), float(grid.cols[j]), r, depth_ratio * r)
        for (i, j), r in zip(grid.order, radii)
    )
    return validate_pits(pits, pair)


def severity_levels(pair: GearPair, *, gear: GearSide = "pinion", tooth: int = 0) -> dict[str, tuple[Pit, ...]]:
    """Layouts of the named levels of :data:`SEVERITY_LEVELS` (``healthy``, ``25%``, ``50%``).

    Uses :func:`severity_layout` with its default options.

    Parameters
    ----------
    pair
        The gear pair.
    gear
        ``"pinion"`` or ``"gear"``: the damaged gear.
    tooth
        Index of the damaged tooth.

    Returns
    -------
    dict of str to tuple of Pit
        Level name to layout (empty for ``healthy``).

    Raises
    ------
    PitGeometryError
        A level beyond what the pair's active band can hold (see :func:`severity_layout`) or an
        unknown ``gear``.
    """
    return {name: severity_layout(pair, s, gear=gear, tooth=tooth) for name, s in SEVERITY_LEVELS.items()}


@dataclass(frozen=True)
class PittingStage:
    """One stage of a pitting evolution.

    Attributes
    ----------
    severity
        Pitted fraction of the active flank area (as defined in this module).
    pits
        The layout.
    """

    severity: float
    pits: tuple[Pit, ...]

    @property
    def n_pits(self) -> int:
        return len(self.pits)


def pitting_evolution(
    pair: GearPair, *, severities=DEFAULT_EVOLUTION, gear: GearSide = "pinion", tooth: int = 0,
    n_rows: int = 3, fill: float = 0.9, depth_ratio: float = 0.5,
) -> tuple[PittingStage, ...]:
    """An ordered sequence of growing layouts, from the first pits to severe pitting.

    Stage k is :func:`severity_layout` at ``severities[k]`` (strictly increasing). Layouts are
    nested, so every stage contains the pits of the one before (grown where the last pit was
    partial).

    Parameters
    ----------
    pair
        The gear pair.
    severities
        Strictly increasing severities (numbers in [0, 1] or strings such as ``"25%"``).
    gear
        ``"pinion"`` or ``"gear"``: the damaged gear.
    tooth
        Index of the damaged tooth.
    n_rows
        Rows of cells over the active band.
    fill
        Diameter of a full-grown pit as a fraction of the smaller cell side.
    depth_ratio
        Depth rule δ = depth_ratio · r.

    Returns
    -------
    tuple of PittingStage
        One stage per severity, in order.

    Raises
    ------
    PitGeometryError
        Severities not strictly increasing or out of range, or a stage that
        :func:`severity_layout` rejects.
    """
    values = [parse_severity(s) for s in severities]
    if any(b <= a for a, b in zip(values[:-1], values[1:])):
        raise PitGeometryError(f"severities={tuple(severities)!r} must be strictly increasing")
    return tuple(
        PittingStage(
            s,
            severity_layout(
                pair, s, gear=gear, tooth=tooth, n_rows=n_rows, fill=fill, depth_ratio=depth_ratio
            ),
        )
        for s in values
    )


def layout_phases(pair: GearPair, pits) -> np.ndarray:
    """Meshing-cycle phase (0..1) of each pit centre (see
    :func:`~geardyn.stiffness.faults.pits.mesh_phase_of_height`).

    Parameters
    ----------
    pair
        The gear pair.
    pits
        The pits; each is placed on its own gear's flank.

    Returns
    -------
    numpy.ndarray
        One phase per pit, dimensionless, in the order given.

    Raises
    ------
    PitGeometryError
        A pit whose ``gear`` is not ``"pinion"`` or ``"gear"``.
    """
    return np.array([mesh_phase_of_height(pair, p.height, gear=p.gear) for p in pits])
