"""Regression tests for the hostile-input classes of issue 8: no hang, no traceback, nothing
misread, nothing lost. Each test runs the CLI in-process (``geardyn.cli.main.main``) unless
it needs a real process (signals). A refusal is exit code 2 with exactly one line on stderr.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from geardyn.cli.main import main
from geardyn.errors import ConfigError, GeometryError, PitGeometryError, SolverError

PRESETS = Path(__file__).resolve().parents[1] / "src" / "geardyn" / "presets"
CLASSIC = (PRESETS / "classic-19-48.toml").read_text(encoding="utf-8")


def refused(capsys, argv, *needles):
    """Run ``argv``: exit 2, one line on stderr containing every needle, no traceback."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert code == 2, (code, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err
    return err


def config(tmp_path, text, name="c.toml") -> str:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


def replaced(key: str, value: str, *, count: int = 1) -> str:
    """The classic preset with the first ``count`` assignments of ``key`` set to ``value``."""
    return re.sub(rf"^{key} = .*$", f"{key} = {value}", CLASSIC, count=count, flags=re.M)


# --- 1. no hang: quantities are parsed, never evaluated ------------------------------------

@pytest.mark.parametrize("argv", [
    ["simulate", "--preset", "classic-19-48", "--rpm", "10**10**10", "--duration", "1"],
    ["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "9**9**9 s"],
    ["stiffness", "--preset", "classic-19-48", "--pit", "height=9**9**9mm,radius=1mm,depth=0.2mm"],
])
def test_power_towers_refused_at_once(capsys, argv):
    refused(capsys, argv, "expressions are not evaluated")


def test_power_tower_in_config_refused(capsys, tmp_path):
    path = config(tmp_path, replaced("module", '"9**9**9 mm"'))
    refused(capsys, ["stiffness", "--config", path], "[pinion]", "module=", "not evaluated")


def test_rk45_cost_bound_refuses_stiff_set_at_once(capsys):
    # passed the old check (8.4e6 < 2e7 steps) and then ran for more than 15 minutes
    err = refused(capsys, ["simulate", "--preset", "seed-table1", "--rpm", "1000", "--duration", "0.02",
                           "--solver", "scipy-rk45"], "stiff", "scipy-radau")
    assert "min)" in err  # the estimated cost is stated


def test_rk45_cost_bound_counts_table_intervals(capsys):
    # not stiff, but 10 s at 3000 rpm crosses 1.9e6 table intervals: ~10 min of RK45
    refused(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "3000", "--duration", "10",
                     "--solver", "scipy-rk45"], "stiffness-table intervals", "--solver steady")


# --- 2. no traceback ------------------------------------------------------------------------

@pytest.mark.parametrize("data, needle", [
    (b"\xff", "byte 0xff at offset 0"),
    ('name = "caf\u00e9"\n'.encode("latin-1"), "not UTF-8"),
    ('name = "x"\n'.encode("utf-16"), "UTF-16"),
    (b"\x89HDF\r\n\x1a\n" + bytes(100), "NetCDF/HDF5"),
])
@pytest.mark.parametrize("option", ["--config", "--pits"])
def test_non_utf8_files(capsys, tmp_path, data, needle, option):
    p = tmp_path / "bad.toml"
    p.write_bytes(data)
    argv = ["stiffness", option, str(p)] if option == "--config" else ["stiffness", "--preset", "classic-19-48", option, str(p)]
    refused(capsys, argv, needle, "bad.toml")


@pytest.mark.parametrize("text", ["x = " + "[" * 5000 + "]" * 5000, "x = " + "{a = " * 3000 + "1" + "}" * 3000])
def test_deeply_nested_toml(capsys, tmp_path, text):
    path = config(tmp_path, text)
    refused(capsys, ["stiffness", "--config", path], "nested too deeply")
    refused(capsys, ["stiffness", "--preset", "classic-19-48", "--pits", path], "nested too deeply")


def test_unreadable_config(capsys, tmp_path, monkeypatch):
    import geardyn.io

    path = config(tmp_path, CLASSIC)

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied", path)

    monkeypatch.setattr(geardyn.io, "open", denied, raising=False)  # as root, chmod 000 would not stop us
    refused(capsys, ["stiffness", "--config", path], "Permission denied", "c.toml")


def test_unreplaceable_target_keeps_the_old_file(capsys, tmp_path, monkeypatch):
    # an immutable file (chattr +i) refuses the rename: one line, old file kept, no temporary
    out = tmp_path / "k.csv"
    out.write_text("old")

    def immutable(src, dst):
        raise PermissionError(1, "Operation not permitted", str(dst))

    monkeypatch.setattr(os, "replace", immutable)
    refused(capsys, ["stiffness", "--preset", "classic-19-48", "--out", str(out)], "Operation not permitted")
    assert out.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k.csv"]


@pytest.mark.parametrize("argv", [
    ["stiffness", "--config", "a" * 300 + ".toml"],
    ["stiffness", "--preset", "classic-19-48", "--pits", "a" * 300 + ".toml"],
    ["stiffness", "--preset", "classic-19-48", "--out", "a" * 300 + ".csv"],
    ["modes", "--preset", "classic-19-48", "--plot", "a" * 300 + ".png"],
])
def test_file_name_too_long(capsys, tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    refused(capsys, argv, "file name too long")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("mass, bound", [('"1e-30 kg"', "below the plausible minimum"),
                                         ('"1e300 kg"', "above the plausible maximum")])
def test_absurd_masses_refused_before_the_eigen_solver(capsys, tmp_path, mass, bound):
    path = config(tmp_path, replaced("pinion_mass", mass))
    refused(capsys, ["modes", "--config", path], "pinion_mass", bound)


def test_eigen_solver_failure_is_a_solver_error(monkeypatch, classic_dynamics):
    from geardyn.dynamics import modal
    from geardyn.dynamics.modal import modal_analysis
    from conftest import make_synthetic_model

    model = make_synthetic_model(*classic_dynamics)

    def fails(*a, **k):
        raise np.linalg.LinAlgError("the leading minor of order 3 is not positive")

    monkeypatch.setattr(modal, "eigh_generalized", fails)
    with pytest.raises(SolverError, match="modal analysis failed"):
        modal_analysis(model)


def test_dedendum_3_2_iso6336_not_applicable(capsys, tmp_path):
    from geardyn.presets import load_config
    from geardyn.stiffness.iso6336 import iso6336_stiffness

    path = config(tmp_path, replaced("dedendum_coefficient", "3.2", count=2))
    with pytest.raises(GeometryError, match="C_B"):
        iso6336_stiffness(load_config(path).pair)
    assert main(["stiffness", "--config", path, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["mean_over_iso6336"] is None  # was ZeroDivisionError


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "good.nc"
    assert main(["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.05",
                 "--out", str(path)]) == 0
    return path


@pytest.mark.parametrize("damage", ["empty", "garbage", "truncated"])
def test_bad_result_files(tmp_path, small_run, damage):
    from geardyn.dynamics import load_dataset, recompute

    bad = tmp_path / "bad.nc"
    data = {"empty": b"", "garbage": b"geardyn " * 400, "truncated": small_run.read_bytes()[:5000]}[damage]
    bad.write_bytes(data)
    for reader in (load_dataset, recompute):
        with pytest.raises(ConfigError, match="bad.nc"):
            reader(bad)


def test_recompute_of_a_complete_file_still_works(small_run):
    from geardyn.dynamics import load_dataset, recompute

    again = recompute(small_run)
    stored = load_dataset(small_run)
    # the same inputs through the same code: identical to the last bit
    assert np.array_equal(again.dte, stored["dte"].values)


@pytest.mark.parametrize("argv, needle", [
    (["stiffness", "--config", "/dev/null"], "is a character device"),
    (["stiffness", "--config", "."], "is a folder"),
    (["stiffness", "--preset", "classic-19-48", "--pits", "."], "is a folder"),
    (["stiffness", "--preset", "../../etc/passwd"], "unknown preset"),
    (["stiffness", "--preset", "a\x00b"], "unknown preset"),
])
def test_special_paths_named_as_what_they_are(capsys, argv, needle):
    refused(capsys, argv, needle)


# --- 3. nothing misread ---------------------------------------------------------------------

@pytest.mark.parametrize("value", ['"3,2 mm"', '"mm"', '"\N{TOOTH} mm"'])
def test_misreadable_face_widths_refused(capsys, tmp_path, value):
    path = config(tmp_path, replaced("face_width", value))
    refused(capsys, ["stiffness", "--config", path], "[pinion]", "face_width=", "not a quantity")


@pytest.mark.parametrize("value, bound", [('"3.2 Mm"', "above the plausible maximum 2000 mm"),
                                          ('"1e300 mm"', "above the plausible maximum"),
                                          ('"1e-6 mm"', "below the plausible minimum 0.1 mm")])
def test_absurd_face_widths_name_the_bound(capsys, tmp_path, value, bound):
    path = config(tmp_path, replaced("face_width", value))
    refused(capsys, ["stiffness", "--config", path], bound)


def test_different_face_widths_warn(capsys, tmp_path):
    path = config(tmp_path, replaced("face_width", '"20 mm"'))
    assert main(["stiffness", "--config", path, "--json"]) == 0
    warnings = json.loads(capsys.readouterr().out)["warnings"]
    assert any("face widths differ: pinion 20 mm, gear 16 mm" in w for w in warnings)


def test_tiny_severity_refused(capsys):
    # ran as healthy without a word before
    refused(capsys, ["stiffness", "--preset", "classic-19-48", "--severity", "1e-300"],
            "below the smallest realisable layout", "give 0 for a healthy tooth")


def test_contact_line_removed_warns(capsys, tmp_path):
    # five touching pits across the 16 mm face: a 99.999 % loss, silently, before
    pits = config(tmp_path, '[[pits]]\nheight = "4 mm"\nrow = 5\nradius = "1.6 mm"\ndepth = "0.5 mm"\n', "p.toml")
    assert main(["stiffness", "--preset", "classic-19-48", "--pits", pits, "--json"]) == 0
    warnings = json.loads(capsys.readouterr().out)["warnings"]
    assert any("of the contact line" in w for w in warnings)


def test_damping_ratio_overflow_warns(classic_dynamics, monkeypatch):
    from geardyn.dynamics.modal import modal_analysis
    from geardyn.errors import GeardynWarning
    from conftest import make_synthetic_model

    pair, params = classic_dynamics
    # a nearly free drive line: the pair of eigenvalues of the soft mode has λa λb = 0 to
    # round-off. Whether that product comes out exactly 0 depends on the LAPACK/BLAS kernel
    # (OpenBLAS's Haswell kernel: 0, an infinite ζ; its Sandybridge kernel: ~1e-17, ζ ≈ 600),
    # so the eigenvalue nearest 0 is set to the 0 it stands for: the overflow path, on any machine
    p = dataclasses.replace(params, input_coupling_stiffness=1e-4, output_coupling_stiffness=1e-4,
                            pinion_bearing_stiffness=1e14, gear_bearing_stiffness=1e14)
    real_eig = np.linalg.eig

    def eig_with_exact_zero(a):
        lam, vec = real_eig(a)
        lam = lam.copy()
        lam[np.argmin(np.abs(lam))] = 0.0
        return lam, vec

    monkeypatch.setattr(np.linalg, "eig", eig_with_exact_zero)
    with pytest.warns(GeardynWarning, match="damping ratio of mode"):
        res = modal_analysis(make_synthetic_model(pair, p))
    assert not np.all(np.isfinite(res.damping_ratios))


# --- 4. nothing lost ------------------------------------------------------------------------

def test_failed_plot_keeps_the_existing_record(capsys, tmp_path, monkeypatch):
    from geardyn.cli import common

    out, plot = tmp_path / "r.nc", tmp_path / "f.png"
    out.write_bytes(b"precious")

    def broken(fig, tmp, path):
        raise OSError(28, "No space left on device", str(tmp))

    monkeypatch.setattr(common, "save_figure", broken)
    refused(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.05",
                     "--out", str(out), "--plot", str(plot)], "No space left on device")
    assert out.read_bytes() == b"precious"  # replaced first, then failed, before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.nc"]


def test_sigterm_in_process_removes_temporaries(capsys, tmp_path, monkeypatch):
    from geardyn.dynamics.results import SimulationResult

    out = tmp_path / "big.nc"
    out.write_bytes(b"precious")
    real_save = SimulationResult.save

    def save_then_terminated(self, path):
        real_save(self, path)  # a complete temporary file exists now
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises long before this ends

    monkeypatch.setattr(SimulationResult, "save", save_then_terminated)
    code = main(["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.05", "--out", str(out)])
    assert code == 128 + signal.SIGTERM
    assert "terminated" in capsys.readouterr().err
    assert out.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.nc"]
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # main restores the handler


def test_sigterm_subprocess_leaves_no_hidden_file(tmp_path):
    # `timeout 5 geardyn simulate ... --out big.nc` left a 15 MB .big.nc.<random>.nc before
    script = textwrap.dedent("""
        import sys, time
        from geardyn.dynamics.results import SimulationResult
        real = SimulationResult.save
        def slow(self, path):
            real(self, path)
            print("writing", flush=True)
            time.sleep(60)
        SimulationResult.save = slow
        from geardyn.cli.main import main
        sys.exit(main(sys.argv[1:]))
    """)
    out = tmp_path / "big.nc"
    proc = subprocess.Popen([sys.executable, "-c", script, "simulate", "--preset", "classic-19-48", "--rpm", "1000",
                             "--duration", "0.05", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path)
    try:
        assert proc.stdout.readline().strip() == "writing"
        assert any(p.name.startswith(".big.nc.") for p in tmp_path.iterdir())  # the temporary
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_undercut_message_gives_the_fix():
    from geardyn.geometry import SpurGear

    with pytest.raises(GeometryError, match=r"17 teeth at 20 deg.*profile_shift >= 0\.006.*at least 18 teeth"):
        SpurGear(17, 2e-3, 10e-3)
    # the suggested shift is enough: x_min = 1 - 17 sin²20°/2 = 0.00569
    assert SpurGear(17, 2e-3, 10e-3, profile_shift=0.006).min_profile_shift < 0.006
    assert SpurGear(18, 2e-3, 10e-3).n_teeth == 18


def test_help_never_splits_a_word(capsys):
    # the --pit example was wrapped as "...,dep" / "th=0.5mm" before
    for command in ("stiffness", "simulate"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        lines = capsys.readouterr().out.splitlines()
        assert any('"tooth=0,height=4mm,z=8mm,radius=1mm,depth=0.5mm[,gear=pinion]";' in line for line in lines)


def test_integer_of_5000_digits(capsys, tmp_path):
    # found by the fuzz suite: tomllib raises a bare ValueError past 4300 digits
    path = config(tmp_path, CLASSIC.replace("n_teeth = 19", "n_teeth = " + "9" * 5000, 1))
    refused(capsys, ["stiffness", "--config", path], "cannot be read")


def test_sigterm_swallowed_by_a_finalizer_still_ends_the_command(capsys, tmp_path, monkeypatch):
    # found by the campaign: a SIGTERM handled inside a weakref callback is printed and dropped
    # by Python; the handler has already removed the temporaries, and main still exits 143
    from geardyn.cli import main as cli_main
    from geardyn.dynamics.results import SimulationResult

    out = tmp_path / "big.nc"
    out.write_bytes(b"precious")
    real_save = SimulationResult.save

    def save_then_swallowed(self, path):
        real_save(self, path)
        try:
            cli_main._raise_terminated(signal.SIGTERM, None)
        except cli_main.Terminated:
            pass  # what a finalizer does with it

    monkeypatch.setattr(SimulationResult, "save", save_then_swallowed)
    code = main(["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.05", "--out", str(out)])
    assert code == 128 + signal.SIGTERM
    assert "terminated" in capsys.readouterr().err
    assert out.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.nc"]
