"""Study: indicators and strongest sidebands of classic-19-48, healthy / 25 % / 50 % pitting.

Plain script, outside the test run:

    python benchmarks/study_signals.py [--rpm 100 1000] [--snr-db 40] [--figures DIR] [--json]

For each speed and severity it simulates the periodic steady state (3 s at 100 rpm, 1 s
otherwise), and analyses the DTE and the housing accelerometer (default transfer path,
pinion bearing) noise-free and with seeded white noise at ``--snr-db``; the noisy records of
one speed and channel also form an ensemble (healthy baseline) for NA4/NA4*. It prints
Markdown tables (the numbers quoted in docs/signals.md) and, with ``--figures``, writes the
seed's Figs. 4–6 comparison for each speed and channel.
"""

from __future__ import annotations

import argparse
import json
import math

KEYS = ("rms", "crest_factor", "kurtosis", "fm0", "fm4", "m6a", "m8a", "na4", "nb4", "energy_ratio",
        "sideband_level_factor", "sideband_index", "sideband_energy_ratio")


def _fmt(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.4g}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rpm", type=float, nargs="*", default=[100.0, 1000.0])
    ap.add_argument("--snr-db", type=float, default=40.0)
    ap.add_argument("--figures", default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    from geardyn.presets import load_preset
    from geardyn.signals import analyze_ensemble
    from geardyn.signals.conditions import condition_cases

    cfg = load_preset("classic-19-48")
    out = []
    for rpm in args.rpm:
        duration = 3.0 if rpm < 300 else 1.0
        for channel in ("dte", "housing_acc"):
            clean = condition_cases(cfg, speed=rpm * math.pi / 30, duration=duration, channel=channel)
            noisy = condition_cases(cfg, speed=rpm * math.pi / 30, duration=duration, channel=channel, snr_db=args.snr_db, seed=10)
            ens = analyze_ensemble([c.signal for c in noisy], baseline=1)
            for c, n, e in zip(clean, noisy, ens.records):
                out.append({
                    "rpm": rpm, "channel": channel, "unit": c.signal.unit, "case": c.label, "severity": c.severity,
                    "clean": c.result.indicators, "noisy": n.result.indicators,
                    "noisy_ensemble": {k: e.indicators[k] for k in ("na4", "na4_star", "nb4", "nb4_star")},
                    "strongest_sidebands": [{"label": r.label, "amplitude": r.amplitude, "level_dB": r.level_dB}
                                            for r in c.result.sidebands.strongest(5)],
                    "mesh_amplitude": c.result.sidebands.get("fm").amplitude,
                })
            if args.figures:
                from pathlib import Path

                from geardyn.report.plot_signals import plot_condition_comparison

                fig = plot_condition_comparison([c.as_tuple() for c in clean])
                fig.savefig(Path(args.figures) / f"conditions_{rpm:g}rpm_{channel}.png", dpi=110)
    if args.json:
        print(json.dumps(out, default=float))
        return 0
    for rpm in args.rpm:
        for channel in ("dte", "housing_acc"):
            rows = [r for r in out if r["rpm"] == rpm and r["channel"] == channel]
            print(f"\n### {rpm:g} rpm, {channel} ({rows[0]['unit']}), noise-free / {args.snr_db:g} dB SNR\n")
            print("| indicator | " + " | ".join(r["case"].split(",")[0] for r in rows) + " |")
            print("|---|" + "---|" * len(rows))
            for k in KEYS:
                print(f"| {k} | " + " | ".join(f"{_fmt(r['clean'][k])} / {_fmt(r['noisy'][k])}" for r in rows) + " |")
            for k in ("na4", "na4_star", "nb4", "nb4_star"):
                print(f"| {k} (ensemble, noisy) | " + " | ".join(_fmt(r["noisy_ensemble"][k]) for r in rows) + " |")
            for r in rows:
                side = ", ".join(f"{s['label']} {s['amplitude']:.3g} ({s['level_dB']:.1f} dB)"
                                 for s in r["strongest_sidebands"])
                print(f"\n{r['case']}: fm {r['mesh_amplitude']:.4g}; strongest sidebands: {side}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
