"""Benchmarks of the sensitivity studies and sweep executors (2-core machine).

1. The seed's grid: 7 speeds (100, 500..3000 rpm) x 3 damage states x 9 runs (base and
   ±h of 4 parameters), responses of 10 s records computed on one steady-state period,
   with ``processes`` on 2 workers. The reference: scipy RK45 (the seed's ode45) timed on a
   base run for two stiffness periods from the periodic orbit and extrapolated linearly to
   10 s per run; its DTE is checked against the fast path (accuracy check, exit 1 if off).
2. A Sobol study, N base samples over 6 parameters (N (2D + 2) runs; N = 512: 7,168).
3. The Dask executor's overhead per task against ``processes`` (no-op tasks).
4. Memory of task generation + executor + store for 1e4 and 1e5 no-op tasks (a grid spec,
   serial, NetCDF store in a temporary folder): peak traced memory (tracemalloc) and the
   process's peak RSS, and the bytes per task between the two sizes (bounded: a constant
   window of batches plus the store's sets of finished rows and keys, ~100 B per task each).

Every timed part reports wall time, the CPU time of this process and its workers, and the
load average before and after (the machine is shared).

Run: ``python benchmarks/bench_sweeps.py [--sobol-n 512] [--skip grid,sobol,morris,dask,memory] [--json]``.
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


def seed_grid(workers):
    from geardyn.presets import load_preset
    from geardyn.sensitivity.local import local_sensitivity

    cfg = load_preset("classic-19-48")
    speeds = [r * math.pi / 30 for r in (100, 500, 1000, 1500, 2000, 2500, 3000)]
    t0 = time.perf_counter()
    res = local_sensitivity(cfg, speeds=speeds, executor="processes", workers=workers)
    wall = time.perf_counter() - t0
    return cfg, res, wall


def rk45_estimate(cfg, res):
    """RK45 time for the grid's runs: per speed, one pitted base run over 2 periods from the
    orbit, extrapolated to 10 s per run; DTE checked against the steady state."""
    from geardyn.dynamics import simulate
    from geardyn.dynamics.cases import case_period, row_defaults
    from geardyn.sweeps.gear import case_model

    per_speed = {}
    worst = 0.0
    for rpm in (500, 3000):
        speed = rpm * math.pi / 30
        params = {"config": cfg.text, "speed": speed, "severity": 0.5, **row_defaults(cfg.pair, 0.5)}
        model, _, _ = case_model(params)
        T = case_period(model, speed)
        st = simulate(model, speed=speed, duration=2 * T, solver="steady")
        q0, qd0 = st.displacement[0], st.velocity[0]
        t0 = time.perf_counter()
        ref = simulate(model, speed=speed, duration=2 * T, solver="scipy-rk45", initial=(q0, qd0), rtol=1e-6, atol=1e-12)
        t_ref = time.perf_counter() - t0
        err = float(np.sqrt(np.mean((ref.dte - st.dte) ** 2)) / np.sqrt(np.mean(st.dte**2)))
        worst = max(worst, err)
        per_speed[rpm] = t_ref / (2 * T) * 10.0  # s of RK45 per 10 s record
    # 7 speeds: interpolate the per-record cost linearly in rpm between the two timed speeds
    speeds = (100, 500, 1000, 1500, 2000, 2500, 3000)
    a, b = per_speed[500], per_speed[3000]
    est = sum(a + (b - a) * (r - 500) / 2500 for r in speeds)
    n_runs = 3 * 9  # per speed
    return est * n_runs, per_speed, worst


def _cpu() -> float:
    """CPU time of this process and its finished children (pool workers), s."""
    import resource

    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def timed(fn, *args):
    """(result, {wall_time_s, cpu_time_s, load_before, load_after}) of fn(*args)."""
    import os

    load0, c0, t0 = os.getloadavg(), _cpu(), time.perf_counter()
    out = fn(*args)
    return out, {"wall_time_s": time.perf_counter() - t0, "cpu_time_s": _cpu() - c0,
                 "load_before": list(load0), "load_after": list(os.getloadavg())}


def memory(sizes=(10_000, 100_000)):
    """Peak traced memory of a sweep of n no-op tasks into a NetCDF store: the run (task
    generation, executor, shards; what run_sweep does before assembling) and the assembly
    of the labelled Dataset (load_results) separately; and the process's peak RSS."""
    import resource
    import tempfile
    import tracemalloc

    from geardyn.sweeps import SweepStore, load_results, parse_spec, run_sweep, run_tasks

    out = {}
    run_sweep(parse_spec({"sweep": {"kind": "sweep_helpers:noop"}, "grid": {"i": [0, 1]}}), executor="serial")  # imports
    for n in sizes:
        spec = parse_spec({"sweep": {"kind": "sweep_helpers:noop", "batch_size": 64, "flush_every": 4096},
                           "grid": {"i": list(range(n))}})
        with tempfile.TemporaryDirectory(prefix="bench-sweeps-") as tmp:
            tracemalloc.start()
            t0 = time.perf_counter()
            store = SweepStore(Path(tmp) / "s", spec.manifest(), flush_every=spec.flush_every)
            index_of = {}

            def todo():
                for i, task in spec.tasks():
                    index_of[id(task)] = i
                    yield task

            stats = run_tasks(todo(), lambda t, o: store.add(index_of.pop(id(t)), t, o), executor="serial",
                              batch_size=spec.batch_size)
            store.flush()
            _, run_peak = tracemalloc.get_traced_memory()
            tracemalloc.reset_peak()
            base, _ = tracemalloc.get_traced_memory()
            ds = load_results(Path(tmp) / "s")
            _, load_peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
            assert stats.n_computed == n and ds.sizes["i"] == n
            out[n] = {"run_peak_traced_MB": run_peak / 1e6, "assembly_peak_traced_MB": (load_peak - base) / 1e6,
                      "wall_time_s_traced": time.perf_counter() - t0,
                      "max_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3,
                      "dataset_MB": ds.nbytes / 1e6}
    a, b = sizes
    for part in ("run", "assembly"):
        out[f"{part}_bytes_per_task"] = (out[b][f"{part}_peak_traced_MB"] - out[a][f"{part}_peak_traced_MB"]) * 1e6 / (b - a)
    return out


def sobol(n, workers):
    from geardyn.presets import load_preset
    from geardyn.sensitivity.global_ import gear_problem, global_sensitivity

    cfg = load_preset("classic-19-48")
    t0 = time.perf_counter()
    res = global_sensitivity(gear_problem(cfg), method="sobol", n=n, executor="processes", workers=workers, seed=0)
    return res, time.perf_counter() - t0


def morris(r, workers):
    from geardyn.presets import load_preset
    from geardyn.sensitivity.global_ import gear_problem, global_sensitivity

    cfg = load_preset("classic-19-48")
    t0 = time.perf_counter()
    res = global_sensitivity(gear_problem(cfg), method="morris", n=r, executor="processes", workers=workers, seed=0)
    return res, time.perf_counter() - t0


def dask_overhead(n=400, workers=2):
    """Wall time of n no-op tasks: processes (pool start included) and an already running
    LocalCluster (warmed by n/4 tasks first), batch size 1."""
    from distributed import LocalCluster

    from geardyn.sweeps import Task, run_tasks

    out = {}
    tasks = [Task("sweep_helpers:noop", {"i": i}) for i in range(n)]
    t0 = time.perf_counter()
    run_tasks(tasks, lambda t, o: None, executor="processes", workers=workers)
    out["processes"] = time.perf_counter() - t0
    with LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as cl:
        warm = [Task("sweep_helpers:noop", {"w": i}) for i in range(n // 4)]
        run_tasks(warm, lambda t, o: None, executor="dask", scheduler=cl.scheduler_address)
        t0 = time.perf_counter()
        run_tasks(tasks, lambda t, o: None, executor="dask", scheduler=cl.scheduler_address)
        out["dask"] = time.perf_counter() - t0
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sobol-n", type=int, default=512)
    ap.add_argument("--morris-r", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip", default="", help="comma list of grid,sobol,morris,dask to skip")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    skip = set(args.skip.split(","))
    report: dict = {}
    ok = True
    if "grid" not in skip:
        cfg, res, wall = seed_grid(args.workers)
        rk, per, err = rk45_estimate(cfg, res)
        cpu = float(np.nansum(res.responses["wall_time_s"].values))  # duplicates counted again
        report["seed_grid"] = {"n_tasks": res.summary["n_tasks"], "n_computed": res.summary["n_computed"],
                               "sum_of_task_times_s": cpu,
                               "n_failed": res.summary["n_failed"], "wall_time_s": wall,
                               "rk45_estimated_s": rk, "rk45_per_10s_record_s": per, "ratio_rk45_over_fast": rk / wall,
                               "dte_rel_rms_rk45_vs_steady": err, "steps": res.steps}
        ok &= err < 1e-3  # RK45 at rtol 1e-6 and the Magnus grid: ~1e-5 (docs/dynamics.md)
    if "sobol" not in skip:
        (res, wall), t = timed(sobol, args.sobol_n, args.workers)
        report["sobol"] = {"N": args.sobol_n, "n_runs": int(res.samples.shape[0]), "wall_time_s": wall, **t,
                           "cpu_per_run_s": t["cpu_time_s"] / res.samples.shape[0],
                           "indices": res.indices, "names": res.names}
    if "morris" not in skip:
        res, wall = morris(args.morris_r, args.workers)
        report["morris"] = {"r": args.morris_r, "n_runs": int(res.samples.shape[0]), "wall_time_s": wall,
                            "indices": res.indices, "names": res.names}
    if "dask" not in skip:
        d = dask_overhead()
        report["dask_overhead"] = {"n_tasks": 400, **{f"{k}_wall_s": v for k, v in d.items()},
                                   "per_task_ms_processes": d["processes"] / 400 * 1e3,
                                   "per_task_ms_dask": d["dask"] / 400 * 1e3}
    if "memory" not in skip:
        report["memory"] = memory()
    print(json.dumps(report, indent=None if args.json else 1, default=float))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
