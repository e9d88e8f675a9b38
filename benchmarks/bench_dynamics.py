"""Benchmark: the fast solvers against scipy's RK45 (the seed's ode45), like for like.

Plain script, outside the test run:

    python benchmarks/bench_dynamics.py [--preset classic-19-48] [--severity 50%] [--rpm 3000 100]

For each speed, on the pitted pair (table over one pinion revolution):

* **march vs RK45 over the same record**: both integrate the same span (default two
  revolutions of the damaged gear) from the same state (the periodic orbit's first sample);
  the ratio of their times is a like-for-like speed-up. RK45 runs at rtol 1e-8 (atol scaled
  per component), accurate to ~1e-8 here.
* **steady, tiling stated**: the default path (``auto`` = steady) for a ``--duration`` record
  (10 s): it computes one stiffness period and tiles it, so its cost hardly grows with the
  record and a ratio against RK45 extrapolated to the record (RK45's cost per simulated
  second is constant) grows with the record length; it is printed as such.
* **whole process**: ``geardyn simulate`` for the same run, started as a new process.

Accuracy checks (exit status 1 if one fails): the march and the steady state agree with RK45
over the common span to 1e-6 relative RMS of the DTE, and the steady summary's mean mesh
force equals T_m/r_b1 to 1e-6.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np


def rel_rms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="classic-19-48")
    ap.add_argument("--severity", default="50%")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--ref-span", type=float, default=None, help="common march/RK45 span, s (default: 2 revolutions)")
    ap.add_argument("--rpm", type=float, nargs="*", default=[3000.0, 100.0])
    args = ap.parse_args()

    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config
    from geardyn.presets import load_preset
    from geardyn.stiffness.faults.severity import parse_severity, severity_layout

    cfg = load_preset(args.preset)
    pits = severity_layout(cfg.pair, parse_severity(args.severity), gear="pinion", tooth=0)
    model = model_from_config(cfg, faults=pits, toml_text=cfg.text)
    expected_force = model.params.input_torque / model.pinion_base_radius
    failed = []
    print(f"{args.preset}, {len(pits)} pits ({args.severity}), table over {model.n_mesh_cycles} mesh cycles")
    for rpm in args.rpm:
        w = rpm * math.pi / 30
        times = []
        for _ in range(3):  # median of 3, without tracemalloc (it slows every numpy allocation)
            t0 = time.perf_counter()
            fast = simulate(model, speed=w, duration=args.duration)
            times.append(time.perf_counter() - t0)
        t_fast = sorted(times)[1]
        del fast
        tracemalloc.start()
        fast = simulate(model, speed=w, duration=args.duration)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        rev = 2 * math.pi / w
        span = args.ref_span if args.ref_span is not None else 2 * rev
        start = (fast.displacement[0], fast.velocity[0])
        t0 = time.perf_counter()
        march = simulate(model, speed=w, duration=span, solver="march", initial=start)
        t_march = time.perf_counter() - t0
        t0 = time.perf_counter()
        ref = simulate(model, speed=w, duration=span, solver="scipy-rk45", initial=start, rtol=1e-8)
        t_ref = time.perf_counter() - t0
        n = ref.time.size
        err_march, err_steady = rel_rms(march.dte, ref.dte), rel_rms(fast.dte[:n], ref.dte)
        mean_err = fast.summary()["mean_mesh_force_N"] / expected_force - 1.0
        s = fast.sampling
        tiles = s.n_samples / s.samples_per_period
        cmd = [sys.executable, "-m", "geardyn.cli.main", "simulate", "--preset", args.preset, "--severity",
               args.severity, "--rpm", f"{rpm:g}", "--duration", f"{args.duration:g}", "--json"]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=Path(__file__).parent)
        t_proc = time.perf_counter() - t0
        if proc.returncode != 0:
            failed.append(f"{rpm:g} rpm: geardyn simulate exited {proc.returncode}")
        print(f"\n{rpm:g} rpm: fs = {fast.fs:.6g} Hz ({s.samples_per_mesh}/mesh), "
              f"{fast.info['n_propagators']} distinct step propagators, {fast.info['n_exponentials']} exponentials")
        print(f"  march vs RK45 over the same {span:.4g} s ({n} samples, from the orbit's first sample): "
              f"march {t_march:.3f} s, RK45 rtol 1e-8 {t_ref:.2f} s ({ref.info['nfev']} evaluations): "
              f"{t_ref / t_march:.0f}x; DTE rel RMS {err_march:.1e}")
        print(f"  steady (default) for a {args.duration:g} s record: {t_fast:.3f} s, peak traced memory "
              f"{peak / 2**20:.0f} MiB; one period of {s.period_time:.4g} s ({s.samples_per_period} samples) "
              f"computed and tiled {tiles:.1f} times; vs RK45 extrapolated to the record "
              f"({t_ref * args.duration / span:.0f} s): {t_ref * args.duration / span / t_fast:.0f}x "
              f"(this ratio grows with the record length); DTE vs RK45 over {span:.4g} s {err_steady:.1e}; "
              f"mean mesh force {mean_err:+.1e} of T_m/r_b1")
        print(f"  whole process `geardyn simulate ... --rpm {rpm:g} --duration {args.duration:g} --json`: "
              f"{t_proc:.2f} s")
        for label, err in (("march", err_march), ("steady", err_steady)):
            if err > 1e-6:
                failed.append(f"{rpm:g} rpm: {label} DTE vs RK45 {err:.2e} > 1e-6")
        if abs(mean_err) > 1e-6:
            failed.append(f"{rpm:g} rpm: mean mesh force {mean_err:.2e} > 1e-6")
    if failed:
        print("\nFAILED:\n  " + "\n  ".join(failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
