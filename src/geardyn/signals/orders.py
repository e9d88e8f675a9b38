"""Computed order tracking: a record resampled uniformly in the angle of one shaft.

The shaft angle (in revolutions) is known either from the constant speed, r(t) = f t, or
from a once-per-revolution tachometer: the pulse times t_k are revolutions k of the
tachometer's shaft, interpolated by a cubic spline through (t_k, k) (exact for a linear
run-up, whose angle is quadratic in time), and scaled by z1/z2 when the tachometer is on
the other shaft. The samples are then interpolated by a cubic spline at the times of a
uniform angle grid of N samples per revolution over the whole revolutions of the record
(``scipy.ndimage.map_coordinates``, order 3).
The result is an ordinary :class:`~geardyn.signals.signal.Signal` whose "time" is angle
divided by the mean shaft speed: its spectrum lines are shaft orders × the mean shaft
frequency.

When the speed is constant and fs/f_shaft is an integer (a geardyn run: an integer number
of samples per mesh), nothing is interpolated (``exact``).

References
----------
Fyfe K.R., Munck E.D.S., "Analysis of computed order tracking", Mech. Syst. Signal
Process. 11(2) (1997) 187–205, doi:10.1006/mssp.1996.0056.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geardyn.errors import SignalError
from geardyn.signals.signal import Signal, _check_shaft

__all__ = ["AngleRecord", "angle_domain", "integer_samples_per_rev", "tach_pulses"]

# fs/f_shaft within this relative distance of an integer counts as an integer (float noise of
# fs = samples_per_mesh · f_mesh computed from rpm)
_INTEGER_TOL = 1e-9


@dataclass(frozen=True)
class AngleRecord:
    """A record sampled uniformly in shaft angle.

    Parameters
    ----------
    signal
        The resampled record (fs = samples_per_rev × mean shaft frequency, Hz; constant speed).
    shaft
        The shaft whose angle is the abscissa.
    samples_per_rev
        Samples per revolution of ``shaft``.
    n_revolutions
        Whole revolutions in ``signal`` (its length is n_revolutions × samples_per_rev,
        except for an exact record, which keeps any trailing part revolution).
    exact
        True when no interpolation was needed.
    """

    signal: Signal
    shaft: str
    samples_per_rev: int
    n_revolutions: int
    exact: bool


def integer_samples_per_rev(signal: Signal, shaft: str = "pinion") -> int | None:
    """fs / f_shaft when it is an integer (within float noise) and the speed constant, else None.

    Parameters
    ----------
    signal
        Needs a speed.
    shaft
        ``"pinion"`` or ``"gear"``.
    """
    if signal.tach is not None:
        return None
    ratio = signal.fs / signal.shaft_frequency(shaft)
    n = round(ratio)
    return n if n >= 1 and abs(ratio - n) <= _INTEGER_TOL * ratio else None


def _revolutions_at(signal: Signal, shaft: str):
    """Callable r(t) (revolutions of ``shaft``) and the time range where it is known."""
    if signal.tach is None:
        f = signal.shaft_frequency(shaft)
        return (lambda t: f * np.asarray(t)), 0.0, (signal.n_samples - 1) / signal.fs
    from scipy.interpolate import CubicSpline

    pulses = signal.tach
    scale = 1.0
    if shaft != signal.tach_shaft:
        z1, z2 = signal.require_teeth()
        scale = z1 / z2 if shaft == "gear" else z2 / z1
    spline = CubicSpline(pulses, np.arange(pulses.size, dtype=float))
    t_end = min(pulses[-1], (signal.n_samples - 1) / signal.fs)
    return (lambda t: scale * spline(t)), float(pulses[0]), float(t_end)


def angle_domain(signal: Signal, *, shaft: str = "pinion", samples_per_rev: int | None = None) -> AngleRecord:
    """The record uniformly sampled in the angle of ``shaft`` (see the module docstring).

    Parameters
    ----------
    signal
        A record with a speed or a tachometer.
    shaft
        ``"pinion"`` or ``"gear"``.
    samples_per_rev
        N, samples per revolution of the result. Default: the record's own when it is an
        integer (no interpolation), else ceil(fs / slowest revolution rate) so that no part
        of the record is decimated.

    Raises
    ------
    SignalError
        No speed or tachometer, teeth unknown where needed, fewer than one whole revolution,
        a bad ``samples_per_rev``.
    """
    _check_shaft(shaft)
    if samples_per_rev is not None and (isinstance(samples_per_rev, bool) or int(samples_per_rev) != samples_per_rev
                                        or samples_per_rev < 4):
        raise SignalError(f"samples_per_rev={samples_per_rev!r} must be an integer >= 4")
    if signal.tach is None:
        signal.require_speed()
    native = integer_samples_per_rev(signal, shaft) if signal.tach is None else None
    if native is not None and samples_per_rev in (None, native):
        n_rev = signal.n_samples // native
        if n_rev < 1:
            raise SignalError(_too_short(signal, shaft, native / signal.fs))
        return AngleRecord(signal=signal, shaft=shaft, samples_per_rev=native, n_revolutions=n_rev, exact=True)

    rev, t_lo, t_hi = _revolutions_at(signal, shaft)
    r_lo, r_hi = float(rev(t_lo)), float(rev(t_hi))
    first = math.ceil(r_lo - 1e-9)
    n_rev = int(math.floor(r_hi + 1e-9)) - first
    if n_rev < 1:
        raise SignalError(_too_short(signal, shaft, None))
    t = np.arange(signal.n_samples) / signal.fs
    inside = (t >= t_lo) & (t <= t_hi)
    t_in = t[inside]
    r_in = rev(t_in)
    if np.any(np.diff(r_in) <= 0):
        raise SignalError("the shaft angle from the tachometer is not increasing (a stopped or reversing shaft?)")
    if samples_per_rev is None:
        slowest = float(np.min(np.diff(r_in))) * signal.fs  # rev/s
        samples_per_rev = int(math.ceil(signal.fs / slowest - 1e-9))
        samples_per_rev += samples_per_rev % 2
    n = int(samples_per_rev)
    grid = first + np.arange(n_rev * n) / n
    t_grid = np.interp(grid, r_in, t_in)  # the inverse of a smooth monotone r(t), sample-dense
    # cubic B-spline interpolation of uniform samples at fractional sample positions
    # (scipy.ndimage: an O(n) recursive prefilter in C; ~10x faster than a general
    # make_interp_spline on 10^6 points, with the same interior accuracy; mirror ends)
    from scipy.ndimage import map_coordinates

    values = map_coordinates(signal.samples, [t_grid * signal.fs], order=3, mode="mirror")
    duration = t_grid[-1] + (t_grid[-1] - t_grid[-2]) - t_grid[0] if t_grid.size > 1 else 1.0 / signal.fs
    f_shaft = n_rev / duration  # mean revolution rate, rev/s
    f1 = f_shaft
    if shaft == "gear":
        z1, z2 = signal.require_teeth()
        f1 = f_shaft * z2 / z1
    out = Signal(samples=values, fs=n * f_shaft, unit=signal.unit, channel=signal.channel,
                 speed=2 * math.pi * f1, n_teeth=signal.n_teeth, source=signal.source)
    return AngleRecord(signal=out, shaft=shaft, samples_per_rev=n, n_revolutions=n_rev, exact=False)


def _too_short(signal: Signal, shaft: str, rev_time: float | None) -> str:
    what = f" (one revolution takes {rev_time:.4g} s)" if rev_time else ""
    return (f"channel {signal.channel!r}: the {signal.duration:.4g} s record is shorter than one revolution "
            f"of the {shaft}{what}")


def tach_pulses(samples: np.ndarray, fs: float, *, threshold: float | None = None) -> np.ndarray:
    """Times of the rising edges of a once-per-revolution tachometer signal, s.

    An edge is a crossing of ``threshold`` from below; its time is interpolated linearly
    between the two samples around it.

    Parameters
    ----------
    samples
        (n,) tachometer signal (pulses, or a sine at the shaft frequency).
    fs
        Sampling frequency, Hz.
    threshold
        Crossing level; default halfway between the minimum and the maximum.

    Raises
    ------
    SignalError
        Fewer than two edges found, non-finite samples.
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim != 1 or not np.all(np.isfinite(x)):
        raise SignalError("the tachometer channel must be a finite 1-D array")
    level = 0.5 * (x.min() + x.max()) if threshold is None else float(threshold)
    i = np.flatnonzero((x[:-1] < level) & (x[1:] >= level))
    if i.size < 2:
        raise SignalError(f"the tachometer channel has {i.size} rising edge(s) through {level:.4g}; at least 2 are needed")
    frac = (level - x[i]) / (x[i + 1] - x[i])
    return (i + frac) / fs
