"""The new fault kinds at the boundary: [[faults]] tables, --fault strings, the cracked preset,
result records, and one-line errors naming key, value and limit."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from geardyn.cli.common import add_fault_arguments, faults_from_args
from geardyn.errors import ConfigError, PitGeometryError
from geardyn.presets import load_config, load_preset
from geardyn.stiffness.faults.chip import Chip
from geardyn.stiffness.faults.crack import RootCrack
from geardyn.stiffness.faults.registry import (
    FAULT_KINDS, fault_from_dict, fault_source, fault_spec_source, pit_spec_source,
)
from geardyn.stiffness.faults.spall import Spall
from geardyn.stiffness.faults.wear import Wear
from geardyn.stiffness.mesh import stiffness_from_config
from tests.conftest import cli_json

NEW_KINDS = ("crack", "spall", "chip", "missing", "wear")


def test_new_kinds_are_registered():
    assert set(NEW_KINDS) <= set(FAULT_KINDS)


@pytest.mark.parametrize("spec, cls, fields", [
    ("crack:tooth=2,depth=1mm,angle=30deg", RootCrack, dict(tooth=2, depth=1e-3, angle=math.radians(30), height=0.0)),
    ("crack:gear=gear,depth=0.8mm,depth_end=0mm,extent=10mm", RootCrack,
     dict(gear="gear", depth=0.8e-3, angle=math.pi / 4, depth_end=0.0, extent=10e-3)),
    ("spall:height=4mm,z=6mm,length=2mm,width=3mm,depth=0.2mm,shape=ellipse", Spall,
     dict(height=4e-3, z=6e-3, length=2e-3, width=3e-3, depth=0.2e-3, shape="ellipse")),
    ("chip:tooth=1,height=5mm,width=6mm,shape=corner", Chip, dict(tooth=1, height=5e-3, width=6e-3, shape="corner")),
    ("missing:tooth=3", Chip, dict(tooth=3, height=0.0, width=None, shape="flat")),
    ("wear:depth=20um,profile=linear", Wear, dict(tooth=0, depth=20e-6, profile="linear")),
])
def test_fault_strings(classic_pair, spec, cls, fields):
    source = fault_spec_source(spec, classic_pair)
    (fault,) = source.faults
    assert isinstance(fault, cls) and source.kind == spec.split(":")[0]
    for key, want in fields.items():
        got = getattr(fault, key)
        # pint's unit conversions may differ from the literal by an ulp
        assert got == (pytest.approx(want, rel=1e-15) if isinstance(want, float) else want), key
    assert fault_from_dict(fault.to_dict()) == fault  # result files read back the same fault


def test_string_and_table_are_one_grammar(classic_pair):
    table = {"tooth": 2, "depth": "1 mm", "angle": "30 deg"}
    a = fault_source("crack", table, classic_pair, where="t").faults
    b = fault_spec_source("crack:tooth=2,depth=1 mm,angle=30 deg", classic_pair).faults
    assert a == b
    # --pit and --fault pit: the same pit
    assert pit_spec_source("height=4mm,radius=1mm,depth=0.2mm", classic_pair).faults == \
        fault_spec_source("pit:height=4mm,radius=1mm,depth=0.2mm", classic_pair).faults
    # a kind alone takes its defaults
    assert fault_spec_source("missing", classic_pair).faults == (Chip.missing("pinion", 0),)


def test_wear_on_all_teeth(classic_pair):
    source = fault_spec_source("wear:teeth=all,depth=20um,gear=gear", classic_pair)
    assert len(source.faults) == 48 and source.params["teeth"] == "all"


@pytest.mark.parametrize("spec, error, match", [
    ("crack:depth=1", ConfigError, r"depth='1' needs a unit"),
    ("crack:angle=30deg", ConfigError, "missing the required key 'depth'"),
    ("crack:depth=9mm", PitGeometryError, r"depth\*sin\(angle\)=6\.36396 mm must be < 3\.88\d* mm"),
    ("crack:depth=1mm,angle=100deg", PitGeometryError, r"crack angle=100 deg must lie in \[0, 90\] deg"),
    ("crack:depth=200mm", PitGeometryError, r"depth=200 mm is above the plausible maximum 100 mm"),
    ("crack:depth=1mm,tooth=19", PitGeometryError, "tooth=19 must be < n_teeth=19"),
    ("spall:height=4mm,length=2mm,width=3mm", ConfigError, "missing the required key 'depth'"),
    ("spall:length=2mm,width=3mm,depth=0.1mm", ConfigError, "give exactly one of height"),
    ("spall:height=4mm,length=2mm,width=30mm,depth=0.1mm", PitGeometryError, r"z-width/2=-7 mm crosses the face at 0 mm"),
    ("spall:height=4mm,length=2mm,width=3mm,depth=0.1mm,shape=star", ConfigError, "shape='star' must be one of"),
    ("chip:width=3mm", ConfigError, "give exactly one of height"),
    ("chip:height=50mm", PitGeometryError, r"height=50 mm is above the tip"),
    ("missing:height=3mm", ConfigError, "unknown key"),
    ("wear:depth=5mm", PitGeometryError, r"depth=5 mm is above the plausible maximum 1 mm"),
    ("wear:depth=20um,tooth=1,teeth=all", ConfigError, "either tooth or teeth"),
    ("bogus:x=1mm", ConfigError, "unknown fault kind 'bogus'; known: chip, crack, missing, pit, severity, spall, wear"),
    ("depth=1mm", ConfigError, "must start with KIND:"),
    ("crack:depth=1mm,depth=2mm", ConfigError, "depth given twice"),
])
def test_bad_fault_strings_are_one_line_errors(classic_pair, spec, error, match):
    with pytest.raises(error, match=match) as info:
        fault_spec_source(spec, classic_pair)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"--fault {spec!r}")


def test_faults_tables_in_a_config(tmp_path, classic_pair):
    text = load_preset("classic-19-48").text + """
[[faults]]
kind = "crack"
tooth = 1
depth = "0.8 mm"
angle = "40 deg"

[[faults]]
kind = "spall"
tooth = 2
phase = 0.4
length = "1.5 mm"
width = "4 mm"
depth = "0.15 mm"

[[faults]]
kind = "chip"
tooth = 3
height = "6 mm"
width = "5 mm"

[[faults]]
kind = "wear"
tooth = 4
depth = "15 um"
"""
    path = tmp_path / "faults.toml"
    path.write_text(text, encoding="utf-8")
    config = load_config(path)
    kinds = [type(f) for f in config.faults]
    assert kinds == [RootCrack, Spall, Chip, Wear]
    assert [s.kind for s in config.faults.sources] == ["crack", "spall", "chip", "wear"]
    table = stiffness_from_config(config, samples_per_mesh=20)
    assert table.n_mesh_cycles == 19 and np.all(np.isfinite(table.k))


def test_bad_table_names_file_and_key(tmp_path):
    text = load_preset("classic-19-48").text + '\n[[faults]]\nkind = "crack"\ndepth = "1 mm"\nangle = "120 deg"\n'
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(PitGeometryError, match=r"bad\.toml \[\[faults\]\] #1: crack angle=120 deg must lie in \[0, 90\]"):
        load_config(path)


def test_cracked_preset(classic_pair):
    config = load_preset("classic-19-48-cracked")
    assert config.pair == classic_pair
    (crack,) = config.faults
    assert isinstance(crack, RootCrack) and (crack.gear, crack.tooth) == ("pinion", 0)
    assert crack.depth == pytest.approx(1e-3, rel=1e-15) and crack.angle == pytest.approx(math.pi / 4, rel=1e-15)


def _args(argv):
    p = argparse.ArgumentParser()
    p.add_argument("--preset", default=None)
    add_fault_arguments(p)
    return p.parse_args(argv)


def test_fault_option_adds_to_the_other_sources(classic_pair):
    config = load_preset("classic-19-48-cracked")
    args = _args(["--fault", "missing:tooth=5", "--pit", "tooth=2,height=4mm,radius=1mm,depth=0.2mm",
                  "--fault", "spall:tooth=3,height=4mm,length=1mm,width=2mm,depth=0.1mm"])
    faults = faults_from_args(args, config)
    assert [s.kind for s in faults.sources] == ["crack", "pit", "missing", "spall"]


@pytest.mark.parametrize("command", ["stiffness", "modes"])
def test_fault_option_on_the_commands(capsys, command):
    out = cli_json(capsys, [command, "--preset", "classic-19-48", "--fault", "crack:tooth=0,depth=1mm,angle=45deg",
                            "--json", *(["--samples-per-mesh", "20"] if command == "stiffness" else [])])
    ref = cli_json(capsys, [command, "--preset", "classic-19-48-cracked", "--json",
                            *(["--samples-per-mesh", "20"] if command == "stiffness" else [])])
    # the option and the preset's table: the same crack, the same numbers
    assert out["k_mean_N_per_m"] == ref["k_mean_N_per_m"]
    assert out["faults"] == ref["faults"]


def test_fault_option_error_exit_code(capsys):
    from geardyn.cli.main import main

    code = main(["stiffness", "--preset", "classic-19-48", "--fault", "crack:depth=9mm"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "cut the tooth off" in err


def test_run_file_with_every_new_kind_recomputes_bit_for_bit(tmp_path):
    # the run file stores each fault (to_dict) and how it was made; open_run rebuilds them
    # with fault_from_dict and recompute reproduces every channel exactly
    import geardyn
    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config
    from geardyn.stiffness.faults.registry import FaultSet

    cfg = load_preset("classic-19-48-cracked")
    pair = cfg.pair
    extra = [fault_spec_source(s, pair) for s in (
        "spall:tooth=3,phase=0.5,length=2mm,width=4mm,depth=0.2mm,shape=ellipse",
        "chip:tooth=5,height=5mm,width=8mm,shape=corner",
        "wear:tooth=7,depth=20um",
    )]
    faults = FaultSet.combine([*cfg.faults.sources, *extra], pair)
    table = stiffness_from_config(cfg, faults=faults, samples_per_mesh=40)
    model = model_from_config(cfg, stiffness=table)
    res = simulate(model, speed=2 * math.pi * 25, duration=0.02)
    path = res.save(tmp_path / "run.nc")
    run = geardyn.open_run(path)
    assert tuple(run.faults) == tuple(faults)
    again = geardyn.recompute(path)
    for name in ("displacement", "dte", "mesh_force", "mesh_stiffness"):
        assert np.array_equal(getattr(again, name), getattr(res, name)), name
