"""Spectra and sideband tables: reference tier (closed forms)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import SignalError
from geardyn.signals import Signal, amplitude_spectrum, sideband_table, welch_psd
from geardyn.signals.spectrum import order_spectrum

FS = 10_000.0
N = 10_000  # 1 s: lines every 1 Hz


@pytest.mark.parametrize("window", ["boxcar", "hann", "hamming", "blackman", "blackmanharris", "flattop"])
def test_pure_tone_lands_in_its_line_with_its_amplitude(window):
    # a tone on a line (123 Hz, 1 Hz lines) reads exactly A with every window: the window's
    # coherent gain Σw is divided out; tolerance = float round-off of a 10^4-point FFT
    t = np.arange(N) / FS
    a = 2.5
    spec = amplitude_spectrum(a * np.sin(2 * math.pi * 123.0 * t + 0.3) + 0.7, fs=FS, window=window)
    k = int(np.argmax(spec.amplitude[1:])) + 1
    assert spec.freq[k] == pytest.approx(123.0)
    assert spec.amplitude[k] == pytest.approx(a, rel=1e-10)
    assert spec.amplitude[0] == pytest.approx(0.7, rel=1e-9)


def test_off_line_tone_flattop_reads_amplitude():
    # between lines (123.5 Hz) the flat-top's scalloping loss is < 0.01 dB (Harris 1978),
    # Hann's 1.42 dB: the bracketing-line reader returns A within those losses
    t = np.arange(N) / FS
    x = np.sin(2 * math.pi * 123.5 * t)
    flat = amplitude_spectrum(x, fs=FS, window="flattop").amplitude_at(123.5)[0]
    hann = amplitude_spectrum(x, fs=FS, window="hann").amplitude_at(123.5)[0]
    assert flat == pytest.approx(1.0, abs=10 ** (0.01 / 20) - 1 + 1e-4)
    assert 10 ** (-1.43 / 20) <= hann <= 1.0


def test_parseval_boxcar_exact_and_welch_integral():
    rng = np.random.default_rng(1)
    x = rng.normal(size=N)
    spec = amplitude_spectrum(x, fs=FS, window="boxcar")
    a = spec.amplitude
    # even n: DC and Nyquist lines count A², the others A²/2 (a sine's mean square)
    power = a[0] ** 2 + a[-1] ** 2 + np.sum(a[1:-1] ** 2) / 2
    assert power == pytest.approx(np.mean(x**2), rel=1e-12)
    psd = welch_psd(x, fs=FS, nperseg=1000)
    df = psd.freq[1] - psd.freq[0]
    # Welch averages 19 segments of a white record: the integral is the variance within the
    # estimator's scatter, ~1/sqrt(19 × 1000/2) ≈ 1.5 % (2σ 3 %), plus edge effects
    assert np.sum(psd.psd) * df == pytest.approx(np.var(x), rel=0.05)


def test_am_signal_gives_sidebands_at_right_frequencies_and_amplitudes():
    # x = A (1 + m cos 2π f1 t) cos 2π fm t: sidebands fm ± f1 of amplitude A m / 2 each
    z1, z2, f1 = 19, 48, 5.0
    fm = z1 * f1
    fs, n = 4000.0, 4000 * 4  # 4 s: 20 pinion revolutions, lines every 0.25 Hz
    t = np.arange(n) / fs
    a, m = 1.5, 0.4
    x = a * (1 + m * np.cos(2 * math.pi * f1 * t)) * np.cos(2 * math.pi * fm * t)
    sig = Signal(x, fs, speed=2 * math.pi * f1, n_teeth=(z1, z2))
    spec = amplitude_spectrum(sig, window="hann")
    table = sideband_table(spec, mesh_frequency=fm, shaft_frequencies=(f1, f1 * z1 / z2), n_teeth=(z1, z2))
    assert table.get("fm").amplitude == pytest.approx(a, rel=1e-9)
    for label in ("fm-1f1", "fm+1f1"):
        row = table.get(label)
        assert row.amplitude == pytest.approx(a * m / 2, rel=1e-9)
        assert row.level_dB == pytest.approx(20 * math.log10(m / 2), abs=1e-8)
    assert table.get("fm-1f1").freq == pytest.approx(fm - f1)
    assert table.get("fm+2f1").amplitude < 1e-10  # nothing else is modulated
    assert {r.label for r in table.strongest(2)} == {"fm-1f1", "fm+1f1"}


def test_sideband_labels_and_unresolved_shaft_left_out():
    z1, z2, f1 = 19, 48, 1.0
    fs = 200.0
    x = np.cos(2 * math.pi * 19 * f1 * np.arange(800) / fs)  # 4 s: lines 0.25 Hz, f2 = 1.6 lines
    spec = amplitude_spectrum(x, fs=fs)
    table = sideband_table(spec, mesh_frequency=19.0, shaft_frequencies=(f1, f1 * z1 / z2), n_teeth=(z1, z2),
                           harmonics=2, sidebands=2)
    labels = [r.label for r in table.lines]
    assert labels[:5] == ["fm", "fm-2f1", "fm-1f1", "fm+1f1", "fm+2f1"]
    assert "2fm-2f1" in labels
    assert not any(r.shaft == "gear" for r in table.lines)  # 0.4 Hz < 3 lines: not resolved


def test_order_spectrum_of_integer_and_resampled_records_agree():
    z = (19, 48)
    f1 = 3.0
    fs = 1000.0  # 333.33 samples per revolution: resampled
    t = np.arange(int(10 * fs)) / fs
    x = np.cos(2 * math.pi * 19 * f1 * t) + 0.1 * np.cos(2 * math.pi * 7 * f1 * t)
    spec = order_spectrum(Signal(x, fs, speed=2 * math.pi * f1, n_teeth=z), window="boxcar")
    o = spec.order
    # whole revolutions in angle: orders on lines; interpolation error of a cubic spline at
    # 17.5 samples per period of order 19, about (h ω)^4/384 ≈ 1e-4
    assert spec.amplitude[np.argmin(abs(o - 19))] == pytest.approx(1.0, abs=2e-3)
    assert spec.amplitude[np.argmin(abs(o - 7))] == pytest.approx(0.1, abs=2e-4)


def test_bad_inputs():
    with pytest.raises(SignalError, match="window"):
        amplitude_spectrum(np.ones(8), fs=1.0, window="nope")
    with pytest.raises(SignalError, match="fs"):
        amplitude_spectrum(np.ones(8))
    with pytest.raises(SignalError, match="NaN"):
        Signal(np.array([1.0, np.nan]), 10.0)
    with pytest.raises(SignalError, match="fs"):
        Signal(np.ones(4), 0.0)
    with pytest.raises(SignalError, match="speed"):
        Signal(np.ones(4), 10.0, speed=-1.0)


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(z1=st.integers(12, 40), z2=st.integers(20, 90), k=st.integers(1, 3), n=st.integers(1, 2),
       shaft=st.sampled_from(["pinion", "gear"]))
def test_sidebands_land_at_mesh_harmonics_plus_minus_shaft_orders(z1, z2, k, n, shaft):
    # a tone placed at n·fm + k·f_shaft is found in the row labelled so, at full amplitude
    f1 = 8.0
    f2 = f1 * z1 / z2
    fsh = f1 if shaft == "pinion" else f2
    fm = z1 * f1
    dur = z2 / math.gcd(z1, z2) / f1  # a hunting period: both shafts turn whole revolutions
    fs = 8 * (n + 1) * fm
    t = np.arange(int(round(dur * fs))) / fs
    x = np.cos(2 * math.pi * (n * fm + k * fsh) * t)
    spec = amplitude_spectrum(x, fs=fs, window="boxcar")
    table = sideband_table(spec, mesh_frequency=fm, shaft_frequencies=(f1, f2), n_teeth=(z1, z2),
                           harmonics=n, sidebands=3, coherent=True)
    label = f"{'fm' if n == 1 else f'{n}fm'}+{k}f{1 if shaft == 'pinion' else 2}"
    row = table.get(label)
    assert row.amplitude == pytest.approx(1.0, rel=1e-9)
    assert row.freq == pytest.approx(n * fm + k * fsh)
