"""Units at the boundary: config files and the CLI accept "3.2 mm", "20 deg", "1500 rpm".

Inside geardyn every number is an SI float (m, rad, s, N, Pa, kg). This module is the only
place that converts; pint is imported lazily so that importing geardyn stays fast.

A quantity is **parsed, never evaluated**: a decimal number (``3.2``, ``-1e-3``, ``.5``)
followed by an optional unit made only of unit names, ``*``, ``·``, ``/``, spaces and small
integer powers (``kg m^2``, ``N*m*s/rad``, ``1/min``). The number is read here with a strict
pattern (no ``,`` decimal, no ``**`` or other arithmetic); pint only converts the unit part.
So ``"3,2 mm"``, ``"mm"``, ``"🦷 mm"`` and ``"9**9**9 mm"`` are refused at once instead of
being read as 32 mm, 1 mm, or hanging in pint's expression evaluator.

Fast path: pint is the general converter, but building its registry costs ~0.7-1 s of every
process (pint's own disk cache is keyed by the absolute path of its definition files and
does not always help), so the few unit spellings that geardyn's presets, documentation and
command line use (:data:`FAST_UNITS`: ``mm``, ``deg``, ``rpm``, ``GPa``, ``kg m^2``,
``N m/rad``, ...) are looked up in a table of their exact factors to the SI target units of
:data:`FAST_TARGETS`. The number is the one read above, and the result is ``number *
factor``, the same float pint returns (pint also multiplies by one factor; the tests check
every entry against pint bit for bit). Any other spelling, or a spelling whose dimension
differs from the target's (``"3 kg"`` for metres, ``"25 Hz"`` for rad/s), goes to pint and
its checks, with the same results and messages as before. No expression is parsed here:
only an exact match of the unit text.

Angles: pint treats the radian as dimensionless, so a frequency such as ``"25 Hz"`` would
silently convert to 25 rad/s (rev/s or rad/s?). A target with an angle (``rad``, ``rad/s``)
therefore needs an angle in the given unit too (``deg``, ``rad``, ``rpm``, ``rps``,
``revolution``); without one it is refused.

:data:`PLAUSIBLE_RANGES` holds, for every dimensional input of a spur-gear model, the range
a real spur gear lies in; :func:`check_plausible` refuses values outside it and names the
bound that was crossed.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from numbers import Real

from geardyn.errors import ConfigError, ParameterError

__all__ = ["FAST_TARGETS", "FAST_UNITS", "MAX_RANGE_COUNT", "PLAUSIBLE_RANGES", "check_plausible", "parse_list",
           "parse_quantity", "parse_range", "to_si"]

# the number: optional sign, digits with an optional '.' decimal part, optional exponent
_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d{1,4})?"
# a unit name (letters, µ, Ω, °, %) with an optional small integer power (^2, **-1, ², ³)
_NAME = r"(?:[A-Za-zµμΩ°][A-Za-z_µμΩ°]*|%)(?:\s*(?:\^|\*\*)\s*-?[1-4]|[²³])?"
_UNIT = rf"(?:1\s*/\s*)?{_NAME}(?:(?:\s*[*·/]\s*|\s+){_NAME})*"
_QUANTITY = re.compile(rf"\s*({_NUMBER})\s*({_UNIT})?\s*")
_MAX_LENGTH = 100  # characters: no real quantity is longer; bounds the work on hostile input


# The fast path's tables. A dimension is written as its coherent SI unit, with the radian
# kept as a dimension of its own (unlike pint), so that a table hit never needs pint's angle
# check: "20 deg" matches "rad" and "1500 rpm" matches "rad/s", but "25 Hz" matches only
# "Hz" and goes to pint (which refuses it) for "rad/s".
FAST_TARGETS: dict[str, str] = {
    "": "", "1": "", "dimensionless": "",
    "m": "m", "rad": "rad", "rad/s": "rad/s", "Hz": "1/s", "s": "s", "kg": "kg", "kg*m**2": "kg*m**2",
    "N": "N", "Pa": "Pa", "N*m": "N*m", "N/m": "N/m", "N*s/m": "N*s/m", "N*m/rad": "N*m/rad",
    "N*m*s/rad": "N*m*s/rad",
}
# unit spelling -> (its dimension, its factor to the coherent SI unit of that dimension).
# The factors are pint's (default registry): decimal prefixes as 10**n floats, 1 deg = pi/180 rad,
# 1 rpm = 2 pi rad / 60 s, 1 rps = 2 pi rad/s, 1 % = 0.01; tests/test_units.py compares each one
# with pint's conversion factor to the last bit.
FAST_UNITS: dict[str, tuple[str, float]] = {
    "%": ("", 0.01),
    # lengths
    "m": ("m", 1.0), "cm": ("m", 1e-2), "mm": ("m", 1e-3), "um": ("m", 1e-6), "µm": ("m", 1e-6),
    "μm": ("m", 1e-6),
    # angles and angular speeds
    "rad": ("rad", 1.0), "deg": ("rad", math.pi / 180), "degree": ("rad", math.pi / 180),
    "rad/s": ("rad/s", 1.0), "rpm": ("rad/s", 2 * math.pi / 60), "rps": ("rad/s", 2 * math.pi),
    # frequencies and times
    "Hz": ("1/s", 1.0), "kHz": ("1/s", 1e3), "1/s": ("1/s", 1.0),
    "s": ("s", 1.0), "ms": ("s", 1e-3), "us": ("s", 1e-6), "µs": ("s", 1e-6), "min": ("s", 60.0),
    # masses and inertias
    "kg": ("kg", 1.0), "g": ("kg", 1e-3),
    "kg m^2": ("kg*m**2", 1.0), "kg*m^2": ("kg*m**2", 1.0), "kg*m**2": ("kg*m**2", 1.0),
    "kg m**2": ("kg*m**2", 1.0), "kg·m^2": ("kg*m**2", 1.0), "kg m²": ("kg*m**2", 1.0),
    "kg*m²": ("kg*m**2", 1.0), "kg·m²": ("kg*m**2", 1.0),
    # forces, moduli, torques
    "N": ("N", 1.0), "kN": ("N", 1e3),
    "Pa": ("Pa", 1.0), "kPa": ("Pa", 1e3), "MPa": ("Pa", 1e6), "GPa": ("Pa", 1e9),
    "N m": ("N*m", 1.0), "N*m": ("N*m", 1.0), "N·m": ("N*m", 1.0),
    # stiffnesses and dampings of the 6-DOF model
    "N/m": ("N/m", 1.0), "N/mm": ("N/m", 1e3), "N/um": ("N/m", 1e6), "N/µm": ("N/m", 1e6),
    "N s/m": ("N*s/m", 1.0), "N*s/m": ("N*s/m", 1.0), "N·s/m": ("N*s/m", 1.0),
    "N m/rad": ("N*m/rad", 1.0), "N*m/rad": ("N*m/rad", 1.0), "N·m/rad": ("N*m/rad", 1.0),
    "N m s/rad": ("N*m*s/rad", 1.0), "N*m*s/rad": ("N*m*s/rad", 1.0), "N·m·s/rad": ("N*m*s/rad", 1.0),
}


def _fast_factor(given: str, unit: str) -> float | None:
    """The factor from ``given`` to ``unit`` when both are in the fast tables with the same
    dimension, else None (pint decides)."""
    hit = FAST_UNITS.get(given)
    if hit is None or FAST_TARGETS.get(unit) != hit[0]:
        return None
    return hit[1]


@lru_cache(maxsize=1)
def _registry():
    """The one pint registry, built from pint's on-disk cache when possible (~0.1 s vs ~0.7 s)."""
    import pint

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except OSError:  # no writable user cache folder (read-only home): build it in memory
        return pint.UnitRegistry()


@lru_cache(maxsize=256)
def _unit(text: str):
    """(pint unit, its radian exponent in root units) of a unit string; cached."""
    ureg = _registry()
    units = ureg.parse_units(text)
    root = ureg.Quantity(1.0, units).to_root_units()
    return units, dict(root.unit_items()).get("radian", 0)


def parse_quantity(text: str, *, name: str = "value") -> tuple[float, str]:
    """Split a quantity string into its number and its unit text, without evaluating it.

    Parameters
    ----------
    text
        Such as ``"3.2 mm"``, ``"1500 rpm"``, ``"4.4e4 N m/rad"`` or ``"0.3"``.
    name
        The parameter's name, quoted in error messages.

    Returns
    -------
    tuple of (float, str)
        The number and the unit text (``""`` for a bare number).

    Raises
    ------
    ConfigError
        If ``text`` is not a decimal number followed by an optional plain unit.
    """
    if len(text) > _MAX_LENGTH:
        raise ConfigError(f"{name}: {text[:20]!r}... is {len(text)} characters long; a quantity has at most {_MAX_LENGTH}")
    m = _QUANTITY.fullmatch(text)
    if m is None:
        raise ConfigError(
            f"{name}={text!r} is not a quantity: write a decimal number (with '.' as decimal point) "
            'followed by a unit, e.g. "3.2 mm", "20 deg", "1500 rpm", "4.4e4 N m/rad"; '
            "expressions are not evaluated"
        )
    return float(m.group(1)), (m.group(2) or "").strip()


def to_si(value: object, unit: str, *, name: str = "value", default_unit: str | None = None) -> float:
    """Convert ``value`` to a float in the SI unit ``unit``.

    Parameters
    ----------
    value
        A string with a unit, such as ``"3.2 mm"``, ``"20 deg"`` or ``"1500 rpm"`` (see the
        module docstring for what is accepted). A plain number is accepted only where it is
        unambiguous: for dimensionless targets (``unit`` ``""``), with ``default_unit``, and
        zero for any target. A dimensional quantity written as a bare number
        (``module = 3.2``: metres or millimetres?) is refused, and so is an angle without an
        angle unit (``"20"`` is not 20 deg) and a frequency where an angular speed is
        expected (``"25 Hz"``: rev/s or rad/s?).
    unit
        The SI unit to convert to, in pint syntax (``"m"``, ``"rad"``, ``"rad/s"``, ``"Pa"``),
        or ``""`` for a plain number.
    name
        The parameter's name, quoted in error messages.
    default_unit
        The unit of a bare number (a CLI option such as ``--rpm 1500``), or ``None`` to
        refuse bare numbers for dimensional targets.

    Returns
    -------
    float
        The value in ``unit``.

    Raises
    ------
    ConfigError
        If the value has no unit where one is needed, cannot be parsed, has incompatible
        dimensions, or is not finite.
    """
    dimensionless = unit in ("", "1", "dimensionless")
    if isinstance(value, bool):
        raise ConfigError(f"{name}={value!r} is not a number")
    if isinstance(value, Real):
        number, given = float(value), ""
    elif isinstance(value, str):
        number, given = parse_quantity(value, name=name)
    else:
        raise ConfigError(f"{name}={value!r} is neither a number nor a quantity string")
    if not math.isfinite(number):
        raise ConfigError(f"{name}={value!r} is not finite")
    if not given and default_unit is not None:
        given = default_unit
    if not given:
        if dimensionless or number == 0.0:
            return number
        hint = _EXAMPLE.get(unit, unit)
        what = "an angle unit" if unit == "rad" else "a unit"
        raise ConfigError(f'{name}={value!r} needs {what}, e.g. "{number:g} {hint}"')
    factor = _fast_factor(given, unit)
    out = _convert_pint(number, given, unit, value=value, name=name) if factor is None else number * factor
    if not math.isfinite(out):
        raise ConfigError(f"{name}={value!r} is not finite in {unit or 'plain numbers'}")
    return out


def _convert_pint(number: float, given: str, unit: str, *, value: object, name: str) -> float:
    """``number`` in the unit ``given`` converted to ``unit`` by pint, with the angle check
    (see :func:`to_si`); the general path, and the reference of the fast one."""
    try:
        units, angle = _unit(given)
        target, target_angle = _unit(unit or "dimensionless")
    except Exception as exc:  # pint raises several unrelated types on unknown names
        raise ConfigError(f"{name}={value!r}: unknown unit {given!r} ({exc})") from None
    try:
        out = float(_registry().Quantity(number, units).to(target).magnitude)
    except Exception as exc:  # DimensionalityError, or an offset unit pint cannot scale
        raise ConfigError(f"{name}={value!r} cannot be converted to {unit or 'a plain number'} ({exc})") from None
    if target_angle > 0 and angle < target_angle and number != 0.0:
        if unit == "rad":
            raise ConfigError(f'{name}={value!r} needs an angle unit, e.g. "{number:g} deg" or "{number:g} rad"')
        raise ConfigError(
            f"{name}={value!r} is a frequency without an angle (pint would read it as rad/s): "
            '"25 Hz" is ambiguous (rev/s or rad/s?); use "1500 rpm" or "157 rad/s" ("25 rps" for rev/s)'
        )
    return out


# a unit to suggest for a bare number, by target unit
_EXAMPLE = {"m": "mm", "rad": "deg", "rad/s": "rpm", "Pa": "GPa", "kg*m**2": "kg*m**2", "N*m": "N*m", "s": "s"}


# (lowest, highest, display unit, SI value of one display unit) of each dimensional input.
# The bounds are generous: they let through any spur gear from watch gears to mill drives and
# stop only typing slips (mm for m, a missing exponent) and values no solver can use.
PLAUSIBLE_RANGES: dict[str, tuple[float, float, str, float]] = {
    # geometry (SpurGear, GearPair): ISO 54 modules run 0.05-100 mm
    "module": (0.05e-3, 100e-3, "mm", 1e-3),
    "face_width": (0.1e-3, 2.0, "mm", 1e-3),
    "bore_radius": (0.05e-3, 5.0, "mm", 1e-3),
    "centre_distance": (1e-3, 20.0, "mm", 1e-3),
    # materials: from engineering polymers (~1 GPa) to cemented carbide (~700 GPa)
    "youngs_modulus": (0.5e9, 1200e9, "GPa", 1e9),
    # 6-DOF model (DynamicsParameters)
    "mass": (1e-6, 1e6, "kg", 1.0),
    "inertia": (1e-12, 1e6, "kg m^2", 1.0),
    "bearing_stiffness": (1e3, 1e15, "N/m", 1.0),  # up to a rigid support in limit studies
    "bearing_damping": (0.0, 1e9, "N s/m", 1.0),
    "coupling_stiffness": (1e-4, 1e10, "N m/rad", 1.0),  # down to a free shaft in limit studies
    "coupling_damping": (0.0, 1e8, "N m s/rad", 1.0),
    "mesh_damping": (0.0, 1e9, "N s/m", 1.0),
    "mesh_damping_ratio": (0.0, 10.0, "", 1.0),
    "torque": (0.0, 1e7, "N m", 1.0),
    # operating point (simulate)
    "speed": (2 * math.pi / 60 * 1e-3, 2 * math.pi / 60 * 2e5, "rpm", 2 * math.pi / 60),
    "duration": (1e-6, 3600.0, "s", 1.0),
    # faults
    "pit_size": (1e-6, 0.1, "mm", 1e-3),
    # crack depths, spall and chip sizes (docs/faults.md): from 1 um to a large module's tooth
    "fault_size": (1e-6, 0.1, "mm", 1e-3),
    # worn-layer depth: from a run-in flank (0.1 um) to heavy abrasive wear (1 mm)
    "wear_depth": (1e-7, 1e-3, "mm", 1e-3),
    # backlash model: total play along the line of action. ANSI/AGMA 2002-B88's minimum
    # backlash is 0.06 mm + 0.0005 a + 0.03 m (ISO/TR 10064-2: 2/3 of it), typically
    # 0.03-0.1 m for spur gears: 0 (anti-backlash) up to ~2x that minimum for the largest
    # ISO 54 module (100 mm, a ~ 5 m: 5.6 mm). Relative to the pair's own module see
    # geardyn.dynamics.nonlinear.check_backlash.
    "backlash": (0.0, 10e-3, "mm", 1e-3),
}


def check_plausible(kind: str, value: float, *, name: str, error: type[Exception] = ParameterError) -> float:
    """Refuse ``value`` (SI) outside the plausible range of ``kind`` for a spur gear.

    Parameters
    ----------
    kind
        A key of :data:`PLAUSIBLE_RANGES` (``"module"``, ``"mass"``, ``"speed"``, ...).
    value
        The value in SI units (m, kg, kg m², N/m, N s/m, N m/rad, N m, rad/s, s, Pa).
    name
        The parameter's name, quoted in the message.
    error
        The exception class raised (a :class:`~geardyn.errors.GeardynError`).

    Returns
    -------
    float
        ``value``, unchanged.

    Raises
    ------
    ParameterError
        (or ``error``) If ``value`` lies below the lowest or above the highest plausible
        value; the message names the bound that was crossed.
    """
    lo, hi, label, scale = PLAUSIBLE_RANGES[kind]
    if lo <= value <= hi:
        return value
    bound, which = (lo, "below the plausible minimum") if value < lo else (hi, "above the plausible maximum")
    shown = f"{value / scale:.6g} {label}".strip()
    raise error(
        f"{name}={shown} is {which} {bound / scale:.6g} {label} for a spur gear "
        f"(plausible range {lo / scale:.6g} to {hi / scale:.6g} {label}; see docs/config.md)".replace("  ", " ")
    )


# values of one A:B:STEP range: more is a mistyped range, not a study (each value is at
# least one run)
MAX_RANGE_COUNT = 10_000


def _decimal(text: str, *, name: str, value: str, grammar: str):
    from decimal import Decimal, InvalidOperation

    try:
        d = Decimal(text.strip())
    except InvalidOperation:
        d = None
    # the float must be finite too: 1e999 is a finite decimal but no float
    if d is None or not d.is_finite() or not _NUMBER_ONLY.fullmatch(text.strip()) or not math.isfinite(float(d)):
        raise ConfigError(f"{name} {value!r} must be {grammar}")
    return d


_NUMBER_ONLY = re.compile(_NUMBER)


def parse_range(text: str, *, name: str = "--rpm-range", unit: str = "rpm", what: str = "speeds",
                max_count: int = MAX_RANGE_COUNT, min_count: int = 1) -> list[float]:
    """The values of a range option ``A:B:STEP``: A, A + STEP, ... up to and including B.

    The one grammar of every range option (``--rpm-range`` of ``sensitivity`` and
    ``frequency-response``). The arithmetic is exact decimal arithmetic on the numbers as
    written, so ``0.1:0.3:0.1`` gives 0.1, 0.2, 0.3 (not 0.30000000000000004), and B is
    included whenever it lies on the grid; each value is then the float nearest to it.
    ``0 < A <= B`` and ``STEP > 0``; A = B is the one value A.

    The values are in the option's own unit (``unit``, e.g. rpm), as written: a boundary
    parser; the caller converts them to SI (``rpm * pi / 30`` rad/s).

    Parameters
    ----------
    text
        The option's value, e.g. ``"500:3000:500"``.
    name
        The option, quoted in messages.
    unit
        The unit of the numbers, named in messages.
    what
        What the values are, for messages (``"speeds"``).
    max_count
        The most values allowed (default :data:`MAX_RANGE_COUNT`).
    min_count
        The fewest values allowed (e.g. 2 for a sweep that needs two speeds).

    Returns
    -------
    list of float
        The values, increasing.

    Raises
    ------
    ConfigError
        Not three decimal numbers separated by ``:``, ``A <= 0``, ``B < A``, ``STEP <= 0``,
        or fewer than ``min_count`` or more than ``max_count`` values.
    """
    grammar = f"A:B:STEP in {unit} with 0 < A <= B and STEP > 0, e.g. 500:3000:500"
    grammar = grammar if unit == "rpm" else grammar.replace(", e.g. 500:3000:500", "")
    parts = str(text).split(":")
    if len(parts) != 3:
        raise ConfigError(f"{name} {text!r} must be {grammar}")
    a, b, step = (_decimal(x, name=name, value=text, grammar=grammar) for x in parts)
    if not (float(a) > 0 and b >= a and float(step) > 0):  # float: 1e-400 > 0 is no float > 0
        raise ConfigError(f"{name} {text!r} must be {grammar}")
    n = (b - a) / step
    if n >= max_count:  # before the exact count: a huge quotient must not be built as an int
        raise ConfigError(f"{name} {text!r} gives more than {max_count} {what} (at most {max_count})")
    count = int((b - a) // step) + 1
    if count < min_count:
        raise ConfigError(f"{name} {text!r} gives {count} value(s); at least {min_count} {what} are needed")
    return [float(a + i * step) for i in range(count)]


def parse_list(text: str, *, name: str, unit: str = "rpm") -> list[float]:
    """The values of a list option ``V[,V...]`` (decimal numbers > 0, in ``unit``), e.g.
    ``--extra-rpm 100,250``; an empty text is no values.

    Parameters
    ----------
    text
        The option's value.
    name
        The option, quoted in messages.
    unit
        The unit of the numbers, named in messages.

    Returns
    -------
    list of float

    Raises
    ------
    ConfigError
        A part that is not a finite decimal number > 0.
    """
    if not str(text).strip():
        return []
    grammar = f"finite numbers > 0 in {unit} separated by commas, e.g. 100,250"
    values = [_decimal(x, name=name, value=text, grammar=grammar) for x in str(text).split(",")]
    if any(float(v) <= 0 for v in values):
        raise ConfigError(f"{name} {text!r} must be {grammar}")
    return [float(v) for v in values]
