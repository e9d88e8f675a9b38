"""Responses of a simulated run, computed once on one period of its periodic steady state.

With the stiffness driven by the nominal rotation the model is linear time-periodic, and the
``steady`` solver returns its periodic orbit: a record of any length is an exact repetition
of one stiffness period (one revolution of the damaged gear; one mesh cycle when healthy).
Every response below is a functional of one period, so it is computed on that period only,
exactly, instead of on 10 s of repeated samples (tests/test_sensitivity_responses.py checks
the equivalence against a tiled 10 s record).

Responses (keys carry their units):

* ``rms_acc_gear_m_per_s2``: RMS of the gear's lateral acceleration ÿ2 about its mean;
* ``rms_housing_force_N``: housing proxy. The model has no housing degree of freedom; what
  reaches the housing is the dynamic bearing force F_b = Σ k_i y_i + c_i ẏ_i of both
  bearings (along the line of action), reported as its RMS about the mean;
* ``dte_p2p_m``: peak-to-peak dynamic transmission error;
* ``mesh_harmonic_1_m_per_s2``: amplitude of the first mesh harmonic of ÿ2 (a DFT bin of
  the period, which holds a whole number of mesh cycles: no leakage);
* ``ser``: sideband energy ratio of ÿ2, the first 6 sidebands f_mesh ± n f_shaft on each
  side over the mesh-harmonic amplitude (f_shaft of the damaged gear);
* ``kurtosis``: N Σ(x − x̄)⁴ / [Σ(x − x̄)²]² of ÿ2 (3 for Gaussian noise);
* ``fm4``: kurtosis of the difference signal (ÿ2 less shaft orders 1–2, mesh harmonics and
  their first-order sidebands);
* ``na4``: kurtosis of the residual signal (shaft orders 1–2 and mesh harmonics removed,
  sidebands kept), with the record's own variance (a single record, M = 1).

The period of ÿ2 is its own time-synchronous average over the damaged gear's revolution.
A healthy steady state is mesh-periodic, so it has no sidebands (``ser`` = 0 exactly) and its
difference and residual signals are zero: FM4 and NA4 are then undefined and reported as NaN.

The indicators (``ser``, ``kurtosis``, ``fm4``, ``na4``) and the difference and residual
signals are those of :mod:`geardyn.signals` (its ``indicators`` and ``tsa`` modules).

References
----------
Zakrajsek, J. J., Townsend, D. P., Decker, H. J. (1993). An analysis of gear fault detection
methods as applied to pitting fatigue failure data. NASA TM-105950.
Lebold, M. et al. (2000). Review of vibration analysis methods for gearbox diagnostics and
prognostics. Proc. 54th MFPT, 623–634.
"""

from __future__ import annotations

import numpy as np

from geardyn.errors import ParameterError

__all__ = ["RESPONSE_LABELS", "RESPONSE_UNITS", "one_period", "response_label", "responses"]

RESPONSE_UNITS: dict[str, str] = {
    "rms_acc_gear_m_per_s2": "m/s^2",
    "rms_housing_force_N": "N",
    "dte_p2p_m": "m",
    "mesh_harmonic_1_m_per_s2": "m/s^2",
    "ser": "1",
    "kurtosis": "1",
    "fm4": "1",
    "na4": "1",
}

# what a reader is told each response is (figure titles, axis labels, captions); units from RESPONSE_UNITS
RESPONSE_LABELS: dict[str, str] = {
    "rms_acc_gear_m_per_s2": "RMS gear acceleration",
    "rms_housing_force_N": "RMS bearing force (housing proxy)",
    "dte_p2p_m": "DTE peak-to-peak",
    "mesh_harmonic_1_m_per_s2": "first mesh-harmonic amplitude of the gear acceleration",
    "ser": "sideband energy ratio (SER) of the gear acceleration",
    "kurtosis": "kurtosis of the gear acceleration",
    "fm4": "FM4 of the gear acceleration",
    "na4": "NA4 of the gear acceleration",
}

_UNIT_TEXT = {"m/s^2": "m/s²", "1": "−"}


def response_label(key: str, *, unit: bool = True) -> str:
    """The words for response ``key`` of :data:`RESPONSE_LABELS`, with its unit in brackets.

    Parameters
    ----------
    key
        A response name of :data:`RESPONSE_UNITS`.
    unit
        Append the unit (``"RMS gear acceleration (m/s²)"``; "−" for a dimensionless response).

    Raises
    ------
    ParameterError
        An unknown response.
    """
    if key not in RESPONSE_LABELS:
        raise ParameterError(f"response {key!r} is not one of {', '.join(RESPONSE_LABELS)}")
    text = RESPONSE_LABELS[key]
    if not unit:
        return text
    u = RESPONSE_UNITS[key]
    return f"{text} ({_UNIT_TEXT.get(u, u)})"

# relative energy below which a difference/residual signal is round-off of a zero signal
_ZERO_ENERGY = 1e-20


def one_period(result) -> dict[str, np.ndarray]:
    """One stiffness period of a run: the channels the responses need.

    A ``steady`` result holds its period first (the record tiles it); for a time-marched run
    the last whole period of the record is taken (after the transient).

    Parameters
    ----------
    result
        A :class:`geardyn.dynamics.SimulationResult`.

    Returns
    -------
    dict
        ``acc_y2`` (m/s²), ``y``, ``yd`` ((n, 2) lateral displacements m, velocities m/s),
        ``dte`` (m), and ``n_mesh_cycles`` of the period.

    Raises
    ------
    ParameterError
        A record shorter than one stiffness period.
    """
    n = result.sampling.samples_per_period
    size = result.time.size
    if size < n:
        raise ParameterError(
            f"the record has {size} samples, less than one stiffness period ({n}): responses need a whole period"
        )
    sl = slice(0, n) if result.solver == "steady" else slice(size - n, size)
    return {
        "acc_y2": np.asarray(result.acceleration[sl, 1]),
        "y": np.asarray(result.displacement[sl, :2]),
        "yd": np.asarray(result.velocity[sl, :2]),
        "dte": np.asarray(result.dte[sl]),
        "n_mesh_cycles": int(result.sampling.n_mesh_cycles),
    }


def _order_amplitudes(x: np.ndarray) -> np.ndarray:
    """Amplitudes of the orders 0..N/2 of one revolution (DFT line k = order k)."""
    a = np.abs(np.fft.rfft(x)) * (2.0 / x.size)
    a[0] *= 0.5
    if x.size % 2 == 0:
        a[-1] *= 0.5
    return a


def indicators(x: np.ndarray, n_mesh_cycles: int) -> dict[str, float]:
    """Spectral indicators of one period ``x`` that holds ``n_mesh_cycles`` mesh cycles: one
    revolution of the damaged gear, so DFT line k is its shaft order k and line
    ``n_mesh_cycles`` the mesh (the indicator functions of :mod:`geardyn.signals`).

    A healthy period (one mesh cycle) is mesh-periodic: no sidebands (SER 0) and no
    difference or residual signal (FM4, NA4 NaN), stated here rather than computed from
    round-off.

    Parameters
    ----------
    x
        One period of the signal (any unit).
    n_mesh_cycles
        Mesh cycles in the period (≥ 1).
    """
    from geardyn.signals.indicators import fm4, na4, sideband_energy_ratio
    from geardyn.signals.tsa import difference_signal, residual_signal

    z = int(n_mesh_cycles)
    amp = _order_amplitudes(x)
    a_mesh = float(amp[z]) if z < amp.size else 0.0
    out = {"mesh_harmonic_1": a_mesh}
    if z == 1:
        return {**out, "ser": 0.0, "fm4": float("nan"), "na4": float("nan")}
    out["ser"] = sideband_energy_ratio(amp, z)
    energy = float(np.sum((x - x.mean()) ** 2))
    for name, part, indicator in (("fm4", difference_signal, fm4), ("na4", residual_signal, na4)):
        rest = part(x, mesh_order=z)
        # nothing off the mesh pattern: the indicator of round-off would be meaningless
        out[name] = float("nan") if float(np.sum(rest**2)) <= _ZERO_ENERGY * energy else indicator(rest)
    return out


def responses(result) -> dict[str, float]:
    """The responses of :data:`RESPONSE_UNITS` of a run, on one period (module docstring).

    Parameters
    ----------
    result
        A :class:`geardyn.dynamics.SimulationResult` covering at least one stiffness period.

    Returns
    -------
    dict
        Response name -> float, units in the names (``ser``, ``kurtosis``, ``fm4``, ``na4``
        are dimensionless).

    Raises
    ------
    ParameterError
        A record shorter than one stiffness period.
    """
    from geardyn.signals.indicators import kurtosis

    per = one_period(result)
    acc = per["acc_y2"]
    p = result.model.params
    kb = np.array([p.pinion_bearing_stiffness, p.gear_bearing_stiffness])
    cb = np.array([p.pinion_bearing_damping, p.gear_bearing_damping])
    force = per["y"] @ kb + per["yd"] @ cb
    ind = indicators(acc, per["n_mesh_cycles"])
    return {
        "rms_acc_gear_m_per_s2": float(np.sqrt(np.mean((acc - acc.mean()) ** 2))),
        "rms_housing_force_N": float(np.sqrt(np.mean((force - force.mean()) ** 2))),
        "dte_p2p_m": float(np.ptp(per["dte"])),
        "mesh_harmonic_1_m_per_s2": ind["mesh_harmonic_1"],
        "ser": ind["ser"],
        "kurtosis": kurtosis(acc),
        "fm4": ind["fm4"],
        "na4": ind["na4"],
    }
