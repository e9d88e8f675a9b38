"""Hypothesis strategies for hostile input: quantities, configs, pit specs, files, CLI calls.

Shared by ``tests/test_fuzz.py`` (a bounded number of examples in the default run, many more
with ``-m fuzz``) and ``benchmarks/fuzz_cli.py`` (the 1,000-call campaign). Everything the
CLI reads from a user is covered: wrong types, units, magnitudes, encodings, nesting, paths.
A generated call is a :class:`Call`: the argv plus the files to create before running it.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from hypothesis import strategies as st

PRESETS = Path(__file__).resolve().parents[1] / "src" / "geardyn" / "presets"
CLASSIC_TEXT = (PRESETS / "classic-19-48.toml").read_text(encoding="utf-8")
CLASSIC = tomllib.loads(CLASSIC_TEXT)

# --- quantities ------------------------------------------------------------------------------
UNITS = ["mm", "m", "um", "Mm", "km", "deg", "rad", "rpm", "rps", "Hz", "kHz", "1/s", "1/min", "s", "ms",
         "min", "h", "kg", "g", "t", "kg m^2", "kg*m**2", "N/m", "N m/rad", "N*m*s/rad", "N s/m", "N m", "kN m",
         "Pa", "GPa", "MPa", "%", "", "furlong", "degC", "dimensionless", "m^9", "m**-4", "mm mm"]
HOSTILE_TEXT = ["9**9**9 mm", "10**10**10", "9**9**9 s", "2*3 mm", "(3) mm", "3,2 mm", "mm", "\N{TOOTH} mm",
                "3.2 mm)", "1e999 mm", "-1e999 s", "nan mm", "inf", "NaN", "0x10 mm", "1_000 rpm", "", " ",
                "\x00", "3.2\x00mm", "٣ mm", "３ mm", "3.2 ｍｍ", "1e-320 mm", "1e308 Mm", "-0 mm",
                "25 Hz", "1 kHz", "25 1/s", "1500 1/min", "1" * 400, "3.2 " + "m " * 200, "e5 mm", ".e5 mm",
                "3.2 mm # comment", "${HOME}", "$(rm -rf /)", "../../etc/passwd", "3.2 m\nm", "3 \u2212 1 mm"]


def numbers():
    """Finite and non-finite floats and ints of every magnitude."""
    return st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**30), 10**30),
                     st.sampled_from([0, -0.0, 1e-300, 1e300, 5e-324, 2**63, -1]))


def quantity_strings():
    """Strings that look like (or pretend to be) quantities."""
    plain = st.builds(lambda x, u, sp: f"{x!r}{sp}{u}", numbers(), st.sampled_from(UNITS), st.sampled_from([" ", "", "  "]))
    return st.one_of(plain, st.sampled_from(HOSTILE_TEXT), st.text(max_size=30))


def toml_values():
    """Any TOML value a user could put where a quantity is expected: wrong types included."""
    scalar = st.one_of(quantity_strings(), numbers(), st.booleans())
    return st.one_of(scalar, st.lists(scalar, max_size=3), st.dictionaries(st.sampled_from(["a", "b"]), scalar, max_size=2))


# --- TOML writing (tomllib only reads) -------------------------------------------------------
_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE.match(k) else json.dumps(k, ensure_ascii=False)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # JSON escapes are TOML basic-string escapes
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(doc: dict) -> str:
    """A TOML document from nested dicts (tables), lists of dicts (arrays of tables), scalars."""
    lines = [f"{_key(k)} = {_value(v)}" for k, v in doc.items()
             if not isinstance(v, dict) and not (isinstance(v, list) and v and all(isinstance(x, dict) for x in v))]
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"[{_key(k)}]")
            lines += [f"{_key(a)} = {_value(b)}" for a, b in v.items()]
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for row in v:
                lines.append(f"[[{_key(k)}]]")
                lines += [f"{_key(a)} = {_value(b)}" for a, b in row.items()]
    return "\n".join(lines) + "\n"


# --- configs ---------------------------------------------------------------------------------
SECTIONS = ("pinion", "gear", "dynamics", "stiffness", "pair")


@st.composite
def config_docs(draw) -> dict:
    """The classic preset with one to three hostile edits (values, deletions, unknown keys)."""
    doc = json.loads(json.dumps(CLASSIC))  # deep copy
    for _ in range(draw(st.integers(1, 3))):
        section = draw(st.sampled_from(SECTIONS))
        table = doc.setdefault(section, {})
        if not isinstance(table, dict):  # retyped by an earlier edit
            continue
        keys = sorted(table) or ["centre_distance"]
        action = draw(st.sampled_from(["set", "set", "set", "delete", "unknown", "retype"]))
        key = draw(st.sampled_from(keys))
        if action == "set":
            table[key] = draw(toml_values())
        elif action == "delete":
            table.pop(key, None)
        elif action == "unknown":
            table[draw(st.sampled_from(["modul", "face width", "🦷", "pinion_mass2"]))] = draw(toml_values())
        else:
            doc[section] = draw(st.sampled_from([1, "pinion", [1, 2], True]))
    return doc


@st.composite
def config_bytes(draw) -> bytes:
    """A config file's bytes: valid-but-hostile TOML, other encodings, nesting, binary."""
    kind = draw(st.sampled_from(["toml"] * 6 + ["encoding", "nested", "binary", "empty", "bom", "huge-int"]))
    if kind == "toml":
        return to_toml(draw(config_docs())).encode("utf-8")
    if kind == "encoding":
        enc = draw(st.sampled_from(["utf-16", "utf-32", "latin-1", "cp1252"]))
        return (CLASSIC_TEXT.replace("classic", "cl\u00e4ssic")).encode(enc)
    if kind == "nested":
        depth = draw(st.integers(100, 6000))
        return ("x = " + "[" * depth + "]" * depth + "\n").encode()
    if kind == "binary":
        return draw(st.binary(min_size=1, max_size=200))
    if kind == "empty":
        return b""
    if kind == "bom":
        return b"\xef\xbb\xbf" + CLASSIC_TEXT.encode()
    return CLASSIC_TEXT.replace("n_teeth = 19", "n_teeth = " + "9" * 5000).encode()


# --- pits ------------------------------------------------------------------------------------
PIT_KEYS = ("tooth", "gear", "height", "centre_radius", "roll", "phase", "z", "radius", "depth", "row", "colour")


@st.composite
def pit_tables(draw) -> dict:
    """One [[pits]] table: a plausible pit with hostile edits."""
    table = {"tooth": 0, "height": "4 mm", "radius": "1 mm", "depth": "0.3 mm"}
    for _ in range(draw(st.integers(0, 3))):
        key = draw(st.sampled_from(PIT_KEYS))
        if draw(st.booleans()):
            table[key] = draw(toml_values())
        else:
            table.pop(key, None)
    return table


def pit_specs():
    """A --pit string: key=value pairs, hostile separators and values."""
    value = st.one_of(quantity_strings(), st.integers(-5, 100).map(str))
    pair = st.builds(lambda k, v: f"{k}={v}", st.sampled_from(PIT_KEYS), value)
    return st.one_of(st.lists(pair, min_size=0, max_size=6).map(",".join), st.text(max_size=40),
                     st.sampled_from(["tooth=0,height=4mm,radius=1mm,depth=0.3mm", "tooth=0,,height=4mm",
                                      "height==4mm", "=", ",", "row=3,height=4mm,radius=1mm,depth=0.1mm"]))


def pits_bytes():
    """A --pits file's bytes."""
    tables = st.lists(pit_tables(), min_size=0, max_size=5).map(lambda t: to_toml({"pits": t}) if t else "pits = 3\n")
    return st.one_of(tables.map(str.encode), config_bytes())


# --- CLI calls -------------------------------------------------------------------------------
@dataclass
class Call:
    """One CLI call: ``argv`` (with ``{dir}`` for the work folder) and the files it needs."""

    argv: list[str]
    files: dict[str, bytes] = field(default_factory=dict)

    def resolved(self, folder: Path) -> list[str]:
        return [a.replace("{dir}", str(folder)) for a in self.argv]


OUT_NAMES = ["out.csv", "out.nc", "out.png", "out.txt", "existing.csv", "existing.nc", ".", "", "-",
             "/dev/null", "missing/out.csv", "a" * 300 + ".csv", "out.PNG", "out.svg", "existing.png"]


def out_paths():
    return st.sampled_from(OUT_NAMES).map(lambda n: n if n in ("", "-", "/dev/null", ".") else "{dir}/" + n)


@st.composite
def cli_calls(draw, *, allow_long: bool = False) -> Call:
    """A call of stiffness, modes, simulate or presets with hostile options and files.

    ``allow_long=False`` keeps accepted simulations short (<= 0.05 s records at <= 3000 rpm)
    so that the default test run stays quick; the campaign lets any length through.
    """
    files: dict[str, bytes] = {}
    command = draw(st.sampled_from(["stiffness", "stiffness", "modes", "simulate", "simulate", "presets", "bogus"]))
    argv = [command]
    if command in ("presets", "bogus"):
        argv += draw(st.lists(st.sampled_from(["list", "show", "classic-19-48", "--json", "-x", "\x00", "🦷"]), max_size=3))
        return Call(argv, files)
    source = draw(st.sampled_from(["preset", "preset", "config", "none", "both"]))
    if source in ("preset", "both"):
        argv += ["--preset", draw(st.sampled_from(["classic-19-48", "seed-table1", "nope", "../classic-19-48", ""]))]
    if source in ("config", "both"):
        where = draw(st.sampled_from(["file", "file", "file", "folder", "devnull", "missing", "long"]))
        path = {"file": "{dir}/c.toml", "folder": "{dir}", "devnull": "/dev/null", "missing": "{dir}/nope.toml",
                "long": "{dir}/" + "c" * 300 + ".toml"}[where]
        if where == "file":
            files["c.toml"] = draw(config_bytes())
        argv += ["--config", path]
    if command == "simulate":
        if allow_long:
            rpm, dur = draw(quantity_strings()), draw(quantity_strings())
        else:
            rpm = draw(st.one_of(quantity_strings(), st.sampled_from(["1000", "3000 rpm", "157 rad/s", "25 rps"])))
            dur = draw(st.one_of(quantity_strings().filter(lambda s: not _long(s)),
                                 st.sampled_from(["0.02", "20 ms", "0.05 s"])))
        if draw(st.integers(0, 9)):
            argv += ["--rpm", rpm]
        if draw(st.integers(0, 9)):
            argv += ["--duration", dur]
        if draw(st.booleans()):
            argv += ["--solver", draw(st.sampled_from(["auto", "steady", "march", "scipy-rk45", "euler"]))]
    for _ in range(draw(st.integers(0, 2))):
        option = draw(st.sampled_from(["--severity", "--pit", "--pits", "--out", "--plot", "--json",
                                       "--samples-per-mesh", "--damaged-tooth", "--damaged-gear", "--foundation"]))
        if option == "--severity":
            argv += [option, draw(st.one_of(quantity_strings(), st.sampled_from(["0", "0.25", "25%", "1e-300", "0.99"])))]
        elif option == "--pit":
            argv += [option, draw(pit_specs())]
        elif option == "--pits":
            files["p.toml"] = draw(pits_bytes())
            argv += [option, draw(st.sampled_from(["{dir}/p.toml", "{dir}/p.toml", ".", "{dir}/none.toml"]))]
        elif option in ("--out", "--plot"):
            argv += [option, draw(out_paths())]
        elif option in ("--samples-per-mesh", "--damaged-tooth"):
            argv += [option, draw(st.sampled_from(["8", "0", "-1", "1e9", "200", "x", "99999999999999999999"]))]
        elif option == "--damaged-gear":
            argv += [option, draw(st.sampled_from(["pinion", "gear", "wheel"]))]
        else:
            argv.append(option)
    return Call(argv, files)


def _long(text: str) -> bool:
    """True when ``text`` is a record length above 0.05 s (kept out of the quick default run)."""
    from geardyn.errors import GeardynError
    from geardyn.units import to_si

    try:
        return to_si(text, "s", default_unit="s") > 0.05
    except GeardynError:
        return False
