"""Figs. 7–12 of the seed: one-at-a-time sensitivity over speed per damage state.

Computed by :func:`geardyn.sensitivity.local.local_sensitivity` (the study defined in
docs/sensitivity.md) and judged by :func:`geardyn.sensitivity.claims.seed_claims`, whose rules
are stated in its code; this part only lays the results out.
"""

from __future__ import annotations

import math

from geardyn.report.paper.core import (CONFIRMED, CONTRADICTED, NOT_REPRODUCIBLE, Claim, PaperContext, PaperFigure,
                                       PartResult, RunRecord)

__all__ = ["compute_sensitivity"]

_STATE = {"0%": "healthy"}


def _verdict(text: str) -> tuple[str, str]:
    """The report's verdict for a claim verdict of :func:`seed_claims`, and why when partial."""
    if text == "confirmed":
        return CONFIRMED, ""
    if text == "not reproducible":
        return NOT_REPRODUCIBLE, "the effect the claim describes is absent (all sensitivities below the threshold)"
    if text == "contradicted":
        return CONTRADICTED, ""
    return CONTRADICTED, f"as stated the claim does not hold in general: {text}"


def _figures(ctx, study, cfg) -> list[PaperFigure]:
    from geardyn.report._figure import new_figure
    from geardyn.report.plot_sensitivity import plot_sensitivity_magnitudes, plot_sensitivity_vs_speed, plot_spectra
    from geardyn.sensitivity.figures import FIGURES, spectra

    s = study.sensitivity
    top = float(max(s["rpm"].values))
    data = s.copy()
    for name in ("severity", "response", "parameter"):
        data = data.assign_coords({name: data[name].values.astype(str)})
    out = []
    for name, (kind, severity) in FIGURES.items():
        number = str(int(name[3:5]))
        if kind == "speed":
            fig = new_figure((13.0, 4.5))
            ax1, ax2 = fig.subplots(1, 2)
            plot_sensitivity_vs_speed(s, severity=severity, ax=ax1)
            plot_spectra(spectra(cfg, study, severity, top), title=f"{severity}, {top:.0f} rpm", ax=ax2)
            ax2.set_xlim(0, 12 * top / 60 * cfg.pair.pinion.n_teeth)
            caption = (f"{severity}: (a) normalised sensitivity S of the RMS gear acceleration to ε_α, pit depth, "
                       f"pit radius and pit position against pinion speed (central S solid, one-sided S⁺ dashed, "
                       f"S⁻ dotted); (b) amplitude spectrum of the gear acceleration at {top:.0f} rpm for the base "
                       "geometry and ε_α ± h.")
            alt = f"Sensitivity against speed for {severity}, and three overlaid acceleration spectra."
        else:
            fig = plot_sensitivity_magnitudes(s, severity=severity)
            caption = (f"{severity}: |S| per parameter, bars per speed, for (a) RMS gear acceleration, (b) DTE "
                       "peak-to-peak, (c) first mesh-harmonic amplitude, (d) sideband energy ratio.")
            alt = f"Four bar charts of sensitivity magnitudes per parameter for {severity}."
        out.append(PaperFigure(f"fig{number}", number, f"Sensitivity, {severity}", caption, alt, fig,
                               data.sel(severity=severity)))
    return out


def compute_sensitivity(ctx: PaperContext) -> PartResult:
    """Figs. 7–12 with the seed's claims judged (needs :mod:`geardyn.sensitivity`).

    Parameters
    ----------
    ctx
        The report run's context.
    """
    from geardyn.sensitivity.claims import seed_claims
    from geardyn.sensitivity.local import local_sensitivity

    cfg = ctx.preset("classic-19-48")
    st = ctx.settings
    states = tuple(_STATE.get(s, s) for s in st.severities)
    executor = "serial" if ctx.executor == "serial" else "processes"
    study = local_sensitivity(cfg, speeds=[r * math.pi / 30 for r in st.sweep_rpm], severities=states,
                              step=st.step, executor=executor)
    runs = []
    wall = study.responses["wall_time_s"]
    for speed in study.responses["speed"].values:
        for w in wall.sel(speed=speed).values.ravel():
            runs.append(RunRecord(float(speed), st.record_length, float(w)))
    claims = []
    for c in seed_claims(study):
        verdict, why = _verdict(c["verdict"])
        claims.append(Claim(ref=f"Fig. {c['figure']}", quote=c["claim"],
                            criterion="rule in geardyn.sensitivity.claims (stated with each evidence)",
                            result=c["evidence"], verdict=verdict, why=why, key=f"sens_{len(claims) + 1}"))
    intro = [
        "The seed's sensitivity study (§4.3) never defines its |S| (erratum 16), its damage levels (erratum 15) or "
        "the pit centre (erratum 14). geardyn computes the normalised central sensitivity "
        "S = (R(p(1+h)) − R(p(1−h)))/(2h R(p)) and the one-sided ones, for ε_α (realised through the addendum "
        "coefficients), pit depth, pit radius and pit position (roll angle of the centres), on responses of the "
        "periodic steady state; the 25 % / 50 % states are a row of 4 pits at the pitch point cutting 25 % / 50 % of "
        "the face width (docs/sensitivity.md).",
        f"Steps used: {', '.join(f'{k} ±{v:.0%}' for k, v in study.steps.items())}. ±20 % of ε_α is not a valid "
        "geometry for this pair (+20 % undercuts the 19-tooth pinion), so ε_α uses the largest valid step.",
    ]
    return PartResult(intro=intro, figures=_figures(ctx, study, cfg), claims=claims, runs=runs,
                      summary={"steps": study.steps, "n_runs": study.summary["n_computed"],
                               "n_failed": study.summary["n_failed"]})
