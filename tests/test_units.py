"""Units at the boundary (pint): strings with units convert to SI floats, bad ones fail clearly."""

from __future__ import annotations

import math

import pytest

from geardyn.errors import ConfigError
from geardyn.units import to_si


@pytest.mark.parametrize(
    "value, unit, expected",
    [
        ("3.2 mm", "m", 3.2e-3),
        ("20 deg", "rad", math.radians(20)),
        ("1500 rpm", "rad/s", 1500 * 2 * math.pi / 60),
        ("206.8 GPa", "Pa", 206.8e9),
        ("0.3", "", 0.3),
        (0.3, "", 0.3),  # plain numbers where the target is dimensionless
        (0, "m", 0.0),  # zero needs no unit
        ("0.35 rad", "rad", 0.35),
        ("4.4e4 N*m/rad", "N*m/rad", 4.4e4),
    ],
)
def test_conversions(value, unit, expected):
    assert to_si(value, unit) == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize(
    "value, unit, match",
    [
        ("3.2", "m", "cannot be converted"),
        (3.2, "m", 'needs a unit, e.g. "3.2 mm"'),  # metres or millimetres? refuse
        ("20", "rad", "needs an angle unit"),  # 20 rad would be silently wrong
        ("3 kg", "m", "cannot be converted"),
        ("abc", "m", "not a quantity"),
        ("nan mm", "m", "not finite"),
        (True, "m", "not a number"),
        ([1], "m", "neither a number"),
    ],
)
def test_bad_values(value, unit, match):
    with pytest.raises(ConfigError, match=match):
        to_si(value, unit, name="x")
