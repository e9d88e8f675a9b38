"""Every result a command writes with ``--out`` recomputes bit for bit from it alone
(issue 17, item 4): ``geardyn.recompute(path)`` on a run file (``simulate``), a frequency
response's folder, a sweep store (``sweep``), a local sensitivity study's folder
(``sensitivity``: its ``sensitivity.nc`` and its ``sweep`` store) and an FE cross-check's
folder (``fe``).

"Bit for bit" is legitimate here: the recomputation runs the same code path on the same
inputs, in the same process, on the same CPU and BLAS (the inputs come back exactly: floats
are stored by their round-trip repr in JSON, or as float64 in NetCDF). What is left out of
each comparison is a measured time (``wall_time_s``) and nothing else.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
import xarray as xr

import geardyn
from conftest import cli_json
from geardyn.cli.main import main


def _same_dataset(ours, stored, *, skip=("wall_time_s",)):
    """Every variable and coordinate equal, values bit for bit (NaN where NaN), and the
    same dimensions; ``skip``: measured times."""
    ours, stored = ours.drop_vars([v for v in skip if v in ours]), stored.drop_vars([v for v in skip if v in stored])
    assert dict(ours.sizes) == dict(stored.sizes)
    assert sorted(ours.variables) == sorted(stored.variables)
    for name in stored.variables:
        a, b = ours[name], stored[name]
        assert a.dims == b.dims, name
        x, y = np.asarray(a.values), np.asarray(b.values)
        if x.dtype.kind == "f" or y.dtype.kind == "f":
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), name
        else:
            assert x.astype(str).tolist() == y.astype(str).tolist(), name


def _run_file(capsys, tmp_path):
    path = tmp_path / "run.nc"
    cli_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "3000", "--duration", "5 ms",
                      "--backlash", "5um", "--out", str(path), "--json"])
    again = geardyn.recompute(path)
    from geardyn.dynamics.results import load_dataset

    ds = load_dataset(path)
    assert np.array_equal(again.time, ds["time"].values)
    assert np.array_equal(again.displacement[:, 0], ds[geardyn.dynamics.DOF_NAMES[0]].values)
    assert np.array_equal(again.mesh_force, ds["mesh_force"].values)


def _frequency_response(capsys, tmp_path):
    from geardyn.dynamics.nonlinear.frequency_response import save_frequency_response

    out = tmp_path / "fr"
    cli_json(capsys, ["frequency-response", "--preset", "classic-19-48", "--rpm-range", "3000:3050:50",
                      "--backlash", "50um", "--torque", "5 N m", "--out", str(out), "--json"])
    save_frequency_response(geardyn.recompute(out), tmp_path / "fr-again")
    for name in ("up.csv", "down.csv"):
        assert (tmp_path / "fr-again" / name).read_bytes() == (out / name).read_bytes(), name


SWEEP_SPEC = (
    '[sweep]\nkind = "gear"\npreset = "classic-19-48"\nflush_every = 1\n'  # one shard per task: the
    '[fixed]\ninput_torque = "20 N m"\noutput_samples_per_mesh = 10\n'         # store's assembly is exercised
    '[grid]\nspeed = ["2000 rpm", "3000 rpm"]\nseverity = ["healthy", "25%"]\n'
    '[store]\nrecords = true\n'                                          # and the whole records
)


def _sweep_store(capsys, tmp_path):
    from geardyn.sweeps import load_results

    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP_SPEC)
    out = tmp_path / "sweep"
    assert main(["sweep", str(spec), "--executor", "serial", "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    again = geardyn.recompute(out)
    stored = load_results(out)
    assert (stored["error"] == "").all() and stored.sizes["speed"] == 2 and stored.sizes["severity"] == 2
    assert any(v.startswith("record_") for v in stored.data_vars) and stored.sizes["time"] > 0
    _same_dataset(again, stored)
    assert again.attrs.keys() == stored.attrs.keys()


def _sensitivity(capsys, tmp_path):
    from geardyn.sweeps import load_results

    out = tmp_path / "sens"
    cli_json(capsys, ["sensitivity", "--preset", "classic-19-48", "--rpm-range", "3000:3000:500", "--extra-rpm", "",
                      "--severity", "25%", "--executor", "serial", "--out", str(out), "--json"])
    res = geardyn.recompute(out)
    for name, ours in res.file_datasets().items():
        with xr.open_dataset(out / name, engine="h5netcdf") as stored:
            _same_dataset(ours, stored.load())
            if name == "sensitivity.nc":
                assert json.loads(stored.attrs["inputs_json"]) == res.inputs
    # the study's own sweep store recomputes too
    _same_dataset(geardyn.recompute(out / "sweep"), load_results(out / "sweep"))


def _fe(capsys, tmp_path):
    pytest.importorskip("skfem")
    pytest.importorskip("gmsh")
    from geardyn.validation.fe.study import write_csv

    out = tmp_path / "fe"
    # a coarse mesh (2 elements per module, one plane): the recompute is the point here, not the FE
    cli_json(capsys, ["fe", "--preset", "classic-19-48", "--plane", "stress", "--elements-per-module", "2",
                      "--out", str(out), "--json"])
    res = geardyn.recompute(out)
    for stem, rows in res.tables().items():
        path = write_csv(rows, tmp_path / f"{stem}-again.csv")
        with open(path) as fa, open(out / f"{stem}.csv") as fb:
            ours, stored = list(csv.DictReader(fa)), list(csv.DictReader(fb))
        assert len(ours) == len(stored) > 0, stem
        for a, b in zip(ours, stored):  # every column as written (%.6g), but the measured times
            assert {k: v for k, v in a.items() if "wall_time" not in k} == \
                   {k: v for k, v in b.items() if "wall_time" not in k}, stem
    assert json.loads((out / "inputs.json").read_text()) == res.inputs


# every command that writes a result with --out, and how its recompute is checked
OUTS = {"simulate": _run_file, "frequency-response": _frequency_response, "sweep": _sweep_store,
        "sensitivity": _sensitivity, "fe": _fe}


@pytest.mark.parametrize("command", list(OUTS))
def test_every_out_recomputes_bit_for_bit(capsys, tmp_path, command):
    OUTS[command](capsys, tmp_path)


def test_a_store_without_its_spec_is_refused_in_one_line(tmp_path, capsys):
    """A store written before the manifest kept the spec (or with an edited spec) says so."""
    from geardyn.errors import ConfigError
    from geardyn.sweeps import parse_spec, run_sweep

    spec = parse_spec({"sweep": {"kind": "ishigami"}, "grid": {"x1": [0.0, 1.0]}, "fixed": {"x2": 0.5, "x3": 2.0}})
    assert (run_sweep(spec, out=tmp_path / "s", executor="serial").dataset["error"] == "").all()
    manifest = json.loads((tmp_path / "s" / "manifest.json").read_text())
    assert geardyn.recompute(tmp_path / "s")["y"].values.tolist() == xr.open_dataset(
        tmp_path / "s" / "results.nc", engine="h5netcdf")["y"].values.tolist()
    edited = {**manifest, "spec": {**manifest["spec"], "fixed": {"x2": 0.5, "x3": 2.5}}}
    (tmp_path / "s" / "manifest.json").write_text(json.dumps(edited))
    with pytest.raises(ConfigError, match="not the store's"):
        geardyn.recompute(tmp_path / "s")
    manifest.pop("spec")
    (tmp_path / "s" / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ConfigError, match="does not record its spec"):
        geardyn.recompute(tmp_path / "s")
