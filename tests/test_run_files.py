"""Result files describe themselves; open_run reads them; recompute reproduces them bit for bit."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import geardyn
from geardyn.dynamics import simulate
from geardyn.dynamics.build import model_from_config
from geardyn.presets import load_preset
from geardyn.provenance import git_commit
from geardyn.stiffness.faults.registry import FaultSet, severity_source
from geardyn.stiffness.mesh import stiffness_from_config

CHANNELS = ("time", "displacement", "velocity", "acceleration", "dte", "mesh_force", "mesh_stiffness")


@pytest.fixture(scope="module")
def pitted():
    """(config, faults, table, model) for classic-19-48 with a 20 % severity layout."""
    cfg = load_preset("classic-19-48")
    faults = FaultSet.combine([severity_source(cfg.pair, "20%", tooth=2)], cfg.pair)
    table = stiffness_from_config(cfg, faults=faults, samples_per_mesh=40)
    return cfg, faults, table, model_from_config(cfg, stiffness=table)


@pytest.mark.parametrize("solver", ["steady", "march"])
def test_recompute_is_bit_for_bit(pitted, tmp_path, solver):
    _, _, _, model = pitted
    res = simulate(model, speed=2 * math.pi * 25, duration=0.02, solver=solver)
    path = res.save(tmp_path / "run.nc")
    again = geardyn.recompute(path)
    for name in CHANNELS:  # every channel, every bit: same inputs, same arithmetic
        assert np.array_equal(getattr(again, name), getattr(res, name)), name
    assert again.solver == res.solver and again.fingerprint == res.fingerprint
    assert again.model == model  # the model rebuilt from the file has the same content


def test_open_run_has_what_signal_analysis_needs(pitted, tmp_path):
    cfg, faults, _, model = pitted
    speed = 2 * math.pi * 25  # 1500 rpm
    res = simulate(model, speed=speed, duration=0.02, solver="steady")
    run = geardyn.open_run(res.save(tmp_path / "run.nc"))
    assert (run.n_teeth_pinion, run.n_teeth_gear) == (19, 48)
    assert run.fs == res.fs and run.pinion_speed == speed
    assert run.pinion_shaft_frequency == pytest.approx(25.0, rel=1e-15)
    assert run.gear_shaft_frequency == pytest.approx(25.0 * 19 / 48, rel=1e-15)
    assert run.gear_speed == pytest.approx(speed * 19 / 48, rel=1e-15)
    assert run.mesh_frequency == pytest.approx(25.0 * 19, rel=1e-15)
    assert run.samples_per_mesh == res.sampling.samples_per_mesh
    assert np.array_equal(run["dte"], res.dte) and run.channels["dte"].units == "m"
    assert np.array_equal(run["theta1_ddot"], res.acceleration[:, 2]) and run.channels["theta1_ddot"].units == "rad/s^2"
    assert np.array_equal(run["mesh_force"], res.mesh_force) and run.channels["mesh_force"].units == "N"
    assert np.array_equal(run.time, res.time)
    with pytest.raises(ValueError):
        run["dte"][0] = 0.0  # read-only
    assert run.faults == tuple(faults) and run.fault_sources[0]["params"]["severity"] == 0.2
    assert run.config_toml == cfg.text and "[dynamics]" in run.config_toml
    assert run.pair["gear"]["n_teeth"] == 48 and run.pair["pinion"]["module_m"] == pytest.approx(3.2e-3)
    assert "p^T q" in run.conventions["dte"] and "k(t)*delta + c(t)*delta_dot" in run.conventions["mesh_force"]
    assert run.software["geardyn_version"] == geardyn.__version__


def test_run_file_attributes_are_structured(pitted, tmp_path):
    import xarray as xr

    _, faults, table, model = pitted
    res = simulate(model, speed=2 * math.pi * 25, duration=0.01, solver="steady")
    with xr.open_dataset(res.save(tmp_path / "run.nc"), engine="h5netcdf") as ds:
        a = dict(ds.attrs)
    assert a["samples_per_pinion_rev"] == res.sampling.samples_per_mesh * 19
    assert a["samples_per_gear_rev"] == res.sampling.samples_per_mesh * 48
    rec = json.loads(a["faults_json"])
    assert len(rec["faults"]) == len(faults) == a["n_faults"]
    assert rec["sources"][0]["kind"] == "severity" and rec["sources"][0]["params"]["n_rows"] == 3
    assert set(rec["faults"][0]) == {"kind", "gear", "tooth", "height_m", "z_m", "radius_m", "depth_m"}
    assert json.loads(a["options_json"])["solver"] == "steady"
    assert json.loads(a["mesh_vector_json"])[2] == model.pinion_base_radius
    assert json.loads(a["dynamics_parameters_units_json"])["pinion_inertia"] == "kg*m**2"
    assert json.loads(a["provenance_json"])["stiffness_fingerprint"] == table.fingerprint
    commit = git_commit()
    if commit is None:  # an installed wheel: no commit to report
        assert "git_commit" not in a
    else:
        assert a["git_commit"] == commit and len(commit) == 40


def test_stiffness_file_describes_itself(pitted, tmp_path):
    import xarray as xr

    from geardyn.stiffness.summary import write_table

    cfg, faults, table, _ = pitted
    healthy = stiffness_from_config(cfg, faults=(), samples_per_mesh=40)
    path = write_table(tmp_path / "k.nc", table, healthy, source="classic-19-48", config_toml=cfg.text)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert np.array_equal(ds["k"].values, table.k)
        a = dict(ds.attrs)
    assert (a["n_teeth_pinion"], a["n_teeth_gear"]) == (19, 48)
    assert (a["samples_per_pinion_rev"], a["samples_per_gear_rev"]) == (40 * 19, 40 * 48)
    assert json.loads(a["pair_json"])["gear"]["face_width_m"] == pytest.approx(16e-3)
    rec = json.loads(a["faults_json"])
    assert rec["faults"] == [p.to_dict() for p in faults]  # JSON floats round-trip exactly
    assert rec["sources"][0]["where"] == "severity '20%'"
    assert json.loads(a["options_json"]) == table.options and a["fingerprint"] == table.fingerprint
    assert a["config_toml"] == cfg.text and a["summary_k_mean_N_per_m"] == table.mean


def test_git_commit_is_not_read_at_import():
    import subprocess
    import sys

    code = "import geardyn, geardyn.provenance as p; print(p.git_commit.cache_info().currsize)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "0"


def _hdf5_tree(path):
    """Every object's shape, dtype, fill value and attributes (object references, which
    point at file offsets, and the library-version stamp _NCProperties left out)."""
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            attrs = {}
            for key, value in obj.attrs.items():
                if key in ("DIMENSION_LIST", "REFERENCE_LIST", "_NCProperties"):
                    attrs[key] = "present"
                    continue
                value = np.asarray(value)
                # numbers compared by their bytes (a NaN fill value equals itself)
                stored = obj.attrs.get_id(key)  # the HDF5 type and shape as written (vlen str, f8, ...)
                attrs[key] = (str(stored.dtype), stored.shape,
                              value.tolist() if value.dtype.kind in "OU" else value.tobytes())
            item = {"attrs": attrs}
            if isinstance(obj, h5py.Dataset):
                item.update(shape=obj.shape, dtype=obj.dtype.str, chunks=obj.chunks, compression=obj.compression,
                            fill=np.asarray(obj.fillvalue).tobytes(), data=obj[()].tobytes())
            out[name] = item
        visit("/", f)
        f.visititems(visit)
    return out


def _run_of_kind(model, kind):
    if kind == "backlash":  # NonlinearResult: int8 channels, a 'switch' dimension without coordinate
        from geardyn.dynamics.nonlinear import ContactModel
        from geardyn.dynamics.contact_runs import simulate_backlash

        return simulate_backlash(ContactModel(model, 2e-6), speed=2 * math.pi * 25, duration=0.02)
    return simulate(model, speed=2 * math.pi * 25, duration=0.02, solver=kind)


@pytest.mark.parametrize("kind", ["steady", "march", "backlash"])
def test_netcdf_written_without_xarray_is_xarrays_file(pitted, tmp_path, kind):
    # the reference: the same dataset written by xarray's own NetCDF writer (engine h5netcdf)
    import xarray as xr

    _, _, _, model = pitted
    res = _run_of_kind(model, kind)
    ours = res.save(tmp_path / "ours.nc")
    ref = tmp_path / "xarray.nc"
    res.to_dataset().to_netcdf(ref, engine="h5netcdf")
    a, b = _hdf5_tree(ours), _hdf5_tree(ref)
    assert a.keys() == b.keys()
    for name in a:  # same objects, attributes (types included), fill values and bytes of data
        assert a[name] == b[name], name
    xr.testing.assert_identical(xr.load_dataset(ours, engine="h5netcdf"), res.to_dataset())


def test_write_netcdf_refuses_inconsistent_dimensions(tmp_path):
    from geardyn.io import write_netcdf

    with pytest.raises(ValueError, match="dimension 'time' has lengths 3 and 4"):
        write_netcdf(tmp_path / "x.nc", {"a": ("time", np.zeros(3), {}), "b": ("time", np.zeros(4), {})}, {})
    with pytest.raises(ValueError, match="dimensions"):
        write_netcdf(tmp_path / "x.nc", {"a": (("time", "slot"), np.zeros(3), {})}, {})
