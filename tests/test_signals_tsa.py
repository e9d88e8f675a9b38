"""TSA, angular resampling and the order-domain signals: reference tier."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import SignalError
from geardyn.signals import Signal, amplitude_spectrum, difference_signal, regular_signal, residual_signal, synchronous_average
from geardyn.signals.orders import angle_domain, tach_pulses
from geardyn.signals.tsa import mesh_band_envelope, order_sets, remove_bands

Z = (19, 48)


def _orders(n, parts):
    """One revolution of n samples holding cos components {order: amplitude}."""
    th = 2 * math.pi * np.arange(n) / n
    return sum(a * np.cos(k * th + 0.1 * k) for k, a in parts.items())


def test_regular_difference_residual_are_exactly_the_parts_put_in():
    n, z = 512, 19
    dc = {0: 0.7}
    shaft = {1: 1.0, 2: 0.5}
    mesh = {19: 3.0, 38: 1.2, 57: 0.4}
    side1 = {18: 0.2, 20: 0.25, 37: 0.1, 39: 0.12}
    other = {5: 0.05, 23: 0.03, 45: 0.02, 3: 0.04}  # order 3 > H_s = 2 stays in d and r
    x = _orders(n, {**dc, **shaft, **mesh, **side1, **other})
    y = regular_signal(x, mesh_order=z)
    d = difference_signal(x, mesh_order=z)
    r = residual_signal(x, mesh_order=z)
    # exact selections of DFT lines: round-off of a 512-point FFT pair, ~1e-15 × amplitude
    np.testing.assert_allclose(y, _orders(n, {**shaft, **mesh, **side1}), atol=1e-13)
    np.testing.assert_allclose(d, _orders(n, other), atol=1e-13)
    np.testing.assert_allclose(r, _orders(n, {**side1, **other}), atol=1e-13)
    np.testing.assert_allclose(0.7 + y + d, x, atol=1e-13)  # TSA = mean + regular + difference


def test_order_sets_name_the_removed_orders():
    s = order_sets(128, 19, shaft_harmonics=2)
    assert list(np.flatnonzero(s["shaft"])) == [1, 2]
    assert list(np.flatnonzero(s["mesh"])) == [19, 38, 57]
    assert list(np.flatnonzero(s["sidebands"])) == [18, 20, 37, 39, 56, 58]


def test_tsa_exact_of_integer_samples_per_rev_and_noise_attenuation():
    f1, n_rev, spr = 2.0, 400, 256
    fs = f1 * spr
    rng = np.random.default_rng(7)
    base = _orders(spr, {19: 1.0, 20: 0.2})
    sigma = 0.5
    x = np.tile(base, n_rev) + rng.normal(0, sigma, spr * n_rev)
    avg = synchronous_average(Signal(x, fs, speed=2 * math.pi * f1, n_teeth=Z))
    assert avg.exact and avg.n_revolutions == n_rev and avg.samples_per_rev == spr
    noise = avg.samples - base
    # the average of N_r independent draws has σ/√N_r; the sample std of 256 such values
    # scatters by 1/√(2·256) ≈ 4.4 % (3σ 13 %)
    assert np.std(noise) == pytest.approx(sigma / math.sqrt(n_rev), rel=0.15)


def test_tsa_attenuation_scales_as_inverse_sqrt_revolutions():
    rng = np.random.default_rng(3)
    spr, f1 = 128, 1.0
    ratios = []
    for n_rev in (16, 64, 256):
        x = rng.normal(0, 1.0, spr * n_rev)
        avg = synchronous_average(Signal(x, spr * f1, speed=2 * math.pi * f1, n_teeth=Z))
        ratios.append(np.std(avg.samples) * math.sqrt(n_rev))
    # each ratio is 1 within the 1/√(2·128) ≈ 6 % scatter of a 128-sample std (4σ 25 %)
    np.testing.assert_allclose(ratios, 1.0, rtol=0.25)


def test_tsa_of_non_integer_samples_per_rev_resamples():
    f1 = 3.0
    fs = 1000.0  # 333.33 samples per revolution
    t = np.arange(int(20 * fs)) / fs
    x = np.cos(2 * math.pi * 19 * f1 * t) + 0.3 * np.cos(2 * math.pi * 20 * f1 * t)
    avg = synchronous_average(Signal(x, fs, speed=2 * math.pi * f1, n_teeth=Z))
    assert not avg.exact and avg.n_revolutions == 59
    a = avg.order_amplitudes()
    # cubic-spline interpolation at 17.5 samples per period of order 19: error ~ (hω)^4/384
    assert a[19] == pytest.approx(1.0, abs=2e-3)
    assert a[20] == pytest.approx(0.3, abs=1e-3)


def test_angular_resampling_of_linear_run_up_recovers_the_orders():
    # shaft from 2 to 6 rev/s in 8 s: angle r(t) = f0 t + a t²/2 revolutions
    f0, rate, fs, dur = 2.0, 0.5, 5000.0, 8.0
    t = np.arange(int(dur * fs)) / fs
    r = f0 * t + 0.5 * rate * t**2
    x = np.sin(2 * math.pi * 19 * r) + 0.25 * np.sin(2 * math.pi * 7 * r)
    tach = np.sin(2 * math.pi * r)  # a once-per-revolution keyphasor sine: rising zero crossings
    pulses = tach_pulses(tach, fs, threshold=0.0)
    sig = Signal(x, fs, speed=2 * math.pi * 4.0, n_teeth=Z, tach=pulses)
    rec = angle_domain(sig, samples_per_rev=256)
    spec = np.abs(np.fft.rfft(rec.signal.samples)) * 2 / rec.signal.n_samples
    orders = np.arange(spec.size) / rec.n_revolutions
    # the pulses lie at a fixed angle: the tach spline's error plus the cubic sample
    # interpolation (≥ 43 samples per period of order 19) keep each order within 1 %
    assert spec[np.argmin(abs(orders - 19))] == pytest.approx(1.0, rel=0.01)
    assert spec[np.argmin(abs(orders - 7))] == pytest.approx(0.25, rel=0.01)
    # and nothing is smeared: energy outside the two orders is below 1e-4 of the total
    mask = (abs(orders - 19) > 0.01) & (abs(orders - 7) > 0.01)
    assert np.sum(spec[mask] ** 2) < 1e-4 * np.sum(spec**2)
    # a plain spectrum in time smears order 19 over 38..114 Hz (amplitude ~ 1/sqrt(76 Hz · 8 s) per line)
    assert amplitude_spectrum(x, fs=fs).amplitude.max() < 0.2
    avg = synchronous_average(sig, samples_per_rev=256)
    assert avg.order_amplitudes()[19] == pytest.approx(1.0, rel=0.01)


def test_mesh_band_envelope_of_am_tone():
    n, z = 1024, 19
    th = 2 * math.pi * np.arange(n) / n
    x = (1 + 0.5 * np.cos(th)) * np.cos(z * th)
    e = mesh_band_envelope(x, mesh_order=z)
    np.testing.assert_allclose(e, 1 + 0.5 * np.cos(th), atol=1e-12)


def test_remove_bands_zeroes_lines():
    fs, n = 100.0, 1000
    t = np.arange(n) / fs
    x = np.sin(2 * math.pi * 5 * t) + np.sin(2 * math.pi * 20 * t)
    np.testing.assert_allclose(remove_bands(x, fs, [5.0], 0.5), np.sin(2 * math.pi * 20 * t), atol=1e-12)


def test_record_shorter_than_a_revolution_is_refused():
    with pytest.raises(SignalError, match="shorter than one revolution"):
        synchronous_average(Signal(np.ones(100), 1000.0, speed=2 * math.pi * 1.0, n_teeth=Z))
    with pytest.raises(SignalError, match="teeth"):
        synchronous_average(Signal(np.ones(100), 1000.0, speed=2 * math.pi * 1.0))


def test_analyze_of_a_run_up_reads_sidebands_in_orders():
    from geardyn.signals import analyze

    f0, rate, fs, dur = 2.0, 0.5, 5000.0, 8.0
    t = np.arange(int(dur * fs)) / fs
    r = f0 * t + 0.5 * rate * t**2
    x = (1 + 0.4 * np.cos(2 * math.pi * r)) * np.sin(2 * math.pi * 19 * r)
    sig = Signal(x, fs, speed=2 * math.pi * 4.0, n_teeth=Z, tach=tach_pulses(np.sin(2 * math.pi * r), fs, threshold=0.0))
    res = analyze(sig, samples_per_rev=256)
    # AM index 0.4: sidebands 0.2 each, read in the angle domain (cubic interpolation, ~1 %)
    assert res.sidebands.get("fm-1f1").amplitude == pytest.approx(0.2, rel=0.02)
    assert res.sidebands.get("fm+1f1").amplitude == pytest.approx(0.2, rel=0.02)
    assert not res.average.exact


def test_spectrogram_of_an_angle_resampled_run_up_holds_the_order_still():
    from geardyn.signals.timefreq import spectrogram

    f0, rate, fs, dur = 2.0, 0.5, 5000.0, 8.0
    t = np.arange(int(dur * fs)) / fs
    r = f0 * t + 0.5 * rate * t**2
    sig = Signal(np.sin(2 * math.pi * 19 * r), fs, speed=2 * math.pi * 4.0, n_teeth=Z,
                 tach=tach_pulses(np.sin(2 * math.pi * r), fs, threshold=0.0))
    rec = angle_domain(sig, samples_per_rev=256)
    m = spectrogram(rec.signal)  # "time" = angle / mean speed: order 19 at 19 × mean f1
    ridge = m.freq[np.argmax(m.amplitude, axis=0)]
    f_order = 19 * rec.signal.shaft_frequency()
    # one line of the STFT (4 mesh periods: ±f_mesh/4 per line) in every column
    assert np.all(np.abs(ridge - f_order) <= (m.freq[1] - m.freq[0]))
    raw = spectrogram(sig, window_duration=4 / f_order)  # in time, the line sweeps 38 -> 114 Hz
    assert np.ptp(raw.freq[np.argmax(raw.amplitude, axis=0)]) > 50
