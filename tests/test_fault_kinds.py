"""Cracks, spalls, chips, missing teeth and wear as ToothFault plug-ins: limits and properties.

Limit cases (zero size is the healthy table bit for bit; a missing tooth's load goes to the
other pairs), monotonic loss with size (hypothesis), and the crack's compliance against an
independent slow reference: Tian's section formulas written out here, integrated with
scipy.integrate.quad by geardyn.stiffness.reference (no shared quadrature, no shared section
code with the fast path).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from geardyn.errors import GeardynWarning, PitGeometryError
from geardyn.stiffness import mesh_stiffness, tooth_compliance
from geardyn.stiffness.faults.base import SectionLoss, section_properties
from geardyn.stiffness.faults.chip import Chip
from geardyn.stiffness.faults.crack import RootCrack
from geardyn.stiffness.faults.pits import Pit
from geardyn.stiffness.faults.spall import Spall
from geardyn.stiffness.faults.wear import Wear, wear_on_teeth
from geardyn.stiffness.reference import reference_mesh_stiffness, reference_tooth_compliance

SPM = 40


@pytest.fixture(scope="module")
def pair(classic_pair):
    return classic_pair


@pytest.fixture(scope="module")
def healthy_rev(pair):
    return {side: mesh_stiffness(pair, samples_per_mesh=SPM, n_mesh_cycles=n)
            for side, n in (("pinion", 19), ("gear", 48))}


@pytest.fixture(scope="module")
def quad_error(pair):
    """Quadrature error scale of a cracked table: order 24 against order 48."""
    crack = [RootCrack("pinion", 0, 1.5e-3)]
    a = mesh_stiffness(pair, samples_per_mesh=SPM, faults=crack).k
    b = mesh_stiffness(pair, samples_per_mesh=SPM, faults=crack, quad_order=48).k
    return max(float(np.max(np.abs(a - b) / b)), 1e-15)


def _load_angles(pair, n=7):
    """Load angles α₁ of the pinion over its contact path."""
    roll = np.linspace(pair.pinion_roll(pair.contact_start), pair.pinion_roll(pair.contact_end), n)
    return roll - pair.pinion.base_half_angle


def _zero_size(pair):
    p = pair.pinion
    return [
        RootCrack("pinion", 2, 0.0),  # a through-crack of zero depth
        RootCrack("pinion", 2, 0.0, depth_end=0.0, extent=8e-3),  # a zero-depth partial front
        RootCrack("gear", 5, 1e-3, angle=0.0),  # along the centreline: cuts no thickness
        Spall("pinion", 1, 4e-3, 8e-3, 2e-3, 4e-3, 0.0),
        Spall("gear", 1, 4e-3, 8e-3, 2e-3, 4e-3, 0.0, "ellipse"),
        Chip("pinion", 4, 3e-3, width=0.0),
        Chip("pinion", 4, p.tip_height),
        Chip("gear", 4, 2e-3, width=0.0, shape="corner"),
        Wear.on_pair(pair, depth=0.0),
    ]


@pytest.mark.parametrize("index", range(9))
def test_zero_size_is_healthy_bit_for_bit(pair, healthy_rev, index):
    # the same code path as a real fault (the faulted tooth's own compliance, its section
    # losses, the contact-width union), but an empty support leaves the quadrature nodes
    # unchanged and zero losses leave A and I unchanged: equal, not close
    fault = _zero_size(pair)[index]
    fault.validate(pair.side(fault.gear))
    dam = mesh_stiffness(pair, samples_per_mesh=SPM, faults=[fault])
    ref = healthy_rev[fault.gear]
    assert dam.n_mesh_cycles == ref.n_mesh_cycles
    np.testing.assert_array_equal(dam.k, ref.k)
    np.testing.assert_array_equal(dam.k_pair, ref.k_pair)


def test_zero_depth_crack_goes_through_the_faulted_path(pair):
    # not a shortcut past the fault: the tooth compliance is computed with it, and equals
    # the healthy one exactly
    a1 = _load_angles(pair)
    crack = RootCrack("pinion", 0, 0.0)
    well = tooth_compliance(pair.pinion, a1)
    sick = tooth_compliance(pair.pinion, a1, faults=[crack])
    for name in ("bending", "shear", "axial", "foundation"):
        np.testing.assert_array_equal(getattr(sick, name), getattr(well, name))


# --- the crack against Tian's formulas --------------------------------------------------------
class TianCrack:
    """The same crack written from Tian's section formulas (independent of RootCrack's strip
    and Gauss-in-u arithmetic): the kept section y ∈ [−h, min(h, h_q(z))] of each face slice,
    its area, first and second moment about the centreline integrated over z with quad."""

    def __init__(self, crack: RootCrack, gear):
        self.c, self.gear, self.tooth = crack, crack.gear, crack.tooth
        h_b = gear.base_radius * math.sin(gear.base_half_angle)
        assert crack.height == 0.0 and gear.root_straight  # the start is on the straight root
        self.h_c = h_b
        self.L = gear.face_width
        self.W = crack.width(gear)

    def breakpoints(self, gear):
        return self.c.breakpoints(gear)

    def q(self, z: float) -> float:
        if z > self.W:
            return 0.0
        q0, q1 = self.c.depth, self.c.q_end
        return math.sqrt(q0 * q0 + (q1 * q1 - q0 * q0) * z / self.W)

    def section_loss(self, gear, height, half_thickness):
        x, h = float(height[0]), float(half_thickness[0])
        s = math.sin(self.c.angle)

        def top(z):  # the kept half of a slice: intact beyond the crack's extent
            return h if z > self.W else min(h, self.h_c - self.q(z) * s)

        if x < self.c.height:
            kept = (2 * h * self.L, 0.0, 2 * h**3 * self.L / 3)
        elif self.c.depth == self.c.q_end and self.W == self.L:
            hq = min(h, self.h_c - self.c.depth * s)
            kept = ((h + hq) * self.L, (hq * hq - h * h) / 2 * self.L, (hq**3 + h**3) / 3 * self.L)
        else:
            q0, q1 = self.c.depth, self.c.q_end
            points = [self.W] if self.W < self.L else []
            q_star = (self.h_c - h) / s  # the slice whose crack tip meets the flank: a kink in z
            z_star = self.W * (q_star**2 - q0 * q0) / (q1 * q1 - q0 * q0) if q_star > 0 and q1 != q0 else -1.0
            if 0.0 < z_star < self.W:
                points.append(z_star)
            opts = dict(epsabs=0.0, epsrel=1e-12, limit=200, points=sorted(points) or None)
            kept = tuple(quad(f, 0.0, self.L, **opts)[0] for f in (
                lambda z: h + top(z), lambda z: (top(z) ** 2 - h * h) / 2, lambda z: (top(z) ** 3 + h**3) / 3))
        a0, j0 = 2 * h * self.L, 2 * h**3 * self.L / 3
        arr = lambda v: np.array([v])  # noqa: E731
        return SectionLoss(arr(0.0), arr(a0 - kept[0]), arr(-kept[1]), arr(j0 - kept[2]))


def test_crack_section_is_tians(pair):
    # A = (h + h_q)L and I = (h + h_q)³L/12 about the kept section's own centroid, for every
    # section above the crack's start with h > h_q
    g = pair.pinion
    crack = RootCrack("pinion", 0, 1.2e-3, math.radians(40))
    h_q = g.base_radius * math.sin(g.base_half_angle) - 1.2e-3 * math.sin(math.radians(40))
    h = np.linspace(h_q + 1e-5, 2.6e-3, 9)
    x = np.full(h.shape, 1e-3)
    area, inertia = section_properties(h, g.face_width, crack.section_loss(g, x, h))
    # a handful of operations on numbers of one magnitude: 1e-14 relative
    np.testing.assert_allclose(area, (h + h_q) * g.face_width, rtol=1e-14)
    np.testing.assert_allclose(inertia, (h + h_q) ** 3 * g.face_width / 12, rtol=1e-12)


@pytest.mark.parametrize("kwargs", [
    dict(depth=1.0e-3),
    dict(depth=2.0e-3, angle=math.radians(30)),
    dict(depth=1.5e-3, depth_end=0.0, extent=10e-3),  # partial width, Chen & Shao's front
    dict(depth=0.5e-3, depth_end=2.0e-3),  # through the face, end depths 0.5 and 2 mm
    dict(depth=3.0e-3, angle=math.radians(60)),  # past the centre line (h_c = 2.5 mm)
])
def test_crack_compliance_against_quad_reference(pair, kwargs):
    g = pair.pinion
    crack = RootCrack("pinion", 0, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GeardynWarning)  # the past-the-centre-line case
        crack.validate(g)
    roll = np.linspace(pair.pinion_roll(pair.contact_start), pair.pinion_roll(pair.contact_end), 5)
    a1 = roll - g.base_half_angle
    fast = tooth_compliance(g, a1, faults=[crack]).total
    ref = np.array([reference_tooth_compliance(g, a, faults=[TianCrack(crack, g)]) for a in a1])
    healthy = tooth_compliance(g, a1).total
    assert np.all(fast > healthy * (1 + 1e-3))  # the crack matters at every contact
    # quad at epsrel 1e-12 (also across the face) against a fixed order-24 Gauss rule on
    # piecewise-smooth integrands: the fast rule's own error (order 24 vs 48) is ~1e-13
    np.testing.assert_allclose(fast, ref, rtol=1e-10)


def test_cracked_table_against_reference(pair):
    crack = RootCrack("pinion", 0, 1.0e-3, depth_end=0.2e-3)
    fast = mesh_stiffness(pair, faults=[crack], samples_per_mesh=10, n_mesh_cycles=19)
    ref = reference_mesh_stiffness(pair, faults=[crack], samples_per_mesh=10, n_mesh_cycles=19)
    np.testing.assert_allclose(fast.k, ref, rtol=1e-10)


def test_crack_on_the_gear_without_straight_root(pair):
    # the 48-tooth gear's root circle lies above its base circle: the crack starts on the
    # involute at the root, on its thinning branch; against the quad reference (RootCrack's
    # own section, so this checks the split points and the involute-only support)
    g = pair.gear
    assert not g.root_straight
    crack = RootCrack("gear", 0, 1.2e-3, depth_end=0.3e-3)
    a1 = np.linspace(pair.gear_roll(pair.contact_end), pair.gear_roll(pair.contact_start), 5) - g.base_half_angle
    fast = tooth_compliance(g, a1, faults=[crack]).total
    ref = np.array([reference_tooth_compliance(g, a, faults=[crack]) for a in a1])
    np.testing.assert_allclose(fast, ref, rtol=1e-10)


def test_uniform_front_equals_full_extent_and_partial_lies_between(pair):
    g = pair.pinion
    a1 = _load_angles(pair, 9)
    through = tooth_compliance(g, a1, faults=[RootCrack("pinion", 0, 1.5e-3)]).total
    same = tooth_compliance(g, a1, faults=[RootCrack("pinion", 0, 1.5e-3, depth_end=1.5e-3, extent=g.face_width)]).total
    np.testing.assert_array_equal(through, same)
    partial = tooth_compliance(g, a1, faults=[RootCrack("pinion", 0, 1.5e-3, depth_end=0.0, extent=8e-3)]).total
    healthy = tooth_compliance(g, a1).total
    assert np.all(healthy < partial) and np.all(partial < through)


def test_crack_limits(pair):
    g = pair.pinion
    with pytest.warns(GeardynWarning, match="past the centre line"):
        RootCrack("pinion", 0, 4e-3).validate(g)  # 2.83 mm across > h_c = 2.5 mm
    with pytest.raises(PitGeometryError, match=r"depth\*sin\(angle\)=5\.65685 mm must be < .* cut the tooth off"):
        RootCrack("pinion", 0, 8e-3).validate(g)
    with pytest.raises(PitGeometryError, match=r"crack angle=95 deg must lie in \[0, 90\] deg"):
        RootCrack("pinion", 0, 1e-3, math.radians(95))
    with pytest.raises(PitGeometryError, match="crack depth"):
        RootCrack("pinion", 0, -1e-3)
    with pytest.raises(PitGeometryError, match="extent=20 mm exceeds the face width 16 mm"):
        RootCrack("pinion", 0, 1e-3, extent=20e-3).validate(g)


def test_crack_refused_with_trochoid_root(pair):
    from geardyn.errors import GeometryError

    with pytest.raises(GeometryError, match="below the true form circle"):
        mesh_stiffness(pair, faults=[RootCrack("pinion", 0, 1e-3)], samples_per_mesh=10, root="trochoid")


# --- missing and broken teeth: the load moves to the neighbours -------------------------------
@pytest.mark.parametrize("side, tooth", [("pinion", 3), ("gear", 7)])
def test_missing_tooth_neighbours_carry_the_load(pair, healthy_rev, side, tooth):
    ref = healthy_rev[side]
    with pytest.warns(GeardynWarning, match="no tooth pair is in contact"):
        dam = mesh_stiffness(pair, samples_per_mesh=SPM, faults=[Chip.missing(side, tooth)])
    assert np.all(np.isfinite(dam.k)) and np.all(dam.k >= 0)
    teeth = ref.pinion_tooth if side == "pinion" else ref.gear_tooth
    gone = teeth == tooth
    assert np.any(gone)
    # during its mesh the stiffness is that of the other pairs in contact, the healthy pair's
    # per-pair values: the same numbers summed with a zero in place of the missing pair
    others = np.where(gone, 0.0, ref.k_pair).sum(axis=1)
    np.testing.assert_array_equal(dam.k, others)
    np.testing.assert_array_equal(dam.k_pair[gone], 0.0)
    # and the missing pair no longer counts as in contact: one fewer pair over its window
    np.testing.assert_array_equal(dam.contact_count, ref.contact_count - gone.sum(axis=1))
    # ε_α < 2: over (2 − ε_α) of a mesh period no pair is left (one sample of rounding)
    spm_zero = np.sum(dam.contact_count == 0)
    assert abs(spm_zero - (2 - pair.contact_ratio) * SPM) <= 1


def test_broken_tip_loses_contact_above_the_break(pair, healthy_rev):
    ref = healthy_rev["pinion"]
    x_b = 5.0e-3
    dam = mesh_stiffness(pair, samples_per_mesh=SPM, faults=[Chip("pinion", 0, x_b)])
    sel = ref.pinion_tooth == 0
    n, j = np.nonzero(sel)
    m = n - ref.pair_index[n, j] * SPM
    height = pair.pinion.height_of_param(pair.pinion.param_of_roll(pair.pinion_roll(pair.contact_position(ref.local_angle[m]))))
    above = height > x_b
    assert np.any(above) and np.any(~above)
    np.testing.assert_array_equal(dam.k_pair[n[above], j[above]], 0.0)
    # below the break the section is intact (the flat break has no section loss): healthy
    np.testing.assert_array_equal(dam.k_pair[n[~above], j[~above]], ref.k_pair[n[~above], j[~above]])
    # contact ends early: the pinion's single-contact stretch after it grows
    assert np.sum(dam.contact_count == 1) > np.sum(ref.contact_count == 1)


def test_reference_agrees_with_chips_and_missing_teeth(pair):
    faults = [Chip("pinion", 0, 4.5e-3, width=6e-3), Chip("pinion", 1, 3.5e-3, width=10e-3, shape="corner"),
              Chip.missing("pinion", 5)]
    with pytest.warns(GeardynWarning):
        fast = mesh_stiffness(pair, faults=faults, samples_per_mesh=10)
    ref = reference_mesh_stiffness(pair, faults=faults, samples_per_mesh=10)
    np.testing.assert_allclose(fast.k, ref, rtol=1e-10, atol=0)


# --- spalls and wear ----------------------------------------------------------------------------
def test_elliptical_spall_with_equal_axes_is_a_pit(pair):
    pit = Pit("pinion", 0, 4e-3, 8e-3, 1e-3, 0.3e-3)
    spall = Spall("pinion", 0, 4e-3, 8e-3, 2e-3, 2e-3, 0.3e-3, "ellipse")
    a = mesh_stiffness(pair, faults=[pit], samples_per_mesh=SPM).k
    b = mesh_stiffness(pair, faults=[spall], samples_per_mesh=SPM).k
    # 2r sqrt(1 − d²/r²) against w sqrt(1 − (2d/ℓ)²): a few ulp in the chord
    np.testing.assert_allclose(a, b, rtol=1e-13)


def test_rectangular_spall_against_reference(pair):
    faults = [Spall("pinion", 0, 4e-3, 5e-3, 2.5e-3, 6e-3, 0.25e-3), Spall("pinion", 0, 4e-3, 12e-3, 1.5e-3, 3e-3, 0.2e-3, "ellipse")]
    fast = mesh_stiffness(pair, faults=faults, samples_per_mesh=10).k
    ref = reference_mesh_stiffness(pair, faults=faults, samples_per_mesh=10)
    np.testing.assert_allclose(fast, ref, rtol=1e-10)


def test_overlapping_spalls_are_refused(pair):
    from geardyn.stiffness.faults.registry import FaultSet, FaultSource

    a = Spall("pinion", 0, 4e-3, 8e-3, 2e-3, 4e-3, 0.2e-3)
    b = Spall("pinion", 0, 5e-3, 9e-3, 2e-3, 4e-3, 0.2e-3)
    with pytest.raises(PitGeometryError, match="spalls overlap on pinion tooth 0"):
        FaultSet.combine([FaultSource("spall", "test", {}, (a, b))], pair)


def test_wear_is_zero_at_the_pitch_line_and_largest_at_an_end(pair):
    w = Wear.on_pair(pair, depth=30e-6)
    assert w.depth_at_roll(w.pitch_roll) == 0.0
    ends = w.depth_at_roll(np.array([w.lower_roll, w.upper_roll]))
    assert max(ends) == pytest.approx(30e-6, rel=1e-15)
    # the pinion's dedendum wears most (largest sliding at its lowest contact point)
    assert ends[0] > ends[1]
    # Archard's sliding-to-rolling ratio (1 + z1/z2)|ξ − ξ_p|/ξ from the speeds directly
    z1, z2 = pair.pinion.n_teeth, pair.gear.n_teeth
    xi = np.linspace(w.lower_roll, w.upper_roll, 7)
    rho1 = pair.pinion.base_radius * xi
    rho2 = pair.gear.base_radius * pair.gear_roll(rho1)  # distance of the same point from T2
    ratio = np.abs(rho1 - rho2 * z1 / z2) / rho1  # |u1 − u2|/u1 with ω2 = ω1 z1/z2
    np.testing.assert_allclose(w.depth_at_roll(xi) / 30e-6, ratio / np.max(ratio[[0, -1]]), rtol=1e-12, atol=1e-15)


def test_wear_against_reference_and_on_all_teeth(pair):
    worn = wear_on_teeth(pair, "all", depth=40e-6)
    assert len(worn) == 19 and {w.tooth for w in worn} == set(range(19))
    one = [Wear.on_pair(pair, depth=40e-6, tooth=0)]
    fast = mesh_stiffness(pair, faults=one, samples_per_mesh=10, n_mesh_cycles=19).k
    ref = reference_mesh_stiffness(pair, faults=one, samples_per_mesh=10, n_mesh_cycles=19)
    np.testing.assert_allclose(fast, ref, rtol=1e-10)
    everywhere = mesh_stiffness(pair, faults=worn, samples_per_mesh=10)
    healthy = mesh_stiffness(pair, samples_per_mesh=10, n_mesh_cycles=19)
    # every tooth worn alike: the table repeats each mesh period and is softer everywhere
    np.testing.assert_allclose(everywhere.k.reshape(19, 10), np.tile(everywhere.k[:10], (19, 1)), rtol=1e-14)
    assert np.all(everywhere.k < healthy.k)


# --- monotonic loss with size ----------------------------------------------------------------
def _table(pair, faults):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GeardynWarning)
        return mesh_stiffness(pair, faults=faults, samples_per_mesh=20).k


_SLOW = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@_SLOW
@given(q=st.floats(0.0, 3.5e-3), dq=st.floats(1e-5, 1e-3), nu=st.floats(0.2, 1.5))
def test_deeper_crack_never_stiffer(pair, quad_error, q, dq, nu):
    a = _table(pair, [RootCrack("pinion", 0, q, nu)])
    b = _table(pair, [RootCrack("pinion", 0, min(q + dq, 3.6e-3), nu)])
    assert np.all(b <= a * (1 + 10 * quad_error))


@_SLOW
@given(d=st.floats(0.0, 0.5e-3), dd=st.floats(1e-6, 0.3e-3), length=st.floats(0.2e-3, 2e-3),
       width=st.floats(0.2e-3, 8e-3), shape=st.sampled_from(["rectangle", "ellipse"]))
def test_deeper_or_larger_spall_never_stiffer(pair, quad_error, d, dd, length, width, shape):
    base = _table(pair, [Spall("pinion", 0, 4e-3, 8e-3, length, width, d, shape)])
    deeper = _table(pair, [Spall("pinion", 0, 4e-3, 8e-3, length, width, d + dd, shape)])
    wider = _table(pair, [Spall("pinion", 0, 4e-3, 8e-3, length, width * 1.5, d, shape)])
    assert np.all(deeper <= base * (1 + 10 * quad_error))
    assert np.all(wider <= base * (1 + 10 * quad_error))


@_SLOW
@given(x_b=st.floats(1.0e-3, 7.0e-3), dx=st.floats(1e-5, 2e-3), frac=st.floats(0.05, 1.0),
       shape=st.sampled_from(["flat", "corner"]))
def test_lower_break_never_stiffer(pair, quad_error, x_b, dx, frac, shape):
    w = frac * pair.pinion.face_width
    high = _table(pair, [Chip("pinion", 0, x_b, width=w, shape=shape)])
    low = _table(pair, [Chip("pinion", 0, x_b - min(dx, x_b), width=w, shape=shape)])
    assert np.all(low <= high * (1 + 10 * quad_error))


@_SLOW
@given(d=st.floats(0.0, 0.2e-3), dd=st.floats(1e-7, 0.1e-3), profile=st.sampled_from(["archard", "linear"]))
def test_deeper_wear_never_stiffer(pair, quad_error, d, dd, profile):
    a = _table(pair, [Wear.on_pair(pair, depth=d, profile=profile)])
    b = _table(pair, [Wear.on_pair(pair, depth=d + dd, profile=profile)])
    assert np.all(b <= a * (1 + 10 * quad_error))


@pytest.mark.parametrize("start", ["straight", "base"])
def test_crack_starting_above_the_root_against_reference(pair, start):
    # Tian's own start (the base circle, where the involute begins) and a start inside the
    # straight root part: the split points below and above the base circle, against quad
    g = pair.pinion
    height = g.form_height if start == "base" else 0.4 * g.form_height
    crack = RootCrack("pinion", 0, 1.2e-3, math.radians(50), height=height, depth_end=0.4e-3)
    a1 = _load_angles(pair, 5)
    fast = tooth_compliance(g, a1, faults=[crack]).total
    ref = np.array([reference_tooth_compliance(g, a, faults=[crack]) for a in a1])
    np.testing.assert_allclose(fast, ref, rtol=1e-10)
    # a crack starting higher leaves more of the root intact: never softer than from the root
    root = tooth_compliance(g, a1, faults=[RootCrack("pinion", 0, 1.2e-3, math.radians(50), depth_end=0.4e-3)]).total
    assert np.all(fast <= root * (1 + 1e-12))


def test_worn_section_is_a_thinner_rectangle(pair):
    # the worn section y ∈ [−h, h − h_w] is a rectangle: I = (2h − h_w)³L/12 about its own
    # centroid, exactly what section_properties gives for the wear strip. The physics notes
    # (§3.3) write "(1/12)(2h_x − h_w)³L plus the centroid shift": that shift is already in the
    # rectangle's own-centroid I, so adding ΔA·A⁰e²/(A⁰ − ΔA) again (as for a pit, whose
    # strip is narrower than the face) counts it twice; shown here to be a real difference
    g = pair.pinion
    L = g.face_width
    h = np.linspace(1.5e-3, 3e-3, 7)
    hw = np.full(h.shape, 60e-6)
    wear = Wear.on_pair(pair, depth=60e-6)
    from geardyn.stiffness.faults.base import strip_loss

    area, inertia = section_properties(h, L, strip_loss(np.full(h.shape, L), hw, h))
    # a few operations on numbers of one magnitude: 1e-13 relative
    np.testing.assert_allclose(area, (2 * h - hw) * L, rtol=1e-13)
    np.testing.assert_allclose(inertia, (2 * h - hw) ** 3 * L / 12, rtol=1e-12)
    a0, da, e = 2 * h * L, hw * L, h - hw / 2
    notes = (2 * h - hw) ** 3 * L / 12 - da * a0 * e**2 / (a0 - da)
    assert np.all(np.abs(notes - inertia) > 1e-3 * inertia)  # not round-off: a different number
    assert wear.section_loss(g, np.array([4e-3]), np.array([2e-3])).width[0] == 0.0  # no contact-line loss


def test_varying_front_uses_the_common_centroid(pair):
    # a front varying across the face: the section is one beam section, I about its common
    # centroid (plane sections stay plane across the face). The notes' §2.4 alternative, the
    # average of (1/12)(h + h_q(z))³ slice by slice, drops the parallel-axis terms of the
    # slices, so it is lower for a varying front and equal for a uniform one
    g = pair.pinion
    L = g.face_width
    h_c = g.base_radius * math.sin(g.base_half_angle)
    h = np.full(1, h_c)
    x = np.full(1, 1e-3)
    s = math.sin(math.pi / 4)
    for q0, q1, exact in ((1.5e-3, 1.5e-3, True), (2.0e-3, 0.2e-3, False)):
        crack = RootCrack("pinion", 0, q0, depth_end=q1)
        _, inertia = section_properties(h, L, crack.section_loss(g, x, h))
        q = lambda z: math.sqrt(q0 * q0 + (q1 * q1 - q0 * q0) * z / L)  # noqa: E731
        slices = quad(lambda z: (h_c + h_c - q(z) * s) ** 3 / 12, 0.0, L, epsabs=0, epsrel=1e-13)[0]
        if exact:
            assert inertia[0] == pytest.approx(slices, rel=1e-12)
        else:
            assert inertia[0] > slices * (1 + 1e-3)
