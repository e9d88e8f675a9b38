"""Benchmark: healthy TVMS, vectorised path against the plain quad reference, same run.

Issue 2 item 10: at 200 samples per mesh period the vectorised implementation must be at least
100x faster than a plain scipy.integrate.quad implementation of the same formulas, with values
equal to 1e-8 relative. Machines are noisy, so both are timed in this run and only the ratio
is meaningful; the fast path is timed as the best of several repetitions, the reference once
(it takes ~0.4 s).

Run: python benchmarks/bench_stiffness.py [--preset NAME] [--samples-per-mesh N] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from geardyn.presets import load_preset
from geardyn.stiffness import mesh_stiffness
from geardyn.stiffness.reference import reference_mesh_stiffness


def best_of(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="classic-19-48")
    ap.add_argument("--samples-per-mesh", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    pair = load_preset(args.preset).pair
    spm = args.samples_per_mesh
    rows = []
    for foundation in (True, False):
        mesh_stiffness(pair, samples_per_mesh=spm, foundation=foundation)  # warm caches
        t_fast, fast = best_of(lambda: mesh_stiffness(pair, samples_per_mesh=spm, foundation=foundation), 20)
        t_ref, ref = best_of(
            lambda: reference_mesh_stiffness(pair, samples_per_mesh=spm, foundation=foundation), 1
        )
        rel = float(np.max(np.abs(fast.k / ref - 1.0)))
        rows.append(
            {
                "foundation": foundation,
                "fast_s": t_fast,
                "quad_reference_s": t_ref,
                "speedup": t_ref / t_fast,
                "max_rel_diff": rel,
                "passes": t_ref / t_fast >= 100 and rel <= 1e-8,
            }
        )
    if args.json:
        print(json.dumps({"preset": args.preset, "samples_per_mesh": spm, "results": rows}))
    else:
        print(f"healthy TVMS, {args.preset}, {spm} samples per mesh period")
        for r in rows:
            print(
                f"  foundation={r['foundation']!s:<5}  fast {r['fast_s'] * 1e3:7.2f} ms  "
                f"quad {r['quad_reference_s'] * 1e3:8.1f} ms  speed-up {r['speedup']:6.0f}x  "
                f"max rel diff {r['max_rel_diff']:.1e}  {'PASS' if r['passes'] else 'FAIL'}"
            )
    return 0 if all(r["passes"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
