"""What the everyday commands import (issue 7, item 8: fast start-up).

Structural, not timed: each command runs in a fresh interpreter through a tiny wrapper that
prints the top-level packages in ``sys.modules`` when the command is done. The heavy
libraries stay off the default paths: ``--json`` without ``--out`` needs no pint (the unit
table of geardyn.units answers the presets' spellings), no xarray/pandas/dask (nothing is
written), no h5py/h5netcdf, no matplotlib (no figure), no numba and no scipy (the default
solver is numpy). ``--out run.nc`` writes with h5netcdf directly, so it needs h5py but not
xarray, pandas or dask. ``analyze --json`` of a run file reads its attributes and the one
channel with h5netcdf (no xarray, pandas, dask, pint, no geardyn.dynamics) and needs
scipy.fft but not scipy.signal (a boxcar spectrum). The wall-clock targets are checked by
benchmarks/bench_startup.py.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

_WRAPPER = """
import contextlib, io, json, sys
from geardyn.cli.main import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    code = main(sys.argv[1:])
print(json.dumps({"code": code, "stdout": out.getvalue(),
                  "modules": sorted({m.split('.')[0] for m in sys.modules}), "all_modules": sorted(sys.modules)}))
"""

HEAVY = {"pint", "xarray", "pandas", "dask", "distributed", "h5py", "h5netcdf", "matplotlib", "numba", "scipy",
         "tqdm"}  # tqdm: no progress bar with --json
SIMULATE = ["simulate", "--preset", "classic-19-48", "--severity", "0.5", "--rpm", "3000", "--duration", "0.2"]


def _run(args, cwd) -> tuple[dict, set[str]]:
    done = subprocess.run([sys.executable, "-c", _WRAPPER, *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)  # a hang fails the test instead of stalling CI
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["code"] == 0, done.stderr[-2000:]
    return report, set(report["modules"])


def test_help_imports_no_numpy(tmp_path):
    # --help leaves through argparse's SystemExit; what it needs is the parser with every
    # command's options and help text
    code = ("import sys\nfrom geardyn.cli.main import build_parser\nbuild_parser().format_help()\n"
            "print(sorted({m.split('.')[0] for m in sys.modules}))")
    mods = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          cwd=tmp_path, timeout=120).stdout
    assert "'numpy'" not in mods and not any(f"'{h}'" in mods for h in HEAVY), mods


@pytest.mark.parametrize("args", [
    ["stiffness", "--preset", "classic-19-48", "--json"],
    ["stiffness", "--preset", "seed-table1", "--severity", "0.3", "--json"],
    [*SIMULATE, "--json"],
])
def test_json_commands_import_no_heavy_library(args, tmp_path):
    report, modules = _run(args, tmp_path)
    assert json.loads(report["stdout"])  # the command did its work: one JSON object
    assert not modules & HEAVY, sorted(modules & HEAVY)


def test_a_command_builds_only_its_own_parser(tmp_path):
    report, _ = _run([*SIMULATE, "--json"], tmp_path)
    commands = {m for m in report["all_modules"] if m.startswith("geardyn.cli.") and m.endswith("_cmd")}
    assert commands == {"geardyn.cli.simulate_cmd"}, sorted(commands)
    from geardyn.cli.main import _COMMANDS, build_parser

    assert len(build_parser()._subparsers._group_actions[0].choices) == len(_COMMANDS)  # --help: all of them
    assert list(build_parser("frequency-response")._subparsers._group_actions[0].choices) == ["frequency-response"]
    assert len(build_parser("nope")._subparsers._group_actions[0].choices) == len(_COMMANDS)  # argparse words it


def test_simulate_json_is_the_steady_numpy_path(tmp_path):
    # the import check above is only meaningful on the default solver path
    report, _ = _run([*SIMULATE, "--json"], tmp_path)
    assert json.loads(report["stdout"])["solver"] == "steady"


def test_netcdf_output_imports_h5netcdf_but_not_xarray(tmp_path):
    report, modules = _run([*SIMULATE, "--json", "--out", "run.nc"], tmp_path)
    assert (tmp_path / "run.nc").is_file()
    assert "h5netcdf" in modules
    assert not modules & {"xarray", "pandas", "dask", "distributed", "pint", "matplotlib", "numba", "scipy"}, \
        sorted(modules & HEAVY)


def test_analyze_json_of_a_run_reads_one_channel_without_xarray(tmp_path):
    _run([*SIMULATE, "--json", "--out", "run.nc"], tmp_path)
    report, modules = _run(["analyze", "run.nc", "--json"], tmp_path)
    assert json.loads(report["stdout"])["records"][0]["channel"] == "dte"  # the work was done
    assert not modules & {"xarray", "pandas", "dask", "distributed", "pint", "matplotlib", "numba", "tqdm"}, \
        sorted(modules & HEAVY)
    everything = set(report["all_modules"])
    assert "h5netcdf" in modules and "scipy.fft" in everything
    assert not everything & {"scipy.signal", "scipy.stats", "geardyn.dynamics", "geardyn.stiffness"}, \
        sorted(everything & {"scipy.signal", "scipy.stats", "geardyn.dynamics", "geardyn.stiffness"})


_BLAS_REPORT = """
import os
{before}
import geardyn.cli.main as m  # imports no numpy (see test_help_imports_no_numpy)
m._single_threaded_blas()  # what main() does first
print(os.environ.get("OPENBLAS_NUM_THREADS"), os.environ.get("OMP_NUM_THREADS"))
"""


@pytest.mark.parametrize("before, env, expected", [
    ("", {}, "1 1"),  # a fresh geardyn process: one BLAS thread
    ("", {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "3"}, "2 3"),  # the user's choice stays
    ("import numpy", {}, "None None"),  # numpy already loaded: the caller's process is left alone
])
def test_blas_threads_set_only_for_a_fresh_command_process(before, env, expected, tmp_path):
    import os

    base = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    done = subprocess.run([sys.executable, "-c", _BLAS_REPORT.format(before=before)], capture_output=True, text=True,
                          env={**base, **env}, cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == expected.split()
