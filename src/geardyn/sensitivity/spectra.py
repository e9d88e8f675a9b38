"""Spectra of the gear acceleration at the base and the ε_α ± h geometries of a local study
(the data of the seed's Figs. 7b, 11b, 12b; drawn by :mod:`geardyn.report.plot_sensitivity`)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["spectra"]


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
