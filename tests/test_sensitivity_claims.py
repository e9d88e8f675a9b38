"""The seed-claim verdicts follow their stated rules (on hand-made sensitivities)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import xarray as xr

from geardyn.sensitivity.claims import AMPLITUDE, INDICATORS, seed_claims
from geardyn.sensitivity.local import PARAMETERS


def _study(eps_over_speed, pit_value):
    responses = [*AMPLITUDE, *INDICATORS, "kurtosis"]
    rpm = np.array([500.0, 1500.0, 3000.0])
    sev = ["healthy", "25%", "50%"]
    c = np.zeros((len(responses), 3, len(PARAMETERS), 3))
    c[:, :, 0, :] = eps_over_speed
    c[:, 1:, 1:, :] = pit_value
    ds = xr.Dataset({k: (("response", "severity", "parameter", "speed"), c) for k in ("central", "plus", "minus")},
                    coords={"response": responses, "severity": sev, "parameter": list(PARAMETERS),
                            "speed": rpm * math.pi / 30, "rpm": ("speed", rpm)})
    return SimpleNamespace(sensitivity=ds)


def _verdicts(study):
    return {c["claim"][:20]: c["verdict"] for c in seed_claims(study)}


def test_monotone_eps_and_negligible_pits_confirm_the_seed():
    v = _verdicts(_study([0.5, 1.0, 2.0], 0.001))
    assert v["the sensitivity to t"] == "confirmed"
    assert v["the pit parameters' "] == "confirmed"
    assert v["a healthy gear respo"] == "confirmed"


def test_non_monotone_eps_and_large_pits_contradict_it():
    v = _verdicts(_study([0.5, 2.0, 1.0], 3.0))
    assert v["the sensitivity to t"] == "contradicted"
    assert v["the pit parameters' "] == "contradicted"
    assert v["ε_α dominates at low"].startswith("partly confirmed")
