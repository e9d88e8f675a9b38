"""Fig. 3 and Tables 2–3 of the seed: the mesh stiffness of pitted teeth, and the claims on it."""

from __future__ import annotations

import numpy as np

from geardyn.report.paper.core import Claim, PaperContext, PaperFigure, PaperTable, PartResult, judge

__all__ = ["compute_stiffness", "fig3_dataset", "PRINTED_K_MAX", "VARIATION_RANGE"]

PRINTED_K_MAX = 6.8e8  # N/m, Fig. 3(a) text
K_MAX_TOLERANCE = 0.15  # relative, for "the printed maximum is reproduced"
VARIATION_RANGE = (2.5, 3.0)  # Fig. 3(b): "changes by a factor of 2.5 to 3 over one cycle"
RANGE_SLACK = 0.10  # relative slack on each end of that range
SEPARATION = 0.10  # Fig. 3(c): peak phases of root/pitch/tip must differ by this much (window fraction)
GROWTH = 2.0  # Table 3: "slight" at 0.10 → "large" at 0.50 means at least this factor in the largest loss
SIGNIFICANT_LOSS = 10.0  # %, "a significant loss of stiffness" (largest local loss)


def fig3_dataset(data):
    """The numbers of Fig. 3 as an ``xarray.Dataset`` on one revolution of the damaged gear.

    Parameters
    ----------
    data
        :class:`~geardyn.stiffness.seed_cases.Fig3Data`.
    """
    import xarray as xr

    h = data.healthy
    variables = {"k_healthy": ("angle", h.k, {"units": "N/m", "long_name": "healthy mesh stiffness"})}
    groups = {"position": data.positions, "severity": data.severities}
    for group, cases in groups.items():
        for name, c in cases.items():
            variables[f"k_{group}_{name.replace('%', 'pct')}"] = (
                "angle", c.table.k, {"units": "N/m", "long_name": f"{group} {name}: {len(c.pits)} pits"})
    for i, (d, c) in enumerate(data.depths.items()):
        variables[f"k_depth_{i}"] = ("angle", c.table.k, {"units": "N/m", "long_name": c.label, "depth_m": d})
    for i, (f, c) in enumerate(data.widths.items()):
        variables[f"k_width_{i}"] = ("angle", c.table.k, {"units": "N/m", "long_name": c.label,
                                                          "lost_width_fraction": f})
    return xr.Dataset(variables, coords={"angle": ("angle", h.angle, {"units": "rad", "long_name": "pinion rotation"})},
                      attrs={"pair": data.pair.describe(), "damaged_gear": data.gear, "damaged_tooth": data.tooth,
                             "samples_per_mesh": h.samples_per_mesh, "foundation": int(h.options.get("foundation", 1))})


def _fmt_pct(x: float) -> str:
    return f"{x:.2f} %"


def compute_stiffness(ctx: PaperContext) -> PartResult:
    """Fig. 3, Tables 2 and 3 computed on the classic 19/48 pair, with the seed's claims judged.

    Parameters
    ----------
    ctx
        The report run's context.
    """
    from geardyn.report.plot_faults import figure_fig3, pair_text
    from geardyn.stiffness import mesh_stiffness
    from geardyn.stiffness.seed_cases import fig3_data, table2, table3

    spm = ctx.settings.samples_per_mesh
    classic, seed = ctx.preset("classic-19-48"), ctx.preset("seed-table1")
    data = ctx.cached("fig3", lambda: fig3_data(classic.pair, samples_per_mesh=spm))
    t2, t3 = table2(data), table3(data)
    seed_k = mesh_stiffness(seed.pair, samples_per_mesh=spm, foundation=False)
    classic_4c = mesh_stiffness(classic.pair, samples_per_mesh=spm, foundation=False)
    h = data.healthy

    fig = PaperFigure(
        "fig3", "3", "Mesh stiffness, healthy and pitted",
        f"Mesh stiffness of the classic 19/48 pair ({pair_text(data.pair)}, fillet foundation included), pits on "
        f"pinion tooth {data.tooth}. (a) healthy over one pinion revolution; (b) the stiffness loss against healthy, "
        "100 (k_healthy − k)/k_healthy, of a row of 4 pits (r = 0.5 mm, δ = 0.25 mm) near the root, at the pitch "
        "point and near the tip, over one revolution: only the damaged tooth's meshes lose stiffness; (c) the same "
        "and the 25 % / 50 % severity layouts in the damaged tooth's meshing window; (d) pit depth "
        "0.10/0.25/0.50 mm; (e) pit width (lost fraction of the face width 0.10/0.25/0.50). The stiffness curves "
        "of (b)–(e) lie within a few per cent of each other, so their differences to healthy are drawn; each "
        "legend gives the curve's largest loss (Tables 2–3). Dashed lines split the window into the early, middle "
        "and late thirds that Table 2's timing names.",
        "Five panels: a periodic healthy mesh stiffness between about "
        f"{h.min / 1e8:.2f} and {h.max / 1e8:.2f} × 1e8 N/m, then stiffness losses in per cent whose peaks grow "
        "with pit width and severity and move from early to late in the meshing window as the pit moves from root "
        "to tip.",
        figure_fig3(data), fig3_dataset(data),
    )
    table2_t = PaperTable(
        "table2", "2", "When in the meshing cycle each pit position lowers the stiffness",
        "Table 2 computed: a row of 4 pits (r = 0.5 mm, δ = 0.25 mm) at the three positions the seed labels "
        "0.00 / 0.52 / 1.05 rad. Phases are fractions of the damaged tooth's meshing window (0 = engagement, "
        "1 = release); timing is the third of the window holding the largest loss.",
        (("position", "position", ""), ("seed_pit_centre_rad", "seed label (rad)", ".2f"),
         ("centre_height_mm", "centre height (mm)", ".3f"), ("centre_phase", "centre phase", ".3f"),
         ("onset_fraction", "loss onset", ".3f"), ("peak_fraction", "loss peak", ".3f"),
         ("release_fraction", "loss end", ".3f"), ("timing", "timing", ""),
         ("max_loss_percent", "largest loss (%)", ".3f"), ("window_mean_loss_percent", "window-mean loss (%)", ".3f")),
        tuple(t2),
    )
    table3_t = PaperTable(
        "table3", "3", "How much stiffness pit depth and width remove",
        "Table 3 computed: depths of 0.10/0.25/0.50 mm (row of 4 pits, r = 1 mm, at the pitch point) and widths as "
        "the lost fraction ΔL/L of the face (row of 4 pits, δ = 0.25 mm). Losses against the healthy pair.",
        (("series", "series", ""), ("value", "value", ".2f"), ("unit", "unit", ""),
         ("max_loss_percent", "largest loss (%)", ".3f"), ("window_mean_loss_percent", "window-mean loss (%)", ".3f"),
         ("mean_loss_percent", "loss of the mean (%)", ".4f"), ("k_min_N_per_m", "k min (N/m)", ".4g")),
        tuple(t3),
    )

    claims = []
    # Fig. 3(a): the printed maximum, against the seed's own four-component model
    rel = seed_k.max / PRINTED_K_MAX - 1
    claims.append(Claim(
        key="fig3a_kmax", ref="Fig. 3(a)", quote="The maximum stiffness (6.8×10^8 N/m) corresponds to the contact "
        "of two pairs of teeth",
        criterion=f"the seed's own model (four components, no fillet foundation, seed-table1 pair) gives a maximum "
                  f"within ±{K_MAX_TOLERANCE:.0%} of 6.8e8 N/m",
        result=(f"seed-table1, four components: max {seed_k.max:.3g} N/m ({rel:+.0%}), mean {seed_k.mean:.3g} N/m; "
                f"classic 19/48 four components: max {classic_4c.max:.3g} N/m; with the fillet foundation "
                f"(geardyn's default): max {h.max:.3g} N/m, mean {h.mean:.3g} N/m"),
        verdict=judge(abs(rel) <= K_MAX_TOLERANCE),
        why=(f"the value is of the four-component model's order ({rel:+.0%} on the seed's pair); with the fillet "
             f"foundation (erratum 9) the maximum is {PRINTED_K_MAX / h.max:.1f}× lower"),
    ))
    one = mesh_stiffness(data.pair, samples_per_mesh=spm)
    n_at_max, n_at_min = int(one.contact_count[np.argmax(one.k)]), int(one.contact_count[np.argmin(one.k)])
    claims.append(Claim(
        key="fig3a_contact", ref="Fig. 3(a)", quote="the maximum … corresponds to the contact of two pairs of "
        "teeth, while the minimum corresponds to contact of a single tooth",
        criterion="the healthy maximum lies in double contact and the minimum in single contact",
        result=f"pairs in contact at the maximum: {n_at_max}; at the minimum: {n_at_min} "
               f"(contact ratio ε_α = {data.pair.contact_ratio:.3f})",
        verdict=judge(n_at_max == 2 and n_at_min == 1),
    ))
    # Fig. 3(b): variation factor over a cycle
    ratios = {name: c.table.max / c.table.min for name, c in data.severities.items()}
    lo, hi = VARIATION_RANGE[0] * (1 - RANGE_SLACK), VARIATION_RANGE[1] * (1 + RANGE_SLACK)
    healthy_ratio = h.max / h.min
    claims.append(Claim(
        key="fig3b_factor", ref="Fig. 3(b)", quote="under 25% to 50% pitting fault … It changes by a factor of 2.5 to 3 "
        "over one cycle",
        criterion=f"k_max/k_min over a revolution lies in [{lo:.2f}, {hi:.2f}] (the stated range ±{RANGE_SLACK:.0%}) "
                  "for both severities",
        result=", ".join(f"{k}: {v:.2f}" for k, v in ratios.items()) + f" (healthy already {healthy_ratio:.2f}; "
               f"four-component model healthy {classic_4c.max / classic_4c.min:.2f})",
        verdict=judge(all(lo <= r <= hi for r in ratios.values())),
        why=(f"most of the variation ({healthy_ratio:.2f}×) is the single/double contact alternation of the healthy "
             "pair; the pits add one dip per revolution"),
    ))
    # Fig. 3(c): phase of the drop marks the pit position
    peaks = [row["peak_fraction"] for row in t2]
    ordered = all(b - a >= SEPARATION for a, b in zip(peaks[:-1], peaks[1:]))
    claims.append(Claim(
        key="fig3c_phase", ref="Fig. 3(c)", quote="The phase shift of the stiffness drops acts as a signature of the "
        "pit angular position",
        criterion=f"the loss peaks of root, pitch and tip pits follow each other in the meshing window, each at least "
                  f"{SEPARATION:.2f} of the window later",
        result="loss peak phases " + ", ".join(f"{r['position']} {r['peak_fraction']:.3f}" for r in t2),
        verdict=judge(ordered),
    ))
    # Fig. 3(d): depth
    depth_rows = [r for r in t3 if r["series"] == "depth"]
    kmins = [r["k_min_N_per_m"] for r in depth_rows]
    claims.append(Claim(
        key="fig3d_depth", ref="Fig. 3(d)", quote="increasing of the pitting depth from 0.10 to 0.50 leads to a "
        "decrease in the total stiffness amplitude",
        criterion="the minimum stiffness falls monotonically as the depth grows from 0.10 to 0.50 mm",
        result="k_min " + ", ".join(f"{r['value']:.2f} mm: {r['k_min_N_per_m']:.5g} N/m" for r in depth_rows)
               + f" (a {100 * (kmins[0] - kmins[-1]) / kmins[0]:.2f} % change)",
        verdict=judge(all(b < a for a, b in zip(kmins[:-1], kmins[1:]))),
        why=("in direction; the size of the effect is small, since the lost contact width, not the depth, drives "
             "the loss (Table 3)" if (kmins[0] - kmins[-1]) / kmins[0] < 0.01 else ""),
    ))
    # Table 2: timing by position, and the pitch point as the most severe
    expect = {"root": "early", "pitch": "middle", "tip": "late"}
    got = {r["position"]: r["timing"] for r in t2}
    claims.append(Claim(
        key="table2_timing", ref="Table 2", quote="near tooth root: early in the meshing cycle; around pitch point: "
        "middle; near tooth tip: … decreases near disengagement",
        criterion="the largest loss of the root / pitch / tip pits falls in the first / middle / last third of the "
                  "meshing window",
        result=", ".join(f"{k}: {v}" for k, v in got.items()),
        verdict=judge(got == expect),
    ))
    losses = {r["position"]: r["max_loss_percent"] for r in t2}
    claims.append(Claim(
        key="table2_severe", ref="Table 2", quote="0.52 rad, around pitch point: Most severe effect",
        criterion="the same pit row removes the most stiffness at the pitch point",
        result=", ".join(f"{k}: {_fmt_pct(v)}" for k, v in losses.items()) + " largest local loss",
        verdict=judge(max(losses, key=losses.get) == "pitch"),
    ))
    for series, label in (("depth", "Pitting depth"), ("width", "Pitting width")):
        rows = [r for r in t3 if r["series"] == series]
        first, last = rows[0]["max_loss_percent"], rows[-1]["max_loss_percent"]
        claims.append(Claim(
            key=f"table3_{series}", ref="Table 3", quote=f"{label} 0.10: slight stiffness reduction; 0.25: noticeable "
            "drop; 0.50: large stiffness loss, deep dips",
            criterion=f"the largest loss grows with the {series} and is at least {GROWTH:g}× larger at 0.50 than at 0.10",
            result=", ".join(f"{r['value']:.2f}: {_fmt_pct(r['max_loss_percent'])}" for r in rows),
            verdict=judge(all(b > a for a, b in zip([r["max_loss_percent"] for r in rows][:-1],
                                                    [r["max_loss_percent"] for r in rows][1:]))
                          and last >= GROWTH * first),
        ))
    sev = {k: c.summary for k, c in data.severities.items()}
    onset = sev.get("25%", {})
    claims.append(Claim(
        key="abstract_loss", ref="Abstract", quote="the onset of pitting leads to a significant loss of stiffness",
        criterion=f"at 25 % severity the largest local stiffness loss is at least {SIGNIFICANT_LOSS:g} %",
        result=(f"25 %: largest local loss {_fmt_pct(onset.get('max_loss_percent', float('nan')))}, loss of the "
                f"revolution mean {onset.get('mean_loss_percent', float('nan')):.3f} %"),
        verdict=judge(onset.get("max_loss_percent", 0.0) >= SIGNIFICANT_LOSS),
        why="local in the damaged tooth's window; the mean over a revolution hardly changes",
    ))
    grows = sev["50%"]["max_loss_percent"] > sev["25%"]["max_loss_percent"]
    claims.append(Claim(
        key="conclusion1", ref="Conclusion 1", quote="The progressive development of pitting leads to stiffness "
        "asymmetry and localized reductions",
        criterion="the largest local loss grows from 25 % to 50 % severity, and the loss is confined to the damaged "
                  "tooth's meshing window",
        result=(f"largest loss 25 %: {_fmt_pct(sev['25%']['max_loss_percent'])}, 50 %: "
                f"{_fmt_pct(sev['50%']['max_loss_percent'])}; window {sev['50%']['damaged_window_deg'][0]:.1f}–"
                f"{sev['50%']['damaged_window_deg'][1]:.1f}° of 360°"),
        verdict=judge(grows and _confined(data)),
    ))
    summary = {
        "pair": data.pair.describe(),
        "k_mean_N_per_m": h.mean, "k_min_N_per_m": h.min, "k_max_N_per_m": h.max,
        "seed_model_k_mean_N_per_m": seed_k.mean, "seed_model_k_max_N_per_m": seed_k.max,
        "severities": {k: {"k_mean_N_per_m": s["k_mean_N_per_m"], "mean_loss_percent": s["mean_loss_percent"],
                           "max_loss_percent": s["max_loss_percent"], "k_min_N_per_m": s["k_min_N_per_m"]}
                       for k, s in sev.items()},
        "positions": {r["position"]: {"max_loss_percent": r["max_loss_percent"], "timing": r["timing"]} for r in t2},
    }
    intro = [
        "The seed computes the mesh stiffness by the potential energy method with pits described by depth, radius "
        "and position, but never gives its cases numerically. geardyn fixes them (docs/pitting.md): pits sit on "
        "pinion tooth 0 of the classic 19/48 pair, the 25 % / 50 % levels are pitted fractions of the active flank, "
        "and the seed's 0.00 / 0.52 / 1.05 rad positions stand for root / pitch point / tip (erratum 14). Speed does "
        "not enter this quasi-static stiffness, so the seed's 100 rpm plays no role here.",
    ]
    return PartResult(intro=intro, figures=[fig], tables=[table2_t, table3_t], claims=claims,
                      summary={"stiffness": summary})


def _confined(data) -> bool:
    """The 50 % layout changes the stiffness only inside the damaged tooth's window."""
    from geardyn.stiffness.faults.summary import local_loss

    case = data.severities["50%"]
    start, end = (np.radians(v) for v in case.summary["damaged_window_deg"])
    one = _first_period(data)
    loss = local_loss(case.table, one)
    angle = case.table.angle
    outside = ~((angle >= start - 1e-12) & (angle <= end + 1e-12))
    return bool(np.all(np.abs(loss[outside]) < 1e-9))


def _first_period(data):
    from geardyn.stiffness import mesh_stiffness

    h = data.healthy
    return mesh_stiffness(data.pair, samples_per_mesh=h.samples_per_mesh, foundation=h.options.get("foundation", True))
