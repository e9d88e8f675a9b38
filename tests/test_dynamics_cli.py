"""``geardyn modes`` and ``geardyn simulate`` run in-process through ``geardyn.cli.main.main``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import cli_json
from geardyn.cli.main import main


def run_json(capsys, argv):
    return cli_json(capsys, argv)


def test_modes_json_and_plot(capsys, tmp_path):
    plot = tmp_path / "campbell.png"
    data = run_json(capsys, ["modes", "--preset", "classic-19-48", "--json", "--plot", str(plot)])
    f = data["natural_frequencies_Hz"]
    assert len(f) == 5 and all(a < b for a, b in zip(f, f[1:]))
    assert all(0 < z < 1 for z in data["damping_ratios"])  # the shipped default is underdamped
    row = data["critical_speeds"][0]
    assert math.isclose(row["rpm"], 60 * row["natural_frequency_Hz"] / (row["harmonic"] * 19))
    assert plot.stat().st_size > 1000


def test_simulate_json(capsys):
    data = run_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "1500 rpm",
                             "--duration", "50 ms", "--json"])
    for key in ("mesh_frequency_Hz", "rms_dte_m", "rms_acc_y1_m_per_s2", "max_mesh_force_N",
                "natural_frequencies_Hz", "solver", "wall_time_s"):
        assert key in data
    assert data["solver"] == "steady"
    assert math.isclose(data["mesh_frequency_Hz"], 1500 / 60 * 19)
    # the mean DTE is the static deflection under the mean stiffness within the TVMS spread
    r_b1 = 0.0285666556718916
    static = 20.0 / (r_b1 * data["k_mean_N_per_m"])
    assert 0.7 * static < data["mean_dte_m"] < 1.3 * static


def test_simulate_pitted_writes_netcdf(capsys, tmp_path):
    import geardyn
    from geardyn.dynamics import DOF_NAMES, load_dataset, recompute

    out = tmp_path / "run.nc"
    data = run_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "3000", "--duration", "0.03",
                             "--severity", "25%", "--solver", "march", "--out", str(out), "--json"])
    assert data["n_faults"] > 0 and data["n_mesh_cycles"] == 19
    ds = load_dataset(out)
    assert ds.attrs["solver"] == "march" and "[dynamics]" in ds.attrs["config_toml"]
    # the summary integrates over every step of the record's whole stiffness periods (Boole on
    # each, docs/json.md: here one period of 19 meshes, 0.02 s of the 0.03 s); the file's samples
    # skip every second table node at 3000 rpm, so their plain RMS over the same window is
    # biased by ~1e-4
    per = data["samples_per_mesh"] * data["n_mesh_cycles"]
    window = ((data["n_samples"] - 1) // per) * per
    assert window == per
    assert math.isclose(float(np.sqrt(np.mean(ds["dte"].values[:window] ** 2))), data["rms_dte_m"], rel_tol=1e-3)
    again = recompute(out)
    run = geardyn.open_run(out)
    # bit for bit, every channel: the file alone reproduces the run
    for name in ("dte", "mesh_force", "mesh_stiffness"):
        assert np.array_equal(getattr(again, name), ds[name].values), name
    for i, dof in enumerate(DOF_NAMES):
        assert np.array_equal(again.displacement[:, i], run[dof]), dof
        assert np.array_equal(again.velocity[:, i], run[f"{dof}_dot"]), dof
        assert np.array_equal(again.acceleration[:, i], run[f"{dof}_ddot"]), dof
    assert len(run.faults) == data["n_faults"]
    assert run.fault_sources[0]["where"] == "--severity '25%'"


@pytest.mark.parametrize("argv,message", [
    (["--rpm", "-100", "--duration", "1"], "--rpm"),
    (["--rpm", "1000 kg", "--duration", "1"], "cannot be converted"),
    (["--rpm", "1000", "--duration", "0"], "--duration"),
    # pint reads Hz as 1/s, which would silently become rad/s (25 Hz -> 238.7 rpm)
    (["--rpm", "25 Hz", "--duration", "1"], '"25 Hz" is ambiguous'),
    (["--rpm", "1 kHz", "--duration", "1"], 'use "1500 rpm" or "157 rad/s"'),
    (["--rpm", "25 1/s", "--duration", "1"], "frequency without an angle"),
    (["--rpm", "1000", "--duration", "1", "--solver", "euler"], "invalid choice"),
    (["--rpm", "1000", "--duration", "1", "--out", "/no/such/folder/run.nc"], "does not exist"),
])
def test_simulate_bad_input(capsys, tmp_path, argv, message):
    code = main(["simulate", "--preset", "classic-19-48", *argv])
    out, err = capsys.readouterr()
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert out == ""


def test_simulate_stiff_rk45_refused_and_no_file_left(capsys, tmp_path):
    out = tmp_path / "run.nc"
    code = main(["simulate", "--preset", "seed-table1", "--rpm", "1000", "--duration", "10",
                 "--solver", "scipy-rk45", "--out", str(out)])
    _, err = capsys.readouterr()
    assert code == 2 and "stiff" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_simulate_seed_table1_steady(capsys):
    data = run_json(capsys, ["simulate", "--preset", "seed-table1", "--rpm", "1000", "--duration", "0.1", "--json"])
    assert data["solver"] == "steady" and math.isfinite(data["rms_dte_m"])


def test_simulate_negative_input_torque_refused(capsys, tmp_path):
    from geardyn.presets import load_preset

    text = load_preset("classic-19-48").text
    assert 'input_torque = "20 N m"' in text
    cfg = tmp_path / "reverse.toml"
    cfg.write_text(text.replace('input_torque = "20 N m"', 'input_torque = "-20 N m"'))
    code = main(["simulate", "--config", str(cfg), "--rpm", "1500", "--duration", "0.01", "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert "input_torque" in err and "coast flanks" in err and len(err.strip().splitlines()) == 1


def test_simulate_auto_with_simulated_stiffness_angle(capsys):
    data = run_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "3000", "--duration", "2 ms",
                             "--stiffness-angle", "simulated", "--json"])
    assert data["solver"] == "scipy-radau" and math.isfinite(data["rms_dte_m"])


def test_simulate_durations_without_float_noise(capsys):
    # 157 rad/s is not a whole number of samples per 0.5 s: the record is n/fs, reported to
    # 12 significant digits, and the requested duration is reported as given
    data = run_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "157 rad/s",
                             "--duration", "500 ms", "--json"])
    assert data["duration_s"] == 0.5  # exact: the JSON rounds to 12 digits, 0.5 is representable
    record = data["n_samples"] / data["fs_Hz"]
    assert data["record_length_s"] == float(f"{record:.12g}") and data["record_length_s"] != 0.5
    assert abs(data["record_length_s"] - 0.5) <= 0.5 / data["fs_Hz"]  # round(T fs) samples
    assert math.isclose(data["rpm"], 157 * 30 / math.pi, rel_tol=1e-11)
    data = run_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "1500", "--duration", "0.5", "--json"])
    assert data["duration_s"] == 0.5 and data["record_length_s"] == 0.5  # no 0.500001


def test_simulate_plot(capsys, tmp_path):
    plot = tmp_path / "run.svg"
    data = run_json(capsys, ["simulate", "--preset", "classic-19-48", "--rpm", "1500", "--duration", "0.05",
                             "--plot", str(plot), "--json"])
    assert data["plot"] == str(plot) and plot.stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.svg"]  # written atomically
    # a bad figure path is refused before computing, with one line and no file
    for bad, message in (("run.gif", "unknown figure format"), ("/no/such/folder/run.png", "does not exist")):
        code = main(["simulate", "--preset", "classic-19-48", "--rpm", "1500", "--duration", "0.05",
                     "--plot", str(tmp_path / bad) if not bad.startswith("/") else bad])
        _, err = capsys.readouterr()
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_plot_simulation_panels(classic_dynamics):
    # the time panels show 4 mesh periods (healthy) or one revolution (pitted); the spectrum
    # peaks at the marked mesh harmonic 1 (the steady state is f_mesh-periodic)
    from conftest import make_synthetic_model
    from geardyn.dynamics import simulate
    from geardyn.report.plot_dynamics import plot_simulation

    w = 1500 * math.pi / 30
    for dip, periods in ((0.0, 4), (0.3, 19)):
        res = simulate(make_synthetic_model(*classic_dynamics, dip=dip), speed=w, duration=0.1)
        fig = plot_simulation(res)
        ax_dte, _, ax_spec = fig.axes
        t = ax_dte.get_lines()[0].get_xdata()
        assert t.size == periods * res.sampling.samples_per_mesh
        f, a = ax_spec.get_lines()[0].get_xydata().T
        assert abs(f[np.argmax(a)] - res.sampling.mesh_frequency) < 1e-6 * res.sampling.mesh_frequency
        assert any("f_\\mathrm{mesh}" in txt.get_text() for txt in ax_spec.texts)


def test_negative_mesh_force_warns(classic_dynamics):
    # a strongly varying stiffness (1e8 / 6e8 N/m) with 0.5 % mesh damping, at 2650 rpm, swings
    # the mesh force negative (min about -3.7 kN): the library warns that contact loss is not
    # modelled; the healthy classic preset at 1000 rpm stays positive and silent
    import dataclasses
    import warnings

    from conftest import make_synthetic_model
    from geardyn.dynamics import simulate
    from geardyn.errors import GeardynWarning

    pair, params = classic_dynamics
    light = dataclasses.replace(params, mesh_damping_ratio=0.005)
    model = make_synthetic_model(pair, light, k_single=1e8, k_double=6e8, edge_fraction=0.01)
    with pytest.warns(GeardynWarning, match="mesh force turns negative"):
        run = simulate(model, speed=2650 * math.pi / 30, duration=0.01)
    assert float(run.mesh_force.min()) < 0
    with warnings.catch_warnings():
        warnings.simplefilter("error", GeardynWarning)
        simulate(make_synthetic_model(pair, params), speed=1000 * math.pi / 30, duration=0.01)


def test_json_carries_warnings_key(capsys):
    assert main(["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.02", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["warnings"] == [] and out["faults"] == []
