"""analyze(): against the plain reference, the periodic-steady-state fast path, runs and ensembles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import make_synthetic_model, rpm
from geardyn.dynamics import simulate
from geardyn.errors import SignalError
from geardyn.signals import analyze, analyze_ensemble, signal_from_run
from geardyn.signals.reference import reference_analysis


@pytest.fixture(scope="module")
def pitted_run(classic_dynamics):
    pair, params = classic_dynamics
    model = make_synthetic_model(pair, params, samples_per_mesh=40, dip=0.2)
    return simulate(model, speed=rpm(1200), duration=1.0)


@pytest.fixture(scope="module")
def healthy_run(classic_dynamics):
    pair, params = classic_dynamics
    model = make_synthetic_model(pair, params, samples_per_mesh=40)
    return simulate(model, speed=rpm(1200), duration=1.0)


@pytest.mark.parametrize("channel", ["dte", "y1_ddot"])
def test_analyze_matches_the_plain_reference(pitted_run, channel):
    sig = signal_from_run(pitted_run, channel)
    fast = analyze(sig)
    ref = reference_analysis(sig, window=None)
    # the same definitions computed by independent arithmetic: round-off of FFTs over
    # 10^4..10^5 samples and of moments of order 8 (relative 1e-9)
    for name, value in ref["indicators"].items():
        assert fast.indicators[name] == pytest.approx(value, rel=1e-9, abs=1e-300), name
    got = {r.label: r.amplitude for r in fast.sidebands.lines}
    assert set(got) == set(ref["sidebands"])
    for label, a in ref["sidebands"].items():
        assert got[label] == pytest.approx(a, rel=1e-9, abs=1e-12 * got["fm"]), label


def test_hann_window_path_matches_reference(pitted_run):
    sig = signal_from_run(pitted_run, "dte")
    sig = sig.with_samples(sig.samples, periodic=False, period_samples=None)
    fast = analyze(sig, window="hann")
    ref = reference_analysis(sig, window="hann")
    got = {r.label: r.amplitude for r in fast.sidebands.lines}
    for label, a in ref["sidebands"].items():
        assert got[label] == pytest.approx(a, rel=1e-9), label


@pytest.mark.parametrize("which", ["pitted", "healthy"])
def test_one_period_gives_the_indicators_of_the_whole_steady_record(pitted_run, healthy_run, which):
    run = pitted_run if which == "pitted" else healthy_run
    sig = signal_from_run(run, "dte")
    assert sig.periodic and sig.n_samples > 10 * sig.period_samples
    one = sig.one_period()
    # the period spans a pinion revolution (pitted) or is tiled to one (healthy: a mesh cycle)
    assert one.n_samples == round(sig.fs / sig.shaft_frequency("pinion"))
    whole, short = analyze(sig), analyze(one)
    # the tiled record's TSA is the period itself, its whole periods have its moments:
    # equal to round-off (moments of up to 8th order over 10^5 samples)
    np.testing.assert_allclose(whole.average.samples, short.average.samples, rtol=0, atol=1e-12 * np.ptp(one.samples))
    for name, v in whole.indicators.items():
        assert short.indicators[name] == pytest.approx(v, rel=1e-8, abs=1e-14, nan_ok=True), name
    # sideband lines that both spectra hold (pinion orders) have the same amplitudes
    for row in short.sidebands.lines:
        assert whole.sidebands.get(row.label).amplitude == pytest.approx(row.amplitude, rel=1e-8,
                                                                         abs=1e-12 * short.sidebands.get("fm").amplitude)


def test_pitting_makes_sidebands_and_healthy_has_none(pitted_run, healthy_run):
    h = analyze(signal_from_run(healthy_run, "dte"))
    p = analyze(signal_from_run(pitted_run, "dte"))
    fm_h = h.sidebands.get("fm").amplitude
    # healthy: period = one mesh cycle, so no pinion-order sidebands beyond round-off
    assert max(r.amplitude for r in h.sidebands.sidebands()) < 1e-9 * fm_h
    assert p.sidebands.get("fm-1f1").amplitude > 1e-3 * p.sidebands.get("fm").amplitude
    assert p.indicators["energy_ratio"] > 100 * max(h.indicators["energy_ratio"], 1e-12)
    assert p.indicators["sideband_energy_ratio"] > 0.01


def test_run_file_round_trip_and_channels(pitted_run, tmp_path):
    path = tmp_path / "run.nc"
    pitted_run.save(path)
    a = signal_from_run(path, "mesh_force")
    b = signal_from_run(pitted_run, "mesh_force")
    assert a.unit == "N" and a.n_teeth == (19, 48) and a.periodic
    assert a.period_samples == b.period_samples  # found on the data (open_run) = the run's sampling
    np.testing.assert_allclose(a.samples, b.samples)
    assert a.fs == pytest.approx(b.fs) and a.speed == pytest.approx(b.speed)
    with pytest.raises(SignalError, match="does not exist"):
        signal_from_run(path, "nope")
    assert analyze(a).to_dict()["na4"] == pytest.approx(analyze(b).indicators["na4"])


def test_ensemble_na4_uses_running_mean_variance(pitted_run):
    base = signal_from_run(pitted_run, "dte")
    rng = np.random.default_rng(5)
    scale = np.std(base.samples)
    # growing non-synchronous noise changes the residual's variance from record to record
    sigs = [base] + [base.with_samples(base.samples + rng.normal(0, f * scale, base.n_samples)) for f in (0.05, 0.2)]
    ens = analyze_ensemble(sigs, baseline=1)
    singles = [analyze(s) for s in sigs]
    v = [s.residual_variance for s in singles]
    for m, rec in enumerate(ens.records):
        mean_v = np.mean(v[: m + 1])
        assert rec.indicators["na4"] == pytest.approx(singles[m].indicators["na4"] * (v[m] / mean_v) ** 2, rel=1e-10)
        assert rec.indicators["na4_star"] == pytest.approx(singles[m].indicators["na4"] * (v[m] / v[0]) ** 2, rel=1e-10)
    assert len(set(v)) == 3
    d = ens.to_dict()
    assert d["n_records"] == 3 and len(d["records"]) == 3 and "sidebands" in d["records"][0]


def test_bad_inputs(pitted_run):
    sig = signal_from_run(pitted_run, "dte")
    with pytest.raises(SignalError, match="shaft"):
        analyze(sig, shaft="motor")
    with pytest.raises(SignalError, match="unknown analysis option"):
        analyze(sig, bogus=1)
    with pytest.raises(SignalError, match="rpm"):
        analyze(sig.with_samples(sig.samples, speed=None))
    with pytest.raises(SignalError, match="shorter than one revolution"):
        analyze(sig.with_samples(sig.samples[:100], periodic=False, period_samples=None))


def test_gear_shaft_average(pitted_run):
    sig = signal_from_run(pitted_run, "dte")
    res = analyze(sig, shaft="gear")
    assert res.average.mesh_order == 48 and res.average.exact
    assert res.average.samples_per_rev == round(sig.fs / sig.shaft_frequency("gear"))
    # the pinion's pit is not synchronous with the gear: averaged over 7 gear revolutions it
    # is spread over 7 pinion phases, so the gear-shaft residual is less peaked
    assert res.indicators["na4"] < analyze(sig).indicators["na4"]
