"""Solvers against each other, closed forms and the stiff seed set.

Where the tolerances come from (measured, see docs/dynamics.md):
* scipy RK45 at rtol 1e-10 (atol scaled per component) is accurate to a few 1e-8 relative
  RMS in DTE on these runs: the march at half step (error ≈ 1/16 of the default's) lies
  within 7e-9..3e-8 of it. (At rtol 1e-9 RK45 itself is off by up to 1.6e-7.)
* Magnus-4 on the default grid has a DTE error of 1e-7..4e-7 relative RMS, estimated by step
  halving (the difference between substeps=1 and substeps=2). The tolerance 1e-6 leaves a
  factor 2.5 over the largest estimate; the same tests require the error to drop by ≥ 4×
  when the step is halved, which a mistake in k(t) or the matrices would not show.
* The steady state is the exact periodic solution of the same discrete propagators, so it
  equals the late part of a march to round-off (1e-10 after transients decay by ≥ 1e-12; the
  round-off budget is derived at test_steady_equals_late_march).
* Exact equality (assert_array_equal) only where the same code runs on the same inputs in
  the same process (recompute, auto = its explicit solver, a tiled period, a file read back).
"""

from __future__ import annotations


import numpy as np
import pytest

from geardyn.dynamics import from_mapping, load_dataset, recompute, simulate
from geardyn.errors import ParameterError, SolverError
from conftest import make_synthetic_model as make
from conftest import rpm
from geardyn.presets import load_preset


def rel_rms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)))


@pytest.fixture(scope="module")
def classic(classic_dynamics):
    return classic_dynamics


# duration: at least 2 mesh cycles, so that the dip (teeth 0 and 1) is inside the run
@pytest.mark.parametrize("speed_rpm,duration", [(100, 0.07), (1000, 0.012), (3000, 0.006)])
@pytest.mark.parametrize("dip", [0.0, 0.3], ids=["healthy", "pitted"])
def test_march_and_steady_agree_with_rk45(classic, speed_rpm, duration, dip):
    model = make(*classic, dip=dip)
    w = rpm(speed_rpm)
    ref = simulate(model, speed=w, duration=duration, solver="scipy-rk45", initial="static", rtol=1e-10)
    m1 = simulate(model, speed=w, duration=duration, solver="march", initial="static")
    assert rel_rms(m1.dte, ref.dte) < 1e-6  # the step order is tested in test_magnus_fourth_order
    assert rel_rms(m1.mesh_force, ref.mesh_force) < 1e-6
    # the steady state is RK45 started on the periodic orbit
    st = simulate(model, speed=w, duration=duration, solver="steady")
    q0, qd0 = st.displacement[0], st.velocity[0]
    ref_st = simulate(model, speed=w, duration=duration, solver="scipy-rk45", initial=(q0, qd0), rtol=1e-10)
    assert rel_rms(st.dte, ref_st.dte) < 1e-6


@pytest.mark.parametrize("dip", [0.0, 0.3], ids=["healthy", "pitted"])
def test_steady_equals_late_march(classic, dip):
    model = make(*classic, dip=dip)
    w = rpm(1000)
    # slowest decay rate ~ 2π·375 Hz·0.05 ≈ 120 1/s: 0.4 s damps transients by e^-48
    st = simulate(model, speed=w, duration=0.4, solver="steady")
    mr = simulate(model, speed=w, duration=0.4, solver="march", initial="zero")
    n = st.sampling.samples_per_period
    # Round-off only: the damped propagator forgets an error at the slowest decay rate σ, so the
    # march's rounding (n = 12 terms a row, γ_n per step) adds up over ~1/(σ dt) ≈ 530 steps,
    # not the 5e4 of the run: <= 2 · 530 · 12 eps ≈ 3e-12 of the DTE's scale Σ|p_i| max|q_i|
    # (~20 x its RMS), 6e-11 relative RMS, on any BLAS kernel (measured 1.4e-13..1.9e-13 with
    # OpenBLAS's Haswell and Sandybridge kernels). Accelerations weigh the highest mode by ω²
    # (measured 8e-12..9e-12).
    assert rel_rms(mr.dte[-n:], st.dte[-n:]) < 1e-10
    assert rel_rms(mr.acceleration[-n:, 0], st.acceleration[-n:, 0]) < 1e-8
    # a steady record is one period tiled (copies, no arithmetic)
    np.testing.assert_array_equal(st.dte[:n], st.dte[n:2 * n])


def test_constant_stiffness_steady_state_is_static(classic):
    """k constant: the steady DTE is T_m/(r_b1 k) with no oscillation (exponentials of a
    constant system are exact; round-off of the monodromy solve, 1e-10)."""
    pair, params = classic
    k = 4.0e8
    model = make(pair, params, k_single=k, k_double=k)
    st = simulate(model, speed=rpm(1500), duration=0.01, solver="steady")
    expected = params.input_torque / (model.pinion_base_radius * k)
    # round-off of the monodromy solve (I − Φ_T) x = b (backward stable: κ n eps of the state),
    # then the DTE p·q cancels terms 24 x its value: measured 1.3e-12 (OpenBLAS Haswell kernel),
    # 9.6e-13 (Sandybridge); 1e-10 leaves ~80 x for κ on other parameter sets
    np.testing.assert_allclose(st.dte, expected, rtol=1e-10)
    np.testing.assert_allclose(st.mesh_force, params.input_torque / model.pinion_base_radius, rtol=1e-10)


@pytest.mark.filterwarnings("ignore:the mesh force turns negative")  # free vibration about 0: expected
@pytest.mark.parametrize("solver", ["march", "scipy-rk45"])
def test_free_response_energy_never_grows(classic, solver):
    """Without forcing and with constant k, E = ½q̇ᵀMq̇ + ½qᵀKq is non-increasing
    (dE/dt = −q̇ᵀCq̇ ≤ 0). Allowed rise: 1e-9 E0 per sample (integration error)."""
    import dataclasses

    pair, params = classic
    k = 4.0e8
    model = make(pair, dataclasses.replace(params, input_torque=0.0), k_single=k, k_double=k)
    q0 = np.array([1e-6, -2e-6, 3e-5, -1e-5, 2e-5, 0.0])
    res = simulate(model, speed=rpm(1000), duration=0.01, solver=solver, initial=(q0, np.zeros(6)),
                   **({"rtol": 1e-10} if solver == "scipy-rk45" else {}))
    m, kk = model.mass_matrix, model.stiffness_matrix(k)
    q, qd = res.displacement, res.velocity
    e = 0.5 * np.einsum("ni,ij,nj->n", qd, m, qd) + 0.5 * np.einsum("ni,ij,nj->n", q, kk, q)
    assert np.all(np.diff(e) <= 1e-9 * e[0])
    assert e[-1] < 0.5 * e[0]  # and it does decay


def test_magnus_fourth_order(classic, monkeypatch):
    """Halving the step divides the march error by ~16 (4th order): measured against the
    march at substeps=8 as reference, the ratio for substeps 1→2 must lie in [10, 22].
    The automatic substeps are switched off (infinite tolerances of the substep rule), so that each
    step is exactly two Magnus-4 substeps and the order of the method itself shows."""
    from geardyn.dynamics.solvers import _system

    monkeypatch.setattr(_system, "COMMUTATOR_TOL", float("inf"))
    monkeypatch.setattr(_system, "DELTA_TOL", float("inf"))
    model = make(*classic, dip=0.3)
    w = rpm(3000)
    runs = {s: simulate(model, speed=w, duration=0.01, solver="march", initial="static", substeps=s)
            for s in (1, 2, 8)}
    e1, e2 = rel_rms(runs[1].dte, runs[8].dte), rel_rms(runs[2].dte, runs[8].dte)
    assert 10 < e1 / e2 < 22


def test_seed_table1_is_handled(monkeypatch):
    """Eigenvalues ~1e9 1/s: RK45 refuses at once with a clear message; steady, march and
    Radau agree (Radau rtol 1e-9; Magnus error bounded as above)."""
    cfg = load_preset("seed-table1")
    model = make(cfg.pair, from_mapping(cfg.table("dynamics")), dip=0.3)
    w = rpm(1000)
    with monkeypatch.context() as patch:  # decided before integrating, not by timing out
        patch.setattr("scipy.integrate.solve_ivp", lambda *a, **k: pytest.fail("RK45 was started"))
        with pytest.raises(SolverError, match=r"scipy-rk45 would need at least .* steps.*stiff.*scipy-radau"):
            simulate(model, speed=w, duration=10.0, solver="scipy-rk45")
    st = simulate(model, speed=w, duration=10.0)  # auto → steady, the full 10 s record
    assert st.solver == "steady" and np.all(np.isfinite(st.dte))
    dur = 0.004
    ra = simulate(model, speed=w, duration=dur, solver="scipy-radau", initial="static", rtol=1e-9)
    mr = simulate(model, speed=w, duration=dur, solver="march", initial="static", substeps=4)
    assert rel_rms(mr.dte, ra.dte) < 1e-6
    # the steady state satisfies the same equations: Radau from its first sample follows it
    ra_st = simulate(model, speed=w, duration=dur, solver="scipy-radau",
                     initial=(st.displacement[0], st.velocity[0]), rtol=1e-9)
    n = ra_st.time.size
    assert rel_rms(st.dte[:n], ra_st.dte) < 1e-6


def test_auto_and_bad_options(classic):
    model = make(*classic)
    assert simulate(model, speed=rpm(1000), duration=0.01).solver == "steady"
    assert simulate(model, speed=rpm(1000), duration=0.01, initial="zero").solver == "march"
    with pytest.raises(ParameterError, match="solver='rk4'"):
        simulate(model, speed=rpm(1000), duration=0.01, solver="rk4")
    with pytest.raises(ParameterError, match="does not take"):
        simulate(model, speed=rpm(1000), duration=0.01, solver="march", rtol=1e-6)
    with pytest.raises(SolverError, match="no initial state"):
        simulate(model, speed=rpm(1000), duration=0.01, solver="steady", initial="zero")
    with pytest.raises(ParameterError, match="speed"):
        simulate(model, speed=-1.0, duration=0.01)
    with pytest.raises(TypeError):
        simulate(model, rpm(1000), 0.01)  # keyword-only


def test_sampling_rule(classic):
    model = make(*classic, dip=0.3)
    for speed_rpm in (100, 1000, 3000):
        res = simulate(model, speed=rpm(speed_rpm), duration=0.05)
        s = res.sampling
        from geardyn.dynamics import modal_analysis

        assert s.fs >= 10 * modal_analysis(model).natural_frequencies[-1]
        assert s.samples_per_mesh >= 32
        assert 200 % s.samples_per_mesh == 0 or s.samples_per_mesh % 200 == 0
        assert s.samples_per_period == s.samples_per_mesh * 19
        np.testing.assert_allclose(np.diff(res.time), 1 / s.fs, rtol=1e-9)


def test_dataset_netcdf_and_recompute(classic, tmp_path):
    model = make(*classic, dip=0.3)
    res = simulate(model, speed=rpm(3000), duration=0.01, solver="march", initial="static")
    ds = res.to_dataset()
    assert ds["y1"].attrs["units"] == "m" and ds["theta1_ddot"].attrs["units"] == "rad/s^2"
    assert ds["dte"].dims == ("time",) and ds["time"].attrs["units"] == "s"
    path = res.save(tmp_path / "run.nc")
    back = load_dataset(path)
    np.testing.assert_array_equal(back["dte"].values, res.dte)  # float64 written and read: no arithmetic
    again = recompute(path)
    assert again.solver == "march"
    np.testing.assert_array_equal(again.dte, res.dte)  # same inputs, same code, same process: every bit
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]  # no temporary left


def test_stiffness_at_simulated_angle(classic):
    # option of issue 4: k read at the simulated pinion angle Ωt + θ̃1 instead of Ωt. The
    # deviation θ̃1 (~1e-4 rad) is a small fraction of a table step, so the response changes
    # slightly: measurably (> 1e-6 relative) but far less than the response itself (< 5 %)
    pair, params = classic
    model = make(pair, params, dip=0.3)
    speed = rpm(1000)
    kw = dict(speed=speed, duration=0.01, solver="scipy-rk45", initial="static", rtol=1e-9)
    nominal = simulate(model, **kw)
    shifted = simulate(model, stiffness_angle="simulated", **kw)
    diff = rel_rms(shifted.dte, nominal.dte)
    assert 1e-6 < diff < 0.05
    assert shifted.options["stiffness_angle"] == "simulated"
    # k in the result is read at the simulated angle
    # the functions simulate calls (speed * time, simulated_angle, mesh_stiffness_at) on the
    # arrays it stored: the same code on the same inputs, every bit (a tolerance would have to
    # cover dk/dφ · ulp(φ) at the table's steep steps, ~1e-13 k)
    np.testing.assert_array_equal(
        shifted.mesh_stiffness,
        model.mesh_stiffness_at(model.simulated_angle(speed * shifted.time, shifted.displacement[:, 2])),
    )
    # the reading is Ωt + θ̃1 less the constant static θ̃1 (the deviation coordinates' rigid-mode
    # convention), so the mesh phase is the nominal one at static equilibrium
    theta_s = float(model.static_deflection()[2])
    assert model.static_pinion_rotation == theta_s != 0.0
    assert model.simulated_angle(1.0, theta_s) == 1.0  # exact: 1.0 + (x − x) is 1.0 in floating point
    with pytest.raises(ParameterError, match="nonlinear"):
        simulate(model, speed=speed, duration=0.01, solver="steady", stiffness_angle="simulated")
    with pytest.raises(ParameterError, match="must be 'nominal' or 'simulated'"):
        simulate(model, speed=speed, duration=0.01, solver="scipy-rk45", stiffness_angle="actual")


def test_auto_with_simulated_stiffness_angle_picks_radau(classic):
    # the nonlinear option rules out steady/march; auto takes the stiff-safe reference, from
    # the static deflection, exactly as an explicit scipy-radau run does
    model = make(*classic, dip=0.3)
    kw = dict(speed=rpm(3000), duration=0.002, stiffness_angle="simulated")
    auto = simulate(model, **kw)
    assert auto.solver == "scipy-radau" and auto.options["stiffness_angle"] == "simulated"
    explicit = simulate(model, solver="scipy-radau", initial="static", **kw)
    np.testing.assert_array_equal(auto.dte, explicit.dte)  # auto resolves to this very call: every bit
    with pytest.raises(ParameterError, match="cannot take it"):
        simulate(model, solver="steady", **kw)
