"""A plain reference implementation of :func:`geardyn.signals.analyze`, for tests and benchmarks.

Written the obvious way, independently of the fast path: a Python loop over revolutions
for the TSA, ``scipy.signal.periodogram`` for the spectrum, ``scipy.stats`` moments, an
explicit loop over DFT lines for the order-domain signals, ``scipy.signal.hilbert`` for the
envelope, and a loop over the expected sideband frequencies. It handles constant-speed
records with an integer number of samples per revolution (what a geardyn run is).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.signal
import scipy.stats

from geardyn.signals.signal import Signal

__all__ = ["reference_analysis"]


def _keep_lines(x: np.ndarray, keep) -> np.ndarray:
    n = x.size
    X = np.fft.fft(x)
    out = np.zeros(n, dtype=complex)
    for k in range(n):
        order = k if k <= n // 2 else n - k  # the mirror line of a real signal
        if keep(order):
            out[k] = X[k]
    return np.real(np.fft.ifft(out))


def reference_analysis(signal: Signal, *, shaft: str = "pinion", shaft_harmonics: int = 2, harmonics: int = 3,
                       sidebands: int = 3, window: str = "hann", ser_sidebands: int = 6) -> dict:
    """Indicators and sideband amplitudes by the plain method (see the module docstring).

    Parameters
    ----------
    signal
        A constant-speed record with an integer number of samples per revolution of ``shaft``.
    shaft
        ``"pinion"`` or ``"gear"``.
    shaft_harmonics, harmonics, sidebands, window, ser_sidebands
        As in :class:`geardyn.signals.AnalysisOptions`.

    Returns
    -------
    dict with ``indicators`` (name → value) and ``sidebands`` (label → amplitude).
    """
    x = signal.samples
    if signal.periodic and signal.period_samples:  # whole periods, and whole pinion revolutions if any
        unit = signal.period_samples
        rev = int(round(signal.fs / signal.shaft_frequency("pinion")))
        if x.size >= math.lcm(unit, rev):
            unit = math.lcm(unit, rev)
        x = x[: (x.size // unit) * unit]
    fs = signal.fs
    z1, z2 = signal.n_teeth
    f1 = signal.shaft_frequency("pinion")
    f2 = signal.shaft_frequency("gear")
    z = z1 if shaft == "pinion" else z2
    n_rev_samples = int(round(fs / (f1 if shaft == "pinion" else f2)))
    n_rev = x.size // n_rev_samples
    tsa = np.zeros(n_rev_samples)
    for i in range(n_rev):
        tsa += x[i * n_rev_samples:(i + 1) * n_rev_samples]
    tsa /= n_rev

    def shaft_order(o):
        return 1 <= o <= shaft_harmonics

    def mesh(o):
        return o >= 1 and o % z == 0

    def side(o):
        return not mesh(o) and ((o + 1) % z == 0 and o + 1 >= z or (o - 1) % z == 0 and o - 1 >= z)

    regular = _keep_lines(tsa, lambda o: shaft_order(o) or mesh(o) or side(o))
    difference = _keep_lines(tsa, lambda o: o != 0 and not (shaft_order(o) or mesh(o) or side(o)))
    residual = _keep_lines(tsa, lambda o: o != 0 and not (shaft_order(o) or mesh(o)))
    n = tsa.size
    band = np.zeros(n)
    B = (z - 1) // 2
    band = _keep_lines(tsa, lambda o: z - B <= o <= z + B)
    envelope = np.abs(scipy.signal.hilbert(band))
    amps = np.abs(np.fft.rfft(tsa)) * 2 / n

    def moment_ratio(v, m):
        return scipy.stats.moment(v, m) / scipy.stats.moment(v, 2) ** (m / 2)

    xc = x - x.mean()
    rms = math.sqrt(np.mean(xc**2))
    mesh_sum = sum(amps[k * z] for k in range(1, harmonics + 1) if k * z < amps.size)
    k6 = min(ser_sidebands, (z - 1) // 2)
    ser = sum(amps[z - k] + amps[z + k] for k in range(1, k6 + 1)) / amps[z]
    tsa_std = np.std(tsa)
    indicators = {
        "rms": rms, "peak": float(np.max(np.abs(xc))), "p2p": float(np.ptp(x)),
        "crest_factor": float(np.max(np.abs(xc))) / rms,
        "kurtosis": float(scipy.stats.kurtosis(x, fisher=False)),
        "fm0": float(np.ptp(tsa)) / mesh_sum,
        "fm4": moment_ratio(difference, 4), "m6a": moment_ratio(difference, 6), "m8a": moment_ratio(difference, 8),
        "na4": moment_ratio(residual, 4), "nb4": moment_ratio(envelope, 4),
        "energy_ratio": float(np.std(difference) / np.std(regular)),
        "sideband_level_factor": float((amps[z - 1] + amps[z + 1]) / tsa_std),
        "sideband_index": float((amps[z - 1] + amps[z + 1]) / 2),
        "sideband_energy_ratio": float(ser),
    }
    coherent = bool(signal.periodic and signal.period_samples) and window in (None, "boxcar")
    w = "boxcar" if (window is None and signal.periodic) else (window or "hann")
    freq, power = scipy.signal.periodogram(x, fs=fs, window=w, scaling="spectrum", detrend=False)
    amp = np.sqrt(2 * power)  # a sine's power A²/2 in the "spectrum" scaling
    df = fs / x.size
    lines = {}
    fm = z1 * f1
    for h in range(1, harmonics + 1):
        head = "fm" if h == 1 else f"{h}fm"
        for label, f, fshaft in [(head, h * fm, None)] + [
                (f"{head}{'+' if k > 0 else '-'}{abs(k)}f{i}", h * fm + k * fsh, fsh)
                for i, (fsh, zz) in enumerate(((f1, z1), (f2, z2)), start=1)
                for k in [k for k in range(-min(sidebands, (zz - 1) // 2), min(sidebands, (zz - 1) // 2) + 1) if k]]:
            pos = f / df
            if coherent:
                if abs(pos - round(pos)) > 1e-6:
                    continue
                lines[label] = float(amp[int(round(pos))])
            else:
                if fshaft is not None and fshaft < 3 * df:
                    continue
                lines[label] = float(max(amp[int(math.floor(pos))], amp[int(math.ceil(pos))]))
    return {"indicators": indicators, "sidebands": lines}
