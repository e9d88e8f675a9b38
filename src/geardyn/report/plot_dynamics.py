"""Figures of the 6-DOF dynamics: Campbell diagram, time records.

Plot functions take results and an optional ``ax`` and return the figure; without ``ax`` they
build a :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot state).
"""

from __future__ import annotations

import numpy as np

from geardyn.report._figure import new_axes, new_figure

__all__ = ["plot_campbell", "plot_response", "plot_simulation"]


def _new_axes(ax, size=(8.0, 5.0)):
    return new_axes(ax, size)


def plot_campbell(modal, *, rpm_max: float | None = None, harmonics=(1, 2, 3, 4), ax=None):
    """Campbell diagram: mesh harmonics n·f_mesh(rpm) against the natural frequencies.

    Overdamped modes (ζ ≥ 1) are not resonances: they are drawn greyed and dashed and
    labelled "overdamped".

    Parameters
    ----------
    modal
        A :class:`~geardyn.dynamics.modal.ModalResult`.
    rpm_max
        Speed axis limit, rpm; default 1.2 × the highest first-harmonic critical speed.
    harmonics
        Mesh harmonics n to draw.
    ax
        Axes to draw into; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = _new_axes(ax)
    z1 = modal.n_teeth_pinion
    fn = np.asarray(modal.natural_frequencies)
    if rpm_max is None:
        rpm_max = 1.2 * 60 * fn[-1] / (min(harmonics) * z1)
    rpm = np.array([0.0, rpm_max])
    for n in harmonics:
        ax.plot(rpm, n * rpm * z1 / 60, lw=1.2, label=rf"{n}$\times f_\mathrm{{mesh}}$")
    zeta = np.asarray(modal.damping_ratios)
    over = zeta >= 1.0  # overdamped: decays without oscillating, no resonance
    for i, f in enumerate(fn):
        if over[i]:
            ax.axhline(f, color="0.75", lw=0.8, ls=(0, (4, 3)))
            text, color = f"  mode {i + 1}: {f:.0f} Hz, overdamped (ζ={zeta[i]:.3g})", "0.55"
        else:
            ax.axhline(f, color="0.4", lw=0.8, ls="--")
            text, color = f"  mode {i + 1}: {f:.0f} Hz (ζ={zeta[i]:.3f})", "k"
        ax.text(rpm_max, f, text, va="center", ha="left", fontsize=8, clip_on=False, color=color)
    crit = [r for r in modal.critical_speeds(harmonics) if r["rpm"] <= rpm_max]
    res = [r for r in crit if not over[r["mode"] - 1]]
    dead = [r for r in crit if over[r["mode"] - 1]]
    if res:
        ax.plot([r["rpm"] for r in res], [r["natural_frequency_Hz"] for r in res], "o", mfc="none",
                color="k", ms=5, label="critical speeds")
    if dead:
        ax.plot([r["rpm"] for r in dead], [r["natural_frequency_Hz"] for r in dead], "o", mfc="none",
                color="0.7", ms=5, label="overdamped mode (no resonance)")
    ax.set_xlim(0, rpm_max)
    ax.set_ylim(0, 1.1 * max(harmonics) * rpm_max * z1 / 60 if fn[-1] > max(harmonics) * rpm_max * z1 / 60
                else 1.1 * fn[-1])
    ax.set_xlabel("pinion speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Campbell diagram (mean mesh stiffness)")
    # lower right is free: the harmonic lines leave it below the first one
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    return ax.figure


def plot_response(result, *, quantity: str = "dte", ax=None):
    """A time record of a :class:`~geardyn.dynamics.results.SimulationResult`.

    Parameters
    ----------
    result
        The simulation result.
    quantity
        ``"dte"`` (plotted in µm), ``"mesh_force"`` (N), ``"mesh_stiffness"`` (N/m) or
        ``"acc_y1"`` (pinion lateral acceleration, m/s²), against time in s.
    ax
        Axes to draw on; default: a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ParameterError
        An unknown ``quantity``.
    """
    ax = _new_axes(ax, (9.0, 3.5))
    data = {
        "dte": (result.dte * 1e6, "DTE [µm]"),
        "mesh_force": (result.mesh_force, "mesh force [N]"),
        "mesh_stiffness": (result.mesh_stiffness, "k(t) [N/m]"),
        "acc_y1": (result.acceleration[:, 0], "pinion lateral acceleration [m/s²]"),
    }
    if quantity not in data:
        from geardyn.errors import ParameterError

        raise ParameterError(f"quantity={quantity!r} must be one of {', '.join(data)}")
    y, label = data[quantity]
    ax.plot(result.time, y, lw=0.7)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(label)
    ax.set_title(f"{result.solver}, {result.speed * 30 / np.pi:.0f} rpm")
    return ax.figure


def plot_simulation(result, *, n_mesh: int = 4, n_harmonics: int = 6):
    """DTE and dynamic mesh force over a few mesh periods, and the DTE amplitude spectrum.

    Parameters
    ----------
    result
        A :class:`~geardyn.dynamics.results.SimulationResult`.
    n_mesh
        Mesh periods shown in the time panels (healthy runs). A pitted run (a stiffness table
        over several mesh cycles) shows one table period (a revolution of the damaged gear).
    n_harmonics
        Mesh harmonics marked in the spectrum.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = new_figure((9.0, 7.5))
    ax_dte, ax_force, ax_spec = fig.subplots(3, 1, gridspec_kw={"height_ratios": [1, 1, 1.1]})
    s = result.sampling
    f_mesh = s.mesh_frequency
    per = s.samples_per_period if s.n_mesh_cycles > 1 else n_mesh * s.samples_per_mesh
    n = min(result.time.size, per)
    t_ms = result.time[:n] * 1e3
    ax_dte.plot(t_ms, result.dte[:n] * 1e6, lw=0.9, color="C0")
    ax_dte.set_ylabel("DTE [µm]")
    ax_force.plot(t_ms, result.mesh_force[:n], lw=0.9, color="C3")
    ax_force.set_ylabel("mesh force [N]")
    ax_force.set_xlabel("time [ms]")
    shown = "one revolution of the damaged gear" if s.n_mesh_cycles > 1 and n == per else \
        f"{n / s.samples_per_mesh:.3g} mesh periods"
    ax_dte.set_title(f"{result.solver}, {result.speed * 30 / np.pi:.6g} rpm, "
                     rf"$f_\mathrm{{mesh}}$ = {f_mesh:.6g} Hz: {shown}", fontsize=10)
    for ax in (ax_dte, ax_force):
        ax.set_xlim(t_ms[0], t_ms[-1] if n > 1 else 1.0)
        ax.grid(True, lw=0.3, alpha=0.5)
        # mesh-period ticks as faint verticals
        for m in range(1, int(n / s.samples_per_mesh) + 1):
            if s.n_mesh_cycles == 1 or n != per:
                ax.axvline(m * 1e3 / f_mesh, color="0.85", lw=0.6, zorder=0)
    # single-sided amplitude spectrum of the DTE about its mean, over whole table periods
    # when the record holds one or more (no leakage, see the sampling rule)
    n_spec = result.dte.size
    if n_spec >= s.samples_per_period:
        n_spec -= n_spec % s.samples_per_period
    x = result.dte[:n_spec] - np.mean(result.dte[:n_spec])
    amp = np.abs(np.fft.rfft(x)) * 2 / max(x.size, 1)
    freq = np.fft.rfftfreq(x.size, d=s.dt)
    f_max = min(freq[-1], (n_harmonics + 0.5) * f_mesh) if freq.size > 1 else f_mesh
    keep = freq <= f_max
    ax_spec.plot(freq[keep], amp[keep] * 1e6, lw=0.8, color="C0")
    for h in range(1, n_harmonics + 1):
        if h * f_mesh <= f_max:
            ax_spec.axvline(h * f_mesh, color="C1", lw=0.8, ls=":", zorder=0)
            ax_spec.text(h * f_mesh, 1.0, rf"{h}$f_\mathrm{{mesh}}$", transform=ax_spec.get_xaxis_transform(),
                         ha="center", va="bottom", fontsize=8, color="C1")
    ax_spec.set_xlim(0, f_max)
    ax_spec.set_xlabel("frequency [Hz]")
    ax_spec.set_ylabel("DTE amplitude [µm]")
    ax_spec.grid(True, lw=0.3, alpha=0.5)
    ax_spec.set_title(f"DTE amplitude spectrum ({n_spec} samples, "
                      f"resolution {1 / (x.size * s.dt):.3g} Hz)", fontsize=10, pad=14)
    return fig
