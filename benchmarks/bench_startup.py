"""Benchmark: whole-process times of the command line, from a fresh install.

Plain script, outside the test run:

    python benchmarks/bench_startup.py                 # builds a fresh venv (pip install .)
    python benchmarks/bench_startup.py --venv .venv    # times an existing environment
    python benchmarks/bench_startup.py --venv .venv --reference /tmp/old/src   # and against older code

It creates a virtual environment in a temporary folder and runs ``pip install`` of this
repository into it (not editable: what a user gets), then times whole ``geardyn`` processes
in a fresh working folder, in this order:

1. the very first ``geardyn simulate`` after the install (first run: nothing cached yet);
2. ``geardyn --help`` (median of 5);
3. ``geardyn stiffness --preset classic-19-48 --json`` (median of 3);
4. ``geardyn simulate --preset classic-19-48 --severity 0.5 --rpm 3000 --duration 10 --json``
   (median of 3; later runs);
5. the same with ``--out run.nc`` (median of 3): a 950,000-sample run file;
6. the first ``geardyn analyze run.nc --json`` of that file (the first run of the analysis
   code after the install), then the median of 3 more.

Each figure is compared with its target (issue 7: 3 s first simulate, 0.6 s stiffness, 2 s
with ``--out``; issue 17: 0.1 s ``--help``, 0.3 s ``simulate --json``, 1 s ``analyze``, on a
2-core machine) and each output is checked (one JSON object; the mean mesh force equals
T_m/r_b1 to 1e-6; the NetCDF file opens and holds the record; every analyze run prints the
same indicators). The load average is stated before and after, and the CPU time (user +
sys) of each process beside its wall time. The script exits with status 1 if a target is
missed or an output is wrong. The cost of building the pint registry is reported
separately (``geardyn.units._registry()`` in its own process): the commands above do not pay
it (their units are in ``geardyn.units.FAST_UNITS``), a unit outside that table does.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SIMULATE = ["simulate", "--preset", "classic-19-48", "--severity", "0.5", "--rpm", "3000", "--duration", "10",
            "--json"]
TARGETS = {  # s, whole process
    "first simulate (fresh install)": 3.0,
    "geardyn --help": 0.1,
    "stiffness --json": 0.6,
    "simulate --json": 0.3,
    "simulate --json --out run.nc": 2.0,
    "first analyze run.nc --json": 1.0,
    "analyze run.nc --json": 1.0,
}


CPU: dict[str, float] = {}  # label -> CPU time (user + sys) of the process, s


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(cmd, cwd, label=None, env=None) -> tuple[float, subprocess.CompletedProcess]:
    c0, t0 = _cpu(), time.perf_counter()
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    if label is not None:
        CPU.setdefault(label, cpu)
        CPU[label] = min(CPU[label], cpu)
    return wall, done


def median_time(cmd, cwd, n, label, env=None) -> tuple[float, subprocess.CompletedProcess]:
    runs = [timed(cmd, cwd, label, env) for _ in range(n)]
    return statistics.median(t for t, _ in runs), runs[-1][1]


def check_simulate(done, problems, label) -> None:
    if done.returncode != 0:
        problems.append(f"{label}: exit {done.returncode}: {done.stderr.strip()[-300:]}")
        return
    lines = [line for line in done.stdout.splitlines() if line.strip()]
    if len(lines) != 1:
        problems.append(f"{label}: {len(lines)} lines on stdout, expected one JSON object")
        return
    data = json.loads(lines[0])
    # classic-19-48: T_m = 20 N m, r_b1 = 19 * 3.2 mm / 2 * cos 20 deg
    import math

    expected = 20.0 / (19 * 3.2e-3 / 2 * math.cos(math.radians(20.0)))
    err = abs(data["mean_mesh_force_N"] / expected - 1.0)
    if err > 1e-6:
        problems.append(f"{label}: mean mesh force off by {err:.2e} relative (limit 1e-6)")
    if data.get("solver") != "steady" or data.get("n_samples", 0) < 900_000:
        problems.append(f"{label}: unexpected solver/record {data.get('solver')}, {data.get('n_samples')}")


def check_analyze(done, problems, label):
    """The indicators of one analyze --json (None when the output is wrong)."""
    if done.returncode != 0:
        problems.append(f"{label}: exit {done.returncode}: {done.stderr.strip()[-300:]}")
        return None
    lines = [line for line in done.stdout.splitlines() if line.strip()]
    if len(lines) != 1:
        problems.append(f"{label}: {len(lines)} lines on stdout, expected one JSON object")
        return None
    record = json.loads(lines[0])["records"][0]
    if record.get("channel") != "dte" or "kurtosis" not in record:
        problems.append(f"{label}: no dte record with indicators")
    return {k: v for k, v in record.items() if k != "wall_time_s"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--venv", type=Path, help="time this environment instead of building a fresh one")
    ap.add_argument("--keep", action="store_true", help="keep the temporary venv")
    ap.add_argument("--reference", type=Path, metavar="SRC",
                    help="also time simulate and analyze with this source tree first on PYTHONPATH (e.g. an "
                    "earlier commit's src/ from `git archive`), interleaved with the runs above, and print "
                    "the CPU ratios")
    args = ap.parse_args()
    problems: list[str] = []
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="geardyn-bench-") as tmp:
        tmp = Path(tmp)
        if args.venv is None:
            venv = tmp / "venv"
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
            subprocess.run([str(venv / "bin" / "pip"), "install", "-q", str(REPO)], check=True)
            print(f"fresh venv with `pip install .`: {time.perf_counter() - t0:.1f} s")
        else:
            venv = args.venv.resolve()
            print(f"existing environment {venv} (the first-run figure is then not a first run)")
        exe = str(venv / "bin" / "geardyn")
        py = str(venv / "bin" / "python")
        work = tmp / "work"
        work.mkdir()
        env_note = f"python {sys.version.split()[0]}, {os.cpu_count()} cores"
        results = {}
        t, done = timed([exe, *SIMULATE], work, "first simulate (fresh install)")
        results["first simulate (fresh install)"] = t
        check_simulate(done, problems, "first simulate")
        t, done = median_time([exe, "--help"], work, 5, "geardyn --help")
        results["geardyn --help"] = t
        if done.returncode != 0 or "simulate" not in done.stdout:
            problems.append("geardyn --help: no command list")
        t, done = median_time([exe, "stiffness", "--preset", "classic-19-48", "--json"], work, 3,
                              "stiffness --json")
        results["stiffness --json"] = t
        if done.returncode != 0 or "k_mean_N_per_m" not in done.stdout:
            problems.append(f"stiffness --json: exit {done.returncode} or no k_mean_N_per_m")
        t, done = median_time([exe, *SIMULATE], work, 3, "simulate --json")
        results["simulate --json"] = t
        check_simulate(done, problems, "simulate --json")
        out = work / "run.nc"
        t, done = median_time([exe, *SIMULATE, "--out", str(out)], work, 3,
                              "simulate --json --out run.nc")
        results["simulate --json --out run.nc"] = t
        check_simulate(done, problems, "simulate --out")
        if not out.is_file():
            problems.append("simulate --out: no run.nc written")
        else:
            chk = subprocess.run([py, "-c", "import sys; from geardyn.dynamics import load_dataset; "
                                  "ds = load_dataset(sys.argv[1]); print(ds.sizes['time'])", str(out)],
                                 capture_output=True, text=True)
            if chk.returncode != 0 or int(chk.stdout.strip() or 0) < 900_000:
                problems.append(f"run.nc does not load as a full record: {chk.stderr.strip()[-200:]}")
            analyze = [exe, "analyze", str(out), "--json"]
            t, done = timed(analyze, work, "first analyze run.nc --json")
            results["first analyze run.nc --json"] = t
            first = check_analyze(done, problems, "first analyze")
            t, done = median_time(analyze, work, 3, "analyze run.nc --json")
            results["analyze run.nc --json"] = t
            if check_analyze(done, problems, "analyze") != first:
                problems.append("analyze: the indicators differ between runs")
        ratios = []
        if args.reference is not None and out.is_file():
            ref_env = {**os.environ, "PYTHONPATH": str(args.reference.resolve())}
            # byte-compiled first, as the installed tree is (pip install compiles): else, with
            # PYTHONDONTWRITEBYTECODE set, every reference run would compile its sources
            subprocess.run([py, "-m", "compileall", "-q", str(args.reference.resolve())], check=True)
            for label, cmd in (("simulate --json", [exe, *SIMULATE]),
                               ("analyze run.nc --json", [exe, "analyze", str(out), "--json"])):
                for _ in range(3):  # interleaved: the same load for both
                    timed(cmd, work, f"{label} [reference]", ref_env)
                    timed(cmd, work, f"{label} [this tree]")
                ratios.append((label, CPU[f"{label} [reference]"], CPU[f"{label} [this tree]"]))
        t_pint, _ = timed([py, "-c", "from geardyn.units import _registry; _registry()"], work, "pint")
        t_bare, _ = timed([py, "-c", "import geardyn.units"], work, "bare")
        if args.keep and args.venv is None:
            keep = Path(tempfile.mkdtemp(prefix="geardyn-venv-"))
            os.rename(venv, keep / "venv")
            print(f"venv kept at {keep / 'venv'}")
    load = os.getloadavg()
    print(f"\nwhole-process wall times ({env_note}, load average {load_before[0]:.1f} before and "
          f"{load[0]:.1f} after (1 min), {load[1]:.1f} (5 min); CPU = user + sys of the process, the least "
          "of its runs, which other jobs on the machine inflate less than the wall time):")
    for label, t in results.items():
        target = TARGETS[label]
        mark = "ok" if t <= target else "MISSED"
        print(f"  {label:32s} {t:6.3f} s wall  {CPU[label]:6.3f} s CPU   target <= {target:g} s   {mark}")
        if t > target:
            problems.append(f"{label}: {t:.3f} s > {target:g} s")
    print(f"  pint registry build in its own process: {t_pint - t_bare:.3f} s wall, "
          f"{CPU['pint'] - CPU['bare']:.3f} s CPU (paid only by a command with a unit outside "
          "geardyn.units.FAST_UNITS)")
    for label, ref, now in ratios:
        print(f"  {label:32s} reference {ref:6.3f} s CPU, this tree {now:6.3f} s CPU: {ref / now:.2f}x "
              "(least of 3 interleaved runs)")
    if problems:
        print("\nFAILED:\n  " + "\n  ".join(problems))
        return 1
    print("\nall targets met, outputs checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
