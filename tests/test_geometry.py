"""Involute geometry: derived radii and angles, kinematics, and one test per validation error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import GeometryError
from geardyn.geometry import GearPair, SpurGear, involute

DEG = math.pi / 180.0


def gear(z, m=1e-3, b=1e-2, **kw):
    return SpurGear(z, m, b, **kw)


def test_classic_contact_ratio(classic_pair):
    # eps_alpha = 1.6456 for the standard 19/48 pair (the literature value, 4 digits quoted)
    assert classic_pair.contact_ratio == pytest.approx(1.6456, abs=5e-5)


def test_contact_ratio_closed_form():
    # textbook closed form for standard centre distance; exact algebra, so round-off tolerance
    p, g = gear(23), gear(57)
    pair = GearPair(p, g)
    a = pair.operating_centre_distance
    eps = (
        math.sqrt(p.tip_radius**2 - p.base_radius**2)
        + math.sqrt(g.tip_radius**2 - g.base_radius**2)
        - a * math.sin(20 * DEG)
    ) / (math.pi * 1e-3 * math.cos(20 * DEG))
    assert pair.contact_ratio == pytest.approx(eps, rel=1e-13)


def test_radii_and_half_angle():
    g = gear(19, m=3.2e-3)
    assert g.pitch_radius == pytest.approx(30.4e-3, rel=1e-15)
    assert g.base_radius == pytest.approx(30.4e-3 * math.cos(20 * DEG), rel=1e-15)
    assert g.tip_radius == pytest.approx(33.6e-3, rel=1e-15)
    assert g.root_radius == pytest.approx(26.4e-3, rel=1e-15)
    # Tian (2004): alpha2 = pi/(2N) + inv(alpha0)
    assert g.base_half_angle == pytest.approx(math.pi / 38 + math.tan(20 * DEG) - 20 * DEG, rel=1e-15)
    # the involute's half angle at the base circle is alpha2 itself
    assert float(g.half_angle_at(g.base_radius)) == pytest.approx(g.base_half_angle, rel=1e-15)


@pytest.mark.parametrize("z", [19, 30, 41, 42, 48, 80])
def test_root_section_is_height_origin(z):
    # the lower end of the involute (base circle or alpha5 on the root circle) is consistent:
    # its radius r_b sqrt(1 + (alpha2 - alpha)^2) equals max(r_b, r_f) (a public alpha5 solver has a
    # sign bug that this catches) and heights start at 0 on the root
    g = gear(z)
    a = g.root_param
    radius = g.base_radius * math.sqrt(1 + (g.base_half_angle - a) ** 2)
    assert radius == pytest.approx(g.form_radius, rel=1e-13)
    if not g.root_straight:
        assert float(g.height_of_param(a)) == pytest.approx(0.0, abs=1e-15)
    # N < 41.45 has the root circle below the base circle for 20 deg standard teeth (§1.3)
    assert g.root_straight == (z < 2 * 1.25 / (1 - math.cos(20 * DEG)))


def test_height_param_roundtrip():
    g = gear(25)
    alpha = np.linspace(g.param_of_roll(g.tip_roll_angle), g.root_param, 50)
    x = g.height_of_param(alpha)
    assert np.all(np.diff(x) < 0)  # height falls as alpha rises towards the root
    back = g.param_of_height(x)
    # forward error at round-off of the height (~1e-18 m on a 2 mm tooth)
    np.testing.assert_allclose(g.height_of_param(back), x, rtol=0, atol=1e-17)
    # the parameter itself is ill-conditioned only at the base circle, where dx/dα = 0 and a
    # height error e gives an α error sqrt(2e / (r_b cos α₂)) ~ 1e-8; elsewhere round-off
    np.testing.assert_allclose(back[:-1], alpha[:-1], rtol=0, atol=1e-12)


def test_kinematics_start_and_end_on_tip_circles(classic_pair):
    pair = classic_pair
    s0 = pair.contact_position(0.0)
    s1 = pair.contact_position(pair.contact_angle)
    # contact starts where the gear's tip circle crosses the line of action ...
    assert pair.gear.radius_of_roll(pair.gear_roll(s0)) == pytest.approx(pair.gear.tip_radius, rel=1e-13)
    # ... and ends where the pinion's tip circle does
    assert pair.pinion.radius_of_roll(pair.pinion_roll(s1)) == pytest.approx(pair.pinion.tip_radius, rel=1e-13)
    # the pinion roll angle is linear in rotation with unit slope
    phi = np.linspace(0, pair.contact_angle, 7)
    np.testing.assert_allclose(np.diff(pair.pinion_roll(pair.contact_position(phi))), np.diff(phi), rtol=1e-12)


def test_profile_shift_centre_distance():
    p, g = gear(20, profile_shift=0.3), gear(40, profile_shift=0.1)
    pair = GearPair(p, g)
    a_w = pair.tight_mesh_pressure_angle
    assert float(involute(a_w)) == pytest.approx(
        float(involute(20 * DEG)) + 2 * math.tan(20 * DEG) * 0.4 / 60, rel=1e-12
    )
    assert pair.operating_centre_distance > pair.standard_centre_distance
    assert pair.operating_pressure_angle == pytest.approx(a_w, rel=1e-12)


# --- one test per validation error ---------------------------------------------------------------

@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n_teeth=19.0, module=1e-3, face_width=1e-2), "not an integer"),
        (dict(n_teeth=4, module=1e-3, face_width=1e-2), "must be >= 5"),
        (dict(n_teeth=19, module=0.0, face_width=1e-2), "module=0.0 must be > 0"),
        (dict(n_teeth=19, module=float("nan"), face_width=1e-2), "module=nan is not a finite"),
        (dict(n_teeth=19, module=1e-3, face_width=-1.0), "face_width=-1.0 must be > 0"),
        (dict(n_teeth=19, module=1e-3, face_width=1e-2, pressure_angle=50 * DEG), "must be < 45 deg"),
        (dict(n_teeth=19, module=1e-3, face_width=1e-2, poisson_ratio=0.5), "poisson_ratio"),
        (dict(n_teeth=19, module=1e-3, face_width=1e-2, youngs_modulus=float("inf")), "youngs_modulus"),
        (dict(n_teeth=19, module=1e-3, face_width=1e-2, profile_shift=float("nan")), "profile_shift"),
        (dict(n_teeth=12, module=1e-3, face_width=1e-2), "undercut"),
        (dict(n_teeth=20, module=1e-3, face_width=1e-2, profile_shift=1.3), "pointed"),
        (dict(n_teeth=20, module=1e-3, face_width=1e-2, bore_radius=9e-3), "bore_radius"),
        (dict(n_teeth=20, module=1e-3, face_width=1e-2, dedendum_coefficient=11.0), "root radius"),
    ],
)
def test_gear_validation(kwargs, match):
    with pytest.raises(GeometryError, match=match):
        SpurGear(**kwargs)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: GearPair(gear(20), gear(20, m=1.1e-3)), "modules do not match"),
        (lambda: GearPair(gear(20), gear(20, pressure_angle=25 * DEG)), "pressure angles do not match"),
        (lambda: GearPair(gear(20), gear(30), centre_distance=24.9e-3), "below the tight-mesh"),
        (lambda: GearPair(gear(20), gear(30), centre_distance=float("nan")), "centre_distance"),
        (
            lambda: GearPair(gear(20, addendum_coefficient=0.5), gear(20, addendum_coefficient=0.5)),
            "contact ratio",
        ),
        (lambda: GearPair(gear(20, dedendum_coefficient=0.9), gear(20)), "reaches the pinion root"),
        (lambda: GearPair(gear(18), gear(100, addendum_coefficient=1.2)), "interference point T1"),
        # beyond r_a1 + r_a2 = 27 mm the tips never meet; at 26 mm eps_alpha = 0.73, blamed on the distance
        (lambda: GearPair(gear(20), gear(30), centre_distance=40e-3), "keeps the tip circles apart"),
        (lambda: GearPair(gear(20), gear(30), centre_distance=26e-3),
         r"centre_distance=26 mm \(tight mesh 25 mm\): contact ratio"),
    ],
)
def test_pair_validation(make, match):
    with pytest.raises(GeometryError, match=match):
        make()


def test_errors_are_value_errors():
    # the hierarchy inherits from builtins (STYLE.md): callers may catch ValueError
    with pytest.raises(ValueError):
        SpurGear(4, 1e-3, 1e-2)


def test_frozen_and_replace():
    import dataclasses

    g = gear(19)
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.n_teeth = 20
    g2 = dataclasses.replace(g, n_teeth=20)
    assert g2.n_teeth == 20 and g.n_teeth == 19
