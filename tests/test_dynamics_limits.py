"""Run-size limits (checked before computing) and progress reporting of the solvers.

The limits are exact integer thresholds of :mod:`geardyn.dynamics.sampling` (2 GiB of output
arrays, 2e7 integration steps, 1e6 step propagators): the tests pick runs well above and
below them, so no numerical tolerance is involved.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from conftest import make_synthetic_model as make
from conftest import rpm
from geardyn.cli.main import main
from geardyn.dynamics import simulate
from geardyn.dynamics.sampling import choose_sampling
from geardyn.dynamics.sampling import (
    MAX_OUTPUT_BYTES,
    MAX_PROPAGATORS,
)
from geardyn.errors import ParameterError


@pytest.fixture(scope="module")
def model(classic_dynamics):
    return make(*classic_dynamics)


@pytest.fixture
def no_integration(monkeypatch):
    """Make every solver's work fail loudly: a run refused by a size limit never gets there
    (refused before computing, not by a MemoryError or a time-out)."""
    from geardyn.dynamics.solvers import exponential

    def refuse(*args, **kwargs):
        raise AssertionError("the run was not refused before integrating")

    monkeypatch.setattr(exponential, "step_propagators", refuse)
    monkeypatch.setattr("scipy.integrate.solve_ivp", refuse)


def test_output_memory_limit(model, no_integration):
    with pytest.raises(ParameterError, match=r"95,000,000 samples x 22 channels .* 2 GiB.*shorter duration"):
        simulate(model, speed=rpm(1500), duration=1000.0)  # 200 samples/mesh x 475 Hz x 1000 s
    # the longest record the message offers does run within the limit
    longest = float(re.search(r"at most ([\d.e+]+) s", _message(model, 1000.0)).group(1))
    s = choose_sampling(speed=rpm(1500), duration=longest, n_teeth_pinion=19, table_samples_per_mesh=200,
                        n_mesh_cycles=model.n_mesh_cycles,
                        max_natural_frequency=float(model.modal.natural_frequencies[-1]))
    assert s.output_bytes <= MAX_OUTPUT_BYTES * 1.001  # the offer is rounded to 3 digits


def _message(model, duration):
    try:
        simulate(model, speed=rpm(1500), duration=duration)
    except ParameterError as exc:
        return str(exc)
    raise AssertionError("not refused")


def test_steady_period_limit_and_march_alternative(model):
    # 0.01 rpm: a 316 s mesh period in ~2e7 steps for a 10 ms record
    with pytest.raises(ParameterError, match=r"steady solver integrates one whole stiffness period .*"
                                             r"[\d,]{9,} steps.*solver 'march'"):
        simulate(model, speed=rpm(0.01), duration=0.01)
    res = simulate(model, speed=rpm(0.01), duration=0.01, solver="march")  # builds only the record's steps
    assert res.sampling.steps_per_period > MAX_PROPAGATORS
    assert res.info["n_propagators"] <= res.sampling.record_steps < MAX_PROPAGATORS
    assert np.all(np.isfinite(res.dte))


def test_march_and_scipy_step_limit(model, no_integration):
    # 40 samples/mesh on the 200-node table: 5 steps per sample; 250 s at 1500 rpm = 23.75 M steps
    # with 4.75 M samples (0.78 GiB of output, under that limit)
    kw = dict(speed=rpm(1500), duration=250.0, samples_per_mesh=40, initial="static")
    for solver in ("march", "scipy-radau"):
        with pytest.raises(ParameterError, match=rf"{solver} would take 23,750,000 integration steps.*"
                                                 r"20,000,000.*shorter duration"):
            simulate(model, solver=solver, **kw)


def test_march_short_record_matches_full_period_propagators(model):
    # a record shorter than a period builds only its own propagators: the same steps, chained
    # in other blocks, so it equals the first part of a longer (> 1 period) march to round-off.
    # Round-off of N steps x_{k+1} = Φ x_k + Γ u_k with rows of n = 12 terms: <= N n eps of the
    # state per path (γ_n per step, not amplified by the damped propagator), twice that between
    # two paths, whatever the BLAS kernel's summation order or FMA. The DTE p·q is a difference
    # of terms up to Σ|p_i| max|q_i| (18 x max|DTE| here), so its round-off is relative to that
    # scale (measured: 130 ulp of it with OpenBLAS's Haswell kernel, 380 with Sandybridge's,
    # 1.5 x the former bound of 1e-12 max|DTE|).
    w = rpm(1000)
    short = simulate(model, speed=w, duration=0.002, solver="march", initial="static")
    long = simulate(model, speed=w, duration=0.01, solver="march", initial="static")
    assert short.sampling.record_steps < short.sampling.steps_per_period < long.sampling.record_steps
    n = short.time.size
    budget = 2 * short.sampling.record_steps * 12 * np.finfo(float).eps
    scale = np.abs(model.mesh_vector) @ np.max(np.abs(long.displacement[:n]), axis=0)
    np.testing.assert_allclose(short.dte, long.dte[:n], rtol=0, atol=budget * scale)


@pytest.mark.parametrize("argv,message", [
    (["--rpm", "1500", "--duration", "1000"], "GiB of output arrays"),
    (["--rpm", "0.01", "--duration", "0.01"], "steady solver integrates"),
    (["--rpm", "1", "--duration", "1", "--severity", "25%"], "steady solver integrates"),
])
def test_cli_refuses_oversized_runs(capsys, no_integration, argv, message):
    code = main(["simulate", "--preset", "classic-19-48", *argv, "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


class _RecordingBar:
    """Stands in for tqdm: records the bar position after every update."""

    instances: list = []

    def __init__(self, total=None, **kw):
        self.total, self.n, self.positions, self.totals = total, 0, [], [total]
        _RecordingBar.instances.append(self)

    def update(self, x=1):
        self.n += x
        self.positions.append(self.n)

    def refresh(self):
        self.positions.append(self.n)

    def reset(self, total=None):
        self.n, self.total = 0, total
        self.totals.append(total)

    def set_description(self, *a, **k):
        pass

    def close(self):
        pass


@pytest.fixture
def bars(monkeypatch):
    import tqdm

    _RecordingBar.instances = []
    monkeypatch.setattr(tqdm, "tqdm", _RecordingBar)
    return _RecordingBar.instances


def test_scipy_progress_advances_per_chunk_and_does_not_change_the_result(model, bars):
    kw = dict(speed=rpm(3000), duration=0.004, solver="scipy-rk45", initial="static", rtol=1e-8)
    on = simulate(model, progress=True, **kw)
    (bar,) = bars
    t_end = on.time[-1]
    pos = np.asarray(bar.positions)
    # ~50 chunks: the bar moves in steps of ~t_end/50 in simulated seconds, never backwards,
    # and passes through the middle (the old bar jumped to the end on solve_ivp's trial points)
    assert on.info["n_chunks"] == 50 and len(pos) == 50
    assert np.all(np.diff(pos) > 0) and math.isclose(pos[-1], t_end, rel_tol=1e-12)
    assert pos[0] < 0.05 * t_end and np.any((pos > 0.4 * t_end) & (pos < 0.6 * t_end))
    off = simulate(model, progress=False, **kw)
    np.testing.assert_array_equal(on.dte, off.dte)  # chunking does not depend on the flag


@pytest.mark.parametrize("solver,phases", [("steady", 3), ("march", 2)])
def test_fast_solver_progress_in_simulated_seconds(classic_dynamics, bars, solver, phases):
    pitted = make(*classic_dynamics, dip=0.3)
    kw = dict(speed=rpm(100), duration=0.2, solver=solver)
    if solver == "march":
        kw["initial"] = "static"
    on = simulate(pitted, progress=True, **kw)
    (bar,) = bars
    spans = [t for t in bar.totals[1:]]
    assert len(spans) == phases  # one reset per phase
    period = on.sampling.period_time
    if solver == "steady":
        assert all(math.isclose(s, period) for s in spans)
    else:  # propagators of the record (shorter than a period), then the stepping
        assert math.isclose(spans[-1], on.sampling.duration)
    assert max(bar.positions) <= max(spans) * (1 + 1e-12) and bar.positions[-1] == pytest.approx(spans[-1])
    off = simulate(pitted, progress=False, **kw)
    np.testing.assert_array_equal(on.dte, off.dte)
