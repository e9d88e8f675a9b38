"""Parameter sets shipped with geardyn, and user configuration files in the same format.

A preset is a TOML file with the tables ``[pinion]`` and ``[gear]`` (SpurGear fields, values
with units such as ``"3.2 mm"``), an optional ``[pair]`` (``centre_distance``), and optional
tables that later stages read: ``[stiffness]`` (model options), ``[dynamics]`` (the 6-DOF
model's parameters) and ``[[pits]]`` (faults). Each stage parses its own table.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from geardyn.errors import ConfigError, GeardynError
from geardyn.geometry import GearPair, SpurGear
from geardyn.units import to_si

__all__ = ["Config", "list_presets", "load_config", "load_preset", "gear_from_mapping"]

_GEAR_UNITS: dict[str, str | None] = {
    "n_teeth": None,
    "module": "m",
    "face_width": "m",
    "pressure_angle": "rad",
    "addendum_coefficient": "",
    "dedendum_coefficient": "",
    "profile_shift": "",
    "bore_radius": "m",
    "youngs_modulus": "Pa",
    "poisson_ratio": "",
}


def gear_from_mapping(table: Mapping[str, Any], *, where: str) -> SpurGear:
    """Build a :class:`SpurGear` from a TOML table with unit strings."""
    unknown = sorted(set(table) - set(_GEAR_UNITS))
    if unknown:
        raise ConfigError(f"[{where}] has unknown key(s) {', '.join(unknown)}; allowed: {', '.join(_GEAR_UNITS)}")
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        unit = _GEAR_UNITS[key]
        if unit is None:
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigError(f"[{where}] {key}={value!r} must be an integer")
            kwargs[key] = value
        else:
            kwargs[key] = to_si(value, unit or "", name=f"[{where}] {key}")
    for req in ("n_teeth", "module", "face_width"):
        if req not in kwargs:
            raise ConfigError(f"[{where}] is missing the required key {req!r}")
    try:
        return SpurGear(**kwargs)
    except GeardynError as exc:
        raise type(exc)(f"[{where}] {exc}") from None


@dataclass(frozen=True)
class Config:
    """A parsed preset or configuration file.

    ``raw`` keeps the whole TOML document; ``pair`` is built eagerly so that geometry errors
    surface when the file is read.
    """

    name: str
    summary: str
    source: str
    raw: Mapping[str, Any] = field(repr=False)
    text: str = field(default="", repr=False)  # the TOML text, stored with results

    def __post_init__(self) -> None:
        self.pair  # noqa: B018 - validate eagerly

    @cached_property
    def pair(self) -> GearPair:
        for section in ("pinion", "gear"):
            if not isinstance(self.raw.get(section), dict):
                raise ConfigError(f"{self.source}: missing table [{section}]")
        pinion = gear_from_mapping(self.raw["pinion"], where="pinion")
        gear = gear_from_mapping(self.raw["gear"], where="gear")
        pair_table = self.raw.get("pair", {})
        unknown = sorted(set(pair_table) - {"centre_distance"})
        if unknown:
            raise ConfigError(f"[pair] has unknown key(s) {', '.join(unknown)}; allowed: centre_distance")
        a = pair_table.get("centre_distance")
        a_si = None if a is None else to_si(a, "m", name="[pair] centre_distance")
        return GearPair(pinion, gear, centre_distance=a_si)

    def table(self, name: str) -> Mapping[str, Any]:
        """An optional top-level table (``{}`` when absent)."""
        value = self.raw.get(name, {})
        if not isinstance(value, dict):
            raise ConfigError(f"{self.source}: [{name}] must be a table")
        return value


# what a configuration file may contain at its top level; each stage checks its own table
TOP_LEVEL = {"name": str, "summary": str, "pinion": dict, "gear": dict, "pair": dict,
             "stiffness": dict, "dynamics": dict, "pits": list}


def _parse(text: str, source: str, default_name: str) -> Config:
    from geardyn.io import load_toml

    raw = load_toml(text, source=source)
    unknown = sorted(set(raw) - set(TOP_LEVEL))
    if unknown:  # a typo such as [stifness] would otherwise be silently ignored
        raise ConfigError(
            f"{source}: unknown top-level key(s) or table(s) {', '.join(unknown)}; allowed: {', '.join(TOP_LEVEL)}"
        )
    for key, kind in TOP_LEVEL.items():
        if key in raw and not isinstance(raw[key], kind):
            what = {"dict": "a table [" + key + "]", "list": "an array of tables [[" + key + "]]", "str": "a string"}
            raise ConfigError(f"{source}: {key} must be {what[kind.__name__]}")
    return Config(
        name=str(raw.get("name", default_name)),
        summary=str(raw.get("summary", "")),
        source=source,
        raw=raw,
        text=text,
    )


def list_presets() -> dict[str, str]:
    """Names of the shipped presets with their one-line summaries."""
    out = {}
    for entry in sorted(resources.files(__package__).iterdir(), key=lambda p: p.name):
        if entry.name.endswith(".toml"):
            name = entry.name[: -len(".toml")]
            out[name] = _parse(entry.read_text(encoding="utf-8"), entry.name, name).summary
    return out


def load_preset(name: str) -> Config:
    """Load a shipped preset by name (see :func:`list_presets`)."""
    names = list_presets()
    if name not in names:  # checked by name, so no path (``../x``, a NUL byte) reaches the file system
        raise ConfigError(f"unknown preset {name!r}; available: {', '.join(names)}")
    entry = resources.files(__package__).joinpath(f"{name}.toml")
    return _parse(entry.read_text(encoding="utf-8"), f"preset {name}", name)


def load_config(path: str | Path) -> Config:
    """Load a user configuration file in the preset format."""
    from geardyn.io import read_text

    p = Path(path)
    return _parse(read_text(p, what="config file"), str(p), p.stem)
