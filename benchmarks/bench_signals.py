"""Benchmark: ``geardyn.signals.analyze`` against a plain numpy/scipy loop doing the same.

Plain script, outside the test run:

    python benchmarks/bench_signals.py [--rpm 3000] [--duration 10] [--severity 50%] [--json]

It simulates classic-19-48 with the pitted pinion at 3000 rpm for 10 s (fs = 95 kHz, 950,000
samples of DTE; a periodic steady state) and times, in this process, all indicators, the
amplitude spectrum and the sideband table:

* ``analyze`` on the steady record (rectangular window, exact lines) and on the same record
  with 40 dB of seeded white noise (no longer periodic: Hann window, resampling not needed
  since the samples per revolution are an integer);
* :func:`geardyn.signals.reference.reference_analysis`, the plain path (a Python loop over
  revolutions, ``scipy.signal.periodogram``, ``scipy.stats`` moments, a loop over DFT lines
  for the order-domain signals, ``scipy.signal.hilbert``), on the same inputs.

Each time is the median of 5 runs (3 for the plain loop), wall clock and CPU time of this
process (on a shared machine the wall time includes waiting for a core). The indicators and sideband amplitudes of the two paths
must agree to 1e-8 relative (else the script exits with status 1); the target is
``analyze`` <= 0.3 s per record.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np


def _median_time(fn, repeat=5):
    """Median wall time and median CPU time of this process (s), and the last result. On a
    shared machine the CPU time is the cost; the wall time adds the waits for a core."""
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return sorted(walls)[len(walls) // 2], sorted(cpus)[len(cpus) // 2], out


def _compare(fast, ref) -> float:
    worst = 0.0
    for name, v in ref["indicators"].items():
        f = fast.indicators[name]
        if math.isnan(v) and math.isnan(f):
            continue
        worst = max(worst, abs(f - v) / max(abs(v), 1e-300))
    amps = {r.label: r.amplitude for r in fast.sidebands.lines}
    top = amps["fm"]
    for label, a in ref["sidebands"].items():
        worst = max(worst, abs(amps[label] - a) / max(abs(a), 1e-12 * top))
    if set(amps) != set(ref["sidebands"]):
        worst = math.inf
    return worst


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rpm", type=float, default=3000.0)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--severity", default="50%")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config
    from geardyn.presets import load_preset
    from geardyn.signals import analyze, signal_from_run
    from geardyn.signals.reference import reference_analysis
    from geardyn.signals.transfer import add_noise
    from geardyn.stiffness.faults.severity import parse_severity, severity_layout

    cfg = load_preset("classic-19-48")
    model = model_from_config(cfg, faults=severity_layout(cfg.pair, parse_severity(args.severity)))
    run = simulate(model, speed=args.rpm * math.pi / 30, duration=args.duration)
    steady = signal_from_run(run, "dte")
    noisy = add_noise(steady, 40.0, seed=1)
    analyze(steady)  # warm-up: imports, FFT plans
    rows = []
    ok = True
    for name, sig, window in (("steady", steady, None), ("noisy", noisy, "hann")):
        t_fast, c_fast, fast = _median_time(lambda: analyze(sig))
        t_ref, c_ref, ref = _median_time(lambda: reference_analysis(sig, window=window), repeat=3)
        err = _compare(fast, ref)
        ok &= err <= 1e-8
        t_one = None
        if sig.periodic:
            one = sig.one_period()
            t_one, _, res_one = _median_time(lambda: analyze(one))
            same = max(abs(res_one.indicators[k] - fast.indicators[k]) / abs(fast.indicators[k])
                       for k in fast.indicators if math.isfinite(fast.indicators[k]) and fast.indicators[k] != 0)
            ok &= same <= 1e-8
        rows.append({"record": name, "n_samples": sig.n_samples, "fs_Hz": sig.fs, "analyze_s": t_fast,
                     "analyze_cpu_s": c_fast, "reference_s": t_ref, "reference_cpu_s": c_ref,
                     "speedup": t_ref / t_fast, "speedup_cpu": c_ref / c_fast, "max_rel_difference": err,
                     "one_period_s": t_one, "meets_0.3_s": t_fast <= 0.3})
    out = {"rpm": args.rpm, "duration_s": args.duration, "severity": args.severity, "results": rows, "ok": bool(ok)}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"classic-19-48, {args.severity} pitting, {args.rpm:g} rpm, {args.duration:g} s of DTE")
        for r in rows:
            one = f", one period {r['one_period_s'] * 1e3:.1f} ms" if r["one_period_s"] else ""
            print(f"  {r['record']:6s}: {r['n_samples']:,} samples at {r['fs_Hz']:.6g} Hz: analyze "
                  f"{r['analyze_s'] * 1e3:.0f} ms wall / {r['analyze_cpu_s'] * 1e3:.0f} ms CPU, plain loop "
                  f"{r['reference_s'] * 1e3:.0f} ms / {r['reference_cpu_s'] * 1e3:.0f} ms "
                  f"(x{r['speedup']:.1f} wall, x{r['speedup_cpu']:.1f} CPU){one}; "
                  f"max rel. difference {r['max_rel_difference']:.1e}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
