"""Figures of the FE cross-check (:mod:`geardyn.validation.fe`).

Each function takes a result and an optional ``ax`` and returns the figure.
"""

from __future__ import annotations

import numpy as np

from geardyn.report._figure import new_axes

__all__ = ["plot_fe_profile_error", "plot_fe_tvms", "plot_pitted_loss", "plot_tooth_profile"]


def plot_fe_tvms(comparison, ax=None):
    """FE, PEM (with / without foundation) and ISO mesh stiffness over one mesh period.

    Parameters
    ----------
    comparison
        A :class:`~geardyn.validation.fe.mesh_stiffness.FEMeshComparison`.
    ax
        Axes to draw on (default: a new figure).
    """
    ax = new_axes(ax, (8.0, 4.0))
    c = comparison
    phi = np.degrees(c.angle)
    ax.plot(phi, c.k_fe / 1e8, "k-", lw=2, label=f"FE (plane {c.plane}), mean {c.k_fe.mean():.3g} N/m")
    ax.plot(phi, c.k_pem / 1e8, "C0-", label=f"PEM with foundation, mean {c.k_pem.mean():.3g} N/m")
    ax.plot(phi, c.k_pem_no_foundation / 1e8, "C1--",
            label=f"PEM without foundation, mean {c.k_pem_no_foundation.mean():.3g} N/m")
    ax.axhline(c.k_iso / 1e8, color="C2", ls=":", label=f"ISO 6336-1 c_γα·b = {c.k_iso:.3g} N/m")
    ax.set_xlabel("pinion rotation over one mesh period [deg]")
    ax.set_ylabel("mesh stiffness [10⁸ N/m]")
    ax.set_title(c.pair.describe(), fontsize=9)
    ax.legend(fontsize=7, loc="best")
    return ax.figure


def plot_fe_profile_error(comparison, ax=None):
    """The PEM's tooth compliance error against the FE along the path of contact (%).

    Parameters
    ----------
    comparison
        A :class:`~geardyn.validation.fe.mesh_stiffness.FEMeshComparison`.
    ax
        Axes to draw on (default: a new figure).
    """
    ax = new_axes(ax, (7.0, 4.0))
    pe = comparison.profile_error()
    s = pe["s_m"] * 1e3
    for side, colour in (("pinion", "C0"), ("gear", "C3")):
        ax.plot(s, pe[f"{side}_foundation_percent"], "-", color=colour, label=f"{side}, with foundation")
        ax.plot(s, pe[f"{side}_no_foundation_percent"], "--", color=colour, label=f"{side}, without foundation")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("position on the line of action from T₁ [mm]")
    ax.set_ylabel("PEM tooth compliance / FE − 1 [%]")
    ax.legend(fontsize=7)
    return ax.figure


def plot_pitted_loss(comparisons: dict, ax=None):
    """Pair-stiffness loss along the path, FE (solid) and PEM (dashed), per pit case.

    Parameters
    ----------
    comparisons
        Case name → :class:`~geardyn.validation.fe.pitted_study.PittedComparison`.
    ax
        Axes to draw on (default: a new figure).
    """
    ax = new_axes(ax, (7.0, 4.0))
    for k, (name, c) in enumerate(comparisons.items()):
        col = f"C{k % 10}"
        ax.plot(c.s * 1e3, c.fe_pair_loss_percent, "o-", color=col, label=f"{name} FE")
        ax.plot(c.s * 1e3, c.pem_pair_loss_percent, "x--", color=col, label=f"{name} PEM")
    ax.set_xlabel("position on the line of action from T₁ [mm]")
    ax.set_ylabel("pair stiffness loss [%]")
    ax.legend(fontsize=6, ncol=2)
    return ax.figure


def plot_tooth_profile(profile, ax=None):
    """The rack-cut tooth outline (involute and trochoidal fillet) in mm.

    Parameters
    ----------
    profile
        A :class:`~geardyn.geometry.profile.ToothProfile`.
    ax
        Axes to draw on (default: a new figure).
    """
    ax = new_axes(ax, (4.0, 5.0))
    for pts, style, label in ((profile.involute, "C0-", "involute"), (profile.fillet, "C3-", "trochoidal fillet")):
        ax.plot(pts[:, 0] * 1e3, pts[:, 1] * 1e3, style, label=label)
        ax.plot(-pts[:, 0] * 1e3, pts[:, 1] * 1e3, style)
    g = profile.gear
    a = np.linspace(-0.6, 0.6, 100) * g.angular_pitch
    for r, name in ((g.base_radius, "base"), (g.root_radius, "root"), (profile.form_radius, "form")):
        ax.plot(r * np.sin(a) * 1e3, r * np.cos(a) * 1e3, ":", lw=0.7, label=f"{name} circle")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(fontsize=7)
    return ax.figure
