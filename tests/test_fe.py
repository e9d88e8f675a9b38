"""FE cross-check: manufactured checks of the FE code, then one coarse gear comparison.

The manufactured checks compare against closed-form elasticity solutions; the gear test only
checks what the FE must satisfy whatever the PEM says (kinematics identical to the PEM's,
convergence, plane strain stiffer than plane stress), plus where the FE lies relative to the
two PEM variants (the finding documented in docs/fe.md).
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

pytest.importorskip("skfem")
pytest.importorskip("gmsh")

from conftest import cli_json  # noqa: E402
from test_json_schema import check  # noqa: E402
from geardyn.cli.main import main  # noqa: E402
from geardyn.stiffness import mesh_stiffness  # noqa: E402
from geardyn.validation.fe.checks import cantilever_check, kirsch_check, observed_order  # noqa: E402
from geardyn.validation.fe.elastic import lame  # noqa: E402
from geardyn.validation.fe.mesh_stiffness import combine_pairs  # noqa: E402
from geardyn.validation.fe.tooth2d import contact_point, hertz_half_width, tooth_compliance_fe  # noqa: E402


def test_cantilever_converges_to_timoshenko_at_the_p2_rate():
    """P2 on a cubic exact field: displacement error O(h³) (observed order > 2.7 on
    2/4/8 rows), tip deflection (bending + shear) to 1e-5 on the finest mesh."""
    res = [cantilever_check(n) for n in (2, 4, 8)]
    order = observed_order([r.h for r in res], [r.displacement_error for r in res])
    assert np.all(order > 2.7)
    assert res[-1].quantity_error < 1e-5


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_kirsch_plate_converges(plane):
    """Chords of the hole limit P2 to O(h²) in displacement (observed > 1.7); the hoop stress
    at the hole (3σ) within 3 % on the finest of three meshes (h = a/10)."""
    res = [kirsch_check(h, plane=plane) for h in (0.4, 0.2, 0.1)]
    order = observed_order([r.h for r in res], [r.displacement_error for r in res])
    assert np.all(order > 1.7)
    errs = [r.quantity_error for r in res]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.03


def test_lame_plane_stress_reduces_lambda():
    lam, mu = lame(2e11, 0.3, "strain")
    lam_s, mu_s = lame(2e11, 0.3, "stress")
    assert mu_s == mu and lam_s == pytest.approx(2 * lam * mu / (lam + 2 * mu))
    # plane stress: the in-plane Young's modulus is E itself, 4μ(λ*+μ)/(λ*+2μ)
    assert 4 * mu * (lam_s + mu) / (lam_s + 2 * mu) == pytest.approx(2e11)


def test_contact_normal_is_the_involute_normal(classic_pair):
    """The analytic outward normal is perpendicular to the involute's chord direction (finite
    differences over Δξ = 1e-6: O(Δξ²) error) and points out of the tooth (+x)."""
    g = classic_pair.pinion
    xi = np.linspace(0.2, g.tip_roll_angle - 1e-3, 7)
    p, n = contact_point(g, xi)
    dp = contact_point(g, xi + 1e-6)[0] - contact_point(g, xi - 1e-6)[0]
    dp /= np.linalg.norm(dp, axis=1)[:, None]
    assert np.max(np.abs(np.sum(dp * n, axis=1))) < 1e-8
    assert np.all(n[:, 0] > 0)


def test_combine_pairs_reproduces_the_pem_kinematics(classic_pair):
    """The FE table is built from one pair's stiffness by combine_pairs; fed with the PEM's own
    healthy compliances it must give mesh_stiffness's table to round-off."""
    pem = mesh_stiffness(classic_pair, samples_per_mesh=64)
    c = pem.healthy_compliance
    k_pair = 1.0 / sum(c.values())
    np.testing.assert_allclose(combine_pairs(k_pair, 64), pem.k, rtol=1e-13)


def _expand_planes(obj: dict) -> dict:
    """docs/json.md writes the per-plane keys once as ``{plane}_...``: fold them back."""
    out = {}
    for k, v in obj.items():
        for plane in ("stress", "strain"):
            if k.startswith(plane + "_"):
                k = "{plane}_" + k[len(plane) + 1:]
        out[k] = v
    return out


def test_coarse_gear_comparison_through_the_cli(capsys, tmp_path, classic_pair):
    """One coarse FE (4 elements per module, ~8-12 k dofs per gear) through ``geardyn fe``: the
    FE mean lies between the PEM with and without the fillet foundation, and within 15 % of
    ISO 6336-1 (the full study: docs/fe.md); tables and figures are written. Plane strain is
    stiffer than plane stress (at most by 1/(1 − ν²) on the compliance)."""
    out = cli_json(capsys, ["fe", "--preset", "classic-19-48", "--plane", "stress", "--elements-per-module", "4",
                            "--out", str(tmp_path), "--json"])
    check(_expand_planes(out), "fe", present={"files"})
    assert out["strain_fe_k_mean_N_per_m"] is None and out["pitted_n_pits"] is None  # not run
    assert out["k_mean_N_per_m"] == out["stress_fe_k_mean_N_per_m"]
    assert out["stress_pem_k_mean_N_per_m"] < out["k_mean_N_per_m"] < out["stress_pem_no_foundation_k_mean_N_per_m"]
    # the trochoid root stiffens the PEM beam (wider fillet than the straight extension), so
    # it moves the PEM with foundation towards the FE, without the foundation away from it
    assert out["stress_pem_k_mean_N_per_m"] < out["stress_pem_trochoid_k_mean_N_per_m"] < out["k_mean_N_per_m"]
    assert out["stress_pem_trochoid_no_foundation_k_mean_N_per_m"] > out["stress_pem_no_foundation_k_mean_N_per_m"]
    assert abs(out["stress_iso_mean_error_percent"]) < 15
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["healthy.csv", "inputs.json", "profile_error.csv", "profile_error_stress.png", "tvms_stress.png"]
    with open(tmp_path / "healthy.csv") as fh:
        rows = list(csv.DictReader(fh))
    shares = [float(v) for k, v in rows[0].items() if k.startswith("fe_") and k.endswith("_percent")]
    assert sum(shares) == pytest.approx(100, rel=1e-5)
    # plane strain: stiffer by at most 1/(1 − ν²) = 1.099 on the compliance
    g = classic_pair.pinion
    s_mid = np.array([classic_pair.pitch_point])
    b = hertz_half_width(classic_pair, s_mid)
    xi = classic_pair.pinion_roll(s_mid)
    c_stress = tooth_compliance_fe(g, xi, half_width=b, plane="stress", elements_per_module=4).compliance
    c_strain = tooth_compliance_fe(g, xi, half_width=b, plane="strain", elements_per_module=4).compliance
    assert 1.0 < c_stress[0] / c_strain[0] < 1 / (1 - g.poisson_ratio**2) + 1e-9


def test_tooth_compliance_converges_under_refinement(classic_pair):
    """Three meshes (3, 6, 12 elements per module) at the pitch point: successive differences
    shrink (the observed order is positive), the finest two agree to 1 %."""
    g = classic_pair.pinion
    s_mid = np.array([classic_pair.pitch_point])
    b = hertz_half_width(classic_pair, s_mid)
    xi = classic_pair.pinion_roll(s_mid)
    c = [tooth_compliance_fe(g, xi, half_width=b, elements_per_module=e).compliance[0] for e in (3, 6, 12)]
    assert abs(c[2] - c[1]) < abs(c[1] - c[0])
    assert abs(c[2] / c[1] - 1) < 0.01


def test_cli_errors_are_one_line(capsys):
    assert main(["fe", "--preset", "classic-19-48", "--severity", "90%"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "severity" in err
    assert main(["fe", "--preset", "no-such-preset"]) == 2
