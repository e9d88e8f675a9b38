"""Severity definition and layouts, damage summary, the seed's Fig. 3 / Tables 2–3, fault plots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import ParameterError, PitGeometryError
from geardyn.stiffness import mesh_stiffness
from geardyn.stiffness.faults.pits import Pit, active_band, mesh_phase_of_height, validate_pits
from geardyn.stiffness.seed_cases import fig3_data, table2, table3, timing_class
from geardyn.stiffness.faults.severity import (
    SEVERITY_LEVELS,
    max_severity,
    parse_severity,
    pitting_evolution,
    pitting_severity,
    severity_grid,
    severity_layout,
    severity_levels,
)
from geardyn.stiffness.faults.summary import damage_summary

SPM = 40


@pytest.fixture(scope="module")
def healthy(classic_pair):
    return mesh_stiffness(classic_pair, samples_per_mesh=SPM)


@pytest.mark.parametrize("side", ["pinion", "gear"])
@pytest.mark.parametrize("s", [0.0, 0.01, 0.25, 0.5, 0.55])
def test_layout_has_the_requested_severity(classic_pair, side, s):
    pits = severity_layout(classic_pair, s, gear=side, tooth=3)
    # pitted area / active area, summed independently of the layout code: mouths are whole
    # discs inside the band, so pi r^2 each (round-off only)
    lo, hi = active_band(classic_pair, gear=side)
    assert all(lo <= p.height - p.radius and p.height + p.radius <= hi for p in pits)
    direct = sum(math.pi * p.radius**2 for p in pits) / (16e-3 * (hi - lo))
    assert direct == pytest.approx(s, abs=1e-12)
    assert pitting_severity(pits, classic_pair, gear=side, tooth=3) == pytest.approx(s, abs=1e-12)
    assert all(p.depth == pytest.approx(0.5 * p.radius, rel=1e-15) for p in pits)  # depth rule
    validate_pits(pits, classic_pair)


def test_levels(classic_pair):
    levels = severity_levels(classic_pair)
    assert list(levels) == ["healthy", "25%", "50%"] and levels["healthy"] == ()
    assert SEVERITY_LEVELS["25%"] == 0.25
    assert parse_severity("25%") == 0.25 and parse_severity(" 0.5 ") == 0.5 and parse_severity(1) == 1.0
    for bad in ("-1%", "1.5", "abc", math.nan, True):
        with pytest.raises(PitGeometryError):
            parse_severity(bad)


def test_severity_beyond_the_layout_is_rejected(classic_pair):
    s_max = max_severity(classic_pair)
    grid = severity_grid(classic_pair)
    # 3 rows x 9 columns of 0.9 * (cell side)/2 radius pits, checked by hand from the grid
    assert grid.order.shape == (27, 2)
    assert s_max == pytest.approx(27 * math.pi * grid.max_radius**2 / grid.active_area, rel=1e-14)
    severity_layout(classic_pair, s_max)
    with pytest.raises(PitGeometryError, match="exceeds the largest reachable"):
        severity_layout(classic_pair, min(1.0, s_max + 0.01))


def test_fill_order_starts_at_the_pitch_line(classic_pair):
    first = severity_layout(classic_pair, 0.01)
    assert len(first) == 1
    grid = severity_grid(classic_pair)
    from geardyn.stiffness.seed_cases import pitch_height

    x_p = pitch_height(classic_pair)
    assert abs(first[0].height - x_p) == pytest.approx(min(abs(grid.rows - x_p)), rel=1e-12)
    assert first[0].z == pytest.approx(8e-3, abs=grid.cell_width / 2 + 1e-12)


def test_evolution_is_nested_and_stiffness_falls(classic_pair, healthy):
    stages = pitting_evolution(classic_pair, severities=(0.02, 0.1, 0.25, 0.4, 0.5))
    for a, b in zip(stages[:-1], stages[1:]):
        assert b.n_pits >= a.n_pits
        # every pit of the earlier stage is kept, at least as large, in the later one
        for p, q in zip(a.pits, b.pits):
            assert (p.height, p.z) == (q.height, q.z) and q.radius >= p.radius
    ks = [mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=st.pits).k for st in stages]
    k0 = np.tile(healthy.k, 19)
    # nested removal of material can only soften the tooth (tolerance: round-off of the sums)
    assert np.all(ks[0] <= k0 * (1 + 1e-14))
    for a, b in zip(ks[:-1], ks[1:]):
        assert np.all(b <= a * (1 + 1e-14))
        assert np.mean(b) < np.mean(a)
    with pytest.raises(PitGeometryError, match="strictly increasing"):
        pitting_evolution(classic_pair, severities=(0.1, 0.1))


# --- damage summary ------------------------------------------------------------------------
def test_summary_keys_and_values(classic_pair, healthy):
    pits = severity_layout(classic_pair, 0.25, tooth=4)
    dam = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=pits)
    s = damage_summary(dam, healthy)
    k0 = np.tile(healthy.k, 19)
    loss = (k0 - dam.k) / k0
    assert s["max_loss_percent"] == pytest.approx(100 * loss.max(), rel=1e-12)
    assert s["k_min_N_per_m"] == pytest.approx(dam.k.min(), rel=1e-15)
    assert s["k_mean_N_per_m"] == pytest.approx(dam.k.mean(), rel=1e-15)
    assert s["mean_loss_percent"] == pytest.approx(100 * (k0.mean() - dam.k.mean()) / k0.mean(), rel=1e-9)
    start = math.degrees(4 * classic_pair.mesh_angle)
    assert s["damaged_window_deg"] == pytest.approx([start, start + math.degrees(classic_pair.contact_angle)], rel=1e-12)
    assert s["damaged_window_deg"][0] <= s["max_loss_angle_deg"] <= s["damaged_window_deg"][1]
    for key in ("loss_timing_fraction", "loss_peak_fraction", "loss_onset_fraction", "loss_release_fraction"):
        assert 0.0 <= s[key] < 1.0
    assert s["loss_onset_fraction"] <= s["loss_peak_fraction"] <= s["loss_release_fraction"]
    import json

    json.dumps(s)  # JSON-ready, no numpy scalars


def test_summary_wraps_the_last_tooth(classic_pair, healthy):
    # pinion tooth 18 engages at 18 T and releases after the end of the revolution
    dam = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=[Pit("pinion", 18, 6.5e-3, 8e-3, 0.5e-3, 0.2e-3)])
    s = damage_summary(dam, healthy)
    assert s["damaged_window_deg"][1] > 360.0
    assert s["loss_peak_fraction"] > 0.8  # a pit near the pinion tip: late, read across the wrap


def test_summary_rejects_mismatched_tables(classic_pair, healthy):
    dam = mesh_stiffness(classic_pair, samples_per_mesh=SPM, faults=[Pit("pinion", 0, 4e-3, 8e-3, 1e-3, 0.2e-3)])
    with pytest.raises(ParameterError, match="samples_per_mesh differ"):
        damage_summary(dam, mesh_stiffness(classic_pair, samples_per_mesh=SPM + 1))
    with pytest.raises(ParameterError, match="option foundation differs"):
        damage_summary(dam, mesh_stiffness(classic_pair, samples_per_mesh=SPM, foundation=False))
    with pytest.raises(ParameterError, match="has faults"):
        damage_summary(dam, dam)


def test_summary_of_no_damage(classic_pair, healthy):
    s = damage_summary(mesh_stiffness(classic_pair, samples_per_mesh=SPM), healthy)
    assert s["max_loss_percent"] == 0.0 and s["damaged_window_deg"] is None and s["damaged_teeth"] == []


# --- the seed's results ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def fig3(classic_pair):
    return fig3_data(classic_pair, samples_per_mesh=60)


def test_table2_timing(fig3):
    rows = {r["position"]: r for r in table2(fig3)}
    assert [rows[p]["timing"] for p in ("root", "pitch", "tip")] == ["early", "middle", "late"]
    assert rows["root"]["centre_phase"] < rows["pitch"]["centre_phase"] < rows["tip"]["centre_phase"]
    # the loss peaks while the contact crosses the pits: not before their centre (the contact
    # width loss is largest there, and the section loss weighs more as the contact climbs,
    # shifting the peak up the flank) and not past their upper edge; one sample = 1/(60 eps)
    sample = 1 / (60 * fig3.pair.contact_ratio)
    for name, r in rows.items():
        p = fig3.positions[name].pits[0]
        upper = mesh_phase_of_height(fig3.pair, p.height + p.radius)
        assert r["centre_phase"] - sample <= r["peak_fraction"] <= upper + sample
    assert [rows[p]["seed_pit_centre_rad"] for p in ("root", "pitch", "tip")] == [0.0, 0.52, 1.05]


def test_table2_reverses_on_the_gear(classic_pair):
    data = fig3_data(classic_pair, gear="gear", tooth=5, samples_per_mesh=30, depths=(), widths=())
    rows = {r["position"]: r["timing"] for r in table2(data)}
    assert rows == {"root": "late", "pitch": "middle", "tip": "early"}


def test_table3_losses_grow(fig3):
    rows = table3(fig3)
    assert rows[0]["series"] == "healthy" and rows[0]["max_loss_percent"] == 0.0
    for series in ("depth", "width"):
        sel = [r for r in rows if r["series"] == series]
        assert [r["value"] for r in sel] == sorted(r["value"] for r in sel)
        maxes = [r["max_loss_percent"] for r in sel]
        means = [r["window_mean_loss_percent"] for r in sel]
        assert all(b > a for a, b in zip(maxes[:-1], maxes[1:]))
        assert all(b > a for a, b in zip(means[:-1], means[1:]))
    assert timing_class(0.1) == "early" and timing_class(0.5) == "middle" and timing_class(0.9) == "late"


def test_fault_figures(fig3, classic_pair):
    from matplotlib.figure import Figure

    from geardyn.report.plot_faults import figure_fig3, figure_severity, plot_tooth_face

    assert isinstance(figure_fig3(fig3), Figure)
    pits = severity_layout(classic_pair, 0.5)
    fig = plot_tooth_face(pits, classic_pair)
    ax = fig.axes[0]
    assert len(ax.patches) == 2 + len(pits)  # flank outline, active band, one circle per pit
    levels = {"25%": severity_layout(classic_pair, 0.25), "50%": pits}
    tables = {k: mesh_stiffness(classic_pair, samples_per_mesh=20, faults=v) for k, v in levels.items()}
    fig = figure_severity(classic_pair, levels, healthy=mesh_stiffness(classic_pair, samples_per_mesh=20), tables=tables)
    assert len(fig.axes) == 3
