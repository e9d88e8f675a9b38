"""ISO 6336-1 method B stiffness: coefficients, factors and units."""

from __future__ import annotations

import math

import pytest

from geardyn.errors import GeometryError
from geardyn.geometry import GearPair, SpurGear
from geardyn.stiffness.iso6336 import iso6336_stiffness


def test_classic_pair_by_hand(classic_pair):
    # hand evaluation of ISO 6336-1 clause 9 for 19/48, x = 0: q' = C1 + C2/19 + C3/48
    q = 0.04723 + 0.15551 / 19 + 0.25791 / 48
    c_b = (1 + 0.5 * (1.2 - 1.25)) * 1.0  # alpha_n = 20 deg
    c_single = (1 / q) * 0.8 * 1.0 * c_b * (2.068e11 / 2.06e11)
    c_mesh = c_single * (0.75 * classic_pair.contact_ratio + 0.25)
    iso = iso6336_stiffness(classic_pair)
    assert iso.factors["C_B"] == pytest.approx(0.975, rel=1e-15)
    assert iso.single_per_width == pytest.approx(c_single, rel=1e-14)
    assert iso.mesh_per_width == pytest.approx(c_mesh, rel=1e-14)
    # N/(mm um) per mm of width -> N/m: x b[mm] x 1e6
    assert iso.mesh == pytest.approx(c_mesh * 16 * 1e6, rel=1e-14)
    # method C typical values c' ~ 14, c_gamma ~ 20 N/(mm um) [R]: same order
    assert 10 < iso.single_per_width < 18 and 14 < iso.mesh_per_width < 26


def test_low_contact_ratio_factor_and_load():
    pair = GearPair(
        SpurGear(20, 1e-3, 1e-2, addendum_coefficient=0.7), SpurGear(20, 1e-3, 1e-2, addendum_coefficient=0.7)
    )
    assert pair.contact_ratio < 1.2
    iso = iso6336_stiffness(pair)
    assert iso.mesh_per_width == pytest.approx(iso.single_per_width * (0.75 * pair.contact_ratio + 0.25) * 0.9)
    # below 100 N/mm line load: c' x (F/b / 100)^0.25
    low = iso6336_stiffness(pair, line_load=50e3)
    assert low.single_per_width == pytest.approx(iso.single_per_width * 0.5**0.25, rel=1e-14)
    assert iso6336_stiffness(pair, line_load=200e3).single_per_width == pytest.approx(iso.single_per_width)


def test_range_guard():
    pair = GearPair(SpurGear(20, 1e-3, 1e-2, profile_shift=0.0), SpurGear(40, 1e-3, 1e-2, profile_shift=0.3))
    with pytest.raises(GeometryError, match="x1 >= x2"):
        iso6336_stiffness(pair)


def test_pressure_angle_factor():
    deg = math.pi / 180
    pair = GearPair(SpurGear(30, 1e-3, 1e-2, pressure_angle=25 * deg), SpurGear(30, 1e-3, 1e-2, pressure_angle=25 * deg))
    assert iso6336_stiffness(pair).factors["C_B"] == pytest.approx(0.975 * (1 - 0.02 * (20 - 25)), rel=1e-14)
