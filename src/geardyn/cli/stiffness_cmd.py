"""``geardyn stiffness``: the time-varying mesh stiffness of a preset or configuration file.

Healthy pair: one mesh period is tabulated (the healthy mesh repeats every mesh period).
With pits (options from :mod:`geardyn.cli.common`) the damaged
table covers a full revolution of the damaged gear and is what ``--out`` and ``--plot`` show,
against the healthy one. In ``--json`` the healthy figures keep their keys (``k_mean_N_per_m``,
...), the keys of :func:`~geardyn.stiffness.faults.summary.damage_summary` are added as they
are, and ``wall_time_s`` is the time of the damaged full-revolution computation.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from geardyn.cli import common
from geardyn.errors import ConfigError, GeometryError


def register(sub) -> None:
    p = sub.add_parser(
        "stiffness",
        help="time-varying mesh stiffness (potential energy method), compared with ISO 6336",
        description="Tabulate the time-varying mesh stiffness of a gear pair and compare its mean "
        "with ISO 6336-1 method B.",
    )
    common.add_source_arguments(p)
    p.add_argument(
        "--foundation",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="include the fillet-foundation compliance (default: the config's [stiffness] "
        "foundation, else on)",
    )
    p.add_argument("--samples-per-mesh", type=int, metavar="N", default=None, help="samples per mesh period (>= 8; default: the config's [stiffness], else 200)")
    p.add_argument("--quad-order", type=int, metavar="N", default=None, help="Gauss-Legendre points per sub-interval (>= 2; default: the config's, else 24)")
    p.add_argument("--out", metavar="FILE", help="write the stiffness table: .csv (text) or .nc (NetCDF)")
    p.add_argument("--plot", metavar="FILE", help="write a figure (.png, .pdf or .svg)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    common.add_fault_arguments(p)
    p.set_defaults(func=run)


def _check_outputs(args) -> None:
    from geardyn.io import check_writable

    if args.out is not None and Path(args.out).suffix.lower() not in (".csv", ".nc"):
        raise ConfigError(f"--out {args.out!r}: the table is written as .csv or .nc (NetCDF)")
    paths = [check_writable(p) for p in (args.out, args.plot) if p is not None]
    if len(paths) == 2 and paths[0].resolve() == paths[1].resolve():
        raise ConfigError(f"--out and --plot name the same file {args.out!r}")
    common.check_plot_path(args.plot)


def _write_netcdf(path: Path, table, healthy, summary: dict[str, Any]) -> None:
    """The table as NetCDF (h5netcdf), with the healthy stiffness and the summary in attrs."""
    ds = table.to_dataset()
    ds["k_healthy"] = ("angle", healthy.at(table.angle), {"units": "N/m", "long_name": "healthy mesh stiffness"})
    for key, value in summary.items():
        if isinstance(value, (bool, int, float, str)) and value is not None:
            ds.attrs[f"summary_{key}"] = int(value) if isinstance(value, bool) else value
    ds.to_netcdf(path, engine="h5netcdf")


def _write_csv(path: Path, table, healthy=None) -> None:
    import numpy as np

    columns = [table.angle, np.degrees(table.angle), table.k, table.contact_count]
    names = ["angle_rad", "angle_deg", "k_N_per_m", "contact_count"]
    fmt = ["%.12g", "%.10g", "%.10e", "%d"]
    if healthy is not None:
        columns.append(healthy.at(table.angle))
        names.append("k_healthy_N_per_m")
        fmt.append("%.10e")
    np.savetxt(path, np.column_stack(columns), delimiter=",", header=",".join(names), comments="", fmt=fmt)


def _summary(config_name: str, pair, healthy) -> dict[str, Any]:
    from geardyn.stiffness.iso6336 import iso6336_stiffness

    try:
        iso = iso6336_stiffness(pair)
        iso_mesh, iso_single, iso_note = iso.mesh, iso.single, None
    except GeometryError as exc:  # outside ISO's regression range: no cross-check, not an error
        iso_mesh = iso_single = None
        iso_note = str(exc)
    out = {
        "source": config_name,
        "pair": pair.describe(),
        "contact_ratio": pair.contact_ratio,
        "k_min_N_per_m": healthy.min,
        "k_max_N_per_m": healthy.max,
        "k_mean_N_per_m": healthy.mean,
        "iso6336_c_gamma_N_per_m": iso_mesh,
        "iso6336_c_prime_N_per_m": iso_single,
        "mean_over_iso6336": None if iso_mesh is None else healthy.mean / iso_mesh,
        "hertz_N_per_m": 1.0 / float(healthy.healthy_compliance["hertz"][0]),
        "foundation": healthy.options["foundation"],
        "samples_per_mesh": healthy.options["samples_per_mesh"],
        "quad_order": healthy.options["quad_order"],
        "n_mesh_cycles": healthy.n_mesh_cycles,
        "period_rad": healthy.period,
        "wall_time_s": healthy.wall_time_s,
    }
    if iso_note is not None:
        out["iso6336_note"] = iso_note
    return out


def _print_human(summary: dict[str, Any], written: list[str]) -> None:
    print(f"geardyn stiffness: {summary['source']}: {summary['pair']}")
    print(
        f"  model: potential energy method, foundation {'on' if summary['foundation'] else 'off'}, "
        f"{summary['samples_per_mesh']} samples per mesh, quadrature order {summary['quad_order']}"
    )
    print(
        f"  mesh stiffness (healthy): min {summary['k_min_N_per_m']:.4g}  mean {summary['k_mean_N_per_m']:.4g}"
        f"  max {summary['k_max_N_per_m']:.4g} N/m"
    )
    iso = summary["iso6336_c_gamma_N_per_m"]
    if iso is None:
        print(f"  ISO 6336-1 method B: not applicable ({summary['iso6336_note']})")
    else:
        print(f"  ISO 6336-1 method B c_gamma_alpha {iso:.4g} N/m: PEM mean / ISO = {summary['mean_over_iso6336']:.3f}")
    print(f"  Hertz contact stiffness {summary['hertz_N_per_m']:.4g} N/m")
    if "n_faults" in summary:
        print(f"  damaged: {summary['n_faults']} pit(s); table over {summary['period_rad'] * 180 / math.pi:.4g} deg "
              f"of pinion rotation ({summary['n_mesh_cycles']} mesh cycles)")
        if "mean_loss_percent" in summary:
            where = ""
            if summary.get("damaged_tooth") is not None:
                where = f" on {summary['damaged_gear']} tooth {summary['damaged_tooth']}"
            print(
                f"  stiffness loss{where}: mean {summary['mean_loss_percent']:.3g} %, largest "
                f"{summary['max_loss_percent']:.3g} % at {summary['max_loss_angle_deg']:.4g} deg; "
                f"damaged min {summary['k_min_damaged_N_per_m']:.4g} N/m"
            )
        print(
            f"  computed in {summary['wall_time_s'] * 1e3:.1f} ms (damaged revolution; healthy mesh "
            f"{summary['wall_time_healthy_s'] * 1e3:.1f} ms)"
        )
    else:
        print(f"  computed in {summary['wall_time_s'] * 1e3:.1f} ms")
    for path in written:
        print(f"  wrote {path}")


def run(args) -> int:
    from geardyn.io import atomic_path
    from geardyn.stiffness.mesh import stiffness_from_config
    from geardyn.stiffness.faults.summary import damage_summary

    config, name = common.load_source(args)
    _check_outputs(args)
    pair = config.pair

    faults = common.faults_from_args(args, config)
    flags = {"foundation": args.foundation, "samples_per_mesh": args.samples_per_mesh, "quad_order": args.quad_order}
    healthy = stiffness_from_config(config, faults=(), **flags)
    summary = _summary(name, pair, healthy)
    damaged = None
    if faults:
        damaged = stiffness_from_config(config, faults=faults, **flags)
        damage = damage_summary(damaged, healthy)
        clash = sorted(set(damage) & set(summary))
        if clash:  # a silent overwrite would hide the healthy figures
            raise RuntimeError(f"damage_summary keys clash with the stiffness summary: {clash}")
        summary.update(damage)
        summary["n_faults"] = len(faults)
        # the pits themselves (SI), so that the run can be repeated from its JSON
        summary["faults"] = [dataclasses.asdict(f) for f in faults]
        summary["n_mesh_cycles"] = damaged.n_mesh_cycles
        summary["period_rad"] = damaged.period
        summary["wall_time_healthy_s"] = healthy.wall_time_s
        summary["wall_time_s"] = damaged.wall_time_s

    written: list[str] = []
    with ExitStack() as stack:  # both files appear, or neither
        if args.out is not None:
            tmp = stack.enter_context(atomic_path(args.out))
            if Path(args.out).suffix.lower() == ".nc":
                _write_netcdf(tmp, damaged if damaged is not None else healthy, healthy, summary)
            elif damaged is None:
                _write_csv(tmp, healthy)
            else:
                _write_csv(tmp, damaged, healthy)
            written.append(args.out)
        if args.plot is not None:
            from geardyn.report.plot_stiffness import figure_tvms

            tmp = stack.enter_context(atomic_path(args.plot))
            fig = figure_tvms(healthy, damaged=damaged, title=f"{name}: {pair.describe()}")
            common.save_figure(fig, tmp, args.plot)
            written.append(args.plot)

    if args.json:
        common.print_json(summary)
    else:
        _print_human(summary, written)
    return 0
