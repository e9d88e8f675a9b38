"""TVMS tables: kinematics of contact zones, periodicity, symmetry, invariances, reference path."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from geardyn.errors import GeometryError, ParameterError
from geardyn.geometry import GearPair, SpurGear
from geardyn.stiffness import mesh_stiffness, tooth_compliance
from geardyn.stiffness.compliance import DEFAULT_FOUNDATION_GEOMETRY
from geardyn.stiffness.iso6336 import iso6336_stiffness
from geardyn.stiffness.reference import reference_mesh_stiffness

DEG = math.pi / 180


def make_pair(z1, z2, m=3e-3, b=20e-3, h_f=2.5, **kw):
    """A standard pair with bores placed at r_f / h_f (inside Sainsot's range 1.4..7)."""
    rf = lambda z: m * (z / 2 - 1.25)  # noqa: E731
    return GearPair(
        SpurGear(z1, m, b, bore_radius=rf(z1) / h_f, **kw), SpurGear(z2, m, b, bore_radius=rf(z2) / h_f, **kw)
    )


def test_double_zone_fraction(classic_pair):
    # the double-contact zone spans (eps - 1) of the mesh period; on a grid of N samples per
    # period the sample count can differ by at most one sample from eps * N
    n = 400
    ms = mesh_stiffness(classic_pair, samples_per_mesh=n)
    eps = classic_pair.contact_ratio
    assert abs(np.sum(ms.contact_count == 2) - (eps - 1) * n) <= 1
    assert set(np.unique(ms.contact_count)) == {1, 2}
    # stiffness is higher in double contact than anywhere in single contact
    assert ms.k[ms.contact_count == 2].min() > ms.k[ms.contact_count == 1].max()


def test_triple_contact_when_eps_above_two():
    pair = GearPair(
        SpurGear(60, 1e-3, 1e-2, pressure_angle=14.5 * DEG, addendum_coefficient=1.25, dedendum_coefficient=1.5),
        SpurGear(60, 1e-3, 1e-2, pressure_angle=14.5 * DEG, addendum_coefficient=1.25, dedendum_coefficient=1.5),
    )
    eps = pair.contact_ratio
    assert eps > 2
    n = 300
    ms = mesh_stiffness(pair, samples_per_mesh=n, foundation=False)
    assert set(np.unique(ms.contact_count)) == {2, 3}
    assert abs(np.sum(ms.contact_count == 3) - (eps - 2) * n) <= 1
    assert abs(ms.contact_count.mean() - eps) <= 1.0 / n * 3  # each pair's window to one sample


def test_periodic_table(classic_pair):
    # two mesh periods of a healthy pair are the one-period table repeated (the same numbers
    # assembled from the same per-tooth arrays: exact)
    one = mesh_stiffness(classic_pair, samples_per_mesh=100)
    two = mesh_stiffness(classic_pair, samples_per_mesh=100, n_mesh_cycles=2)
    np.testing.assert_array_equal(two.k, np.tile(one.k, 2))
    assert two.period == pytest.approx(2 * one.period, rel=1e-15)
    # periodic interpolation wraps
    phi = np.linspace(0, one.period, 17)
    np.testing.assert_allclose(one.at(phi + 3 * one.period), one.at(phi), rtol=1e-12)


def test_module_invariance_without_foundation(classic_pair):
    # without the foundation term every compliance is a dimensionless integral over (E L): the
    # TVMS does not depend on the module at fixed face width (round-off)
    ref = mesh_stiffness(classic_pair, foundation=False, samples_per_mesh=64).k
    for m in (1e-3, 7.5e-3):
        p = dataclasses.replace(classic_pair.pinion, module=m, bore_radius=None)
        g = dataclasses.replace(classic_pair.gear, module=m, bore_radius=None)
        k = mesh_stiffness(GearPair(p, g), foundation=False, samples_per_mesh=64).k
        np.testing.assert_allclose(k, ref, rtol=1e-12)


def test_identical_gears_symmetric_pair_stiffness():
    # for identical gears the pinion tooth at s and the gear tooth at s_start + s_end - s are in
    # the same position on their flanks, so the single-pair stiffness is mirror symmetric
    pair = make_pair(30, 30)
    g = pair.pinion
    s = np.linspace(pair.contact_start, pair.contact_end, 41)
    s_mirror = pair.contact_start + pair.contact_end - s

    def pair_compliance(pos):
        c1 = tooth_compliance(pair.pinion, pair.pinion_roll(pos) - g.base_half_angle).total
        c2 = tooth_compliance(pair.gear, pair.gear_roll(pos) - g.base_half_angle).total
        return c1 + c2

    np.testing.assert_allclose(pair_compliance(s), pair_compliance(s_mirror), rtol=1e-12)
    # the assembled mesh table inherits it: single-contact minimum sits mid-way in the zone
    ms = mesh_stiffness(pair, samples_per_mesh=400)
    single = np.flatnonzero(ms.contact_count == 1)
    k1 = ms.k[single]
    k1_rev = k1[::-1]
    np.testing.assert_allclose(k1[1:-1], k1_rev[1:-1], rtol=2e-3)  # grid offset: one sample


@pytest.mark.parametrize("foundation, root", [(True, "straight"), (False, "straight"), (False, "trochoid")])
def test_fast_path_equals_quad_reference(classic_pair, foundation, root):
    # the reference (adaptive quad at epsrel 1e-12, scalar assembly; the trochoid root in the
    # height y by root-finding on the fillet) and the vectorised path (fixed rule in the
    # cutting rotation with the curve's analytic derivative) compute the same model; measured
    # agreement ~1e-12 (trochoid: ~5e-12, quad's sqrt end at the root circle), asserted at 1e-10
    fast = mesh_stiffness(classic_pair, samples_per_mesh=24, foundation=foundation, root=root).k
    ref = reference_mesh_stiffness(classic_pair, samples_per_mesh=24, foundation=foundation, root=root)
    np.testing.assert_allclose(fast, ref, rtol=1e-10)


@pytest.mark.parametrize("z1, z2", [(19, 48), (20, 40), (25, 30), (62, 62)])
def test_mean_within_iso6336(z1, z2):
    # issue 2: PEM mean with the fillet foundation within +-25 % of ISO 6336-1 method B c_gamma_alpha
    # (bores at h_f = 2.5, mid-range of Sainsot's fit; the ratio depends on h_f, see docs)
    pair = make_pair(z1, z2)
    ms = mesh_stiffness(pair)
    iso = iso6336_stiffness(pair).mesh
    assert 0.75 < ms.mean / iso < 1.25
    # and the seed's four-component model overestimates by the known factor 2-3 (erratum 9)
    assert 1.8 < mesh_stiffness(pair, foundation=False).mean / iso < 3.0


def test_options_recorded(classic_pair):
    ms = mesh_stiffness(classic_pair, foundation=False, quad_order=16, samples_per_mesh=50)
    assert ms.options == {"foundation": False, "quad_order": 16, "root": "straight", "samples_per_mesh": 50,
                          "foundation_geometry": DEFAULT_FOUNDATION_GEOMETRY}
    ds = ms.to_dataset()
    assert ds["k"].attrs["units"] == "N/m" and ds.attrs["option_foundation"] == 0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(samples_per_mesh=4), "samples_per_mesh"),
        (dict(samples_per_mesh=20.5), "samples_per_mesh"),
        (dict(quad_order=1), "quad_order"),
        (dict(n_mesh_cycles=0), "n_mesh_cycles"),
        (dict(root="fillet"), "root"),
    ],
)
def test_bad_options(classic_pair, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        mesh_stiffness(classic_pair, **kwargs)


def test_foundation_needs_bores():
    pair = GearPair(SpurGear(20, 1e-3, 1e-2), SpurGear(40, 1e-3, 1e-2))
    with pytest.raises(GeometryError, match="bore_radius"):
        mesh_stiffness(pair)
    assert mesh_stiffness(pair, foundation=False).mean > 0


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    z1=st.integers(18, 70),
    dz=st.integers(0, 80),
    m=st.floats(1e-3, 8e-3),
    b_over_m=st.floats(3.0, 15.0),
    alpha=st.floats(17.0, 25.0),
    x1=st.floats(0.0, 0.5),
    foundation=st.booleans(),
)
def test_property_valid_geometries(z1, dz, m, b_over_m, alpha, x1, foundation):
    # over valid standard-rack geometries: stiffness positive, finite, periodic, with the
    # contact count between floor(eps) and ceil(eps), and more pairs never means less stiffness
    z2 = z1 + dz
    try:
        p = SpurGear(z1, m, b_over_m * m, pressure_angle=alpha * DEG, profile_shift=x1)
        g = SpurGear(z2, m, b_over_m * m, pressure_angle=alpha * DEG)
        p = dataclasses.replace(p, bore_radius=p.root_radius / 2.5)
        g = dataclasses.replace(g, bore_radius=g.root_radius / 2.5)
        pair = GearPair(p, g)
    except GeometryError:
        assume(False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # theta_f can leave Sainsot's range for some teeth
        ms = mesh_stiffness(pair, samples_per_mesh=40, foundation=foundation)
    assert np.all(np.isfinite(ms.k)) and np.all(ms.k > 0)
    eps = pair.contact_ratio
    assert ms.contact_count.min() >= math.floor(eps) and ms.contact_count.max() <= math.ceil(eps)
    for n in np.unique(ms.contact_count)[:-1]:
        assert ms.k[ms.contact_count == n].max() < ms.k[ms.contact_count == n + 1].min()


def test_overlapping_faults_rejected_by_the_stiffness_code(classic_pair):
    # section losses are added, so two overlapping pits passed straight to mesh_stiffness
    # would remove the shared material twice: the fault class's set-level hook rejects them
    from geardyn.errors import PitGeometryError
    from geardyn.stiffness.faults import Pit

    a = Pit("pinion", 0, 4e-3, 8e-3, 1e-3, 0.3e-3)
    with pytest.raises(PitGeometryError, match="overlap"):
        mesh_stiffness(classic_pair, faults=[a, dataclasses.replace(a, height=4.5e-3)])
    # the same pits on different teeth are fine
    ms = mesh_stiffness(classic_pair, faults=[a, dataclasses.replace(a, tooth=1)], samples_per_mesh=20)
    assert ms.n_mesh_cycles == 19


def test_union_length_against_a_sweep():
    # the vectorised union of intervals against a plain merge sweep (exact arithmetic on
    # sums of interval ends: round-off tolerance)
    from geardyn.stiffness.mesh import _union_length

    rng = np.random.default_rng(7)
    lo = rng.uniform(0, 10, (200, 6))
    hi = lo + rng.uniform(-1, 3, (200, 6))  # some empty (hi < lo)
    got = _union_length(lo, hi)
    for row in range(200):
        total, reach = 0.0, -np.inf
        for a, b in sorted(zip(lo[row], hi[row])):
            if b > max(a, reach):
                total += b - max(a, reach)
                reach = b
        assert got[row] == pytest.approx(total, rel=1e-12, abs=1e-12)


def test_pits_on_both_gears_share_the_contact_line(classic_pair):
    # a pinion pit and a gear pit at the same z meeting on one contact line cut the same
    # stretch of it: the Hertz width loss is their union, not their sum (the audit's case of a
    # pinion row plus a gear pit used to be rejected as "removing the whole contact line")
    from geardyn.stiffness.faults import Pit
    from geardyn.stiffness.faults.pits import pit_row

    pair = classic_pair
    p_height = float(pair.pinion.height_of_param(pair.pinion.param_of_roll(pair.pinion_roll(pair.pitch_point))))
    g_height = float(pair.gear.height_of_param(pair.gear.param_of_roll(pair.gear_roll(pair.pitch_point))))
    row = pit_row(pair, gear="pinion", tooth=0, n_pits=4, height=p_height, radius=1.8e-3, depth=0.3e-3)
    gear_pit = Pit("gear", 0, g_height, row[1].z, 1.0e-3, 0.3e-3)
    both = mesh_stiffness(pair, faults=(*row, gear_pit), samples_per_mesh=40)
    ref = reference_mesh_stiffness(pair, faults=(*row, gear_pit), samples_per_mesh=40)
    np.testing.assert_allclose(both.k, ref, rtol=1e-10)
    # the gear pit lies inside the pinion pit's gap where the two meet: same Hertz loss there
    only_pinion = mesh_stiffness(pair, faults=row, samples_per_mesh=40, n_mesh_cycles=both.n_mesh_cycles)
    assert np.all(both.k <= only_pinion.k * (1 + 1e-12))


def test_size_limit(classic_pair):
    # ten million samples per mesh would need ~24 GB: refused before any allocation
    with pytest.raises(ParameterError, match="use fewer samples per mesh"):
        mesh_stiffness(classic_pair, samples_per_mesh=10_000_000)
