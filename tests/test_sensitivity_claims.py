"""The seed's sensitivity claims: every check returns each of its declared outcomes on hand-made
sensitivities, its `why` is built from the numbers, and a study without the speeds a claim
reads is not judged (and known before any run)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from geardyn.sensitivity.claims import AMPLITUDE, CHECKS, INDICATORS, RESPONSE, claims_plan, one_sided_disagreement, \
    seed_claims
from geardyn.sensitivity.local import PARAMETERS
from geardyn.verdicts import BY_CONSTRUCTION, CONFIRMED, CONTRADICTED, NOT_JUDGED, OUTCOMES

RESPONSES = (*AMPLITUDE, *INDICATORS, "kurtosis")
STATES = ("healthy", "25%", "50%")
RPM = (500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0)
P = {p: i for i, p in enumerate(PARAMETERS)}


def study(values=None, rpm=RPM, states=STATES, plus=None, minus=None):
    """A sensitivity dataset; ``values[(state, parameter)]`` = S over speed (every response),
    default ε_α rising 0.5…1.5 and pits 1e-3 (healthy pits 0, as a real study gives)."""
    rpm = np.asarray(rpm, dtype=float)
    c = np.zeros((len(RESPONSES), len(states), len(PARAMETERS), rpm.size))
    for i, st in enumerate(states):
        c[:, i, P["contact_ratio"], :] = np.linspace(0.5, 1.5, rpm.size)
        if st != "healthy":
            c[:, i, 1:, :] = 1e-3
    for (st, p), v in (values or {}).items():
        c[:, states.index(st), P[p], :] = v
    data = {"central": c, "plus": c if plus is None else plus, "minus": c if minus is None else minus}
    return xr.Dataset({k: (("response", "severity", "parameter", "speed"), v) for k, v in data.items()},
                      coords={"response": list(RESPONSES), "severity": list(states), "parameter": list(PARAMETERS),
                              "speed": rpm * np.pi / 30, "rpm": ("speed", rpm)})


ZIGZAG = [0.5, 2.0, 0.6, 1.8, 0.7, 1.0]
DEPTH_PEAK = [0.1, 0.2, 0.3, 0.5, 1.2, 0.4]
# per check and declared outcome: a study that must produce it
CASES = {
    "fig7a_eps_rises": {CONFIRMED: study(), CONTRADICTED: study({("healthy", "contact_ratio"): ZIGZAG}),
                        NOT_JUDGED: study(rpm=(100.0, 500.0, 1000.0)[:2])},
    "fig7a_pits_flat": {BY_CONSTRUCTION: study(), CONTRADICTED: study({("healthy", "pit_depth"): 0.01}),
                        NOT_JUDGED: study(states=("25%", "50%"))},
    "fig8_eps_dominant": {BY_CONSTRUCTION: study(), CONFIRMED: study({("healthy", "pit_roll"): 0.01}),
                          CONTRADICTED: study({("healthy", "pit_roll"): 5.0}),
                          NOT_JUDGED: study(rpm=(100.0, 200.0, 300.0))},
    "fig9a_eps_low_speed": {CONFIRMED: study(), CONTRADICTED: study({("25%", "pit_radius"): 3.0}),
                            NOT_JUDGED: study(rpm=(2000.0, 2500.0, 3000.0))},
    "abstract_pits_high_speed": {CONFIRMED: study({("50%", "pit_radius"): 3.0}), CONTRADICTED: study(),
                                 NOT_JUDGED: study(rpm=(500.0, 1000.0, 1500.0))},
    "fig11a": {CONFIRMED: study(), CONTRADICTED: study({("25%", "pit_roll"): 0.4}),
               NOT_JUDGED: study(rpm=(500.0, 1000.0))},
    "fig12a": {CONFIRMED: study(), CONTRADICTED: study({("50%", "contact_ratio"): ZIGZAG}),
               NOT_JUDGED: study(states=("healthy", "25%"))},
    "fig12b_depth_peak": {CONFIRMED: study({("50%", "pit_depth"): DEPTH_PEAK}),
                          CONTRADICTED: study({("50%", "pit_depth"): DEPTH_PEAK[::-1]}),
                          NOT_JUDGED: study(rpm=(500.0, 1500.0, 3000.0))},
    "discussion_position": {CONFIRMED: study({("25%", "pit_roll"): 1e-4, ("50%", "pit_roll"): 1e-4}),
                            CONTRADICTED: study({("50%", "pit_roll"): 0.5}),
                            NOT_JUDGED: study(states=("healthy",))},
}


def test_every_check_has_a_case_for_each_declared_outcome():
    assert set(CASES) == {c.key for c in CHECKS}
    for c in CHECKS:
        assert set(CASES[c.key]) == set(c.outcomes), c.key
        assert set(c.outcomes) <= set(OUTCOMES)


@pytest.mark.parametrize("key,outcome", [(k, o) for k, cases in CASES.items() for o in cases])
def test_each_check_returns_each_of_its_outcomes(key, outcome):
    got = CHECKS[key](CASES[key][outcome])
    assert got.verdict == outcome, (got.result, got.why)
    assert got.result or outcome == NOT_JUDGED
    if outcome != CONFIRMED:
        assert got.why


def test_why_is_built_from_the_values():
    """The texts name what was computed, not a fixed sentence (issue 19: 'the pit radius (not its
    depth) leads' printed when the depth led; 'exactly 0' beside a contradicted verdict)."""
    depth_leads = CHECKS["abstract_pits_high_speed"](study({("50%", "pit_depth"): 3.0}))
    assert depth_leads.verdict == CONFIRMED and "pit depth" in depth_leads.why and "never" not in depth_leads.why
    radius_leads = CHECKS["abstract_pits_high_speed"](study({("50%", "pit_radius"): 3.0}))
    assert "pit width" in radius_leads.why and "depth never leads" in radius_leads.why
    mixed = CHECKS["abstract_pits_high_speed"](study({("50%", "pit_radius"): [0, 0, 0, 0, 0, 3.0]}))
    assert mixed.verdict == CONTRADICTED and "ε_α leads at 2500 rpm" in mixed.why and "3000" in mixed.why
    bad = CHECKS["fig7a_pits_flat"](study({("healthy", "pit_depth"): 0.01}))
    assert "0.01" in bad.result and "exactly 0" not in bad.result + bad.why
    low = CHECKS["fig9a_eps_low_speed"](study({("25%", "pit_radius"): 3.0}, rpm=(1000.0, 2000.0, 3000.0)))
    assert low.why == "the pit width (radius) leads at 1000 rpm"


def test_robustness_over_the_other_responses_is_reported_not_deciding():
    c = study()
    c["central"].loc[dict(response="ser", severity="25%", parameter="pit_roll")] = 5.0
    out = CHECKS["fig9a_eps_low_speed"](c)
    assert out.verdict == CONFIRMED  # decided on RESPONSE alone
    n = len(RESPONSES) - 1
    assert f"holds for {n - 1} of the {n} other responses" in out.result


def test_one_sided_disagreement_is_flagged():
    s = study()
    plus, minus = s["plus"].values.copy(), s["minus"].values.copy()
    i, j = list(RESPONSES).index(RESPONSE), STATES.index("healthy")
    plus[i, j, P["contact_ratio"], -1], minus[i, j, P["contact_ratio"], -1] = 4.3, -6.9  # the 3000 rpm case
    plus[i, j, P["contact_ratio"], 0], minus[i, j, P["contact_ratio"], 0] = 1.0, 1.9  # within a factor 2: agree
    s = study(plus=plus, minus=minus)
    rows = one_sided_disagreement(s, "healthy", "contact_ratio")
    assert [r[:3] for r in rows] == [(3000.0, 4.3, -6.9)]
    assert "S⁺ +4.3, S⁻ -6.9" in CHECKS["fig7a_eps_rises"](s).result


def test_plan_before_any_run_matches_the_judgement():
    """claims_plan (speeds and states only) names exactly the checks that come out not judged."""
    for rpm, states in (((300.0, 400.0), STATES), (RPM, STATES), ((500.0, 1500.0, 3000.0), ("healthy", "50%"))):
        plan = claims_plan(rpm, states)
        judged = {c["key"]: c["verdict"] for c in seed_claims(study(rpm=rpm, states=states))}
        assert set(plan) == {k for k, v in judged.items() if v == NOT_JUDGED}
    assert set(claims_plan((300.0, 400.0), STATES)) == {c.key for c in CHECKS}
    assert claims_plan(RPM, STATES) == {}


def test_cli_below_the_seed_range_judges_nothing_and_exits_0(capsys, monkeypatch):
    """`geardyn sensitivity --rpm-range 300:400:100 --extra-rpm ''` ran the whole study and then
    died with a ValueError from the claims (issue 17 item 10). The claims are planned before
    the run: here every one is 'not judged', the command exits 0."""
    import json

    from geardyn.cli.main import main
    from geardyn.sensitivity import local

    seen = {}
    real = local.local_sensitivity

    def small(config, **kw):  # the real study on 2 speeds, healthy and 50 %, one parameter pair
        seen.update(kw)
        kw["severities"] = ("healthy", "50%")
        return real(config, **kw)

    monkeypatch.setattr(local, "local_sensitivity", small)
    code = main(["sensitivity", "--preset", "classic-19-48", "--rpm-range", "300:400:100", "--extra-rpm", "",
                 "--executor", "serial", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    res = json.loads(out)
    assert res["rpm"] == [300.0, 400.0]
    assert {c["verdict"] for c in res["seed_claims"]} == {NOT_JUDGED}
    assert all("500–3000 rpm" in c["why"] or "no state" in c["why"] for c in res["seed_claims"])
