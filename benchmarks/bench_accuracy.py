"""Benchmark: every written channel of the default path against a stiff reference.

Plain script, outside the test run:

    python benchmarks/bench_accuracy.py [--json]

For seed-table1 (100, 1000 rpm) and classic-19-48 healthy and 50 % pitted (100, 1000,
3000 rpm) it runs ``simulate`` (auto = steady) over one stiffness period and compares, in
windows at the record start and around the two largest stiffness jumps, every channel (q,
q̇, q̈ of the 6 DOF, DTE, mesh force) with
:func:`geardyn.dynamics.solvers.reference.reference_states` (scipy Radau node to node at
rtol 1e-10, started from the steady state's sample before each window). The error of a
channel is its largest deviation in the windows over its RMS over the period. It also
prints the steady state's mean mesh force against T_m/r_b1 (summary, integrated over every
step) and the plain sample mean. Exits 1 if a channel error exceeds 1e-4 or a mean-force
error exceeds 1e-6.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_dynamics_accuracy import CASES, model_of, windows  # noqa: E402  (the test's cases)

from geardyn.dynamics import simulate  # noqa: E402
from geardyn.dynamics.solvers.reference import reference_states  # noqa: E402

DOF = ("y1", "y2", "theta1", "theta2", "theta_m", "theta_L")


def channel_errors(preset, severity, speed_rpm):
    model = model_of(preset, severity)
    w = speed_rpm * math.pi / 30
    t0 = time.perf_counter()
    st = simulate(model, speed=w, duration=2 * np.pi / w * model.n_mesh_cycles / model.n_teeth_pinion * 1.0001)
    t_sim = time.perf_counter() - t0
    n = st.sampling.samples_per_period
    written = {"": st.displacement[:n], "_dot": st.velocity[:n], "_ddot": st.acceleration[:n]}
    p = model.mesh_vector
    errs: dict = {}
    for lo, hi in windows(st):
        t = st.time[lo:hi + 1]
        q, qd, qdd = reference_states(model, w, t, st.displacement[lo], st.velocity[lo], rtol=1e-10)
        k = model.mesh_stiffness_at(w * t)
        pairs = [(f"{d}{suf}", written[suf][:, i], ref[:, i])
                 for suf, ref in (("", q), ("_dot", qd), ("_ddot", qdd)) for i, d in enumerate(DOF)]
        pairs += [("dte", st.dte[:n], q @ p),
                  ("mesh_force", st.mesh_force[:n], k * (q @ p) + model.mesh_damping_at(k) * (qd @ p))]
        for name, x, r in pairs:
            e = float(np.max(np.abs(x[lo:hi + 1] - r)) / np.sqrt(np.mean(x**2)))
            errs[name] = max(errs.get(name, 0.0), e)
    expected = model.params.input_torque / model.pinion_base_radius
    mean_err = st.summary()["mean_mesh_force_N"] / expected - 1.0
    sample_err = float(np.mean(st.mesh_force[:n])) / expected - 1.0
    return errs, mean_err, sample_err, t_sim, st.info.get("n_exponentials")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    failed = []
    report = []
    for preset, sev, r in CASES:
        errs, mean_err, sample_err, t_sim, n_exp = channel_errors(preset, sev, r)
        worst = max(errs, key=errs.get)
        report.append({"preset": preset, "severity": sev, "rpm": r, "errors": errs, "mean_force_error": mean_err,
                       "sample_mean_force_error": sample_err, "steady_time_s": t_sim, "n_exponentials": n_exp})
        if not args.json:
            print(f"{preset} {int(100 * sev)}% {r} rpm: worst {worst} {errs[worst]:.1e}; "
                  + ", ".join(f"{k} {errs[k]:.1e}" for k in ("dte", "mesh_force", "theta1_dot", "theta1_ddot",
                                                              "y1_ddot"))
                  + f"; mean force {mean_err:+.1e} (samples {sample_err:+.1e}); steady {t_sim:.2f} s, "
                  f"{n_exp} exponentials")
        if errs[worst] > 1e-4:
            failed.append(f"{preset} {sev} {r} rpm: {worst} {errs[worst]:.2e} > 1e-4")
        if abs(mean_err) > 1e-6:
            failed.append(f"{preset} {sev} {r} rpm: mean force {mean_err:.2e} > 1e-6")
    if args.json:
        print(json.dumps(report))
    if failed:
        print("FAILED:\n  " + "\n  ".join(failed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
