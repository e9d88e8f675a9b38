"""Figures of the 6-DOF dynamics: Campbell diagram, time records.

Plot functions take results and an optional ``ax`` and return the figure; without ``ax`` they
build a :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot state).
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["plot_campbell", "plot_response"]


def _new_axes(ax, size=(8.0, 5.0)):
    if ax is not None:
        return ax
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig.add_subplot()


def plot_campbell(modal, *, rpm_max: float | None = None, harmonics=(1, 2, 3, 4), ax=None):
    """Campbell diagram: mesh harmonics n·f_mesh(rpm) against the natural frequencies.

    Overdamped modes (ζ ≥ 1) are not resonances: they are drawn greyed and dashed and
    labelled "overdamped".

    Parameters
    ----------
    modal
        A :class:`~geardyn.dynamics.modal.ModalResult`.
    rpm_max
        Speed axis limit, rpm; default 1.2 × the highest first-harmonic critical speed.
    harmonics
        Mesh harmonics n to draw.
    ax
        Axes to draw into; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = _new_axes(ax)
    z1 = modal.n_teeth_pinion
    fn = np.asarray(modal.natural_frequencies)
    if rpm_max is None:
        rpm_max = 1.2 * 60 * fn[-1] / (min(harmonics) * z1)
    rpm = np.array([0.0, rpm_max])
    for n in harmonics:
        ax.plot(rpm, n * rpm * z1 / 60, lw=1.2, label=rf"{n}$\times f_\mathrm{{mesh}}$")
    zeta = np.asarray(modal.damping_ratios)
    over = zeta >= 1.0  # overdamped: decays without oscillating, no resonance
    for i, f in enumerate(fn):
        if over[i]:
            ax.axhline(f, color="0.75", lw=0.8, ls=(0, (4, 3)))
            text, color = f"  mode {i + 1}: {f:.0f} Hz, overdamped (ζ={zeta[i]:.3g})", "0.55"
        else:
            ax.axhline(f, color="0.4", lw=0.8, ls="--")
            text, color = f"  mode {i + 1}: {f:.0f} Hz (ζ={zeta[i]:.3f})", "k"
        ax.text(rpm_max, f, text, va="center", ha="left", fontsize=8, clip_on=False, color=color)
    crit = [r for r in modal.critical_speeds(harmonics) if r["rpm"] <= rpm_max]
    res = [r for r in crit if not over[r["mode"] - 1]]
    dead = [r for r in crit if over[r["mode"] - 1]]
    if res:
        ax.plot([r["rpm"] for r in res], [r["natural_frequency_Hz"] for r in res], "o", mfc="none",
                color="k", ms=5, label="critical speeds")
    if dead:
        ax.plot([r["rpm"] for r in dead], [r["natural_frequency_Hz"] for r in dead], "o", mfc="none",
                color="0.7", ms=5, label="overdamped mode (no resonance)")
    ax.set_xlim(0, rpm_max)
    ax.set_ylim(0, 1.1 * max(harmonics) * rpm_max * z1 / 60 if fn[-1] > max(harmonics) * rpm_max * z1 / 60
                else 1.1 * fn[-1])
    ax.set_xlabel("pinion speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Campbell diagram (mean mesh stiffness)")
    # lower right is free: the harmonic lines leave it below the first one
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    return ax.figure


def plot_response(result, *, quantity: str = "dte", ax=None):
    """A time record of a :class:`~geardyn.dynamics.results.SimulationResult`.

    ``quantity`` is ``"dte"`` (µm), ``"mesh_force"`` (N), ``"mesh_stiffness"`` (N/m) or
    ``"acc_y1"`` (m/s²).
    """
    ax = _new_axes(ax, (9.0, 3.5))
    data = {
        "dte": (result.dte * 1e6, "DTE [µm]"),
        "mesh_force": (result.mesh_force, "mesh force [N]"),
        "mesh_stiffness": (result.mesh_stiffness, "k(t) [N/m]"),
        "acc_y1": (result.acceleration[:, 0], "pinion lateral acceleration [m/s²]"),
    }
    if quantity not in data:
        from geardyn.errors import ParameterError

        raise ParameterError(f"quantity={quantity!r} must be one of {', '.join(data)}")
    y, label = data[quantity]
    ax.plot(result.time, y, lw=0.7)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(label)
    ax.set_title(f"{result.solver}, {result.speed * 30 / np.pi:.0f} rpm")
    return ax.figure
