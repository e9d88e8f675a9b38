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
``crack``
    A root crack (:class:`~geardyn.stiffness.faults.crack.RootCrack`): ``depth``, ``angle``
    (45°), ``height`` (0, the root), ``depth_end``, ``extent``.
``spall``
    A rectangular or elliptical spall (:class:`~geardyn.stiffness.faults.spall.Spall`): one
    position as for a pit, ``z``, ``length``, ``width``, ``depth``, ``shape``.
``chip``, ``missing``
    A chipped or broken tooth, or a missing one (:class:`~geardyn.stiffness.faults.chip.Chip`):
    one position (the break height), ``width``, ``shape``; ``missing`` takes only the tooth.
``wear``
    A worn layer (:class:`~geardyn.stiffness.faults.wear.Wear`): ``depth``, ``profile``, on
    ``tooth`` or on all teeth (``teeth = "all"``).

Every kind has ``gear`` (default pinion) and ``tooth`` (default 0); docs/config.md lists the
keys with units and ranges, docs/faults.md the models. The same tables are written as one
``--fault "KIND:key=value,..."`` string on the command line (:func:`fault_spec_source`).

A pit table has the keys ``tooth`` (int, default 0), ``gear`` (``pinion``/``gear``, default
``pinion``), exactly one position of the centre along the profile — ``height`` (from the
root along the centreline), ``centre_radius`` (from the gear axis), ``roll`` (involute roll
angle) or ``phase`` (0..1 of the tooth's meshing window) —, ``z`` (across the face, default
mid-face), ``radius`` and ``depth``; lengths need units (``"4 mm"``). Instead of ``z`` a
``[[pits]]`` table may give ``row = N``: N equal pits spread across the face.

Every source of faults is kept as a :class:`FaultSource` (its kind, where it came from, its
parameters in SI with units in their keys, and the faults it made), and a :class:`FaultSet`
is the validated union of sources that results store, so a file says how each fault was made.
A new kind is one :func:`register_fault_kind` call with its schema and builder (and its class
in :data:`FAULT_CLASSES`, to be read back from result files); nothing else changes.
"""

from __future__ import annotations

import math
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
    "fault_spec_source",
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
    where = f"--pit {spec!r}"
    values = _spec_table(spec, PIT_SCHEMA, where=where)
    if "row" in values:
        raise ConfigError(f"{where}: row= is only allowed in a [[pits]] table")
    return fault_source("pit", values, pair, where=where)


def _spec_table(body: str, schema: Mapping[str, Key], *, where: str) -> dict[str, Any]:
    """The table of a ``key=value,...`` string: values as written, integer keys of ``schema``
    as integers (the one grammar of ``--pit`` and ``--fault``)."""
    table: dict[str, Any] = {}
    for part in body.split(","):
        part = part.strip()
        if not part:
            continue
        key, sep, value = part.partition("=")
        key = key.strip()
        if not sep or not key or "=" in value:
            raise ConfigError(f"{where}: {part!r} is not key=value (keys are separated by commas)")
        if key in table:
            raise ConfigError(f"{where}: {key} given twice")
        value = value.strip()
        spec = schema.get(key)
        if spec is not None and spec.kind == "int" and value.lstrip("+-").isdigit():
            table[key] = int(value)
        else:
            table[key] = value
    return table


def fault_spec_source(spec: str, pair: GearPair) -> FaultSource:
    """The source of one ``KIND:key=value,...`` string (``--fault``), with the keys of a
    ``[[faults]]`` table of that kind.

    Parameters
    ----------
    spec
        E.g. ``"crack:tooth=0,depth=1mm,angle=45deg"`` or ``"missing:tooth=3"``.
    pair
        The gear pair.

    Returns
    -------
    FaultSource

    Raises
    ------
    ConfigError
        No ``KIND`` before the first ``:``, an unknown kind, a part that is not ``key=value``, a repeated key, bad
        keys or values of that kind (array-valued keys such as a pit ``row`` are refused).
    PitGeometryError
        A fault that does not fit.
    """
    where = f"--fault {spec!r}"
    kind, _, body = spec.partition(":")  # a kind alone ("missing") takes its defaults
    kind = kind.strip()
    if not kind or "=" in kind:
        raise ConfigError(f"{where}: must start with KIND: (one of {', '.join(sorted(FAULT_KINDS))})")
    if kind not in FAULT_KINDS:
        raise ConfigError(f"{where}: unknown fault kind {kind!r}; known: {', '.join(sorted(FAULT_KINDS))}")
    values = _spec_table(body, FAULT_KINDS[kind].schema, where=where)
    if kind == "pit" and "row" in values:
        raise ConfigError(f"{where}: row= is only allowed in a [[pits]] table")
    return fault_source(kind, values, pair, where=where)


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
# where a fault sits: its tooth and gear and one of the _POSITIONS (every located kind's keys)
_LOCATED: dict[str, Key] = {
    "tooth": Key(kind="int"),
    "gear": _SIDE,
    "height": Key(unit="m"),
    "centre_radius": Key(unit="m"),
    "roll": Key(unit=""),
    "phase": Key(unit=""),
}
PIT_SCHEMA: dict[str, Key] = {
    **_LOCATED,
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


def _plausible_size(where: str, name: str, value: float, *, zero_ok: bool) -> None:
    """A fault length at the boundary: 0 (when allowed) or inside the plausible range."""
    if zero_ok and value == 0.0:
        return
    check_plausible("fault_size", value, name=f"{where}: {name}", error=PitGeometryError)


def _profile_height(values: dict, pair: GearPair, gear: str, where: str, *, required: bool) -> float | None:
    """The height (m) of a flank position given by exactly one of height, centre_radius, roll
    or phase (the pit's placement keys)."""
    from geardyn.stiffness.faults.pits import _height_of_roll, height_of_mesh_phase

    given = [k for k in _POSITIONS if k in values]
    if len(given) > 1 or (required and not given):
        raise ConfigError(f"{where}: give exactly one of {', '.join(_POSITIONS)} (got {len(given)})")
    if not given:
        return None
    key = given[0]
    value = values[key]
    g = pair.side(gear)
    if key == "height":
        return value
    if key == "centre_radius":
        if not g.form_radius <= value <= g.tip_radius:
            raise PitGeometryError(f"{where}: centre_radius={value * 1e3:.6g} mm must lie on the flank, between "
                                   f"{g.form_radius * 1e3:.6g} and {g.tip_radius * 1e3:.6g} mm")
        return float(_height_of_roll(g, float(g.roll_of_radius(value))))
    if key == "roll":
        if not 0.0 <= value <= g.tip_roll_angle:
            raise PitGeometryError(f"{where}: roll={value:.6g} rad must lie in [0, {g.tip_roll_angle:.6g}] (tip)")
        return float(_height_of_roll(g, value))
    if not 0.0 <= value <= 1.0:
        raise PitGeometryError(f"{where}: phase={value:.6g} must lie in [0, 1]")
    return float(height_of_mesh_phase(pair, value, gear=gear))


def _recorded(values: dict, units: Mapping[str, str]) -> dict:
    """Parameters as recorded: SI values, unit in the key (``depth_m``, ``angle_rad``)."""
    params = {"gear": values.get("gear", "pinion"), "tooth": values.get("tooth", 0)}
    params.update({f"{k}_{units[k]}" if k in units else k: v for k, v in values.items() if k not in ("gear", "tooth")})
    return params


CRACK_SCHEMA: dict[str, Key] = {
    "tooth": Key(kind="int"),
    "gear": _SIDE,
    "depth": Key(unit="m"),
    "angle": Key(unit="rad"),
    "height": Key(unit="m"),
    "depth_end": Key(unit="m"),
    "extent": Key(unit="m"),
}
_CRACK_UNITS = {"depth": "m", "angle": "rad", "height": "m", "depth_end": "m", "extent": "m"}
CRACK_DEFAULT_ANGLE = math.pi / 4  # 45 deg, the angle most studies take (Wu et al. 2008)


def _build_crack(values: dict, pair: GearPair, where: str) -> tuple[dict, tuple]:
    from geardyn.stiffness.faults.crack import RootCrack

    gear, tooth = values.get("gear", "pinion"), values.get("tooth", 0)
    for key, zero_ok in (("depth", True), ("depth_end", True), ("extent", False)):
        if key in values:
            _plausible_size(where, key, values[key], zero_ok=zero_ok)
    angle = values.get("angle", CRACK_DEFAULT_ANGLE)
    crack = RootCrack(gear, tooth, values["depth"], angle, values.get("height", 0.0), values.get("depth_end"),
                      values.get("extent"))
    crack.validate(pair.side(gear))
    params = _recorded({**values, "angle": angle, "height": crack.height}, _CRACK_UNITS)
    return params, (crack,)


SPALL_SCHEMA: dict[str, Key] = {
    **_LOCATED,
    "z": Key(unit="m"),
    "length": Key(unit="m"),
    "width": Key(unit="m"),
    "depth": Key(unit="m"),
    "shape": Key(kind="str", choices=("rectangle", "ellipse")),
}
_SPALL_UNITS = {"height": "m", "centre_radius": "m", "roll": "rad", "z": "m", "length": "m", "width": "m", "depth": "m"}


def _build_spall(values: dict, pair: GearPair, where: str) -> tuple[dict, tuple]:
    from geardyn.stiffness.faults.spall import Spall

    gear, tooth = values.get("gear", "pinion"), values.get("tooth", 0)
    height = _profile_height(values, pair, gear, where, required=True)
    _plausible_size(where, "length", values["length"], zero_ok=False)
    _plausible_size(where, "width", values["width"], zero_ok=False)
    _plausible_size(where, "depth", values["depth"], zero_ok=True)
    z = values.get("z", pair.side(gear).face_width / 2)
    spall = Spall(gear, tooth, height, z, values["length"], values["width"], values["depth"],
                  values.get("shape", "rectangle"))
    spall.validate(pair.side(gear))
    return _recorded({**values, "shape": spall.shape}, _SPALL_UNITS), (spall,)


CHIP_SCHEMA: dict[str, Key] = {
    **_LOCATED,
    "width": Key(unit="m"),
    "shape": Key(kind="str", choices=("flat", "corner")),
}
_CHIP_UNITS = {"height": "m", "centre_radius": "m", "roll": "rad", "width": "m"}


def _build_chip(values: dict, pair: GearPair, where: str) -> tuple[dict, tuple]:
    from geardyn.stiffness.faults.chip import Chip

    gear, tooth = values.get("gear", "pinion"), values.get("tooth", 0)
    height = _profile_height(values, pair, gear, where, required=True)
    if "width" in values:
        _plausible_size(where, "width", values["width"], zero_ok=True)
    chip = Chip(gear, tooth, height, values.get("width"), values.get("shape", "flat"))
    chip.validate(pair.side(gear))
    return _recorded({**values, "shape": chip.shape}, _CHIP_UNITS), (chip,)


MISSING_SCHEMA: dict[str, Key] = {"tooth": Key(kind="int"), "gear": _SIDE}


def _build_missing(values: dict, pair: GearPair, where: str) -> tuple[dict, tuple]:
    from geardyn.stiffness.faults.chip import Chip

    chip = Chip.missing(values.get("gear", "pinion"), values.get("tooth", 0))
    chip.validate(pair.side(chip.gear))
    return _recorded(values, {}), (chip,)


WEAR_SCHEMA: dict[str, Key] = {
    "tooth": Key(kind="int"),
    "teeth": Key(kind="str", choices=("all",)),
    "gear": _SIDE,
    "depth": Key(unit="m"),
    "profile": Key(kind="str", choices=("archard", "linear")),
}


def _build_wear(values: dict, pair: GearPair, where: str) -> tuple[dict, tuple]:
    from geardyn.stiffness.faults.wear import wear_on_teeth

    if "tooth" in values and "teeth" in values:
        raise ConfigError(f"{where}: give either tooth or teeth = \"all\", not both")
    gear = values.get("gear", "pinion")
    depth = values["depth"]
    if depth > 0:
        check_plausible("wear_depth", depth, name=f"{where}: depth", error=PitGeometryError)
    teeth = "all" if "teeth" in values else (values.get("tooth", 0),)
    profile = values.get("profile", "archard")
    faults = wear_on_teeth(pair, teeth, depth=depth, gear=gear, profile=profile)
    for f in faults:
        f.validate(pair.side(gear))
    params = {"gear": gear, "teeth": "all" if teeth == "all" else list(teeth), "depth_m": depth, "profile": profile}
    return params, faults


register_fault_kind(FaultKind("pit", PIT_SCHEMA, _build_pits, required=("radius", "depth")))
register_fault_kind(FaultKind("severity", SEVERITY_SCHEMA, _build_severity, required=("severity",)))
register_fault_kind(FaultKind("crack", CRACK_SCHEMA, _build_crack, required=("depth",)))
register_fault_kind(FaultKind("spall", SPALL_SCHEMA, _build_spall, required=("length", "width", "depth")))
register_fault_kind(FaultKind("chip", CHIP_SCHEMA, _build_chip))
register_fault_kind(FaultKind("missing", MISSING_SCHEMA, _build_missing))
register_fault_kind(FaultKind("wear", WEAR_SCHEMA, _build_wear, required=("depth",)))


def _register_classes() -> None:
    from geardyn.stiffness.faults.chip import Chip
    from geardyn.stiffness.faults.crack import RootCrack
    from geardyn.stiffness.faults.pits import Pit
    from geardyn.stiffness.faults.spall import Spall
    from geardyn.stiffness.faults.wear import Wear

    FAULT_CLASSES.setdefault("pit", Pit)
    FAULT_CLASSES.setdefault("crack", RootCrack)
    FAULT_CLASSES.setdefault("spall", Spall)
    FAULT_CLASSES.setdefault("chip", Chip)
    FAULT_CLASSES.setdefault("wear", Wear)


_register_classes()
