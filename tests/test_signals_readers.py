"""Readers (CSV, WAV, NetCDF, HDF5), the transfer path and the noise model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import ConfigError, SignalError
from geardyn.signals import read_signal
from geardyn.signals.transfer import SensorModel, StructuralMode, accelerance, add_noise, housing_acceleration
from geardyn.signals import Signal

FS = 2000.0


def _tone(n=4000):
    return np.sin(2 * math.pi * 50 * np.arange(n) / FS)


def test_csv_by_name_index_and_time_column(tmp_path):
    x = _tone()
    t = np.arange(x.size) / FS
    p = tmp_path / "m.csv"
    np.savetxt(p, np.column_stack([t, x, 2 * x]), delimiter=",", header="time,acc,force", comments="")
    a = read_signal(p, channel="force", rpm=600, teeth=(19, 48))
    assert a.fs == pytest.approx(FS, rel=1e-9) and a.channel == "force"  # fs from the time column
    np.testing.assert_allclose(a.samples, 2 * x, atol=1e-12)
    assert a.shaft_frequency("pinion") == pytest.approx(10.0)
    b = read_signal(p, channel=1, fs=FS)
    np.testing.assert_allclose(b.samples, x, atol=1e-12)
    q = tmp_path / "plain.csv"
    np.savetxt(q, x[:, None], delimiter=",")
    with pytest.raises(SignalError, match="--fs"):
        read_signal(q)
    with pytest.raises(SignalError, match="does not exist"):
        read_signal(p, channel="nope")
    with pytest.raises(SignalError, match="rpm"):
        read_signal(p, rpm=0.0)
    with pytest.raises(SignalError, match="gear shaft needs the teeth"):
        read_signal(p, rpm=100.0, shaft="gear")
    bad = tmp_path / "nan.csv"
    np.savetxt(bad, np.r_[x[:10], np.nan][:, None], delimiter=",")
    with pytest.raises(SignalError, match="NaN"):
        read_signal(bad, fs=FS)


def test_gear_rpm_gives_pinion_speed(tmp_path):
    p = tmp_path / "m.csv"
    np.savetxt(p, _tone()[:, None], delimiter=",")
    s = read_signal(p, fs=FS, rpm=100.0, shaft="gear", teeth=(19, 48))
    assert s.shaft_frequency("gear") == pytest.approx(100 / 60)
    assert s.shaft_frequency("pinion") == pytest.approx(100 / 60 * 48 / 19)


def test_wav_pcm_scaled_to_full_scale(tmp_path):
    from scipy.io import wavfile

    x = _tone()
    p = tmp_path / "m.wav"
    pcm = np.round(0.5 * x * 32768).astype(np.int16)  # full scale = 2^15 (the reader's scale)
    wavfile.write(p, int(FS), np.column_stack([pcm, np.zeros(x.size, np.int16)]))
    s = read_signal(p, channel=0)
    assert s.fs == FS and s.unit == "full scale"
    np.testing.assert_allclose(s.samples, 0.5 * x, rtol=0, atol=0.5 / 32768 + 1e-15)  # rounding to 16 bits
    with pytest.raises(SignalError, match="does not exist"):
        read_signal(p, channel=5)


def test_netcdf_and_hdf5_variables(tmp_path):
    import h5py
    import xarray as xr

    x = _tone()
    nc = tmp_path / "m.nc"
    xr.Dataset({"acc": ("time", x, {"units": "m/s^2"})}, coords={"time": np.arange(x.size) / FS}).to_netcdf(
        nc, engine="h5netcdf")
    s = read_signal(nc, channel="acc")
    assert s.unit == "m/s^2" and s.fs == pytest.approx(FS, rel=1e-9)
    h5 = tmp_path / "m.h5"
    with h5py.File(h5, "w") as f:
        d = f.create_dataset("rig/acc", data=x)
        d.attrs["fs_Hz"] = FS
        d.attrs["units"] = "g"
    s = read_signal(h5, channel="rig/acc")
    assert s.fs == FS and s.unit == "g" and s.channel == "rig/acc"
    with pytest.raises(SignalError, match="does not exist"):
        read_signal(h5, channel="nope")
    with pytest.raises(ConfigError, match="does not exist"):
        read_signal(tmp_path / "missing.csv")
    with pytest.raises(SignalError, match="unknown signal file type"):
        (tmp_path / "x.xyz").write_text("1")
        read_signal(tmp_path / "x.xyz")


def test_tachometer_channel_gives_mean_speed(tmp_path):
    t = np.arange(int(4 * FS)) / FS
    r = 5.0 * t  # 5 rev/s
    p = tmp_path / "m.csv"
    np.savetxt(p, np.column_stack([np.sin(2 * math.pi * 19 * r), np.sin(2 * math.pi * r)]), delimiter=",",
               header="acc,tach", comments="")
    s = read_signal(p, channel="acc", tach="tach", fs=FS, teeth=(19, 48))
    assert s.tach is not None and s.tach.size == 19  # the crossing at t = 0 has no sample before it
    assert s.shaft_frequency() == pytest.approx(5.0, rel=1e-4)


def test_accelerance_single_mode_limits():
    m = StructuralMode(1000.0, 0.02, 2.0)
    assert abs(accelerance([0.0], [m])[0]) == 0.0
    # at resonance: |H| = 1 / (2 ζ m); far above: 1 / m
    assert abs(accelerance([1000.0], [m])[0]) == pytest.approx(1 / (2 * 0.02 * 2.0), rel=1e-12)
    assert abs(accelerance([1e7], [m])[0]) == pytest.approx(1 / 2.0, rel=1e-4)


def test_housing_acceleration_of_a_harmonic_force():
    fs, n = 20000.0, 20000
    t = np.arange(n) / fs
    f = Signal(100.0 * np.cos(2 * math.pi * 1000 * t) + 500.0, fs, unit="N")
    mode = StructuralMode(1000.0, 0.05, 1.0)
    a = housing_acceleration(f, [mode])
    # the steady response of a periodic force: |H| × 100 N, static 500 N gives nothing
    assert np.max(np.abs(a.samples)) == pytest.approx(100.0 / (2 * 0.05 * 1.0), rel=1e-9)
    assert a.unit == "m/s^2"


def test_add_noise_snr_and_seed():
    s = Signal(3.0 * _tone(200_000), FS)
    a, b = add_noise(s, 20.0, seed=4), add_noise(s, 20.0, seed=4)
    np.testing.assert_array_equal(a.samples, b.samples)
    noise = a.samples - s.samples
    # σ² = var(x)/100; the sample variance of 2e5 draws scatters by sqrt(2/n) = 0.3 % (4σ 1.3 %)
    assert np.var(noise) == pytest.approx(np.var(s.samples) / 100, rel=0.013)


def test_sensor_table_parsing():
    s = SensorModel.from_mapping({"source": "both", "snr_db": 30, "modes": [
        {"frequency": "2 kHz", "damping_ratio": 0.02, "modal_mass": "3 kg"}]})
    assert s.modes[0].frequency == pytest.approx(2000.0) and s.source == "both"
    with pytest.raises(ConfigError, match="unknown key"):
        SensorModel.from_mapping({"sorce": "both"})
    with pytest.raises(ConfigError, match="needs a unit"):
        SensorModel.from_mapping({"modes": [{"frequency": 2000, "damping_ratio": 0.02, "modal_mass": "3 kg"}]})


def test_sensor_table_of_a_config_drives_the_housing_channel(tmp_path):
    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config
    from geardyn.presets import load_config, load_preset
    from geardyn.signals import signal_from_run

    text = load_preset("classic-19-48").text + (
        '\n[sensor]\nsource = "gear_bearing"\n[[sensor.modes]]\nfrequency = "3 kHz"\n'
        'damping_ratio = 0.05\nmodal_mass = "1 kg"\n')
    p = tmp_path / "c.toml"
    p.write_text(text, encoding="utf-8")
    cfg = load_config(p)
    run = simulate(model_from_config(cfg), speed=3000 * math.pi / 30, duration=0.05)
    acc = signal_from_run(run, "housing_acc")
    # the same path computed by hand: gear bearing force through one mode
    from geardyn.signals.readers import run_bearings

    (_, _), (k2, c2) = run_bearings(run)
    force = signal_from_run(run, "y2").with_samples(
        k2 * signal_from_run(run, "y2").samples + c2 * signal_from_run(run, "y2_dot").samples, unit="N")
    n = acc.n_samples
    want = housing_acceleration(force.with_samples(force.samples[:n]), [StructuralMode(3000.0, 0.05, 1.0)])
    # the same operations on the same samples (equal to the bit in practice); the bound allows
    # an FFT round trip of another plan or alignment: ~log2(n) u of the largest sample (4e-15)
    np.testing.assert_allclose(acc.samples, want.samples, rtol=1e-12, atol=1e-12 * np.max(np.abs(want.samples)))
    path = tmp_path / "r.nc"
    run.save(path)
    np.testing.assert_allclose(signal_from_run(path, "housing_acc").samples, acc.samples, rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(acc.samples)))
