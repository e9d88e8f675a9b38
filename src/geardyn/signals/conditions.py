"""Healthy and pitted conditions of one gearbox analysed alike (the seed's Figs. 4–6).

:func:`condition_cases` simulates a configuration at one speed for each pitting severity
(the deterministic layouts of :mod:`geardyn.stiffness.faults.severity` on pinion tooth 0),
takes one channel (DTE, a body acceleration or the housing accelerometer) and returns for
each its :class:`~geardyn.signals.Signal`, :class:`~geardyn.signals.AnalysisResult` and
spectrogram, ready for :func:`geardyn.report.plot_signals.plot_condition_comparison`,
which draws them side by side on common scales.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

from geardyn.signals.analyze import AnalysisResult, analyze
from geardyn.signals.readers import signal_from_run
from geardyn.signals.signal import Signal
from geardyn.signals.timefreq import TimeFrequencyMap, spectrogram

__all__ = ["ConditionCase", "condition_cases"]


@dataclass(frozen=True)
class ConditionCase:
    """One condition: its label, record, analysis and spectrogram.

    Parameters
    ----------
    label
        E.g. ``"25% pitting, 100 rpm"``.
    severity
        Pitting severity s (0 = healthy).
    signal, result, tfmap
        The record, its analysis and its spectrogram.
    """

    label: str
    severity: float
    signal: Signal = field(repr=False)
    result: AnalysisResult = field(repr=False)
    tfmap: TimeFrequencyMap = field(repr=False)

    def as_tuple(self):
        """(label, signal, result, tfmap), the form the comparison plot takes."""
        return self.label, self.signal, self.result, self.tfmap


def condition_cases(config, *, speed: float, severities: Sequence = ("healthy", "25%", "50%"), duration: float = 1.0,
                    channel: str = "dte", snr_db: float | None = None, seed: int = 0,
                    spectrogram_window: float | None = None) -> list[ConditionCase]:
    """Simulate and analyse each severity at ``speed``.

    Parameters
    ----------
    config
        A :class:`geardyn.presets.Config` (e.g. ``load_preset("classic-19-48")``).
    speed
        Pinion speed, rad/s (from rpm: ``rpm * math.pi / 30``).
    severities
        ``"healthy"``, ``"25%"``, ``0.5``, ... (:func:`~geardyn.stiffness.faults.severity.parse_severity`).
    duration
        Record length, s (the analysis uses its whole periods).
    channel
        Run channel (``"dte"``, ``"y1_ddot"``, ``"housing_acc"``, ...).
    snr_db
        Add seeded white noise at this SNR, dB (None: the noise-free simulation).
    seed
        Noise seed (each case uses ``seed + index``).
    spectrogram_window
        STFT window, s (default: four mesh periods).

    Raises
    ------
    GeardynError
        As the simulation and the analysis.
    """
    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config
    from geardyn.signals.transfer import add_noise
    from geardyn.stiffness.faults.severity import parse_severity, severity_layout

    out = []
    for i, sev in enumerate(severities):
        s = 0.0 if sev == "healthy" else parse_severity(sev)
        faults = severity_layout(config.pair, s) if s > 0 else ()
        model = model_from_config(config, faults=faults)
        run = simulate(model, speed=speed, duration=duration)
        sig = signal_from_run(run, channel)
        if snr_db is not None:
            sig = add_noise(sig, snr_db, seed=seed + i)
        label = f"{'healthy' if s == 0 else f'{100 * s:g}% pitting'}, {speed * 30 / math.pi:.6g} rpm"
        out.append(ConditionCase(label=label, severity=s, signal=sig, result=analyze(sig),
                                 tfmap=spectrogram(sig, window_duration=spectrogram_window)))
    return out
