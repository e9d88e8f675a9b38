"""Vibration analysis of simulated and measured signals (docs/signals.md).

One :class:`Signal` type for geardyn runs and measured files (:mod:`.readers`); spectra
(:mod:`.spectrum`), mesh harmonics and sidebands (:mod:`.sidebands`), order tracking
(:mod:`.orders`), time-synchronous averaging and the regular/difference/residual signals
(:mod:`.tsa`), time–frequency maps (:mod:`.timefreq`), condition indicators
(:mod:`.indicators`), a housing transfer path and measurement noise (:mod:`.transfer`), and
the entry point :func:`analyze` (:mod:`.analyze`).
"""

from geardyn.signals.analyze import (
    AnalysisOptions,
    AnalysisResult,
    EnsembleResult,
    analyze,
    analyze_ensemble,
    analyze_files,
)
from geardyn.signals.readers import read_signal, signal_from_run
from geardyn.signals.sidebands import SidebandTable, sideband_table
from geardyn.signals.signal import Signal
from geardyn.signals.spectrum import Spectrum, amplitude_spectrum, order_spectrum, welch_psd
from geardyn.signals.tsa import (
    SynchronousAverage,
    difference_signal,
    regular_signal,
    residual_signal,
    synchronous_average,
)

__all__ = [
    "AnalysisOptions", "AnalysisResult", "EnsembleResult", "SidebandTable", "Signal", "Spectrum",
    "SynchronousAverage", "amplitude_spectrum", "analyze", "analyze_ensemble", "analyze_files", "difference_signal",
    "order_spectrum", "read_signal", "regular_signal", "residual_signal", "sideband_table",
    "signal_from_run", "synchronous_average", "welch_psd",
]
