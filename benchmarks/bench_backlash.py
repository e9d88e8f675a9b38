"""Benchmark: the backlash fast path against the event-located scipy reference, and a sweep.

Plain script, outside the test run:

    python benchmarks/bench_backlash.py [--duration 10] [--ref-span 10] [--speeds 100]

1. A sustained-rattling run at 3000 rpm: the 6-DOF model set up as Kahraman & Singh's
   oscillator (geardyn.dynamics.nonlinear.kahraman_singh) with its mesh mode placed so that
   3000 rpm is Ω = 0.95, on the single-sided impacting branch (two contact switches per mesh
   period, ~19 000 in 10 s). The record starts on the periodic orbit. Accuracy is measured
   first on a 0.02 s window against a tight reference (DOP853, rtol 1e-12): the fast path
   (default grid) and the reference at the benchmark tolerance (RK45, rtol 1e-8, its
   cheapest setting near the fast path's accuracy; tighter settings cost 3-30x more). Then
   both integrate the whole record (the reference over ``--ref-span`` s, extrapolated
   linearly when shorter: its cost per simulated second is constant on the orbit) and the
   two records are compared. Exit status 1 when the fast path's error exceeds 1e-6 of the
   DTE range or exceeds the reference's, or when the records disagree by more than the
   reference's own window error allows.
2. A frequency-response sweep of ``--speeds`` speeds (500-6000 rpm) on the classic-19-48
   pair with 50 µm backlash at 5 N m, timed; one of its speeds checked against the event
   reference marching a transient of 12 time constants (DTE amplitude to 1e-4).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--ref-span", type=float, default=None, help="reference span, s (default: the whole record)")
    ap.add_argument("--speeds", type=int, default=100)
    ap.add_argument("--skip-sweep", action="store_true")
    args = ap.parse_args()

    from geardyn.dynamics.nonlinear import solve_events, solve_piecewise
    from geardyn.dynamics.nonlinear.frequency_response import response_at, speed_sampling
    from geardyn.dynamics.nonlinear.kahraman_singh import kahraman_singh_model
    from geardyn.dynamics.nonlinear.piecewise import PiecewiseSystem
    from geardyn.dynamics.sampling import choose_sampling

    ok = True
    speed = 3000 * math.pi / 30
    base = kahraman_singh_model()
    w_n = speed * base.model.n_teeth_pinion / 0.95
    contact = kahraman_singh_model(mean_stiffness=w_n**2 * base.model.equivalent_mass)
    model = contact.model
    resp, x, search = response_at(contact, speed)
    print(f"rattling case: {resp.regime}, {search.note}, {resp.impacts_per_rev:.3g} impacts/rev, "
          f"contact lost {resp.contact_loss_fraction:.1%} of the time")
    system = PiecewiseSystem(contact, speed_sampling(model, speed))
    q0, qd0 = system.drive.join(x[None], np.zeros(1), 0.0, 0.0)
    init = (q0[0], qd0[0])
    p = model.mesh_vector

    def grid(duration):
        return choose_sampling(speed=speed, duration=duration, n_teeth_pinion=model.n_teeth_pinion,
                               table_samples_per_mesh=model.samples_per_mesh, n_mesh_cycles=1,
                               max_natural_frequency=float(model.modal.natural_frequencies[-1]))

    window = grid(0.02)
    t = time.perf_counter()
    qt, _, it = solve_events(contact, window, initial=init, method="DOP853", rtol=1e-12)
    t_tight = time.perf_counter() - t
    dt = qt @ p
    qf, _, _ = solve_piecewise(contact, window, initial=init)
    qr, _, _ = solve_events(contact, window, initial=init, method="RK45", rtol=1e-8)
    err_fast = float(np.max(np.abs(qf @ p - dt)) / np.ptp(dt))
    err_ref = float(np.max(np.abs(qr @ p - dt)) / np.ptp(dt))
    print(f"window 0.02 s vs DOP853 rtol 1e-12 ({t_tight:.3g} s, {it['events_s'].size} switches): "
          f"fast path error {err_fast:.2e}, RK45 rtol 1e-8 error {err_ref:.2e} (of the DTE range)")
    if not (err_fast <= 1e-6 and err_fast <= err_ref):
        print("FAIL: the fast path is not within 1e-6 and at least as accurate as the reference")
        ok = False

    full = grid(args.duration)
    solve_piecewise(contact, grid(0.002), initial=init)  # compile (numba cache) outside the timing
    t = time.perf_counter()
    qf, _, info = solve_piecewise(contact, full, initial=init)
    t_fast = time.perf_counter() - t
    span = args.duration if args.ref_span is None else min(args.ref_span, args.duration)
    ref_grid = grid(span)
    t = time.perf_counter()
    qr, _, ir = solve_events(contact, ref_grid, initial=init, method="RK45", rtol=1e-8)
    t_ref = (time.perf_counter() - t) * args.duration / ref_grid.duration
    n = qr.shape[0]
    dev = float(np.max(np.abs(qf[:n] @ p - qr @ p)) / np.ptp(qr @ p))
    print(f"{args.duration:g} s at 3000 rpm: fast path {t_fast:.3g} s ({info['n_switches']} switches, "
          f"{info['partial_exponentials']} partial-step exponentials); reference RK45 rtol 1e-8 "
          f"{t_ref:.4g} s{' (extrapolated from %g s)' % span if span < args.duration else ''} "
          f"({ir['events_s'].size} switches, nfev {ir['nfev']}); ratio x{t_ref / t_fast:.0f}; "
          f"records differ by {dev:.2e} of the DTE range")
    # at the fast path's accuracy the reference needs the tight setting: its window cost, scaled
    t_equal = t_tight * args.duration / window.duration
    print(f"  at equal accuracy (the tight DOP853 setting, {t_tight:.3g} s per {window.duration:g} s window, "
          f"extrapolated to {args.duration:g} s: {t_equal:.3g} s): ratio x{t_equal / t_fast:.0f}")
    if dev > 20 * max(err_ref, err_fast):  # phase errors grow along the record: allow a margin
        print("FAIL: the records disagree beyond the reference's accuracy")
        ok = False

    if not args.skip_sweep:
        from geardyn.dynamics.build import model_from_config
        from geardyn.dynamics.nonlinear import ContactModel
        from geardyn.dynamics.nonlinear.frequency_response import frequency_response
        from geardyn.presets import load_preset
        import dataclasses

        cfg = load_preset("classic-19-48")
        m = model_from_config(cfg)
        m = dataclasses.replace(m, params=dataclasses.replace(m.params, input_torque=5.0))
        cm = ContactModel.from_config(cfg, m, backlash=50e-6)
        rpm = np.linspace(500, 6000, args.speeds)
        t = time.perf_counter()
        fr = frequency_response(cm, rpm * math.pi / 30, direction="up")
        t_sweep = time.perf_counter() - t
        print(f"sweep of {args.speeds} speeds 500-6000 rpm (classic-19-48, 50 um, 5 N m): {t_sweep:.3g} s "
              f"({t_sweep / args.speeds * 1e3:.3g} ms per speed); regimes: "
              + ", ".join(f"{k} {len(v)}" for k, v in fr.regimes("up").items()))
        # one speed against the event reference marching the same transient
        w = float(rpm[len(rpm) // 2] * math.pi / 30)
        r_fast, _, _ = response_at(cm, w)
        s = speed_sampling(m, w)
        # 12 time constants of the slowest mode: the transient's residue (e^-12) is below 1e-5
        n_trans = max(40, math.ceil(12.0 / np.min(np.asarray(m.modal.damping_ratios) * 2 * np.pi
                                                  * np.asarray(m.modal.natural_frequencies)) / s.period_time))
        g = speed_sampling(m, w, n_trans + 1)
        t = time.perf_counter()
        qr, _, _ = solve_events(cm, g, method="RK45", rtol=1e-9)
        t_one = time.perf_counter() - t
        last = qr[-s.samples_per_period:] @ m.mesh_vector
        amp = 0.5 * float(np.ptp(last))
        rel = abs(amp - r_fast.dte_amplitude_m) / amp
        print(f"  at {rpm[len(rpm) // 2]:.0f} rpm: DTE amplitude {r_fast.dte_amplitude_m * 1e6:.5g} um (sweep) vs "
              f"{amp * 1e6:.5g} um (event reference after a {n_trans}-period transient, {t_one:.3g} s: "
              f"a reference sweep would take ~{t_one * args.speeds:.3g} s); difference {rel:.1e}")
        if rel > 1e-4:
            print("FAIL: the sweep's amplitude disagrees with the reference")
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
