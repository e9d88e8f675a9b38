"""Figures of the backlash model: frequency-response sweeps with their jumps and regimes."""

from __future__ import annotations

import numpy as np

from geardyn.report._figure import new_axes

__all__ = ["plot_frequency_response", "plot_runup_campbell"]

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
    # the sweep up wide and pale under the sweep down, so that both show where they agree
    for rows, colour, label, lw, alpha in ((fr.up, "C0", "sweep up", 3.0, 0.5), (fr.down, "C3", "sweep down", 1.1, 1.0)):
        if not rows:
            continue
        rpm = np.array([r.rpm for r in rows])
        val = np.array([getattr(r, quantity) for r in rows]) * 1e6
        ax.plot(rpm, val, "-", color=colour, lw=lw, alpha=alpha, label=label)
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


def plot_runup_campbell(result, *, channel: str = "dte", harmonics=(1, 2, 3, 4), nperseg: int | None = None,
                        ax=None):
    """The run-up's spectrogram on the speed axis with the Campbell diagram drawn over it.

    Each spectrogram column is placed at the speed the profile had at its centre (the
    instantaneous pinion speed dφ/dt of the record's nominal angle); the mesh-harmonic lines
    and the natural frequencies are those of :func:`geardyn.report.plot_dynamics.plot_campbell`.

    Parameters
    ----------
    result
        A run-up record (:func:`geardyn.dynamics.contact_runs.simulate_runup`).
    channel
        ``"dte"``, ``"mesh_force"`` or an acceleration column name of ``DOF_NAMES`` + ``"_ddot"``.
    harmonics
        Mesh harmonics drawn.
    nperseg
        Spectrogram segment length (default: fs/50, i.e. 20 ms segments).
    ax
        Axes to draw into (default a new figure).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ParameterError
        An unknown channel.
    """
    from scipy.signal import spectrogram

    from geardyn.errors import ParameterError

    from geardyn.dynamics import DOF_NAMES
    from geardyn.report.plot_dynamics import plot_campbell

    if channel == "dte":
        x = result.dte
    elif channel == "mesh_force":
        x = result.mesh_force
    else:
        names = [f"{n}_ddot" for n in DOF_NAMES]
        if channel not in names:
            raise ParameterError(f"channel={channel!r} must be dte, mesh_force or one of {', '.join(names)}")
        x = result.acceleration[:, names.index(channel)]
    fs = result.fs
    nper = int(nperseg or max(64, fs / 50))
    nper = min(nper, x.size)
    f, t, sxx = spectrogram(x - np.mean(x), fs=fs, nperseg=nper, noverlap=nper // 2, scaling="spectrum")
    speed = np.gradient(result.nominal_angle, result.time)
    rpm = np.interp(t, result.time, speed) * 30 / np.pi
    ax = new_axes(ax, (8.0, 5.0))
    order = np.argsort(rpm)
    level = 10 * np.log10(np.maximum(sxx[:, order], 1e-30))
    top = float(np.max(level))
    mesh = ax.pcolormesh(rpm[order], f, level, shading="nearest", cmap="magma", vmin=top - 80, vmax=top)
    ax.figure.colorbar(mesh, ax=ax, label=f"{channel} power [dB]")
    plot_campbell(result.model.modal, rpm_max=float(np.max(rpm)) * 1.05, harmonics=harmonics, ax=ax)
    ax.set_xlim(float(np.min(rpm)), float(np.max(rpm)))
    ax.set_ylim(0, min(fs / 2, 1.1 * max(harmonics) * float(np.max(rpm)) * result.model.n_teeth_pinion / 60))
    ax.set_title("run-up spectrogram with the Campbell diagram")
    return ax.figure
