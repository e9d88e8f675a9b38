"""Figs. 7–12 of the seed: one-at-a-time sensitivity over speed per damage state."""

from __future__ import annotations

from geardyn.report.paper.core import PaperContext, PartResult

__all__ = ["compute_sensitivity"]


def compute_sensitivity(ctx: PaperContext) -> PartResult:
    """Figs. 7–12 with the seed's claims judged (needs :mod:`geardyn.sensitivity`).

    Parameters
    ----------
    ctx
        The report run's context.
    """
    return PartResult(status="unavailable", intro=[
        "geardyn.sensitivity is installed, but this version of the report does not draw Figs. 7–12 from it yet."])
