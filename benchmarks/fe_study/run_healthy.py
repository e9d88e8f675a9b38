"""Re-run of the healthy study (docs/fe.md): convergence at the 19/48 pitch point, five pairs
x two planes (8 el/module, 9 positions, 100 samples per mesh), PEM straight and trochoid root."""
import time
from geardyn.validation.fe.study import convergence_study, healthy_study, study_pairs, write_csv

t = time.time()
pairs = study_pairs()
conv = convergence_study(pairs["19/48 m3.2"], densities=(4.0, 8.0, 16.0))
for r in conv["rows"]:
    print(r, flush=True)
print({k: v for k, v in conv.items() if k != "rows"}, flush=True)
write_csv([r.__dict__ for r in conv["rows"]], "benchmarks/fe_study/convergence.csv")
print("convergence time", time.time() - t, flush=True)
st = healthy_study(pairs, progress=lambda s: print(s, f"{time.time() - t:.0f} s", flush=True))
write_csv(st.table(), "benchmarks/fe_study/healthy.csv")
write_csv(st.profile_table(), "benchmarks/fe_study/profile_error.csv")
print("total", time.time() - t, st.wall_time_s, flush=True)
