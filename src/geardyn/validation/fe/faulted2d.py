"""2D FE check of the PEM crack and chip models: a cracked and a chipped whole gear.

Model. The whole gear of :func:`~geardyn.validation.fe.tooth2d.sector_mesh` (rack-cut outline,
clamped at the bore, quadratic triangles, the section-fit compliance of
:func:`~geardyn.validation.fe.tooth2d.tooth_compliance_fe`) with a fault on tooth 0:

* **Root crack** (:class:`~geardyn.stiffness.faults.crack.RootCrack`, a uniform front through
  the face: the only front a 2D model can hold). The crack is a **seam**: a straight line
  embedded in the gmsh mesh (element edges run along it), whose nodes are then duplicated,
  except the tip's, and the elements on one side of the line moved onto the copies. The crack
  has zero width, as the PEM's, and its faces carry no contact: under the PEM's load (the
  loaded flank is the tension side) it opens, which the check verifies
  (:attr:`FaultedToothFE.min_opening_ratio`). A slit of finite width would change the body's
  geometry by its width and needs a width-resolved mesh at its bottom; the seam needs neither.
  The crack line is the PEM's: its tip at h_q = h_c − q sin ν from the centre line and at the
  height x_c − q cos ν (the crack runs inwards and down, towards the rim, at the angle ν to the
  centre line), from where it runs up and out to the rack-cut tooth's surface. The PEM starts
  the crack on its straight-root flank (half thickness h_c at x_c); the real fillet there is
  thicker, so the FE crack is longer than q by the stretch inside that extra material and both
  models keep the same ligament h_x + h_q (what the parallel-line model is built on).
* **Chip** (:class:`~geardyn.stiffness.faults.chip.Chip`, ``shape="flat"`` across the whole
  face): the tooth above the height x_b is removed along a straight cut normal to the centre
  line. Only contacts below x_b are loaded (above it the pair carries no load, in both models).

Only cracks from the root (x_c = 0, the default) have been studied; the section fit assumes the
section through each contact point is uncracked on its far half.

Healthy reference on the same mesh. The seam (or the cut) is embedded in the healthy mesh too,
and the healthy tooth is that mesh without the duplicated nodes (or with the chipped-off
elements kept), so the faulted/healthy ratio carries no remeshing noise.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from geardyn.errors import GeometryError, ParameterError
from geardyn.geometry import GearPair, SpurGear
from geardyn.geometry.profile import tooth_profile
from geardyn.stiffness import tooth_compliance
from geardyn.stiffness.faults.chip import Chip
from geardyn.stiffness.faults.crack import RootCrack
from geardyn.validation.fe.elastic import Plane
from geardyn.validation.fe.tooth2d import (
    DEFAULT_LINE_LOAD,
    _solve_on_mesh,
    check_elements_per_module,
    hertz_half_width,
    sector_mesh,
)

__all__ = ["FaultedToothFE", "check_fault_2d", "crack_line", "faulted_tooth_fe", "faulted_study"]

TIP_REFINEMENT = 4.0  # crack tip: elements of h / 4 within 2 h of the tip


def _ray_hits_polyline(origin, direction, pts) -> np.ndarray:
    """First intersection (t > 0) of the ray origin + t·direction with the polyline ``pts``."""
    o, d = np.asarray(origin, float), np.asarray(direction, float)
    a, b = pts[:-1], pts[1:]
    e = b - a
    den = d[0] * e[:, 1] - d[1] * e[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((a[:, 0] - o[0]) * e[:, 1] - (a[:, 1] - o[1]) * e[:, 0]) / den
        s = ((a[:, 0] - o[0]) * d[1] - (a[:, 1] - o[1]) * d[0]) / den
    ok = np.isfinite(t) & (t > 0) & (s >= 0) & (s <= 1)
    if not ok.any():
        raise GeometryError("the crack line does not reach the loaded flank of the tooth")
    k = int(np.argmin(np.where(ok, t, np.inf)))
    return o + t[k] * d


def crack_line(gear: SpurGear, crack: RootCrack, anchor: str = "tip") -> tuple[np.ndarray, np.ndarray]:
    """The crack's tip and mouth (x, y), m, in the tooth frame of tooth 0 (centre line +y).

    ``anchor="tip"`` (default): the tip is the PEM's, h_q = h_c − q sin ν from the centre line
    at the height x_c − q cos ν, and the mouth is where the line from the tip at the angle ν
    (up and out) meets the rack-cut outline's loaded side (fillet or flank): the same ligament
    as the PEM, a crack longer than q. ``anchor="surface"``: the mouth is the rack-cut
    outline's point at the height x_c and the crack runs from it, in and down at ν, for the
    length q: the same crack length, a thicker ligament than the PEM's.

    Parameters
    ----------
    gear
        The cracked gear.
    crack
        A uniform crack (no ``depth_end`` / ``extent``), of depth > 0.
    anchor
        ``"tip"`` or ``"surface"``.

    Raises
    ------
    ParameterError
        A crack of zero depth or with a front varying along the face (3D), an unknown anchor.
    """
    if anchor not in ("tip", "surface"):
        raise ParameterError(f"anchor={anchor!r} must be 'tip' or 'surface'")
    if crack.is_empty:
        raise ParameterError(f"the 2D FE crack needs depth > 0 and angle > 0 (got {crack.describe()})")
    if crack.q_end != crack.depth or crack.width(gear) < gear.face_width:
        raise ParameterError(f"the 2D FE model holds a uniform crack through the face only (got {crack.describe()})")
    nu = crack.angle
    direction = np.array([math.sin(nu), math.cos(nu)])  # from the tip, up and out
    right = tooth_profile(gear).right
    if anchor == "surface":
        mouth = _ray_hits_polyline((0.0, gear.root_projection + crack.height), (1.0, 0.0), right)
        return mouth - crack.depth * direction, mouth
    h_q = crack.tip_offset(gear)
    y_tip = gear.root_projection + crack.height - crack.depth * math.cos(nu)
    tip = np.array([h_q, y_tip])
    return tip, _ray_hits_polyline(tip, direction, right)


def check_fault_2d(pair: GearPair, fault) -> None:
    """Refuse, before any meshing, a fault the 2D model cannot hold.

    Parameters
    ----------
    pair
        The pair.
    fault
        The fault.

    Raises
    ------
    ParameterError
        Not a :class:`RootCrack` nor a :class:`Chip`; a crack of zero size or whose front varies
        along the face; a corner chip or one over part of the face.
    PitGeometryError
        A fault that does not fit on its gear (``validate``).
    """
    if not isinstance(fault, (RootCrack, Chip)):
        what = fault.describe() if hasattr(fault, "describe") else repr(fault)
        raise ParameterError(f"the 2D FE check takes a crack or a flat chip (got {what})")
    gear = pair.pinion if fault.gear == "pinion" else pair.gear
    fault.validate(gear)
    if isinstance(fault, RootCrack):
        if fault.is_empty:
            raise ParameterError(f"the 2D FE crack needs depth > 0 and angle > 0 (got {fault.describe()})")
        if fault.q_end != fault.depth or fault.width(gear) < gear.face_width:
            raise ParameterError(f"the 2D FE model holds a uniform crack through the face only (got {fault.describe()})")
    elif fault.shape != "flat" or not fault.whole_face(gear):
        raise ParameterError(f"the 2D FE model holds a flat chip across the whole face only (got {fault.describe()})")


def _split_seam(mesh, tip, mouth, tol):
    """The mesh with the nodes on the segment tip–mouth (except the tip) duplicated and the
    elements on the +n side moved onto the copies; also (originals, copies, normal)."""
    from skfem import MeshTri

    p, t = mesh.p.copy(), mesh.t.copy()
    d = (mouth - tip) / np.linalg.norm(mouth - tip)
    n = np.array([d[1], -d[0]])
    rel = p.T - tip
    along = rel @ d
    off = rel @ n
    length = float(np.linalg.norm(mouth - tip))
    on = np.flatnonzero((np.abs(off) < tol) & (along > tol) & (along < length + tol))
    if on.size < 2:
        raise GeometryError(f"the crack seam holds {on.size} mesh nodes: the line was not embedded")
    copies = np.arange(p.shape[1], p.shape[1] + on.size)
    remap = np.full(p.shape[1], -1)
    remap[on] = copies
    centroid = p[:, t].mean(axis=1)
    plus = ((centroid.T - tip) @ n) > 0
    touched = np.isin(t, on).any(axis=0) & plus
    sub = t[:, touched]
    sub = np.where(remap[sub] >= 0, remap[sub], sub)
    t[:, touched] = sub
    p = np.hstack([p, p[:, on]])
    return MeshTri(p, t), on, copies, n


def _drop_above(mesh, y_cut, half_width):
    """The mesh without the elements of tooth 0 above y = ``y_cut`` (|x| < ``half_width``)."""
    from skfem import MeshTri

    c = mesh.p[:, mesh.t].mean(axis=1)
    keep = ~((c[1] > y_cut) & (np.abs(c[0]) < half_width))
    used, t = np.unique(mesh.t[:, keep], return_inverse=True)
    return MeshTri(np.ascontiguousarray(mesh.p[:, used]), np.ascontiguousarray(t.reshape(3, -1)))


@dataclass(frozen=True, eq=False)  # holds arrays: identity, not elementwise ==
class FaultedToothFE:
    """FE and PEM compliance of a healthy and a faulted tooth 0 at contact positions.

    Attributes
    ----------
    fault
        The :class:`RootCrack` or :class:`Chip`.
    roll, radius, height
        Roll angle ξ, radius (m) and height above the root section (m) of each contact.
    fe_healthy, fe_faulted
        FE section compliance (bending + shear + axial + body), m/N, on one mesh.
    pem_healthy, pem_faulted
        PEM tooth compliance (bending + shear + axial + foundation, straight root), m/N.
    min_opening_ratio
        Crack only: the least normal opening of the seam over its nodes and the loads,
        divided by the largest (≥ 0: the faces never interpenetrate); NaN for a chip.
    fe_crack_length_m
        Crack only: the FE crack's length from the tip to the rack-cut surface, m.
    n_dofs
        Degrees of freedom of the faulted model.
    wall_time_s
        Mesh + both solves, s.
    """

    fault: object
    roll: np.ndarray
    radius: np.ndarray
    height: np.ndarray
    fe_healthy: np.ndarray
    fe_faulted: np.ndarray
    pem_healthy: np.ndarray
    pem_faulted: np.ndarray
    min_opening_ratio: float = math.nan
    fe_crack_length_m: float = math.nan
    n_dofs: int = 0
    wall_time_s: float = 0.0

    @property
    def fe_increase_percent(self) -> np.ndarray:
        """100 (c_faulted / c_healthy − 1), FE."""
        return 100.0 * (self.fe_faulted / self.fe_healthy - 1.0)

    @property
    def pem_increase_percent(self) -> np.ndarray:
        """100 (c_faulted / c_healthy − 1), PEM."""
        return 100.0 * (self.pem_faulted / self.pem_healthy - 1.0)

    def rows(self, case: str) -> list[dict]:
        """One CSV row per contact position (units in the keys)."""
        out = []
        for j in range(self.roll.size):
            out.append({
                "case": case, "fault": self.fault.describe(), "radius_m": float(self.radius[j]),
                "height_m": float(self.height[j]), "fe_healthy_m_per_N": float(self.fe_healthy[j]),
                "fe_faulted_m_per_N": float(self.fe_faulted[j]), "pem_healthy_m_per_N": float(self.pem_healthy[j]),
                "pem_faulted_m_per_N": float(self.pem_faulted[j]),
                "fe_increase_percent": float(self.fe_increase_percent[j]),
                "pem_increase_percent": float(self.pem_increase_percent[j]),
                "fe_crack_length_m": self.fe_crack_length_m, "min_opening_ratio": self.min_opening_ratio,
                "n_dofs": self.n_dofs, "wall_time_s": self.wall_time_s,
            })
        return out


def faulted_tooth_fe(
    pair: GearPair,
    fault,
    *,
    n_positions: int = 7,
    plane: Plane = "stress",
    elements_per_module: float = 8.0,
    line_load: float = DEFAULT_LINE_LOAD,
    anchor: str = "tip",
) -> FaultedToothFE:
    """FE against PEM compliance of a cracked or chipped tooth 0 along the path of contact.

    Parameters
    ----------
    pair
        The pair; the fault's ``gear`` side is the gear modelled (it needs a bore radius).
    fault
        A :class:`RootCrack` (uniform through the face) or a flat :class:`Chip` across the face.
    n_positions
        Contact positions spread evenly along the path of contact (≥ 2); for a chip only
        those whose Hertz band lies below the break are used.
    plane
        ``"stress"`` or ``"strain"``.
    elements_per_module
        Mesh density in the teeth (the crack tip gets 4× finer elements within 2 h).
    line_load
        F', N/m (sets the Hertz width only).
    anchor
        Crack placement, ``"tip"`` (the PEM's tip and ligament) or ``"surface"`` (length q from
        the rack-cut surface), :func:`crack_line`.

    Raises
    ------
    ParameterError
        ``pair`` not a GearPair, another fault kind, a corner chip or one over part of the
        face, a varying crack front, fewer than 2 positions, no contact below a chip.
    """
    if not isinstance(pair, GearPair):
        raise ParameterError(f"pair={type(pair).__name__} must be a GearPair")
    check_elements_per_module(elements_per_module)
    if isinstance(n_positions, bool) or not isinstance(n_positions, int) or n_positions < 2:
        raise ParameterError(f"n_positions={n_positions!r} must be an integer >= 2")
    check_fault_2d(pair, fault)
    side = fault.gear
    gear = pair.pinion if side == "pinion" else pair.gear
    t0 = time.perf_counter()
    s = np.linspace(pair.contact_start, pair.contact_end, n_positions)
    roll = pair.pinion_roll(s) if side == "pinion" else pair.gear_roll(s)
    b = hertz_half_width(pair, s, line_load)
    height = gear.height_of_param(gear.param_of_roll(roll))
    h = gear.module / elements_per_module
    r_in = gear.bore_radius

    def clamped(x):
        return np.hypot(x[0], x[1]) < r_in * (1 + 1e-6)

    tol = 1e-9 * gear.module
    if isinstance(fault, RootCrack):
        tip, mouth = crack_line(gear, fault, anchor)
        healthy_mesh = sector_mesh(gear, elements_per_module=elements_per_module, seams=[(tip, mouth)],
                                   refine_points=[(tip, h / TIP_REFINEMENT, 2.0 * h)])
        faulted_mesh, on, copies, n = _split_seam(healthy_mesh, tip, mouth, tol)
        length = float(np.linalg.norm(mouth - tip))
    else:
        if fault.shape != "flat" or not fault.whole_face(gear):
            raise ParameterError(f"the 2D FE model holds a flat chip across the whole face only (got {fault.describe()})")
        y_cut = gear.root_projection + fault.height
        radius = gear.radius_of_roll(roll)
        below = radius * np.cos(gear.half_angle_at(radius)) + b < y_cut  # the whole Hertz band below the cut
        if not below.any():
            raise ParameterError(f"no contact position lies below the chip ({fault.describe()})")
        roll, b, height = roll[below], b[below], height[below]
        right = tooth_profile(gear).right
        end = _ray_hits_polyline((0.0, y_cut), (1.0, 0.0), right)
        cut = (np.array([-end[0], y_cut]), end)
        healthy_mesh = sector_mesh(gear, elements_per_module=elements_per_module, seams=[cut])
        faulted_mesh = _drop_above(healthy_mesh, y_cut, end[0] * (1 + 1e-6))
        length = math.nan
    kw = dict(clamped=clamped, plane=plane, line_load=line_load, n_section=12,
              elements_per_module=elements_per_module, mesh_time_s=0.0)
    res_h, _, _ = _solve_on_mesh(gear, healthy_mesh, roll, b, **kw)
    res_f, prob, u = _solve_on_mesh(gear, faulted_mesh, roll, b, **kw)
    opening = math.nan
    if isinstance(fault, RootCrack):
        nd = prob.basis.nodal_dofs
        jump = u[nd[:, copies]] - u[nd[:, on]]  # (2, nodes, loads): plus side minus minus side
        normal_open = np.einsum("i,ijk->jk", n, jump)
        opening = float(normal_open.min() / np.abs(normal_open).max())
    angle = roll - gear.base_half_angle
    pem_h = tooth_compliance(gear, angle).total
    pem_f = tooth_compliance(gear, angle, faults=[fault]).total
    return FaultedToothFE(
        fault=fault, roll=roll, radius=gear.radius_of_roll(roll), height=np.asarray(height),
        fe_healthy=res_h.compliance, fe_faulted=res_f.compliance, pem_healthy=pem_h, pem_faulted=pem_f,
        min_opening_ratio=opening, fe_crack_length_m=length, n_dofs=res_f.n_dofs,
        wall_time_s=time.perf_counter() - t0,
    )


def faulted_study(
    pair: GearPair,
    *,
    crack_depths=(0.5e-3, 1.0e-3, 2.0e-3, 3.0e-3),
    crack_angle: float = math.pi / 4,
    chip_fractions=(0.6, 0.8),
    anchors=("tip", "surface"),
    n_positions: int = 9,
    plane: Plane = "stress",
    elements_per_module: float = 8.0,
    progress=None,
) -> dict[str, FaultedToothFE]:
    """Case name → result: the crack series (45° from the root of pinion tooth 0) and the chip series (flat breaks
    at the given fractions of the tip height) of docs/fe.md.

    Parameters
    ----------
    pair
        The pair (pinion tooth 0 is faulted).
    crack_depths
        Crack depths q, m.
    crack_angle
        ν, rad.
    chip_fractions
        Break heights x_b as fractions of the pinion's tip height.
    anchors
        Crack placements run (:func:`crack_line`).
    n_positions, plane, elements_per_module
        As :func:`faulted_tooth_fe`.
    progress
        Optional callable taking a one-line status string.

    Raises
    ------
    ParameterError
        ``pair`` not a GearPair, depths, angle or fractions that are not finite numbers (> 0
        for depths and fractions), an unknown anchor, or a non-callable ``progress``; and as
        :func:`faulted_tooth_fe` (all before any meshing).
    """
    import math
    import warnings

    if not isinstance(pair, GearPair):
        raise ParameterError(f"pair={type(pair).__name__} must be a GearPair")
    for name, values in (("crack_depths", crack_depths), ("chip_fractions", chip_fractions)):
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise ParameterError(f"{name}={values!r} must be a list of numbers > 0")
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise ParameterError(f"{name}: {v!r} must be a finite number > 0")
    if isinstance(crack_angle, bool) or not isinstance(crack_angle, (int, float)) or not math.isfinite(crack_angle):
        raise ParameterError(f"crack_angle={crack_angle!r} rad must be a finite number")
    if isinstance(anchors, (str, bytes)) or not hasattr(anchors, "__iter__") or not set(anchors) <= {"tip", "surface"}:
        raise ParameterError(f"anchors={anchors!r} must be a list of 'tip' and/or 'surface'")
    if progress is not None and not callable(progress):
        raise ParameterError(f"progress={progress!r} must be a callable or None")

    from geardyn.errors import GeardynWarning

    cases = [(f"crack {q * 1e3:g} mm, {anchor}", RootCrack("pinion", 0, q, crack_angle), anchor)
             for anchor in anchors for q in crack_depths]
    cases += [(f"chip at {f:g} tip height", Chip("pinion", 0, f * pair.pinion.tip_height), "tip")
              for f in chip_fractions]
    out = {}
    for name, f, anchor in cases:
        if progress is not None:
            progress(name)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GeardynWarning)  # a crack past the centre line (none of the defaults)
            out[name] = faulted_tooth_fe(pair, f, n_positions=n_positions, plane=plane,
                                         elements_per_module=elements_per_module, anchor=anchor)
    return out
