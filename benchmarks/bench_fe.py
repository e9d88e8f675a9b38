"""Benchmark: cost of the FE cross-check (degrees of freedom, seconds), with accuracy checks.

2D: the tooth compliance of the classic 19/48 pinion at the pitch point on three meshes (4, 8
and 16 elements per module): dofs and the wall time of each stage (gmsh mesh, assembly,
SuperLU factorisation, solve). Accuracy check: the finest two meshes agree to 0.2 %, and the
manufactured cantilever reproduces Timoshenko's tip deflection to 1e-5.
3D: one pitted tooth (the seed's pitch row) solved with the direct solver (the reference)
and with AMG-preconditioned CG (the default for 3D): dofs, times, and agreement to 1e-5 (CG stops at a 1e-9 residual).
For scale, the PEM mesh-stiffness table of the same pair (200 samples per mesh, both root
models) is timed in the same run.
Exits non-zero when an accuracy check fails.

``--quick``: 2D on 4 and 8 elements per module only (check: they agree to 2 %, measured
0.9 %), 3D at 1.5 elements per module (the pitted study's density); about a minute.

Run: python benchmarks/bench_fe.py [--json] [--no-3d] [--quick]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from geardyn.presets import load_preset
from geardyn.stiffness.faults.pits import pit_row, pitch_height
from geardyn.validation.fe.checks import cantilever_check
from geardyn.validation.fe.pitted3d import pitted_tooth_compliance
from geardyn.validation.fe.tooth2d import hertz_half_width, tooth_compliance_fe


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-3d", action="store_true")
    ap.add_argument("--quick", action="store_true", help="coarser meshes (about a minute)")
    args = ap.parse_args(argv)
    from geardyn.stiffness import mesh_stiffness
    pair = load_preset("classic-19-48").pair
    s = np.array([pair.pitch_point])
    b = hertz_half_width(pair, s)
    xi = pair.pinion_roll(s)
    out = {"2d": [], "quick": bool(args.quick)}
    mesh_stiffness(pair)  # warm-up (imports, cached quadrature rules): not timed
    for root in ("straight", "trochoid"):
        t0 = time.perf_counter()
        mesh_stiffness(pair, root=root)
        out[f"pem_{root}_wall_time_s"] = time.perf_counter() - t0
    densities = (4, 8) if args.quick else (4, 8, 16)
    for epm in densities:
        r = tooth_compliance_fe(pair.pinion, xi, half_width=b, elements_per_module=epm)
        out["2d"].append({"elements_per_module": epm, "n_dofs": r.n_dofs, "mesh_s": r.mesh_time_s,
                          "assembly_s": r.assembly_time_s, "factor_s": r.factor_time_s, "solve_s": r.solve_time_s,
                          "wall_time_s": r.wall_time_s, "compliance_m_per_N": float(r.compliance[0])})
    c = [row["compliance_m_per_N"] for row in out["2d"]]
    # finest two: 0.05 % measured at 8/16 (docs/fe.md), 0.9 % at 4/8
    out["2d_finest_two_difference"] = abs(c[-1] / c[-2] - 1)
    ok = out["2d_finest_two_difference"] < (2e-2 if args.quick else 2e-3)
    cant = cantilever_check(8)
    ok &= cant.quantity_error < 1e-5
    out["cantilever_tip_error"] = cant.quantity_error
    if not args.no_3d:
        pits = pit_row(pair, height=pitch_height(pair), n_pits=4, radius=0.5e-3, depth=0.25e-3)
        res = {}
        for solver in ("direct", "amg"):
            t0 = time.perf_counter()
            r = pitted_tooth_compliance(pair.pinion, xi, pits=pits, half_width=b,
                                        elements_per_module=1.5 if args.quick else 2.0, solver=solver)
            res[solver] = r
            out[f"3d_{solver}"] = {"n_dofs": r.n_dofs, "mesh_s": r.mesh_time_s, "assembly_s": r.assembly_time_s,
                                   "factor_s": r.factor_time_s, "solve_s": r.solve_time_s,
                                   "wall_time_s": time.perf_counter() - t0, "compliance_m_per_N": float(r.compliance[0])}
        agree = abs(res["amg"].compliance[0] / res["direct"].compliance[0] - 1)
        out["3d_amg_vs_direct"] = agree
        out["3d_amg_over_direct_time"] = out["3d_amg"]["wall_time_s"] / out["3d_direct"]["wall_time_s"]
        ok &= agree < 1e-5
    out["ok"] = bool(ok)
    if args.json:
        print(json.dumps(out))
    else:
        for row in out["2d"]:
            print(f"2D {row['elements_per_module']:>2} el/module: {row['n_dofs']:>6} dofs, mesh {row['mesh_s']:.2f} s, "
                  f"assembly {row['assembly_s']:.2f} s, factor {row['factor_s']:.2f} s, solve {row['solve_s']:.3f} s, "
                  f"c = {row['compliance_m_per_N']:.5e} m/N")
        for solver in ("direct", "amg"):
            if f"3d_{solver}" in out:
                r = out[f"3d_{solver}"]
                print(f"3D {solver:>6}: {r['n_dofs']} dofs, mesh {r['mesh_s']:.1f} s, factor/setup {r['factor_s']:.1f} s, "
                      f"solve {r['solve_s']:.1f} s, total {r['wall_time_s']:.1f} s")
        if "3d_amg_vs_direct" in out:
            print(f"3D AMG vs direct: compliance {out['3d_amg_vs_direct']:.1e} apart, time ratio "
                  f"{out['3d_amg_over_direct_time']:.2f}")
        print(f"PEM table (200 samples/mesh): {out['pem_straight_wall_time_s'] * 1e3:.1f} ms straight root, "
              f"{out['pem_trochoid_wall_time_s'] * 1e3:.1f} ms trochoid root")
        print("accuracy checks:", "pass" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
