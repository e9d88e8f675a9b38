"""The seed's errata (docs/errata.md), each with evidence
computed in this run where a number can show it, and the code and test that carry it."""

from __future__ import annotations

import math

import numpy as np

from geardyn.report.paper.core import PaperContext, PaperTable, PartResult

__all__ = ["compute_errata", "ERRATA", "seed_matrices"]

# number, topic, what the seed prints, what geardyn does, where it lives (code / test)
ERRATA = (
    (1, "Table 1", "Z1/Z2 = 30/90 with 'base circle' radii 30.1/76.1 mm",
     "the radii are the pitch radii of the classic 19/48 pair (m = 3.175 mm); seed-table1 keeps Z and R1, the "
     "figures use classic-19-48", "presets/seed-table1.toml"),
    (2, "Table 1", "no face width, module, bores, inertias, torque, mesh damping",
     "b = 16 mm, bores inside Sainsot's range, literature inertias of the 19/48 rig, T = 20 N m, ζ_mesh = 0.07",
     "presets [dynamics]"),
    (3, "Table 1", "bearing and coupling stiffness in N·s/m", "N/m and N·m/rad", "presets"),
    (4, "Table 1", "coupling damping 5e5 N·m·s/rad, bearing damping 1.8e5 N·s/m",
     "kept in seed-table1 (stiff: solved by steady/march/Radau, RK45 refused); classic-19-48 uses k = 6.56e8 N/m, "
     "c = 1.8e3 N·s/m", "dynamics.solvers; tests/test_dynamics_solvers.py"),
    (5, "Eq. 13", "k_h = πE(L − ΔL)/(4(1 − μ))", "πEL/(4(1 − ν²)) (Yang & Lin)",
     "compliance.hertz_stiffness; test_compliance.py::test_hertz_closed_form"),
    (6, "Eq. 14", "denominator '2EL cos α1 + sin³α'; additive −3ΔL_x/R_b in the bending integral",
     "2EL cos α1 sin³α2 (a product); the pit enters bending only through I_x",
     "compliance.straight_root_compliance; test_straight_root_closed_forms_against_quadrature"),
    (7, "Eqs. 15–16", "(α2 + α); cos²α1 twice; straight-root terms without 1/r_b; α1/α2 swapped",
     "(α2 − α); cos²α1 once; the 1/(E L r_b sin α2) factor; Tian/Wu/Liang labels",
     "compliance.involute_compliance; test_beam_form_equals_tian_integrands"),
    (8, "Eq. 12", "ΔI = ΔLδ³/12 + (A ΔA (h − δ/2))²/(A − ΔA)",
     "ΔI = ΔLδ³/12 + ΔA·A·(h − δ/2)²/(A − ΔA) (square on the lever arm), computed from the removed area's moments",
     "faults.base.section_properties; tests/test_pits.py"),
    (9, "Eqs. 17–18", "four components only (no fillet foundation)",
     "Sainsot's fillet-foundation term added by default; --no-foundation gives the seed's model",
     "test_mesh_stiffness.py::test_mean_within_iso6336"),
    (10, "Eqs. 7, 9", "θ_b for θ_L in Eq. 7; θ_4 for θ_2 and a wrong sign in Eq. 9",
     "J_L θ̈_L − k_g(θ2 − θL) − c_g(θ̇2 − θ̇L) = −T_L", "dynamics.model"),
    (11, "matrices", "motor and load rows with −c_p/−k_p on the diagonal, a missing coupling",
     "+k_p/+c_p and +k_g/+c_g on the diagonal: M, C, K symmetric, K v = 0 for the rigid rotation",
     "tests/test_dynamics_model.py"),
    (12, "Eq. 1", "x1, x2 in the kinetic energy, dropped from the model",
     "correct for isotropic bearings (x is decoupled from the line of action), said", "docs/dynamics.md"),
    (13, "Abstract, Conclusions", "the gear ratio dominates at low speed",
     "the results (Figs. 7–12) mean the contact ratio ε_α", "sensitivity parameters"),
    (14, "Table 2", "pit centre 0.00 / 0.52 / 1.05 rad, undefined",
     "root / pitch point / tip, placed by height on the flank with a documented phase mapping",
     "stiffness.seed_cases; docs/pitting.md"),
    (15, "Section 4", "'25 % / 50 % pitting' undefined", "severity = pitted fraction of the active flank, with "
     "deterministic layouts", "faults.severity; docs/pitting.md"),
    (16, "Figs. 4–12", "signal amplitudes in Hz; |S| undefined", "units stated; sensitivity defined", "report"),
    (17, "Section 4.3", "'pitch' for 'pit'", "pit", "report wording"),
)


def _evidence(ctx: PaperContext) -> dict[int, str]:
    from geardyn.dynamics.build import model_from_config
    from geardyn.dynamics.solvers.reference import estimate_explicit_steps
    from geardyn.stiffness import mesh_stiffness
    from geardyn.stiffness.compliance import hertz_stiffness
    from geardyn.stiffness.faults.pits import pitch_height
    from geardyn.stiffness.faults.severity import pitting_severity, severity_layout
    from geardyn.stiffness.iso6336 import iso6336_stiffness

    spm = ctx.settings.samples_per_mesh
    seed, classic = ctx.preset("seed-table1"), ctx.preset("classic-19-48")
    pin = classic.pair.pinion
    ev: dict[int, str] = {}
    ev[1] = (f"R2/R1 = 76.1/30.1 = {76.1 / 30.1:.4f} = 48/19 = {48 / 19:.4f}, not 90/30 = 3; 19/48 pitch radii at "
             f"m = 3.175 mm: {19 * 3.175 / 2:.2f} / {48 * 3.175 / 2:.2f} mm")
    ev[2] = "values and sources in the presets' comments (Table 1 above)"
    m = seed.table("dynamics")
    k1 = 6.56e7
    ev[3] = (f"with k = 6.56e7 N/m and m1 = 0.96 kg the bearing mode is at sqrt(k/m)/2π = "
             f"{math.sqrt(k1 / 0.96) / (2 * math.pi):.0f} Hz, a plausible value; as N·s/m it would be a damping")
    sm = ctx.cached("model:seed:healthy", lambda: model_from_config(seed, samples_per_mesh=spm))
    zeta = sm.modal.damping_ratios
    ev[4] = (f"seed-table1: |λ|max = {sm.modal.max_abs_eigenvalue:.3g} 1/s, modal ζ from {zeta.min():.3g} to "
             f"{zeta.max():.3g}; RK45 would need ≥ {estimate_explicit_steps(sm, 10.0):.3g} steps for 10 s "
             f"(printed coupling damping {m.get('coupling_damping')})")
    L, e, nu = pin.face_width, pin.youngs_modulus, pin.poisson_ratio
    right = float(hertz_stiffness(L, e, nu))
    printed = math.pi * e * L / (4 * (1 - nu))
    ev[5] = (f"L = {L * 1e3:g} mm: πEL/(4(1 − ν²)) = {right:.5g} N/m; the printed (1 − μ) form gives {printed:.5g} N/m "
             f"({printed / right:.3f}×)")
    ev[6] = ("'2EL cos α1 + sin³α' adds a force per length (EL) to a pure number, and 3ΔL_x/R_b is a pure number "
             "beside the length-cubed term: neither is dimensionally consistent")
    ev[7] = (f"without 1/r_b the straight-root term has units m²/N; for the 19-tooth pinion 1/r_b1 = "
             f"{1 / pin.base_radius:.1f} 1/m, the factor by which it would be wrong")
    ev[8] = _inertia_evidence(pin, pitch_height(classic.pair))
    four, full = (mesh_stiffness(classic.pair, samples_per_mesh=spm, foundation=f).mean for f in (False, True))
    iso = iso6336_stiffness(classic.pair).mesh
    ev[9] = (f"classic 19/48: PEM mean {four:.3g} N/m without the foundation ({four / iso:.2f}× ISO 6336-1 c_γα = "
             f"{iso:.3g} N/m), {full:.3g} N/m with it ({full / iso:.2f}×); more pairs in the validation section")
    ev[10] = "with θ_b and θ_4 undefined, Eqs. 7 and 9 cannot be integrated as printed"
    ev[11] = _matrix_evidence(ctx)
    ev[12] = "M, K, C of the x direction are diagonal and carry no mesh term for a spur pair with isotropic bearings"
    ev[13] = "the seed's Figs. 7–12 and Section 4.3 name ε_α (the contact ratio) as the dominant parameter"
    from geardyn.stiffness.faults.pits import mesh_phase_of_height
    from geardyn.stiffness.seed_cases import POSITIONS, ROW_RADIUS, SEED_PIT_CENTRE_RAD, position_height

    centres = []
    for name in POSITIONS:
        x = position_height(classic.pair, name, radius=ROW_RADIUS)
        centres.append(f"'{SEED_PIT_CENTRE_RAD[name]:.2f} rad' → {name}, {x * 1e3:.2f} mm from the root "
                       f"(phase {mesh_phase_of_height(classic.pair, x):.2f} of the meshing window)")
    ev[14] = "; ".join(centres)
    parts = []
    for s in (0.25, 0.5):
        pits = severity_layout(classic.pair, s)
        parts.append(f"{s:.0%}: {len(pits)} pits, severity {pitting_severity(pits, classic.pair):.4f}")
    ev[15] = "layouts on the classic pinion: " + "; ".join(parts)
    ev[16] = "the report states units on every axis and defines the sensitivity in its section"
    ev[17] = "wording only"
    return ev


def _inertia_evidence(gear, height: float) -> str:
    """ΔI of a surface strip at the pitch point: the seed's formula, the corrected one and a
    direct numerical integration of the remaining section."""
    alpha = float(gear.param_of_height(height))
    h = float(gear.half_thickness_of_param(alpha))
    L = gear.face_width
    dL, delta = 0.25 * L, 0.25e-3
    a0, dA = 2 * h * L, dL * delta
    arm = h - delta / 2
    correct = dL * delta**3 / 12 + dA * a0 * arm**2 / (a0 - dA)
    seed = dL * delta**3 / 12 + (a0 * dA * arm) ** 2 / (a0 - dA)
    # direct: the remaining section as a width profile b(y), integrated piecewise by Simpson's
    # rule with the strip edge as a node (exact for these polynomials), I about its own centroid
    from scipy.integrate import simpson

    pieces = ((np.linspace(-h, h - delta, 101), L), (np.linspace(h - delta, h, 101), L - dL))

    def moment(f):
        return sum(simpson(w * f(y), x=y) for y, w in pieces)

    area = moment(lambda y: np.ones_like(y))
    ybar = moment(lambda y: y) / area
    direct = (2.0 / 3.0) * h**3 * L - moment(lambda y: (y - ybar) ** 2)
    return (f"pinion at the pitch point (h_x = {h * 1e3:.3f} mm), strip ΔL = L/4, δ = 0.25 mm: direct integration "
            f"ΔI = {direct:.5g} m⁴, corrected formula {correct:.5g} m⁴ (rel. diff {abs(correct - direct) / direct:.1e}), "
            f"seed's formula {seed:.3g} (units m⁶, not m⁴)")


def seed_matrices(model, k: float, c: float) -> tuple[np.ndarray, np.ndarray]:
    """The seed's printed stiffness and damping matrices (DOF order y1, y2, θ1, θ2, θm, θL),
    entry by entry as printed, with this model's numbers.

    Parameters
    ----------
    model
        A :class:`~geardyn.dynamics.GearDynamicsModel` (bearings, couplings, base radii).
    k, c
        Mesh stiffness (N/m) and mesh damping (N s/m).
    """
    p = model.params
    r1, r2 = model.pinion_base_radius, model.gear_base_radius

    def matrix(b1, b2, cp, cg, t, load_diagonal):
        return np.array([
            [b1 + t, -t, r1 * t, -r2 * t, 0, 0],
            [-t, b2 + t, -r1 * t, r2 * t, 0, 0],
            [r1 * t, -r1 * t, r1**2 * t + cp, -r1 * r2 * t, -cp, 0],
            [-r2 * t, r2 * t, -r1 * r2 * t, r2**2 * t + cg, 0, -cg],
            [0, 0, -cp, 0, -cp, 0],  # printed: −c_p / −k_p on the diagonal
            [0, 0, 0, -cg, 0, load_diagonal],  # printed: +k_g in K, but nothing in C
        ], dtype=float)

    K = matrix(p.pinion_bearing_stiffness, p.gear_bearing_stiffness, p.input_coupling_stiffness,
               p.output_coupling_stiffness, k, p.output_coupling_stiffness)
    C = matrix(p.pinion_bearing_damping, p.gear_bearing_damping, p.input_coupling_damping,
               p.output_coupling_damping, c, 0.0)
    return K, C


def _matrix_evidence(ctx: PaperContext) -> str:
    from geardyn.dynamics.build import model_from_config

    cfg = ctx.preset("classic-19-48")
    model = ctx.cached("model:classic:healthy", lambda: model_from_config(cfg, samples_per_mesh=ctx.settings.samples_per_mesh))
    k, c = model.mean_stiffness, model.mean_mesh_damping
    v = model.rigid_mode
    K_s, C_s = seed_matrices(model, k, c)
    K, C = model.stiffness_matrix(k), model.damping_matrix(c)

    def rel(m, x):
        return float(np.linalg.norm(m @ x) / (np.linalg.norm(m) * np.linalg.norm(x)))

    sym = lambda m: float(np.max(np.abs(m - m.T)))  # noqa: E731
    neg = float(np.min(np.linalg.eigvalsh((K_s + K_s.T) / 2)))
    return (f"classic 19/48 at k̄ = {k:.3g} N/m: printed K has K[θm,θm] = {K_s[4, 4]:.3g} N m/rad, an eigenvalue "
            f"{neg:.3g} < 0 and |K v|/(|K||v|) = {rel(K_s, v):.1e} for the rigid rotation v; printed C has "
            f"C[θL,θL] = {C_s[5, 5]:g}, |C v|/(|C||v|) = {rel(C_s, v):.1e}. geardyn: asymmetry {sym(K):.0e} / "
            f"{sym(C):.0e}, |K v| ratio {rel(K, v):.0e}, |C v| ratio {rel(C, v):.0e}")


def compute_errata(ctx: PaperContext) -> PartResult:
    """The errata table with evidence.

    Parameters
    ----------
    ctx
        The report run's context.
    """
    ev = _evidence(ctx)
    rows = tuple({"number": n, "where_in_seed": topic, "seed_prints": seed, "geardyn_does": ours,
                  "evidence": ev.get(n, ""), "code_and_test": where} for n, topic, seed, ours, where in ERRATA)
    table = PaperTable(
        "errata", "E1", "Errata of the seed paper",
        "Every deviation from the seed, numbered as in the project's source list (docs/errata.md); the evidence "
        "column is computed in this run where a number can show the error.",
        (("number", "#", "d"), ("where_in_seed", "where", ""), ("seed_prints", "the seed prints", ""),
         ("geardyn_does", "geardyn does", ""), ("evidence", "evidence (this run)", ""),
         ("code_and_test", "code / test", "")),
        rows,
    )
    return PartResult(
        intro=["The seed is geardyn's specification, but several of its formulas and parameters are wrong or missing. "
               "geardyn implements the physics correctly and keeps a preset that follows the print where it still "
               "runs."],
        tables=[table], summary={"errata": len(rows)},
    )
