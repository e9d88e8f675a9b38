"""Fault kinds: how a TOML table (or a command-line option) becomes tooth faults.

A configuration file describes faults as tables. ``[[pits]]`` entries are pits; a generic
``[[faults]]`` entry names its kind with ``kind = "..."``. Each kind is registered once here
(:data:`FAULT_KINDS`): its table schema (keys, SI units) and a builder that turns the parsed
table into faults. Built in:

``pit``
    One pit, or a row of equal pits across the face (keys below).
``severity``
    The deterministic layout of a pitting severity
    (:func:`~geardyn.stiffness.faults.severity.severity_layout`): ``severity`` (0..1 or
    ``"25%"``), ``gear`` (default pinion), ``tooth`` (default 0), ``n_rows`` (3), ``fill``
    (0.9), ``depth_ratio`` (0.5).

A pit table has the keys ``tooth`` (int, default 0), ``gear`` (``pinion``/``gear``, default
``pinion``), exactly one position of the centre along the profile — ``height`` (from the
root along the centreline), ``centre_radius`` (from the gear axis), ``roll`` (involute roll
angle) or ``phase`` (0..1 of the tooth's meshing window) —, ``z`` (across the face, default
mid-face), ``radius`` and ``depth``; lengths need units (``"4 mm"``). Instead of ``z`` a
``[[pits]]`` table may give ``row = N``: N equal pits spread across the face.

Every source of faults is kept as a :class:`FaultSource` (its kind, where it came from, its
parameters in SI with units in their keys, and the faults it made), and a :class:`FaultSet`
is the validated union of sources that results store, so a file says how each fault was made.
A new kind (spalls, cracks) is one :func:`register_fault_kind` call with its schema and
builder; nothing else changes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

from geardyn.errors import ConfigError, FrozenError, GeardynError, ParameterError, PitGeometryError
from geardyn.geometry import GearPair
from geardyn.schema import Key, parse_table
from geardyn.units import PLAUSIBLE_RANGES, check_plausible

__all__ = [
    "FAULT_CLASSES",
    "FAULT_KINDS",
    "FaultKind",
    "FaultSet",
    "FaultSource",
    "fault_from_dict",
    "fault_source",
    "fault_sources_from_document",
    "fault_sources_from_file",
    "parse_pit_spec",
    "pit_spec_source",
    "register_fault_kind",
    "severity_source",
]


@dataclass(frozen=True)
class FaultSource:
    """One source of faults: a ``[[pits]]`` table, a ``--pit`` option, a severity layout, ...

    Parameters
    ----------
    kind
        The registered kind (``"pit"``, ``"severity"``).
    where
        Where it was given, e.g. ``"pitted.toml [[pits]] #2"`` or ``"--severity '25%'"``.
    params
        Its parameters in SI, units in the keys (``height_m``, ``radius_m``; layout options
        filled in with their defaults), JSON-ready.
    faults
        The faults it made, in order.
    """

    kind: str
    where: str
    params: Mapping[str, Any]
    faults: tuple

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``kind``, ``where``, ``params`` and ``faults`` (each fault's ``to_dict``)."""
        return {"kind": self.kind, "where": self.where, "params": dict(self.params),
                "faults": [f.to_dict() for f in self.faults]}


class FaultSet(tuple):
    """The validated faults of all sources, in order, remembering how each was made.

    A tuple of faults (so it compares equal to a plain tuple of the same faults and goes
    wherever a fault sequence goes), with :attr:`sources` for provenance. Build one with
    :meth:`combine`.

    Parameters
    ----------
    faults
        The faults (not validated here; :meth:`combine` validates them).
    sources
        Where each group of faults came from.

    Raises
    ------
    FrozenError
        On any attribute assignment: a FaultSet is immutable (an ``AttributeError``).
    """

    def __new__(cls, faults: Iterable = (), sources: Sequence[FaultSource] = ()):
        out = super().__new__(cls, tuple(faults))
        out.__dict__["_sources"] = tuple(sources)
        return out

    def __setattr__(self, name, value):  # frozen, like the dataclasses around it
        raise FrozenError(f"FaultSet is immutable: cannot set {name!r}")

    def __reduce__(self):  # pickled for Dask workers: faults and sources
        return (type(self), (tuple(self), self._sources))

    @property
    def sources(self) -> tuple[FaultSource, ...]:
        """Where each group of faults came from (see :class:`FaultSource`)."""
        return self._sources

    @classmethod
    def combine(cls, sources: Iterable[FaultSource], pair: GearPair) -> "FaultSet":
        """All faults of ``sources``, validated together on ``pair`` (no overlapping pits).

        Parameters
        ----------
        sources
            The sources, in order; their faults are concatenated.
        pair
            The gear pair the faults sit on.

        Returns
        -------
        FaultSet

        Raises
        ------
        PitGeometryError
            A fault that does not fit, or pits of different sources that overlap.
        """
        sources = tuple(sources)
        faults = [f for s in sources for f in s.faults]
        groups: dict[tuple, list] = {}
        for f in faults:
            f.validate(pair.side(f.gear))
            groups.setdefault((f.gear, int(f.tooth), type(f)), []).append(f)
        for (side, _, kind), group in groups.items():  # e.g. no overlapping pits, across sources
            hook = getattr(kind, "validate_together", None)
            if hook is not None:
                hook(group, pair.side(side))
        return cls(faults, sources)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``faults`` (every fault with its parameters, units in the keys) and
        ``sources`` (how they were made, :meth:`FaultSource.to_dict`)."""
        return {"faults": [f.to_dict() for f in self], "sources": [s.to_dict() for s in self._sources]}

    def fingerprint_data(self):
        """The faults themselves (how they were made does not change what is computed)."""
        return list(self)


@dataclass(frozen=True)
class FaultKind:
    """A registered fault kind.

    Parameters
    ----------
    name
        The ``kind`` value in a ``[[faults]]`` table.
    schema
        Its table keys (:class:`geardyn.schema.Key`).
    build
        ``build(values, pair, where) -> (params, faults)``: from the parsed SI values to the
        recorded parameters (units in the keys, defaults filled in) and the faults.
    required
        Keys that must be present.
    """

    name: str
    schema: Mapping[str, Key]
    build: Callable[[dict, GearPair, str], tuple[dict, tuple]] = field(repr=False)
    required: tuple[str, ...] = ()


FAULT_KINDS: dict[str, FaultKind] = {}
# fault classes by the "kind" of their to_dict(), for reading faults back from files
FAULT_CLASSES: dict[str, type] = {}


def register_fault_kind(kind: FaultKind) -> None:
    """Add a fault kind to :data:`FAULT_KINDS`.

    Parameters
    ----------
    kind
        The kind; its name must be new.

    Raises
    ------
    ParameterError
        A name already registered (two modules would fight over it).
    """
    if kind.name in FAULT_KINDS:
        raise ParameterError(f"fault kind {kind.name!r} is already registered")
    FAULT_KINDS[kind.name] = kind


def fault_source(kind: str, table: Mapping[str, Any], pair: GearPair, *, where: str) -> FaultSource:
    """Parse one table of fault kind ``kind`` into a :class:`FaultSource`.

    Parameters
    ----------
    kind
        A name in :data:`FAULT_KINDS`.
    table
        The table (values with units, as written).
    pair
        The gear pair.
    where
        Where the table was given, prefixed to every error message.

    Returns
    -------
    FaultSource

    Raises
    ------
    ConfigError
        An unknown kind, unknown or missing keys, unreadable values.
    PitGeometryError
        A fault that does not fit.
    """
    if kind not in FAULT_KINDS:
        raise ConfigError(f"{where}: unknown fault kind {kind!r}; known: {', '.join(sorted(FAULT_KINDS))}")
    k = FAULT_KINDS[kind]
    values = parse_table(table, k.schema, where=where, required=k.required)
    try:
        params, faults = k.build(values, pair, where)
    except PitGeometryError as exc:
        raise PitGeometryError(f"{where}: {exc}") from None
    return FaultSource(kind, where, params, tuple(faults))


def fault_sources_from_document(raw: Mapping[str, Any], pair: GearPair, *, source: str) -> tuple[FaultSource, ...]:
    """The fault sources of a parsed TOML document: its ``[[pits]]``, then its ``[[faults]]``.

    Parameters
    ----------
    raw
        The whole document.
    pair
        The gear pair.
    source
        The file or preset name, for messages.

    Returns
    -------
    tuple of FaultSource

    Raises
    ------
    ConfigError
        ``pits``/``faults`` that are not arrays of tables, a ``[[faults]]`` entry without a
        known ``kind``, bad keys or values.
    PitGeometryError
        A fault that does not fit.
    """
    out: list[FaultSource] = []
    for name in ("pits", "faults"):
        tables = raw.get(name)
        if tables is None:
            continue
        if not isinstance(tables, list):
            raise ConfigError(f"{source}: '{name}' must be an array of tables ([[{name}]])")
        for i, table in enumerate(tables):
            where = f"{source} [[{name}]] #{i + 1}"
            if not isinstance(table, Mapping):
                raise ConfigError(f"{where}: must be a table of keys, got {table!r}")
            if name == "pits":
                out.append(fault_source("pit", table, pair, where=where))
            else:
                body = dict(table)
                kind = body.pop("kind", None)
                if not isinstance(kind, str):
                    raise ConfigError(f"{where}: needs kind = one of {', '.join(map(repr, sorted(FAULT_KINDS)))}")
                out.append(fault_source(kind, body, pair, where=where))
    return tuple(out)


def fault_sources_from_file(path: str | Path, pair: GearPair) -> tuple[FaultSource, ...]:
    """The fault sources of a TOML file holding only ``[[pits]]``/``[[faults]]`` tables.

    Parameters
    ----------
    path
        The file (``geardyn ... --pits FILE``).
    pair
        The gear pair.

    Returns
    -------
    tuple of FaultSource
        At least one.

    Raises
    ------
    ConfigError
        A missing or invalid file, or one without fault tables.
    PitGeometryError
        A fault that does not fit.
    """
    from geardyn.io import load_toml, read_text

    p = Path(path)
    raw = load_toml(read_text(p, what="--pits file"), source=f"--pits {str(p)!r}")
    out = fault_sources_from_document(raw, pair, source=p.name)
    if not out:
        raise ConfigError(f"--pits {str(p)!r}: no [[pits]] tables")
    return out


def pit_spec_source(spec: str, pair: GearPair) -> FaultSource:
    """The source of one ``key=value,...`` pit string (``--pit``), with the keys of a pit table.

    Parameters
    ----------
    spec
        E.g. ``"tooth=0,height=4mm,z=8mm,radius=1mm,depth=0.5mm,gear=pinion"``.
    pair
        The gear pair.

    Returns
    -------
    FaultSource
        One pit (``row=`` is not allowed in a string).

    Raises
    ------
    ConfigError
        A part that is not ``key=value``, a repeated key, ``row=``, or a bad pit table.
    PitGeometryError
        A pit that does not fit.
    """
    table: dict[str, str] = {}
    for part in spec.split(","):
        part = part.strip()
        if not part:
            continue
        key, sep, value = part.partition("=")
        key = key.strip()
        if not sep or not key or "=" in value:
            raise ConfigError(f"--pit {spec!r}: {part!r} is not key=value (keys are separated by commas)")
        if key in table:
            raise ConfigError(f"--pit {spec!r}: {key} given twice")
        table[key] = value.strip()
    if "row" in table:
        raise ConfigError(f"--pit {spec!r}: row= is only allowed in a [[pits]] table")
    values: dict[str, Any] = dict(table)
    if "tooth" in values and values["tooth"].lstrip("+-").isdigit():  # the one integer key of a string
        values["tooth"] = int(values["tooth"])
    return fault_source("pit", values, pair, where=f"--pit {spec!r}")


def parse_pit_spec(spec: str, pair: GearPair):
    """The :class:`~geardyn.stiffness.faults.pits.Pit` of a ``--pit`` string.

    Parameters
    ----------
    spec
        See :func:`pit_spec_source`.
    pair
        The gear pair.

    Returns
    -------
    Pit

    Raises
    ------
    ConfigError, PitGeometryError
        As :func:`pit_spec_source`.
    """
    return pit_spec_source(spec, pair).faults[0]


def severity_source(pair: GearPair, severity, *, gear: str | None = None, tooth: int | None = None,
                    where: str | None = None, **layout) -> FaultSource:
    """The deterministic pit layout of a severity as a :class:`FaultSource` (``--severity``).

    Parameters
    ----------
    pair
        The gear pair.
    severity
        Pitted fraction of the active flank, 0..1 or a string such as ``"25%"``.
    gear, tooth
        The damaged tooth (default pinion tooth 0).
    where
        Label for messages and provenance (default ``"severity <value>"``).
    **layout
        ``n_rows``, ``fill``, ``depth_ratio`` of
        :func:`~geardyn.stiffness.faults.severity.severity_layout`.

    Returns
    -------
    FaultSource

    Raises
    ------
    ConfigError
        Unreadable values.
    PitGeometryError
        A severity out of range or beyond the layout's reach.
    """
    table: dict[str, Any] = {"severity": severity, **layout}
    if gear is not None:
        table["gear"] = gear
    if tooth is not None:
        table["tooth"] = tooth
    label = where if where is not None else f"severity {severity!r}"
    try:
        return fault_source("severity", table, pair, where=label)
    except GeardynError as exc:
        msg = str(exc)
        raise type(exc)(msg if msg.startswith(label) else f"{label}: {msg}") from None


def fault_from_dict(data: Mapping[str, Any]):
    """A fault from its ``to_dict()`` form (as stored in result files).

    Parameters
    ----------
    data
        A mapping with ``kind`` naming a class of :data:`FAULT_CLASSES`.

    Returns
    -------
    ToothFault

    Raises
    ------
    ConfigError
        An unknown kind.
    """
    kind = data.get("kind")
    if kind not in FAULT_CLASSES:
        raise ConfigError(f"fault {dict(data)!r}: unknown kind {kind!r}; known: {', '.join(sorted(FAULT_CLASSES))}")
    return FAULT_CLASSES[kind].from_dict(data)


# --- built-in kinds --------------------------------------------------------------------------
_SIDE = Key(kind="str", choices=("pinion", "gear"))
_POSITIONS = ("height", "centre_radius", "roll", "phase")
PIT_SCHEMA: dict[str, Key] = {
    "tooth": Key(kind="int"),
    "gear": _SIDE,
    "height": Key(unit="m"),
    "centre_radius": Key(unit="m"),
    "roll": Key(unit=""),
    "phase": Key(unit=""),
    "z": Key(unit="m"),
    "radius": Key(unit="m"),
    "depth": Key(unit="m"),
    "row": Key(kind="int"),
}
_PIT_UNITS = {"height": "m", "centre_radius": "m", "roll": "rad", "z": "m", "radius": "m", "depth": "m"}


def _build_pits(values: dict, pair: GearPair, where: str) -> tuple[dict, tuple]:
    from geardyn.stiffness.faults.pits import Pit, pit_row

    given = [k for k in _POSITIONS if k in values]
    if len(given) != 1:
        raise ConfigError(f"{where}: give exactly one of {', '.join(_POSITIONS)} for the pit centre (got {len(given)})")
    gear = values.get("gear", "pinion")
    tooth = values.get("tooth", 0)
    radius, depth = values["radius"], values["depth"]
    # plausible sizes at the boundary (the Pit dataclass itself allows limit studies)
    check_plausible("pit_size", radius, name=f"{where}: radius", error=PitGeometryError)
    if depth > 0:  # any shallow depth down to 0 is a valid pit
        check_plausible("pit_size", max(depth, PLAUSIBLE_RANGES["pit_size"][0]), name=f"{where}: depth",
                        error=PitGeometryError)
    position = given[0]
    value = values[position]
    params = {"gear": gear, "tooth": tooth}
    params.update({f"{k}_{_PIT_UNITS[k]}" if k in _PIT_UNITS else k: v for k, v in values.items()
                   if k not in ("gear", "tooth")})
    kwargs = dict(gear=gear, tooth=tooth, radius=radius, depth=depth)
    makers = {"centre_radius": Pit.at_radius, "roll": Pit.at_roll, "phase": Pit.at_phase}
    if "row" in values:
        if "z" in values:
            raise ConfigError(f"{where}: give either z or row, not both")
        n = values["row"]
        if n < 1:
            raise ConfigError(f"{where}: row={n} must be >= 1 (the number of pits across the face)")
        height = value if position == "height" else makers[position](pair, value, **kwargs).height
        return params, pit_row(pair, height=height, n_pits=n, **kwargs)
    z = values.get("z")
    if position == "height":
        side = pair.side(gear)
        pit = Pit(gear, tooth, value, side.face_width / 2 if z is None else z, radius, depth)
    else:
        pit = makers[position](pair, value, z=z, **kwargs)
    pit.validate(pair.side(pit.gear))
    return params, (pit,)


SEVERITY_SCHEMA: dict[str, Key] = {
    "severity": Key(kind="number-or-str"),
    "gear": _SIDE,
    "tooth": Key(kind="int"),
    "n_rows": Key(kind="int"),
    "fill": Key(unit=""),
    "depth_ratio": Key(unit=""),
}


def _build_severity(values: dict, pair: GearPair, where: str) -> tuple[dict, tuple]:
    from geardyn.stiffness.faults.severity import parse_severity, severity_layout

    s = parse_severity(values["severity"])
    params = {"severity": s, "gear": values.get("gear", "pinion"), "tooth": values.get("tooth", 0),
              "n_rows": values.get("n_rows", 3), "fill": values.get("fill", 0.9),
              "depth_ratio": values.get("depth_ratio", 0.5)}
    pits = severity_layout(pair, s, **{k: v for k, v in params.items() if k != "severity"})
    return params, pits


register_fault_kind(FaultKind("pit", PIT_SCHEMA, _build_pits, required=("radius", "depth")))
register_fault_kind(FaultKind("severity", SEVERITY_SCHEMA, _build_severity, required=("severity",)))


def _register_classes() -> None:
    from geardyn.stiffness.faults.pits import Pit

    FAULT_CLASSES.setdefault("pit", Pit)


_register_classes()
