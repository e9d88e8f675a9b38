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


# --- the fast path (a table of exact factors) against pint, the reference path ---------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import geardyn.units as units  # noqa: E402

# every (spelling, target) the table answers, and every pair it hands to pint
FAST_PAIRS = [(g, t) for g, (dim, _) in units.FAST_UNITS.items() for t, tdim in units.FAST_TARGETS.items() if dim == tdim]
OTHER_PAIRS = [(g, t) for g in units.FAST_UNITS for t in units.FAST_TARGETS if (g, t) not in FAST_PAIRS]


def _reference(value, unit, monkeypatch, **kwargs):
    """to_si through pint only (the fast table switched off): the value, or the error text."""
    with monkeypatch.context() as m:
        m.setattr(units, "_fast_factor", lambda given, unit: None)
        try:
            return to_si(value, unit, **kwargs)
        except ConfigError as exc:
            return f"ConfigError: {exc}"


def _fast(value, unit, **kwargs):
    try:
        return to_si(value, unit, **kwargs)
    except ConfigError as exc:
        return f"ConfigError: {exc}"


@pytest.mark.parametrize("given_unit, target", FAST_PAIRS)
def test_fast_factor_is_pints_to_the_last_bit(given_unit, target):
    # pint converts by one multiplication with its factor, so 1.0 * factor is that factor
    ureg = units._registry()
    pint_factor = float(ureg.Quantity(1.0, ureg.parse_units(given_unit)).to(target or "dimensionless").magnitude)
    assert units._fast_factor(given_unit, target) == pint_factor
    assert units._fast_factor(given_unit, target).hex() == pint_factor.hex()


@settings(max_examples=60, deadline=None)
@given(x=st.floats(allow_nan=False, allow_infinity=False))
def test_fast_path_gives_pints_float_for_any_magnitude(x, monkeypatch_module):
    # the number is written with repr (round-trips exactly), as a user or a script would
    for given_unit, target in FAST_PAIRS:
        text = f"{x!r} {given_unit}"
        fast, ref = _fast(text, target), _reference(text, target, monkeypatch_module)
        if isinstance(ref, float):
            assert isinstance(fast, float) and fast.hex() == ref.hex(), (text, target, fast, ref)
        else:  # overflow to inf: the same refusal
            assert fast == ref, (text, target)


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as m:
        yield m


@pytest.mark.parametrize("target", sorted(units.FAST_TARGETS))
def test_dimension_mismatches_go_to_pint_with_its_result_and_message(target, monkeypatch):
    # e.g. "2.5 Hz" for rad/s (refused: no angle), "2.5 N m" for N*m/rad (accepted by pint:
    # the radian is dimensionless), "2.5 kg" for m (refused): exactly what pint decides
    others = [g for g, t in OTHER_PAIRS if t == target]
    assert others
    for given_unit in others:
        text = f"2.5 {given_unit}"
        assert _fast(text, target) == _reference(text, target, monkeypatch), text


@pytest.mark.parametrize("value, unit, kwargs", [
    ("25 Hz", "rad/s", {}), ("1500 1/min", "rad/s", {}), ("20", "rad", {}), ("3000", "rad/s", {"default_unit": "rpm"}),
    ("10", "s", {"default_unit": "s"}), ("20", "N*m", {"default_unit": "N*m"}), ("1e999 mm", "m", {}),
    ("1e308 GPa", "Pa", {}), ("3 furlong", "m", {}), ("25%", "", {}), ("0 Hz", "rad/s", {}),
])
def test_cli_style_values_agree_with_pint(value, unit, kwargs, monkeypatch):
    assert _fast(value, unit, **kwargs) == _reference(value, unit, monkeypatch, **kwargs)


def test_every_unit_in_the_presets_is_in_the_fast_table():
    # a preset spelling missing from the table would silently put pint back on the default path
    import tomllib
    from importlib import resources

    seen = set()
    for entry in resources.files("geardyn.presets").iterdir():
        if entry.name.endswith(".toml"):
            doc = tomllib.loads(entry.read_text(encoding="utf-8"))
            for table in doc.values():
                if isinstance(table, dict):
                    for v in table.values():
                        if isinstance(v, str):
                            number, unit_text = parse_quantity(v)
                            seen.add(unit_text)
    assert seen and seen <= set(units.FAST_UNITS), seen - set(units.FAST_UNITS)


# --- the one range grammar (geardyn.units.parse_range), used by every --rpm-range -------------
@pytest.mark.parametrize("text, values", [
    ("500:3000:500", [500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0]),
    ("0.1:0.3:0.1", [0.1, 0.2, 0.3]),  # float steps give 0.30000000000000004 (and may drop B)
    ("3000:3000:500", [3000.0]),  # A = B is one value
    ("100:350:100", [100.0, 200.0, 300.0]),  # B off the grid: the values up to B
    (" 1e3 : 2e3 : 5e2 ", [1000.0, 1500.0, 2000.0]),
])
def test_range_grammar_values(text, values):
    """Exact decimal arithmetic: each value is the float nearest to A + i STEP (compared with
    ==: both sides are the same decimal literal's nearest float)."""
    from geardyn.units import parse_range

    assert parse_range(text) == values


@pytest.mark.parametrize("text, words", [
    ("3000:500:100", "0 < A <= B"), ("0:100:10", "0 < A <= B"), ("100:200:0", "0 < A <= B"),
    ("100:200", "A:B:STEP"), ("a:b:c", "A:B:STEP"), ("nan:1:1", "A:B:STEP"), ("inf:inf:1", "A:B:STEP"),
    ("1e999:1e999:1", "A:B:STEP"),  # a finite decimal but no float
    ("1e-400:1:1", "0 < A <= B"),  # > 0 as a decimal, 0.0 as a float
    ("2*3:10:1", "A:B:STEP"),  # parsed, never evaluated
    ("1:1e9:1", "more than 10000 speeds"), ("1:2:1e-300", "more than 10000 speeds"), ("1:2:1e-9999", "STEP > 0"),
])
def test_range_grammar_refusals(text, words):
    from geardyn.units import parse_range

    with pytest.raises(ConfigError, match=words.replace("*", r"\*")):
        parse_range(text)


def test_range_grammar_counts():
    """The cap is MAX_RANGE_COUNT values (10000: both commands, which had 1e4 and 1e5);
    min_count refuses fewer (frequency-response needs two speeds)."""
    from geardyn.units import MAX_RANGE_COUNT, parse_range

    assert MAX_RANGE_COUNT == 10_000
    assert len(parse_range("1:10000:1")) == 10_000
    with pytest.raises(ConfigError, match="more than 10000"):
        parse_range("1:10001:1")
    with pytest.raises(ConfigError, match="at least 2 speeds"):
        parse_range("3000:3000:500", min_count=2)


def test_list_grammar():
    from geardyn.units import parse_list

    assert parse_list("", name="--extra-rpm") == []
    assert parse_list("100, 0.3", name="--extra-rpm") == [100.0, 0.3]
    for bad in ("inf", "-1", "0", "x", "1,,2", "1e999"):
        with pytest.raises(ConfigError, match="--extra-rpm"):
            parse_list(bad, name="--extra-rpm")
