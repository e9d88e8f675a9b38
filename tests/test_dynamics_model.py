"""6-DOF model: structure, parameters, modal analysis, closed forms.

Tolerances: matrix identities are exact up to floating-point round-off of entries of order
‖K‖ (relative 1e-14); closed-form frequencies carry the perturbation of the stiff/soft
springs used to realise the special case (stated per test).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from geardyn.dynamics import DynamicsParameters, from_mapping, modal_analysis
from geardyn.errors import ConfigError, ParameterError
from conftest import make_synthetic_model as make
from geardyn.presets import load_preset


@pytest.fixture(scope="module")
def classic(classic_dynamics):
    return classic_dynamics


def test_matrices_symmetric_and_rigid_mode_is_null(classic):
    model = make(*classic, dip=0.3)
    v = model.rigid_mode
    for k in (model.stiffness.min(), model.stiffness.max()):
        kmat, cmat = model.stiffness_matrix(k), model.damping_matrix(model.mean_mesh_damping)
        for a in (model.mass_matrix, kmat, cmat):
            np.testing.assert_allclose(a, a.T, rtol=0, atol=0)
        # round-off: r_b2·(r_b1/r_b2) differs from r_b1 in the last bit, times ‖K‖; a row of 6
        # terms each within ~3 roundings of max|K| max|v| (max|v| = 1): <= 18 u ≈ 2e-15 max|K|
        # (measured < 1e-3 ulp: the products cancel exactly here)
        assert np.max(np.abs(kmat @ v)) <= 1e-14 * np.max(np.abs(kmat))
        assert np.max(np.abs(cmat @ v)) <= 1e-14 * np.max(np.abs(cmat))
        # positive semi-definite with exactly one zero eigenvalue (the rigid rotation); a
        # backward-stable symmetric eigen-solver is within ~n eps ‖K‖ (1.3e-15 ‖K‖) of exact
        w = np.linalg.eigvalsh(kmat)
        assert w[0] >= -1e-12 * w[-1] and w[1] > 1e-9 * w[-1]
    # r_b1 − r_b2 (r_b1/r_b2): one rounding of r_b1 ≈ 0.03 m, 3e-18 m (measured: exactly 0)
    assert abs(model.mesh_vector @ v) < 1e-16
    # T_m − (r_b1/r_b2) T_m r_b2/r_b1: a few roundings of T_m (~1e-15 T_m; measured 0)
    assert abs(v @ model.forcing) < 1e-12 * model.params.input_torque  # static balance


def test_motor_and_load_rows_have_the_corrected_signs(classic):
    """Seed errata 10-11: motor row [.., -kp (θ1), .., +kp (θm), ..], load row -kg, +kg; load
    torque enters with a minus sign."""
    model = make(*classic)
    p = model.params
    ks = model.structural_stiffness
    np.testing.assert_array_equal(ks[4], [0, 0, -p.input_coupling_stiffness, 0, p.input_coupling_stiffness, 0])
    np.testing.assert_array_equal(ks[5], [0, 0, 0, -p.output_coupling_stiffness, 0, p.output_coupling_stiffness])
    assert model.forcing[4] == p.input_torque and model.forcing[5] < 0
    assert math.isclose(-model.forcing[5], p.input_torque * model.gear_base_radius / model.pinion_base_radius)


def test_reduced_basis_is_m_orthogonal_to_rigid_mode(classic):
    model = make(*classic)
    t = model.reduced_basis
    # an SVD's singular vectors are orthonormal to ~n eps (n = 6: 1.3e-15; measured 1 ulp)
    np.testing.assert_allclose(t.T @ t, np.eye(5), atol=1e-14)
    # and orthogonal to w = M v to ~n eps ‖w‖ (‖w‖ = 5.7e-3 kg m²: 8e-18; measured 4e-19,
    # the same with OpenBLAS's Haswell and Sandybridge kernels)
    assert np.max(np.abs(model.rigid_mode @ model.mass_matrix @ t)) < 1e-16


def test_static_deflection_closed_form(classic):
    """Constant k: δ = T_m/(r_b1 k) exactly, to the round-off of the 5×5 reduced solve.

    A backward-stable solve of K_r z = f is within n eps κ(K_r) ‖q‖ of exact (n = 5); κ is
    6e4 here (bearings 1e8 N/m against soft couplings), and δ = p·q cancels terms 24 x its
    value, so the bound is n eps κ Σ|p_i||q_i| ≈ 1.7e-9 δ. Measured: 4.8e-13 with OpenBLAS's
    Haswell kernel, 1.07e-12 with Sandybridge's (which failed the former rel_tol 1e-12).
    """
    pair, params = classic
    model = make(pair, params)
    k = 4.0e8
    q = model.static_deflection(k)
    dte = model.mesh_vector @ q
    t = model.reduced_basis
    err = 5 * np.finfo(float).eps * np.linalg.cond(t.T @ model.stiffness_matrix(k) @ t)  # relative to ‖q‖
    expected = params.input_torque / (model.pinion_base_radius * k)
    assert abs(dte - expected) <= err * (np.abs(model.mesh_vector) @ np.abs(q))
    # bearings carry the mesh force: y1 = -F/k1, y2 = +F/k2 (each within err ‖q‖∞)
    force = params.input_torque / model.pinion_base_radius
    assert abs(q[0] + force / params.pinion_bearing_stiffness) <= err * np.max(np.abs(q))
    assert abs(q[1] - force / params.gear_bearing_stiffness) <= err * np.max(np.abs(q))


def test_mesh_damping_from_ratio(classic):
    pair, params = classic
    model = make(pair, params)
    j1, j2 = params.pinion_inertia, params.gear_inertia
    r1, r2 = model.pinion_base_radius, model.gear_base_radius
    me = j1 * j2 / (j1 * r2**2 + j2 * r1**2)
    assert math.isclose(model.mean_mesh_damping, 2 * 0.07 * math.sqrt(model.mean_stiffness * me), rel_tol=1e-14)
    prop = make(pair, dataclasses.replace(params, mesh_damping_proportional=True))
    k = prop.stiffness[:5]
    np.testing.assert_allclose(prop.mesh_damping_at(k), prop.mean_mesh_damping * k / prop.mean_stiffness)
    direct = make(pair, dataclasses.replace(params, mesh_damping_ratio=None, mesh_damping=1234.0))
    assert direct.mean_mesh_damping == 1234.0  # exact: the given value is returned unchanged


def test_torsional_mesh_mode_closed_form(classic):
    """Lateral DOFs made rigid (k_b = 1e14 N/m) and couplings made soft (1e-3 N m/rad): the
    mesh mode tends to ω² = k (r_b1²/J1 + r_b2²/J2). The bearing compliance in series with
    the mesh shifts ω² by about k/k_b = 4e-6 relative, the couplings by kp/(k r_b1²) ~ 1e-8;
    tolerance 2e-5 on the frequency."""
    pair, params = classic
    p = dataclasses.replace(
        params, pinion_bearing_stiffness=1e14, gear_bearing_stiffness=1e14,
        input_coupling_stiffness=1e-3, output_coupling_stiffness=1e-3)
    k = 4.0e8
    model = make(pair, p)
    r1, r2 = model.pinion_base_radius, model.gear_base_radius
    expected = math.sqrt(k * (r1**2 / p.pinion_inertia + r2**2 / p.gear_inertia)) / (2 * math.pi)
    f = modal_analysis(model, stiffness=k).natural_frequencies
    closest = f[np.argmin(np.abs(f - expected))]
    assert abs(closest / expected - 1) < 2e-5


def test_modal_damping_matches_single_mode_estimate(classic):
    """For light damping ζ_i ≈ φ_iᵀ C φ_i / (2 ω_i) (first-order perturbation, error O(ζ²));
    the state-matrix ratios must agree within 0.2·ζ + 0.005 (ζ ≤ 0.15 here)."""
    model = make(*classic)
    res = modal_analysis(model)
    c = model.damping_matrix(model.mean_mesh_damping)
    w = 2 * math.pi * res.natural_frequencies
    est = np.einsum("ij,ik,kj->j", res.mode_shapes, c, res.mode_shapes) / (2 * w)
    assert np.all(np.abs(res.damping_ratios - est) < 0.2 * est + 0.005)
    assert np.all(res.damping_ratios > 0)
    # critical speeds: rpm = 60 f_n/(n z1)
    row = res.critical_speeds()[5]
    assert math.isclose(row["rpm"], 60 * row["natural_frequency_Hz"] / (row["harmonic"] * 19))


def test_from_mapping_units_and_errors(classic):
    cfg = load_preset("classic-19-48")
    table = dict(cfg.table("dynamics"))
    params = from_mapping(table)
    assert params.pinion_inertia == pytest.approx(4.3659e-4, rel=1e-12)
    assert params.input_coupling_damping == 2.0  # exact: "2 N m s/rad" is already SI, pint multiplies by 1
    assert from_mapping({**table, "pinion_mass": "960 g"}).pinion_mass == pytest.approx(0.96)
    with pytest.raises(ConfigError, match="unknown key"):
        from_mapping({**table, "pinion_mas": "1 kg"})
    with pytest.raises(ConfigError, match="missing"):
        from_mapping({k: v for k, v in table.items() if k != "load_inertia"})
    with pytest.raises(ConfigError, match="cannot be converted"):
        from_mapping({**table, "pinion_mass": "1 m"})
    with pytest.raises(ParameterError, match="pinion_mass=-1.0"):
        from_mapping({**table, "pinion_mass": "-1 kg"})
    with pytest.raises(ParameterError, match="exactly one"):
        from_mapping({**table, "mesh_damping": "100 N s/m"})


def test_parameters_validated():
    base = dict(pinion_mass=1, gear_mass=1, pinion_inertia=1e-3, gear_inertia=1e-3, motor_inertia=1e-3,
                load_inertia=1e-3, pinion_bearing_stiffness=1e8, gear_bearing_stiffness=1e8,
                pinion_bearing_damping=0, gear_bearing_damping=0, input_coupling_stiffness=1e4,
                output_coupling_stiffness=1e4, input_coupling_damping=0, output_coupling_damping=0,
                input_torque=10, mesh_damping_ratio=0.05)
    DynamicsParameters(**base)
    with pytest.raises(ParameterError, match=r"gear_bearing_damping=-1 must be"):
        DynamicsParameters(**{**base, "gear_bearing_damping": -1})
    with pytest.raises(ParameterError, match="input_torque=nan"):
        DynamicsParameters(**{**base, "input_torque": float("nan")})
    # the stiffness tables are drive-flank tables: a reverse torque is refused, zero is allowed
    with pytest.raises(ParameterError, match=r"input_torque=-20 N m must be >= 0.*coast flanks"):
        DynamicsParameters(**{**base, "input_torque": -20})
    DynamicsParameters(**{**base, "input_torque": 0.0})
    with pytest.raises(TypeError):
        DynamicsParameters(1, 2)  # keyword-only


def test_seed_table1_preset_is_stiff():
    """Erratum 4: the printed damping gives state eigenvalues of order 1e9 1/s."""
    cfg = load_preset("seed-table1")
    model = make(cfg.pair, from_mapping(cfg.table("dynamics")))
    assert modal_analysis(model).max_abs_eigenvalue > 1e8


def test_batched_expm_matches_scipy():
    """Taylor-19 scaling and squaring is accurate to a few ulp × cond, as scipy.s Padé expm;
    same algorithm. Both truncations are below eps; the s = log2‖A‖ squarings amplify the
    rounding by up to ~‖A‖ (the condition of exp), hence 1e-13 relative × max(1, ‖A‖) over
    norms 1e-2..1e2 (measured: 1 ulp at 1e-2, 2.3 at 1, 9-11 at 8, 1600 ulp = 3.5e-15 × 100
    at 100, the same with OpenBLAS's Haswell and Sandybridge kernels)."""
    import scipy.linalg

    from geardyn.dynamics.solvers._linalg import expm_batch

    rng = np.random.default_rng(7)
    for scale in (1e-2, 1.0, 8.0, 100.0):
        a = rng.standard_normal((20, 11, 11)) * scale / 11
        ref = scipy.linalg.expm(a)
        got = expm_batch(a)
        assert np.max(np.abs(got - ref)) <= 1e-13 * np.max(np.abs(ref)) * max(1.0, scale)
