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
        A plain number (taken to be in ``unit`` already) or a string with a unit, such as
        ``"3.2 mm"``, ``"20 deg"`` or ``"1500 rpm"``.
    unit
        The SI unit to convert to, in pint syntax (``"m"``, ``"rad"``, ``"rad/s"``, ``"Pa"``).
    name
        The parameter's name, quoted in error messages.

    Raises
    ------
    ConfigError
        If the string cannot be parsed, has incompatible dimensions, or is not finite.
    """
    if isinstance(value, bool):
        raise ConfigError(f"{name}={value!r} is not a number")
    if isinstance(value, Real):
        out = float(value)
    elif isinstance(value, str):
        ureg = _registry()
        try:
            q = ureg.Quantity(value.strip())
        except Exception as exc:  # pint raises several unrelated types on bad strings
            raise ConfigError(f"{name}={value!r} is not a quantity pint can read ({exc})") from None
        try:
            out = float(q.to(unit or "dimensionless").magnitude)
        except Exception as exc:
            raise ConfigError(f"{name}={value!r} cannot be converted to {unit or 'a plain number'} ({exc})") from None
    else:
        raise ConfigError(f"{name}={value!r} is neither a number nor a quantity string")
    if not math.isfinite(out):
        raise ConfigError(f"{name}={value!r} is not finite")
    return out
