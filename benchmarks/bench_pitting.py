"""Benchmark: a pitted full-revolution TVMS of the classic 19/48 pair.

Target (issue 3): 19 mesh periods × 200 samples per mesh with pits on one pinion tooth in at
most 50 ms (best of several runs). The same table from the quad-based reference
(:func:`geardyn.stiffness.reference.reference_mesh_stiffness`, adaptive quad at every contact
position) is timed once in the same run, and both the speed ratio and the largest relative
difference of the values are reported.

Run:  python benchmarks/bench_pitting.py [--repeat N] [--json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from geardyn.presets import load_preset
from geardyn.stiffness import mesh_stiffness
from geardyn.stiffness.faults.pits import pit_row
from geardyn.stiffness.seed_cases import pitch_height
from geardyn.stiffness.faults.severity import severity_layout
from geardyn.stiffness.reference import reference_mesh_stiffness

TARGET_S = 0.050
SPM = 200


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    pair = load_preset("classic-19-48").pair
    cases = {
        "row of 4 pits at the pitch point": pit_row(pair, height=pitch_height(pair), n_pits=4, radius=1e-3, depth=0.25e-3),
        "severity 25% (12 pits)": severity_layout(pair, 0.25),
        "severity 50% (23 pits)": severity_layout(pair, 0.50),
    }
    mesh_stiffness(pair, faults=next(iter(cases.values())))  # warm up (imports, lazily built rules)
    out = {"samples_per_mesh": SPM, "n_mesh_cycles": pair.pinion.n_teeth, "target_s": TARGET_S, "cases": {}}
    for label, pits in cases.items():
        fast = _best(lambda: mesh_stiffness(pair, faults=pits, samples_per_mesh=SPM), args.repeat)
        k = mesh_stiffness(pair, faults=pits, samples_per_mesh=SPM).k
        t0 = time.perf_counter()
        ref = reference_mesh_stiffness(pair, faults=pits, samples_per_mesh=SPM)
        t_ref = time.perf_counter() - t0
        out["cases"][label] = {
            "n_pits": len(pits),
            "fast_best_s": fast,
            "reference_s": t_ref,
            "speedup": t_ref / fast,
            "max_rel_diff": float(np.max(np.abs(k - ref) / ref)),
            "within_target": fast <= TARGET_S,
        }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"pitted full-revolution TVMS, classic-19-48, {pair.pinion.n_teeth} x {SPM} samples "
              f"(best of {args.repeat}; target {TARGET_S * 1e3:.0f} ms)")
        for label, r in out["cases"].items():
            print(f"  {label:34s} {r['fast_best_s'] * 1e3:7.1f} ms   quad reference {r['reference_s']:6.2f} s "
                  f"(x{r['speedup']:.0f})   max rel diff {r['max_rel_diff']:.2e}"
                  f"   {'ok' if r['within_target'] else 'SLOWER THAN TARGET'}")
    return 0 if all(r["within_target"] for r in out["cases"].values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
