"""A channel of a run file read alone (h5netcdf) is what geardyn.open_run gives, and the
analysis of a run file is unchanged by it (issue 17, item 12: analyze reads one channel)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from geardyn import open_run
from geardyn.signals import analyze_ensemble, analyze_files, read_signal, signal_from_run
from geardyn.signals.readers import _steady_period
from geardyn.signals.signal import Signal


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    from geardyn.cli.main import main

    path = tmp_path_factory.mktemp("run") / "run.nc"
    assert main(["simulate", "--preset", "classic-19-48", "--severity", "0.5", "--rpm", "3000", "--duration", "0.1",
                 "--out", str(path), "--json"]) == 0
    return path


def _through_open_run(path, channel):
    """The reader before issue 17: the whole run through open_run (xarray), then the channel."""
    run = open_run(path)
    ch = run.channels[channel]
    x = np.array(ch.values, dtype=float)
    per = _steady_period(x, run.samples_per_mesh, (run.n_teeth_pinion, run.n_teeth_gear)) \
        if run.solver == "steady" else None
    return Signal(samples=x, fs=run.fs, unit=ch.units, channel=channel, speed=run.pinion_speed,
                  n_teeth=(run.n_teeth_pinion, run.n_teeth_gear), periodic=per is not None, period_samples=per,
                  source=str(path))


def test_every_channel_is_open_runs(run_file, capsys):
    channels = list(open_run(run_file).channels)
    assert len(channels) == 21
    for name in channels:
        new, old = signal_from_run(run_file, name), _through_open_run(run_file, name)
        np.testing.assert_array_equal(new.samples, old.samples)  # the stored values, not recomputed
        for field in ("fs", "unit", "channel", "speed", "n_teeth", "periodic", "period_samples", "source"):
            assert getattr(new, field) == getattr(old, field), (name, field)
    assert read_signal(run_file).period_samples == _through_open_run(run_file, "dte").period_samples


def test_the_analysis_of_a_run_file_is_unchanged(run_file):
    _, ens = analyze_files([run_file])
    ref = analyze_ensemble([_through_open_run(run_file, "dte")])
    # the same samples and fields through the same analysis: the same JSON, character for character
    assert json.dumps(ens.to_dict(), sort_keys=True) == json.dumps(ref.to_dict(), sort_keys=True)


def test_a_missing_channel_is_the_same_error(run_file):
    from geardyn.errors import SignalError

    with pytest.raises(SignalError, match=r"channel 'nope' does not exist; the run has dte, mesh_force"):
        signal_from_run(run_file, "nope")


def test_read_netcdf_reads_what_is_asked_and_words_bad_files(run_file, tmp_path):
    from geardyn.errors import ConfigError
    from geardyn.io import read_netcdf

    attrs, found = read_netcdf(run_file, ["dte", "no_such_variable"])
    assert set(found) == {"dte"} and attrs["format"] == "geardyn.dynamics/1"
    values, var_attrs = found["dte"]
    np.testing.assert_array_equal(values, open_run(run_file)["dte"])
    assert var_attrs["units"] == "m"
    (tmp_path / "empty.nc").write_bytes(b"")
    (tmp_path / "text.nc").write_text("not a netcdf file\n")
    with pytest.raises(ConfigError, match=r"result file '.*empty\.nc' is empty"):
        read_netcdf(tmp_path / "empty.nc")
    with pytest.raises(ConfigError, match=r"text\.nc' cannot be read as NetCDF"):
        read_netcdf(tmp_path / "text.nc")
    with pytest.raises(ConfigError):
        read_netcdf(tmp_path / "missing.nc")
