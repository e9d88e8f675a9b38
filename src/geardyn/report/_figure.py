"""Figures without pyplot: each plot owns its Figure on an Agg canvas (no global state)."""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["new_axes", "new_figure"]


def new_figure(figsize: tuple[float, float]) -> Figure:
    """A constrained-layout Figure with its own Agg canvas (``savefig`` works at once)."""
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_axes(ax, figsize: tuple[float, float]):
    """``ax`` itself, or the axes of a new figure of ``figsize`` inches when it is None."""
    return ax if ax is not None else new_figure(figsize).add_subplot()
