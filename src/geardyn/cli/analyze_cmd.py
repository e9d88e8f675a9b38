"""``geardyn analyze``: spectra, sidebands and condition indicators of runs or measured signals.

Several files are one ensemble in the order given (a healthy baseline first): NA4/NB4 use
the running mean variance of the records so far, NA4*/NB4* the baseline's.
"""

from __future__ import annotations

import math
import sys
import time

from geardyn.cli import common


def register(sub) -> None:
    p = sub.add_parser(
        "analyze",
        help="spectra, sidebands and condition indicators of runs or measured signals",
        description="Analyse geardyn runs (.nc) or measured signals (.csv, .wav, .nc, .h5): amplitude "
        "spectrum, mesh harmonics and sidebands, synchronous average, condition indicators (RMS, kurtosis, "
        "FM0, FM4, M6A, M8A, NA4, NB4, energy ratio, sideband factors). Several files form one ensemble in "
        "the order given.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="signal files, in time order")
    p.add_argument("--channel", metavar="NAME", default=None,
                   help="channel: a run variable (dte, mesh_force, y1_ddot, housing_acc, ...), a CSV column "
                   "(name or 0-based index), a NetCDF variable, an HDF5 dataset or a WAV channel index")
    p.add_argument("--fs", metavar="HZ", default=None,
                   help='sampling frequency when the file does not give it: Hz, or a quantity such as "51.2 kHz"')
    p.add_argument("--rpm", metavar="RPM", default=None,
                   help='speed of --shaft: rev/min, or a quantity with an angle such as "157 rad/s"')
    p.add_argument("--teeth", metavar="Z1,Z2", default=None, help="teeth of the pinion and the gear, e.g. 19,48")
    p.add_argument("--shaft", choices=("pinion", "gear"), default="pinion",
                   help="shaft that --rpm refers to and that is averaged (default pinion)")
    p.add_argument("--tach", metavar="NAME", default=None,
                   help="once-per-revolution tachometer channel of --shaft (variable speed)")
    p.add_argument("--window", metavar="NAME", default=None,
                   help="spectrum window (hann, flattop, ...; default boxcar for steady runs, else hann)")
    p.add_argument("--baseline", metavar="N", type=int, default=1, help="records in the NA4*/NB4* baseline (default 1)")
    p.add_argument("--plot", metavar="DIR", type=common.folder_name, default=None,
                   help="write one figure per file (time, spectrum with sidebands, spectrogram) into DIR")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=run)


def _teeth(text):
    from geardyn.errors import SignalError

    if text is None:
        return None
    parts = [t.strip() for t in text.split(",")]
    try:
        z = tuple(int(t) for t in parts)
    except ValueError:
        z = ()
    if len(z) != 2 or min(z) < 1:
        raise SignalError(f"--teeth {text!r} must be two integers >= 1, e.g. 19,48")
    return z


def _number(text, unit: str, plain: str, name: str):
    """A plain number is in ``plain``; a string with a unit goes through pint (geardyn.units)."""
    from geardyn.units import to_si

    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        return to_si(text, unit, name=name)
    return to_si(f"{value!r} {plain}", unit, name=name)


def _is_plain(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _channel(text):
    return int(text) if text is not None and text.isdigit() else text


def run(args) -> int:
    from pathlib import Path

    from geardyn.errors import ConfigError
    from geardyn.signals import analyze_files

    t0 = time.perf_counter()
    teeth = _teeth(args.teeth)
    plot_dir = None
    if args.plot is not None:
        from geardyn.io import check_writable

        plot_dir = Path(args.plot)
        if plot_dir.exists() and not plot_dir.is_dir():
            raise ConfigError(f"--plot {args.plot!r} must be a folder")
        if plot_dir.is_dir():
            check_writable(plot_dir / "analysis.png")
        elif not plot_dir.parent.is_dir():
            raise ConfigError(f"--plot {args.plot!r}: folder {str(plot_dir.parent)!r} does not exist")
        else:  # a new folder: made once the analysis succeeded, so that a failure leaves nothing
            check_writable(plot_dir)
    # a digit-only channel is an index for CSV/WAV; a run or NetCDF variable is a name
    channel = _channel(args.channel)
    fs = _number(args.fs, "Hz", "Hz", "--fs")
    if args.rpm is not None and not _is_plain(args.rpm):
        from geardyn.units import to_si  # the same rules as simulate --rpm (no bare Hz)

        rpm = to_si(args.rpm, "rad/s", name="--rpm") * 30 / math.pi
    else:
        rpm = _number(args.rpm, "", "", "--rpm")
    signals, ens = analyze_files(args.files, channel=channel, fs=fs, rpm=rpm, teeth=teeth,
                                 shaft=args.shaft, tach=_channel(args.tach), baseline=args.baseline,
                                 window=args.window)
    out = ens.to_dict()
    for rec, path in zip(out["records"], args.files):
        rec["file"] = str(path)
    if plot_dir is not None:
        from geardyn.io import atomic_path
        from geardyn.report.plot_signals import plot_analysis
        from geardyn.signals.timefreq import spectrogram

        written = []
        plot_dir.mkdir(exist_ok=True)
        for i, (sig, res, path) in enumerate(zip(signals, ens.records, args.files)):
            fig = plot_analysis(sig, res, spectrogram(sig))
            target = plot_dir / f"{i + 1:02d}_{Path(path).stem}.png"
            with atomic_path(target) as tmp:
                common.save_figure(fig, tmp, target)
            written.append(str(target))
        out["plots"] = written
    out["wall_time_s"] = time.perf_counter() - t0
    if args.json:
        common.print_json(out)
        return 0
    names = ("rms", "crest_factor", "kurtosis", "fm0", "fm4", "m6a", "m8a", "na4", "nb4", "na4_star",
             "energy_ratio", "sideband_level_factor", "sideband_index", "sideband_energy_ratio")
    for rec in out["records"]:
        unit = rec["unit"] or "-"
        print(f"geardyn analyze: {rec['file']} [{rec['channel']}, {unit}]: {rec['n_samples']} samples at "
              f"{rec['fs_Hz']:.6g} Hz, {rec.get('rpm', float('nan')):.6g} rpm (pinion), f_mesh "
              f"{rec['mesh_frequency_Hz']:.6g} Hz, TSA of {rec['n_revolutions']} {rec['shaft']} revolutions"
              f"{'' if rec['tsa_exact'] else ' (resampled)'}")
        print("  " + ", ".join(f"{k} {rec[k]:.4g}" for k in names))
        print("  strongest sidebands: " + ", ".join(
            f"{r['label']} {r['amplitude']:.3g} ({r['level_dB']:.1f} dB)"
            for r in sorted((r for r in rec["sidebands"] if r["shaft"]), key=lambda r: -r["amplitude"])[:5]))
    for p in out.get("plots", []):
        print(f"  wrote {p}")
    print(f"  ({out['wall_time_s']:.3g} s)", file=sys.stderr if args.json else sys.stdout)
    return 0
