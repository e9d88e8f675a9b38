"""Figures of the local sensitivity study (the seed's Figs. 7–12, computed).

* :func:`plot_sensitivity_vs_speed`: S of one response against pinion speed, one line per
  parameter, with the one-sided S⁺ / S⁻ dashed (the seed's Figs. 7a, 11a, 12a);
* :func:`plot_sensitivity_magnitudes`: |S| per parameter for four responses, grouped by
  speed (the seed's Figs. 8–10, panels a–d);
* :func:`plot_spectra`: amplitude spectra of the gear acceleration at the base and the
  ε_α ± h geometries (the seed's Figs. 7b, 11b, 12b);
* :func:`write_figures`: the six figures of :data:`FIGURES` as PNG files (``geardyn
  sensitivity --plot``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from geardyn.report._figure import new_axes, new_figure

__all__ = ["FIGURES", "plot_sensitivity_magnitudes", "plot_sensitivity_vs_speed", "plot_spectra", "write_figures"]

# figure file -> (kind, severity): the seed's numbering
FIGURES = {
    "fig07_healthy_vs_speed.png": ("speed", "healthy"),
    "fig08_healthy_magnitudes.png": ("magnitudes", "healthy"),
    "fig09_25pct_magnitudes.png": ("magnitudes", "25%"),
    "fig10_50pct_magnitudes.png": ("magnitudes", "50%"),
    "fig11_25pct_vs_speed.png": ("speed", "25%"),
    "fig12_50pct_vs_speed.png": ("speed", "50%"),
}

_LABELS = {"contact_ratio": "ε_α", "pit_depth": "pit depth", "pit_radius": "pit radius", "pit_roll": "pit position"}


def plot_sensitivity_vs_speed(sensitivity, *, severity: str, response: str = "rms_acc_gear_m_per_s2", ax=None):
    """S (central, solid) and S⁺ / S⁻ (dashed / dotted) against speed, one colour per parameter.

    Parameters
    ----------
    sensitivity
        ``LocalSensitivity.sensitivity`` (Dataset).
    severity
        Damage state label.
    response
        Response name.
    ax
        Axes to draw into; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = new_axes(ax, (7.0, 4.5))
    s = sensitivity.sel(severity=severity, response=response)
    rpm = s["rpm"].values
    for i, p in enumerate(s["parameter"].values):
        colour = f"C{i}"
        ax.plot(rpm, s["central"].sel(parameter=p).values, "-o", color=colour, ms=3, label=_LABELS.get(str(p), str(p)))
        ax.plot(rpm, s["plus"].sel(parameter=p).values, "--", color=colour, lw=0.8)
        ax.plot(rpm, s["minus"].sel(parameter=p).values, ":", color=colour, lw=0.8)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel("pinion speed (rpm)")
    ax.set_ylabel(f"S of {response} (−)")
    ax.set_title(f"{severity}: central S (solid), S⁺ (dashed), S⁻ (dotted)")
    ax.legend(fontsize="small")
    return ax.figure


def plot_sensitivity_magnitudes(sensitivity, *, severity: str,
                                responses=("rms_acc_gear_m_per_s2", "dte_p2p_m", "mesh_harmonic_1_m_per_s2", "ser")):
    """|S| per parameter, bars grouped by speed, one panel per response (a)–(d).

    Parameters
    ----------
    sensitivity
        ``LocalSensitivity.sensitivity``.
    severity
        Damage state label.
    responses
        Four response names.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = new_figure((10.0, 7.0))
    axes = fig.subplots(2, 2)
    s = sensitivity.sel(severity=severity)
    params = [str(p) for p in s["parameter"].values]
    rpm = s["rpm"].values
    width = 0.8 / max(1, len(rpm))
    for ax, r, tag in zip(axes.flat, responses, "abcd"):
        vals = np.abs(s["central"].sel(response=r).values)  # (parameter, speed)
        for j, speed in enumerate(rpm):
            ax.bar(np.arange(len(params)) + (j - len(rpm) / 2 + 0.5) * width, vals[:, j], width,
                   label=f"{speed:.0f} rpm")
        ax.set_xticks(np.arange(len(params)), [_LABELS.get(p, p) for p in params])
        ax.set_ylabel("|S| (−)")
        ax.set_title(f"({tag}) {r}")
    axes.flat[0].legend(fontsize="x-small", ncol=2)
    fig.suptitle(f"{severity}: |S| per parameter and speed")
    return fig


def plot_spectra(spectra, *, title: str = "", ax=None):
    """Amplitude spectra of the gear acceleration.

    Parameters
    ----------
    spectra
        Label -> (freq in Hz, amplitude in m/s²).
    title
        Axes title.
    ax
        Axes to draw into; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = new_axes(ax, (7.0, 4.5))
    top = max(float(np.max(a)) for _, a in spectra.values())
    for label, (f, a) in spectra.items():
        ax.semilogy(f, np.maximum(a, 1e-12), lw=0.8, label=label)
    ax.set_ylim(top * 1e-5, top * 3)  # five decades below the largest line
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude of ÿ2 (m/s²)")
    ax.set_title(title)
    ax.legend(fontsize="small")
    return ax.figure


def write_figures(result, config, folder) -> list[Path]:
    """Write the six figures of :data:`FIGURES` (plus the spectra panels) into ``folder``.

    Parameters
    ----------
    result
        A :class:`~geardyn.sensitivity.local.LocalSensitivity`.
    config
        Its configuration (for the spectra).
    folder
        An existing folder.

    Returns
    -------
    list of pathlib.Path
    """
    from geardyn.io import atomic_path
    from geardyn.sensitivity.spectra import spectra

    folder = Path(folder)
    s = result.sensitivity
    present = {str(v) for v in s["severity"].values}
    paths = []
    top = float(np.max(s["rpm"].values))
    for name, (kind, severity) in FIGURES.items():
        if severity not in present:
            continue
        if kind == "speed":
            fig = new_figure((13.0, 4.5))
            ax1, ax2 = fig.subplots(1, 2)
            plot_sensitivity_vs_speed(s, severity=severity, ax=ax1)
            plot_spectra(spectra(config, result, severity, top), title=f"{severity}, {top:.0f} rpm", ax=ax2)
            ax2.set_xlim(0, 12 * top / 60 * config.pair.pinion.n_teeth)
        else:
            fig = plot_sensitivity_magnitudes(s, severity=severity)
        path = folder / name
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", dpi=120)
        paths.append(path)
    return paths
