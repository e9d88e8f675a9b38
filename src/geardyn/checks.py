"""The one number validator of geardyn's dataclasses.

Every constructor that takes a real number checks it with :func:`check_number`: a real
(not a bool, not a string), finite, and optionally > 0 or >= 0. The error class is the
caller's (GeometryError for geometry, ParameterError for model parameters, PitGeometryError
for faults), so that a user's ``except`` still catches the family they expect.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Literal

from geardyn.errors import ParameterError

__all__ = ["check_number"]

_BOUNDS = {"positive": "> 0", "non_negative": ">= 0"}


def check_number(
    name: str,
    value,
    *,
    bound: Literal["finite", "positive", "non_negative"] = "finite",
    unit: str = "",
    error: type[Exception] = ParameterError,
) -> float:
    """``value`` as a float, if it is a finite real number within ``bound``.

    Parameters
    ----------
    name
        The parameter's name, quoted in the message (e.g. ``"pit radius"``).
    value
        The value to check (any unit: the check is unit-free).
    bound
        ``"finite"``, ``"positive"`` (> 0) or ``"non_negative"`` (>= 0).
    unit
        Unit shown after the value in a range error (e.g. ``"m"``), for the reader.
    error
        Exception class raised (a :class:`~geardyn.errors.GeardynError` subclass).

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    error
        A non-real, boolean or non-finite value ("is not a finite number"), or one outside
        ``bound`` ("must be > 0" / "must be >= 0").
    """
    try:
        out = float(value) if isinstance(value, Real) and not isinstance(value, bool) else math.nan
    except OverflowError:  # an int of more than ~309 digits
        out = math.inf
    if not math.isfinite(out):
        shown = repr(value) if len(repr(value)) <= 40 else f"{repr(value)[:20]}... ({len(repr(value))} digits)"
        raise error(f"{name}={shown} is not a finite number")
    if bound == "positive" and not out > 0 or bound == "non_negative" and not out >= 0:
        shown = f"{value!r} {unit}" if unit else f"{value!r}"
        raise error(f"{name}={shown} must be {_BOUNDS[bound]}")
    return out
