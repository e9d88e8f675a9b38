"""The Pit fault: section loss, an independent check of ΔI, conversions, layouts, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import PitGeometryError
from geardyn.stiffness.faults import ToothFault, section_properties
from geardyn.stiffness.faults.pits import (
    Pit,
    active_band,
    height_of_mesh_phase,
    mesh_phase_of_height,
    on_teeth,
    pit_grid,
    pit_row,
    random_pits,
    validate_pits,
)


def test_pit_is_a_tooth_fault():
    assert isinstance(Pit("pinion", 0, 4e-3, 8e-3, 1e-3, 0.5e-3), ToothFault)


def test_section_loss_formulas():
    # the strip y in [h - d, h] of chord width dL: closed forms of its moments
    p = Pit("pinion", 0, 4e-3, 8e-3, 1e-3, 0.3e-3)
    x = np.array([2.9e-3, 3.0e-3, 3.5e-3, 4.0e-3, 4.7e-3, 5.0e-3, 5.1e-3])
    h = np.full(x.shape, 2.0e-3)
    loss = p.section_loss(None, x, h)
    dl = 2 * np.sqrt(np.maximum(1e-6 - (x - 4e-3) ** 2, 0))
    np.testing.assert_allclose(loss.width, dl, rtol=1e-15, atol=0)
    np.testing.assert_allclose(loss.area, dl * 0.3e-3, rtol=1e-15, atol=0)
    e = 2.0e-3 - 0.15e-3
    np.testing.assert_allclose(loss.first_moment, dl * 0.3e-3 * e, rtol=1e-14, atol=0)
    np.testing.assert_allclose(loss.second_moment, dl * 0.3e-3**3 / 12 + dl * 0.3e-3 * e**2, rtol=1e-14, atol=0)
    assert loss.width[0] == 0 and loss.width[-1] == 0  # outside |x - u| <= r
    np.testing.assert_allclose(p.breakpoints(None), [3e-3, 5e-3], rtol=1e-15)


def _overlap(centres, step, lo, hi):
    """Fraction of each cell [c - step/2, c + step/2] inside [lo, hi]."""
    a = np.maximum(centres - step / 2, lo)
    b = np.minimum(centres + step / 2, hi)
    return np.clip(b - a, 0.0, None) / step


def _grid_section(h, width, chord, z_c, depth, n_y, n_z):
    """Area and centroidal second moment of the pitted rectangle, summed over a fine grid.

    Each cell of the n_y x n_z grid over the 2h x L section counts with the fraction of it
    left after cutting out the pit's strip (y in [h - depth, h], |z - z_c| <= chord/2),
    placed at the cell centre. The grid is not aligned with the cut. Returns the area, the
    second moment about the section's own centroid, and a bound on the latter's error:
    a point within dy/2 of its cell centre changes (y - ybar)^2 by at most
    2h dy + dy^2/4, which matters only in the cells the cut's edge y = h - depth crosses
    (elsewhere the cell is symmetric in y about its centre and the first-order term cancels,
    leaving dy^2/12 per unit area over the whole section).
    """
    dy, dz = 2 * h / n_y, width / n_z
    y = -h + (np.arange(n_y) + 0.5) * dy
    z = (np.arange(n_z) + 0.5) * dz
    cut = _overlap(y, dy, h - depth, h)[:, None] * _overlap(z, dz, z_c - chord / 2, z_c + chord / 2)[None, :]
    keep = (1.0 - cut) * dy * dz
    area = np.sum(keep)
    ybar = np.sum(keep * y[:, None]) / area
    inertia = np.sum(keep * (y[:, None] - ybar) ** 2)
    edge_cells = (chord / dz + 2) * 1  # one row of cells straddles y = h - depth
    bound = edge_cells * dy * dz * (2 * h * dy + dy * dy / 4) + area * dy * dy / 12
    return area, inertia, bound


@pytest.mark.parametrize(
    "h, x, depth",
    [(2.0e-3, 4.0e-3, 0.3e-3), (1.2e-3, 4.6e-3, 0.8e-3), (2.5e-3, 3.2e-3, 0.1e-3)],
)
def test_second_moment_against_a_sampled_section(h, x, depth):
    # independent check of dI: integrate the second moment of the sampled 2h x L section with
    # the pit's strip cut out, about the section's own centroid, and compare with
    # section_properties fed by Pit.section_loss (the corrected Eq. 12)
    width = 16e-3
    pit = Pit("pinion", 0, 4.0e-3, 7.1e-3, 1.0e-3, depth)
    loss = pit.section_loss(None, np.array([x]), np.array([h]))
    area, inertia = section_properties(np.array([h]), width, loss)
    chord = float(loss.width[0])
    a_grid, i_grid, bound = _grid_section(h, width, chord, 7.1e-3, depth, 1001, 1203)
    # the area sum is exact up to round-off (cell fractions are exact, area is linear)
    assert a_grid == pytest.approx(area[0], rel=1e-12)
    assert abs(inertia[0] - i_grid) <= bound
    # the check resolves the pit: the bound is small against the lost second moment
    i0 = (2 / 3) * h**3 * width
    assert bound < 1e-3 * (i0 - inertia[0])


def test_corrected_eq12_closed_form_and_the_printed_one_disagrees():
    # corrected (erratum 8): dI = dL d^3/12 + dA A0 e^2/(A0 - dA); the seed prints
    # (A0 dA e)^2/(A0 - dA), which is m^10/m^2 = m^8, not a second moment (m^4)
    h, width, depth = 2.0e-3, 16e-3, 0.4e-3
    pit = Pit("pinion", 0, 4.0e-3, 8e-3, 1.0e-3, depth)
    x = np.array([4.3e-3])
    loss = pit.section_loss(None, x, np.array([h]))
    area, inertia = section_properties(np.array([h]), width, loss)
    a0, i0 = 2 * h * width, (2 / 3) * h**3 * width
    dl, da, e = loss.width[0], loss.area[0], h - depth / 2
    corrected = dl * depth**3 / 12 + da * a0 * e**2 / (a0 - da)
    np.testing.assert_allclose(i0 - inertia[0], corrected, rtol=1e-12)
    printed = dl * depth**3 / 12 + (a0 * da * e) ** 2 / (a0 - da)
    assert abs(printed - corrected) > 0.5 * corrected
    np.testing.assert_allclose(area[0], a0 - da, rtol=1e-15)


def test_depth_zero_is_no_pit():
    p = Pit("pinion", 0, 4e-3, 8e-3, 1e-3, 0.0)
    loss = p.section_loss(None, np.linspace(3e-3, 5e-3, 11), np.full(11, 2e-3))
    for arr in (loss.width, loss.area, loss.first_moment, loss.second_moment):
        assert np.all(arr == 0.0)


# --- conversions -----------------------------------------------------------------------------
@pytest.mark.parametrize("side", ["pinion", "gear"])
def test_radius_roll_phase_round_trips(classic_pair, side):
    g = classic_pair.pinion if side == "pinion" else classic_pair.gear
    lo, hi = active_band(classic_pair, gear=side)
    r_c = 0.5 * (g.radius_of_roll(g.roll_of_radius(g.form_radius)) + g.tip_radius)
    p = Pit.at_radius(classic_pair, r_c, gear=side, radius=0.3e-3, depth=0.1e-3)
    assert p.centre_radius(classic_pair) == pytest.approx(r_c, rel=1e-12)
    q = Pit.at_roll(classic_pair, p.centre_roll(g), gear=side, radius=0.3e-3, depth=0.1e-3)
    assert q.height == pytest.approx(p.height, rel=1e-12)
    for phase in (0.0, 0.3, 0.77, 1.0):
        x = height_of_mesh_phase(classic_pair, phase, gear=side)
        assert mesh_phase_of_height(classic_pair, x, gear=side) == pytest.approx(phase, abs=1e-10)
        assert Pit.at_phase(classic_pair, phase, gear=side, radius=1e-4, depth=1e-5).mesh_phase(classic_pair) == pytest.approx(phase, abs=1e-10)
    # the pinion is touched from its active-profile start (phase 0) up to its tip (phase 1);
    # the driven gear from its tip (phase 0) down to its active-profile start (phase 1)
    ends = (0.0, 1.0) if side == "pinion" else (1.0, 0.0)
    assert mesh_phase_of_height(classic_pair, lo, gear=side) == pytest.approx(ends[0], abs=1e-9)
    assert mesh_phase_of_height(classic_pair, hi, gear=side) == pytest.approx(ends[1], abs=1e-9)


def test_pitch_point_phase(classic_pair):
    # the pitch point lies at (s_pitch - s_start)/g_alpha of the window on both gears
    p = classic_pair
    expected = (p.pitch_point - p.contact_start) / p.contact_length
    xi = p.pinion_roll(p.pitch_point)
    x = float(p.pinion.height_of_param(p.pinion.param_of_roll(xi)))
    assert mesh_phase_of_height(p, x) == pytest.approx(expected, abs=1e-12)
    xi2 = p.gear_roll(p.pitch_point)
    x2 = float(p.gear.height_of_param(p.gear.param_of_roll(xi2)))
    assert mesh_phase_of_height(p, x2, gear="gear") == pytest.approx(expected, abs=1e-12)


# --- layouts ---------------------------------------------------------------------------------
def test_row_spreads_across_the_face(classic_pair):
    row = pit_row(classic_pair, height=4e-3, n_pits=4, radius=1e-3, depth=0.3e-3)
    np.testing.assert_allclose([p.z for p in row], [2e-3, 6e-3, 10e-3, 14e-3], rtol=1e-14)
    with pytest.raises(PitGeometryError, match="exceeds the face share"):
        pit_row(classic_pair, height=4e-3, n_pits=9, radius=1e-3, depth=0.3e-3)


def test_grid_and_teeth(classic_pair):
    grid = pit_grid(classic_pair, heights=[3.2e-3, 5.2e-3], n_pits=[3, 4], radius=[0.7e-3, 0.9e-3], depth=0.2e-3)
    assert len(grid) == 7
    many = on_teeth(grid, [0, 1, 2], classic_pair)
    assert sorted({p.tooth for p in many}) == [0, 1, 2] and len(many) == 21
    with pytest.raises(PitGeometryError, match="3 values for 2 rows"):
        pit_grid(classic_pair, heights=[3.2e-3, 5.2e-3], n_pits=[3, 4, 5], radius=0.7e-3, depth=0.2e-3)


def test_random_layout_is_seeded_and_valid(classic_pair):
    a = random_pits(classic_pair, n_pits=12, radius=(0.2e-3, 0.6e-3), depth=(0.05e-3, 0.3e-3), teeth=(0, 1), seed=7)
    b = random_pits(
        classic_pair, n_pits=12, radius=(0.2e-3, 0.6e-3), depth=(0.05e-3, 0.3e-3), teeth=(0, 1),
        rng=np.random.default_rng(7),
    )
    c = random_pits(classic_pair, n_pits=12, radius=(0.2e-3, 0.6e-3), depth=(0.05e-3, 0.3e-3), teeth=(0, 1), seed=8)
    assert a == b and a != c
    validate_pits(a, classic_pair)  # no overlaps, all on the flank
    lo, hi = active_band(classic_pair)
    assert all(lo <= p.height - p.radius and p.height + p.radius <= hi for p in a)
    with pytest.raises(PitGeometryError, match="exactly one of rng"):
        random_pits(classic_pair, n_pits=1, radius=(1e-4, 2e-4), depth=(0, 1e-4))
    with pytest.raises(PitGeometryError, match="band too full"):
        random_pits(classic_pair, n_pits=200, radius=(1e-3, 1e-3), depth=(1e-4, 1e-4), seed=1, max_tries=500)


# --- validation: one test per error ------------------------------------------------------------
def _fits(pair, **kw):
    base = dict(gear="pinion", tooth=0, height=4.5e-3, z=8e-3, radius=1e-3, depth=0.3e-3)
    base.update(kw)
    p = Pit(**base)
    p.validate(pair.pinion if p.gear == "pinion" else pair.gear)
    return p


def test_a_valid_pit_passes(classic_pair):
    _fits(classic_pair)
    _fits(classic_pair, gear="gear", tooth=47, height=3.0e-3)


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(height=2.5e-3), r"below the involute flank \(form height 2.17787 mm\)"),
        (dict(height=6.9e-3), r"above the tip \(tip height 7.32904 mm\)"),
        (dict(z=0.5e-3), "crosses the face at 0 mm"),
        (dict(z=15.5e-3), "crosses the face at face_width=16 mm"),
        (dict(height=6.2e-3, depth=1.5e-3), "must be < the local half thickness"),
        (dict(tooth=19), "tooth=19 must be < n_teeth=19"),
        (dict(gear="gear", tooth=48, height=3e-3), "tooth=48 must be < n_teeth=48"),
    ],
)
def test_validate_errors(classic_pair, kw, match):
    with pytest.raises(PitGeometryError, match=match):
        _fits(classic_pair, **kw)


def test_depth_limit_is_the_thinnest_point(classic_pair):
    # the tooth is thinnest at the pit's upper edge; just below it the pit fits
    g = classic_pair.pinion
    top = 6.2e-3 + 1e-3
    h_top = float(g.half_thickness_of_param(g.param_of_height(top)))
    _fits(classic_pair, height=6.2e-3, depth=0.999 * h_top)
    with pytest.raises(PitGeometryError, match="local half thickness"):
        _fits(classic_pair, height=6.2e-3, depth=1.001 * h_top)


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(radius=0.0), "radius=0.0 m must be > 0"),
        (dict(radius=-1e-3), "must be > 0"),
        (dict(depth=-1e-6), "depth=-1e-06 m must be >= 0"),
        (dict(height=math.nan), "height=nan is not a finite number"),
        (dict(z=math.inf), "z=inf is not a finite number"),
        (dict(radius="1 mm"), "radius='1 mm' is not a finite number"),
        (dict(tooth=-1), "tooth=-1 must be >= 0"),
        (dict(tooth=1.0), "tooth=1.0 is not an integer"),
        (dict(gear="wheel"), "gear='wheel' must be 'pinion' or 'gear'"),
    ],
)
def test_constructor_errors(kw, match):
    base = dict(gear="pinion", tooth=0, height=4.5e-3, z=8e-3, radius=1e-3, depth=0.3e-3)
    base.update(kw)
    with pytest.raises(PitGeometryError, match=match):
        Pit(**base)


def test_overlap_is_rejected_touching_is_not(classic_pair):
    a = Pit("pinion", 0, 4.5e-3, 5e-3, 1e-3, 0.3e-3)
    touching = Pit("pinion", 0, 4.5e-3, 7e-3, 1e-3, 0.3e-3)
    validate_pits([a, touching], classic_pair)
    overlapping = Pit("pinion", 0, 4.9e-3, 6.5e-3, 1e-3, 0.3e-3)
    with pytest.raises(PitGeometryError, match="pits overlap on pinion tooth 0"):
        validate_pits([a, overlapping], classic_pair)
    # the same place on another tooth is no overlap
    validate_pits([a, Pit("pinion", 1, 4.9e-3, 6.5e-3, 1e-3, 0.3e-3)], classic_pair)


def test_error_messages_are_one_line(classic_pair):
    with pytest.raises(PitGeometryError) as info:
        _fits(classic_pair, height=2.5e-3)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, ValueError)  # callers that only know builtins
