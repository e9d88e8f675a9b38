"""What a sweep computes, before any work: which tasks have equal inputs (equal keys), and
which axes change no input (docs/sweeps.md, "Axes that change nothing").

:func:`plan_sweep` takes a :class:`~geardyn.sweeps.spec.SweepSpec` (this module reads its
``kind``, ``fixed``, ``axes``, ``samples`` and ``tasks()``, and does not import it: the spec
imports the plan).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from geardyn.errors import ConfigError, GeardynError
from geardyn.sweeps.tasks import Task, resolve_evaluator

__all__ = ["PLAN_LIMIT", "SweepPlan", "plan_sweep", "spec_key", "with_origins"]

PLAN_LIMIT = 200_000  # tasks whose keys plan_sweep compares (~0.15 ms each for a gear case)


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep's tasks compute, known before any work (:func:`plan_sweep`).

    Parameters
    ----------
    n_tasks
        Tasks of the sweep.
    n_distinct
        Distinct inputs (task keys), each computed once; None when not counted (more than
        :data:`PLAN_LIMIT` tasks).
    inert
        (dimension, reason) of every axis of more than one value along which no task's
        input changes (:func:`~geardyn.sweeps.spec.parse_spec` refuses them).
    shared
        One line per way tasks share inputs: values of one axis that give equal inputs
        whatever the other axes, then an example of the other groups, each with the
        overriding parameters (the evaluator's ``ignored``).
    """

    n_tasks: int
    n_distinct: int | None
    inert: tuple[tuple[str, str], ...] = ()
    shared: tuple[str, ...] = ()

    @property
    def n_duplicates(self) -> int | None:
        """Tasks whose input another task already has (None: not counted)."""
        return None if self.n_distinct is None else self.n_tasks - self.n_distinct


def plan_sweep(spec) -> SweepPlan:
    """Which tasks of ``spec`` have equal inputs (equal keys), before any work.

    Every task is normalised and keyed (an evaluator without ``normalise`` takes the values
    as written, which :func:`~geardyn.sweeps.spec.parse_spec` keeps unique along each axis, so only samples can
    repeat there). For a grid: an axis along which no key changes is ``inert``; values of
    one axis whose tasks have equal keys at every position of the other axes are one line
    of ``shared``; the duplicates these leave unexplained are one more line with an example.
    Above :data:`PLAN_LIMIT` tasks each axis is compared with the others at their first
    values only, and what it finds is reported in ``shared`` (not refused).

    Parameters
    ----------
    spec
        The sweep.

    Returns
    -------
    SweepPlan

    Raises
    ------
    ConfigError
        ``spec`` is not a sweep spec.
    """
    if not all(hasattr(spec, a) for a in ("kind", "fixed", "axes", "samples", "tasks", "n_tasks")):
        raise ConfigError(f"spec={type(spec).__name__} is not a SweepSpec (geardyn.sweeps.parse_spec or load_spec)")
    fn = resolve_evaluator(spec.kind)
    normalise = getattr(fn, "normalise", None)
    n = spec.n_tasks
    if normalise is None and spec.samples is None:
        return SweepPlan(n, n)
    if spec.samples is not None:
        groups: dict[str, list] = {}
        for _, task in spec.tasks():
            groups.setdefault(task.key, []).append(task.coords)
        shared = [g for g in groups.values() if len(g) > 1]
        lines = () if not shared else (f"{n - len(groups)} tasks repeat another's inputs, e.g. "
                                       f"{_coords_text(shared[0][0])} and {_coords_text(shared[0][1])}",)
        return SweepPlan(n, len(groups), (), lines)
    why = _Reasons(spec, getattr(fn, "ignored", None))
    if n > PLAN_LIMIT:
        lines = []
        for a, axis in enumerate(spec.axes):
            keys = {_task_at(spec, [j if b == a else 0 for b in range(len(spec.axes))]).key for j in range(len(axis))}
            if len(axis) > 1 and len(keys) == 1:
                lines.append(f"{spec_key(spec, axis.name)} changes no input with the other axes at their first values"
                             f"{why.of(axis, 1)} (only these were compared: more than {PLAN_LIMIT} tasks)")
        return SweepPlan(n, None, (), tuple(lines))
    index: dict[str, int] = {}
    ids = np.empty(n, dtype=np.int64)
    for i, task in spec.tasks():
        ids[i] = index.setdefault(task.key, len(index))
    shape = tuple(len(a) for a in spec.axes)
    grid = ids.reshape(shape)
    inert, lines, reps = [], [], []
    for a, axis in enumerate(spec.axes):
        classes: dict[bytes, list[int]] = {}
        for j in range(len(axis)):
            classes.setdefault(np.take(grid, j, axis=a).tobytes(), []).append(j)
        rep = np.empty(len(axis), dtype=np.int64)
        for members in classes.values():
            rep[members] = members[0]
            if 1 < len(members) < len(axis):  # all of them: the axis is inert (below)
                others = [d for d in spec.dims if d != axis.name]
                lines.append(f"{spec_key(spec, axis.name)}: {' and '.join(_label(axis, j) for j in members)} give equal "
                             f"inputs{' at every ' + ', '.join(others) if others else ''}{why.of(axis, members[1])}")
        if len(axis) > 1 and len(classes) == 1:
            inert.append((axis.name, why.of(axis, 1)))
        reps.append(rep)
    merged = np.ravel_multi_index(np.ix_(*reps), shape).ravel() if shape else np.zeros(1, dtype=np.int64)
    n_merged = math.prod(len(set(r.tolist())) for r in reps)
    extra = n_merged - len(index)
    if extra > 0:  # duplicates that no whole value of an axis explains: show one
        order = np.lexsort((merged, ids))  # by key, then by merged position
        si, sm = ids[order], merged[order]
        hit = np.flatnonzero((si[1:] == si[:-1]) & (sm[1:] != sm[:-1]))[0]
        i, k = int(order[hit]), int(order[hit + 1])
        ti, tk = _task_at(spec, np.unravel_index(i, shape)), _task_at(spec, np.unravel_index(k, shape))
        lines.append(f"{extra} more task(s) repeat another's inputs, e.g. {_coords_text(ti.coords)} and "
                     f"{_coords_text(tk.coords)}{why.between(np.unravel_index(i, shape), np.unravel_index(k, shape))}")
    return SweepPlan(n, len(index), tuple(inert), tuple(lines))


def _task_at(spec, idx) -> Task:
    """The task at grid position ``idx`` (one index per axis), as :meth:`SweepSpec.tasks` makes it."""
    normalise = getattr(resolve_evaluator(spec.kind), "normalise", None)
    params = _params_at(spec, idx)
    coords: dict[str, Any] = {}
    for axis, j in zip(spec.axes, idx):
        coords.update(axis.coords(int(j)))
    return Task(spec.kind, normalise(params) if normalise is not None else params, coords, records=spec.records)


def _params_at(spec, idx) -> dict[str, Any]:
    params = dict(spec.fixed)
    for axis, j in zip(spec.axes, idx):
        params.update({k: v[int(j)] for k, v in axis.values.items()})
    return params


class _Reasons:
    """Why values give equal inputs, from the evaluator's ``ignored(params)`` (if it has one)."""

    def __init__(self, spec, ignored):
        self.spec, self.ignored = spec, ignored

    def _text(self, params, names) -> str:
        if self.ignored is None:
            return ""
        try:
            ign = self.ignored(params)
        except GeardynError:
            return ""
        parts = [f"{k}: {ign[k]}" for k in names if k in ign]
        return f" ({'; '.join(parts)})" if parts else ""

    def of(self, axis, j: int) -> str:
        """The reasons for ``axis``'s parameters at its value ``j``, the other axes first."""
        idx = [j if a is axis else 0 for a in self.spec.axes]
        return self._text(_params_at(self.spec, idx), list(axis.values))

    def between(self, i, k) -> str:
        """The reasons for the parameters that differ between grid positions ``i`` and ``k``."""
        pi, pk = _params_at(self.spec, i), _params_at(self.spec, k)
        return self._text(pk, [name for name in pk if repr(pk[name]) != repr(pi.get(name))])


def spec_key(spec, name: str) -> str:
    """The spec key that made the dimension ``name``, for messages.

    Parameters
    ----------
    spec
        The sweep.
    name
        One of its dimensions.

    Returns
    -------
    str
        E.g. ``"[grid] severity"``, ``"[[linked]] pit_size"``, ``"[random_pits]"``.
    """
    axis = next(a for a in spec.axes if a.name == name)
    return axis.where or f"[grid] {name}"


def _label(axis, j: int) -> str:
    if len(axis.values) == 1:
        return repr(axis.values[axis.name][j]) if axis.name in axis.values else str(j)
    return f"{axis.name}={j} ({', '.join(f'{k}={v[j]!r}' for k, v in axis.values.items())})"


def _coords_text(coords: Mapping[str, Any]) -> str:
    return "{" + ", ".join(f"{k}={v!r}" for k, v in coords.items()) + "}"


def with_origins(why: str, origins: Mapping[str, str]) -> str:
    """``why`` with where each parameter it names is set (``[random_pits]``, ``[fixed]``).

    Parameters
    ----------
    why
        A reason from the plan, ``" (name: reason; ...)"`` or empty.
    origins
        Parameter name -> the spec table that sets it.

    Returns
    -------
    str
        ``why`` with ``"; pit_layout is set by [random_pits]"`` for each parameter it names.
    """
    import re

    set_by = [f"{k} is set by {origins[k]}" for k in origins if re.search(rf"\b{re.escape(k)}\b", why)]
    if not set_by:
        return why
    return why[:-1] + "; " + "; ".join(set_by) + ")" if why.endswith(")") else f"{why} ({'; '.join(set_by)})"
