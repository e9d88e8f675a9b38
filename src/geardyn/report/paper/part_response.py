"""Figs. 4–6 of the seed: the vibration response at 100 rpm, healthy, 25 % and 50 % pitting."""

from __future__ import annotations

from geardyn.report.paper.core import PaperContext, PartResult

__all__ = ["compute_response", "closed_form_checks"]


def compute_response(ctx: PaperContext) -> PartResult:
    """Figs. 4–6 with the seed's claims judged (needs :mod:`geardyn.signals`).

    Parameters
    ----------
    ctx
        The report run's context.
    """
    return PartResult(status="unavailable", intro=[
        "geardyn.signals is installed, but this version of the report does not draw Figs. 4–6 from it yet."])


def closed_form_checks() -> list[dict]:
    """Closed-form checks of the signal indicators (rows of the validation table)."""
    return []
