"""Figures without pyplot: each plot owns its Figure on an Agg canvas (no global state)."""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["new_axes", "new_figure"]


def new_figure(figsize: tuple[float, float]) -> Figure:
    """A constrained-layout Figure with its own Agg canvas (``savefig`` works at once).

    Parameters
    ----------
    figsize
        (width, height) of the figure, inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_axes(ax, figsize: tuple[float, float]):
    """``ax`` itself, or the axes of a new figure of ``figsize`` inches when it is None.

    Parameters
    ----------
    ax
        Axes to draw on, or None for a new figure.
    figsize
        (width, height) of the new figure, inches (unused when ``ax`` is given).

    Returns
    -------
    matplotlib.axes.Axes
    """
    return ax if ax is not None else new_figure(figsize).add_subplot()
