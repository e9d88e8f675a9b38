"""``geardyn paper``: the seed paper's figures and tables reproduced as an HTML report."""

from __future__ import annotations

import sys

from geardyn.cli import common

EXECUTORS = ("serial", "processes", "dask")  # kept equal to geardyn.report.paper.build.EXECUTORS (tested)


def register(sub) -> None:
    p = sub.add_parser(
        "paper",
        help="reproduce every figure and table of the seed paper as an HTML report",
        description="Recompute Figs. 3-12 and Tables 1-3 of the seed paper from the library and write "
        "report.html (each result beside the paper's claim and a computed verdict, the errata, validation "
        "and provenance), the figures (PNG, SVG), the tables (CSV), the data behind each figure (NetCDF) and "
        "summary.json into a folder. An earlier report in that folder is replaced atomically.",
    )
    p.add_argument("--out", metavar="DIR", default="paper", help="output folder (default: paper)")
    p.add_argument("--quick", action="store_true",
                   help="a coarser grid (3 speeds, 1 s records), stated in the report; for CI")
    p.add_argument("--executor", choices=EXECUTORS, default="processes",
                   help="processes (default): the parts in parallel in worker processes; dask: the same, with "
                   "the sensitivity study's runs on a local Dask cluster; serial: one after the other in this "
                   "process")
    p.add_argument("--json", action="store_true", help="print one JSON object (the summary) on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    from geardyn.report.paper import build_paper

    progress = sys.stderr.isatty() and not args.json
    res = build_paper(args.out, quick=args.quick, executor=args.executor, progress=progress)
    s = res.summary
    if args.json:
        common.print_json({"out": str(res.out), "report": str(res.report), "wall_time_s": res.wall_time,
                           "files": list(res.files), **{k: v for k, v in s.items() if k != "timing"},
                           "timing": s["timing"]})
        return 0
    counts = s["verdict_counts"]
    print(f"wrote {res.report} ({len(res.files)} files) in {res.wall_time:.1f} s")
    print("verdicts: " + ", ".join(f"{v} {n}" for v, n in counts.items()) + "; not counted: "
          + ", ".join(f"{v} {n}" for v, n in s.get("uncounted_counts", {}).items()))
    for key, part in s["parts"].items():
        status = "" if part["status"] == "done" else f" ({part['status']})"
        print(f"  {key:<12} {part['wall_time_s']:6.2f} s{status}")
    rk = s["timing"]["rk45_estimate"]
    if rk.get("runs"):
        print(f"dynamic runs: {rk['runs']} ({rk['simulated_s']:.4g} s simulated) in {rk['geardyn_s']:.3g} s, measured "
              f"per run; scipy RK45 estimated {rk['rk45_estimated_s']:.3g} s per equal simulated time "
              f"({rk['ratio']:.0f}x), {rk['ratio_equal_result']:.0f}x per equal result")
    return 0
