"""``geardyn stiffness`` and ``geardyn presets``, run in-process through ``main()``."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import cli_json
from geardyn.cli.main import main
from geardyn.presets import load_preset
from geardyn.stiffness import mesh_stiffness
from geardyn.stiffness.iso6336 import iso6336_stiffness

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

# a valid config in the preset format; tests change one line of it at a time
CONFIG = """\
name = "test-pair"
[pinion]
n_teeth = {z1}
module = "3.2 mm"
face_width = "16 mm"
pressure_angle = "20 deg"
bore_radius = "10 mm"
[gear]
n_teeth = 48
module = "3.2 mm"
face_width = "16 mm"
pressure_angle = "20 deg"
bore_radius = "20 mm"
[stiffness]
foundation = {foundation}
"""


def run_json(capsys, *argv: str) -> dict:
    out = cli_json(capsys, ["stiffness", *argv, "--json"])
    assert out["warnings"] == []  # nothing on stderr either
    return out


def classic_contact_ratio() -> float:
    """ε_α of the standard 19/48 pair (m 3.2 mm, 20°, h_a* = 1) from the textbook closed form
    ε_α = (√(r_a1² − r_b1²) + √(r_a2² − r_b2²) − a sin α) / (π m cos α)."""
    m, alpha, z1, z2 = 3.2e-3, math.radians(20.0), 19, 48
    r1, r2 = m * z1 / 2, m * z2 / 2
    ra1, ra2 = r1 + m, r2 + m
    rb1, rb2 = r1 * math.cos(alpha), r2 * math.cos(alpha)
    a = r1 + r2
    return (math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - a * math.sin(alpha)) / (
        math.pi * m * math.cos(alpha)
    )


def test_json_keys_and_values(capsys):
    res = run_json(capsys, "--preset", "classic-19-48")
    for key in (
        "contact_ratio",
        "k_min_N_per_m",
        "k_max_N_per_m",
        "k_mean_N_per_m",
        "iso6336_c_gamma_N_per_m",
        "hertz_N_per_m",
        "wall_time_s",
        "foundation",
        "samples_per_mesh",
        "quad_order",
        "root",
    ):
        assert key in res, key
    # the closed form and the library share no code; only round-off separates them
    assert res["contact_ratio"] == pytest.approx(classic_contact_ratio(), rel=1e-12)
    # the value quoted for this pair in the literature, to its 4 printed decimals
    assert res["contact_ratio"] == pytest.approx(1.6456, abs=5e-5)
    assert 0 < res["k_min_N_per_m"] < res["k_mean_N_per_m"] < res["k_max_N_per_m"]
    # Hertz: k = π E L / (4 (1 − ν²)) for one material (Yang & Lin); exact up to round-off
    hertz = math.pi * 2.068e11 * 16e-3 / (4 * (1 - 0.3**2))
    assert res["hertz_N_per_m"] == pytest.approx(hertz, rel=1e-12)
    # the command reports what the library computes (the physics is tested in the stiffness
    # tests): same calls, so only JSON's float round trip (exact for doubles) separates them
    pair = load_preset("classic-19-48").pair
    ms = mesh_stiffness(pair)
    assert res["k_mean_N_per_m"] == pytest.approx(ms.mean, rel=1e-12)
    assert res["k_min_N_per_m"] == pytest.approx(ms.min, rel=1e-12)
    assert res["k_max_N_per_m"] == pytest.approx(ms.max, rel=1e-12)
    assert res["iso6336_c_gamma_N_per_m"] == pytest.approx(iso6336_stiffness(pair).mesh, rel=1e-12)
    assert res["mean_over_iso6336"] == pytest.approx(ms.mean / iso6336_stiffness(pair).mesh, rel=1e-12)
    # the preset's [stiffness] table, and the library's defaults for what it leaves unset
    assert res["foundation"] is True
    assert res["samples_per_mesh"] == ms.options["samples_per_mesh"]
    assert res["quad_order"] == ms.options["quad_order"]
    assert res["root"] == "straight"
    assert 0 < res["wall_time_s"] < 60


def test_root_flag_and_config_key(tmp_path, capsys):
    """--root trochoid reaches the model (the same table as the library's root="trochoid"),
    and the [stiffness] root key sets it from a file."""
    res = run_json(capsys, "--preset", "classic-19-48", "--root", "trochoid")
    assert res["root"] == "trochoid"
    ms = mesh_stiffness(load_preset("classic-19-48").pair, root="trochoid")
    assert res["k_mean_N_per_m"] == pytest.approx(ms.mean, rel=1e-12)  # same computation
    cfg = tmp_path / "pair.toml"
    cfg.write_text(CONFIG.format(z1=19, foundation="true") + 'root = "trochoid"\n')
    assert run_json(capsys, "--config", str(cfg))["k_mean_N_per_m"] == pytest.approx(ms.mean, rel=1e-12)


def test_foundation_flag_and_config_default(capsys):
    with_f = run_json(capsys, "--preset", "classic-19-48")
    without = run_json(capsys, "--preset", "classic-19-48", "--no-foundation")
    assert without["foundation"] is False
    # the foundation adds a positive compliance in series: the mesh must get stiffer
    # without it, at every statistic (no tolerance: a strict physical inequality)
    assert without["k_mean_N_per_m"] > with_f["k_mean_N_per_m"]
    assert without["k_min_N_per_m"] > with_f["k_min_N_per_m"]
    assert without["k_max_N_per_m"] > with_f["k_max_N_per_m"]
    # seed-table1 switches the foundation off in its [stiffness] table; the flag overrides it
    assert run_json(capsys, "--preset", "seed-table1")["foundation"] is False
    assert run_json(capsys, "--preset", "seed-table1", "--foundation")["foundation"] is True


def test_config_file_foundation_default(tmp_path, capsys):
    cfg = tmp_path / "pair.toml"
    cfg.write_text(CONFIG.format(z1=19, foundation="false"))
    res = run_json(capsys, "--config", str(cfg))
    assert res["foundation"] is False
    # same geometry as the preset, foundation off: the same table as the flag gives
    ref = run_json(capsys, "--preset", "classic-19-48", "--no-foundation")
    assert res["k_mean_N_per_m"] == pytest.approx(ref["k_mean_N_per_m"], rel=1e-12)  # same computation


def test_out_csv(tmp_path, capsys):
    out = tmp_path / "k.csv"
    res = run_json(capsys, "--preset", "classic-19-48", "--samples-per-mesh", "64", "--quad-order", "12", "--out", str(out))
    assert res["samples_per_mesh"] == 64
    assert res["quad_order"] == 12
    with out.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["angle_rad", "angle_deg", "k_N_per_m", "contact_count"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (64, 4)  # one healthy mesh period
    # written with 11+ significant digits: agreement to 1e-9 is what the format allows
    np.testing.assert_allclose(data[:, 1], np.degrees(data[:, 0]), rtol=1e-9, atol=1e-12)
    assert data[:, 2].mean() == pytest.approx(res["k_mean_N_per_m"], rel=1e-9)
    assert data[:, 2].min() == pytest.approx(res["k_min_N_per_m"], rel=1e-9)
    assert set(np.unique(data[:, 3])) == {1.0, 2.0}
    # double contact spans (ε_α − 1) of the mesh period; sampling quantises it by 1/64
    double = np.mean(data[:, 3] == 2)
    assert double == pytest.approx(res["contact_ratio"] - 1, abs=1 / 64)
    # the mesh period on the angle grid
    step = data[1, 0] - data[0, 0]
    assert 64 * step == pytest.approx(2 * math.pi / 19, rel=1e-9)
    assert [p.name for p in tmp_path.iterdir()] == ["k.csv"]  # no temporary file left


def test_plot_png(tmp_path, capsys):
    png = tmp_path / "tvms.png"
    rc = main(["stiffness", "--preset", "classic-19-48", "--plot", str(png)])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert str(png) in out
    data = png.read_bytes()
    assert data[:8] == PNG_MAGIC
    # two empty axes at this size and dpi make 28 kB (measured); the drawn figure is ~170 kB,
    # so 80 kB separates "something was drawn" from a blank canvas with a wide margin
    assert len(data) > 80_000
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (1500, 1200)  # 10 x 8 in at 150 dpi
    assert [p.name for p in tmp_path.iterdir()] == ["tvms.png"]


def test_human_summary(capsys):
    rc = main(["stiffness", "--preset", "classic-19-48"])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    assert "ISO 6336" in out
    assert "foundation on" in out
    assert "19/48 teeth" in out


def test_presets_lists_both(capsys):
    assert main(["presets"]) == 0
    out = capsys.readouterr().out
    assert "classic-19-48" in out and "seed-table1" in out
    assert main(["presets", "--json"]) == 0
    assert {"classic-19-48", "seed-table1"} <= set(json.loads(capsys.readouterr().out)["presets"])


# --- bad input: one line on stderr, exit code 2, no traceback, no file left behind --------


def _write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


BAD_CASES = {
    "unknown preset": lambda t: ["--preset", "no-such-pair"],
    "missing config": lambda t: ["--config", str(t / "missing.toml")],
    "bad toml": lambda t: ["--config", _write(t, "bad.toml", "[pinion\nn_teeth = 19\n")],
    # z = 12 at 20° with x = 0 is below the undercut limit x_min = 1 − z sin²α / 2 = 0.298
    "undercut": lambda t: ["--config", _write(t, "undercut.toml", CONFIG.format(z1=12, foundation="true"))],
    "foundation not bool": lambda t: ["--config", _write(t, "f.toml", CONFIG.format(z1=19, foundation='"yes"'))],
    "samples too few": lambda t: ["--preset", "classic-19-48", "--samples-per-mesh", "3"],
    "samples not int": lambda t: ["--preset", "classic-19-48", "--samples-per-mesh", "many"],
    "quad order too low": lambda t: ["--preset", "classic-19-48", "--quad-order", "1"],
    "no source": lambda t: [],
    "two sources": lambda t: ["--preset", "classic-19-48", "--config", str(t / "x.toml")],
    "out folder missing": lambda t: ["--preset", "classic-19-48", "--out", str(t / "nope" / "k.csv")],
    "plot folder missing": lambda t: ["--preset", "classic-19-48", "--plot", str(t / "nope" / "k.png")],
    "plot format unknown": lambda t: ["--preset", "classic-19-48", "--plot", str(t / "k.xyz")],
    "out is a folder": lambda t: ["--preset", "classic-19-48", "--out", str(t)],
}


@pytest.mark.parametrize("case", list(BAD_CASES))
def test_bad_input(case, tmp_path, capsys):
    argv = BAD_CASES[case](tmp_path)
    before = sorted(tmp_path.rglob("*"))
    # a valid output next to the bad input must not appear either
    rc = main(["stiffness", *argv, "--out", str(tmp_path / "side.csv")] if "--out" not in argv else ["stiffness", *argv])
    out, err = capsys.readouterr()
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("geardyn: error:")
    assert "Traceback" not in err
    assert out == ""
    assert sorted(tmp_path.rglob("*")) == before


def test_failed_plot_leaves_no_csv(tmp_path, capsys, monkeypatch):
    """--out and --plot appear together or not at all."""
    from geardyn.errors import GeardynError
    from geardyn.report import plot_stiffness

    def broken(*args, **kwargs):
        raise GeardynError("figure failed")

    monkeypatch.setattr(plot_stiffness, "figure_tvms", broken)
    rc = main(["stiffness", "--preset", "classic-19-48", "--out", str(tmp_path / "k.csv"), "--plot", str(tmp_path / "k.png")])
    assert rc == 2
    assert "figure failed" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# --- pitting: the healthy mesh period plus the damaged full revolution ---------------------


def test_severity_json_and_csv(tmp_path, capsys):
    from geardyn.stiffness.faults.severity import severity_layout

    out = tmp_path / "k.csv"
    res = run_json(capsys, "--preset", "classic-19-48", "--severity", "25%", "--samples-per-mesh", "64", "--out", str(out))
    pair = load_preset("classic-19-48").pair
    pits = severity_layout(pair, 0.25, gear="pinion", tooth=0)
    damaged = mesh_stiffness(pair, faults=pits, samples_per_mesh=64)
    healthy = mesh_stiffness(pair, samples_per_mesh=64)
    assert res["n_faults"] == len(pits) > 0
    # the damaged table covers one pinion revolution; the healthy figures stay those of the healthy mesh
    assert res["n_mesh_cycles"] == 19
    assert res["period_rad"] == pytest.approx(2 * math.pi, rel=1e-12)
    assert res["healthy_k_mean_N_per_m"] == pytest.approx(healthy.mean, rel=1e-12)
    # k_* describe the table computed (the damaged one), from the same computation as the library's
    assert res["k_mean_N_per_m"] == pytest.approx(damaged.mean, rel=1e-12)
    assert res["k_min_N_per_m"] == pytest.approx(damaged.min, rel=1e-12)
    assert res["damaged_gear"] == "pinion" and res["damaged_tooth"] == 0
    # pits remove material: the damaged mesh is softer (strict physical inequality)
    assert res["k_mean_N_per_m"] < res["healthy_k_mean_N_per_m"]
    assert res["max_loss_percent"] > 0
    assert res["wall_time_healthy_s"] > 0 and res["wall_time_s"] > 0
    with out.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["angle_rad", "angle_deg", "k_N_per_m", "contact_count", "k_healthy_N_per_m"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (19 * 64, 5)
    # never stiffer than healthy, up to the CSV's 11 significant digits
    assert np.all(data[:, 2] <= data[:, 4] * (1 + 1e-10))
    np.testing.assert_allclose(data[:, 2], damaged.k, rtol=1e-10)


def test_pit_spec_plot_and_summary(tmp_path, capsys):
    png = tmp_path / "d.png"
    rc = main(
        ["stiffness", "--preset", "classic-19-48", "--pit", "tooth=3,phase=0.5,radius=0.8mm,depth=0.4mm", "--plot", str(png)]
    )
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert "stiffness loss on pinion tooth 3" in out
    assert "damaged revolution" in out
    assert png.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize(
    "argv",
    [
        ["--severity", "2.5"],  # beyond 100 %
        ["--pit", "tooth=0,radius=1mm"],  # no position, no depth
        ["--pit", "tooth=99,phase=0.5,radius=1mm,depth=0.5mm"],  # no tooth 99 on a 19-tooth pinion
    ],
)
def test_bad_fault_options(argv, tmp_path, capsys):
    rc = main(["stiffness", "--preset", "classic-19-48", *argv, "--out", str(tmp_path / "k.csv")])
    out, err = capsys.readouterr()
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("geardyn: error:")
    assert "Traceback" not in err and out == ""
    assert list(tmp_path.iterdir()) == []


def test_warnings_one_line_and_in_json(tmp_path, capsys):
    # a small bore (h_f = 8.0, just outside Sainsot's 1.4..7) warns: the CLI prints
    # one line per warning (no source excerpt) and lists it in the JSON object
    cfg = _write(
        tmp_path,
        "small-bore.toml",
        """
[pinion]
n_teeth = 30
module = "2 mm"
face_width = "20 mm"
pressure_angle = "20 deg"
bore_radius = "3.44 mm"
[gear]
n_teeth = 30
module = "2 mm"
face_width = "20 mm"
pressure_angle = "20 deg"
bore_radius = "12 mm"
""",
    )
    assert main(["stiffness", "--config", cfg, "--json"]) == 0
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert lines and all(line.startswith("geardyn: warning: ") for line in lines)
    assert any("h_f" in w for w in json.loads(captured.out)["warnings"])


@pytest.mark.parametrize(
    "text, match",
    [
        ("[stifness]\nfoundation = false\n", "unknown top-level key"),
        ("foo = 1\n", "unknown top-level key"),
        ("pits = 3\n", "pits must be an array of tables"),
    ],
)
def test_config_typos_are_errors(tmp_path, capsys, text, match):
    # a typo in a table name used to be ignored silently; now one line and exit 2
    base = (Path(__file__).parents[1] / "src/geardyn/presets/classic-19-48.toml").read_text()
    # top-level keys must precede the first table in TOML; tables may follow anywhere
    cfg = _write(tmp_path, "typo.toml", base + "\n" + text if text.startswith("[") else text + base)
    assert main(["stiffness", "--config", cfg]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0]


def test_bare_numbers_need_units(tmp_path, capsys):
    # module = 3.2 (metres? millimetres?) is refused with a hint instead of computing a 3.2 m gear
    base = (Path(__file__).parents[1] / "src/geardyn/presets/classic-19-48.toml").read_text()
    cfg = _write(tmp_path, "bare.toml", base.replace('module = "3.2 mm"', "module = 3.2", 1))
    assert main(["stiffness", "--config", cfg]) == 2
    assert 'needs a unit, e.g. "3.2 mm"' in capsys.readouterr().err


def test_damaged_tooth_needs_severity(capsys):
    # --damaged-tooth alone used to run healthy without a word
    assert main(["stiffness", "--preset", "classic-19-48", "--damaged-tooth", "3"]) == 2
    assert "give --severity too" in capsys.readouterr().err


def test_netcdf_out_and_faults_in_json(tmp_path, capsys):
    import xarray as xr

    out = tmp_path / "k.nc"
    assert main(["stiffness", "--preset", "classic-19-48", "--severity", "25%", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n_faults"] == len(summary["faults"]) == 12
    assert set(summary["faults"][0]) == {"kind", "gear", "tooth", "height_m", "z_m", "radius_m", "depth_m"}
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds["k"].attrs["units"] == "N/m" and ds.sizes["angle"] == 19 * 200
        # the file's damaged minimum is the JSON's, to the digit (same array)
        assert float(ds["k"].min()) == summary["k_min_N_per_m"]
    assert main(["stiffness", "--preset", "classic-19-48", "--out", str(tmp_path / "k.txt")]) == 2
    assert not (tmp_path / "k.txt").exists()
