"""Figures of a mesh-stiffness table (:class:`~geardyn.stiffness.MeshStiffness`).

Plot functions take results and an optional ``ax`` and return the figure. They build
:class:`matplotlib.figure.Figure` objects on the Agg canvas directly, so no pyplot state is
created and nothing needs closing.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from geardyn.report._figure import new_axes, new_figure

from geardyn.errors import GeometryError, ParameterError

__all__ = ["figure_tvms", "plot_components", "plot_tvms"]

# shading of the n-pair contact zones
_ZONE_COLOURS = {1: "#fdf3d7", 2: "#dbe9f6", 3: "#e3f1dc"}
_ZONE_NAMES = {1: "single contact", 2: "double contact", 3: "triple contact"}

# (key prefix, label, colour of pinion, colour of gear): dark for the pinion, light for the gear
_COMPONENTS = (
    ("bending", "bending", "#1f77b4", "#aec7e8"),
    ("shear", "shear", "#2ca02c", "#98df8a"),
    ("axial", "axial", "#9467bd", "#c5b0d5"),
    ("foundation", "fillet foundation", "#8c564b", "#c49c94"),
)
_HERTZ_COLOUR = "#d62728"
_SCALE = 1e8  # stiffness axis in units of 10^8 N/m


def _new_axes(ax):
    return new_axes(ax, (9.0, 4.0))


def _runs(mask: np.ndarray):
    """Start and end indices (end exclusive) of the runs of True in ``mask``."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1))


def _shade_zones(ax, x_deg: np.ndarray, count: np.ndarray, step_deg: float) -> None:
    for n in np.unique(count):
        colour = _ZONE_COLOURS.get(int(n), "#eeeeee")
        label = _ZONE_NAMES.get(int(n), f"{int(n)} pairs in contact")
        for lo, hi in _runs(count == n):
            ax.axvspan(x_deg[lo], x_deg[hi - 1] + step_deg, color=colour, lw=0, zorder=0, label=label)
            label = None


def _iso_mesh(pair) -> float | None:
    from geardyn.stiffness.iso6336 import iso6336_stiffness

    try:
        return iso6336_stiffness(pair).mesh
    except GeometryError:  # outside ISO's regression range: no reference line
        return None


def _mesh_cycle_axis(ax, pair) -> None:
    deg_per_mesh = math.degrees(pair.mesh_angle)
    top = ax.secondary_xaxis("top", functions=(lambda d: d / deg_per_mesh, lambda c: c * deg_per_mesh))
    top.set_xlabel("mesh cycles")


def plot_tvms(ms, *, ax=None, periods: int = 3, damaged=None):
    """Mesh stiffness against pinion rotation.

    Healthy (``damaged=None``): ``periods`` mesh periods of ``ms`` with the single-, double-
    (and triple-) contact zones shaded, its mean, and ISO 6336-1 method B's c_γα.
    Damaged: the full table of ``damaged`` (a revolution of the damaged gear) against the
    healthy mesh, with the mesh windows of the damaged teeth shaded.

    Parameters
    ----------
    ms
        Healthy :class:`~geardyn.stiffness.MeshStiffness`.
    ax
        Axes to draw on; default: a new figure.
    periods
        Mesh periods shown in the healthy view (integer ≥ 1).
    damaged
        Optional damaged :class:`~geardyn.stiffness.MeshStiffness` of the same pair.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ParameterError
        ``periods`` is not an integer ≥ 1 (checked in both views).
    """
    if isinstance(periods, bool) or not isinstance(periods, int) or periods < 1:
        raise ParameterError(f"periods={periods!r} must be an integer >= 1")
    ax = _new_axes(ax)
    step = ms.pair.mesh_angle / ms.samples_per_mesh
    if damaged is None:
        n = periods * ms.samples_per_mesh
        angle = np.arange(n) * step
        k = ms.at(angle)
        count = np.tile(ms.contact_count, math.ceil(n / ms.k.size))[:n]
        _shade_zones(ax, np.degrees(angle), count, math.degrees(step))
        ax.plot(np.degrees(angle), k / _SCALE, color="black", lw=1.6, label="TVMS (healthy)")
        ax.axhline(ms.mean / _SCALE, color="0.35", lw=1.0, ls="--", label=f"mean {ms.mean:.3g} N/m")
        end = np.degrees(angle[-1] + step)
    else:
        angle = damaged.angle
        x = np.degrees(angle)
        for side, tooth in sorted({(f.gear, int(f.tooth)) for f in damaged.faults}):
            teeth = damaged.pinion_tooth if side == "pinion" else damaged.gear_tooth
            label = f"{side} tooth {tooth} in mesh"
            for lo, hi in _runs(np.any(teeth == tooth, axis=1)):
                ax.axvspan(x[lo], x[hi - 1] + math.degrees(step), color="#fbe3e3", lw=0, zorder=0, label=label)
                label = None
        k_healthy = ms.at(angle)
        ax.plot(x, k_healthy / _SCALE, color="0.45", lw=1.0, label="healthy")
        ax.plot(x, damaged.k / _SCALE, color=_HERTZ_COLOUR, lw=1.2, label="damaged")
        end = np.degrees(damaged.period)
        _zoom_on_largest_loss(ax, x, k_healthy, damaged)
    iso = _iso_mesh(ms.pair)
    if iso is not None:
        ax.axhline(iso / _SCALE, color="#ff7f0e", lw=1.2, ls=":", label=f"ISO 6336 $c_{{\\gamma\\alpha}}$ {iso:.3g} N/m")
    ax.set_xlim(0.0, end)
    ax.set_ylim(0.0, 1.15 * max(ms.max, iso or 0.0) / _SCALE)  # from zero: losses read as fractions
    ax.set_xlabel("pinion rotation (deg)")
    ax.set_ylabel("mesh stiffness $k$ ($10^8$ N/m)")
    _mesh_cycle_axis(ax, ms.pair)
    ax.legend(loc="lower right", fontsize="small", ncols=2, framealpha=0.9)
    ax.grid(True, lw=0.3, alpha=0.6)
    return ax.figure


def _zoom_on_largest_loss(ax, x_deg, k_healthy, damaged) -> None:
    """Inset: three mesh periods around the largest local loss, so a one-tooth dip is legible
    on a revolution of many mesh cycles."""
    loss = k_healthy - damaged.k
    if damaged.n_mesh_cycles < 4 or not np.any(loss > 0):
        return
    centre = x_deg[int(np.argmax(loss))]
    half = 1.5 * math.degrees(damaged.pair.mesh_angle)
    lo, hi = max(centre - half, 0.0), min(centre + half, x_deg[-1])
    sel = (x_deg >= lo) & (x_deg <= hi)
    inset = ax.inset_axes((0.2, 0.1, 0.3, 0.27))
    inset.plot(x_deg[sel], k_healthy[sel] / _SCALE, color="0.45", lw=1.0)
    inset.plot(x_deg[sel], damaged.k[sel] / _SCALE, color=_HERTZ_COLOUR, lw=1.2)
    inset.set_xlim(lo, hi)
    inset.tick_params(labelsize="x-small")
    inset.set_title("largest loss, zoomed (deg)", fontsize="x-small")
    inset.grid(True, lw=0.3, alpha=0.6)
    ax.indicate_inset_zoom(inset, edgecolor="0.4")


def plot_components(ms, *, ax=None):
    """Share of each compliance component in one healthy tooth pair's compliance, %.

    Stacked areas over the pair's meshing window (pinion rotation since engagement); the
    window's single-contact part, between (ε_α − 1) and 1 mesh period, is marked.

    Parameters
    ----------
    ms
        :class:`~geardyn.stiffness.MeshStiffness` (its ``healthy_compliance``).
    ax
        Axes to draw on; default: a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = _new_axes(ax)
    comp = ms.healthy_compliance
    total = sum(np.asarray(v) for v in comp.values())
    x = np.degrees(ms.local_angle)
    series, labels, colours = [comp["hertz"]], ["Hertz contact"], [_HERTZ_COLOUR]
    for key, label, c_pinion, c_gear in _COMPONENTS:
        for side, colour in (("pinion", c_pinion), ("gear", c_gear)):
            values = comp.get(f"{key}_{side}")
            if values is not None and np.any(values != 0.0):  # the foundation may be switched off
                series.append(values)
                labels.append(f"{label}, {side}")
                colours.append(colour)
    shares = 100.0 * np.vstack(series) / total
    ax.stackplot(x, shares, labels=labels, colors=colours, alpha=0.9, lw=0)
    pair = ms.pair
    mesh_deg = math.degrees(pair.mesh_angle)
    bounds = [0.0, (pair.contact_ratio - 1.0) * mesh_deg, mesh_deg, pair.contact_ratio * mesh_deg]
    if pair.contact_ratio <= 2.0:  # zones of the window: previous pair, alone, next pair
        for b in bounds[1:3]:
            ax.axvline(b, color="white", lw=1.2, ls="--")
        for (a, b), name in zip(zip(bounds, bounds[1:]), ("double", "single", "double")):
            ax.text(0.5 * (a + b), 97.0, f"{name}\ncontact", ha="center", va="top", fontsize="small",
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(0.0, 100.0)
    ax.set_xlabel("pinion rotation since engagement of the tooth pair (deg)")
    ax.set_ylabel("share of pair compliance (%)")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small", frameon=False)
    return ax.figure


def figure_tvms(ms, damaged=None, *, periods: int = 3, title: str | None = None) -> Figure:
    """The two-panel stiffness figure: TVMS (:func:`plot_tvms`) above, compliance shares
    (:func:`plot_components`) below.

    Parameters
    ----------
    ms
        Healthy :class:`~geardyn.stiffness.MeshStiffness`.
    damaged
        Optional damaged table of the same pair (full revolution is then shown).
    periods
        Mesh periods in the healthy view.
    title
        Figure title; default: the pair's description. The foundation setting is appended.
    """
    fig = new_figure((10.0, 8.0))
    top, bottom = fig.subplots(2, 1, height_ratios=(1.15, 1.0))
    plot_tvms(ms, ax=top, periods=periods, damaged=damaged)
    plot_components(ms, ax=bottom)
    foundation = "on" if ms.options.get("foundation", True) else "off"
    head = title if title is not None else ms.pair.describe()
    fig.suptitle(f"{head}\npotential energy method, fillet foundation {foundation}", fontsize="medium")
    top.set_title("time-varying mesh stiffness", fontsize="medium", loc="left")
    bottom.set_title("compliance components of one healthy tooth pair", fontsize="medium", loc="left")
    return fig
