"""Figures of the dynamics: what the audit asked for, checked on the drawn artists."""

from __future__ import annotations

import numpy as np
import pytest

from geardyn.dynamics import modal_analysis
from geardyn.dynamics.build import model_from_config
from geardyn.presets import load_preset


def _modal(preset):
    return modal_analysis(model_from_config(load_preset(preset)))


@pytest.mark.parametrize("preset", ["classic-19-48", "seed-table1"])
def test_campbell_legend_covers_no_critical_speed_and_marks_overdamped(preset):
    from geardyn.report.plot_dynamics import plot_campbell

    modal = _modal(preset)
    fig = plot_campbell(modal)
    fig.canvas.draw()
    ax = fig.axes[0]
    legend = ax.get_legend()
    box = legend.get_window_extent()
    # every critical-speed marker drawn (underdamped or greyed) lies outside the legend box
    points = np.concatenate([line.get_xydata() for line in ax.get_lines() if line.get_marker() == "o"])
    assert len(points) > 0
    pixels = ax.transData.transform(points)
    inside = ((pixels[:, 0] >= box.x0 - 3) & (pixels[:, 0] <= box.x1 + 3)
              & (pixels[:, 1] >= box.y0 - 3) & (pixels[:, 1] <= box.y1 + 3))
    in_axes = (points[:, 0] <= ax.get_xlim()[1]) & (points[:, 1] <= ax.get_ylim()[1])
    assert not np.any(inside & in_axes)
    labels = [t.get_text() for t in legend.get_texts()]
    assert r"1$\times f_\mathrm{mesh}$" in labels
    mode_texts = [t.get_text() for t in ax.texts]
    for i, z in enumerate(modal.damping_ratios):
        assert ("overdamped" in mode_texts[i]) == (z >= 1)
    assert list(modal.overdamped) == [z >= 1 for z in modal.damping_ratios]


def test_overdamped_modes_in_modes_json_and_text(capsys):
    from geardyn.cli.main import main
    import json

    assert main(["modes", "--preset", "seed-table1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    # seed-table1's printed damping: every mode has zeta > 1 (6.3 to 6.3e4, docs/dynamics.md)
    assert data["overdamped"] == [1, 2, 3, 4, 5] and min(data["damping_ratios"]) > 1
    assert main(["modes", "--preset", "classic-19-48", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["overdamped"] == []
    assert main(["modes", "--preset", "seed-table1"]) == 0
    out = capsys.readouterr().out
    assert out.count("overdamped (no resonance)") == 5
