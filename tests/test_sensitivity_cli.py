"""geardyn sensitivity: one JSON object, figures written, bad input one line."""

from __future__ import annotations

from conftest import cli_json


def test_sensitivity_json_and_plots(capsys, tmp_path):
    out = cli_json(capsys, ["sensitivity", "--preset", "classic-19-48", "--rpm-range", "3000:3000:500",
                            "--extra-rpm", "", "--severity", "healthy", "--severity", "50%", "--executor", "serial",
                            "--plot", str(tmp_path), "--json"])
    assert out["rpm"] == [3000.0] and out["steps"]["pit_depth"] == 0.2
    s = out["sensitivity"]["central"]["rms_acc_gear_m_per_s2"]
    assert s["healthy"]["pit_depth"] == [0.0] and s["50%"]["pit_depth"][0] != 0.0
    assert out["summary"]["n_failed"] == 0
    assert {p.split("/")[-1] for p in out["files"]} >= {"fig07_healthy_vs_speed.png", "fig12_50pct_vs_speed.png"}


def test_bad_rpm_range_is_one_line(capsys):
    from geardyn.cli.main import main

    assert main(["sensitivity", "--preset", "classic-19-48", "--rpm-range", "3000:500"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--rpm-range" in err[0]
