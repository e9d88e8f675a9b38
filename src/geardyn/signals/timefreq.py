"""Time–frequency maps: STFT spectrogram (scipy ``ShortTimeFFT``) and CWT scalogram (PyWavelets).

Both are amplitude maps: a steady sine of amplitude A reads about A along its frequency.

* Spectrogram: ``scipy.signal.ShortTimeFFT`` with ``scale_to("magnitude")`` and the
  one-sided doubled FFT mode, so each column is an amplitude-correct spectrum of its
  window. The default window spans four mesh periods (mesh harmonics resolved, the
  once-per-revolution modulation of a pitted tooth visible in time), hop a quarter window.
* Scalogram: ``pywt.cwt`` with a complex Morlet wavelet ``cmorB-C`` (default
  ``cmor1.5-1.0``); scales from ``pywt.frequency2scale``. Its coefficients of a sine of
  amplitude A at the wavelet's centre frequency are A·√a/2 in magnitude (a the scale, in
  samples; PyWavelets normalises by 1/√a), so 2|C|/√a reads A.
  (``scipy.signal.cwt`` was removed in SciPy 1.15.)

Both take any window [t_start, t_stop) of a long record, and work unchanged on an
angle-resampled record (:func:`geardyn.signals.orders.angle_domain`), whose "time" is angle
over the mean speed: variable-speed records give maps in orders.

References
----------
Allen J.B., "Short term spectral analysis, synthesis, and modification by discrete Fourier
transform", IEEE Trans. ASSP 25(3) (1977) 235–238, doi:10.1109/TASSP.1977.1162950.
Lee G.R., Gommers R., Waselewski F., Wohlfahrt K., O'Leary A., "PyWavelets: a Python
package for wavelet analysis", J. Open Source Softw. 4(36) (2019) 1237, doi:10.21105/joss.01237.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from geardyn.errors import SignalError
from geardyn.signals.signal import Signal

__all__ = ["TimeFrequencyMap", "scalogram", "spectrogram"]


@dataclass(frozen=True, eq=False)
class TimeFrequencyMap:
    """An amplitude map over time and frequency.

    Parameters
    ----------
    time
        (nt,) centre times of the columns, s from the record's start.
    freq
        (nf,) Hz.
    amplitude
        (nf, nt), in ``unit``.
    unit
        Unit of the signal.
    method
        ``"stft"`` or ``"cwt"``.
    mesh_frequency
        f_mesh, Hz, when known (for overlays).
    """

    time: np.ndarray = field(repr=False)
    freq: np.ndarray = field(repr=False)
    amplitude: np.ndarray = field(repr=False)
    unit: str
    method: str
    mesh_frequency: float | None = None


def _window_of(signal: Signal, t_start: float, t_stop: float | None) -> Signal:
    if t_start == 0.0 and t_stop is None:
        return signal
    return signal.segment(t_start, t_stop)


def _mesh(signal: Signal) -> float | None:
    return signal.mesh_frequency if signal.speed is not None and signal.n_teeth is not None else None


def spectrogram(signal: Signal, *, window_duration: float | None = None, hop_fraction: float = 0.25,
                window: str = "hann", t_start: float = 0.0, t_stop: float | None = None) -> TimeFrequencyMap:
    """STFT amplitude spectrogram (``scipy.signal.ShortTimeFFT``).

    Parameters
    ----------
    signal
        The record.
    window_duration
        Window length, s; default four mesh periods (or 1/16 of the record when the mesh
        frequency is unknown).
    hop_fraction
        Hop between windows as a fraction of the window, in (0, 1].
    window
        A scipy window name.
    t_start, t_stop
        Part of the record to map, s.

    Raises
    ------
    SignalError
        A window shorter than 4 samples or longer than the record, a bad hop.
    """
    from scipy.signal import ShortTimeFFT, get_window

    sig = _window_of(signal, t_start, t_stop)
    fm = _mesh(signal)
    if window_duration is None:
        window_duration = 4.0 / fm if fm else sig.duration / 16
    n = int(round(window_duration * sig.fs))
    if not (4 <= n <= sig.n_samples):
        raise SignalError(f"window_duration={window_duration!r} s is {n} samples; it must lie in [4, {sig.n_samples}]")
    if not (0.0 < hop_fraction <= 1.0):
        raise SignalError(f"hop_fraction={hop_fraction!r} must lie in (0, 1]")
    hop = max(1, int(round(hop_fraction * n)))
    stft = ShortTimeFFT(get_window(window, n), hop=hop, fs=sig.fs, fft_mode="onesided2X", scale_to="magnitude")
    # only windows wholly inside the record: no zero-padded edge columns with half amplitude
    p0, p1 = stft.lower_border_end[1], stft.upper_border_begin(sig.n_samples)[1]
    if p1 <= p0:
        p0, p1 = stft.p_min, stft.p_max(sig.n_samples)
    S = stft.stft(sig.samples - sig.samples.mean(), p0=p0, p1=p1)
    time = stft.t(sig.n_samples, p0=p0, p1=p1) + t_start
    return TimeFrequencyMap(time=time, freq=stft.f, amplitude=np.abs(S), unit=sig.unit, method="stft", mesh_frequency=fm)


def scalogram(signal: Signal, *, freqs=None, wavelet: str = "cmor1.5-1.0", t_start: float = 0.0,
              t_stop: float | None = None, max_columns: int = 2000) -> TimeFrequencyMap:
    """CWT amplitude scalogram (``pywt.cwt``, complex Morlet by default).

    Parameters
    ----------
    signal
        The record.
    freqs
        Frequencies to map, Hz; default 96 log-spaced from f_mesh/4 (or fs/1000) to fs/4.
    wavelet
        A PyWavelets continuous wavelet name (complex Morlet ``cmorB-C``).
    t_start, t_stop
        Part of the record to map, s (the CWT of 10^6 samples at 100 scales takes seconds).
    max_columns
        The map is decimated in time to at most this many columns (after the transform).

    Raises
    ------
    SignalError
        Frequencies outside (0, fs/2), an unknown wavelet.
    """
    import pywt

    sig = _window_of(signal, t_start, t_stop)
    fm = _mesh(signal)
    if freqs is None:
        lo = fm / 4 if fm else sig.fs / 1000
        freqs = np.geomspace(lo, sig.fs / 4, 96)
    freqs = np.asarray(freqs, dtype=float)
    if freqs.ndim != 1 or freqs.size == 0 or np.any(freqs <= 0) or np.any(freqs >= sig.fs / 2):
        raise SignalError(f"freqs must lie in (0, fs/2 = {sig.fs / 2:.6g}) Hz")
    try:
        scales = pywt.frequency2scale(wavelet, freqs / sig.fs)
    except ValueError as exc:
        raise SignalError(f"wavelet={wavelet!r}: {exc}") from None
    coef, _ = pywt.cwt(sig.samples - sig.samples.mean(), scales, wavelet, sampling_period=1.0 / sig.fs, method="fft")
    amp = 2.0 * np.abs(coef) / np.sqrt(scales)[:, None]
    step = max(1, math.ceil(sig.n_samples / max_columns))
    time = np.arange(0, sig.n_samples, step) / sig.fs + t_start
    return TimeFrequencyMap(time=time, freq=freqs, amplitude=amp[:, ::step], unit=sig.unit, method="cwt",
                            mesh_frequency=fm)
