"""``geardyn sweep``: run a declarative sweep spec (TOML) on an executor into a store folder."""

from __future__ import annotations

import sys

from geardyn.cli import common


def register(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a sweep spec (grids, linked parameters, random pit layouts) on serial, processes or dask",
        description="Run every task of a TOML sweep spec and store the results (NetCDF shards + manifest, "
        "resumable, results.nc at the end). See docs/sweeps.md.",
    )
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep specification")
    p.add_argument("--executor", choices=("serial", "processes", "dask"), default=None,
                   help="where tasks run (default processes; dask with --scheduler)")
    p.add_argument("--scheduler", metavar="ADDR", default=None,
                   help="address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786 (implies --executor dask)")
    p.add_argument("--workers", type=int, metavar="N", default=None,
                   help="worker processes (default: the usable CPUs; ignored with --scheduler)")
    p.add_argument("--out", metavar="DIR", type=common.folder_name, default=None, help="store folder (default: in memory, summary only)")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out; finished tasks are skipped")
    common.add_model_arguments(p)  # --torque, --foundation/--no-foundation, --root: fixed in every gear task
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    from geardyn.errors import ConfigError
    from geardyn.sweeps import load_spec, run_sweep

    spec = load_spec(args.spec)
    spec = spec.with_fixed({"input_torque": common.torque_from_args(args)}, where="--torque")
    spec = spec.with_fixed({"foundation": args.foundation}, where="--foundation")
    spec = spec.with_fixed({"root": args.root}, where="--root")
    executor = args.executor or ("dask" if args.scheduler else "processes")
    if args.resume and args.out is None:
        raise ConfigError("--resume needs --out DIR (the folder of the sweep to continue)")
    progress = sys.stderr.isatty() and not args.json
    result = run_sweep(spec, out=args.out, executor=executor, workers=args.workers, scheduler=args.scheduler,
                       resume=args.resume, progress=progress)
    s = result.summary
    out = {"spec": str(args.spec), "dims": spec.dims, **s}
    if args.json:
        common.print_json(out)
    else:
        print(f"sweep {args.spec}: {s['n_tasks']} tasks, {s['n_computed']} computed, {s['n_resumed']} resumed, "
              f"{s['n_duplicates']} duplicates, {s['n_failed']} failed, {s['wall_time_s']:.3g} s on {executor}")
        if args.out:
            print(f"results: {args.out}/results.nc")
    return 0
