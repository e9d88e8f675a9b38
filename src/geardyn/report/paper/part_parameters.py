"""Table 1 of the seed (parameters): as printed, as geardyn runs it, and the modes it gives."""

from __future__ import annotations

import math

from geardyn.report.paper.core import Claim, PaperContext, PaperTable, PartResult
from geardyn.verdicts import BY_CONSTRUCTION, Registry, by_construction, decide

__all__ = ["CHECKS", "compute_parameters", "PRINTED"]

# The seed's Table 1 as printed (value, printed unit); the text of the row is its label.
PRINTED = {
    "youngs_modulus": ("Young's modulus E", "2.068e11 Pa"),
    "pressure_angle": ("pressure angle", "20°"),
    "poisson_ratio": ("Poisson's ratio", "0.3"),
    "n_teeth": ("number of teeth Z1 / Z2", "30 / 90"),
    "base_radius": ("base circle radius R1 / R2", "30.1 / 76.1 mm"),
    "mass": ("mass m1 / m2", "0.96 / 2.88 kg"),
    "bearing_stiffness": ("bearing stiffness k1 = k2", "6.56e7 N.s/m"),
    "bearing_damping": ("bearing damping c1 = c2", "1.8e5 N.s/m"),
    "coupling_stiffness": ("coupling stiffness kp = kg", "4.4e4 N.s/m"),
    "coupling_damping": ("coupling damping cp = cg", "5e5 N.m.s/rad"),
    "face_width": ("face width, module, bores, inertias, torque, mesh damping", "not printed"),
}
RK45_STEP_LIMIT = 2e7  # geardyn's limit for explicit integration (dynamics.sampling)
RATIO_TOLERANCE = 0.01  # radii "in the ratio of the tooth numbers": to 1 %

CHECKS = Registry("Table 1 as printed and the modes of the presets")


@CHECKS.check("table1_radii", ref="Table 1", quote="Number of teeth 30 / 90; base circle radius R1 = 30.1 mm, "
              "R2 = 76.1 mm",
              criterion=f"the radii of a gear pair are in the ratio of its tooth numbers (to {RATIO_TOLERANCE:.0%}); "
                        "decided by the printed numbers alone (no computation), so not counted",
              outcomes=(BY_CONSTRUCTION,))
def _table1_radii(x):
    (r1, r2), (z1, z2) = x["printed_radii_mm"], x["printed_teeth"]
    m, (c1, c2) = x["module_mm"], x["classic_teeth"]
    consistent = abs((r2 / r1) / (z2 / z1) - 1) < RATIO_TOLERANCE
    result = (f"R2/R1 = {r2 / r1:.3f}, Z2/Z1 = {z2 / z1:.3f}; the {c1}/{c2} pair with m = {m:g} mm has pitch radii "
              f"{c1 * m / 2:.2f} / {c2 * m / 2:.2f} mm")
    if consistent:
        return by_construction(result, "the printed radii agree with the printed tooth numbers")
    return by_construction(result, f"the printed geometry contradicts itself (R2/R1 = {r2 / r1:.3f} is not "
                                   f"Z2/Z1 = {z2 / z1:.3f}); geardyn keeps Z and R1 (seed-table1) and runs the figures "
                                   f"on the consistent {c1}/{c2} pair")


@CHECKS.check("table1_ode45", ref="Section 3 / Table 1",
              quote="solved numerically using the Runge-Kutta method (MATLAB ode45 integrator). Each simulation was "
                    "run for 10 s",
              criterion=f"an explicit Runge–Kutta run of the record with Table 1's damping is feasible (at most "
                        f"{RK45_STEP_LIMIT:.0e} steps, the stability bound t·|λ|max/3.3)")
def _table1_ode45(x):
    steps = x["steps_seed"]
    result = (f"seed-table1: |λ|max = {x['eig_seed_per_s']:.3g} 1/s → at least {steps:.3g} RK45 steps for "
              f"{x['record_s']:g} s; classic-19-48: {x['steps_classic']:.3g} steps")
    holds = steps <= RK45_STEP_LIMIT
    return decide(holds, result, "" if holds else (
        f"the printed coupling damping makes the equations so stiff that an explicit method needs "
        f"{steps / RK45_STEP_LIMIT:.3g}× the feasible number of steps: ode45 cannot have produced these records; "
        "geardyn solves them with stiff-capable methods and runs the figures on the classic 19/48 parameters"))


def _preset_values(cfg) -> dict[str, str]:
    from geardyn.dynamics import from_mapping

    pair = cfg.pair
    p = from_mapping(cfg.table("dynamics"), where=f"{cfg.source} [dynamics]")
    pin, gear = pair.pinion, pair.gear
    return {
        "youngs_modulus": f"{pin.youngs_modulus:.4g} Pa",
        "pressure_angle": f"{math.degrees(pin.pressure_angle):g}°",
        "poisson_ratio": f"{pin.poisson_ratio:g}",
        "n_teeth": f"{pin.n_teeth} / {gear.n_teeth}",
        "base_radius": f"{pin.base_radius * 1e3:.2f} / {gear.base_radius * 1e3:.2f} mm "
                       f"(pitch {pin.pitch_radius * 1e3:.2f} / {gear.pitch_radius * 1e3:.2f} mm)",
        "mass": f"{p.pinion_mass:g} / {p.gear_mass:g} kg",
        "bearing_stiffness": f"{p.pinion_bearing_stiffness:.3g} N/m",
        "bearing_damping": f"{p.pinion_bearing_damping:.3g} N s/m",
        "coupling_stiffness": f"{p.input_coupling_stiffness:.3g} N m/rad",
        "coupling_damping": f"{p.input_coupling_damping:.3g} N m s/rad",
        "face_width": (f"b = {pin.face_width * 1e3:g} mm, m = {pin.module * 1e3:g} mm, bores "
                       f"{pin.bore_radius * 1e3:g} / {gear.bore_radius * 1e3:g} mm, J1 = {p.pinion_inertia:.5g}, "
                       f"J2 = {p.gear_inertia:.5g}, Jm = {p.motor_inertia:g}, JL = {p.load_inertia:g} kg m², "
                       f"T = {p.input_torque:g} N m, ζ_mesh = {p.mesh_damping_ratio}"),
    }


def compute_parameters(ctx: PaperContext) -> PartResult:
    """Table 1 printed vs the two presets, the modes of both, and the claims on Table 1.

    Parameters
    ----------
    ctx
        The report run's context.
    """
    from geardyn.dynamics.build import model_from_config
    from geardyn.dynamics.solvers.reference import estimate_explicit_steps

    spm = ctx.settings.samples_per_mesh
    seed, classic = ctx.preset("seed-table1"), ctx.preset("classic-19-48")
    v_seed, v_classic = _preset_values(seed), _preset_values(classic)
    rows = tuple(
        {"parameter": label, "printed": printed, "seed_table1": v_seed[key], "classic_19_48": v_classic[key]}
        for key, (label, printed) in PRINTED.items()
    )
    t1 = PaperTable(
        "table1", "1", "Basic parameters: as printed and as run",
        "The seed's Table 1 as printed, the preset that follows it (seed-table1: printed tooth numbers, "
        "pinion base radius and damping, units corrected) and the physically consistent classic 19/48 pair "
        "that every figure of this report uses (see the errata for each difference).",
        (("parameter", "parameter", ""), ("printed", "seed prints", ""), ("seed_table1", "seed-table1 preset", ""),
         ("classic_19_48", "classic-19-48 preset (used)", "")),
        rows,
    )
    models = {
        "classic-19-48": ctx.cached("model:classic:healthy", lambda: model_from_config(classic, samples_per_mesh=spm)),
        "seed-table1": ctx.cached("model:seed:healthy", lambda: model_from_config(seed, samples_per_mesh=spm)),
    }
    modal_rows, summary = [], {}
    for name, model in models.items():
        modes = model.modal
        for i, (fn, zeta) in enumerate(zip(modes.natural_frequencies, modes.damping_ratios)):
            modal_rows.append({"preset": name, "mode": i + 1, "natural_frequency_Hz": float(fn),
                               "damping_ratio": float(zeta), "overdamped": "yes" if zeta >= 1 else "no"})
        summary[name] = {
            "k_mean_N_per_m": model.mean_stiffness,
            "natural_frequencies_Hz": [float(f) for f in modes.natural_frequencies],
            "damping_ratios": [float(z) for z in modes.damping_ratios],
            "max_abs_eigenvalue_per_s": modes.max_abs_eigenvalue,
        }
    t1b = PaperTable(
        "table1_modes", "1b", "Modes of the two parameter sets",
        "Undamped natural frequencies and modal damping ratios of the 6-DOF model at the mean healthy mesh "
        "stiffness (the rigid rotation of the drive line removed). The seed gives none.",
        (("preset", "preset", ""), ("mode", "mode", "d"), ("natural_frequency_Hz", "f_n (Hz)", ".1f"),
         ("damping_ratio", "ζ", ".3g"), ("overdamped", "overdamped", "")),
        tuple(modal_rows),
    )

    x = {"printed_radii_mm": (30.1, 76.1), "printed_teeth": (30, 90), "module_mm": 3.175, "classic_teeth": (19, 48),
         "record_s": ctx.settings.record_length,
         "steps_seed": estimate_explicit_steps(models["seed-table1"], ctx.settings.record_length),
         "steps_classic": estimate_explicit_steps(models["classic-19-48"], ctx.settings.record_length),
         "eig_seed_per_s": models["seed-table1"].modal.max_abs_eigenvalue}
    claims = [Claim.from_check(c, o) for c, o in CHECKS.judge(x)]
    intro = [
        "The seed's Table 1 cannot be run as printed: it mixes two gear pairs, labels stiffnesses with damping "
        "units and omits the face width, module, inertias, torque and mesh damping. geardyn keeps a preset that "
        "follows the print where it can (seed-table1) and runs every figure on the physically consistent classic "
        "19/48 pair whose radii and masses the table actually lists (classic-19-48).",
    ]
    return PartResult(intro=intro, tables=[t1, t1b], claims=claims, summary={"modes": summary})
