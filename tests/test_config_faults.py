"""Faults in configuration files: parsed by the library, honoured by the library and the CLI alike."""

from __future__ import annotations

import json

import numpy as np
import pytest

from geardyn.dynamics.build import model_from_config
from geardyn.errors import ConfigError, PitGeometryError
from geardyn.presets import load_config, load_preset
from geardyn.stiffness.faults.pits import Pit, pit_row
from geardyn.stiffness.faults.registry import FAULT_KINDS, FaultSet
from geardyn.stiffness.faults.severity import severity_layout
from geardyn.stiffness.mesh import stiffness_from_config

from conftest import cli_json

PITS = """
[[pits]]
tooth = 0
phase = 0.5
row = 3
radius = "0.8 mm"
depth = "0.3 mm"

[[pits]]
tooth = 2
height = "4.5 mm"
z = "4 mm"
radius = "0.6 mm"
depth = "0.2 mm"
"""


@pytest.fixture
def pitted(tmp_path):
    path = tmp_path / "pitted.toml"
    path.write_text(load_preset("classic-19-48").text + PITS, encoding="utf-8")
    return path


def test_config_faults_are_parsed_by_the_library(pitted, classic_pair):
    cfg = load_config(pitted)
    assert isinstance(cfg.faults, FaultSet) and len(cfg.faults) == 4
    row = pit_row(classic_pair, height=Pit.at_phase(classic_pair, 0.5, radius=8e-4, depth=3e-4).height,
                  n_pits=3, radius=8e-4, depth=3e-4)
    assert cfg.faults[:3] == row
    # pint's mm -> m conversion may differ from the literal by an ulp
    p = cfg.faults[3]
    assert (p.gear, p.tooth) == ("pinion", 2)
    assert (p.height, p.z, p.radius, p.depth) == pytest.approx((4.5e-3, 4e-3, 6e-4, 2e-4), rel=1e-15)
    # how each fault was made, in SI with units in the keys
    first, second = cfg.faults.sources
    assert (first.kind, first.where) == ("pit", f"{pitted} [[pits]] #1")
    assert first.params["row"] == 3 and first.params["radius_m"] == pytest.approx(8e-4)
    assert second.params["height_m"] == pytest.approx(4.5e-3) and len(second.faults) == 1
    assert load_preset("classic-19-48").faults == ()


def test_model_from_config_honours_the_pits(pitted):
    cfg = load_config(pitted)
    pitted_model = model_from_config(cfg)
    healthy_model = model_from_config(cfg, faults=())
    assert pitted_model.n_mesh_cycles == 19 and healthy_model.n_mesh_cycles == 1  # a revolution when pitted
    assert pitted_model.mean_stiffness < healthy_model.mean_stiffness


def test_library_and_cli_agree_bit_for_bit(pitted, tmp_path, capsys):
    """``geardyn stiffness/modes --config`` and the Python API on the same file give the same numbers."""
    import xarray as xr

    cfg = load_config(pitted)
    table = stiffness_from_config(cfg)
    out = tmp_path / "k.nc"
    summary = cli_json(capsys, ["stiffness", "--config", str(pitted), "--out", str(out), "--json"])
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert np.array_equal(ds["k"].values, table.k) and np.array_equal(ds["angle"].values, table.angle)
    assert summary["n_faults"] == 4
    modes = cli_json(capsys, ["modes", "--config", str(pitted), "--json"])
    model = model_from_config(cfg)
    assert modes["n_faults"] == 4
    assert np.array_equal(modes["natural_frequencies_Hz"], model.modal.natural_frequencies)
    assert np.array_equal(modes["damping_ratios"], model.modal.damping_ratios)


def test_generic_fault_tables(tmp_path, classic_pair):
    text = load_preset("classic-19-48").text
    path = tmp_path / "generic.toml"
    path.write_text(text + '\n[[faults]]\nkind = "severity"\nseverity = "25%"\ntooth = 3\n'
                    '\n[[faults]]\nkind = "pit"\ngear = "gear"\ntooth = 5\nphase = 0.4\nradius = "0.5 mm"\n'
                    'depth = "0.1 mm"\n', encoding="utf-8")
    cfg = load_config(path)
    assert cfg.faults[:-1] == severity_layout(classic_pair, 0.25, tooth=3)
    assert cfg.faults[-1] == Pit.at_phase(classic_pair, 0.4, gear="gear", tooth=5, radius=5e-4, depth=1e-4)
    sev = cfg.faults.sources[0]
    assert sev.params == {"severity": 0.25, "gear": "pinion", "tooth": 3, "n_rows": 3, "fill": 0.9, "depth_ratio": 0.5}
    assert json.loads(json.dumps(cfg.faults.to_dict()))["faults"][0]["kind"] == "pit"
    assert set(FAULT_KINDS) >= {"pit", "severity"}


@pytest.mark.parametrize(
    "extra, error, match",
    [
        ('[[faults]]\nseverity = 0.1\n', ConfigError, "needs kind"),
        ('[[faults]]\nkind = "dent"\n', ConfigError, "unknown fault kind 'dent'"),
        ('[[faults]]\nkind = "crack"\n', ConfigError, r"\[\[faults\]\] #1: missing the required key 'depth'"),
        ('[[faults]]\nkind = "severity"\nseverity = 0.9\n', PitGeometryError, r"\[\[faults\]\] #1: severity=0.9 exceeds"),
        ('[[pits]]\nphase = 0.5\nradius = "0.5 mm"\n', ConfigError, r"\[\[pits\]\] #1: missing the required key 'depth'"),
        ('[[pits]]\nphase = 0.5\nradius = "1 mm"\ndepth = "0.1 mm"\n[[pits]]\nphase = 0.5\nradius = "1 mm"\n'
         'depth = "0.1 mm"\n', PitGeometryError, "pits overlap on pinion tooth 0"),
    ],
)
def test_bad_fault_tables_fail_when_the_file_is_read(tmp_path, extra, error, match):
    path = tmp_path / "bad.toml"
    path.write_text(load_preset("classic-19-48").text + "\n" + extra, encoding="utf-8")
    with pytest.raises(error, match=match):
        load_config(path)


def test_fault_set_is_an_immutable_picklable_tuple(pitted):
    import copy
    import pickle

    faults = load_config(pitted).faults
    for back in (pickle.loads(pickle.dumps(faults)), copy.deepcopy(faults)):  # Dask ships it to workers
        assert isinstance(back, FaultSet) and back == faults and back.sources == faults.sources
        assert back.to_dict() == faults.to_dict()
    with pytest.raises(AttributeError):
        faults.extra = 1
    assert faults == tuple(faults) and faults[1:] == tuple(faults)[1:]
