"""Declarative sweep specifications (TOML) and the tasks they generate.

A spec file::

    [sweep]
    kind = "gear"                  # evaluator: "gear", "ishigami" or "module:function"
    preset = "classic-19-48"       # gear: the base configuration (or config = "file.toml")
    batch_size = 1                 # optional: tasks per submission
    flush_every = 256              # optional: tasks per shard of the store

    [fixed]                        # parameters common to every task
    input_torque = "20 N m"
    foundation = false             # gear: fillet-foundation term off (default: the config's)

    [grid]                         # the Cartesian product: one dimension per key
    speed = { start = "500 rpm", stop = "3000 rpm", step = "500 rpm" }
    severity = ["healthy", "25%", "50%"]

    [store]                        # optional: how --out stores the results
    format = "netcdf"              # or "zarr" (the optional extra geardyn[zarr])
    records = false                # true: also every task's whole records (size stated first)
    max_size = "1 GB"              # records above this are refused unless raised here / --max-store-size

Parameters that move together are one dimension (with ``severity = "25%"`` fixed instead of
swept: given radius and depth, severity sets nothing else)::

    [[linked]]
    name = "pit_size"              # (default: the first parameter's name)
    pit_radius = ["0.5 mm", "1 mm"]
    pit_depth = ["0.25 mm", "0.5 mm"]

and random layouts are a dimension ``pit_seed`` (seeds seed, seed+1, ...), which replaces
``severity`` and the pit sizes::

    [random_pits]
    n_layouts = 4
    seed = 1
    n_pits = 3
    pit_radius_range = ["0.3 mm", "1 mm"]
    pit_depth_range = ["0.1 mm", "0.3 mm"]

A parameter is set once (one axis, or ``[fixed]``/``[random_pits]``), and an axis along which
no task's input changes is refused, naming the key that overrides it (:func:`plan_sweep`).
Values with units are strings (``"500 rpm"``); each parameter's unit comes from the
evaluator's ``parameters`` table (for ``gear``:
:data:`geardyn.dynamics.cases.CASE_PARAMETERS`). Ranges are ``{start, stop, step}``
(stop included when it lies on the grid) or ``{start, stop, num}``. Every error names the
file and the key.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from geardyn.errors import ConfigError, GeardynError
from geardyn.sweeps.tasks import Task, fingerprint, resolve_evaluator

__all__ = ["DEFAULT_MAX_STORE_BYTES", "PLAN_LIMIT", "STORE_FORMATS", "Axis", "SweepPlan", "SweepSpec", "load_spec",
           "parse_size", "parse_spec", "plan_sweep", "record_size"]

_SWEEP_KEYS = {"kind", "preset", "config", "batch_size", "flush_every"}
_TOP = {"sweep", "fixed", "grid", "linked", "random_pits", "store"}
# a spec beyond these is a mistyped range (a step of 1e-300), refused before any list is built
MAX_AXIS_VALUES = 1_000_000
MAX_TASKS = 10_000_000
_STORE_KEYS = {"format", "records", "max_size"}
STORE_FORMATS = ("netcdf", "zarr")
DEFAULT_MAX_STORE_BYTES = 1e9  # whole records above 1 GB need a confirmation (max_size / --max-store-size)
_SIZE_UNITS = {"B": 1, "kB": 1e3, "KB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12,
               "KiB": 2**10, "MiB": 2**20, "GiB": 2**30, "TiB": 2**40}


def parse_size(text: str | int | float, *, name: str = "max_size") -> float:
    """A storage size such as ``"10 GB"``, ``"512MiB"`` or a number of bytes, in bytes.

    Parameters
    ----------
    text
        Number and unit (B, kB, MB, GB, TB: powers of 1000; KiB, MiB, GiB, TiB: of 1024).
    name
        The option's name, for the message.

    Returns
    -------
    float
        The size, bytes.

    Raises
    ------
    ConfigError
        Not a positive size with a known unit.
    """
    import re

    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value, unit = float(text), "B"
    else:
        m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*", str(text))
        if m is None or (m.group(2) or "B") not in _SIZE_UNITS:
            raise ConfigError(f"{name}={text!r} must be a size such as '10 GB' or '512 MiB' "
                              f"(units {', '.join(_SIZE_UNITS)})")
        value, unit = float(m.group(1)), m.group(2) or "B"
    size = value * _SIZE_UNITS[unit]
    if not (math.isfinite(size) and size > 0):
        raise ConfigError(f"{name}={text!r} must be a positive size")
    return size
_RANDOM_KEYS = {"n_layouts", "seed", "n_pits", "pit_radius_range", "pit_depth_range", "damaged_gear", "damaged_tooth"}


@dataclass(frozen=True)
class Axis:
    """One dimension of a sweep: ``values[name][i]`` for every linked parameter name.

    Parameters
    ----------
    name
        The dimension's name.
    values
        Parameter name -> list of values (SI floats, ints or strings), all of one length.
    where
        The spec key that made it, for messages (default ``"[grid] NAME"``).
    """

    name: str
    values: Mapping[str, Sequence[Any]]
    where: str = ""

    def __len__(self) -> int:
        return len(next(iter(self.values.values())))

    def coords(self, j: int) -> dict[str, Any]:
        """The store labels of position ``j``: every parameter's value, and for linked
        parameters under another name the position ``j`` as the dimension's label."""
        out = {name: vals[j] for name, vals in self.values.items()}
        if self.name not in out:
            out[self.name] = j
        return out


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep: an evaluator, fixed parameters and either axes (a grid) or samples.

    Parameters
    ----------
    kind
        Evaluator name (:data:`geardyn.sweeps.tasks.EVALUATORS`) or ``"module:function"``.
    fixed
        Parameters common to every task (SI values).
    axes
        The grid's dimensions, outermost first.
    samples
        Instead of axes: an explicit list of parameter mappings (a ``task`` dimension; used
        by the studies). A sample's optional ``_coords`` mapping gives its store labels
        (default: its parameters).
    source
        Where the spec came from (for messages).
    batch_size, flush_every
        Executor and store options (tasks per submission, tasks per shard).
    units
        Response name -> unit, kept in the store.
    store_format
        ``"netcdf"`` (default) or ``"zarr"``: the store's file format.
    records
        Also store every task's whole records (the evaluator's channels over time).
    max_store_bytes
        Largest whole-record size accepted without confirmation, bytes (None: 1 GB).

    Raises
    ------
    ConfigError
        From :meth:`tasks` (a value the evaluator refuses) and :meth:`with_fixed` (a
        parameter the evaluator does not take, or one already swept).
    """

    kind: str
    fixed: Mapping[str, Any] = field(default_factory=dict)
    axes: tuple[Axis, ...] = ()
    samples: tuple[Mapping[str, Any], ...] | None = None
    source: str = "spec"
    batch_size: int = 1
    flush_every: int = 256
    units: Mapping[str, str] = field(default_factory=dict)
    store_format: str = "netcdf"
    records: bool = False
    max_store_bytes: float | None = None

    @property
    def dims(self) -> list[str]:
        """The dimension names of a grid (empty for samples)."""
        return [a.name for a in self.axes]

    @property
    def n_tasks(self) -> int:
        """Number of tasks."""
        if self.samples is not None:
            return len(self.samples)
        return math.prod(len(a) for a in self.axes)

    @property
    def fingerprint(self) -> str:
        """Content fingerprint of what the sweep computes (not of its executor options)."""
        return fingerprint({
            "kind": self.kind, "fixed": self.fixed,
            "axes": [[a.name, {k: list(v) for k, v in a.values.items()}] for a in self.axes],
            "samples": None if self.samples is None else [dict(s) for s in self.samples],
        })

    def tasks(self) -> Iterator[tuple[int, Task]]:
        """(index, task) pairs, lazily, in a fixed order (the last axis varies fastest).

        Raises
        ------
        ConfigError
            A parameter value the evaluator refuses (the message names the spec's source).
        """
        normalise = getattr(resolve_evaluator(self.kind), "normalise", None)

        def make(params: dict, coords: dict) -> Task:
            if normalise is None:
                return Task(self.kind, params, coords, records=self.records)
            try:
                return Task(self.kind, normalise(params), coords, records=self.records)
            except ConfigError as exc:  # a bad value of the spec's: name the file (the message names the key)
                raise ConfigError(f"{self.source}: {exc}") from None

        if self.samples is not None:
            for i, s in enumerate(self.samples):
                s = dict(s)
                coords = s.pop("_coords", None)  # labels given with the sample, else its parameters
                yield i, make({**self.fixed, **s}, coords if coords is not None else dict(s))
            return
        sizes = [range(len(a)) for a in self.axes]
        for i, idx in enumerate(itertools.product(*sizes)):
            params, coords = dict(self.fixed), {}
            for axis, j in zip(self.axes, idx):
                for name, vals in axis.values.items():
                    params[name] = vals[j]
                coords.update(axis.coords(j))
            yield i, make(params, coords)

    def with_fixed(self, params: Mapping[str, Any], *, where: str = "option") -> "SweepSpec":
        """The same sweep with more fixed parameters (e.g. the CLI's ``--no-foundation``).

        Parameters
        ----------
        params
            Parameter name -> value (SI, as in ``[fixed]``); ``None`` values are skipped.
        where
            How the values were given, for messages (``"--foundation"``).

        Returns
        -------
        SweepSpec
            ``self`` when nothing is added.

        Raises
        ------
        ConfigError
            A parameter the evaluator does not take, or one the spec already sweeps (a
            ``[grid]``/``[[linked]]`` dimension or a sample's own value).
        """
        import dataclasses

        params = {k: v for k, v in params.items() if v is not None}
        if not params:
            return self
        known = getattr(resolve_evaluator(self.kind), "parameters", {})
        swept = {k for a in self.axes for k in a.values} | {k for s in self.samples or () for k in s}
        for key in params:
            if known and key not in known:
                raise ConfigError(f"{where}: kind {self.kind!r} of {self.source} has no parameter {key!r}")
            if key in swept:
                raise ConfigError(f"{where}: {self.source} already sweeps {key!r}")
        return dataclasses.replace(self, fixed={**self.fixed, **params})

    def manifest(self) -> dict[str, Any]:
        """What the store's manifest records about the spec."""
        return {
            "spec_fingerprint": self.fingerprint, "kind": self.kind, "source": self.source,
            "dims": self.dims, "grid": self.samples is None, "n_tasks": self.n_tasks,
            "axes": {a.name: {k: list(v) for k, v in a.values.items()} for a in self.axes},
            "units": dict(self.units), "store_format": self.store_format, "records": self.records,
            "coord_units": self.coord_units,
        }

    @property
    def coord_units(self) -> dict[str, str]:
        """Unit of every swept parameter that has one (the evaluator's ``parameters`` table)."""
        table = getattr(resolve_evaluator(self.kind), "parameters", {}) or {}
        names = {k for a in self.axes for k in a.values} | {k for smp in self.samples or () for k in smp}
        return {k: table[k] or "1" for k in sorted(names) if table.get(k) is not None}

    @cached_property
    def plan(self) -> "SweepPlan":
        """Which tasks share their inputs (:func:`plan_sweep`), computed once per spec."""
        return plan_sweep(self)


def record_size(spec: SweepSpec) -> dict[str, Any]:
    """The size of a sweep's whole records, before any work: tasks × channels × samples × 8 B.

    Every task's layout is asked of the evaluator (cheap: no simulation); records shorter
    than the longest are stored padded with NaN, so the dense size is what the store holds
    (less when tasks share a key: a key's records are stored once).

    Parameters
    ----------
    spec
        The sweep.

    Returns
    -------
    dict
        ``record_bytes`` (float, B), ``record_channels`` (channel name -> unit),
        ``record_samples`` (samples per channel), ``n_tasks``, ``record_time`` (what the
        ``time`` index means, from the evaluator).

    Raises
    ------
    ConfigError
        An evaluator that cannot store records, or tasks whose channels differ.
    """
    from geardyn.sweeps.tasks import record_layout

    channels: dict[str, str] | None = None
    n_samples = 0
    for _, task in spec.tasks():
        ch, n = record_layout(task.kind, task.params)
        if channels is None:
            channels = ch
        elif ch != channels:
            raise ConfigError(f"{spec.source}: tasks record different channels ({sorted(ch)} vs {sorted(channels)})")
        n_samples = max(n_samples, n)
    channels = channels or {}
    time_note = getattr(resolve_evaluator(spec.kind), "record_time", "sample index of the record")
    return {"record_bytes": float(spec.n_tasks * len(channels) * n_samples * 8), "record_channels": channels,
            "record_samples": n_samples, "n_tasks": spec.n_tasks, "record_time": time_note}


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
        input changes (:func:`parse_spec` refuses them).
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


def plan_sweep(spec: SweepSpec) -> SweepPlan:
    """Which tasks of ``spec`` have equal inputs (equal keys), before any work.

    Every task is normalised and keyed (an evaluator without ``normalise`` takes the values
    as written, which :func:`parse_spec` keeps unique along each axis, so only samples can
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
    """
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
                lines.append(f"{_where(spec, axis.name)} changes no input with the other axes at their first values"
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
                lines.append(f"{_where(spec, axis.name)}: {' and '.join(_label(axis, j) for j in members)} give equal "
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


def _task_at(spec: SweepSpec, idx) -> Task:
    """The task at grid position ``idx`` (one index per axis), as :meth:`SweepSpec.tasks` makes it."""
    normalise = getattr(resolve_evaluator(spec.kind), "normalise", None)
    params = _params_at(spec, idx)
    coords: dict[str, Any] = {}
    for axis, j in zip(spec.axes, idx):
        coords.update(axis.coords(int(j)))
    return Task(spec.kind, normalise(params) if normalise is not None else params, coords, records=spec.records)


def _params_at(spec: SweepSpec, idx) -> dict[str, Any]:
    params = dict(spec.fixed)
    for axis, j in zip(spec.axes, idx):
        params.update({k: v[int(j)] for k, v in axis.values.items()})
    return params


class _Reasons:
    """Why values give equal inputs, from the evaluator's ``ignored(params)`` (if it has one)."""

    def __init__(self, spec: SweepSpec, ignored):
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

    def of(self, axis: Axis, j: int) -> str:
        """The reasons for ``axis``'s parameters at its value ``j``, the other axes first."""
        idx = [j if a is axis else 0 for a in self.spec.axes]
        return self._text(_params_at(self.spec, idx), list(axis.values))

    def between(self, i, k) -> str:
        """The reasons for the parameters that differ between grid positions ``i`` and ``k``."""
        pi, pk = _params_at(self.spec, i), _params_at(self.spec, k)
        return self._text(pk, [name for name in pk if repr(pk[name]) != repr(pi.get(name))])


def _where(spec: SweepSpec, name: str) -> str:
    """The spec key that made the dimension ``name``."""
    axis = next(a for a in spec.axes if a.name == name)
    return axis.where or f"[grid] {name}"


def _label(axis: Axis, j: int) -> str:
    if len(axis.values) == 1:
        return repr(axis.values[axis.name][j]) if axis.name in axis.values else str(j)
    return f"{axis.name}={j} ({', '.join(f'{k}={v[j]!r}' for k, v in axis.values.items())})"


def _coords_text(coords: Mapping[str, Any]) -> str:
    return "{" + ", ".join(f"{k}={v!r}" for k, v in coords.items()) + "}"


def _because(why: str, origins: Mapping[str, str]) -> str:
    """``why`` with where each parameter it names is set (``[random_pits]``, ``[fixed]``)."""
    import re

    set_by = [f"{k} is set by {origins[k]}" for k in origins if re.search(rf"\b{re.escape(k)}\b", why)]
    if not set_by:
        return why
    return why[:-1] + "; " + "; ".join(set_by) + ")" if why.endswith(")") else f"{why} ({'; '.join(set_by)})"


def _err(source: str, key: str, msg: str) -> ConfigError:
    return ConfigError(f"{source}: {key}: {msg}")


def _value(v, unit, source: str, key: str):
    from geardyn.units import to_si

    if unit is None:
        if isinstance(v, (str, int, float, bool)):
            return v
        raise _err(source, key, f"{v!r} must be a string or a number")
    if isinstance(v, list):
        return [_value(x, unit, source, key) for x in v]
    try:
        return to_si(v, unit, name=key)
    except GeardynError as exc:
        raise _err(source, key, str(exc)) from None


def _values(v, unit, source: str, key: str) -> list:
    if isinstance(v, dict):
        if set(v) not in ({"start", "stop", "step"}, {"start", "stop", "num"}):
            raise _err(source, key, "a range needs {start, stop, step} or {start, stop, num}")
        a, b = _value(v["start"], unit, source, key), _value(v["stop"], unit, source, key)
        if "num" in v:
            n = v["num"]
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_AXIS_VALUES:
                raise _err(source, key, f"num={n!r} must be an integer from 1 to {MAX_AXIS_VALUES}")
            return [a + (b - a) * i / (n - 1) if n > 1 else a for i in range(n)]
        s = _value(v["step"], unit, source, key)
        if not (isinstance(s, float) and s > 0 and b >= a):
            raise _err(source, key, f"step must be > 0 and stop >= start (got {v!r})")
        if not (b - a) / s < MAX_AXIS_VALUES:
            raise _err(source, key, f"the range gives more than {MAX_AXIS_VALUES} values (got {v!r})")
        n = int(math.floor((b - a) / s + 1e-9)) + 1
        return [a + i * s for i in range(n)]
    if isinstance(v, list):
        if not v:
            raise _err(source, key, "an empty list of values")
        return [_value(x, unit, source, key) for x in v]
    raise _err(source, key, f"{v!r} must be a list of values or a range table")


def parse_spec(raw: Mapping[str, Any], *, source: str = "spec", base: Path | None = None) -> SweepSpec:
    """Build a :class:`SweepSpec` from a parsed TOML document.

    Parameters
    ----------
    raw
        The TOML document.
    source
        Its name in messages (the file).
    base
        Folder that relative ``config`` paths are read from.

    Raises
    ------
    ConfigError
        Unknown tables or keys, bad values or units, unknown parameters, an unknown
        evaluator, more than :data:`MAX_AXIS_VALUES` values on an axis or :data:`MAX_TASKS`
        tasks, a parameter set twice, a repeated value (set of linked values) on an axis,
        or an axis that changes no task's input (:func:`plan_sweep`; each message names the
        file and the key).
    """
    unknown = sorted(set(raw) - _TOP)
    if unknown:
        raise _err(source, unknown[0], f"unknown table; allowed: {', '.join(sorted(_TOP))}")
    sweep = raw.get("sweep")
    if not isinstance(sweep, dict):
        raise _err(source, "[sweep]", "missing table (it needs at least kind = ...)")
    bad = sorted(set(sweep) - _SWEEP_KEYS)
    if bad:
        raise _err(source, f"[sweep] {bad[0]}", f"unknown key; allowed: {', '.join(sorted(_SWEEP_KEYS))}")
    kind = sweep.get("kind")
    if not isinstance(kind, str):
        raise _err(source, "[sweep] kind", "missing or not a string")
    try:
        fn = resolve_evaluator(kind)
    except ConfigError as exc:
        raise _err(source, "[sweep] kind", str(exc)) from None
    parameters: Mapping[str, str | None] = getattr(fn, "parameters", {})
    opts = {}
    for k in ("batch_size", "flush_every"):
        if k in sweep:
            v = sweep[k]
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise _err(source, f"[sweep] {k}", f"{v!r} must be an integer >= 1")
            opts[k] = v

    def unit_of(key: str, where: str):
        if parameters and key not in parameters:
            raise _err(source, f"{where} {key}", f"unknown parameter of kind {kind!r}; allowed: {', '.join(parameters)}")
        return parameters[key] if parameters else None  # no table: values pass as written

    fixed: dict[str, Any] = {}
    takes_config = getattr(fn, "takes_config", False)  # the evaluator's declaration (registry), not its name
    if takes_config:
        fixed["config"] = _config_text(sweep, source, base)
    elif "preset" in sweep or "config" in sweep:
        raise _err(source, "[sweep] preset", f"kind {kind!r} takes no configuration")
    for where in ("fixed", "grid"):
        if takes_config and "config" in (raw.get(where) or {}):
            raise _err(source, f"[{where}] config", "the configuration is set by [sweep] preset = or config =")
    for key, v in (raw.get("fixed") or {}).items():
        fixed[key] = _value(v, unit_of(key, "[fixed]"), source, f"[fixed] {key}")
    axes: list[Axis] = []
    for key, v in (raw.get("grid") or {}).items():
        values = _values(v, unit_of(key, "[grid]"), source, f"[grid] {key}")
        labels = [repr(x) for x in values]  # the store's coordinate labels must be unique (nan included)
        if len(set(labels)) != len(labels):
            raise _err(source, f"[grid] {key}", f"a value appears twice in {values!r}")
        axes.append(Axis(key, {key: values}, f"[grid] {key}"))
    linked = raw.get("linked") or []
    if not isinstance(linked, list):
        raise _err(source, "linked", "must be an array of tables [[linked]]")
    for n, table in enumerate(linked):
        names = [k for k in table if k != "name"]
        if len(names) < 2:
            raise _err(source, f"[[linked]] #{n + 1}", "needs at least two parameters")
        vals = {k: _values(table[k], unit_of(k, f"[[linked]] #{n + 1}"), source, f"[[linked]] {k}") for k in names}
        lengths = {k: len(v) for k, v in vals.items()}
        if len(set(lengths.values())) != 1:
            raise _err(source, f"[[linked]] #{n + 1}", f"linked parameters need equal lengths, got {lengths}")
        name = str(table.get("name", names[0]))
        rows = [repr(tuple(v[j] for v in vals.values())) for j in range(lengths[names[0]])]
        if len(set(rows)) != len(rows):
            raise _err(source, f"[[linked]] {name}", "a set of values appears twice")
        if name in vals and len({repr(x) for x in vals[name]}) != len(vals[name]):
            raise _err(source, f"[[linked]] {name}", f"a value of {name} appears twice, so it cannot label the "
                       "dimension; give the dimension another name (name = ...)")
        axes.append(Axis(name, vals, f"[[linked]] {name}"))
    rp = raw.get("random_pits")
    if rp is not None:
        if not getattr(fn, "has_pits", False):
            raise _err(source, "[random_pits]", f"kind {kind!r} has no pits")
        bad = sorted(set(rp) - _RANDOM_KEYS)
        if bad:
            raise _err(source, f"[random_pits] {bad[0]}", f"unknown key; allowed: {', '.join(sorted(_RANDOM_KEYS))}")
        for k in ("n_layouts", "seed", "n_pits"):
            if isinstance(rp.get(k), bool) or not isinstance(rp.get(k), int) or rp[k] < (0 if k == "seed" else 1):
                raise _err(source, f"[random_pits] {k}", f"{rp.get(k)!r} must be an integer")
        if rp["n_layouts"] > MAX_AXIS_VALUES:
            raise _err(source, "[random_pits] n_layouts", f"{rp['n_layouts']!r} is more than {MAX_AXIS_VALUES}")
        for k in ("pit_radius_range", "pit_depth_range"):
            val = rp.get(k)
            if not (isinstance(val, list) and len(val) == 2):
                raise _err(source, f"[random_pits] {k}", "must be [low, high] with units")
            fixed[k] = _value(val, "m", source, f"[random_pits] {k}")
        fixed["pit_layout"] = "random"
        fixed["n_pits"] = rp["n_pits"]
        for k in ("damaged_gear", "damaged_tooth"):
            if k in rp:
                fixed[k] = rp[k]
        axes.append(Axis("pit_seed", {"pit_seed": list(range(rp["seed"], rp["seed"] + rp["n_layouts"]))},
                         "[random_pits]"))
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise _err(source, "grid", f"a dimension appears twice: {names}")
    swept = [k for a in axes for k in a.values]
    twice = sorted({k for k in swept if swept.count(k) > 1} | (set(swept) & set(fixed)) |
                   ({k for a in axes for k in a.values if k != a.name} & set(names)))
    if twice:
        raise _err(source, "grid", f"{twice[0]!r} is set twice (by two axes, an axis and [fixed], or an axis "
                   "and another dimension's name)")
    if math.prod(len(a) for a in axes) > MAX_TASKS:
        raise _err(source, "grid", f"{' x '.join(str(len(a)) for a in axes)} tasks is more than {MAX_TASKS}")
    store = raw.get("store") or {}
    if not isinstance(store, dict):
        raise _err(source, "[store]", "must be a table")
    bad = sorted(set(store) - _STORE_KEYS)
    if bad:
        raise _err(source, f"[store] {bad[0]}", f"unknown key; allowed: {', '.join(sorted(_STORE_KEYS))}")
    if store.get("format", "netcdf") not in STORE_FORMATS:
        raise _err(source, "[store] format", f"{store['format']!r} must be one of {', '.join(STORE_FORMATS)}")
    opts["store_format"] = store.get("format", "netcdf")
    if not isinstance(store.get("records", False), bool):
        raise _err(source, "[store] records", f"{store['records']!r} must be true or false")
    opts["records"] = store.get("records", False)
    if "max_size" in store:
        try:
            opts["max_store_bytes"] = parse_size(store["max_size"])
        except ConfigError as exc:
            raise _err(source, "[store] max_size", str(exc)) from None
    units = dict(getattr(fn, "response_units", {}))
    spec = SweepSpec(kind=kind, fixed=fixed, axes=tuple(axes), source=source, units=units, **opts)
    _check_values(spec)
    origins = {k: "[fixed]" for k in raw.get("fixed") or {}}
    origins.update({k: "[random_pits]" for k in fixed if rp is not None and k not in origins and k != "config"})
    inert = spec.plan.inert
    if inert:
        also = "".join(f"; so does {_where(spec, name)}{_because(why, origins)}" for name, why in inert[1:])
        name, why = inert[0]
        raise _err(source, _where(spec, name), f"changes no input of the tasks{_because(why, origins)}{also}; "
                   "remove the axis or the key that overrides it")
    return spec


def _check_values(spec: SweepSpec) -> None:
    """Normalise one task per value of every axis (the others at their first value), so that a
    value the evaluator refuses is a ConfigError when the spec is read, before a store exists."""
    normalise = getattr(resolve_evaluator(spec.kind), "normalise", None)
    if normalise is None or not spec.axes:
        return
    first = {name: vals[0] for a in spec.axes for name, vals in a.values.items()}
    try:
        normalise({**spec.fixed, **first})
    except ConfigError as exc:  # a [fixed] value or the first of each axis: the message names the key
        raise ConfigError(f"{spec.source}: {exc}") from None
    for axis in spec.axes:
        for j in range(1, len(axis)):
            params = {**spec.fixed, **first, **{name: vals[j] for name, vals in axis.values.items()}}
            try:
                normalise(params)
            except ConfigError as exc:
                raise _err(spec.source, f"[grid] {axis.name}", str(exc)) from None


def _config_text(sweep: Mapping[str, Any], source: str, base: Path | None) -> str:
    from geardyn.presets import load_config, load_preset

    if ("preset" in sweep) == ("config" in sweep):
        raise _err(source, "[sweep] preset", "needs exactly one of preset = NAME or config = FILE")
    try:
        if "preset" in sweep:
            return load_preset(str(sweep["preset"])).text
        path = Path(str(sweep["config"]))
        return load_config(path if path.is_absolute() or base is None else base / path).text
    except GeardynError as exc:
        raise _err(source, "[sweep] preset" if "preset" in sweep else "[sweep] config", str(exc)) from None


def load_spec(path) -> SweepSpec:
    """Read a spec file (TOML).

    Parameters
    ----------
    path
        The file.

    Raises
    ------
    ConfigError
        A missing or unreadable file, bad TOML or a bad spec (the message names the key).
    """
    from geardyn.io import load_toml, read_text

    p = Path(path)
    # the readers of every input file: encodings, special files, nesting, huge integers -> one line
    raw = load_toml(read_text(p, what="sweep spec"), source=str(p))
    return parse_spec(raw, source=str(p), base=p.parent)
