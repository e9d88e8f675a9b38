"""Benchmark: the default solver path against scipy's RK45 (the seed's ode45).

Plain script, outside the test run:

    python benchmarks/bench_dynamics.py [--preset classic-19-48] [--severity 50%] [--ref-span 0.05]

For each speed (3000 and 100 rpm) it simulates a 10 s record of the pitted pair with the
default path (``simulate(..., solver="auto")`` = periodic steady state) and times scipy
``solve_ivp`` RK45 at rtol 1e-6 over a shorter span started on the same periodic orbit; the
RK45 time is extrapolated linearly to 10 s (its cost per simulated second is constant at
constant speed once on the orbit). DTE agreement is the relative RMS difference over the
shorter span. The default path is timed as the median of 3 runs without tracemalloc; peak
memory comes from a separate run under tracemalloc (numpy allocations are traced).
"""

from __future__ import annotations

import argparse
import math
import time
import tracemalloc

import numpy as np


def rel_rms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="classic-19-48")
    ap.add_argument("--severity", default="50%")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--ref-span", type=float, default=None, help="RK45 span, s (default: 2 revolutions)")
    ap.add_argument("--rpm", type=float, nargs="*", default=[3000.0, 100.0])
    args = ap.parse_args()

    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config
    from geardyn.presets import load_preset
    from geardyn.stiffness.faults.severity import parse_severity, severity_layout

    cfg = load_preset(args.preset)
    pits = severity_layout(cfg.pair, parse_severity(args.severity), gear="pinion", tooth=0)
    model = model_from_config(cfg, faults=pits, toml_text=cfg.text)
    # warm up compiled kernels (numba caches on disk; the first process also compiles)
    simulate(model, speed=3000 * math.pi / 30, duration=0.01)
    simulate(model, speed=3000 * math.pi / 30, duration=0.01, solver="march", initial="static")
    print(f"{args.preset}, {len(pits)} pits ({args.severity}), table over {model.n_mesh_cycles} mesh cycles")
    for rpm in args.rpm:
        w = rpm * math.pi / 30
        # timing without tracemalloc (it slows every numpy allocation), median of 3
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            fast = simulate(model, speed=w, duration=args.duration)
            times.append(time.perf_counter() - t0)
        t_fast = sorted(times)[1]
        del fast
        tracemalloc.start()
        fast = simulate(model, speed=w, duration=args.duration)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        t0 = time.perf_counter()
        march = simulate(model, speed=w, duration=args.duration, solver="march", initial="static")
        t_march = time.perf_counter() - t0
        rev = 2 * math.pi / w
        span = args.ref_span if args.ref_span is not None else 2 * rev
        q0, qd0 = fast.displacement[0], fast.velocity[0]
        t0 = time.perf_counter()
        ref = simulate(model, speed=w, duration=span, solver="scipy-rk45", initial=(q0, qd0), rtol=1e-6)
        t_ref = time.perf_counter() - t0
        t_ref_full = t_ref * args.duration / span
        n = ref.time.size
        err = rel_rms(fast.dte[:n], ref.dte)
        n_last = fast.sampling.samples_per_period
        err_march = rel_rms(march.dte[-n_last:], fast.dte[-n_last:])
        print(f"\n{rpm:g} rpm, {args.duration:g} s record: {fast.time.size} samples at {fast.fs:.6g} Hz "
              f"({fast.sampling.samples_per_mesh}/mesh), {fast.info['n_propagators']} distinct propagators")
        print(f"  default ({fast.solver}): {t_fast:.3f} s, peak traced memory {peak / 2**20:.1f} MiB")
        print(f"  march from static:      {t_march:.3f} s; its last revolution vs steady: rel RMS {err_march:.2e}")
        print(f"  scipy RK45 rtol 1e-6:   {t_ref:.2f} s for {span:.4g} s ({ref.info['nfev']} evaluations) "
              f"-> {t_ref_full:.1f} s extrapolated to {args.duration:g} s")
        print(f"  speed-up default/RK45 {t_ref_full / t_fast:.0f}x, march/RK45 {t_ref_full / t_march:.0f}x; "
              f"DTE rel RMS default vs RK45 over {span:.4g} s: {err:.2e}")


if __name__ == "__main__":
    main()
