"""Sweep stores: whole records (size stated first, limit, resume) and the Zarr format
(same layout and resume semantics as the NetCDF shards, SIGKILL-safe)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from geardyn.errors import ConfigError
from geardyn.sweeps import load_results, parse_size, parse_spec, record_size, run_sweep

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))  # sweep_helpers for this process (workers get PYTHONPATH)

pytest.importorskip("zarr")  # the test extra installs it (geardyn[zarr])

# Container overhead per record variable per shard, measured: HDF5 object header, the
# "units" attribute and the time dimension's scale ≈ 1.5 kB (NetCDF); the array's zarr.json
# ≈ 0.6 kB (Zarr, records written uncompressed). The bound below is 2 kB.
OVERHEAD_PER_VARIABLE = 2048


def _wave_spec(fmt: str, records: bool, n_x: int = 12, n: int = 2000, flush_every: int = 4, **store):
    return parse_spec({"sweep": {"kind": "sweep_helpers:wave", "flush_every": flush_every}, "fixed": {"n": n},
                       "grid": {"x": [float(i) for i in range(n_x)]},
                       "store": {"format": fmt, "records": records, **store}})


def _shard_bytes(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file() and "shard" in str(p.relative_to(folder)))


@pytest.mark.parametrize("fmt", ["netcdf", "zarr"])
def test_stated_record_size_is_what_the_shards_hold(tmp_path, fmt):
    """The size stated before the run (tasks × channels × samples × 8 B) equals the bytes the
    records add to the shards, to within the container overhead per variable and shard."""
    spec = _wave_spec(fmt, True)
    size = record_size(spec)
    assert size["record_bytes"] == 12 * 2 * 2000 * 8 and size["record_samples"] == 2000
    with_records = run_sweep(spec, out=tmp_path / "rec", executor="serial")
    assert with_records.summary["record_bytes"] == size["record_bytes"]
    run_sweep(_wave_spec(fmt, False), out=tmp_path / "plain", executor="serial")
    added = _shard_bytes(tmp_path / "rec") - _shard_bytes(tmp_path / "plain")
    n_shards = 3  # 12 tasks, 4 per shard
    assert 0 <= added - size["record_bytes"] <= OVERHEAD_PER_VARIABLE * 2 * n_shards, (added, size)


@pytest.mark.parametrize("fmt", ["netcdf", "zarr"])
def test_records_read_back_labelled_and_padded(tmp_path, fmt):
    """Records come back over the swept dimensions + time, equal to what the evaluator
    returned; a shorter record is padded with NaN; the in-memory run gives the same."""
    spec = parse_spec({"sweep": {"kind": "sweep_helpers:wave", "flush_every": 3}, "fixed": {"n": 50},
                       "grid": {"x": [1.0, 2.0, 3.0], "short": [False, True]},
                       "store": {"format": fmt, "records": True}})
    ds = run_sweep(spec, out=tmp_path / "s", executor="serial").dataset
    assert ds["record_a"].dims == ("x", "short", "time") and ds.sizes["time"] == 50
    j = np.arange(50)
    for x in (1.0, 2.0, 3.0):
        np.testing.assert_array_equal(ds["record_a"].sel(x=x, short=0.0).values, x * np.sin(2 * np.pi * j / 50))
        short = ds["record_b"].sel(x=x, short=1.0).values
        np.testing.assert_array_equal(short[:47], j[:47])
        assert np.isnan(short[47:]).all()
    assert ds["record_a"].attrs["units"] == "m"
    memory = run_sweep(spec, executor="serial").dataset
    np.testing.assert_array_equal(memory["record_a"].values, ds["record_a"].values)


def test_record_longer_than_its_layout_is_that_tasks_error(tmp_path):
    """An evaluator whose record is longer than its record_layout announced: the task fails
    with a message naming the channel and the layout (the store's blocks are sized from the
    layout; it was a bare broadcast ValueError that ended the sweep), the others are stored."""
    spec = parse_spec({"sweep": {"kind": "sweep_helpers:wave"}, "fixed": {"n": 20},
                       "grid": {"x": [1.0, 2.0], "long": [False, True]}, "store": {"records": True}})
    res = run_sweep(spec, out=tmp_path / "s", executor="serial")
    assert res.summary["n_failed"] == 2 and res.summary["n_computed"] == 4
    errors = [e for e in res.dataset["error"].values.ravel() if e]
    assert len(errors) == 2 and all("not 1-D with at most the 20 samples" in e for e in errors), errors
    np.testing.assert_array_equal(res.dataset["record_b"].sel(x=1.0, long=0.0).values, np.arange(20.0))


def test_zarr_store_equals_netcdf_store(tmp_path):
    spec_nc, spec_z = _wave_spec("netcdf", True, n_x=5, n=20), _wave_spec("zarr", True, n_x=5, n=20)
    a = run_sweep(spec_nc, out=tmp_path / "nc", executor="serial").dataset
    b = run_sweep(spec_z, out=tmp_path / "z", executor="serial").dataset
    for v in ("y", "record_a", "record_b"):
        np.testing.assert_array_equal(a[v].values, b[v].values)
    assert (tmp_path / "z" / "results.zarr").is_dir() and (tmp_path / "z" / "shards.zarr" / "zarr.json").is_file()
    with pytest.raises(ConfigError, match="store_format='zarr'"):  # resumed with another format: refused
        run_sweep(spec_nc, out=tmp_path / "z", executor="serial", resume=True)


def test_size_limit_refuses_before_any_work(tmp_path):
    """Above the limit: a ConfigError stating the size and how to confirm; nothing written.
    A larger limit (the spec's max_size or the argument) lets it run."""
    spec = _wave_spec("netcdf", True, max_size="100 kB")  # 384 kB of records
    with pytest.raises(ConfigError, match=r"384 kB .*--max-store-size 384kB"):
        run_sweep(spec, out=tmp_path / "s", executor="serial")
    assert not (tmp_path / "s").exists()
    assert run_sweep(spec, out=tmp_path / "s", executor="serial", max_store_bytes=parse_size("1MB")).summary[
        "n_computed"] == 12
    assert parse_size("2 GiB") == 2 * 2**30 and parse_size("10GB") == 1e10
    with pytest.raises(ConfigError, match="max_size"):
        parse_size("ten GB")


def test_cli_states_the_size_and_refuses_with_one_line(tmp_path, capsys):
    from geardyn.cli.main import main

    spec = tmp_path / "wave.toml"
    spec.write_text('[sweep]\nkind = "sweep_helpers:wave"\n[fixed]\nn = 100\n[grid]\nx = [1.0, 2.0, 3.0]\n')
    assert main(["sweep", str(spec), "--executor", "serial", "--records", "--max-store-size", "1kB",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "4.8 kB" in err[0] and "--max-store-size" in err[0]
    assert not (tmp_path / "o").exists()
    assert main(["sweep", str(spec), "--executor", "serial", "--records", "--store-format", "zarr",
                 "--out", str(tmp_path / "o"), "--json"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["record_bytes"] == 3 * 2 * 100 * 8 and out["record_samples"] == 100
    assert out["record_channels"] == ["a", "b"] and out["store_format"] == "zarr"
    assert "whole records: 3 tasks x 2 channels x 100 samples x 8 B = 4.8 kB" in cap.err


def test_gear_records_are_the_steady_state_tiled(tmp_path):
    """A gear case's record is the steady state over one revolution of the damaged pinion
    (healthy: the mesh period tiled), the same numbers as simulate; without a fixed output
    grid the records are refused with the parameter named."""
    import math

    from geardyn.dynamics import simulate
    from geardyn.sweeps.gear import case_model

    spec = parse_spec({"sweep": {"kind": "gear", "preset": "classic-19-48"}, "fixed": {"output_samples_per_mesh": 40},
                       "grid": {"speed": ["3000 rpm"], "severity": ["healthy", "50%"]}, "store": {"records": True}})
    size = record_size(spec)
    assert size["record_samples"] == 19 * 40 and len(size["record_channels"]) == 21
    ds = run_sweep(spec, executor="serial").dataset
    assert (ds["error"] == "").all()
    for i, (_, task) in enumerate(spec.tasks()):
        model, _, _ = case_model(task.params)
        w = 3000 * math.pi / 30
        ref = simulate(model, speed=w, duration=2 * math.pi / w, solver="steady", samples_per_mesh=40, summaries=False)
        got = ds["record_dte"].isel(speed=0, severity=i).values
        # the same model, solver and grid (the evaluator's own simulate call, one steady period,
        # tiled): the record is this run's first revolution, bit for bit, in this process
        np.testing.assert_array_equal(got, ref.dte[:760])
    # pits on the 48-tooth gear: the record is one revolution of the gear, 48 meshes
    gear = parse_spec({"sweep": {"kind": "gear", "preset": "classic-19-48"},
                       "fixed": {"output_samples_per_mesh": 40, "damaged_gear": "gear"},
                       "grid": {"speed": ["3000 rpm"], "severity": ["50%"]}, "store": {"records": True}})
    assert record_size(gear)["record_samples"] == 48 * 40
    ds = run_sweep(gear, executor="serial").dataset
    assert (ds["error"] == "").all()
    (_, task), = gear.tasks()
    model, _, _ = case_model(task.params)
    w = 3000 * math.pi / 30
    ref = simulate(model, speed=w, duration=48 / 19 * 2 * math.pi / w, solver="steady", samples_per_mesh=40,
                   summaries=False)
    np.testing.assert_array_equal(ds["record_dte"].isel(speed=0, severity=0).values, ref.dte[:48 * 40])
    bad = parse_spec({"sweep": {"kind": "gear", "preset": "classic-19-48"}, "grid": {"speed": ["3000 rpm"]},
                      "store": {"records": True}})
    with pytest.raises(ConfigError, match="output_samples_per_mesh"):
        record_size(bad)


def _env():
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])}


def _shard_names(out: Path, fmt: str) -> list[Path]:
    return sorted((out / "shards.zarr").glob("shard-*")) if fmt == "zarr" else sorted(out.glob("shard-*.nc"))


@pytest.mark.parametrize("fmt", ["netcdf", "zarr"])
def test_sigkill_with_records_then_resume(tmp_path, fmt):
    """SIGKILL mid-sweep, records on: every shard present opens whole (all variables, one
    length), the resumed run computes none of the stored tasks, and every record is right."""
    import xarray as xr

    # 0.1 s per task: the kill comes after 2 shards (8 tasks), and the 32 tasks left give the
    # polling loop ~3 s to see them before the run could end (0.6 s with 20 ms was tight on a
    # loaded 2-core machine)
    n, log = 40, tmp_path / "run.log"
    spec = tmp_path / "wave.toml"
    spec.write_text(f'[sweep]\nkind = "sweep_helpers:wave"\nflush_every = 4\n[store]\nformat = "{fmt}"\n'
                    f'records = true\n[fixed]\nn = 500\nsleep = 0.1\nlog = "{log}"\n'
                    f'[grid]\nx = [{", ".join(str(float(i)) for i in range(n))}]\n')
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "geardyn.cli.main", "sweep", str(spec), "--executor", "serial", "--out", str(out),
           "--json"]
    proc = subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while len(_shard_names(out, fmt)) < 2 and time.monotonic() < deadline:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    shards = _shard_names(out, fmt)
    assert 2 <= len(shards) < n // 4  # killed mid-way
    stored = set()
    for s in shards:
        ds = xr.open_zarr(s, consolidated=False) if fmt == "zarr" else xr.open_dataset(s, engine="h5netcdf")
        with ds:
            assert {"rec_a", "rec_b", "r_y", "row_index"} <= set(ds.variables)
            assert ds["rec_a"].shape == (ds.sizes["result"], 500)
            stored.update(float(x) for x in ds["r_y"].values)
    log.rename(tmp_path / "run1.log")
    res = subprocess.run([*cmd, "--resume"], env=_env(), capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert not ({float(x) for x in log.read_text().split()} & stored)
    assert summary["n_resumed"] == len(stored) and summary["n_computed"] == n - len(stored)
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # temporaries removed
    ds = load_results(out)
    j = np.arange(500)
    np.testing.assert_array_equal(ds["record_a"].values, np.arange(n)[:, None] * np.sin(2 * np.pi * j / 500))
    print(f"{fmt}: {n} tasks, {len(stored)} stored before SIGKILL, {summary['n_computed']} computed after")
