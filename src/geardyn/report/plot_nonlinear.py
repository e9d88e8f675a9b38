"""Figures of the backlash model: frequency-response sweeps with their jumps and regimes."""

from __future__ import annotations

import numpy as np

from geardyn.report._figure import new_axes

__all__ = ["plot_frequency_response"]

_MARKERS = {"no impact": "o", "single-sided": "^", "double-sided": "s"}


def plot_frequency_response(fr, *, ax=None, quantity: str = "dte_amplitude_m"):
    """DTE amplitude (µm) over speed for the sweep up and down, markers by impact regime,
    the hysteresis bands shaded and the jumps marked.

    Parameters
    ----------
    fr
        A :class:`~geardyn.dynamics.nonlinear.frequency_response.FrequencyResponse`.
    ax
        Axes to draw into (default a new figure).
    quantity
        A length field of :class:`~geardyn.dynamics.nonlinear.frequency_response.SpeedResponse`
        (m; plotted in µm).

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = new_axes(ax, (8.0, 4.5))
    for rows, colour, label in ((fr.up, "C0", "sweep up"), (fr.down, "C3", "sweep down")):
        if not rows:
            continue
        rpm = np.array([r.rpm for r in rows])
        val = np.array([getattr(r, quantity) for r in rows]) * 1e6
        ax.plot(rpm, val, "-", color=colour, lw=1.2, label=label)
        for regime, marker in _MARKERS.items():
            sel = np.array([r.regime == regime for r in rows])
            if sel.any():
                ax.plot(rpm[sel], val[sel], marker, color=colour, ms=3.5, ls="none", mfc="none")
        odd = np.array([r.kind != "periodic" for r in rows])
        if odd.any():
            ax.plot(rpm[odd], val[odd], "x", color="k", ms=5, ls="none")
    for lo, hi in fr.bands:
        ax.axvspan(lo, hi, color="0.9", zorder=0)
    for x in fr.jump_up_rpm:
        if np.isfinite(x):
            ax.axvline(x, color="C0", ls=":", lw=1)
    for x in fr.jump_down_rpm:
        if np.isfinite(x):
            ax.axvline(x, color="C3", ls=":", lw=1)
    # legend entries for the regimes (open markers) and non-periodic responses (x)
    for regime, marker in _MARKERS.items():
        ax.plot([], [], marker, color="0.3", mfc="none", ls="none", label=regime)
    ax.plot([], [], "x", color="k", ls="none", label="sub-harmonic / aperiodic")
    ax.set_xlabel("pinion speed [rpm]")
    ax.set_ylabel(quantity.replace("_m", "").replace("_", " ") + r" [$\mu$m]")
    ax.set_title(f"frequency response, backlash {fr.backlash_m * 1e6:.3g} $\\mu$m (shaded: hysteresis)")
    ax.legend(fontsize=8, loc="best")
    return ax.figure
