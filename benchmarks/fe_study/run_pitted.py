"""3D pitted cases of docs/fe.md by name (3 positions, 1.5 elements per module, as all cases there).

Run from the repository root, e.g. (the two Table 3 cases run last, logs beside this file):
    nice -n 10 python benchmarks/fe_study/run_pitted.py "depth 0.25 mm" > benchmarks/fe_study/pitted_depth_0p25_mm.log
"""
import json, sys, time
from geardyn.presets import load_preset
from geardyn.validation.fe.pitted_study import pitted_comparison, seed_pit_cases
from geardyn.validation.fe.study import write_csv

pair = load_preset("classic-19-48").pair
cases = seed_pit_cases(pair)
rows, summ = [], []
t = time.time()
for name in sys.argv[1:]:
    c = pitted_comparison(pair, cases[name], n_positions=3, elements_per_module=1.5)
    rows += c.rows(name)
    s = c.summary(); s["case"] = name; s["healthy_dofs"] = c.healthy.n_dofs
    s["healthy_time_s"] = c.healthy.wall_time_s; s["pitted_time_s"] = c.pitted.wall_time_s
    summ.append(s)
    print(name, json.dumps(s), f"elapsed {time.time() - t:.0f} s", flush=True)
    tag = name.replace(" ", "_").replace(".", "p")
    write_csv(rows[-3:], f"benchmarks/fe_study/pitted_{tag}.csv"); write_csv([s], f"benchmarks/fe_study/pitted_summary_{tag}.csv")
