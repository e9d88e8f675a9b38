"""What a reader of a figure would object to, found on the laid-out figure itself.

:func:`figure_problems` returns one line per problem, empty when there is none:

* a text cut off at the edge of the figure;
* two visible texts (titles, axis and tick labels, legend entries, annotations) whose boxes
  on the canvas overlap (``Text.get_window_extent``), or a legend over a bar;
* a title, axis label, legend entry or annotation that shows a Python repr (``<...>``,
  ``{'...``, ``None``), a class name (``SimulationResult``) or a raw variable name
  (``rms_acc_gear_m_per_s2``; mathtext between ``$`` is left out);
* a panel letter the caption names, "(c)", that no panel title starts with;
* an axes with nothing drawn in it (no finite line, no bar of non-zero size, no collection
  or image), such as a bar chart of zeros and NaNs.

The paper builder runs it on every figure it writes (``PartResult.extra["figure_problems"]``)
and the tests require it to be empty.
"""

from __future__ import annotations

import re

import numpy as np
from matplotlib.container import BarContainer

__all__ = ["figure_problems", "figure_texts", "panel_letters"]

_IDENTIFIER = re.compile(r"\b[a-z][a-z0-9]*_[a-z0-9_]*[a-z0-9]\b")  # snake_case (ASCII: ε_α is allowed)
_CLASS = re.compile(r"\b[A-Z][a-z]+[A-Z][A-Za-z]*\b")  # CamelCase
_REPR = re.compile(r"<[^>]*>|\{'|\['|\bNone\b|\bnan\b|\bTrue\b|\bFalse\b")
_MATH = re.compile(r"\$[^$]*\$")
_PANEL = re.compile(r"^\(([a-z])\)")
_CAPTION_PANEL = re.compile(r"\(([a-z])\)")


def _visible(t) -> bool:
    return bool(t.get_visible() and t.get_text().strip() and t.get_alpha() != 0)


def figure_texts(fig) -> list[tuple[str, object]]:
    """(kind, Text) of every text the figure draws: ``title``, ``label``, ``tick``, ``legend``,
    ``text`` (annotations and free text), ``suptitle``.

    Parameters
    ----------
    fig
        A laid-out matplotlib Figure (saved or drawn once, so that its layout is final).
    """
    out = []
    for t in fig.texts:
        out.append(("suptitle" if t is getattr(fig, "_suptitle", None) else "text", t))
    for leg in fig.legends:
        out += [("legend", t) for t in leg.get_texts()]
    # child axes too: a secondary axis (numbered harmonics, named thirds) or an inset has texts of its own
    for ax in [*fig.axes, *(child for parent in fig.axes for child in parent.child_axes)]:
        if not ax.get_visible():
            continue
        out += [("title", t) for t in (ax.title, ax._left_title, ax._right_title)]
        for axis in (ax.xaxis, ax.yaxis):
            out.append(("label", axis.label))
            out.append(("tick", axis.get_offset_text()))
            for tick in axis._update_ticks():  # the ticks inside the view, as drawn
                out += [("tick", t) for t in (tick.label1, tick.label2) if t.get_visible()]
        out += [("text", t) for t in ax.texts]
        leg = ax.get_legend()
        if leg is not None:
            out += [("legend", t) for t in leg.get_texts()]
            out.append(("legend", leg.get_title()))
    return [(k, t) for k, t in out if _visible(t)]


def panel_letters(fig) -> set[str]:
    """The letters of the panel titles "(a) ..." of a figure.

    Parameters
    ----------
    fig
        A matplotlib Figure.
    """
    letters = set()
    for ax in fig.axes:
        for t in (ax.title, ax._left_title, ax._right_title):
            m = _PANEL.match(t.get_text().strip())
            if m and t.get_visible():
                letters.add(m.group(1))
    return letters


def _has_ink(ax) -> bool:
    x0, x1 = sorted(ax.get_xlim())
    y0, y1 = sorted(ax.get_ylim())
    for line in ax.lines:
        x, y = (np.asarray(v, dtype=float) for v in line.get_data())
        if not line.get_visible() or x.size == 0:
            continue
        if ax.get_xaxis_transform() == line.get_transform() or ax.get_yaxis_transform() == line.get_transform():
            return True  # axvline / axhline
        inside = np.isfinite(x) & np.isfinite(y) & (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        if inside.any():
            return True
    for p in ax.patches:
        if not p.get_visible():
            continue
        bb = p.get_window_extent()
        if bb.width > 0.5 and bb.height > 0.5:
            return True
    for c in ax.collections:
        if c.get_visible() and len(c.get_paths()):
            return True
    return bool(ax.images)


def _overlap(a, b) -> bool:
    """Whether two boxes share more than a pixel each way (touching boxes do not overlap)."""
    return min(a.x1, b.x1) - max(a.x0, b.x0) > 1.0 and min(a.y1, b.y1) - max(a.y0, b.y0) > 1.0


def figure_problems(fig, caption: str = "") -> list[str]:
    """What is wrong with a laid-out figure (module docstring); empty when nothing is.

    Parameters
    ----------
    fig
        A matplotlib Figure whose layout is final (saved or drawn once).
    caption
        The figure's caption: each panel letter it names must be a panel title's.

    Returns
    -------
    list of str
        One line per problem.
    """
    renderer = fig.canvas.get_renderer()
    problems = []
    texts = figure_texts(fig)
    boxes = []
    for kind, t in texts:
        bb = t.get_window_extent(renderer)
        boxes.append((kind, t, bb))
        if kind != "tick":
            words = _MATH.sub("", t.get_text())
            for rule, what in ((_IDENTIFIER, "a variable name"), (_CLASS, "a class name"), (_REPR, "a Python repr")):
                m = rule.search(words)
                if m:
                    problems.append(f"{kind} {t.get_text()!r} shows {what} ({m.group(0)!r})")
    page = fig.bbox
    for kind, t, bb in boxes:
        if bb.x0 < page.x0 - 1 or bb.y0 < page.y0 - 1 or bb.x1 > page.x1 + 1 or bb.y1 > page.y1 + 1:
            problems.append(f"{kind} {t.get_text()!r} is cut off at the edge of the figure")
    for i in range(len(boxes)):
        ki, ti, bi = boxes[i]
        for j in range(i + 1, len(boxes)):
            kj, tj, bj = boxes[j]
            if _overlap(bi, bj):
                problems.append(f"{ki} {ti.get_text()!r} overlaps {kj} {tj.get_text()!r}")
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is None or not ax.get_visible():
            continue
        lb = leg.get_window_extent(renderer)
        bars = [p for c in ax.containers if isinstance(c, BarContainer) for p in c.patches if p.get_visible()]
        for p in bars:
            pb = p.get_window_extent(renderer)
            if _overlap(lb, pb):
                problems.append(f"legend of {ax.get_title()!r} covers a bar")
                break
    letters = panel_letters(fig)
    for letter in sorted(set(_CAPTION_PANEL.findall(caption))):
        if letter not in letters:
            problems.append(f"caption names panel ({letter}), the figure has {sorted(letters)}")
    for ax in fig.axes:
        if ax.get_visible() and ax.axison and not _has_ink(ax):
            problems.append(f"axes {ax.get_title()!r} is empty")
    return problems
