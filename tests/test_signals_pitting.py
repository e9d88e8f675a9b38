"""On simulated classic-19-48 signals, which fault indicators grow from healthy to 25 % to 50 %
pitting (pinion tooth 0, the severity layouts of docs/pitting.md), at 1000 rpm.

Growing (healthy < 25 % < 50 %), DTE and housing acceleration: crest factor and energy
ratio, and FM0 of the DTE. They measure how much the signal departs from the regular
meshing pattern, which grows with the stiffness lost by the pitted tooth. FM0 of the
housing acceleration does not grow (467.8 → 466.6 at 1000 rpm): the housing's
accelerance rises as ω² towards its modes, so its peak-to-peak is set by high mesh
harmonics near the 1.8–7.5 kHz modes while FM0's denominator sums the first three mesh
lines (317–950 Hz): a ratio of unrelated bands.

Not growing from 25 % to 50 % (but far above healthy, which has none: a noise-free healthy
steady state has d = r = 0 to round-off, so FM4, M6A, M8A, NA4 are undefined and the
sideband indicators are 0): FM4, NA4, NB4 and the first-order sideband indicators (SLF,
SER). The 25 % layout fills the row of pits at the pitch line; the 50 % layout adds rows
towards root and tip, so the stiffness loss covers the whole meshing window of the tooth
more evenly. Its once-per-revolution pulse changes shape: more energy at low orders (ER,
FM0, CF grow) and around 2z and 3z (the sideband energy ratio of the 2nd and 3rd mesh
harmonics grows: 0.18 → 0.25 and 0.46 → 0.98 at 100 rpm), less at the first-order
sidebands z ± k of the fundamental, and a less peaked difference/residual signal (lower
kurtosis-type indicators). This is the
known behaviour of FM4 and NA4 (Zakrajsek et al. 1993: they flag localised damage, and
fall back as damage spreads over the tooth).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.dynamics import simulate
from geardyn.dynamics.build import model_from_config
from geardyn.presets import load_preset
from geardyn.signals import analyze, signal_from_run
from geardyn.stiffness.faults.severity import severity_layout

GROWING = {"dte": ("crest_factor", "fm0", "energy_ratio"), "housing_acc": ("crest_factor", "energy_ratio")}
ONSET_ONLY = ("fm4", "na4", "nb4", "sideband_level_factor", "sideband_energy_ratio")


@pytest.fixture(scope="module")
def runs():
    cfg = load_preset("classic-19-48")
    out = {}
    for s in (0.0, 0.25, 0.5):
        model = model_from_config(cfg, faults=severity_layout(cfg.pair, s) if s else ())
        out[s] = simulate(model, speed=1000 * math.pi / 30, duration=0.2)
    return out


@pytest.mark.parametrize("channel", ["dte", "housing_acc"])
def test_fault_indicators_from_healthy_to_25_to_50_percent(runs, channel):
    res = {s: analyze(signal_from_run(run, channel, period=True)).indicators for s, run in runs.items()}
    h, p25, p50 = res[0.0], res[0.25], res[0.5]
    for name in GROWING[channel]:
        assert h[name] < p25[name] < p50[name], name
    # undefined (nan) or zero for the noise-free healthy record, clearly present with pits
    assert math.isnan(h["fm4"]) and math.isnan(h["na4"])
    assert h["sideband_energy_ratio"] < 1e-9 and p25["sideband_energy_ratio"] > 0.05
    for name in ONSET_ONLY:
        assert p25[name] > 1.0 * (0 if math.isnan(h[name]) else h[name]), name
    # ... and they fall back from 25 % to 50 % (the module docstring says why)
    assert p50["fm4"] < p25["fm4"] and p50["sideband_energy_ratio"] < p25["sideband_energy_ratio"]


def test_sideband_energy_ratio_of_higher_mesh_harmonics_grows(runs):
    from geardyn.signals.indicators import sideband_energy_ratio

    for harmonic in (2, 3):  # the loss moves from orders near z to near 2z and 3z
        ser = [sideband_energy_ratio(analyze(signal_from_run(runs[s], "dte", period=True)).average.order_amplitudes(),
                                     19, harmonic=harmonic) for s in (0.0, 0.25, 0.5)]
        assert ser[0] < 1e-9 < ser[1] < ser[2], harmonic


def test_stiffness_loss_moves_to_low_orders_as_pitting_spreads(runs):
    # the mechanism behind the non-growing sideband indicators, read off the TVMS itself
    k0 = runs[0.0].model.mesh_stiffness_at(np.linspace(0, 2 * math.pi, 19 * 400, endpoint=False))
    share = {}
    for s in (0.25, 0.5):
        dk = k0 - runs[s].model.mesh_stiffness_at(np.linspace(0, 2 * math.pi, 19 * 400, endpoint=False))
        a = np.abs(np.fft.rfft(dk))
        share[s] = np.sum(a[16:23] ** 2) / np.sum(a[1:] ** 2)  # orders 16..22 around z = 19
        assert np.sum(dk) > 0
    assert share[0.5] < share[0.25]
