"""Figs. 7–12 of the seed: the one-at-a-time ±20 % sensitivity over speed per damage state
(:func:`geardyn.sensitivity.local.local_sensitivity`), with the seed's claims judged.

The claims are the checks of :mod:`geardyn.sensitivity.claims` (the same ones
``geardyn sensitivity --json`` gives), read on the RMS of the gear's lateral acceleration (the
seed does not say which response its |S| is of, erratum 16); the figures show four responses.
"""

from __future__ import annotations


import numpy as np

from geardyn.report.paper.core import Claim, PaperContext, PaperFigure, PaperTable, PartResult, RunRecord
from geardyn.sensitivity.claims import CHECKS, LABELS, ONE_SIDED_FACTOR, RESPONSE, one_sided_disagreement

__all__ = ["RESPONSE", "absent_parameters", "compute_sensitivity", "rankings", "run_study", "sweep_speeds"]

PIT_PARAMETERS = ("pit_depth", "pit_radius", "pit_roll")
SEVERITY_NAMES = {"0%": "healthy", "25%": "25%", "50%": "50%"}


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


def absent_parameters(sensitivity, severity: str) -> list[str]:
    """Parameters a damage state does not have: every one of their varied runs is the base run
    (the study's S is exactly 0 by construction, e.g. the pit parameters of a healthy gear).

    Parameters
    ----------
    sensitivity
        ``LocalSensitivity.sensitivity``.
    severity
        The damage state.
    """
    c = sensitivity["central"].sel(severity=severity)
    return [str(p) for p in c["parameter"].values
            if severity == "healthy" and str(p) in PIT_PARAMETERS and bool(np.all(c.sel(parameter=p).values == 0.0))]


def rankings(sensitivity, response: str = RESPONSE) -> dict:
    """Parameters ordered by |S| (largest first) per damage state and speed (rpm); parameters a
    state does not have (:func:`absent_parameters`: a healthy gear's pit) are not ranked.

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
        absent = set(absent_parameters(sensitivity, str(sev)))
        for j, rpm in enumerate(sensitivity["rpm"].values):
            vals = np.abs(s.sel(severity=sev).values[:, j])
            order = [params[i] for i in np.argsort(-np.nan_to_num(vals, nan=-1.0), kind="stable")]
            out[str(sev)][f"{rpm:g}"] = [p for p in order if p not in absent]
    return out


def _table_one_sided(s, severities, rpm, steps) -> PaperTable:
    """Table S1: S⁻, S⁺ and S of the claims' response per state, speed and parameter, with the
    speeds where the one-sided differences disagree flagged (there S is not a local slope)."""
    rows = []
    for sev in severities:
        absent = set(absent_parameters(s, sev))
        flagged = {p: {r for r, *_ in one_sided_disagreement(s, sev, p)} for p in s["parameter"].values}
        for j, r in enumerate(rpm):
            for p in s["parameter"].values:
                if str(p) in absent:
                    continue
                sel = dict(response=RESPONSE, severity=sev, parameter=p)
                rows.append({"severity": sev, "rpm": r, "parameter": LABELS.get(str(p), str(p)),
                             "S_minus": float(s["minus"].sel(**sel).values[j]),
                             "S_plus": float(s["plus"].sel(**sel).values[j]),
                             "S": float(s["central"].sel(**sel).values[j]),
                             "one_sided": "DISAGREE" if r in flagged[p] else "agree"})
    n_bad = sum(row["one_sided"] == "DISAGREE" for row in rows)
    return PaperTable(
        "sensitivity", "S1", "One-sided and central sensitivities of the RMS gear acceleration",
        "S⁻ = (R(p) − R(p(1−h)))/(h R(p)), S⁺ = (R(p(1+h)) − R(p))/(h R(p)) and the central S = (S⁺ + S⁻)/2, "
        "dimensionless, with h = " + ", ".join(f"{p} {h:.2f}" for p, h in steps.items())
        + f" (ε_α's step is limited to valid geometry). 'DISAGREE' marks S⁺ and S⁻ of opposite signs or more than "
        f"a factor {ONE_SIDED_FACTOR:g} apart: there the response is not linear over the step (it crosses a "
        f"resonance) and S is no local slope ({n_bad} of {len(rows)} rows). The healthy gear's pit parameters are "
        "left out: it has no pit, so their S are 0 by construction.",
        (("severity", "state", ""), ("rpm", "rpm", ".0f"), ("parameter", "parameter", ""), ("S_minus", "S⁻", ".3g"),
         ("S_plus", "S⁺", ".3g"), ("S", "S", ".3g"), ("one_sided", "S⁺ vs S⁻", "")),
        tuple(rows),
    )


def _table_rankings(ranks, severities, rpm) -> PaperTable:
    rows = [{"severity": sev, "rpm": r, "ranking": " > ".join(LABELS.get(p, p) for p in ranks[sev][f"{r:g}"])}
            for sev in severities for r in rpm]
    return PaperTable(
        "sensitivity_ranking", "S2", "Parameters ranked by |S| of the RMS gear acceleration",
        "Largest |S| first, per damage state and speed. The healthy gear has only ε_α: it has no pit to rank.",
        (("severity", "state", ""), ("rpm", "rpm", ".0f"), ("ranking", "ranking by |S|", "")),
        tuple(rows),
    )


def compute_sensitivity(ctx: PaperContext) -> PartResult:
    """Figs. 7–12 computed by the local study, the claims of §4.3, the abstract and the
    conclusions judged on them.

    Parameters
    ----------
    ctx
        The report run's context (its executor runs the study's tasks).
    """
    from geardyn.report._figure import new_figure
    from geardyn.report.plot_sensitivity import plot_sensitivity_magnitudes, plot_sensitivity_vs_speed, plot_spectra
    from geardyn.sensitivity.figures import spectra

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
        fig = new_figure((13.0, 4.5))
        ax1, ax2 = fig.subplots(1, 2)
        plot_sensitivity_vs_speed(s, severity=sev, ax=ax1)
        spec = spectra(cfg, study, sev, top, samples_per_mesh=settings.samples_per_mesh)
        spec_data[sev] = spec
        plot_spectra(spec, title=f"{sev}, {top:.0f} rpm", ax=ax2)
        ax2.set_xlim(0, 12 * top / 60 * cfg.pair.pinion.n_teeth)
        figures.append(PaperFigure(
            f"fig{number}", number, f"Sensitivity against pinion speed, {sev}",
            f"(a) Normalised sensitivity S of the RMS gear acceleration to ε_α and the pit parameters, "
            f"{sev}, central differences (solid) and the one-sided S⁺ (dashed) / S⁻ (dotted) of the seed's "
            f"±{settings.step:.0%} curves, against pinion speed; (b) spectra of the gear acceleration at {top:.0f} "
            "rpm for the base geometry and ε_α ± h.",
            f"Left: lines of S against speed for four parameters ({sev}); right: three overlaid acceleration "
            "spectra.", fig, _fig_data(s, sev)))
    for number, sev in (("8", "healthy"), ("9", "25%"), ("10", "50%")):
        figures.append(PaperFigure(
            f"fig{number}", number, f"Sensitivity magnitudes per parameter, {sev}",
            f"|S| per parameter, bars grouped by speed, for four responses: (a) RMS gear acceleration, (b) DTE "
            f"peak-to-peak, (c) first mesh-harmonic amplitude, (d) kurtosis of the gear acceleration; {sev}.",
            f"Four bar charts of |S| per parameter and speed for the {sev} state.",
            plot_sensitivity_magnitudes(s, severity=sev), _fig_data(s, sev)))
    figures.sort(key=lambda f: int(f.number))
    ranks = rankings(s)
    params = [str(p) for p in s["parameter"].values]
    tables = [_table_one_sided(s, severities, rpm, study.steps), _table_rankings(ranks, severities, rpm)]
    runs = _runs(study, settings.record_length)
    claims = [Claim.from_check(check, outcome) for check, outcome in CHECKS.judge(s)]
    intro = [
        "The seed's §4.3 varies the contact ratio ε_α and the pit's depth, width and position by ±20 % one at a "
        "time, at speeds from 500 to 3000 rpm, for the healthy gear and 25 % / 50 % pitting, but never defines "
        "its sensitivity |S| (erratum 16). geardyn.sensitivity defines it as the normalised central difference "
        "(an elasticity), computes every response exactly on one period of the periodic steady state (equal to "
        f"a {settings.record_length:g} s record, which only repeats it) and, since +20 % of ε_α would undercut "
        "the 19-tooth pinion, uses the largest valid ε_α step (Table S1).",
    ]
    summary = {"sensitivity": {"response": RESPONSE, "rpm": rpm, "steps": study.steps, "rankings": ranks,
                               **{kind: {sev: {p: [float(v) for v in s[kind].sel(
                                   response=RESPONSE, severity=sev, parameter=p).values] for p in params}
                                   for sev in severities} for kind in ("central", "plus", "minus")},
                               "one_sided_disagree": [{"severity": sev, "parameter": p, "rpm": r}
                                                      for sev in severities for p in params
                                                      for r, *_ in one_sided_disagreement(s, sev, p)],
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
