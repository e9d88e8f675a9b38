"""``geardyn simulate``: the 6-DOF response at a constant pinion speed.

All input is validated, and the output folder checked, before anything is computed; the
NetCDF file is written atomically, so a failed run leaves no file behind.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time

from geardyn.cli import common
from geardyn.errors import ConfigError

_SOLVERS = ("auto", "steady", "march", "scipy-rk45", "scipy-radau")




def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="6-DOF torsional-lateral response at constant speed",
        description="Simulate the 6-DOF torsional-lateral gearbox model at a constant pinion speed "
        "(healthy or pitted) and report DTE, mesh force and accelerations.",
    )
    common.add_source_arguments(p)
    p.add_argument("--rpm", required=True, metavar="R", help='pinion speed: rpm, or a quantity such as "157 rad/s"')
    p.add_argument("--duration", required=True, metavar="T", help='record length: s, or a quantity such as "500 ms"')
    p.add_argument("--solver", choices=_SOLVERS, default="auto",
                   help="auto (periodic steady state; scipy-radau with --stiffness-angle simulated), "
                   "steady, march (transient from the static deflection), scipy-rk45, scipy-radau (references)")
    p.add_argument("--samples-per-mesh", type=int, metavar="N", default=None,
                   help="stiffness-table samples per mesh (default: the config's, else 200)")
    p.add_argument("--stiffness-angle", choices=("nominal", "simulated"), default="nominal",
                   help="read k at the nominal pinion angle (default; a linear periodic model) or "
                   "at the simulated one (nonlinear; scipy solvers only, auto picks scipy-radau)")
    p.add_argument("--fs-factor", type=float, metavar="F", default=10.0,
                   help="sampling rate >= F x the highest natural frequency (default 10)")
    p.add_argument("--out", metavar="FILE", help="write the record as NetCDF (.nc)")
    p.add_argument("--plot", metavar="FILE", help="write a figure (.png, .pdf or .svg): DTE and mesh force "
                   "over a few mesh periods (a revolution for pitted runs) and the DTE spectrum")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    common.add_fault_arguments(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config
    from geardyn.io import check_writable

    from geardyn.units import check_plausible, to_si

    t0 = time.perf_counter()
    speed = to_si(args.rpm, "rad/s", name="--rpm", default_unit="rpm")
    duration = to_si(args.duration, "s", name="--duration", default_unit="s")
    if not (speed > 0):
        raise ConfigError(f"--rpm {args.rpm!r} must be > 0")
    if not (duration > 0):
        raise ConfigError(f"--duration {args.duration!r} must be > 0")
    check_plausible("speed", speed, name="--rpm", error=ConfigError)
    check_plausible("duration", duration, name="--duration", error=ConfigError)
    if args.out is not None:
        check_writable(args.out)
        if not args.out.endswith(".nc"):
            raise ConfigError(f"--out {args.out!r}: the record is written as NetCDF; use a .nc file name")
    common.check_plot_path(args.plot)
    config, name = common.load_source(args)
    faults = common.faults_from_args(args, config)
    description = f"{len(faults)} fault(s): " + "; ".join(repr(f) for f in faults) if faults else "healthy"
    from geardyn.dynamics.build import stiffness_options
    from geardyn.stiffness import mesh_stiffness

    options = stiffness_options(config, samples_per_mesh=args.samples_per_mesh)
    table = mesh_stiffness(config.pair, faults=faults, **options)
    model = model_from_config(config, stiffness=table, description=description)
    modal = model.modal
    progress = (not args.json) and sys.stderr.isatty()
    result = simulate(model, speed=speed, duration=duration, solver=args.solver, fs_factor=args.fs_factor,
                      stiffness_angle=args.stiffness_angle,
                      progress=progress)
    summary = {
        "source": name,
        "rpm": float(f"{speed * 60 / (2 * math.pi):.12g}"),  # no round-trip noise (999.9999999999999)
        "duration_s": float(f"{duration:.12g}"),  # as requested
        # the record holds a whole number of samples: n/fs, without round-off noise
        "record_length_s": float(f"{result.sampling.duration:.12g}"),
        **result.summary(),
        "natural_frequencies_Hz": [float(f) for f in modal.natural_frequencies],
        "damping_ratios": [float(z) for z in modal.damping_ratios],
        "mean_mesh_stiffness_N_per_m": model.mean_stiffness,
        "n_faults": len(faults),
        "faults": [dataclasses.asdict(f) for f in faults],  # SI, so the run can be repeated
        "samples_per_mesh": result.sampling.samples_per_mesh,
        "n_mesh_cycles": model.n_mesh_cycles,
    }
    if faults:
        from geardyn.stiffness.faults.summary import damage_summary

        damage = damage_summary(table, mesh_stiffness(config.pair, **options))
        clash = sorted(set(damage) & set(summary))
        if clash:
            raise RuntimeError(f"damage_summary keys clash with the simulate summary: {clash}")
        summary.update(damage)
    summary["wall_time_s"] = result.wall_time
    outputs = [p for p in (args.out, args.plot) if p is not None]
    if outputs:
        # all files written to temporaries and renamed together at the end: a failure in any
        # writer (an unwritable --plot) leaves every existing file as it was
        from geardyn.io import atomic_paths

        fig = None
        if args.plot is not None:
            from geardyn.report.plot_dynamics import plot_simulation

            fig = plot_simulation(result)
        with atomic_paths(*outputs) as tmps:
            tmp = dict(zip(outputs, tmps))
            if args.out is not None:
                result.save(tmp[args.out])
            if fig is not None:
                common.save_figure(fig, tmp[args.plot], args.plot)
        if args.out is not None:
            summary["out"] = args.out
        if args.plot is not None:
            summary["plot"] = str(args.plot)
    summary["total_time_s"] = time.perf_counter() - t0
    if args.json:
        common.print_json(summary)
        return 0
    print(f"geardyn simulate: {name}, {summary['rpm']:.6g} rpm, {summary['duration_s']:.6g} s "
          f"(record {summary['record_length_s']:.6g} s), "
          f"{f'{len(faults)} pit(s)' if faults else 'healthy'}")
    print(f"  solver {result.solver}: {result.time.size} samples at {result.fs:.6g} Hz "
          f"({result.sampling.samples_per_mesh} per mesh) in {result.wall_time:.3g} s")
    print(f"  mesh frequency {summary['mesh_frequency_Hz']:.6g} Hz; natural frequencies "
          + ", ".join(f"{f:.0f}" for f in modal.natural_frequencies) + " Hz")
    print(f"  DTE rms {summary['rms_dte_m'] * 1e6:.4g} um (mean {summary['mean_dte_m'] * 1e6:.4g} um); "
          f"mesh force max {summary['max_mesh_force_N']:.5g} N, min {summary['min_mesh_force_N']:.5g} N")
    print(f"  pinion lateral acceleration rms {summary['rms_acc_y1_m_per_s2']:.4g} m/s^2")
    if args.out is not None:
        print(f"  wrote {args.out}")
    if args.plot is not None:
        print(f"  wrote {args.plot}")
    return 0
