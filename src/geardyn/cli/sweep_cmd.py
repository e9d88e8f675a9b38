"""``geardyn sweep``: run a declarative sweep spec (TOML) on an executor into a store folder."""

from __future__ import annotations

import sys

from geardyn.cli import common


def register(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a sweep spec (grids, linked parameters, random pit layouts) on serial, processes or dask",
        description="Run every task of a TOML sweep spec and store the results (NetCDF or Zarr shards + manifest, "
        "resumable, results.nc / results.zarr at the end). See docs/sweeps.md.",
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
    p.add_argument("--fresh", action="store_true",
                   help="start over: remove the sweep store in --out first (its own files only; a folder with "
                   "other files is refused)")
    p.add_argument("--store-format", choices=("netcdf", "zarr"), default=None,
                   help="file format of the --out store (default: the spec's [store] format, else netcdf; "
                   "zarr needs geardyn[zarr])")
    p.add_argument("--records", action="store_true",
                   help="also store every task's whole records; their size is stated on stderr before any work")
    p.add_argument("--max-store-size", metavar="SIZE", default=None,
                   help="largest whole-record size accepted, e.g. 10GB (default: the spec's [store] max_size, "
                   "else 1GB); a larger sweep is refused before it starts")
    common.add_model_arguments(p)  # --torque, --foundation/--no-foundation, --root: fixed in every gear task
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    from geardyn.errors import ConfigError
    from geardyn.sweeps import load_spec, run_sweep

    import dataclasses

    from geardyn.sweeps import parse_size
    from geardyn.sweeps.run import check_store_size, describe_store_size

    spec = load_spec(args.spec)
    spec = spec.with_fixed({"input_torque": common.torque_from_args(args)}, where="--torque")
    spec = spec.with_fixed({"foundation": args.foundation}, where="--foundation")
    spec = spec.with_fixed({"root": args.root}, where="--root")
    executor = args.executor or ("dask" if args.scheduler else "processes")
    if args.resume and args.out is None:
        raise ConfigError("--resume needs --out DIR (the folder of the sweep to continue)")
    if args.fresh and args.out is None:
        raise ConfigError("--fresh needs --out DIR (the folder of the sweep to start over)")
    if args.fresh and args.resume:
        raise ConfigError("--resume and --fresh contradict each other: give one")
    if args.out is not None:
        from geardyn.io import check_folder

        check_folder(args.out, option="--out")  # the store creates it when missing
    if args.store_format is not None:
        spec = dataclasses.replace(spec, store_format=args.store_format)
    if args.records:
        spec = dataclasses.replace(spec, records=True)
    limit = None if args.max_store_size is None else parse_size(args.max_store_size, name="--max-store-size")
    size = check_store_size(spec, limit)  # stated (or refused) before any work
    if size is not None:
        print(f"geardyn sweep: {describe_store_size(size)}", file=sys.stderr, flush=True)
    progress = sys.stderr.isatty() and not args.json
    result = run_sweep(spec, out=args.out, executor=executor, workers=args.workers, scheduler=args.scheduler,
                       resume=args.resume, progress=progress, max_store_bytes=limit, fresh=args.fresh)
    s = result.summary
    if s["already_complete"]:
        print(f"geardyn sweep: {args.out} holds this sweep finished ({s['n_resumed']} tasks); nothing to do, "
              "nothing rewritten", file=sys.stderr)
    out = {"spec": str(args.spec), "dims": spec.dims, **s,
           "record_samples": None if size is None else size["record_samples"],
           "record_channels": None if size is None else sorted(size["record_channels"]),
           "max_store_bytes": None if size is None else size["max_store_bytes"]}
    if args.json:
        common.print_json(out)
    else:
        print(f"sweep {args.spec}: {s['n_tasks']} tasks, {s['n_computed']} computed, {s['n_resumed']} resumed, "
              f"{s['n_duplicates']} duplicates, {s['n_failed']} failed, {s['wall_time_s']:.3g} s on {executor}")
        if args.out:
            print(f"results: {args.out}/results.{'zarr' if spec.store_format == 'zarr' else 'nc'}")
    return 0
