"""Every command's --json object has exactly the keys docs/json.md documents.

The schema is read from the tables of docs/json.md (one table per command, and one per kind
of list entry); each command is run in-process on small inputs, healthy, at severity 0 and
pitted, so that a key present for one input and missing for another fails the test.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from conftest import cli_json

DOC = (Path(__file__).resolve().parents[1] / "docs" / "json.md").read_text(encoding="utf-8")


def _sections() -> dict[str, str]:
    parts = re.split(r"^## ", DOC, flags=re.M)[1:]
    return {p.splitlines()[0].strip(): p for p in parts}


def _keys(table_text: str) -> tuple[set[str], set[str]]:
    """(required, optional) keys of the first markdown table in ``table_text``."""
    required, optional = set(), set()
    started = False
    for line in table_text.splitlines():
        if started and not line.startswith("|"):
            break  # the end of the first table
        started = started or line.startswith("|")
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        names = re.findall(r"`([^`]+)`", cells[0])
        (optional if "*optional*" in line else required).update(names)
    return required, optional


def command_keys(command: str) -> tuple[set[str], set[str]]:
    return _keys(_sections()[f"`geardyn {command} --json`"])


def entry_keys(name: str) -> set[str]:
    text = _sections()["Entries of the lists"]
    block = text.split(f"`{name}` (", 1)[1]
    block = block.split("\n\n", 2)[1]  # the table after the caption
    return _keys(block)[0]


def check(obj: dict, command: str, present: set[str] = frozenset()) -> None:
    """``obj`` has every required key, the optional ones in ``present``, and nothing else; a
    documented name with ``*`` (fe's per-plane keys) is a pattern that must match a key."""
    import fnmatch

    required, optional = command_keys(command)
    patterns = {k for k in required | optional if "*" in k}
    required, optional = required - patterns, optional - patterns
    assert optional >= present
    keys = {k for k in obj if not any(fnmatch.fnmatchcase(k, p) for p in patterns)}
    assert keys == required | present, (keys ^ (required | present))
    for p in patterns & _keys(_sections()[f"`geardyn {command} --json`"])[0]:
        assert any(fnmatch.fnmatchcase(k, p) for k in obj), p


SPM = ["--samples-per-mesh", "24"]


def test_presets(capsys):
    check(cli_json(capsys, ["presets", "--json"]), "presets")
    check(cli_json(capsys, ["presets", "show", "seed-table1", "--json"]), "presets show")


@pytest.mark.parametrize("faults", [[], ["--severity", "0"], ["--severity", "20%"],
                                    ["--pit", "tooth=2,phase=0.5,radius=0.5mm,depth=0.1mm,gear=gear"]],
                         ids=["healthy", "severity0", "severity20", "gear-pit"])
def test_stiffness(capsys, tmp_path, faults):
    out = cli_json(capsys, ["stiffness", "--preset", "classic-19-48", *SPM, *faults, "--json"])
    check(out, "stiffness")
    if out["n_faults"]:
        assert {tuple(sorted(e)) for e in out["faults"]} == {tuple(sorted(entry_keys("faults")))}
        assert all(set(e) == entry_keys("damaged_teeth") for e in out["damaged_teeth"])
        assert all(set(e) == entry_keys("fault_sources") for e in out["fault_sources"])
    else:
        assert out["max_loss_percent"] == 0 and out["mean_loss_percent"] == 0 and out["damaged_teeth"] == []


def test_stiffness_optional_keys(capsys, tmp_path):
    out = cli_json(capsys, ["stiffness", "--preset", "classic-19-48", *SPM, "--out", str(tmp_path / "k.nc"),
                            "--plot", str(tmp_path / "k.png"), "--json"])
    check(out, "stiffness", {"out", "plot"})


@pytest.mark.parametrize("faults", [[], ["--severity", "0"], ["--severity", "20%"]],
                         ids=["healthy", "severity0", "severity20"])
def test_modes(capsys, faults):
    out = cli_json(capsys, ["modes", "--preset", "classic-19-48", *faults, "--json"])
    check(out, "modes")
    assert all(set(e) == entry_keys("critical_speeds") for e in out["critical_speeds"])
    for mode in range(5):  # kinetic-energy shares of a mass-normalised mode add up to 1 (round-off)
        assert sum(v[mode] for v in out["energy_shares"].values()) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("faults", [[], ["--severity", "0"], ["--severity", "20%"]],
                         ids=["healthy", "severity0", "severity20"])
def test_simulate(capsys, tmp_path, faults):
    argv = ["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.02", *SPM, *faults, "--json"]
    check(cli_json(capsys, argv), "simulate")


def test_simulate_optional_keys(capsys, tmp_path):
    argv = ["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.02", *SPM,
            "--out", str(tmp_path / "r.nc"), "--plot", str(tmp_path / "r.png"), "--json"]
    check(cli_json(capsys, argv), "simulate", {"out", "plot"})


def test_analyze(capsys, tmp_path):
    run = tmp_path / "run.nc"
    cli_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "1500", "--duration", "0.05", *SPM,
                      "--severity", "10%", "--out", str(run), "--json"])
    out = cli_json(capsys, ["analyze", str(run), str(run), "--json"])
    check(out, "analyze")
    rec_keys = entry_keys("records")
    for rec in out["records"]:
        assert set(rec) == rec_keys, set(rec) ^ rec_keys
        assert all(set(e) == entry_keys("sidebands") for e in rec["sidebands"])


def test_paper_summary(quick_paper):
    """The keys of ``geardyn paper --json``: the command's own four, the report's summary and
    ``warnings`` (from the session's quick report, which tests/test_paper.py builds anyway)."""
    keys = {"out", "report", "wall_time_s", "files", "warnings"} | set(quick_paper.summary)
    check(dict.fromkeys(keys), "paper")


@pytest.mark.slow  # geardyn paper --quick takes ~40-60 s
def test_paper(capsys, tmp_path, request):
    if "slow" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("the whole command runs with -m slow; test_paper_summary checks its keys by default")
    check(cli_json(capsys, ["paper", "--quick", "--out", str(tmp_path / "paper"), "--json"]), "paper")


def test_sweep(capsys, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text('[sweep]\nkind = "ishigami"\n[grid]\nx1 = [0.1, 0.2]\nx2 = [0.3]\nx3 = [0.5]\n', encoding="utf-8")
    check(cli_json(capsys, ["sweep", str(spec), "--executor", "serial", "--json"]), "sweep")


def test_sweep_with_records_and_store(capsys, tmp_path):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))  # sweep_helpers
    spec = tmp_path / "spec.toml"
    spec.write_text('[sweep]\nkind = "sweep_helpers:wave"\n[fixed]\nn = 10\n[grid]\nx = [0.1, 0.2]\n', encoding="utf-8")
    out = cli_json(capsys, ["sweep", str(spec), "--executor", "serial", "--records", "--out", str(tmp_path / "o"),
                            "--json"])
    check(out, "sweep", present={"n_failed_total"})
    assert out["record_bytes"] == 2 * 2 * 10 * 8


def _slow_only(request):
    if "slow" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("runs with -m slow")


@pytest.mark.slow  # ~15 s on the 2-core machine
def test_sensitivity(capsys, request):
    _slow_only(request)
    check(cli_json(capsys, ["sensitivity", "--preset", "classic-19-48", "--rpm-range", "1000:1000:500",
                            "--extra-rpm", "", "--severity", "0", "--executor", "serial", "--json"]), "sensitivity")


@pytest.mark.slow  # ~15 s with a coarse 2D mesh; needs the fe extra
def test_fe(capsys, request):
    _slow_only(request)
    pytest.importorskip("skfem")
    from test_fe import _expand_planes  # json.md writes the per-plane keys once as {plane}_...

    check(_expand_planes(cli_json(capsys, ["fe", "--preset", "classic-19-48", "--plane", "stress",
                                           "--elements-per-module", "4", "--json"])), "fe")


def test_every_command_is_documented():
    from geardyn.cli.main import _COMMANDS

    documented = {name.split()[1] for name in _sections() if name.startswith("`geardyn ")}
    assert documented == {c.removesuffix("_cmd").replace("_", "-") for c in _COMMANDS}


def test_mean_stiffness_has_one_key_everywhere(capsys):
    """One quantity, one key: the mean mesh stiffness is k_mean_N_per_m in every command, same value."""
    st = cli_json(capsys, ["stiffness", "--preset", "classic-19-48", *SPM, "--severity", "20%", "--json"])
    mo = cli_json(capsys, ["modes", "--preset", "classic-19-48", "--severity", "20%", "--json"])
    si = cli_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.02", *SPM,
                           "--severity", "20%", "--json"])
    from geardyn.presets import load_preset
    from geardyn.stiffness.faults.registry import FaultSet, severity_source
    from geardyn.stiffness.mesh import stiffness_from_config

    assert st["k_mean_N_per_m"] == si["k_mean_N_per_m"]  # the same table (samples_per_mesh 24), same mean
    cfg = load_preset("classic-19-48")
    faults = FaultSet.combine([severity_source(cfg.pair, "20%")], cfg.pair)
    assert mo["k_mean_N_per_m"] == stiffness_from_config(cfg, faults=faults).mean  # modes: the default 200 per mesh
    for obj in (st, mo, si):
        assert not [k for k in obj if "stiffness_N_per_m" in k]  # the old names are gone
