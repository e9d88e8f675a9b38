"""Every claim check of the paper report returns each of its declared outcomes on synthetic
input (issue 19 item 2), and its texts are built from the values it was given."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from geardyn.report.paper import part_parameters, part_response, part_stiffness
from geardyn.sensitivity import claims as sensitivity_claims
from geardyn.verdicts import (
    BY_CONSTRUCTION, CONFIRMED, CONTRADICTED, NOT_JUDGED, OUTCOMES, Outcome, Registry, count_verdicts, decide,
)


def _conv(v0, v1, v2):
    d1, d2 = v1 - v0, v2 - v1
    order = math.log2(d1 / d2)
    ext = v2 + d2 / (2 ** order - 1)
    return {"key": "25%:max_loss_percent", "quantity": "q", "unit": "%", "v0": v0, "v1": v1, "v2": v2,
            "grids": [200, 400, 800], "order": order, "extrapolated": ext, "error": abs(v0 - ext),
            "relative_error": abs(v0 - ext) / v0}


def _t2(peaks=(0.2, 0.5, 0.8), timing=("early", "middle", "late"), losses=(0.9, 1.9, 0.6)):
    return [{"position": p, "peak_fraction": f, "timing": t, "max_loss_percent": m}
            for p, f, t, m in zip(("root", "pitch", "tip"), peaks, timing, losses)]


def _t3(depth=(5.6, 5.64, 5.7), width=(0.65, 1.95, 5.64), kmin=(3.00e8, 2.99e8, 2.98e8)):
    rows = [{"series": "depth", "value": v, "unit": "mm", "max_loss_percent": m, "k_min_N_per_m": k}
            for v, m, k in zip((0.1, 0.25, 0.5), depth, kmin)]
    return rows + [{"series": "width", "value": v, "unit": "L", "max_loss_percent": m, "k_min_N_per_m": 3e8}
                   for v, m in zip((0.1, 0.25, 0.5), width)]


STIFF = {"seed_k_max": 7.0e8, "seed_k_mean": 5.5e8, "classic4_max": 7.5e8, "classic4_min": 3.5e8, "k_max": 4.0e8,
         "k_min": 1.6e8, "k_mean": 3.0e8, "pairs_at_max": 2, "pairs_at_min": 1, "contact_ratio": 1.65,
         "ratios": {"25%": 2.7, "50%": 2.9}, "table2": _t2(), "table3": _t3(),
         "severities": {"25%": {"max_loss_percent": 16.6, "mean_loss_percent": 0.22, "damaged_window_deg": (0, 30)},
                        "50%": {"max_loss_percent": 19.1, "mean_loss_percent": 0.54, "damaged_window_deg": (0, 30)}},
         "confined": True, "samples_per_mesh": 200, "convergence": {"25%:max_loss_percent": _conv(16.59, 16.97, 17.16)}}


def stiff(**change):
    x = copy.deepcopy(STIFF)
    x.update(change)
    return x


RESP = {"states": ["healthy", "25 % pitting", "50 % pitting"], "p2p_m": [1.0e-6, 1.2e-6, 1.3e-6],
        "strongest_Hz": 31.67, "strongest": 1e-6, "next": 1e-8, "mesh_Hz": 31.67, "sideband_over_mesh": [1e-9, 0.05],
        "ser": [1e-12, 0.2, 0.4], "sideband_m": [1e-18, 1e-8, 2e-8], "spread_note": "a note from the values"}


def resp(**change):
    x = copy.deepcopy(RESP)
    x.update(change)
    return x


PARAMS = {"printed_radii_mm": (30.1, 76.1), "printed_teeth": (30, 90), "module_mm": 3.175, "classic_teeth": (19, 48),
          "record_s": 10.0, "steps_seed": 5e9, "steps_classic": 1e6, "eig_seed_per_s": 1.6e9}

CASES = {
    part_parameters.CHECKS: {
        "table1_radii": {BY_CONSTRUCTION: PARAMS},
        "table1_ode45": {CONFIRMED: PARAMS | {"steps_seed": 1e6}, CONTRADICTED: PARAMS},
    },
    part_stiffness.CHECKS: {
        "fig3a_kmax": {CONFIRMED: stiff(), CONTRADICTED: stiff(seed_k_max=1.6e9)},
        "fig3a_contact": {CONFIRMED: stiff(), CONTRADICTED: stiff(pairs_at_max=1)},
        "fig3b_factor": {CONFIRMED: stiff(), CONTRADICTED: stiff(ratios={"25%": 2.4, "50%": 4.0})},
        "fig3c_phase": {CONFIRMED: stiff(), CONTRADICTED: stiff(table2=_t2(peaks=(0.2, 0.25, 0.8)))},
        "fig3d_depth": {CONFIRMED: stiff(), CONTRADICTED: stiff(table3=_t3(kmin=(3e8, 3.01e8, 2.9e8)))},
        "table2_timing": {CONFIRMED: stiff(), CONTRADICTED: stiff(table2=_t2(timing=("middle", "middle", "late")))},
        "table2_severe": {CONFIRMED: stiff(), CONTRADICTED: stiff(table2=_t2(losses=(3.0, 1.9, 0.6)))},
        "table3_depth": {CONFIRMED: stiff(table3=_t3(depth=(1.0, 2.0, 3.0))), CONTRADICTED: stiff()},
        "table3_width": {CONFIRMED: stiff(), CONTRADICTED: stiff(table3=_t3(width=(1.0, 0.9, 1.5)))},
        "abstract_loss": {CONFIRMED: stiff(),
                          CONTRADICTED: stiff(convergence={"25%:max_loss_percent": _conv(7.0, 7.5, 7.75)})},
        "conclusion1": {CONFIRMED: stiff(), CONTRADICTED: stiff(confined=False)},
    },
    part_response.CHECKS: {
        "fig4a_units": {BY_CONSTRUCTION: resp()},
        "fig4b_single": {CONFIRMED: resp(), CONTRADICTED: resp(next=0.5e-6)},
        "fig5b_sidebands": {CONFIRMED: resp(), CONTRADICTED: resp(sideband_over_mesh=[1e-9, 1e-3])},
        "fig5a_amplitude": {CONFIRMED: resp(), CONTRADICTED: resp(p2p_m=[1e-6, 1.01e-6, 1.3e-6])},
        "abstract_sidebands": {CONFIRMED: resp(), CONTRADICTED: resp(ser=[1e-12, 1e-3, 0.4])},
        "conclusion2": {CONFIRMED: resp(), CONTRADICTED: resp(ser=[1e-12, 0.4, 0.2])},
    },
}


def test_every_check_has_a_case_for_each_declared_outcome():
    for registry, cases in CASES.items():
        assert set(cases) == {c.key for c in registry}, registry.name
        for c in registry:
            assert set(cases[c.key]) == set(c.outcomes), c.key


@pytest.mark.parametrize("registry,key,outcome", [(r, k, o) for r, cases in CASES.items() for k, by in cases.items()
                                                  for o in by])
def test_each_check_returns_each_of_its_outcomes(registry, key, outcome):
    got = registry[key](CASES[registry][key][outcome])
    assert got.verdict == outcome, (got.result, got.why)
    assert got.result and (got.why or outcome == CONFIRMED)


def test_texts_come_from_the_values():
    """No fixed sentence: change an input and the text follows (issue 19: one alt text said
    'near 2.3' whatever the result; 'exactly 0' beside a contradicted verdict)."""
    a = part_stiffness.CHECKS["table2_severe"](stiff(table2=_t2(losses=(3.0, 1.9, 0.6))))
    assert "root row" in a.why and "3.00 %" in a.result
    b = part_stiffness.CHECKS["fig3d_depth"](stiff(table3=_t3(kmin=(3.0e8, 2.9e8, 2.5e8))))
    assert b.verdict == CONFIRMED and b.why == "" and "16.67 % change" in b.result
    loss = part_stiffness.CHECKS["abstract_loss"](stiff())
    assert "16.59 % at 200 samples per mesh" in loss.result and "converged estimate 17.35 %" in loss.result
    ode = part_parameters.CHECKS["table1_ode45"](PARAMS)
    assert "250×" in ode.why and "5e+09" in ode.result
    radii = part_parameters.CHECKS["table1_radii"](PARAMS | {"printed_radii_mm": (30.0, 90.0)})
    assert "agree" in radii.why


def test_convergence_rows_richardson_on_the_real_stiffness():
    """The convergence table's Richardson estimate on the 25 % largest local loss (first order:
    a sampled extremum) predicts the value of a grid 4× finer than its finest within its own
    error estimate; and a value exact on every grid has error 0."""
    from geardyn.presets import load_preset
    from geardyn.stiffness import mesh_stiffness
    from geardyn.stiffness.faults.severity import severity_layout
    from geardyn.stiffness.faults.summary import damage_summary

    pair = load_preset("classic-19-48").pair
    rows = {r["key"]: r for r in part_stiffness.convergence_rows(pair, 100)}
    r = rows["25%:max_loss_percent"]
    assert r["grids"] == [100, 200, 400] and 0.8 < r["order"] < 1.25
    fine = damage_summary(mesh_stiffness(pair, faults=severity_layout(pair, 0.25), samples_per_mesh=1600),
                          mesh_stiffness(pair, samples_per_mesh=1600))["max_loss_percent"]
    # the estimate is nearer the 1600-sample value than the quoted (100-sample) value is
    assert abs(r["extrapolated"] - fine) < 0.25 * abs(r["v0"] - fine)
    assert r["error"] >= abs(r["v0"] - fine) * 0.8
    assert all(np.isfinite(x["error"]) and x["error"] >= 0 for x in rows.values())


def test_engine_refuses_undeclared_outcomes_and_missing_why():
    reg = Registry("test")

    @reg.check("k", ref="r", quote="q", criterion="c")
    def _k(x):
        return Outcome(NOT_JUDGED, "", "no speeds") if x else decide(False, "1", "it fails")

    assert reg["k"](False).verdict == CONTRADICTED
    with pytest.raises(RuntimeError, match="not one of its outcomes"):  # a SolverError
        reg["k"](True)
    with pytest.raises(ValueError, match="needs its why"):
        decide(False, "1")
    with pytest.raises(ValueError, match="registered twice"):
        reg.check("k", ref="r", quote="q", criterion="c")
    assert count_verdicts([CONFIRMED, BY_CONSTRUCTION, NOT_JUDGED, CONTRADICTED]) == {
        CONFIRMED: 1, CONTRADICTED: 1, "not reproducible as stated": 0}
    assert set(OUTCOMES) >= {c for r in (*CASES, sensitivity_claims.CHECKS) for chk in r for c in chk.outcomes}
