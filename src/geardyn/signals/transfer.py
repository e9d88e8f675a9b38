"""Measured-signal realism: a transfer path to a housing accelerometer, and seeded noise.

Off by default: a geardyn run gives the gear-body motion (DTE, y1, y2, ...), which no
accelerometer measures. To compare a simulation with a measurement like for like:

**Transfer path** (:func:`housing_acceleration`; for a run,
:func:`geardyn.signals.readers.housing_signal`). The force a bearing passes to the housing,
F_b = k_b y + c_b ẏ (the bearing of the pinion by default, or of the gear, or the sum of
both), drives the housing, modelled as a sum of lightly damped structural modes seen at the
sensor. The accelerance (acceleration per force) is

    H(ω) = Σ_i −ω² / (m_i (ω_i² − ω² + 2 i ζ_i ω_i ω)),

with mode i's natural frequency ω_i = 2π f_i, damping ratio ζ_i and modal mass m_i (kg) at
the sensor. It is 0 at DC (the static bearing load is not an acceleration) and tends to
Σ 1/m_i above the modes. It is applied in the frequency domain, which is exact for a
periodic steady state cut to whole periods and, for other records, treats the record as
periodic (an error confined to the first ~1/(ζ_i ω_i) s, 4 ms for the default first mode).

**Noise** (:func:`add_noise`). White Gaussian noise from ``numpy.random.default_rng(seed)``
at a stated SNR = 10 log10(var(x) / σ²) dB, where var(x) is the record's variance (its
fluctuation about the mean).

The modes come from an optional ``[sensor]`` table of the preset or config::

    [sensor]
    source = "pinion_bearing"        # or "gear_bearing", "both"
    snr_db = 30                      # optional
    seed = 0
    [[sensor.modes]]
    frequency = "1.8 kHz"
    damping_ratio = 0.02
    modal_mass = "2 kg"

:data:`DEFAULT_MODES` (1.8, 4.2 and 7.5 kHz; ζ 0.02, 0.03, 0.03; 2, 4, 6 kg) stand for a
small cast gearbox housing; they are illustrative, not measured.

References
----------
Ewins D.J., Modal Testing: Theory, Practice and Application, 2nd ed., Research Studies
Press (2000), ch. 2 (accelerance of a sum of modes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import scipy.fft

from geardyn.errors import ConfigError, SignalError
from geardyn.signals.signal import Signal

__all__ = ["DEFAULT_MODES", "SOURCES", "SensorModel", "StructuralMode", "accelerance", "add_noise",
           "housing_acceleration"]

SOURCES = ("pinion_bearing", "gear_bearing", "both")


@dataclass(frozen=True)
class StructuralMode:
    """One housing mode seen at the sensor.

    Parameters
    ----------
    frequency
        Natural frequency f_i, Hz.
    damping_ratio
        ζ_i, in (0, 1).
    modal_mass
        m_i at the sensor, kg.

    Raises
    ------
    ConfigError
        A value out of range.
    """

    frequency: float
    damping_ratio: float
    modal_mass: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.frequency) and self.frequency > 0):
            raise ConfigError(f"[sensor] mode frequency={self.frequency!r} Hz must be > 0")
        if not (0 < self.damping_ratio < 1):
            raise ConfigError(f"[sensor] mode damping_ratio={self.damping_ratio!r} must lie in (0, 1)")
        if not (math.isfinite(self.modal_mass) and self.modal_mass > 0):
            raise ConfigError(f"[sensor] mode modal_mass={self.modal_mass!r} kg must be > 0")


DEFAULT_MODES = (StructuralMode(1800.0, 0.02, 2.0), StructuralMode(4200.0, 0.03, 4.0),
                 StructuralMode(7500.0, 0.03, 6.0))


@dataclass(frozen=True)
class SensorModel:
    """A housing accelerometer: transfer path and measurement noise.

    Parameters
    ----------
    modes
        The housing modes.
    source
        ``"pinion_bearing"``, ``"gear_bearing"`` or ``"both"`` (sum of the two bearing forces).
    snr_db
        SNR of added white noise, dB; None for none.
    seed
        Seed of the noise generator.

    Raises
    ------
    ConfigError
        An unknown source, no modes, a non-finite SNR.
    """

    modes: tuple[StructuralMode, ...] = DEFAULT_MODES
    source: str = "pinion_bearing"
    snr_db: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ConfigError(f"[sensor] source={self.source!r} must be one of {', '.join(SOURCES)}")
        if not self.modes:
            raise ConfigError("[sensor] needs at least one mode")
        if self.snr_db is not None and not math.isfinite(self.snr_db):
            raise ConfigError(f"[sensor] snr_db={self.snr_db!r} must be finite")

    @classmethod
    def from_mapping(cls, table: Mapping, *, where: str = "[sensor]") -> "SensorModel":
        """Parse a ``[sensor]`` table (see the module docstring); missing keys take defaults.

        Parameters
        ----------
        table
            The TOML table.
        where
            Name for error messages.

        Raises
        ------
        ConfigError
            Unknown keys, values without units, values out of range.
        """
        from geardyn.schema import Key, parse_table

        schema = {"source": Key(kind="str", choices=SOURCES), "snr_db": Key(unit=""), "seed": Key(kind="int"),
                  "modes": Key(kind="tables")}
        values = parse_table(table, schema, where=where)
        modes = DEFAULT_MODES
        if "modes" in values:
            mode_schema = {"frequency": Key(unit="Hz"), "damping_ratio": Key(unit=""), "modal_mass": Key(unit="kg")}
            modes = tuple(
                StructuralMode(**parse_table(r, mode_schema, where=f"{where} mode #{i + 1}", required=tuple(mode_schema)))
                for i, r in enumerate(values["modes"])
            )
        return cls(modes=modes, source=values.get("source", "pinion_bearing"), snr_db=values.get("snr_db"),
                   seed=values.get("seed", 0))


def accelerance(freq, modes=DEFAULT_MODES) -> np.ndarray:
    """H(f) of the module docstring, (m/s²)/N, complex.

    Parameters
    ----------
    freq
        Frequencies, Hz.
    modes
        Structural modes.
    """
    w = 2 * math.pi * np.asarray(freq, dtype=float)
    h = np.zeros(w.shape, dtype=complex)
    for m in modes:
        wi = 2 * math.pi * m.frequency
        h += -(w**2) / (m.modal_mass * (wi**2 - w**2 + 2j * m.damping_ratio * wi * w))
    return h


def housing_acceleration(force: Signal, modes=DEFAULT_MODES) -> Signal:
    """The housing acceleration at the sensor driven by a bearing force (module docstring).

    Parameters
    ----------
    force
        Bearing force record, N.
    modes
        Structural modes.

    Raises
    ------
    SignalError
        A force not in N.
    """
    if force.unit not in ("N", ""):
        raise SignalError(f"the transfer path takes a force in N, got {force.unit!r}")
    x = force.samples
    X = scipy.fft.rfft(x)
    f = np.arange(X.size) * (force.fs / x.size)
    a = scipy.fft.irfft(X * accelerance(f, modes), n=x.size)
    return force.with_samples(a, unit="m/s^2", channel="housing_acc")


def add_noise(signal: Signal, snr_db: float, *, seed: int | np.random.Generator = 0) -> Signal:
    """The record plus white Gaussian noise at SNR = 10 log10(var(x)/σ²) dB.

    Parameters
    ----------
    signal
        The clean record.
    snr_db
        Signal-to-noise ratio, dB.
    seed
        Seed or ``numpy.random.Generator`` of the noise.

    Raises
    ------
    SignalError
        A non-finite SNR or a constant record.
    """
    if not math.isfinite(snr_db):
        raise SignalError(f"snr_db={snr_db!r} must be finite")
    v = float(np.var(signal.samples))
    if v == 0.0:
        raise SignalError("a constant record has no signal power to set an SNR against")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    sigma = math.sqrt(v / 10 ** (snr_db / 10))
    noisy = signal.samples + rng.normal(0.0, sigma, signal.n_samples)
    # noise is not periodic: the record is no longer an exact steady state
    return signal.with_samples(noisy, periodic=False, period_samples=None)
