"""Command-line fault options: parsing --pit, --pits FILE, [[pits]] in a config, --severity."""

from __future__ import annotations

import argparse
import json

import pytest

from geardyn.cli.common import add_fault_arguments, faults_from_args
from geardyn.cli.main import main
from geardyn.errors import ConfigError, PitGeometryError
from geardyn.stiffness.faults.pits import Pit
from geardyn.stiffness.faults.registry import parse_pit_spec
from geardyn.stiffness.faults.severity import severity_layout


def _args(argv):
    p = argparse.ArgumentParser()
    p.add_argument("--preset", default=None)
    p.add_argument("--config", default=None)
    add_fault_arguments(p)
    return p.parse_args(argv)


def _faults(args, pair, config=None):
    """faults_from_args with the command's loaded config (default: the classic preset)."""
    from geardyn.presets import load_preset

    if config is None:
        config = load_preset("classic-19-48")
    assert config.pair == pair
    return faults_from_args(args, config)


def test_no_fault_options_give_no_faults(classic_pair):
    assert _faults(_args([]), classic_pair) == ()
    assert _faults(_args(["--preset", "classic-19-48"]), classic_pair) == ()


def test_pit_spec_with_units(classic_pair):
    p = parse_pit_spec("tooth=3, height=4mm, z=8 mm, radius=1mm, depth=0.5mm, gear=gear", classic_pair)
    # pint's mm -> m conversion may differ from the literal by an ulp
    assert (p.gear, p.tooth) == ("gear", 3)
    assert (p.height, p.z, p.radius, p.depth) == pytest.approx((4e-3, 8e-3, 1e-3, 0.5e-3), rel=1e-15)
    q = parse_pit_spec("phase=0.5,radius=0.5mm,depth=100um", classic_pair)  # defaults: pinion, tooth 0, mid-face
    assert (q.gear, q.tooth) == ("pinion", 0) and q.z == pytest.approx(8e-3) and q.depth == pytest.approx(1e-4)
    assert q.mesh_phase(classic_pair) == pytest.approx(0.5, abs=1e-10)
    r = parse_pit_spec(f"centre_radius={q.centre_radius(classic_pair) * 1e3}mm,radius=0.5mm,depth=0.1mm", classic_pair)
    assert r.height == pytest.approx(q.height, rel=1e-9)


@pytest.mark.parametrize(
    "spec, error, match",
    [
        ("height=4mm,radius=1mm", ConfigError, "missing the required key 'depth'"),
        ("radius=1mm,depth=0.1mm", ConfigError, "give exactly one of height"),
        ("height=4mm,roll=0.3,radius=1mm,depth=0.1mm", ConfigError, "give exactly one of height"),
        ("height=4mm,radius=1mm,depth=0.1mm,colour=red", ConfigError, "unknown key"),
        ("height=4mm radius=1mm", ConfigError, "is not key=value"),
        ("height=4kg,radius=1mm,depth=0.1mm", ConfigError, "cannot be converted"),
        ("tooth=x,height=4mm,radius=1mm,depth=0.1mm", ConfigError, "is not an integer"),
        ("height=4mm,radius=1mm,depth=0.1mm,row=3", ConfigError, "only allowed in a"),
        ("height=9mm,radius=1mm,depth=0.1mm", PitGeometryError, "above the tip"),
        ("tooth=19,height=4mm,radius=1mm,depth=0.1mm", PitGeometryError, "must be < n_teeth=19"),
    ],
)
def test_bad_pit_specs(classic_pair, spec, error, match):
    with pytest.raises(error, match=match):
        parse_pit_spec(spec, classic_pair)


def test_pits_file_and_rows(classic_pair, tmp_path):
    f = tmp_path / "pits.toml"
    f.write_text(
        '[[pits]]\ntooth = 2\nheight = "4 mm"\nz = "4 mm"\nradius = "0.8 mm"\ndepth = "0.3 mm"\n'
        '[[pits]]\ngear = "gear"\ntooth = 5\nphase = 0.5\nrow = 4\nradius = "1 mm"\ndepth = "0.4 mm"\n',
        encoding="utf-8",
    )
    pits = _faults(_args(["--pits", str(f)]), classic_pair)
    assert len(pits) == 5
    assert pits[0] == Pit("pinion", 2, 4e-3, 4e-3, 0.8e-3, 0.3e-3)
    assert [p.z for p in pits[1:]] == pytest.approx([2e-3, 6e-3, 10e-3, 14e-3])
    bad = tmp_path / "bad.toml"
    bad.write_text("[[pits]]\nheight = 1\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"bad.toml \[\[pits\]\] #1: give exactly one|missing the required"):
        _faults(_args(["--pits", str(bad)]), classic_pair)
    with pytest.raises(ConfigError, match="does not exist"):
        _faults(_args(["--pits", str(tmp_path / "none.toml")]), classic_pair)
    (tmp_path / "empty.toml").write_text("x = 1\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="no \\[\\[pits\\]\\] tables"):
        _faults(_args(["--pits", str(tmp_path / "empty.toml")]), classic_pair)


def test_config_pits_and_severity_add_up(classic_pair, tmp_path):
    from importlib import resources

    text = resources.files("geardyn.presets").joinpath("classic-19-48.toml").read_text(encoding="utf-8")
    cfg = tmp_path / "pitted.toml"
    cfg.write_text(text + '\n[[pits]]\ntooth = 7\nheight = "5 mm"\nradius = "0.5 mm"\ndepth = "0.2 mm"\n', encoding="utf-8")
    from geardyn.presets import load_config

    pits = _faults(
        _args(["--config", str(cfg), "--severity", "25%", "--damaged-tooth", "3"]), classic_pair, load_config(cfg)
    )
    assert pits[0] == Pit("pinion", 7, 5e-3, 8e-3, 0.5e-3, 0.2e-3)
    assert pits[1:] == severity_layout(classic_pair, 0.25, tooth=3)
    with pytest.raises(PitGeometryError, match="--severity '90%': severity=0.9 exceeds"):
        _faults(_args(["--severity", "90%"]), classic_pair)
    with pytest.raises(PitGeometryError, match="--severity 'lots'"):
        _faults(_args(["--severity", "lots"]), classic_pair)


def test_overlap_across_sources_is_rejected(classic_pair):
    argv = ["--severity", "0.01", "--pit", "phase=0.6,radius=0.7mm,depth=0.2mm"]
    with pytest.raises(PitGeometryError, match="pits overlap on pinion tooth 0"):
        _faults(_args(argv), classic_pair)


def test_stiffness_command_json_and_errors(capsys):
    # the CLI contract: damage_summary's keys appear as-is in the JSON; bad pits exit 2 with one line
    code = main(["stiffness", "--preset", "classic-19-48", "--samples-per-mesh", "20", "--severity", "25%", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    for key in ("max_loss_percent", "k_min_N_per_m", "healthy_k_mean_N_per_m", "damaged_window_deg",
                "loss_timing_fraction"):
        assert key in out
    code = main(["stiffness", "--preset", "classic-19-48", "--pit", "height=1mm,radius=1mm,depth=0.1mm"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "below the involute flank" in err


def test_row_zero_names_the_key(classic_pair, tmp_path):
    f = tmp_path / "row0.toml"
    f.write_text('[[pits]]\nphase = 0.5\nrow = 0\nradius = "0.5 mm"\ndepth = "0.2 mm"\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"row=0 must be >= 1"):
        _faults(_args(["--pits", str(f)]), classic_pair)
