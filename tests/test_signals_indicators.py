"""Condition indicators: closed forms, Gaussian limits, and the oplib NA4 example."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import SignalError
from geardyn.signals import indicators as ind
from geardyn.signals.tsa import remove_bands


def test_sine_closed_forms():
    n = 4096
    x = 2.0 * np.sin(2 * math.pi * 8 * np.arange(n) / n) + 5.0
    assert ind.rms(x) == pytest.approx(2 / math.sqrt(2), rel=1e-12)
    assert ind.peak(x) == pytest.approx(2.0, rel=1e-12)
    assert ind.peak_to_peak(x) == pytest.approx(4.0, rel=1e-12)
    assert ind.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-12)
    assert ind.kurtosis(x) == pytest.approx(1.5, rel=1e-12)  # E sin⁴ / (E sin²)² = (3/8)/(1/4)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gaussian_noise_gives_kurtosis_and_fm4_near_3(seed):
    n = 200_000
    x = np.random.default_rng(seed).normal(0.0, 2.0, n)
    # sampling std of the kurtosis of n Gaussian samples: sqrt(24/n) = 0.011; allow 4σ
    tol = 4 * math.sqrt(24 / n)
    assert ind.kurtosis(x) == pytest.approx(3.0, abs=tol)
    assert ind.fm4(x) == pytest.approx(3.0, abs=tol)
    # sixth and eighth normalised moments: 15 and 105. The raw sample moment m6/σ⁶ has
    # variance (E x¹² − 15²)/n = (10395 − 225)/n (m8: (E x¹⁶ − 105²)/n = (2027025 − 11025)/n);
    # normalising by the sample variance only lowers it (delta method): 4σ of the raw moment
    assert ind.m6a(x) == pytest.approx(15.0, abs=4 * math.sqrt((10395 - 225) / n))
    assert ind.m8a(x) == pytest.approx(105.0, abs=4 * math.sqrt((2027025 - 105**2) / n))


def test_sideband_indicators_on_order_amplitudes():
    a = np.zeros(100)
    a[19], a[18], a[20], a[17], a[21] = 2.0, 0.3, 0.5, 0.1, 0.1
    assert ind.sideband_index(a, 19) == pytest.approx(0.4)
    assert ind.sideband_energy_ratio(a, 19) == pytest.approx((0.3 + 0.5 + 0.1 + 0.1) / 2.0)
    tsa = np.sin(np.linspace(0, 2 * math.pi, 64, endpoint=False))
    assert ind.sideband_level_factor(a, 19, tsa) == pytest.approx(0.8 / ind.rms(tsa))
    assert ind.fm0(tsa, [1.0, 1.0]) == pytest.approx(ind.peak_to_peak(tsa) / 2)


def test_ensemble_normaliser_running_and_frozen():
    norm = ind.EnsembleNormaliser(baseline=2)
    v = [1.0, 3.0, 8.0]
    out = [norm.add(math.sqrt(2 * vi) * np.sin(np.linspace(0, 2 * math.pi, 1000, endpoint=False))) for vi in v]
    running = [o[0] for o in out]
    frozen = [o[1] for o in out]
    np.testing.assert_allclose(running, [1.0, 2.0, 4.0], rtol=1e-12)
    np.testing.assert_allclose(frozen, [1.0, 2.0, 2.0], rtol=1e-12)
    with pytest.raises(SignalError):
        ind.EnsembleNormaliser(baseline=0)


# OnePredict oplib, oplib/feature/gear_condition_metrics.py, docstring of na4: the published
# list for k = 1..10 (rpm 180, fs 50 kHz, t = arange(0, 1/3 - 1/fs, 1/fs), shaft 3 Hz and
# 6 Hz, mesh 51/102 and 153/306 Hz tones of amplitude 3 and 4, fault 2k/6 at 30 Hz; lines
# within half a shaft frequency of the shaft and both mesh frequencies and their second
# harmonics removed; scipy.stats.moment central moments)
OPLIB_NA4 = [1.536982703280907, 3.857738227803903, 5.590250485891509, 6.835250547872656, 7.755227746173137,
             8.457654233606695, 9.009683995782796, 9.454160950683573, 9.819352835339927, 10.12454304712786]


def test_oplib_na4_docstring_example_is_reproduced():
    rpm, fs = 180.0, 50e3
    t = np.arange(0, (1 / 3) - 1 / fs, 1 / fs)
    f0 = rpm / 60
    norm = ind.EnsembleNormaliser()
    centres = [h * f for f in (51.0, 153.0, f0) for h in (1, 2)]
    got = []
    for k in range(1, 11):
        x = (np.sin(2 * math.pi * f0 * t) + np.sin(2 * math.pi * 2 * f0 * t)
             + 3 * np.sin(2 * math.pi * 51 * t) + 3 * np.sin(2 * math.pi * 102 * t)
             + 4 * np.sin(2 * math.pi * 153 * t) + 4 * np.sin(2 * math.pi * 306 * t)
             + 2 * (k / 6) * np.sin(2 * math.pi * 10 * f0 * t))
        r = remove_bands(x, fs, centres, f0 / 2)
        running, _ = norm.add(r)
        got.append(ind.na4(r, running))
    # the same arithmetic in a different order (rfft/irfft, moments): round-off only
    np.testing.assert_allclose(got, OPLIB_NA4, rtol=1e-9)


def test_one_pass_record_statistics_equal_the_single_functions():
    x = np.random.default_rng(9).standard_t(5, 10_001) + 3.0
    got = ind.record_statistics(x)
    want = {"rms": ind.rms(x), "peak": ind.peak(x), "p2p": ind.peak_to_peak(x), "crest_factor": ind.crest_factor(x),
            "kurtosis": ind.kurtosis(x)}
    for k, v in want.items():
        assert got[k] == pytest.approx(v, rel=1e-12), k
    for m in (2, 4, 6, 8, 10):  # moments by products against numpy's power
        c = x - x.mean()
        assert ind.normalised_moment(x, m) == pytest.approx(np.mean(c**m) / np.mean(c**2) ** (m / 2), rel=1e-12)


def test_registry_names_units_and_cli_keys_agree():
    from test_signals_cli import INDICATOR_KEYS

    assert set(ind.INDICATORS) == set(ind.INDICATOR_UNITS) == set(INDICATOR_KEYS)
