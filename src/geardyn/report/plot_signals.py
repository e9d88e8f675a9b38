"""Figures of the vibration analysis: time record, spectrum with labelled sidebands,
spectrogram, and the seed's Figs. 4–6 side by side on common scales.

Plot functions take results (a :class:`~geardyn.signals.Signal`, an
:class:`~geardyn.signals.AnalysisResult`, a
:class:`~geardyn.signals.timefreq.TimeFrequencyMap`) and an optional ``ax``, and return the
figure.
"""

from __future__ import annotations

import numpy as np

from geardyn.report._figure import new_axes, new_figure

__all__ = ["plot_analysis", "plot_condition_comparison", "plot_signal_spectrum", "plot_spectrogram", "plot_time"]

# display scale of a unit: (factor, label)
_SCALES = {"m": (1e6, "µm"), "N": (1.0, "N"), "m/s^2": (1.0, "m/s²"), "rad": (1e6, "µrad")}


def _scale(unit: str) -> tuple[float, str]:
    return _SCALES.get(unit, (1.0, unit))


def plot_time(signal, *, t_start: float = 0.0, t_stop: float | None = None, remove_mean: bool = True,
              ax=None, ylim=None, label: str | None = None):
    """The record over [t_start, t_stop) s (default the first second, or the whole record).

    Parameters
    ----------
    signal
        A :class:`~geardyn.signals.Signal`.
    t_start, t_stop
        Window, s.
    remove_mean
        Plot the fluctuation about the mean (a DTE's static part hides its vibration).
    ax
        Axes to draw into; a new figure when omitted.
    ylim
        Common y-limits (display units) when comparing records.
    label
        Panel title.
    """
    ax = new_axes(ax, (8.0, 3.0))
    if t_stop is None:
        t_stop = min(signal.duration, t_start + 1.0)
    seg = signal.segment(t_start, t_stop)
    f, unit = _scale(seg.unit)
    x = seg.samples - (seg.samples.mean() if remove_mean else 0.0)
    ax.plot(seg.time + t_start, f * x, lw=0.5, color="C0")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{seg.channel} ({unit})" + (" − mean" if remove_mean else ""))
    if ylim is not None:
        ax.set_ylim(ylim)
    if label:
        ax.set_title(label, fontsize=9)
    ax.grid(alpha=0.3)
    return ax.figure


def plot_signal_spectrum(result, *, fmax: float | None = None, label_strongest: int = 5, ax=None, ylim=None,
                         label: str | None = None, log: bool = True):
    """The amplitude spectrum with the mesh harmonics marked and the strongest sidebands labelled.

    Parameters
    ----------
    result
        An :class:`~geardyn.signals.AnalysisResult`.
    fmax
        Upper frequency, Hz (default 3.5 × f_mesh).
    label_strongest
        How many of the strongest sidebands get a text label (all are marked).
    ax
        Axes to draw into; a new figure when omitted.
    ylim
        Common y-limits (display units).
    label
        Panel title.
    log
        Logarithmic amplitude axis.
    """
    ax = new_axes(ax, (8.0, 3.0))
    spec, table = result.spectrum, result.sidebands
    f, unit = _scale(spec.unit)
    fm = table.mesh_frequency
    fmax = 3.5 * fm if fmax is None else fmax
    keep = (spec.freq > 0) & (spec.freq <= fmax)
    ax.plot(spec.freq[keep], f * spec.amplitude[keep], lw=0.6, color="0.25")
    for row in table.lines:
        if row.freq > fmax or not np.isfinite(row.amplitude):
            continue
        if row.shaft is None:
            ax.axvline(row.freq, color="C3", lw=0.6, ls="--", alpha=0.6)
        else:
            ax.plot(row.line_freq, f * row.amplitude, "v" if row.shaft == "pinion" else "^", ms=3.5,
                    color="C0" if row.shaft == "pinion" else "C2")
    for row in table.strongest(label_strongest):
        if row.freq <= fmax:
            ax.annotate(row.label, (row.line_freq, f * row.amplitude), xytext=(2, 4), textcoords="offset points",
                        fontsize=6.5, rotation=60)
    for row in table.lines:
        if row.shaft is None and row.freq <= fmax:
            ax.text(row.freq, 1.0, f" {row.label}", transform=ax.get_xaxis_transform(), fontsize=7, color="C3",
                    va="top")
    if log:
        ax.set_yscale("log")
        if ylim is None:  # 140 dB below the top: a noise-free run's round-off floor is not of interest
            top = float(np.max(f * spec.amplitude[keep]))
            ylim = (top * 1e-7, top * 3)
    if ylim is not None:
        ax.set_ylim(ylim)
    ax.set_xlim(0, fmax)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"amplitude ({unit})")
    if label:
        ax.set_title(label, fontsize=9)
    ax.grid(alpha=0.3, which="both")
    return ax.figure


def plot_spectrogram(tfmap, *, fmax: float | None = None, harmonics: int = 3, ax=None, vmin=None, vmax=None,
                     label: str | None = None, colorbar: bool = True):
    """A spectrogram or scalogram (amplitude in dB re its maximum unless vmin/vmax given) with
    the mesh harmonics overlaid.

    Parameters
    ----------
    tfmap
        A :class:`~geardyn.signals.timefreq.TimeFrequencyMap`.
    fmax
        Upper frequency, Hz (default 3.5 × f_mesh, or the map's top).
    harmonics
        Mesh harmonics to overlay.
    ax
        Axes to draw into; a new figure when omitted.
    vmin, vmax
        Colour limits in dB re 1 display unit (common limits when comparing records).
    label
        Panel title.
    colorbar
        Draw a colour bar.
    """
    ax = new_axes(ax, (8.0, 3.0))
    f, unit = _scale(tfmap.unit)
    fm = tfmap.mesh_frequency
    fmax = (3.5 * fm if fm else tfmap.freq[-1]) if fmax is None else fmax
    keep = tfmap.freq <= fmax
    db = 20 * np.log10(np.maximum(f * tfmap.amplitude[keep], 1e-30))
    if vmax is None:
        vmax = float(db.max())
    if vmin is None:
        vmin = vmax - 60.0
    mesh = ax.pcolormesh(tfmap.time, tfmap.freq[keep], db, shading="nearest", vmin=vmin, vmax=vmax, cmap="magma",
                         rasterized=True)
    if tfmap.method == "cwt":
        ax.set_yscale("log")
    if fm:
        for n in range(1, harmonics + 1):
            if n * fm <= fmax:
                ax.axhline(n * fm, color="w", lw=0.6, ls=":")
    ax.set_ylim(tfmap.freq[keep][0], fmax)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("frequency (Hz)")
    if label:
        ax.set_title(label, fontsize=9)
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=f"dB re 1 {unit}")
    return ax.figure


def plot_analysis(signal, result, tfmap, *, t_window: float | None = None, fmax: float | None = None):
    """Time record, spectrum with labelled sidebands and spectrogram of one record.

    Parameters
    ----------
    signal
        The analysed :class:`~geardyn.signals.Signal`.
    result
        Its :class:`~geardyn.signals.AnalysisResult`.
    tfmap
        Its spectrogram.
    t_window
        Length of the time panel, s (default one pinion revolution, at most the record).
    fmax
        Upper frequency of the spectrum and spectrogram, Hz.
    """
    fig = new_figure((8.5, 8.0))
    axes = fig.subplots(3, 1)
    rev = 1.0 / signal.shaft_frequency("pinion") if signal.speed else signal.duration
    t_window = min(signal.duration, rev if t_window is None else t_window)
    plot_time(signal, t_stop=t_window, ax=axes[0], label=f"{signal.channel}: {signal.source}")
    plot_signal_spectrum(result, fmax=fmax, ax=axes[1])
    plot_spectrogram(tfmap, fmax=fmax, ax=axes[2])
    return fig


def plot_condition_comparison(cases, *, t_window: float | None = None, fmax: float | None = None,
                              dynamic_range_dB: float = 80.0):
    """Several conditions side by side (columns) on common scales: time record, spectrum with
    labelled sidebands, spectrogram (rows) — the seed's Figs. 4–6 in one figure.

    Parameters
    ----------
    cases
        Sequence of (title, signal, AnalysisResult, TimeFrequencyMap).
    t_window
        Length of the time panels, s (default one pinion revolution).
    fmax
        Upper frequency, Hz (default 3.5 × f_mesh).
    dynamic_range_dB
        Colour range of the spectrograms below their common maximum, dB.
    """
    n = len(cases)
    fig = new_figure((4.2 * n, 9.0))
    axes = fig.subplots(3, n, squeeze=False)
    first_sig = cases[0][1]
    rev = 1.0 / first_sig.shaft_frequency("pinion")
    t_window = min(first_sig.duration, rev if t_window is None else t_window)
    fs_, _ = _scale(first_sig.unit)
    lim = max(float(np.max(np.abs(s.samples - s.samples.mean()))) for _, s, _, _ in cases) * fs_ * 1.05
    fm = cases[0][2].sidebands.mesh_frequency
    fmax = 3.5 * fm if fmax is None else fmax
    amps = [r.spectrum.amplitude[(r.spectrum.freq > 0) & (r.spectrum.freq <= fmax)] for _, _, r, _ in cases]
    top = max(float(a.max()) for a in amps) * fs_
    spec_lim = (top * 10 ** (-dynamic_range_dB / 20), top * 3)
    vmax = max(float(20 * np.log10(np.max(fs_ * m.amplitude[m.freq <= fmax]))) for _, _, _, m in cases)
    for j, (title, sig, res, tfm) in enumerate(cases):
        plot_time(sig, t_stop=t_window, ax=axes[0, j], ylim=(-lim, lim), label=title)
        plot_signal_spectrum(res, fmax=fmax, ax=axes[1, j], ylim=spec_lim)
        plot_spectrogram(tfm, fmax=fmax, ax=axes[2, j], vmin=vmax - dynamic_range_dB, vmax=vmax,
                         colorbar=(j == n - 1))
    return fig
