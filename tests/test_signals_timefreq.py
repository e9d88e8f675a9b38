"""Spectrogram and scalogram: amplitude-correct maps on a window of a record."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import SignalError
from geardyn.signals import Signal
from geardyn.signals.timefreq import scalogram, spectrogram

FS = 5000.0


def _sig(dur=2.0, a=2.0, f=200.0):
    t = np.arange(int(dur * FS)) / FS
    return Signal(a * np.sin(2 * math.pi * f * t), FS, speed=2 * math.pi * f / 19, n_teeth=(19, 48))


def test_spectrogram_reads_the_tone_amplitude_in_every_column():
    m = spectrogram(_sig())
    k = int(np.argmin(abs(m.freq - 200.0)))
    # default window = 4 mesh periods = 100 samples: 200 Hz falls on a line (50 Hz lines);
    # ShortTimeFFT's magnitude scaling with the doubled one-sided mode: round-off only
    np.testing.assert_allclose(m.amplitude[k], 2.0, rtol=1e-9)
    assert m.time[0] >= 0 and m.time[-1] <= 2.0 and m.mesh_frequency == pytest.approx(200.0)


def test_spectrogram_window_of_a_long_record_and_bad_window():
    m = spectrogram(_sig(), t_start=0.5, t_stop=1.0, window_duration=0.05)
    assert 0.5 <= m.time[0] and m.time[-1] <= 1.0
    with pytest.raises(SignalError, match="window_duration"):
        spectrogram(_sig(), window_duration=10.0)


def test_scalogram_reads_the_tone_amplitude_at_its_frequency():
    m = scalogram(_sig(), freqs=[100.0, 200.0, 400.0])
    inner = m.amplitude[1, 100:-100]  # away from the edges (cone of influence)
    # the discretised Morlet (centre 1 Hz, bandwidth 1.5) reads A within 0.5 %; the
    # neighbouring octaves see its Gaussian skirt only (< 3 % of A)
    assert np.mean(inner) == pytest.approx(2.0, rel=5e-3)
    assert np.max(m.amplitude[[0, 2], 100:-100]) < 0.06
    with pytest.raises(SignalError, match="freqs"):
        scalogram(_sig(), freqs=[3000.0])
