"""The seed's sensitivity claims (§4.3, §5, §6, Abstract; Figs. 7–12) as checks on a local study.

One set of checks (:data:`CHECKS`, a :class:`geardyn.verdicts.Registry`) serves both the paper
report and ``geardyn sensitivity --json``. Each check reads the central sensitivities S of one
response, :data:`RESPONSE` (the RMS of the gear's lateral acceleration: the seed never says
which response its |S| is of, erratum 16), inside the seed's speed range
(:data:`SEED_RPM`, 500–3000 rpm), and reports besides its verdict for how many of the study's
other responses the same criterion holds (robustness, not deciding). Where the one-sided
differences S⁺ and S⁻ disagree (opposite signs, or one more than :data:`ONE_SIDED_FACTOR`
times the other) S is not a local slope; the checks reading |S_ε| name those speeds.

A check whose speeds or damage states the study lacks returns ``not judged on this grid``
(:func:`claims_plan` says which, before any run); a check whose answer follows from how the
case is built (a healthy gear has no pit) returns ``decided by construction``.
"""

from __future__ import annotations

import numpy as np

from geardyn.verdicts import (
    BY_CONSTRUCTION, CONFIRMED, CONTRADICTED, NOT_JUDGED, Registry, by_construction, decide, not_judged,
)

__all__ = ["AMPLITUDE", "CHECKS", "INDICATORS", "RESPONSE", "SEED_RPM", "claims_plan", "one_sided_disagreement",
           "seed_claims"]

AMPLITUDE = ("rms_acc_gear_m_per_s2", "rms_housing_force_N", "dte_p2p_m", "mesh_harmonic_1_m_per_s2")
INDICATORS = ("ser", "fm4", "na4")
RESPONSE = "rms_acc_gear_m_per_s2"
PITS = ("pit_depth", "pit_radius", "pit_roll")
SEED_RPM = (500.0, 3000.0)  # the seed's speed range, rpm (its Figs. 7–12)
LOW_RPM = 1000.0  # "low speeds": the lowest study speed must be at most this, rpm
HIGH_RPM = 2500.0  # "high speeds": speeds at or above this, rpm (the top of the seed's range)
PEAK_RPM = 2500.0  # Fig. 12(b): "peaks around 2500 rpm"
PEAK_TOLERANCE_RPM = 250.0  # "around": the grid speed nearest 2500 rpm within this, rpm
STEADY_SHARE = 0.8  # "increases steadily": larger at the top than at the bottom, rising on this share of steps
MIN_SPEEDS = 3  # a trend over speed needs at least this many speeds in the range
NEGLIGIBLE = 0.1  # "negligible": below this fraction of |S_ε| at the same speed
ONE_SIDED_FACTOR = 2.0  # S⁺ and S⁻ "disagree": opposite signs or one more than this times the other
LABELS = {"contact_ratio": "ε_α", "pit_depth": "pit depth", "pit_radius": "pit width (radius)",
          "pit_roll": "pit position"}

CHECKS = Registry("a local sensitivity study (geardyn.sensitivity.local)")


def _the(parameter: str) -> str:
    """The parameter's label as the subject of a sentence ("ε_α", "the pit depth")."""
    label = LABELS.get(parameter, parameter)
    return label if parameter == "contact_ratio" else f"the {label}"


# --- reading the study --------------------------------------------------------------------

def _ds(study):
    return getattr(study, "sensitivity", study)


def _states(s) -> list[str]:
    return [str(v) for v in s["severity"].values]


def _window(s) -> np.ndarray:
    """Indices of the study's speeds inside the seed's range, in increasing speed."""
    rpm = np.asarray(s["rpm"].values, dtype=float)
    idx = np.flatnonzero((rpm >= SEED_RPM[0] - 1e-9) & (rpm <= SEED_RPM[1] + 1e-9))
    return idx[np.argsort(rpm[idx], kind="stable")]


def _rpm(s, idx) -> np.ndarray:
    return np.asarray(s["rpm"].values, dtype=float)[idx]


def _abs(s, state: str, parameter: str, idx, response: str = RESPONSE, kind: str = "central") -> np.ndarray:
    if parameter not in [str(p) for p in s["parameter"].values]:
        return np.zeros(len(idx))
    c = s[kind].sel(severity=state, response=response, parameter=parameter).values
    return np.abs(np.asarray(c, dtype=float)[idx])


def _responses(s) -> list[str]:
    return [str(r) for r in s["response"].values]


def _fmt(values, rpm) -> str:
    return ", ".join(f"{r:g}: {'nan' if not np.isfinite(v) else f'{v:.3g}'}" for r, v in zip(rpm, values))


def _lead(s, state: str, idx, response: str = RESPONSE) -> list[str]:
    """The parameter with the largest |S| at each speed of ``idx`` (NaN counts as smallest)."""
    params = [str(p) for p in s["parameter"].values]
    vals = np.array([_abs(s, state, p, idx, response) for p in params])
    vals = np.where(np.isfinite(vals), vals, -1.0)
    return [params[int(i)] for i in np.argmax(vals, axis=0)]


def _steady_rise(values: np.ndarray) -> bool:
    steps = np.diff(values)
    return bool(values.size >= 2 and values[-1] > values[0] and np.mean(steps > 0) >= STEADY_SHARE)


def _robust(s, criterion) -> str:
    """For how many of the study's responses ``criterion(response) -> bool`` holds."""
    names = _responses(s)
    held = [r for r in names if criterion(r)]
    others = [r for r in names if r != RESPONSE]
    held_other = [r for r in held if r != RESPONSE]
    return f"; the same criterion holds for {len(held_other)} of the {len(others)} other responses" + (
        f" ({', '.join(held_other)})" if held_other and len(held_other) < len(others) else "")


def one_sided_disagreement(s, state: str, parameter: str, response: str = RESPONSE) -> list[tuple[float, float, float, float]]:
    """Speeds where the one-sided sensitivities S⁺ and S⁻ disagree (opposite signs, or one more
    than :data:`ONE_SIDED_FACTOR` times the other): there the central S is no local slope.

    Parameters
    ----------
    s
        ``LocalSensitivity.sensitivity`` (or the LocalSensitivity).
    state, parameter, response
        Which sensitivity.

    Returns
    -------
    list of tuple
        (rpm, S⁺, S⁻, S) per disagreeing speed, in the study's speed order.
    """
    s = _ds(s)
    rows = []
    rpm = np.asarray(s["rpm"].values, dtype=float)
    sel = dict(severity=state, response=response, parameter=parameter)
    plus, minus, central = (np.asarray(s[k].sel(**sel).values, dtype=float) for k in ("plus", "minus", "central"))
    for r, p, m, c in zip(rpm, plus, minus, central):
        if not (np.isfinite(p) and np.isfinite(m)) or (p == 0.0 and m == 0.0):
            continue
        big, small = max(abs(p), abs(m)), min(abs(p), abs(m))
        if p * m < 0 or big > ONE_SIDED_FACTOR * small:
            rows.append((float(r), float(p), float(m), float(c)))
    return rows


def _one_sided_note(s, state: str, idx) -> str:
    keep = set(_rpm(s, idx).tolist())
    rows = [r for r in one_sided_disagreement(s, state, "contact_ratio") if r[0] in keep]
    if not rows:
        return ""
    return ("; S⁺ and S⁻ of ε_α disagree at " + ", ".join(f"{r:g} rpm (S⁺ {p:+.3g}, S⁻ {m:+.3g}, S {c:+.3g})"
                                                           for r, p, m, c in rows)
            + ": there S is not a local slope")


def _need(s, states=(), min_speeds: int = 1, rpm_at_most: float | None = None, rpm_at_least: float | None = None):
    """None if the study has what a criterion reads, else the ``not judged`` outcome saying what is missing."""
    have = _states(s)
    missing = [x for x in states if x not in have]
    if missing:
        return not_judged(f"the study has no state {', '.join(missing)} (it has {', '.join(have)})")
    idx = _window(s)
    rpm = _rpm(s, idx)
    span = f"{SEED_RPM[0]:g}–{SEED_RPM[1]:g} rpm"
    if idx.size < min_speeds:
        return not_judged(f"the criterion needs at least {min_speeds} speed(s) in {span}; the study has "
                          f"{idx.size} ({', '.join(f'{r:g}' for r in rpm) or 'none'})")
    if rpm_at_most is not None and not np.any(rpm <= rpm_at_most + 1e-9):
        return not_judged(f"the criterion needs a speed in {SEED_RPM[0]:g}–{rpm_at_most:g} rpm; the study's speeds "
                          f"in {span}: {', '.join(f'{r:g}' for r in rpm) or 'none'}")
    if rpm_at_least is not None and not np.any(rpm >= rpm_at_least - 1e-9):
        return not_judged(f"the criterion needs a speed in {rpm_at_least:g}–{SEED_RPM[1]:g} rpm; the study's speeds "
                          f"in {span}: {', '.join(f'{r:g}' for r in rpm) or 'none'}")
    return None


# --- the checks -----------------------------------------------------------------------------

@CHECKS.check("fig7a_eps_rises", ref="Fig. 7(a)",
              quote="the sensitivity of contact ratio ϵ increases steadily with the gear speed, from 500 to 3000 rpm",
              criterion=f"|S_ε| of the healthy gear over the study's speeds in 500–3000 rpm is larger at the top "
                        f"speed than at the lowest and rises on at least {STEADY_SHARE:.0%} of the speed steps",
              outcomes=(CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _fig7a_eps_rises(study):
    s = _ds(study)
    missing = _need(s, ("healthy",), MIN_SPEEDS)
    if missing:
        return missing
    idx = _window(s)
    eps = _abs(s, "healthy", "contact_ratio", idx)
    holds = _steady_rise(eps)
    rises = int(np.sum(np.diff(eps) > 0))
    result = (f"|S_ε| by rpm {_fmt(eps, _rpm(s, idx))}; it rises on {rises} of {eps.size - 1} steps"
              + _one_sided_note(s, "healthy", idx)
              + _robust(s, lambda r: _steady_rise(_abs(s, "healthy", "contact_ratio", idx, r))))
    why = "" if holds else (f"|S_ε| rises on only {rises} of {eps.size - 1} speed steps"
                            + (f" and is lower at {_rpm(s, idx)[-1]:g} rpm than at {_rpm(s, idx)[0]:g} rpm"
                               if eps[-1] <= eps[0] else "")
                            + ": it follows the mesh harmonics through the model's resonances, not a trend")
    return decide(holds, result, why)


@CHECKS.check("fig7a_pits_flat", ref="Fig. 7(a)",
              quote="The bore related parameters (depth, width, and bore center) remain virtually flat and negligible",
              criterion="the healthy gear's sensitivity to every pit parameter is zero at every speed: a healthy gear "
                        "has no pit, so this holds by construction; a non-zero value would be an error of the study",
              outcomes=(BY_CONSTRUCTION, CONTRADICTED, NOT_JUDGED))
def _fig7a_pits_flat(study):
    s = _ds(study)
    missing = _need(s, ("healthy",))
    if missing:
        return missing
    idx = np.arange(s["rpm"].size)
    largest = max(float(np.nanmax(_abs(s, "healthy", p, idx, r), initial=0.0)) for p in PITS for r in _responses(s))
    result = f"largest |S| of a pit parameter, healthy, over every response and speed: {largest:.3g}"
    if largest == 0.0:
        return by_construction(result, "the healthy case has no pit: its 'varied' pit runs are the base run itself, "
                                       "so these S are 0 whatever the model does")
    return decide(False, result, f"a healthy gear has no pit, yet |S| reaches {largest:.3g}: the study is wrong")


@CHECKS.check("fig8_eps_dominant", ref="Fig. 8",
              quote="the maximum amplitude |S| is consistently concentrated on the ε_α parameter",
              criterion="for the healthy gear ε_α has the largest |S| at every speed in 500–3000 rpm (decided by "
                        "construction where every pit |S| is 0 because there is no pit)",
              outcomes=(BY_CONSTRUCTION, CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _fig8_eps_dominant(study):
    s = _ds(study)
    missing = _need(s, ("healthy",), 1)
    if missing:
        return missing
    idx = _window(s)
    rpm = _rpm(s, idx)
    lead = _lead(s, "healthy", idx)
    eps = _abs(s, "healthy", "contact_ratio", idx)
    pits = np.max([_abs(s, "healthy", p, idx) for p in PITS], axis=0)
    result = "largest |S| by rpm: " + ", ".join(f"{r:g}: {LABELS.get(d, d)}" for r, d in zip(rpm, lead)) + \
        f"; |S_ε| {_fmt(eps, rpm)}; largest pit |S| {float(np.max(pits)):.3g}"
    if np.all(pits == 0.0) and np.all(eps > 0):
        return by_construction(result, "every pit |S| of the healthy gear is 0 (there is no pit), so any non-zero "
                                       "|S_ε| is the largest")
    holds = all(d == "contact_ratio" for d in lead)
    other = [f"{r:g} rpm ({LABELS.get(d, d)})" for r, d in zip(rpm, lead) if d != "contact_ratio"]
    return decide(holds, result, "" if holds else "another parameter leads at " + ", ".join(other))


@CHECKS.check("fig9a_eps_low_speed", ref="Fig. 9(a), Abstract",
              quote="at low speeds … the dynamic behavior is primarily governed by the [contact] ratio … in the early "
                    "stages of damage",
              criterion=f"at 25 % pitting and the study's lowest speed in 500–{LOW_RPM:g} rpm, ε_α has the largest |S|",
              outcomes=(CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _fig9a_eps_low_speed(study):
    s = _ds(study)
    missing = _need(s, ("25%",), 1, rpm_at_most=LOW_RPM)
    if missing:
        return missing
    idx = _window(s)[:1]
    r0 = float(_rpm(s, idx)[0])
    lead = _lead(s, "25%", idx)[0]
    eps = float(_abs(s, "25%", "contact_ratio", idx)[0])
    pit = {p: float(_abs(s, "25%", p, idx)[0]) for p in PITS}
    top = max(pit, key=pit.get)
    holds = lead == "contact_ratio"
    result = (f"{r0:g} rpm, 25 %: |S_ε| = {eps:.3g}, largest pit |S| = {pit[top]:.3g} ({LABELS[top]})"
              + _robust(s, lambda r: _lead(s, "25%", idx, r)[0] == "contact_ratio"))
    return decide(holds, result, "" if holds else f"{_the(lead)} leads at {r0:g} rpm")


@CHECKS.check("abstract_pits_high_speed", ref="Abstract, Fig. 10(c), Conclusion 3",
              quote="at high speeds and advanced degradation levels, pit depth and width become dominant",
              criterion=f"at 50 % pitting the largest |S| is the pit depth's or width's at every study speed in "
                        f"{HIGH_RPM:g}–{SEED_RPM[1]:g} rpm",
              outcomes=(CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _abstract_pits_high_speed(study):
    s = _ds(study)
    missing = _need(s, ("50%",), 1, rpm_at_least=HIGH_RPM)
    if missing:
        return missing
    idx = _window(s)
    idx = idx[_rpm(s, idx) >= HIGH_RPM - 1e-9]
    rpm = _rpm(s, idx)
    lead = _lead(s, "50%", idx)
    size = ("pit_depth", "pit_radius")
    holds = all(d in size for d in lead)
    depth = _abs(s, "50%", "pit_depth", idx)
    result = ("50 %, largest |S| by rpm: " + ", ".join(f"{r:g}: {LABELS.get(d, d)}" for r, d in zip(rpm, lead))
              + f"; |S_depth| {_fmt(depth, rpm)}"
              + _robust(s, lambda r: all(d in size for d in _lead(s, "50%", idx, r))))
    if holds:
        leaders = sorted({LABELS[d] for d in lead})
        return decide(True, result, f"{' and '.join(leaders)} lead{'s' if len(leaders) == 1 else ''}"
                      + ("; the depth never leads" if "pit_depth" not in lead else ""))
    by = {}
    for r, d in zip(rpm, lead):
        by.setdefault(_the(d), []).append(f"{r:g}")
    return decide(False, result, "; ".join(f"{k} leads at {', '.join(v)} rpm" for k, v in by.items())
                  + ("" if "pit_depth" in lead else "; the pit depth leads at no high speed"))


@CHECKS.check("fig11a", ref="Fig. 11(a)",
              quote="under 25% pitting fault, the sensitivity of the contact ratio (ϵ_α) increases steadily with "
                    "pinion speed … The pitting parameters … remain virtually flat and negligible",
              criterion=f"at 25 %, over the study's speeds in 500–3000 rpm, |S_ε| rises steadily (as for Fig. 7(a)) "
                        f"and every pit |S| stays below {NEGLIGIBLE:g}·|S_ε| at every speed",
              outcomes=(CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _fig11a(study):
    s = _ds(study)
    missing = _need(s, ("25%",), MIN_SPEEDS)
    if missing:
        return missing
    idx = _window(s)
    rpm = _rpm(s, idx)

    def parts(r=RESPONSE):
        eps = _abs(s, "25%", "contact_ratio", idx, r)
        pits = np.max([_abs(s, "25%", p, idx, r) for p in PITS], axis=0)
        return eps, pits, _steady_rise(eps), bool(np.all(pits < NEGLIGIBLE * eps))

    eps, pits, rise, small = parts()
    result = (f"|S_ε| {_fmt(eps, rpm)}; largest pit |S| {_fmt(pits, rpm)}" + _one_sided_note(s, "25%", idx)
              + _robust(s, lambda r: all(parts(r)[2:])))
    why = []
    if not rise:
        why.append(f"|S_ε| rises on only {int(np.sum(np.diff(eps) > 0))} of {eps.size - 1} speed steps")
    if not small:
        bad = [f"{r:g} rpm ({p / e:.2g}·|S_ε|)" if e > 0 else f"{r:g} rpm" for r, e, p in zip(rpm, eps, pits)
               if not p < NEGLIGIBLE * e]
        why.append("a pit |S| is not negligible at " + ", ".join(bad))
    return decide(rise and small, result, "; ".join(why))


@CHECKS.check("fig12a", ref="Fig. 12(a)",
              quote="under 50% pitting fault, the sensitivity of ϵ_α … dominates at all speeds and steadily increases "
                    "with pinion speed",
              criterion="at 50 %, over the study's speeds in 500–3000 rpm, ε_α has the largest |S| at every speed and "
                        "|S_ε| rises steadily",
              outcomes=(CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _fig12a(study):
    s = _ds(study)
    missing = _need(s, ("50%",), MIN_SPEEDS)
    if missing:
        return missing
    idx = _window(s)
    rpm = _rpm(s, idx)
    eps = _abs(s, "50%", "contact_ratio", idx)
    lead = _lead(s, "50%", idx)
    dominant, rise = all(d == "contact_ratio" for d in lead), _steady_rise(eps)
    result = (f"|S_ε| {_fmt(eps, rpm)}; largest |S| by rpm " + ", ".join(
        f"{r:g}: {LABELS.get(d, d)}" for r, d in zip(rpm, lead)) + _one_sided_note(s, "50%", idx)
        + _robust(s, lambda r: all(d == "contact_ratio" for d in _lead(s, "50%", idx, r))
                  and _steady_rise(_abs(s, "50%", "contact_ratio", idx, r))))
    why = []
    if not dominant:
        why.append("ε_α does not lead at " + ", ".join(f"{r:g} rpm" for r, d in zip(rpm, lead) if d != "contact_ratio"))
    if not rise:
        why.append(f"|S_ε| rises on only {int(np.sum(np.diff(eps) > 0))} of {eps.size - 1} speed steps")
    return decide(dominant and rise, result, "; ".join(why))


@CHECKS.check("fig12b_depth_peak", ref="Fig. 12(b)",
              quote="The depth related sensitivity peaks around 2500 rpm",
              criterion=f"at 50 %, |S_depth| is measurable (its largest value at least {NEGLIGIBLE:g} times the "
                        f"largest |S_ε|) and largest, over the study's speeds in 500–3000 rpm, at the grid speed "
                        f"within {PEAK_TOLERANCE_RPM:g} rpm of {PEAK_RPM:g} rpm, with a lower and a higher speed on "
                        "the grid",
              outcomes=(CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _fig12b_depth_peak(study):
    s = _ds(study)
    missing = _need(s, ("50%",), MIN_SPEEDS)
    if missing:
        return missing
    idx = _window(s)
    rpm = _rpm(s, idx)
    near = [j for j, r in enumerate(rpm) if abs(r - PEAK_RPM) <= PEAK_TOLERANCE_RPM]
    if not near or near[0] == 0 or near[-1] == rpm.size - 1:
        return not_judged(f"a peak near {PEAK_RPM:g} rpm needs a grid speed within {PEAK_TOLERANCE_RPM:g} rpm of it "
                          f"and speeds on both sides; the study's speeds: {', '.join(f'{r:g}' for r in rpm)}")
    depth = _abs(s, "50%", "pit_depth", idx)
    eps = _abs(s, "50%", "contact_ratio", idx)
    peak = float(rpm[int(np.nanargmax(depth))])
    measurable = float(np.nanmax(depth)) >= NEGLIGIBLE * float(np.nanmax(eps))
    result = f"|S_depth| {_fmt(depth, rpm)} (largest at {peak:g} rpm); largest |S_ε| {float(np.nanmax(eps)):.3g}"
    holds = measurable and abs(peak - PEAK_RPM) <= PEAK_TOLERANCE_RPM
    if not measurable:
        why = (f"|S_depth| stays below {float(np.nanmax(depth)):.2g}, {float(np.nanmax(depth)) / float(np.nanmax(eps)):.1g} "
               "of the largest |S_ε|: the depth has no measurable effect at any speed, so there is no peak")
    else:
        why = "" if holds else f"|S_depth| is largest at {peak:g} rpm"
    return decide(holds, result, why)


@CHECKS.check("discussion_position", ref="Section 5, Conclusions",
              quote="the location of the pit … has a relatively weaker influence … severity parameters play a more "
                    "decisive role than spatial position",
              criterion="at 25 % and 50 %, the mean |S| over the study's speeds in 500–3000 rpm of the pit position "
                        "is below those of both the depth and the width",
              outcomes=(CONFIRMED, CONTRADICTED, NOT_JUDGED))
def _discussion_position(study):
    s = _ds(study)
    missing = _need(s, ("25%", "50%"), 1)
    if missing:
        return missing
    idx = _window(s)

    def means(state, r=RESPONSE):
        return {p: float(np.mean(_abs(s, state, p, idx, r))) for p in PITS}

    m = {state: means(state) for state in ("25%", "50%")}
    weaker = {state: _position_weaker(v) for state, v in m.items()}
    result = "; ".join(f"{state}: mean |S| position {v['pit_roll']:.3g}, depth {v['pit_depth']:.3g}, width "
                       f"{v['pit_radius']:.3g}" for state, v in m.items()) + _robust(
        s, lambda r: all(_position_weaker(means(st, r)) for st in ("25%", "50%")))
    why = "; ".join(f"at {state} the position beats the "
                    + " and the ".join(LABELS[p] for p in ("pit_depth", "pit_radius") if m[state][p] <= m[state]["pit_roll"])
                    for state, ok in weaker.items() if not ok)
    return decide(all(weaker.values()), result, why)


def _position_weaker(means: dict) -> bool:
    return means["pit_roll"] < min(means["pit_depth"], means["pit_radius"])


# --- entry points ---------------------------------------------------------------------------

def claims_plan(rpm, severities) -> dict[str, str]:
    """Which checks a study on these speeds and states can judge, known before any run.

    Parameters
    ----------
    rpm
        The study's pinion speeds, rpm.
    severities
        Its damage state names (``"healthy"``, ``"25%"``, ...).

    Returns
    -------
    dict
        Check key → why it will not be judged, for every check the study cannot judge (empty:
        every check will be judged).
    """
    import xarray as xr

    from geardyn.sensitivity.local import PARAMETERS

    rpm = np.asarray(list(rpm), dtype=float)
    states = [str(x) for x in severities]
    shape = (1, len(states), len(PARAMETERS), rpm.size)
    ones = np.ones(shape)
    ds = xr.Dataset({k: (("response", "severity", "parameter", "speed"), ones) for k in ("central", "plus", "minus")},
                    coords={"response": [RESPONSE], "severity": states, "parameter": list(PARAMETERS),
                            "rpm": ("speed", rpm)})
    out = {}
    for check in CHECKS:
        o = check(ds)
        if o.verdict == NOT_JUDGED:
            out[check.key] = o.why
    return out


def seed_claims(result) -> list[dict]:
    """The seed's sensitivity claims judged on a local study (every check of :data:`CHECKS`).

    Parameters
    ----------
    result
        A :class:`~geardyn.sensitivity.local.LocalSensitivity` (or its ``sensitivity`` dataset).

    Returns
    -------
    list of dict
        ``key``, ``ref``, ``claim`` (the seed's words), ``criterion``, ``verdict``, ``result``
        (the numbers) and ``why``; a check the study's speeds or states cannot decide has the
        verdict ``not judged on this grid``.
    """
    return [{"key": c.key, "ref": c.ref, "claim": c.quote, "criterion": c.criterion, "verdict": o.verdict,
             "result": o.result, "why": o.why} for c, o in CHECKS.judge(_ds(result))]
