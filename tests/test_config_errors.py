"""An out-of-range value in a configuration file is one line on stderr naming the file and the
key (exit code 2, nothing written); every plausible range of geardyn.units.PLAUSIBLE_RANGES
that a file or an option can reach is covered, --backlash included."""

from __future__ import annotations

import re
from importlib import resources

import pytest

from geardyn.cli.main import main
from geardyn.units import PLAUSIBLE_RANGES

BASE = resources.files("geardyn.presets").joinpath("classic-19-48.toml").read_text(encoding="utf-8")


def _config(tmp_path, table: str, key: str, value: str) -> str:
    """The classic preset with ``key = value`` set in ``[table]`` (replaced or added)."""
    text = BASE if f"[{table}]" in BASE else BASE + f"\n[{table}]\n"
    head, rest = text.split(f"[{table}]\n", 1)
    body, sep, tail = rest.partition("\n[")
    lines = [ln for ln in body.splitlines() if not re.match(rf"{key}\s*=", ln)]
    body = "\n".join([f"{key} = {value}", *lines])
    path = tmp_path / f"bad_{table}_{key}.toml"
    path.write_text(head + f"[{table}]\n" + body + sep + tail, encoding="utf-8")
    return str(path)


# (table, key, value, command, the range it crosses); the command reads that table before computing
CASES = [
    ("pinion", "module", '"300 mm"', "stiffness", "module"),
    ("gear", "face_width", '"3 m"', "stiffness", "face_width"),
    ("pinion", "bore_radius", '"0.01 mm"', "stiffness", "bore_radius"),
    ("gear", "youngs_modulus", '"2e15 Pa"', "stiffness", "youngs_modulus"),
    ("pair", "centre_distance", '"30 m"', "stiffness", "centre_distance"),
    ("pair", "centre_distance", '"1 m"', "stiffness", None),  # in range, but the teeth never meet
    ("pair", "centre_distance", '"112 mm"', "stiffness", None),  # eps_alpha < 1 only at this distance
    ("dynamics", "pinion_mass", '"1e7 kg"', "modes", "mass"),
    ("dynamics", "gear_inertia", '"1e-15 kg m^2"', "modes", "inertia"),
    ("dynamics", "bearing_stiffness", '"1e16 N/m"', "modes", "bearing_stiffness"),
    ("dynamics", "bearing_damping", '"1e10 N s/m"', "modes", "bearing_damping"),
    ("dynamics", "coupling_stiffness", '"1e11 N m/rad"', "modes", "coupling_stiffness"),
    ("dynamics", "coupling_damping", '"1e9 N m s/rad"', "modes", "coupling_damping"),
    ("dynamics", "mesh_damping_ratio", "11", "modes", "mesh_damping_ratio"),
    ("dynamics", "input_torque", '"1e8 N m"', "modes", "torque"),
    ("dynamics", "backlash", '"2 cm"', "frequency-response", "backlash"),
    ("dynamics", "backlash", '"5 mm"', "frequency-response", None),  # above 1 x the module 3.2 mm
]


@pytest.mark.parametrize("table, key, value, command, kind", CASES)
def test_out_of_range_config_value_names_file_and_key(tmp_path, capsys, table, key, value, command, kind):
    path = _config(tmp_path, table, key, value)
    argv = [command, "--config", path]
    if command == "frequency-response":
        argv += ["--rpm-range", "1000:1100:50", "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert path in err[0] and f"[{table}]" in err[0] and key in err[0], err[0]
    if kind is not None:
        lo, hi, unit, scale = PLAUSIBLE_RANGES[kind]
        assert f"plausible range {lo / scale:.6g} to {hi / scale:.6g}" in err[0]
    assert not (tmp_path / "out").exists()


def test_mesh_damping_range_is_reached_too(tmp_path, capsys):
    """mesh_damping (N s/m) replaces the ratio: its own range, named with the file."""
    path = _config(tmp_path, "dynamics", "mesh_damping", '"1e10 N s/m"')
    text = open(path, encoding="utf-8").read().replace("mesh_damping_ratio = 0.07\n", "")
    open(path, "w", encoding="utf-8").write(text)
    assert main(["modes", "--config", path]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and path in err[0] and "mesh_damping" in err[0] and "plausible" in err[0]


def test_pit_size_range_names_the_file(tmp_path, capsys):
    path = tmp_path / "pits.toml"
    path.write_text(BASE + '\n[[pits]]\ntooth = 0\nheight = "4 mm"\nz = "8 mm"\nradius = "200 mm"\ndepth = "0.5 mm"\n',
                    encoding="utf-8")
    assert main(["stiffness", "--config", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and "radius" in err[0] and "plausible" in err[0]


@pytest.mark.parametrize("command", ["simulate", "frequency-response"])
@pytest.mark.parametrize("value, words", [
    ("2cm", "--backlash=20 mm is above the plausible maximum 10 mm"),
    ("4mm", "--backlash=4 mm is above 1 x the module 3.2 mm"),
    ("-1um", "--backlash"),
    ("3 kg", "--backlash"),
])
def test_backlash_option_out_of_range_is_one_line_and_writes_nothing(tmp_path, capsys, command, value, words):
    argv = [command, "--preset", "classic-19-48", f"--backlash={value}"]
    if command == "simulate":
        argv += ["--rpm", "1000", "--duration", "0.01", "--out", str(tmp_path / "run.nc")]
    else:
        argv += ["--rpm-range", "1000:1100:50", "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert list(tmp_path.iterdir()) == []


def test_check_backlash_bounds():
    """The library check: 0 and a typical 0.05 x module pass; the absolute and the relative
    bounds are each crossed once."""
    from geardyn.dynamics.nonlinear import check_backlash
    from geardyn.errors import ParameterError
    from geardyn.presets import load_preset

    pair = load_preset("classic-19-48").pair
    assert check_backlash(0.0, pair=pair) == 0.0
    assert check_backlash(0.05 * pair.pinion.module, pair=pair) == 0.05 * pair.pinion.module
    assert check_backlash(5e-3) == 5e-3  # without a pair, only the absolute range
    with pytest.raises(ParameterError, match="above 1 x the module"):
        check_backlash(5e-3, pair=pair)
    with pytest.raises(ParameterError, match="plausible maximum 10 mm"):
        check_backlash(11e-3)
    with pytest.raises(ParameterError):
        check_backlash(float("nan"))
