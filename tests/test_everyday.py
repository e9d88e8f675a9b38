"""Everyday use (issue 8, item 6): presets show, --torque, --foundation, CSV/MAT records,
RMS keys with and without the mean, damaged beside healthy stiffness in the text output."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import cli_json
from geardyn.cli.main import main

RUN = ["--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.02", "--samples-per-mesh", "24"]


def test_presets_show_starts_a_config(capsys, tmp_path):
    from geardyn.presets import load_config, load_preset

    assert main(["presets", "show", "classic-19-48"]) == 0
    path = tmp_path / "mine.toml"
    path.write_text(capsys.readouterr().out, encoding="utf-8")
    assert load_config(path).pair.fingerprint == load_preset("classic-19-48").pair.fingerprint


def test_torque_scales_the_static_deflection(capsys):
    # linear model: the mean DTE (the static deflection plus a zero-mean response) is ∝ T_m
    # to round-off; 1e-9 relative covers the steady solver's periodic solve
    a = cli_json(capsys, ["simulate", *RUN, "--torque", "20 N m", "--json"])
    b = cli_json(capsys, ["simulate", *RUN, "--torque", "40", "--json"])
    assert a["input_torque_N_m"] == 20.0 and b["input_torque_N_m"] == 40.0
    assert b["mean_dte_m"] / a["mean_dte_m"] == pytest.approx(2.0, rel=1e-9)
    m = cli_json(capsys, ["modes", "--preset", "classic-19-48", "--torque", "35 N m", "--json"])
    assert m["input_torque_N_m"] == 35.0


def test_foundation_flag_matches_the_stiffness_command(capsys):
    k = cli_json(capsys, ["stiffness", "--preset", "classic-19-48", "--no-foundation", "--samples-per-mesh", "24",
                          "--json"])["k_mean_N_per_m"]
    sim = cli_json(capsys, ["simulate", *RUN, "--no-foundation", "--json"])
    modes = cli_json(capsys, ["modes", "--preset", "classic-19-48", "--no-foundation", "--json"])
    on = cli_json(capsys, ["modes", "--preset", "classic-19-48", "--json"])
    assert sim["k_mean_N_per_m"] == pytest.approx(k, rel=1e-12)  # same table, same code
    assert modes["k_mean_N_per_m"] > on["k_mean_N_per_m"]  # the foundation is a compliance


def test_records_as_csv_and_mat_match_the_netcdf(capsys, tmp_path):
    import scipy.io

    from geardyn.dynamics import load_dataset

    nc, csv, mat = (tmp_path / f"r.{s}" for s in ("nc", "csv", "mat"))
    data = cli_json(capsys, ["simulate", *RUN, "--out", str(nc), "--out", str(csv), "--out", str(mat), "--json"])
    assert data["out"] == [str(nc), str(csv), str(mat)]
    ds = load_dataset(nc)
    header = csv.read_text().splitlines()[0].split(",")
    assert header[0] == "time_s" and "dte_m" in header and "theta1_ddot_rad_per_s2" in header
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, header.index("dte_m")], ds["dte"].values)  # %.17g round-trips
    m = scipy.io.loadmat(mat, simplify_cells=True)
    np.testing.assert_array_equal(m["mesh_force"], ds["mesh_force"].values)
    assert m["units"]["mesh_force"] == "N" and m["units"]["theta1_dot"] == "rad/s"
    assert m["summary"]["rms_dte_m"] == data["rms_dte_m"]


def test_unknown_record_format_refused_before_computing(capsys, tmp_path):
    assert main(["simulate", *RUN, "--out", str(tmp_path / "r.xlsx")]) == 2
    assert "write the record as .nc, .csv, .mat" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_rms_keys_with_and_without_the_mean(capsys):
    d = cli_json(capsys, ["simulate", *RUN, "--json"])
    # rms² = mean² + rms_ac² for the same samples (round-off ~1e-15 relative)
    assert d["rms_dte_m"] ** 2 == pytest.approx(d["mean_dte_m"] ** 2 + d["rms_ac_dte_m"] ** 2, rel=1e-12)
    assert d["rms_ac_dte_m"] < d["rms_dte_m"]  # the static deflection dominates the DTE
    assert d["rms_ac_acc_y1_m_per_s2"] <= d["rms_acc_y1_m_per_s2"]


def test_pitted_text_shows_damaged_beside_healthy(capsys):
    assert main(["simulate", *RUN, "--severity", "0.3"]) == 0
    out = capsys.readouterr().out
    assert "mesh stiffness (healthy): min" in out and "mesh stiffness (damaged): min" in out
    assert main(["stiffness", "--preset", "classic-19-48", "--severity", "0.3", "--samples-per-mesh", "24"]) == 0
    out = capsys.readouterr().out
    assert "mesh stiffness (healthy): min" in out and "mesh stiffness (damaged): min" in out
    assert math.isfinite(float(out.split("(damaged): min ")[1].split()[0]))
