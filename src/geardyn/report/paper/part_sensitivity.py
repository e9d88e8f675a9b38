"""Figs. 7–12 of the seed: the one-at-a-time ±20 % sensitivity over speed per damage state
(:func:`geardyn.sensitivity.local.local_sensitivity`), with the seed's claims judged.

The response the claims are read on is the RMS of the gear's lateral acceleration (the seed
does not say which response its |S| is of, erratum 16); the figures show four responses.
"""

from __future__ import annotations


import numpy as np

from geardyn.report.paper.core import Claim, PaperContext, PaperFigure, PaperTable, PartResult, RunRecord, judge

__all__ = ["RESPONSE", "compute_sensitivity", "rankings", "run_study", "sweep_speeds"]

RESPONSE = "rms_acc_gear_m_per_s2"
PIT_PARAMETERS = ("pit_depth", "pit_radius", "pit_roll")
SEVERITY_NAMES = {"0%": "healthy", "25%": "25%", "50%": "50%"}
STEADY_SHARE = 0.8  # "increases steadily": |S| rises on at least this share of the speed steps
NEGLIGIBLE = 0.1  # "virtually flat and negligible": |S| below this fraction of ε_α's at every speed
PEAK_RPM = 2500.0  # Fig. 12(b): "depth related sensitivity peaks around 2500 rpm"


def sweep_speeds(settings) -> tuple[float, ...]:
    """The pinion speeds of the study's dynamic runs, rpm (for the RK45 comparison).

    Parameters
    ----------
    settings
        The report run's :class:`~geardyn.report.paper.core.PaperSettings`.
    """
    return tuple(float(r) for r in settings.sweep_rpm)


def run_study(settings, executor: str = "serial"):
    """The local study of Figs. 7–12 on the report's grid (the part's expensive step, which
    needs no plotting: the builder can run it ahead in another process).

    Parameters
    ----------
    settings
        The report run's :class:`~geardyn.report.paper.core.PaperSettings`.
    executor
        Executor of the study's runs (:func:`geardyn.sweeps.run_sweep`).

    Returns
    -------
    geardyn.sensitivity.local.LocalSensitivity
    """
    from geardyn.presets import load_preset
    from geardyn.sensitivity.local import local_sensitivity

    severities = [SEVERITY_NAMES.get(s, s) for s in settings.severities]
    rpm = [float(r) for r in settings.sweep_rpm]  # the rpm coordinate keeps these numbers exactly
    return local_sensitivity(load_preset("classic-19-48"), rpm=rpm, severities=severities, step=settings.step,
                             executor=executor, samples_per_mesh=settings.samples_per_mesh)


def rankings(sensitivity, response: str = RESPONSE) -> dict:
    """Parameters ordered by |S| (largest first) per damage state and speed (rpm).

    Parameters
    ----------
    sensitivity
        ``LocalSensitivity.sensitivity`` (central, plus, minus over response, severity,
        parameter, speed).
    response
        The response whose sensitivities are ranked.
    """
    s = sensitivity["central"].sel(response=response)
    params = [str(p) for p in s["parameter"].values]
    out: dict = {}
    for sev in s["severity"].values:
        out[str(sev)] = {}
        for j, rpm in enumerate(sensitivity["rpm"].values):
            vals = np.abs(s.sel(severity=sev).values[:, j])
            order = [params[i] for i in np.argsort(-np.nan_to_num(vals, nan=-1.0), kind="stable")]
            out[str(sev)][f"{rpm:g}"] = order
    return out


def _abs(sensitivity, severity: str, parameter: str) -> np.ndarray:
    return np.abs(sensitivity["central"].sel(response=RESPONSE, severity=severity, parameter=parameter).values)


def _steady_rise(values: np.ndarray) -> bool:
    steps = np.diff(values)
    return bool(values[-1] > values[0] and np.mean(steps > 0) >= STEADY_SHARE)


def _fmt(values, rpm) -> str:
    return ", ".join(f"{r:g}: {v:.3g}" for r, v in zip(rpm, values))


def compute_sensitivity(ctx: PaperContext) -> PartResult:
    """Figs. 7–12 computed by the local study, the claims of §4.3, the abstract and the
    conclusions judged on them.

    Parameters
    ----------
    ctx
        The report run's context (its executor runs the study's tasks).
    """
    from geardyn.report.plot_sensitivity import (DENSE_LINES, SYMLOG_FLOOR, SYMLOG_RATIO, figure_vs_speed, magnitude_panels,
                                                 plot_sensitivity_magnitudes)
    from geardyn.sensitivity.responses import response_label
    from geardyn.sensitivity.spectra import spectra

    cfg = ctx.preset("classic-19-48")
    settings = ctx.settings
    severities = [SEVERITY_NAMES.get(s, s) for s in settings.severities]
    # the study may have been run ahead (the builder's prepare step, in another process)
    study = ctx.cached("prepared:sensitivity", lambda: run_study(settings, executor=ctx.executor))
    s = study.sensitivity
    rpm = [float(r) for r in s["rpm"].values]
    top = max(rpm)
    figures = []
    spec_data = {}
    for number, sev in (("7", "healthy"), ("11", "25%"), ("12", "50%")):
        spec = spectra(cfg, study, sev, top, samples_per_mesh=settings.samples_per_mesh)
        spec_data[sev] = spec
        fig = figure_vs_speed(s, spec, severity=sev, rpm=top, fmax=12 * top / 60 * cfg.pair.pinion.n_teeth,
                              response=RESPONSE)
        figures.append(PaperFigure(
            f"fig{number}", number, f"Sensitivity against pinion speed, {sev}",
            f"(a) Normalised sensitivity S of the {response_label(RESPONSE, unit=False)} to ε_α and the pit "
            f"parameters, {sev}, central differences (solid) and the one-sided S⁺ (dashed) / S⁻ (dotted) of the "
            f"seed's ±{settings.step:.0%} curves, against pinion speed (where the parameters' largest |S| differ by "
            f"more than a factor {SYMLOG_RATIO:g}, on a symmetric logarithmic axis, linear about 0 below "
            f"{SYMLOG_FLOOR:g} of the largest |S|); (b) line spectra of the gear acceleration at {top:.0f} rpm for "
            "the base geometry and ε_α ± h (a steady-state period has lines only): as stems, each series shifted by "
            f"a tenth of the line spacing so that equal lines stay apart, when at most {DENSE_LINES} lines are in "
            "view, else as the line through them.",
            f"Left: lines of S against speed for four parameters ({sev}); right: three line spectra of the gear "
            "acceleration drawn as stems.", fig, _fig_data(s, sev)))
    panels = magnitude_panels()
    for number, sev in (("8", "healthy"), ("9", "25%"), ("10", "50%")):
        figures.append(PaperFigure(
            f"fig{number}", number, f"Sensitivity magnitudes per parameter, {sev}",
            "|S| per parameter, bars grouped by speed, for four responses: "
            + ", ".join(f"({tag}) {words}" for tag, words in panels.items())
            + f"; {sev}. A short mark on the axis is S = 0, a grey cross an S that is undefined (0/0: the response "
            "is 0 at the base point).",
            f"Four bar charts of |S| per parameter and speed for the {sev} state.",
            plot_sensitivity_magnitudes(s, severity=sev), _fig_data(s, sev)))
    figures.sort(key=lambda f: int(f.number))
    ranks = rankings(s)
    rows = []
    for sev in severities:
        for j, r in enumerate(rpm):
            row = {"severity": sev, "rpm": r}
            for p in s["parameter"].values:
                row[f"S_{p}"] = float(s["central"].sel(response=RESPONSE, severity=sev, parameter=p).values[j])
            row["ranking"] = " > ".join(ranks[sev][f"{r:g}"])
            rows.append(row)
    params = [str(p) for p in s["parameter"].values]
    table = PaperTable(
        "sensitivity", "S1", "Central sensitivities of the RMS gear acceleration",
        f"S = (R(p(1+h)) − R(p(1−h)))/(2h R(p)), dimensionless, with h = "
        + ", ".join(f"{p} {h:.2f}" for p, h in study.steps.items())
        + " (ε_α's step is limited to valid geometry); ranking by |S|.",
        (("severity", "state", ""), ("rpm", "rpm", ".0f"), *((f"S_{p}", f"S {p}", ".3g") for p in params),
         ("ranking", "ranking by |S|", "")),
        tuple(rows),
    )
    runs = _runs(study, settings.record_length)
    claims = _claims(s, rpm, study.steps)
    tables = [table]
    if set(SEVERITY_NAMES.values()) <= set(severities):
        from geardyn.sensitivity.claims import seed_claims

        tables.append(PaperTable(
            "sensitivity_claims", "S2", "The sensitivity module's own judgement, across all eight responses",
            "geardyn.sensitivity.claims.seed_claims judges the same claims by its rules over every response (amplitudes "
            "and fault indicators), where the verdicts above read the RMS gear acceleration alone; where the two "
            "differ, the response decides.",
            (("figure", "seed (figure)", ""), ("claim", "claim", ""), ("verdict", "verdict", ""),
             ("evidence", "evidence", "")),
            tuple(seed_claims(study)),
        ))
    intro = [
        "The seed's §4.3 varies the contact ratio ε_α and the pit's depth, width and position by ±20 % one at a "
        "time, at speeds from 500 to 3000 rpm, for the healthy gear and 25 % / 50 % pitting, but never defines "
        "its sensitivity |S| (erratum 16). geardyn.sensitivity defines it as the normalised central difference "
        "(an elasticity), computes every response exactly on one period of the periodic steady state (equal to "
        f"a {settings.record_length:g} s record, which only repeats it) and, since +20 % of ε_α would undercut "
        "the 19-tooth pinion, uses the largest valid ε_α step (Table S1).",
    ]
    summary = {"sensitivity": {"response": RESPONSE, "rpm": rpm, "steps": study.steps, "rankings": ranks,
                               "central": {sev: {p: [float(v) for v in s["central"].sel(
                                   response=RESPONSE, severity=sev, parameter=p).values] for p in params}
                                   for sev in severities},
                               "sweep": {k: v for k, v in study.summary.items() if k != "out"}}}
    return PartResult(intro=intro, figures=figures, tables=tables, claims=claims, runs=runs, summary=summary)


def _fig_data(s, severity: str):
    ds = s.sel(severity=severity).drop_vars("severity", errors="ignore").copy()
    for v in list(ds.variables):
        if ds[v].dtype == object:
            ds[v] = ds[v].astype(str)
    ds.attrs.update(severity=severity, response_of_claims=RESPONSE)
    return ds


def _runs(study, record_length: float) -> list:
    """The study's distinct runs as 10 s records (what the seed integrates), for the RK45
    estimate; geardyn's wall time is the sweep's, shared equally by its runs."""
    keys = study.responses["key"]
    by_speed = {}
    for j, speed in enumerate(study.responses["speed"].values):
        by_speed[float(speed)] = len({str(k) for k in np.ravel(keys.isel(speed=j).values)})
    n = sum(by_speed.values())
    wall = float(study.summary.get("wall_time_s", 0.0))
    return [RunRecord(speed, record_length, wall / n) for speed, count in by_speed.items() for _ in range(count)]


def _claims(s, rpm, steps) -> list:
    claims = []
    eps = {sev: _abs(s, sev, "contact_ratio") for sev in ("healthy", "25%", "50%")}
    pits = {sev: np.max([_abs(s, sev, p) for p in PIT_PARAMETERS], axis=0) for sev in ("healthy", "25%", "50%")}
    claims.append(Claim(
        key="fig7a_eps_rises", ref="Fig. 7(a)", quote="the sensitivity of contact ratio ϵ increases steadily with the "
        "gear speed, from 500 to 3000 rpm",
        criterion=f"|S_ε| of the healthy gear is larger at the top speed than at the lowest and rises on at least "
                  f"{STEADY_SHARE:.0%} of the speed steps",
        result="|S_ε| by rpm " + _fmt(eps["healthy"], rpm), verdict=judge(_steady_rise(eps["healthy"])),
    ))
    claims.append(Claim(
        key="fig7a_pits_flat", ref="Fig. 7(a)", quote="The bore related parameters (depth, width, and bore center) "
        "remain virtually flat and negligible",
        criterion="the healthy gear's sensitivity to every pit parameter is zero at every speed (there is no pit)",
        result=f"largest |S| of a pit parameter, healthy: {float(np.max(pits['healthy'])):.3g}",
        verdict=judge(bool(np.all(pits["healthy"] == 0.0))),
    ))
    dominant = {sev: [max(("contact_ratio", *PIT_PARAMETERS), key=lambda p: _abs(s, sev, p)[j]) for j in
                      range(len(rpm))] for sev in ("healthy", "25%", "50%")}
    claims.append(Claim(
        key="fig8_eps_dominant", ref="Fig. 8", quote="the maximum amplitude |S| is consistently concentrated on the "
        "ε_α parameter", criterion="for the healthy gear ε_α has the largest |S| at every speed",
        result="largest |S| by rpm: " + ", ".join(f"{r:g}: {d}" for r, d in zip(rpm, dominant["healthy"])),
        verdict=judge(all(d == "contact_ratio" for d in dominant["healthy"])),
    ))
    claims.append(Claim(
        key="fig9a_eps_low_speed", ref="Fig. 9(a), Abstract", quote="at low speeds … the dynamic behavior is primarily "
        "governed by the [contact] ratio … in the early stages of damage",
        criterion=f"at 25 % pitting and the lowest speed ({rpm[0]:g} rpm) ε_α has the largest |S|",
        result=f"{rpm[0]:g} rpm, 25 %: largest |S| {dominant['25%'][0]}; |S_ε| = {eps['25%'][0]:.3g}, largest pit "
               f"|S| = {pits['25%'][0]:.3g}",
        verdict=judge(dominant["25%"][0] == "contact_ratio"),
    ))
    high = [j for j, r in enumerate(rpm) if r >= 0.8 * max(rpm)]
    pit_top = [dominant["50%"][j] in ("pit_depth", "pit_radius") for j in high]
    claims.append(Claim(
        key="abstract_pits_high_speed", ref="Abstract, Fig. 10(c), Conclusion 3", quote="at high speeds and advanced "
        "degradation levels, pit depth and width become dominant",
        criterion=f"at 50 % pitting and every speed ≥ {0.8 * max(rpm):g} rpm the largest |S| is the pit depth's or "
                  "width's (radius)",
        result="50 %, largest |S| by rpm: " + ", ".join(f"{rpm[j]:g}: {dominant['50%'][j]}" for j in high),
        verdict=judge(all(pit_top)),
    ))
    neg25 = bool(np.all(pits["25%"] < NEGLIGIBLE * eps["25%"]))
    claims.append(Claim(
        key="fig11a", ref="Fig. 11(a)", quote="under 25% pitting fault, the sensitivity of the contact ratio (ϵ_α) "
        "increases steadily with pinion speed … The pitting parameters … remain virtually flat and negligible",
        criterion=f"at 25 %, |S_ε| rises steadily (as for Fig. 7a) and every pit |S| stays below {NEGLIGIBLE:g}·|S_ε|",
        result="|S_ε| " + _fmt(eps["25%"], rpm) + "; largest pit |S| " + _fmt(pits["25%"], rpm),
        verdict=judge(_steady_rise(eps["25%"]) and neg25),
    ))
    claims.append(Claim(
        key="fig12a", ref="Fig. 12(a)", quote="under 50% pitting fault, the sensitivity of ϵ_α … dominates at all "
        "speeds and steadily increases with pinion speed",
        criterion="at 50 %, ε_α has the largest |S| at every speed and |S_ε| rises steadily",
        result="|S_ε| " + _fmt(eps["50%"], rpm) + "; largest |S| by rpm " + ", ".join(dominant["50%"]),
        verdict=judge(all(d == "contact_ratio" for d in dominant["50%"]) and _steady_rise(eps["50%"])),
    ))
    depth = _abs(s, "50%", "pit_depth")
    on_grid = any(abs(r - PEAK_RPM) < 1e-6 for r in rpm)
    peak = rpm[int(np.argmax(depth))]
    claims.append(Claim(
        key="fig12b_depth_peak", ref="Fig. 12(b)", quote="The depth related sensitivity peaks around 2500 rpm",
        criterion=f"at 50 %, |S_depth| is largest at {PEAK_RPM:g} rpm of the speed grid",
        result="|S_depth| " + _fmt(depth, rpm) + f" (largest at {peak:g} rpm)",
        verdict=judge((abs(peak - PEAK_RPM) < 1e-6) if on_grid else None),
        why="" if on_grid else f"{PEAK_RPM:g} rpm is not on this run's speed grid (the quick report's)",
    ))
    pos = {sev: float(np.mean(_abs(s, sev, "pit_roll"))) for sev in ("25%", "50%")}
    sizes = {sev: min(float(np.mean(_abs(s, sev, "pit_depth"))), float(np.mean(_abs(s, sev, "pit_radius"))))
             for sev in ("25%", "50%")}
    claims.append(Claim(
        key="discussion_position", ref="Section 5, Conclusions", quote="the location of the pit … has a relatively "
        "weaker influence … severity parameters play a more decisive role than spatial position",
        criterion="at 25 % and 50 %, the mean |S| over speed of the pit position is below those of both depth and width",
        result=", ".join(f"{sev}: position {pos[sev]:.3g}, smaller of depth/width {sizes[sev]:.3g}" for sev in pos),
        verdict=judge(all(pos[sev] < sizes[sev] for sev in pos)),
    ))
    return claims
