"""The one parser from TOML tables (values with units) to SI keyword arguments.

Every table of a configuration file — ``[pinion]``/``[gear]``, ``[pair]``, ``[stiffness]``,
``[dynamics]``, each ``[[pits]]``/``[[faults]]`` entry — is described by a schema: a mapping
from key to :class:`Key` (its kind and, for quantities, the SI unit pint converts to).
:func:`parse_table` checks the keys, converts every value and names the table and key in
each error, in one wording for all tables.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from geardyn.errors import ConfigError

__all__ = ["Key", "parse_table", "schema_units"]


@dataclass(frozen=True)
class Key:
    """One key of a table schema.

    Parameters
    ----------
    kind
        ``"quantity"`` (a number or unit string, converted by :func:`geardyn.units.to_si`),
        ``"int"``, ``"bool"``, ``"str"``, ``"number-or-str"`` (kept as written, parsed by
        its consumer, e.g. a severity ``"25%"``) or ``"tables"`` (an array of tables
        ``[[name.key]]``, kept as a list of mappings for its consumer to parse).
    unit
        For quantities: the SI unit in pint syntax (``"m"``, ``"rad"``, ``"N*s/m"``) or ``""``
        for a plain number.
    choices
        For strings: the allowed values (empty: any).
    """

    kind: str = "quantity"
    unit: str = ""
    choices: tuple[str, ...] = ()


def schema_units(schema: Mapping[str, Key]) -> dict[str, str | None]:
    """Key -> SI unit (``None`` for non-quantities), for documentation and file attributes.

    Parameters
    ----------
    schema
        A table schema.

    Returns
    -------
    dict
        The unit of each quantity key (``""``: dimensionless), ``None`` for the others.
    """
    return {k: (v.unit if v.kind == "quantity" else None) for k, v in schema.items()}


def _integer(value, name: str) -> int:
    if isinstance(value, bool):
        raise ConfigError(f"{name}={value!r} is not an integer")
    if isinstance(value, int):
        return value
    raise ConfigError(f"{name}={value!r} is not an integer")


def _convert(key: str, spec: Key, value, where: str):
    from geardyn.units import to_si

    name = f"{where}: {key}" if where else key
    if spec.kind == "quantity":
        return to_si(value, spec.unit, name=name)
    if spec.kind == "int":
        return _integer(value, name)
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(f"{name}={value!r} must be true or false")
        return value
    if spec.kind == "number-or-str":
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise ConfigError(f"{name}={value!r} must be a number or a string")
        return value
    if spec.kind == "tables":
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise ConfigError(f"{name} must be an array of tables ([[...{key}]])")
        return list(value)
    if spec.kind == "str":
        if not isinstance(value, str):
            raise ConfigError(f"{name}={value!r} must be a string")
        text = value.strip()
        if spec.choices and text not in spec.choices:
            raise ConfigError(f"{name}={value!r} must be one of {', '.join(map(repr, spec.choices))}")
        return text
    raise ValueError(f"unknown schema kind {spec.kind!r}")  # a programming error, not bad input


def parse_table(
    table: Mapping[str, Any],
    schema: Mapping[str, Key],
    *,
    where: str,
    required: tuple[str, ...] = (),
    shorthands: Mapping[str, tuple[str, ...]] | None = None,
) -> dict[str, Any]:
    """Convert a TOML table to SI keyword arguments by ``schema``.

    Parameters
    ----------
    table
        The parsed table (values as written: numbers, unit strings, booleans, ...).
    schema
        Key -> :class:`Key`.
    where
        The table's name in messages, e.g. ``"[pinion]"`` or ``"pits.toml [[pits]] #2"``.
    required
        Keys that must be present (after shorthand expansion).
    shorthands
        Keys that set several schema keys to one value, e.g. ``bearing_stiffness`` ->
        (``pinion_bearing_stiffness``, ``gear_bearing_stiffness``).

    Returns
    -------
    dict
        The keys present, converted (quantities as SI floats).

    Raises
    ------
    ConfigError
        Not a table, an unknown key, a key set twice (directly and by a shorthand), a missing
        required key, or a value of the wrong kind or unit.
    """
    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}: must be a table of keys, got {table!r}")
    shorthands = dict(shorthands or {})
    allowed = set(schema) | set(shorthands)
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}")
    expanded: dict[str, Any] = {}
    for key, value in table.items():
        for target in shorthands.get(key, (key,)):
            if target in expanded:
                raise ConfigError(f"{where}: sets {target} twice (directly and through a shorthand)")
            expanded[target] = value
    missing = [k for k in required if k not in expanded]
    if missing:
        word = "key" if len(missing) == 1 else "keys"
        raise ConfigError(f"{where}: missing the required {word} {', '.join(repr(k) for k in missing)}")
    return {key: _convert(key, schema[key], value, where) for key, value in expanded.items()}
