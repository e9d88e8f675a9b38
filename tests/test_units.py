"""Units at the boundary (pint): strings with units convert to SI floats, bad ones fail clearly.

Quantities are parsed, never evaluated (issue 8): a number, then a plain unit; pint only
converts the unit. Every refusal below used to be accepted, misread or hang.
"""

from __future__ import annotations

import math

import pytest

from geardyn.errors import ConfigError, ParameterError
from geardyn.units import PLAUSIBLE_RANGES, check_plausible, parse_quantity, to_si


@pytest.mark.parametrize(
    "value, unit, expected",
    [
        ("3.2 mm", "m", 3.2e-3),
        ("3.2mm", "m", 3.2e-3),
        ("20 deg", "rad", math.radians(20)),
        ("1500 rpm", "rad/s", 1500 * 2 * math.pi / 60),
        ("25 rps", "rad/s", 25 * 2 * math.pi),
        ("206.8 GPa", "Pa", 206.8e9),
        ("0.3", "", 0.3),
        ("25%", "", 0.25),
        (0.3, "", 0.3),  # plain numbers where the target is dimensionless
        (0, "m", 0.0),  # zero needs no unit
        ("0.35 rad", "rad", 0.35),
        ("4.4e4 N*m/rad", "N*m/rad", 4.4e4),
        ("4.4e4 N m/rad", "N*m/rad", 4.4e4),
        ("4.3659e-4 kg m^2", "kg*m**2", 4.3659e-4),
        ("8.36e-3 kg*m**2", "kg*m**2", 8.36e-3),
        ("5e5 N m s/rad", "N*m*s/rad", 5e5),
        ("-.5 ms", "s", -5e-4),
    ],
)
def test_conversions(value, unit, expected):
    # pint's unit factors are exact decimal ratios: agreement to a few ulp
    assert to_si(value, unit) == pytest.approx(expected, rel=1e-14)


def test_default_unit_applies_to_bare_numbers_only():
    assert to_si("1000", "rad/s", default_unit="rpm") == pytest.approx(1000 * math.pi / 30, rel=1e-14)
    assert to_si("157 rad/s", "rad/s", default_unit="rpm") == pytest.approx(157.0, rel=1e-14)


@pytest.mark.parametrize(
    "value, unit, match",
    [
        ("3.2", "m", 'needs a unit, e.g. "3.2 mm"'),
        (3.2, "m", 'needs a unit, e.g. "3.2 mm"'),  # metres or millimetres? refuse
        ("20", "rad", "needs an angle unit"),  # 20 rad would be silently wrong
        ("3 kg", "m", "cannot be converted"),
        ("abc", "m", "not a quantity"),
        ("nan mm", "m", "not a quantity"),
        ("1e999 mm", "m", "not finite"),
        (True, "m", "not a number"),
        ([1], "m", "neither a number"),
        # misread before: a comma decimal as 32 mm, a unit alone as 1 unit
        ("3,2 mm", "m", "not a quantity"),
        ("mm", "m", "not a quantity"),
        ("\N{TOOTH} mm", "m", "not a quantity"),
        # hung for minutes before: pint evaluated the powers
        ("9**9**9 mm", "m", "expressions are not evaluated"),
        ("10**10**10", "rad/s", "expressions are not evaluated"),
        ("9**9**9 s", "s", "expressions are not evaluated"),
        ("2*3 mm", "m", "not a quantity"),
        ("3.2 mm)", "m", "not a quantity"),
        ("3.2 furlongs_of_doom", "m", "unknown unit"),
        ("x" * 1000, "m", "at most 100"),
        # pint reads Hz as 1/s, which to("rad/s") takes as rad/s (25 Hz -> 238.7 rpm)
        ("25 Hz", "rad/s", '"25 Hz" is ambiguous'),
        ("1500 1/min", "rad/s", "frequency without an angle"),
    ],
)
def test_bad_values(value, unit, match):
    with pytest.raises(ConfigError, match=match):
        to_si(value, unit, name="x")


def test_parse_quantity_splits_number_and_unit():
    assert parse_quantity(" 1.5e3  N m/rad ") == (1.5e3, "N m/rad")
    assert parse_quantity("7") == (7.0, "")


@pytest.mark.parametrize("kind", sorted(PLAUSIBLE_RANGES))
def test_plausible_ranges_name_the_bound(kind):
    lo, hi, label, scale = PLAUSIBLE_RANGES[kind]
    assert check_plausible(kind, 0.5 * (lo + hi), name=kind) == 0.5 * (lo + hi)
    with pytest.raises(ParameterError, match="above the plausible maximum"):
        check_plausible(kind, hi * 10 + 1, name=kind)
    if lo > 0:
        with pytest.raises(ParameterError, match="below the plausible minimum"):
            check_plausible(kind, lo / 10, name=kind)
