"""Benchmark: full-revolution TVMS of the classic 19/48 pair with each new tooth fault.

Target (issue 20): a cracked full revolution (19 mesh periods × 200 samples per mesh, a root
crack on one pinion tooth) in at most 50 ms, in process. Timed against the healthy revolution
and the pitted one (a row of 4 pits at the pitch point, bench_pitting's first case) in the same
run, so that the ratios survive a loaded machine; CPU time (``time.process_time``) is reported
beside the wall time, best of ``--repeat`` runs each. The other kinds (spall, chip, missing
tooth, wear on one tooth and on all teeth) are timed too. ``--reference`` also times the
quad-based reference (:func:`geardyn.stiffness.reference.reference_mesh_stiffness`) on the
cracked table once and reports the largest relative difference (slow: about a minute).

Run:  python benchmarks/bench_faults.py [--repeat N] [--reference] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings

import numpy as np

from geardyn.errors import GeardynWarning
from geardyn.presets import load_preset
from geardyn.stiffness import mesh_stiffness
from geardyn.stiffness.faults.chip import Chip
from geardyn.stiffness.faults.crack import RootCrack
from geardyn.stiffness.faults.pits import pit_row, pitch_height
from geardyn.stiffness.faults.spall import Spall
from geardyn.stiffness.faults.wear import Wear, wear_on_teeth
from geardyn.stiffness.reference import reference_mesh_stiffness

TARGET_S = 0.050
SPM = 200


def _best(fn, repeat: int) -> tuple[float, float]:
    """Best wall and best CPU time of ``repeat`` calls, s."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--reference", action="store_true", help="also time the quad reference on the cracked table")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    pair = load_preset("classic-19-48").pair
    cases = {
        "healthy (19 mesh periods)": None,
        "row of 4 pits at the pitch point": pit_row(pair, height=pitch_height(pair), n_pits=4, radius=1e-3, depth=0.25e-3),
        "root crack 1 mm at 45 deg": (RootCrack("pinion", 0, 1e-3),),
        "root crack, front 1.5 -> 0 mm over 10 mm": (RootCrack("pinion", 0, 1.5e-3, depth_end=0.0, extent=10e-3),),
        "rectangular spall 2 x 4 x 0.2 mm": (Spall("pinion", 0, pitch_height(pair), 8e-3, 2e-3, 4e-3, 0.2e-3),),
        "tip broken off above 5 mm": (Chip("pinion", 0, 5e-3),),
        "corner chip 3 mm x 6 mm": (Chip("pinion", 0, 4.5e-3, width=6e-3, shape="corner"),),
        "missing tooth": (Chip.missing("pinion", 0),),
        "archard wear 20 um, one tooth": (Wear.on_pair(pair, depth=20e-6),),
        "archard wear 20 um, all 19 teeth": wear_on_teeth(pair, "all", depth=20e-6),
    }
    warnings.simplefilter("ignore", GeardynWarning)  # the missing tooth's zero-contact warning

    def table(faults):
        if faults is None:
            return mesh_stiffness(pair, samples_per_mesh=SPM, n_mesh_cycles=pair.pinion.n_teeth)
        return mesh_stiffness(pair, faults=faults, samples_per_mesh=SPM)

    for faults in cases.values():  # warm up (imports, lazily built rules)
        table(faults)
    out = {"samples_per_mesh": SPM, "n_mesh_cycles": pair.pinion.n_teeth, "target_s": TARGET_S,
           "load_average": os.getloadavg()[0], "cases": {}}
    for label, faults in cases.items():
        wall, cpu = _best(lambda: table(faults), args.repeat)
        out["cases"][label] = {"wall_best_s": wall, "cpu_best_s": cpu}
    ref_cpu = out["cases"]["healthy (19 mesh periods)"]["cpu_best_s"]
    pit_cpu = out["cases"]["row of 4 pits at the pitch point"]["cpu_best_s"]
    for r in out["cases"].values():
        r["cpu_vs_healthy"] = r["cpu_best_s"] / ref_cpu
        r["cpu_vs_pitted"] = r["cpu_best_s"] / pit_cpu
    crack = out["cases"]["root crack 1 mm at 45 deg"]
    crack["within_target"] = crack["cpu_best_s"] <= TARGET_S
    if args.reference:
        faults = cases["root crack 1 mm at 45 deg"]
        k = table(faults).k
        t0 = time.process_time()
        ref = reference_mesh_stiffness(pair, faults=faults, samples_per_mesh=SPM)
        crack["reference_cpu_s"] = time.process_time() - t0
        crack["max_rel_diff"] = float(np.max(np.abs(k - ref) / ref))
    if args.json:
        print(json.dumps(out))
    else:
        print(f"full-revolution TVMS with tooth faults, classic-19-48, {pair.pinion.n_teeth} x {SPM} samples "
              f"(best of {args.repeat}; load average {out['load_average']:.2f}; target {TARGET_S * 1e3:.0f} ms for the crack)")
        for label, r in out["cases"].items():
            print(f"  {label:42s} wall {r['wall_best_s'] * 1e3:6.1f} ms  cpu {r['cpu_best_s'] * 1e3:6.1f} ms  "
                  f"x{r['cpu_vs_healthy']:.2f} healthy  x{r['cpu_vs_pitted']:.2f} pitted")
        if "reference_cpu_s" in crack:
            print(f"  quad reference of the crack: cpu {crack['reference_cpu_s']:.1f} s, "
                  f"max rel diff {crack['max_rel_diff']:.2e}")
        print(f"  crack within target: {'yes' if crack['within_target'] else 'NO'}")
    return 0 if crack["within_target"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
