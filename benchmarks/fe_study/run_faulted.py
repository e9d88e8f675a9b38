"""2D cracked and chipped pinion tooth 0 of classic-19-48: FE against the PEM (docs/fe.md).

Crack 45 deg from the root at q = 0.5, 1, 2, 3 mm, placed at the PEM's tip ("tip") and at
length q from the rack-cut surface ("surface"); flat chips at 0.6 and 0.8 of the tip height;
9 contact positions along the path, 8 elements per module, plane stress; and the mesh
convergence of the 1 mm crack (4 / 8 / 16 elements per module, 3 positions).

Run from the repository root:
    nice -n 10 python benchmarks/fe_study/run_faulted.py > benchmarks/fe_study/faulted.log
"""
import os, sys, time

from geardyn.presets import load_preset
from geardyn.stiffness.faults.crack import RootCrack
from geardyn.validation.fe.faulted2d import faulted_study, faulted_tooth_fe
from geardyn.validation.fe.study import write_csv

pair = load_preset("classic-19-48").pair
t0, c0 = time.time(), time.process_time()
print(f"load average at start: {os.getloadavg()}", flush=True)
study = faulted_study(pair, progress=lambda s: print(s, f"elapsed {time.time() - t0:.0f} s", flush=True))
rows = [r for name, res in study.items() for r in res.rows(name)]
write_csv(rows, "benchmarks/fe_study/faulted.csv")
conv = []
for anchor in ("tip", "surface"):
    for d in (4.0, 8.0, 16.0):
        res = faulted_tooth_fe(pair, RootCrack("pinion", 0, 1e-3), n_positions=3, elements_per_module=d, anchor=anchor)
        for r in res.rows(f"crack 1 mm, {anchor}, {d:g} el/module"):
            conv.append({"elements_per_module": d, **r})
write_csv(conv, "benchmarks/fe_study/faulted_convergence.csv")
for name, res in study.items():
    print(f"{name}: dofs {res.n_dofs}, FE crack length {res.fe_crack_length_m * 1e3:.3g} mm, "
          f"min opening ratio {res.min_opening_ratio:.3g}, wall {res.wall_time_s:.1f} s")
    for j in range(res.roll.size):
        print(f"  r = {res.radius[j] * 1e3:.2f} mm: FE {res.fe_healthy[j]:.4g} -> {res.fe_faulted[j]:.4g} "
              f"({res.fe_increase_percent[j]:+.2f} %), PEM {res.pem_healthy[j]:.4g} -> {res.pem_faulted[j]:.4g} "
              f"({res.pem_increase_percent[j]:+.2f} %)")
print(f"total wall {time.time() - t0:.0f} s, CPU {time.process_time() - c0:.0f} s, load average at end {os.getloadavg()}")
