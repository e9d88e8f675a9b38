"""Units at the boundary: config files and the CLI accept "3.2 mm", "20 deg", "1500 rpm".

Inside geardyn every number is an SI float (m, rad, s, N, Pa, kg). This module is the only
place that converts; pint is imported lazily so that importing geardyn stays fast.
"""

from __future__ import annotations

import math
from functools import lru_cache
from numbers import Real

from geardyn.errors import ConfigError

__all__ = ["to_si"]


@lru_cache(maxsize=1)
def _registry():
    import pint

    ureg = pint.UnitRegistry()
    return ureg


def to_si(value: object, unit: str, *, name: str = "value") -> float:
    """Convert ``value`` to a float in the SI unit ``unit``.

    Parameters
    ----------
    value
        A string with a unit, such as ``"3.2 mm"``, ``"20 deg"`` or ``"1500 rpm"``. A plain
        number is accepted only where it is unambiguous: for dimensionless targets
        (``unit`` ``""``), and zero for any target. A dimensional quantity written as a bare
        number (``module = 3.2``: metres or millimetres?) is refused, and so is an angle
        without an angle unit (``"20"`` is not 20 deg).
    unit
        The SI unit to convert to, in pint syntax (``"m"``, ``"rad"``, ``"rad/s"``, ``"Pa"``),
        or ``""`` for a plain number.
    name
        The parameter's name, quoted in error messages.

    Raises
    ------
    ConfigError
        If the value has no unit where one is needed, cannot be parsed, has incompatible
        dimensions, or is not finite.
    """
    if isinstance(value, bool):
        raise ConfigError(f"{name}={value!r} is not a number")
    if isinstance(value, Real):
        out = float(value)
        if unit not in ("", "1", "dimensionless") and out != 0.0 and math.isfinite(out):
            raise ConfigError(f'{name}={value!r} needs a unit, e.g. "{value!r} {_EXAMPLE.get(unit, unit)}"')
    elif isinstance(value, str):
        ureg = _registry()
        try:
            q = ureg.Quantity(value.strip())
        except Exception as exc:  # pint raises several unrelated types on bad strings
            raise ConfigError(f"{name}={value!r} is not a quantity pint can read ({exc})") from None
        if unit == "rad" and q.unitless and float(q.magnitude) != 0.0:
            raise ConfigError(f'{name}={value!r} needs an angle unit, e.g. "{value.strip()} deg" or "{value.strip()} rad"')
        try:
            out = float(q.to(unit or "dimensionless").magnitude)
        except Exception as exc:
            raise ConfigError(f"{name}={value!r} cannot be converted to {unit or 'a plain number'} ({exc})") from None
    else:
        raise ConfigError(f"{name}={value!r} is neither a number nor a quantity string")
    if not math.isfinite(out):
        raise ConfigError(f"{name}={value!r} is not finite")
    return out


# a unit to suggest for a bare number, by target unit
_EXAMPLE = {"m": "mm", "rad": "deg", "rad/s": "rpm", "Pa": "GPa", "kg*m**2": "kg*m**2", "N*m": "N*m"}
