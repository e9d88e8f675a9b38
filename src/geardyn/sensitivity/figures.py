"""The seed's Figs. 7–12 as computed figures of a local study (files written atomically)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["FIGURES", "spectra", "write_figures"]

# figure file -> (kind, severity): the seed's numbering
FIGURES = {
    "fig07_healthy_vs_speed.png": ("speed", "healthy"),
    "fig08_healthy_magnitudes.png": ("magnitudes", "healthy"),
    "fig09_25pct_magnitudes.png": ("magnitudes", "25%"),
    "fig10_50pct_magnitudes.png": ("magnitudes", "50%"),
    "fig11_25pct_vs_speed.png": ("speed", "25%"),
    "fig12_50pct_vs_speed.png": ("speed", "50%"),
}


def spectra(config, result, severity: str, rpm: float, *, samples_per_mesh: int | None = None) -> dict:
    """Spectra of ÿ2 over one period at ``rpm`` for the base geometry and ε_α ± h.

    Parameters
    ----------
    config
        The study's configuration.
    result
        A :class:`~geardyn.sensitivity.local.LocalSensitivity`.
    severity
        Damage state label.
    rpm
        Pinion speed, rpm.
    samples_per_mesh
        Stiffness-table samples per mesh cycle (the study's; None: the configuration's).

    Returns
    -------
    dict
        Label -> (freq Hz, amplitude m/s²).
    """
    from geardyn.dynamics import simulate
    from geardyn.dynamics.cases import case_period, row_defaults
    from geardyn.sweeps.gear import case_model
    from geardyn.stiffness.faults.severity import SEVERITY_LEVELS, parse_severity

    level = parse_severity(SEVERITY_LEVELS.get(severity, severity))
    speed = rpm * math.pi / 30
    h = result.steps.get("contact_ratio", 0.0)
    eps = config.pair.contact_ratio
    out = {}
    for label, factor in (("base", 1.0), (f"ε_α +{h:.0%}", 1 + h), (f"ε_α −{h:.0%}", 1 - h)):
        params = {"config": config.text, "speed": speed, "severity": level, "contact_ratio": eps * factor}
        if samples_per_mesh is not None:
            params["samples_per_mesh"] = int(samples_per_mesh)
        if level > 0:
            params.update(row_defaults(config.pair, level))
        model, _, _ = case_model(params)
        run = simulate(model, speed=speed, duration=case_period(model, speed), solver="steady")
        x = run.acceleration[:, 1]
        a = np.abs(np.fft.rfft(x - x.mean())) * 2 / x.size
        out[label] = (np.fft.rfftfreq(x.size, 1 / run.fs), a)
    return out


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
    from geardyn.report.plot_sensitivity import plot_sensitivity_magnitudes, plot_sensitivity_vs_speed, plot_spectra

    folder = Path(folder)
    s = result.sensitivity
    present = {str(v) for v in s["severity"].values}
    paths = []
    top = float(np.max(s["rpm"].values))
    for name, (kind, severity) in FIGURES.items():
        if severity not in present:
            continue
        if kind == "speed":
            from geardyn.report._figure import new_figure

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
