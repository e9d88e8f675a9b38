"""Every written channel against a stiff reference, where it is hardest: at the stiffness jumps.

The default path (``auto`` = steady) is compared with
:func:`geardyn.dynamics.solvers.reference.reference_states` (scipy Radau from node to node at
rtol 1e-10, every output a Radau step end) started from the steady state's own sample just
before a window. Windows: the start of the record and the table intervals with the two
largest stiffness changes (the contact jumps: k changes by up to ~50 % in one interval; for
the pitted table the pit's edges). The error of a channel is the largest deviation in the
windows divided by the channel's RMS over one period; the requirement (issue 7) is 1e-4.

Where the tolerance has room: measured errors of the default path are ≤ 5e-5 on these cases
(docs/dynamics.md, "Accuracy"), and the reference at rtol 1e-10 agrees with itself at
rtol 1e-11 to ~1e-6 of the RMS, so the 1e-4 requirement is the test's limit as stated.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import rpm
from geardyn.dynamics import simulate
from geardyn.dynamics.build import model_from_config
from geardyn.dynamics.solvers.reference import reference_states
from geardyn.presets import load_preset
from geardyn.stiffness.faults.severity import severity_layout

LIMIT = 1e-4


def _model(preset: str, severity: float):
    cfg = load_preset(preset)
    pits = severity_layout(cfg.pair, severity, gear="pinion", tooth=0) if severity else ()
    return model_from_config(cfg, faults=pits)


_MODELS: dict = {}


def model_of(preset, severity):
    key = (preset, severity)
    if key not in _MODELS:
        _MODELS[key] = _model(preset, severity)
    return _MODELS[key]


def windows(res, n_windows=2, pad=2):
    """Sample index ranges: the record start and around the largest table-interval k jumps."""
    m, s = res.model, res.sampling
    k = m.stiffness
    jumps = np.abs(np.roll(k, -1) - k)
    per_node = s.samples_per_period / k.size  # output samples per table interval (may be < 1)
    picked: list[int] = []
    for i in np.argsort(jumps)[::-1]:
        if all(abs(int(i) - j) > 3 for j in picked):
            picked.append(int(i))
        if len(picked) == n_windows:
            break
    out = [(0, 4)]
    for i in picked:
        lo = max(0, int(np.floor(i * per_node)) - pad)
        hi = min(s.samples_per_period - 1, int(np.ceil((i + 1) * per_node)) + pad)
        out.append((lo, hi))
    return out


CASES = [("seed-table1", 0.0, 100), ("seed-table1", 0.0, 1000)] + [
    ("classic-19-48", sev, r) for sev in (0.0, 0.5) for r in (100, 1000, 3000)
]


@pytest.mark.parametrize("preset,severity,speed_rpm", CASES,
                         ids=[f"{p}-{int(100 * s)}%-{r}rpm" for p, s, r in CASES])
def test_every_channel_matches_stiff_reference(preset, severity, speed_rpm):
    model = model_of(preset, severity)
    w = rpm(speed_rpm)
    st = simulate(model, speed=w, duration=2 * np.pi / w * model.n_mesh_cycles / model.n_teeth_pinion * 1.0001)
    n = st.sampling.samples_per_period
    written = {"q": st.displacement[:n], "qd": st.velocity[:n], "qdd": st.acceleration[:n],
               "dte": st.dte[:n, None], "force": st.mesh_force[:n, None]}
    rms = {name: np.sqrt(np.mean(x**2, axis=0)) for name, x in written.items()}
    p = model.mesh_vector
    worst = {}
    for lo, hi in windows(st):
        t = st.time[lo:hi + 1]
        q, qd, qdd = reference_states(model, w, t, st.displacement[lo], st.velocity[lo], rtol=1e-10)
        k = model.mesh_stiffness_at(w * t)
        ref = {"q": q, "qd": qd, "qdd": qdd, "dte": (q @ p)[:, None],
               "force": (k * (q @ p) + model.mesh_damping_at(k) * (qd @ p))[:, None]}
        for name, r in ref.items():
            err = np.max(np.abs(written[name][lo:hi + 1] - r), axis=0) / rms[name]
            worst[name] = np.maximum(worst.get(name, 0.0), err)
    report = {name: float(np.max(e)) for name, e in worst.items()}
    assert max(report.values()) <= LIMIT, report
