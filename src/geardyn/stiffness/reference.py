"""A plain reference implementation of the mesh stiffness, for tests and benchmarks.

Same physics as :mod:`geardyn.stiffness.compliance` and :mod:`geardyn.stiffness.mesh`, written
the simple way: adaptive :func:`scipy.integrate.quad` for every integral at every contact
position, the straight root part integrated numerically in x instead of in closed form, and
the tooth pairs in contact found by a scalar loop over samples. It is slow on purpose and
shares no quadrature or assembly code with the fast path, so agreement between the two
checks both. The trochoid root (``root="trochoid"``) is integrated in the height y along the
centreline, the fillet point at each y found by root-finding on the fillet curve, instead of
the fast path's fixed rule in the cutting rotation φ with the curve's analytic derivative; the
moment (r_b − y cos α₁)² is expanded in powers of y so that four integrals per gear serve
every load angle.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Sequence

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from geardyn.geometry import GearPair, SpurGear
from geardyn.geometry.profile import rack_fillet
from geardyn.stiffness.compliance import (
    DEFAULT_FOUNDATION_GEOMETRY,
    SHEAR_FACTOR,
    foundation_compliance,
    hertz_stiffness,
)
from geardyn.stiffness.faults.base import ToothFault, section_properties

__all__ = ["reference_mesh_stiffness", "reference_tooth_compliance"]

_QUAD = {"epsabs": 0.0, "epsrel": 1e-12, "limit": 200}


def _section(gear: SpurGear, faults, height: float, half_thickness: float):
    loss = None
    for f in faults:
        part = f.section_loss(gear, np.array([height]), np.array([half_thickness]))
        loss = part if loss is None else loss + part
    area, inertia = section_properties(np.array([half_thickness]), gear.face_width, loss)
    return float(area[0]), float(inertia[0])


@lru_cache(maxsize=64)
def _fillet_integrals(gear: SpurGear) -> tuple[float, float, float, float]:
    """∫ y^k / I dy (k = 0, 1, 2) and ∫ 1/A dy over the trochoidal fillet, in the height y
    along the centreline; the fillet point at each y by root-finding in the cutting rotation."""
    cut = rack_fillet(gear)
    y_root = float(cut.points(cut.phi_root)[0][1])
    y_form = float(cut.points(cut.phi_form)[0][1])
    b = gear.face_width

    def half_thickness(y: float) -> float:
        phi = brentq(lambda p: float(cut.points(p)[0][1]) - y, cut.phi_form, cut.phi_root, xtol=1e-15, rtol=1e-15)
        return float(cut.points(phi)[0][0])

    def moment(k: int):
        return lambda y: y**k / ((2.0 / 3.0) * half_thickness(y) ** 3 * b)

    out = [quad(moment(k), y_root, y_form, **_QUAD)[0] for k in (0, 1, 2)]
    out.append(quad(lambda y: 1.0 / (2.0 * half_thickness(y) * b), y_root, y_form, **_QUAD)[0])
    return tuple(out)


def reference_tooth_compliance(
    gear: SpurGear,
    load_angle: float,
    *,
    faults: Sequence[ToothFault] = (),
    foundation: bool = True,
    root: str = "straight",
    foundation_geometry: str = DEFAULT_FOUNDATION_GEOMETRY,
) -> float:
    """Total compliance (bending + shear + axial [+ foundation]) of one tooth, m/N.

    Adaptive :func:`scipy.integrate.quad` over the involute (split at the fault edges) and,
    for a root circle below the base circle, over the straight root part in x.

    Parameters
    ----------
    gear
        The gear whose tooth is loaded.
    load_angle
        Load angle α₁ of the contact force, rad (a scalar).
    faults
        Faults on this tooth; empty for a healthy tooth.
    foundation
        Add the fillet-foundation compliance (:func:`foundation_compliance`, without warnings).
    root
        ``"straight"`` or ``"trochoid"`` (see :func:`geardyn.stiffness.tooth_compliance`).
    foundation_geometry
        Where the foundation term takes θ_f (:func:`~geardyn.stiffness.compliance.foundation_root_angle`).

    Returns
    -------
    float
        The tooth's compliance, m/N.

    Raises
    ------
    GeometryError
        From :func:`foundation_compliance` (no ``bore_radius``, or outside the Sainsot fit),
        with ``foundation``.
    """
    a1 = float(load_angle)
    c1, s1 = math.cos(a1), math.sin(a1)
    rb, a2 = gear.base_radius, gear.base_half_angle
    e, g = gear.youngs_modulus, gear.shear_modulus
    x0 = gear.root_projection
    points = sorted(
        float(gear.param_of_height(x))
        for f in faults
        for x in np.atleast_1d(f.breakpoints(gear))
        if gear.form_height < x < gear.tip_height
    )

    def integrand(alpha: float) -> float:
        ca, sa = math.cos(alpha), math.sin(alpha)
        dx = rb * (a2 - alpha) * ca
        h = rb * ((a2 - alpha) * ca + sa)
        proj = rb * ((alpha - a2) * sa + ca)
        area, inertia = _section(gear, faults, proj - x0, h)
        moment = rb - proj * c1
        return dx * (moment**2 / (e * inertia) + SHEAR_FACTOR * c1**2 / (g * area) + s1**2 / (e * area))

    cut = rack_fillet(gear) if root == "trochoid" else None
    if cut is None:
        hi = gear.root_param
    else:
        form = cut.points(cut.phi_form)[0]
        hi = a2 - math.sqrt((math.hypot(*form) / rb) ** 2 - 1.0)
    lo = -a1
    inside = [p for p in points if lo < p < hi]
    total = 0.0
    edges = [lo, *inside, hi]
    for a, b in zip(edges[:-1], edges[1:]):
        total += quad(integrand, a, b, **_QUAD)[0]
    if cut is not None:
        # the fillet: M² = r_b² − 2 r_b cos α₁ y + cos²α₁ y², so four integrals in y per gear
        m0, m1, m2, inv_area = _fillet_integrals(gear)
        total += (rb * rb * m0 - 2.0 * rb * c1 * m1 + c1 * c1 * m2) / e
        total += (SHEAR_FACTOR * c1**2 / g + s1**2 / e) * inv_area
    elif gear.root_straight:
        # constant section of the base-circle half thickness from the root circle up, reduced
        # by any fault reaching below the involute (a root crack)
        h_b = rb * math.sin(a2)
        d1 = rb * math.cos(a2) - x0
        cuts = sorted({float(x) for f in faults for x in np.atleast_1d(f.breakpoints(gear)) if 0.0 < x < d1})

        def straight(x: float) -> float:
            area, inertia = _section(gear, faults, x, h_b)
            moment = rb - (x0 + x) * c1
            return moment**2 / (e * inertia) + SHEAR_FACTOR * c1**2 / (g * area) + s1**2 / (e * area)

        ends = [0.0, *cuts, d1]
        total += sum(quad(straight, a, b, **_QUAD)[0] for a, b in zip(ends[:-1], ends[1:]))
    if foundation:
        total += float(foundation_compliance(gear, a1, warn=False, geometry=foundation_geometry))
    return total


def reference_mesh_stiffness(
    pair: GearPair,
    *,
    faults: Sequence[ToothFault] = (),
    samples_per_mesh: int = 200,
    foundation: bool = True,
    n_mesh_cycles: int | None = None,
    root: str = "straight",
    foundation_geometry: str = DEFAULT_FOUNDATION_GEOMETRY,
) -> np.ndarray:
    """Mesh stiffness (N/m) on the grid of :func:`geardyn.stiffness.mesh_stiffness`.

    Each sample sums, over the tooth pairs in contact, the series combination of the Hertzian
    stiffness (over the contact-line width left by the faults) and both teeth's
    :func:`reference_tooth_compliance`.

    Parameters
    ----------
    pair
        The gear pair.
    faults
        Faults on any teeth of the pair; empty for the healthy pair.
    samples_per_mesh
        Samples per meshing cycle.
    foundation
        Include the fillet-foundation compliance.
    n_mesh_cycles
        Number of meshing cycles of the table; None gives the natural period of the faults
        (:func:`~geardyn.stiffness.mesh.natural_period_cycles`).
    root
        ``"straight"`` or ``"trochoid"`` (see :func:`geardyn.stiffness.tooth_compliance`).
    foundation_geometry
        Where the foundation term takes θ_f (:func:`~geardyn.stiffness.compliance.foundation_root_angle`).

    Returns
    -------
    numpy.ndarray
        Mesh stiffness, N/m, ``n_mesh_cycles * samples_per_mesh`` samples at pinion-rotation
        steps of ``mesh_angle / samples_per_mesh``.

    Raises
    ------
    GeometryError
        A foundation term that cannot be evaluated (see :func:`reference_tooth_compliance`).
    """
    from geardyn.stiffness.mesh import natural_period_cycles

    cycles = natural_period_cycles(pair, faults) if n_mesh_cycles is None else int(n_mesh_cycles)
    z1, z2 = pair.pinion.n_teeth, pair.gear.n_teeth
    step = pair.mesh_angle / samples_per_mesh
    width = min(pair.pinion.face_width, pair.gear.face_width)
    cache: dict[tuple, float] = {}

    def tooth(side: str, index: int, m: int) -> float:
        faults_here = tuple(f for f in faults if f.gear == side and f.tooth == index)
        key = (side, index if faults_here else -1, m)
        if key not in cache:
            s = pair.contact_start + pair.pinion.base_radius * m * step
            gear, roll = pair.side(side), float(pair.roll(side, s))
            cache[key] = reference_tooth_compliance(
                gear, roll - gear.base_half_angle, faults=faults_here, foundation=foundation, root=root,
                foundation_geometry=foundation_geometry
            )
        return cache[key]

    def gaps(side: str, index: int, m: int) -> tuple[list[tuple[float, float]], float]:
        """Lost contact-line intervals (z) of one tooth at local sample m, and added widths."""
        s = pair.contact_start + pair.pinion.base_radius * m * step
        gear = pair.side(side)
        roll = float(pair.roll(side, s))
        alpha = gear.base_half_angle - roll
        x = np.array([float(gear.height_of_param(alpha))])
        h = np.array([float(gear.half_thickness_of_param(alpha))])
        intervals, extra = [], 0.0
        for f in faults:
            if f.gear != side or f.tooth != index:
                continue
            if hasattr(f, "contact_gaps"):
                lo, hi = f.contact_gaps(gear, x)
                if hi[0] > lo[0]:
                    intervals.append((float(lo[0]), float(hi[0])))
            else:
                extra += float(f.section_loss(gear, x, h).width[0])
        return intervals, extra

    def lost_width(t1: int, t2: int, m: int) -> float:
        (a, ea), (b, eb) = gaps("pinion", t1, m), gaps("gear", t2, m)
        total, reach = 0.0, -math.inf
        for lo, hi in sorted(a + b):  # merge overlapping intervals in a sweep
            if hi > reach:
                total += hi - max(lo, reach)
                reach = hi
        return total + ea + eb

    out = np.zeros(cycles * samples_per_mesh)
    for n in range(out.size):
        phi = n * step
        total = 0.0
        first = n // samples_per_mesh  # integer: floor(n*step/T) can round down at engagements
        for i in range(first - 3, first + 1):
            local = phi - i * pair.mesh_angle
            m = n - i * samples_per_mesh
            if m < 0 or local >= pair.contact_angle * (1.0 - 1e-12):
                continue
            t1, t2 = i % z1, i % z2
            w = width - lost_width(t1, t2, m)
            if w <= 1e-9 * width:  # no contact line left (a broken or missing tooth): no load
                continue
            c = (
                1.0
                / float(
                    hertz_stiffness(
                        w,
                        pair.pinion.youngs_modulus,
                        pair.pinion.poisson_ratio,
                        pair.gear.youngs_modulus,
                        pair.gear.poisson_ratio,
                    )
                )
                + tooth("pinion", t1, m)
                + tooth("gear", t2, m)
            )
            total += 1.0 / c
        out[n] = total
    return out
