"""``simulate --json`` fast by design (issue 17, item 12).

A steady-state result holds one period and builds its record on first read
(``simulate --json`` needs only the summary, computed over whole periods). Exact
comparisons throughout: the record is a copy of the period's rows (no arithmetic), the time
axis is the same ``arange(n) / fs``, and the summary of a lazy result runs the same
arithmetic as that of a result built from the full record (the max and min of the record
are those of its period: the same values). The fault breakpoints' distinct values are
found without ``np.unique`` (whose first call imports numpy.ma).
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from conftest import rpm
from geardyn.dynamics import simulate
from geardyn.dynamics.build import model_from_config
from geardyn.dynamics.summary import simulation_summary
from geardyn.presets import load_preset
from geardyn.stiffness.faults.severity import severity_layout

CHANNELS = ("displacement", "velocity", "acceleration", "dte", "mesh_force", "mesh_stiffness")


@pytest.fixture(scope="module")
def model():
    cfg = load_preset("classic-19-48")
    return model_from_config(cfg, faults=severity_layout(cfg.pair, 0.5, gear="pinion", tooth=0))


def _materialised(result):
    """The same result built from its full record (no period held): the reference."""
    return dataclasses.replace(result, period_samples=None)


@pytest.mark.parametrize("periods", [2.37, 3.0, 0.4], ids=["partial-period", "whole-periods", "under-a-period"])
def test_record_is_the_period_repeated(model, periods):
    probe = simulate(model, speed=rpm(3000), duration=0.01)
    st = simulate(model, speed=rpm(3000), duration=periods * probe.sampling.period_time)
    n, m = st.sampling.n_samples, st.period_samples
    assert m == st.sampling.samples_per_period
    assert (n > m) == (periods > 1)
    assert st.n_samples == n
    period = st.period
    for name in CHANNELS:
        rec = getattr(st, name)
        # reference: numpy's cyclic repetition of the period's rows
        ref = np.resize(period[name], (n,) + period[name].shape[1:])
        assert rec.shape == ref.shape and np.array_equal(rec, ref), name
        assert not rec.flags.writeable and not period[name].flags.writeable, name
        assert getattr(st, name) is rec  # built once
    assert np.array_equal(st.time, np.arange(n) / st.sampling.fs)
    assert st.time.size == n


def test_summary_needs_no_record_and_is_that_of_the_record(model):
    st = simulate(model, speed=rpm(3000), duration=0.2)
    assert st.sampling.n_samples >= 10 * st.period_samples
    lazy = simulation_summary(st)
    built = [name for name in (*CHANNELS, "time") if name in vars(st)]
    assert built == []  # the summary (and the fingerprint) read the period only
    full = _materialised(st)
    assert full.period_samples is None and full.period is None
    assert simulation_summary(full) == lazy  # bit for bit, every key
    assert lazy["max_mesh_force_N"] == float(np.max(full.mesh_force))
    assert lazy["min_mesh_force_N"] == float(np.min(full.mesh_force))
    assert lazy["n_samples"] == full.time.size


def test_summary_without_integrals_reads_the_record(model):
    """Without step integrals (summaries=False) the summary takes sample means over the
    window: from the record, built on demand, equal to those of the full record."""
    st = simulate(model, speed=rpm(3000), duration=0.05, solver="steady", summaries=False)
    assert not st.averages and st.period_samples is not None
    assert st.summary() == _materialised(st).summary()


def test_lazy_result_pickles_and_saves_the_full_record(model, tmp_path):
    st = simulate(model, speed=rpm(1000), duration=0.05)
    back = pickle.loads(pickle.dumps(st))
    for name in (*CHANNELS, "time"):
        assert np.array_equal(getattr(back, name), getattr(st, name)), name
    path = st.save(tmp_path / "run.csv")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape[0] == st.sampling.n_samples
    assert np.array_equal(data[:, 0], st.time)


def test_period_samples_must_match_the_channels(model):
    from geardyn.errors import ParameterError

    st = simulate(model, speed=rpm(3000), duration=0.01)
    assert st.period_samples == 1900
    with pytest.raises(ParameterError, match="period_samples=1901"):
        dataclasses.replace(st, period_samples=st.period_samples + 1)
    assert not hasattr(st, "no_such_channel")  # any other missing name: AttributeError


def test_sorted_unique_is_numpys_unique():
    """The fault breakpoints' distinct values (stiffness.compliance) without np.unique:
    the same values in the same order (exact: a sort and a comparison)."""
    from geardyn.stiffness.compliance import _sorted_unique

    rng = np.random.default_rng(17)
    for size in (0, 1, 2, 7, 50):
        x = rng.integers(-5, 5, size).astype(float) * 1e-3  # many repeats
        x[::3] = -0.0 * x[::3]  # signed zeros among them
        got, ref = _sorted_unique(x.copy()), np.unique(x)
        assert got.dtype == ref.dtype and np.array_equal(got, ref), size


# imported by numpy's np.unique (numpy.ma), importlib.resources' file reader (zipfile,
# threading), tempfile (random) and subprocess: none is needed by a command that only prints
NOT_IMPORTED = ("numpy.ma", "zipfile", "importlib.readers", "tempfile", "random", "subprocess", "threading")


def test_simulate_json_with_a_fault_skips_unneeded_standard_modules(tmp_path):
    import json
    import subprocess
    import sys

    code = ("import json, sys\nfrom geardyn.cli.main import main\n"
            "main(['simulate', '--preset', 'classic-19-48', '--severity', '0.5', '--rpm', '3000', '--duration', "
            "'0.05', '--json'])\nprint(json.dumps(sorted(sys.modules)), file=sys.stderr)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads(done.stdout)["n_faults"] > 0  # the faulted path ran
    modules = set(json.loads(done.stderr.strip().splitlines()[-1]))
    assert "numpy" in modules and not modules & set(NOT_IMPORTED), sorted(modules & set(NOT_IMPORTED))


def test_healthy_compliance_is_computed_once_and_is_the_same(monkeypatch):
    """A damaged table and its healthy twin share the healthy teeth's compliances (one
    computation, stiffness.mesh's cache): every array equal bit for bit to a computation
    without the cache (the same function on the same inputs)."""
    import geardyn.stiffness.mesh as mesh

    cfg = load_preset("classic-19-48")
    faults = severity_layout(cfg.pair, 0.5, gear="pinion", tooth=0)
    calls = []
    real = mesh.tooth_compliance
    monkeypatch.setattr(mesh, "tooth_compliance", lambda *a, **k: calls.append(k["faults"]) or real(*a, **k))
    monkeypatch.setattr(mesh, "_HEALTHY_COMPLIANCE", {})
    damaged = mesh.mesh_stiffness(cfg.pair, faults=faults)
    healthy = mesh.mesh_stiffness(cfg.pair)
    assert sum(1 for f in calls if not f) == 2  # pinion and gear, once each
    monkeypatch.setattr(mesh, "_HEALTHY_COMPLIANCE", {})
    fresh_healthy = mesh.mesh_stiffness(cfg.pair)
    monkeypatch.setattr(mesh, "_HEALTHY_COMPLIANCE", {})
    fresh_damaged = mesh.mesh_stiffness(cfg.pair, faults=faults)
    for got, ref in ((damaged, fresh_damaged), (healthy, fresh_healthy)):
        assert np.array_equal(got.k, ref.k) and np.array_equal(got.k_pair, ref.k_pair)
        assert got.healthy_compliance.keys() == ref.healthy_compliance.keys()
        for name, arr in got.healthy_compliance.items():
            assert np.array_equal(arr, ref.healthy_compliance[name]) and not arr.flags.writeable, name
    other = mesh.mesh_stiffness(cfg.pair, samples_per_mesh=64)  # other inputs: computed anew
    assert other.healthy_compliance["bending_pinion"].shape != healthy.healthy_compliance["bending_pinion"].shape
