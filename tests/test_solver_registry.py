"""The solver registry: one description per solver, read by simulate, auto, the size check
and the CLI. The tests register a throw-away solver (removed again afterwards) to show that
a new solver needs no edit anywhere else."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import make_synthetic_model as make
from conftest import rpm
from geardyn.cli.main import main
from geardyn.dynamics import simulate
from geardyn.dynamics.solvers import SOLVERS, SolverSpec, register_solver, resolve_solver, solver_names
from geardyn.dynamics.solvers import registry
from geardyn.errors import ParameterError


@pytest.fixture
def toy():
    """A solver that returns the static deflection at every sample, registered as 'toy'."""
    calls = []

    def check(sampling):
        if sampling.n_samples > 10_000:
            raise ParameterError("toy: at most 10,000 samples")

    @register_solver("toy", options={"gain"}, takes_initial=True, auto_priority=1000, check_size=check,
                     description="test double")
    def solve_toy(model, sampling, *, initial, progress, gain=1.0):
        calls.append(initial)
        q = np.tile(gain * model.static_deflection(), (sampling.n_samples, 1))
        return q, np.zeros_like(q), {"calls": len(calls)}

    yield calls
    del registry._REGISTRY["toy"]


def test_builtin_specs():
    assert solver_names()[0] == "auto"
    assert {"steady", "march", "scipy-rk45", "scipy-radau"} <= set(SOLVERS)
    assert SOLVERS["steady"].periodic and not SOLVERS["steady"].takes_initial
    assert not SOLVERS["scipy-rk45"].stiff_safe  # auto must never pick it
    assert resolve_solver("auto").name == "steady"
    assert resolve_solver("auto", initial="zero").name == "march"
    assert resolve_solver("auto", stiffness_angle="simulated").name == "scipy-radau"
    with pytest.raises(ParameterError, match="not one of auto"):
        resolve_solver("rk4")
    with pytest.raises(TypeError):
        SOLVERS["toy2"] = SOLVERS["march"]  # read-only view: register through the decorator


def test_bad_specs_refused():
    with pytest.raises(ParameterError, match="other than 'auto'"):
        SolverSpec(name="auto", solve=print)
    with pytest.raises(ParameterError, match="takes no initial state"):
        SolverSpec(name="x", solve=print, periodic=True, takes_initial=True)
    with pytest.raises(ParameterError, match="already registered"):
        register_solver("march")(print)


def test_a_new_solver_is_one_registration(toy, classic_dynamics, capsys):
    model = make(*classic_dynamics)
    # auto prefers it (highest priority), simulate passes its options and checks its size
    res = simulate(model, speed=rpm(1000), duration=0.01, solver="toy", gain=2.0)
    assert res.solver == "toy" and toy == ["static"]  # no initial: started from the static state
    np.testing.assert_allclose(res.displacement[0], 2.0 * model.static_deflection(), rtol=1e-15)
    assert resolve_solver("auto", initial="zero").name == "toy"
    with pytest.raises(ParameterError, match="does not take option"):
        simulate(model, speed=rpm(1000), duration=0.01, solver="toy", rtol=1e-3)
    with pytest.raises(ParameterError, match="at most 10,000 samples"):
        simulate(model, speed=rpm(1000), duration=1.0, solver="toy")
    # the CLI's --solver choices come from the registry
    assert "toy" in solver_names()
    code = main(["simulate", "--preset", "classic-19-48", "--rpm", "1000", "--duration", "0.01",
                 "--solver", "toy", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert '"solver": "toy"' in out
