"""Command-line options shared by the commands.

* :func:`add_source_arguments` / :func:`load_source`: ``--preset NAME | --config FILE``;
* :func:`check_plot_path`: a figure path's folder and format, checked before computing.

Tooth faults (``stiffness``, ``simulate``), a stable interface used by the commands:

* :func:`add_fault_arguments` adds ``--severity``, ``--damaged-gear``, ``--damaged-tooth``,
  repeatable ``--pit`` and ``--pits FILE``;
* :func:`faults_from_args` turns the parsed options (plus any ``[[pits]]`` of the command's
  ``--config`` file or ``--preset``) into a validated tuple of
  :class:`~geardyn.stiffness.faults.pits.Pit`.

JSON contract: the keys of :func:`geardyn.stiffness.faults.summary.damage_summary` are added
as-is to the command's ``--json`` object.

A pit, in a ``--pit`` string or a ``[[pits]]`` table, has the keys

``tooth`` (int, default 0), ``gear`` (``pinion``/``gear``, default ``pinion``), exactly one
position of the centre along the profile — ``height`` (from the root along the centreline),
``centre_radius`` (from the gear axis), ``roll`` (involute roll angle, rad) or ``phase``
(0..1 of the tooth's meshing window) —, ``z`` (across the face, default mid-face),
``radius`` and ``depth``; lengths need units (``"4 mm"``; a bare number other than 0 is refused). A
``[[pits]]`` table may instead of ``z`` give ``row = N``: N equal pits spread across the face.
All sources add up; overlapping pits on one tooth are rejected.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Mapping

from geardyn.errors import ConfigError, GeardynError, PitGeometryError
from geardyn.geometry import GearPair
from geardyn.units import PLAUSIBLE_RANGES, check_plausible, to_si

__all__ = [
    "PLOT_FORMATS",
    "WARNINGS",
    "add_fault_arguments",
    "add_source_arguments",
    "check_plot_path",
    "faults_from_args",
    "load_source",
    "parse_pit_spec",
    "pit_from_mapping",
    "pits_from_toml",
    "print_json",
    "save_figure",
]

# figure formats matplotlib writes without extra packages
PLOT_FORMATS = ("png", "pdf", "svg")

# warnings of the running command (filled by cli.main, reported by print_json)
WARNINGS: list[str] = []


def _jsonable(value):
    """Plain Python values: numpy scalars and arrays unpacked, NaN/inf (not JSON) as null."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if hasattr(value, "tolist"):  # numpy scalar or array
        return _jsonable(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(obj: Mapping[str, Any]) -> None:
    """Print ``obj`` as one strict JSON object on stdout, with the command's ``warnings``."""
    import json

    print(json.dumps(_jsonable({**obj, "warnings": list(WARNINGS)}), allow_nan=False))


def save_figure(fig, tmp, path) -> None:
    """Write ``fig`` to the temporary file ``tmp`` in the format of ``path``'s extension."""
    fig.savefig(tmp, format=Path(path).suffix.lower().lstrip("."), dpi=150)


def add_source_arguments(parser: argparse.ArgumentParser) -> None:
    """``--preset NAME | --config FILE`` (one of them required)."""
    src = parser.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", metavar="NAME", help="a shipped preset (see `geardyn presets`)")
    src.add_argument("--config", metavar="FILE", help="a TOML file in the preset format")


def load_source(args: argparse.Namespace):
    """The :class:`~geardyn.presets.Config` named by ``--preset`` or ``--config``, and a label."""
    from geardyn.presets import load_config, load_preset

    if args.preset is not None:
        return load_preset(args.preset), args.preset
    return load_config(args.config), str(args.config)


def check_plot_path(path) -> None:
    """Fail before computing if a figure cannot be written to ``path`` (folder, format)."""
    from geardyn.io import check_writable

    if path is None:
        return
    check_writable(path)
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in PLOT_FORMATS:
        raise ConfigError(f"--plot {str(path)!r}: unknown figure format {fmt!r}; use one of {', '.join(PLOT_FORMATS)}")

_POSITION_KEYS = ("height", "centre_radius", "roll", "phase")
_KEYS = ("tooth", "gear", *_POSITION_KEYS, "z", "radius", "depth", "row")


def add_fault_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the fault options to a sub-command's parser (see the module docstring)."""
    g = parser.add_argument_group("pitting (faults on one or more teeth)")
    g.add_argument(
        "--severity",
        metavar="S",
        default=None,
        help="pitting severity of the damaged tooth: pitted fraction of its active flank, 0..1 or "
        "a percentage such as 25%% (deterministic layout, see docs/pitting.md)",
    )
    g.add_argument("--damaged-gear", choices=("pinion", "gear"), default=None, help="gear of the --severity layout (default pinion)")
    g.add_argument("--damaged-tooth", type=int, metavar="N", default=None, help="tooth of the --severity layout (default 0)")
    g.add_argument(
        "--pit",
        action="append",
        default=None,
        metavar="SPEC",
        help='one pit, e.g. "tooth=0,height=4mm,z=8mm,radius=1mm,depth=0.5mm[,gear=pinion]"; '
        "repeatable; position by height=, centre_radius=, roll= or phase=",
    )
    g.add_argument("--pits", metavar="FILE", default=None, help="a TOML file with [[pits]] tables")


def parse_pit_spec(spec: str, pair: GearPair):
    """A :class:`Pit` from a ``key=value,...`` string (``--pit``)."""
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
    pits = pit_from_mapping(table, pair, where=f"--pit {spec!r}")
    return pits[0]


def _integer(value, name: str) -> int:
    if isinstance(value, bool):
        raise ConfigError(f"{name}={value!r} is not an integer")
    if isinstance(value, int):
        return value
    if isinstance(value, str):
        try:
            return int(value.strip())
        except ValueError:
            pass
    raise ConfigError(f"{name}={value!r} is not an integer")


def pit_from_mapping(table: Mapping[str, Any], pair: GearPair, *, where: str) -> tuple:
    """Pits from one table (a ``[[pits]]`` entry or a parsed ``--pit``): one pit, or a row.

    Raises
    ------
    ConfigError
        Unknown or missing keys, unreadable values.
    PitGeometryError
        A pit that does not fit (message prefixed with ``where``).
    """
    from geardyn.stiffness.faults.pits import Pit, pit_row

    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}: a pit must be a table of keys, got {table!r}")
    unknown = sorted(set(table) - set(_KEYS))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(_KEYS)}")
    given = [k for k in _POSITION_KEYS if k in table]
    if len(given) != 1:
        raise ConfigError(
            f"{where}: give exactly one of {', '.join(_POSITION_KEYS)} for the pit centre (got {len(given)})"
        )
    for req in ("radius", "depth"):
        if req not in table:
            raise ConfigError(f"{where}: missing the required key {req!r}")
    gear = str(table.get("gear", "pinion")).strip()
    tooth = _integer(table.get("tooth", 0), f"{where}: tooth")
    radius = to_si(table["radius"], "m", name=f"{where}: radius")
    depth = to_si(table["depth"], "m", name=f"{where}: depth")
    # plausible sizes at the boundary (the Pit dataclass itself allows limit studies)
    check_plausible("pit_size", radius, name=f"{where}: radius", error=PitGeometryError)
    if depth > 0:  # any shallow depth down to 0 is a valid pit
        check_plausible("pit_size", max(depth, PLAUSIBLE_RANGES["pit_size"][0]), name=f"{where}: depth",
                        error=PitGeometryError)
    position = given[0]
    unit = "m" if position in ("height", "centre_radius") else ""
    value = to_si(table[position], unit, name=f"{where}: {position}")
    try:
        if "row" in table:
            if "z" in table:
                raise ConfigError(f"{where}: give either z or row, not both")
            n = _integer(table["row"], f"{where}: row")
            if n < 1:
                raise ConfigError(f"{where}: row={n} must be >= 1 (the number of pits across the face)")
            height = _height(pair, gear, position, value, radius=radius, depth=depth, tooth=tooth)
            return pit_row(pair, height=height, n_pits=n, radius=radius, depth=depth, gear=gear, tooth=tooth)
        z = None if "z" not in table else to_si(table["z"], "m", name=f"{where}: z")
        kwargs = dict(gear=gear, tooth=tooth, z=z, radius=radius, depth=depth)
        if position == "height":
            side = pair.pinion if gear == "pinion" else pair.gear
            pit = Pit(gear, tooth, value, side.face_width / 2 if z is None else z, radius, depth)
        elif position == "centre_radius":
            pit = Pit.at_radius(pair, value, **kwargs)
        elif position == "roll":
            pit = Pit.at_roll(pair, value, **kwargs)
        else:
            pit = Pit.at_phase(pair, value, **kwargs)
        pit.validate(pair.pinion if pit.gear == "pinion" else pair.gear)
        return (pit,)
    except PitGeometryError as exc:
        raise PitGeometryError(f"{where}: {exc}") from None


def _height(pair, gear, position, value, *, radius, depth, tooth) -> float:
    """Centre height (m) of a pit placed by any of the position keys."""
    from geardyn.stiffness.faults.pits import Pit

    if position == "height":
        return value
    maker = {"centre_radius": Pit.at_radius, "roll": Pit.at_roll, "phase": Pit.at_phase}[position]
    return maker(pair, value, gear=gear, tooth=tooth, radius=radius, depth=depth).height


def _pit_tables(raw, source: str) -> list:
    if raw is None:
        return []
    if not isinstance(raw, list):
        raise ConfigError(f"{source}: 'pits' must be an array of tables ([[pits]])")
    return raw


def pits_from_toml(path: str | Path, pair: GearPair) -> tuple:
    """The pits of a TOML file's ``[[pits]]`` tables (``--pits FILE``)."""
    from geardyn.io import load_toml, read_text

    p = Path(path)
    raw = load_toml(read_text(p, what="--pits file"), source=f"--pits {str(p)!r}")
    tables = _pit_tables(raw.get("pits"), f"--pits {str(p)!r}")
    if not tables:
        raise ConfigError(f"--pits {str(p)!r}: no [[pits]] tables")
    out: list = []
    for i, t in enumerate(tables):
        out.extend(pit_from_mapping(t, pair, where=f"{p.name} [[pits]] #{i + 1}"))
    return tuple(out)


def _config_pits(config, pair: GearPair) -> tuple:
    """``[[pits]]`` of the command's already loaded configuration, if any."""
    if config is None:
        return ()
    tables = _pit_tables(config.raw.get("pits"), config.source)
    out: list = []
    for i, t in enumerate(tables):
        out.extend(pit_from_mapping(t, pair, where=f"{config.source} [[pits]] #{i + 1}"))
    return tuple(out)


def faults_from_args(args: argparse.Namespace, config) -> tuple:
    """All faults requested on the command line and in the configuration, validated.

    ``config`` is the :class:`~geardyn.presets.Config` the command loaded (its pair is used,
    its ``[[pits]]`` are included); the file is not read again.

    Sources, in this order: the config file's / preset's ``[[pits]]``, ``--pits FILE``, each
    ``--pit``, then the ``--severity`` layout on ``--damaged-gear``/``--damaged-tooth``.

    Returns
    -------
    tuple of Pit
        Empty when no fault is requested (the healthy pair).

    Raises
    ------
    ConfigError
        Unreadable option values or files.
    PitGeometryError
        A pit that does not fit, overlapping pits, or a severity beyond the layout's reach.
    """
    from geardyn.stiffness.faults.pits import validate_pits
    from geardyn.stiffness.faults.severity import parse_severity, severity_layout

    pair = config.pair
    pits: list = list(_config_pits(config, pair))
    if getattr(args, "pits", None) is not None:
        pits.extend(pits_from_toml(args.pits, pair))
    for spec in getattr(args, "pit", None) or ():
        pits.append(parse_pit_spec(spec, pair))
    severity = getattr(args, "severity", None)
    gear = getattr(args, "damaged_gear", None)
    tooth = getattr(args, "damaged_tooth", None)
    if severity is None and (gear is not None or tooth is not None):
        raise ConfigError("--damaged-gear/--damaged-tooth place the --severity layout: give --severity too")
    if severity is not None:
        try:
            s = parse_severity(severity)
            gear = "pinion" if gear is None else gear
            tooth = _integer(0 if tooth is None else tooth, "--damaged-tooth")
            pits.extend(severity_layout(pair, s, gear=gear, tooth=tooth))
        except GeardynError as exc:
            raise type(exc)(f"--severity {severity!r}: {exc}") from None
    return validate_pits(pits, pair)
