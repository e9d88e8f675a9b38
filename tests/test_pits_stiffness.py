"""Pitted mesh stiffness over a full revolution: limits, monotonicity, locality, timing.

Round-off bounds (rtol 1e-14, 45 ulp): where two tables are compared that evaluate the same
compliance integrals in arrays of another shape or order (a revolution against a mesh
period, the teeth outside a pit's window, a pit and its mirror image across the face), the
difference is the summation order of positive Gauss sums of <= 72 nodes (<= n u ≈ 8e-15
relative, whatever the SIMD width or FMA of numpy's reductions) plus the reciprocal and the
sum of 2-3 pair stiffnesses (a few u). Monotonicity (1e-13 of k): the same plus the section
terms of a pit that removes almost nothing. No BLAS: the sums are numpy reductions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from geardyn.stiffness import hertz_stiffness, mesh_stiffness, tooth_compliance
from geardyn.stiffness.faults.pits import Pit, active_band, mesh_phase_of_height, pit_row
from geardyn.stiffness.faults.summary import damage_summary, tiled_healthy
from geardyn.stiffness.reference import reference_mesh_stiffness

SPM = 40  # samples per mesh: enough to resolve a pit's window, keeps the suite fast


@pytest.fixture(scope="module")
def healthy(classic_pair):
    return mesh_stiffness(classic_pair, samples_per_mesh=SPM)


@pytest.fixture(scope="module")
def quad_error(classic_pair):
    """Quadrature error scale of a healthy table: default order against twice the order."""
    a = mesh_stiffness(classic_pair, samples_per_mesh=SPM).k
    b = mesh_stiffness(classic_pair, samples_per_mesh=SPM, quad_order=48).k
    return max(float(np.max(np.abs(a - b) / b)), 1e-15)


def test_healthy_revolution_is_the_mesh_period_repeated(classic_pair, healthy):
    # the assembly of a revolution must reuse the same per-tooth compliances: same numbers
    rev = mesh_stiffness(classic_pair, samples_per_mesh=SPM, n_mesh_cycles=19)
    np.testing.assert_allclose(rev.k, np.tile(healthy.k, 19), rtol=1e-14, atol=0)
    np.testing.assert_allclose(tiled_healthy(rev, healthy), rev.k, rtol=1e-14, atol=0)


@pytest.mark.parametrize("radius, depth", [(1e-12, 0.5e-3), (1e-3, 0.0)])
def test_vanishing_pit_is_healthy(classic_pair, healthy, quad_error, radius, depth):
    # a pit of radius 1e-12 m changes the contact width by 2e-12/16e-3 ~ 1e-10 relative; a pit
    # of depth 0 removes nothing but still splits the quadrature at its edges: both must give
    # the healthy table to within that and the quadrature error (order 24 vs 48)
    dam = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=[Pit("pinion", 3, 4e-3, 8e-3, radius, depth)])
    rel = np.abs(dam.k - tiled_healthy(dam, healthy)) / dam.k
    assert np.max(rel) <= 2e-12 / 16e-3 + 10 * quad_error


def test_vanishing_depth_keeps_only_the_contact_width_loss(classic_pair):
    # the model breaks the contact line for any depth > 0 (no contact closure), so depth -> 0 does
    # not reproduce the healthy mesh: the tooth's bending/shear/axial/foundation compliance
    # tends to healthy (linear in depth), and the Hertz term keeps L - dL(x_contact)
    p = classic_pair
    pit = Pit("pinion", 0, 4e-3, 8e-3, 1e-3, 1e-12)
    alpha1 = np.linspace(p.pinion_roll(p.contact_start), p.pinion_roll(p.contact_end), 25) - p.pinion.base_half_angle
    sick = tooth_compliance(p.pinion, alpha1, faults=[pit]).total
    well = tooth_compliance(p.pinion, alpha1).total
    np.testing.assert_allclose(sick, well, rtol=1e-9)  # dA/A ~ 1e-12 * 2e-3 / (2 * 2e-3 * 16e-3)
    # in the table, the damaged pair's compliance grows by exactly the Hertz difference
    spm = 20
    dam = mesh_stiffness(p, samples_per_mesh=spm, faults=[pit])
    ref = mesh_stiffness(p, samples_per_mesh=spm, n_mesh_cycles=19)
    sel = dam.pinion_tooth == 0
    m = np.arange(dam.k.size)[:, None] - dam.pair_index * spm  # local sample of each slot
    x = p.pinion.height_of_param(p.pinion.param_of_roll(p.pinion_roll(p.contact_position(dam.local_angle[m[sel]]))))
    e, nu = p.pinion.youngs_modulus, p.pinion.poisson_ratio
    extra = 1 / hertz_stiffness(16e-3 - pit.width_loss(x), e, nu) - 1 / hertz_stiffness(16e-3, e, nu)
    assert np.max(pit.width_loss(x)) > 1.9e-3  # the contact passes the pit's middle
    # what remains is the material loss of a 1e-12 m deep pit: of order depth/h ~ 1e-9 of the
    # pair's compliance (measured ~2e-12); rtol covers round-off in the difference of compliances
    c_pair = 1 / ref.k_pair[sel]
    np.testing.assert_allclose(1 / dam.k_pair[sel] - c_pair, extra, rtol=1e-6, atol=1e-9 * float(np.max(c_pair)))


def test_agrees_with_the_quad_reference(classic_pair):
    # the reference integrates with adaptive quad (epsrel 1e-12) and shares no quadrature or
    # assembly code: agreement to 1e-10 relative checks the pitted integrals and the assembly
    pits = (
        *pit_row(classic_pair, height=3.0e-3, n_pits=3, radius=0.6e-3, depth=0.3e-3, tooth=2),
        Pit("gear", 1, 5.0e-3, 4e-3, 0.9e-3, 0.4e-3),
    )
    spm = 10
    fast = mesh_stiffness(classic_pair, samples_per_mesh=spm, faults=pits, n_mesh_cycles=912)
    cycles = slice(0, 60 * spm)  # pairs 0..59 hold pinion tooth 2 (i = 2, 21, 40) and gear tooth 1
    ref = reference_mesh_stiffness(classic_pair, samples_per_mesh=spm, faults=pits, n_mesh_cycles=60)
    np.testing.assert_allclose(fast.k[cycles], ref, rtol=1e-10, atol=0)


def _window_mask(table, side, tooth):
    teeth = table.pinion_tooth if side == "pinion" else table.gear_tooth
    return np.any(teeth == tooth, axis=1)


@pytest.mark.parametrize("side, tooth, cycles", [("pinion", 5, 19), ("gear", 30, 48)])
def test_only_the_damaged_tooth_changes(classic_pair, healthy, side, tooth, cycles):
    lo, hi = active_band(classic_pair, gear=side)
    pits = pit_row(classic_pair, height=0.5 * (lo + hi), n_pits=3, radius=1e-3, depth=0.4e-3, gear=side, tooth=tooth)
    dam = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=pits)
    assert dam.n_mesh_cycles == cycles  # a revolution of the damaged gear
    k0 = tiled_healthy(dam, healthy)
    inside = _window_mask(dam, side, tooth)
    # outside the damaged tooth's contact the same numbers are summed: equal to round-off
    np.testing.assert_allclose(dam.k[~inside], k0[~inside], rtol=1e-14, atol=0)
    assert inside.sum() == pytest.approx(classic_pair.contact_ratio * SPM, abs=1)
    # inside, the tooth is weaker once the contact is above the pit's lower edge (the section
    # loss enters every integral from the contact down to the root) and unchanged before
    loss = (k0 - dam.k) / k0
    phase = (dam.angle - tooth * classic_pair.mesh_angle) / classic_pair.contact_angle
    edge = mesh_phase_of_height(classic_pair, pits[0].height - pits[0].radius, gear=side)
    # the pinion's contact climbs its flank (above the edge after it), the gear's descends
    after = inside & ((phase > edge) if side == "pinion" else (phase < edge))
    assert np.all(loss[after] > 1e-4)
    np.testing.assert_allclose(dam.k[inside & ~after], k0[inside & ~after], rtol=1e-14, atol=0)


def test_both_gears_use_the_hunting_period(classic_pair, healthy):
    pits = (Pit("pinion", 2, 4e-3, 8e-3, 1e-3, 0.4e-3), Pit("gear", 7, 4e-3, 8e-3, 1e-3, 0.4e-3))
    dam = mesh_stiffness(classic_pair, samples_per_mesh=10, faults=pits)
    assert dam.n_mesh_cycles == math.lcm(19, 48) == 912
    h10 = mesh_stiffness(classic_pair, samples_per_mesh=10)
    k0 = tiled_healthy(dam, h10)
    affected = _window_mask(dam, "pinion", 2) | _window_mask(dam, "gear", 7)
    np.testing.assert_allclose(dam.k[~affected], k0[~affected], rtol=1e-14, atol=0)
    assert np.all(dam.k[affected] <= k0[affected] * (1 + 1e-14))
    # the pinion tooth meets the pit-free gear teeth 48 times, the gear tooth 19 times per period
    engaged = dam.pinion_tooth[:, :] == 2
    starts = np.flatnonzero(np.diff(np.any(engaged, axis=1).astype(int)) == 1)
    assert starts.size + int(np.any(engaged[0])) == 48


def test_gear_side_fault_matches_its_window(classic_pair, healthy):
    pits = (Pit("gear", 10, 4e-3, 8e-3, 1e-3, 0.4e-3),)
    dam = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=pits)
    s = damage_summary(dam, healthy)
    assert s["damaged_gear"] == "gear" and s["damaged_tooth"] == 10
    t = classic_pair.mesh_angle
    assert s["damaged_window_deg"][0] == pytest.approx(math.degrees(10 * t), rel=1e-12)
    assert s["damaged_window_deg"][1] == pytest.approx(math.degrees(10 * t + classic_pair.contact_angle), rel=1e-12)
    assert s["max_loss_angle_deg"] >= s["damaged_window_deg"][0]


def test_face_symmetry(classic_pair):
    # a pit at z and its mirror image at L - z load the tooth identically
    a = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=[Pit("pinion", 0, 4e-3, 3e-3, 1e-3, 0.3e-3)])
    b = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=[Pit("pinion", 0, 4e-3, 13e-3, 1e-3, 0.3e-3)])
    np.testing.assert_allclose(a.k, b.k, rtol=1e-14)


def test_healthy_teeth_are_all_alike(classic_pair):
    # each mesh cycle of a healthy revolution is the same, and the table is positive
    rev = mesh_stiffness(classic_pair, samples_per_mesh=SPM, n_mesh_cycles=19).k.reshape(19, SPM)
    np.testing.assert_allclose(rev, np.broadcast_to(rev[0], rev.shape), rtol=1e-14)
    assert np.all(rev > 0)


@pytest.mark.parametrize("side", ["pinion", "gear"])
def test_pit_position_moves_the_drop_through_the_window(classic_pair, healthy, side):
    # a pit near the root, at the pitch point and near the tip; on the driving pinion the
    # contact climbs from the root to the tip, on the driven gear it descends, so the order of
    # the drops within the window reverses
    lo, hi = active_band(classic_pair, gear=side)
    r = 0.5e-3
    g = classic_pair.pinion if side == "pinion" else classic_pair.gear
    xi = classic_pair.pinion_roll(classic_pair.pitch_point) if side == "pinion" else classic_pair.gear_roll(classic_pair.pitch_point)
    pitch = float(g.height_of_param(g.param_of_roll(xi)))
    out = {}
    for name, u in (("root", lo + r), ("pitch", pitch), ("tip", hi - r)):
        pits = pit_row(classic_pair, height=u, n_pits=4, radius=r, depth=0.25e-3, gear=side)
        out[name] = damage_summary(mesh_stiffness(classic_pair, samples_per_mesh=100, faults=pits),
                                   mesh_stiffness(classic_pair, samples_per_mesh=100))
    order = ("root", "pitch", "tip") if side == "pinion" else ("tip", "pitch", "root")
    peaks = [out[n]["loss_peak_fraction"] for n in order]
    assert peaks[0] < 1 / 3 < peaks[1] < 2 / 3 < peaks[2]  # early, middle, late
    # the section loss weakens the tooth for every contact above the pit's lower edge: on the
    # pinion the loss starts later as the pit moves up; on the gear it ends earlier
    if side == "pinion":
        onsets = [out[n]["loss_onset_fraction"] for n in order]
        assert onsets[0] < onsets[1] < onsets[2]
    else:
        releases = [out[n]["loss_release_fraction"] for n in order]
        assert releases[0] < releases[1] < releases[2]
    # the peak sits where the contact crosses the pit's centre (Hertz width loss is largest)
    assert out["pitch"]["loss_peak_fraction"] == pytest.approx(
        (classic_pair.pitch_point - classic_pair.contact_start) / classic_pair.contact_length, abs=0.02
    )


# --- properties ----------------------------------------------------------------------------
_pit_params = st.tuples(
    st.floats(0.15, 0.85),  # centre phase within the room the pit leaves in the active band
    st.floats(0.1, 0.9),  # z within the room it leaves across the face
    st.floats(0.1e-3, 1.2e-3),  # radius
    st.floats(0.01e-3, 0.6e-3),  # depth
)


def _place(pair, params):
    f_u, f_z, r, d = params
    lo, hi = active_band(pair)
    r = min(r, 0.45 * (hi - lo))
    u = lo + r + f_u * (hi - lo - 2 * r)
    z = r + f_z * (16e-3 - 2 * r)
    return u, z, r, d


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(params=_pit_params, scale=st.floats(0.2, 0.95))
def test_pitting_never_raises_stiffness_and_is_monotone(classic_pair, healthy, params, scale):
    u, z, r, d = _place(classic_pair, params)
    spm = 16
    h16 = mesh_stiffness(classic_pair, samples_per_mesh=spm)
    k0 = tiled_healthy(mesh_stiffness(classic_pair, samples_per_mesh=spm, n_mesh_cycles=19), h16)
    big = mesh_stiffness(classic_pair, samples_per_mesh=spm, faults=[Pit("pinion", 0, u, z, r, d)]).k
    shallow = mesh_stiffness(classic_pair, samples_per_mesh=spm, faults=[Pit("pinion", 0, u, z, r, scale * d)]).k
    small = mesh_stiffness(classic_pair, samples_per_mesh=spm, faults=[Pit("pinion", 0, u, z, scale * r, d)]).k
    # removing material never stiffens: tolerance = round-off of the sums (1e-14 relative)
    tol = 1e-13 * k0
    assert np.all(big <= k0 + tol)
    assert np.all(big <= shallow + tol)  # monotone in depth
    assert np.all(big <= small + tol)  # monotone in radius
    assert np.all(shallow <= k0 + tol) and np.all(small <= k0 + tol)
