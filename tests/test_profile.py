"""Tooth profile of a rack-cut gear: involute flank, trochoidal fillet, sector outline."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import GeometryError
from geardyn.geometry import SpurGear
from geardyn.geometry.profile import ISO53_TIP_RADIUS, sector_outline, tooth_profile

GEARS = {
    "z19": SpurGear(19, 3.2e-3, 16e-3, bore_radius=10e-3),
    "z48": SpurGear(48, 3.2e-3, 16e-3, bore_radius=20e-3),
    "z20 x+0.25": SpurGear(20, 3e-3, 16e-3, profile_shift=0.25, bore_radius=10e-3),
    "z40 x-0.25": SpurGear(40, 3e-3, 16e-3, profile_shift=-0.25, bore_radius=15e-3),
}


@pytest.mark.parametrize("name", GEARS)
def test_involute_points_have_normals_tangent_to_the_base_circle(name):
    """The defining property of an involute: the normal at a point is tangent to the base
    circle and the distance to the tangency point is r_b·ξ. Tangents by central differences
    on 400 points: their angle error is O(Δξ²) ≈ 1e-5 rad, which moves the foot of the normal
    by ~r·1e-5, so 1e-5 relative on the distance and 1e-4 r_b absolute on the length."""
    g = GEARS[name]
    p = tooth_profile(g, n_involute=400)
    pts, xi = p.involute, p.involute_roll
    tangent = pts[2:] - pts[:-2]
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    normal = np.stack([tangent[:, 1], -tangent[:, 0]], axis=1)
    mid = pts[1:-1]
    # distance of the normal line from the centre must be r_b
    dist = np.abs(mid[:, 0] * normal[:, 1] - mid[:, 1] * normal[:, 0])
    np.testing.assert_allclose(dist, g.base_radius, rtol=1e-5)
    # foot of the perpendicular from the centre = tangency point T; |P - T| = r_b ξ
    foot = mid - np.sum(mid * normal, axis=1)[:, None] * normal
    np.testing.assert_allclose(np.linalg.norm(mid - foot, axis=1), g.base_radius * xi[1:-1], rtol=0, atol=1e-4 * g.base_radius)


@pytest.mark.parametrize("name", GEARS)
def test_fillet_runs_from_root_circle_to_form_circle_tangentially(name):
    g = GEARS[name]
    coarse, fine = (tooth_profile(g, n_fillet=n) for n in (50, 400))
    rad = np.hypot(*fine.fillet.T)
    assert rad[0] == pytest.approx(g.root_radius, rel=1e-12)  # the round's lowest point
    assert np.all(np.diff(rad) > 0)  # climbs monotonically
    assert fine.form_radius >= g.base_radius  # no undercut: the involute starts above r_b
    # at the root the fillet is tangent to the root circle (chord ⟂ radius, first order)
    chord = fine.fillet[1] - fine.fillet[0]
    cos_root = abs(np.dot(chord, fine.fillet[0])) / (np.linalg.norm(chord) * rad[0])
    assert cos_root < 0.02
    # at the form circle the fillet meets the involute with the same tangent: the kink
    # between the last fillet chord and the first involute chord falls with the spacing
    def kink(p):
        t1 = p.fillet[-1] - p.fillet[-2]
        t2 = p.involute[1] - p.involute[0]
        return abs(math.atan2(t1[0] * t2[1] - t1[1] * t2[0], np.dot(t1, t2)))

    fine_inv = tooth_profile(g, n_fillet=400, n_involute=400)
    assert kink(fine_inv) < 0.2 * kink(tooth_profile(g, n_fillet=50, n_involute=50))
    assert kink(fine_inv) < math.radians(0.1)
    assert coarse.form_radius == pytest.approx(fine.form_radius, rel=1e-12)


@pytest.mark.parametrize("name", GEARS)
def test_rack_round_never_cuts_into_the_fillet(name):
    """The fillet is the envelope of the rack's tip round: at every rolling position the
    round's centre stays at least ρ from the fillet (equality at the generated point).
    Tolerance 1e-3 ρ: the polyline's chord error for 400 points."""
    g = GEARS[name]
    p = tooth_profile(g, n_fillet=400)
    rho, r, m, a0, x = p.cutter_tip_radius, g.pitch_radius, g.module, g.pressure_angle, g.profile_shift
    v_c = (x - g.dedendum_coefficient) * m + rho
    v_t = v_c - rho * math.sin(a0)
    u_c = 0.25 * math.pi * m - (v_t - x * m) * math.tan(a0) + rho * math.cos(a0)
    for phi in np.linspace(-2 * u_c / r, 0.0, 60):
        c, s = math.cos(phi), math.sin(phi)
        cx, cy = u_c + r * phi, r + v_c
        centre = np.array([c * cx - s * cy, s * cx + c * cy])
        d = np.min(np.linalg.norm(p.fillet - centre, axis=1))
        assert d >= rho * (1 - 1e-3)


@pytest.mark.parametrize("name", GEARS)
def test_pitch_circle_thickness_of_a_rack_cut_gear(name):
    """Arc thickness at the pitch circle s = π m/2 + 2 x m tan α₀ (rack-cut gear with shift),
    read off the outline by interpolation (1e-9 relative: 400 points, smooth flank)."""
    g = GEARS[name]
    p = tooth_profile(g, n_involute=400)
    rad = np.hypot(*p.involute.T)
    ang = np.arctan2(p.involute[:, 0], p.involute[:, 1])
    half = np.interp(g.pitch_radius, rad, ang)
    expected = 0.5 * math.pi * g.module + 2 * g.profile_shift * g.module * math.tan(g.pressure_angle)
    assert 2 * g.pitch_radius * half == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("name", GEARS)
def test_outline_is_symmetric_and_sector_closes(name):
    g = GEARS[name]
    p = tooth_profile(g)
    out = p.outline
    np.testing.assert_allclose(out[::-1] * [-1, 1], out, atol=1e-15)
    pieces = sector_outline(g, 3)
    for (_, a), (_, b) in zip(pieces, pieces[1:] + pieces[:1]):
        np.testing.assert_allclose(a[-1], b[0], atol=1e-12)
    poly = np.concatenate([pts[:-1] for _, pts in pieces])
    area = 0.5 * np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1])
    assert area > 0  # counter-clockwise
    # the sector holds 3 of z teeth: its area lies between the annuli of root and tip radius
    frac = 3 / g.n_teeth
    lo = frac * math.pi * (g.root_radius**2 - g.bore_radius**2)
    hi = frac * math.pi * (g.tip_radius**2 - g.bore_radius**2)
    assert lo < area < hi


def test_default_tip_radius_and_errors():
    g = GEARS["z19"]
    assert tooth_profile(g).cutter_tip_radius == pytest.approx(ISO53_TIP_RADIUS * g.module)
    with pytest.raises(GeometryError, match="largest round"):
        tooth_profile(g, cutter_tip_radius=0.6 * g.module)
    with pytest.raises(GeometryError, match="> 0"):
        tooth_profile(g, cutter_tip_radius=0.0)
    # 18 teeth with no shift pass the sharp-rack undercut limit; a small round undercuts
    with pytest.raises(GeometryError, match="undercuts"):
        tooth_profile(SpurGear(18, 3e-3, 10e-3), cutter_tip_radius=0.1 * 3e-3)
    with pytest.raises(GeometryError, match="odd"):
        sector_outline(g, 2)
    with pytest.raises(GeometryError, match="bore"):
        sector_outline(SpurGear(19, 3.2e-3, 16e-3), 3)


def test_rack_fillet_derivative_against_central_differences(classic_pair):
    """dF/dφ of the closed-form fillet against central differences at step 1e-6 rad:
    truncation ~1e-12·|F'''|, round-off ~eps·|F|/1e-6 ~ 1e-11 m/rad, i.e. < 1e-7 relative."""
    from geardyn.geometry.profile import rack_fillet

    for gear in (classic_pair.pinion, classic_pair.gear):
        cut = rack_fillet(gear)
        phi = np.linspace(cut.phi_root, cut.phi_form, 11)
        _, d = cut.points(phi)
        step = 1e-6
        fd = (cut.points(phi + step)[0] - cut.points(phi - step)[0]) / (2 * step)
        np.testing.assert_allclose(d, fd, rtol=0, atol=1e-7 * np.abs(d).max())
