"""2D FE check of the crack and chip models (geardyn.validation.fe.faulted2d, docs/fe.md).

Default run: a coarse mesh (4 elements per module, 3 contact positions, ~10 k dofs per model,
about 1 s CPU per fault on the shared machine). The measured FE/PEM numbers are in
benchmarks/fe_study/faulted.csv; the study and the convergence check are ``-m slow``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

pytest.importorskip("skfem")
pytest.importorskip("gmsh")

from conftest import cli_json  # noqa: E402
from test_fe import _expand_planes  # noqa: E402
from test_json_schema import check  # noqa: E402
from geardyn.cli.main import main  # noqa: E402
from geardyn.errors import GeardynWarning, ParameterError  # noqa: E402
from geardyn.presets import load_preset  # noqa: E402
from geardyn.stiffness.faults.chip import Chip  # noqa: E402
from geardyn.stiffness.faults.crack import RootCrack  # noqa: E402
from geardyn.stiffness.faults.pits import Pit  # noqa: E402
from geardyn.validation.fe.faulted2d import _split_seam, crack_line, faulted_study, faulted_tooth_fe  # noqa: E402
from geardyn.validation.fe.tooth2d import sector_mesh  # noqa: E402


@pytest.fixture(scope="module")
def pair():
    return load_preset("classic-19-48").pair


@pytest.fixture(scope="module")
def cracked(pair):
    return {q: faulted_tooth_fe(pair, RootCrack("pinion", 0, q), n_positions=3, elements_per_module=4.0)
            for q in (0.5e-3, 1.0e-3)}


def test_crack_line_is_the_pems(pair):
    """The tip lies at the PEM's h_q = h_c − q sin ν and x_c − q cos ν (to round-off of a few
    ulp of 30 mm), the mouth on the rack-cut surface, up and out along ν; with
    ``anchor="surface"`` the crack is q long."""
    g = pair.pinion
    crack = RootCrack("pinion", 0, 1e-3)
    tip, mouth = crack_line(g, crack)
    assert tip[0] == pytest.approx(crack.tip_offset(g), abs=1e-15)
    assert tip[1] == pytest.approx(g.root_projection - 1e-3 * math.cos(math.pi / 4), abs=1e-14)
    d = (mouth - tip) / np.linalg.norm(mouth - tip)
    assert d == pytest.approx([math.sin(math.pi / 4), math.cos(math.pi / 4)], abs=1e-12)
    # the mouth is on the rack-cut outline: farther out than the PEM's straight root (h_c)
    assert np.linalg.norm(mouth - tip) > 1e-3
    tip_s, mouth_s = crack_line(g, crack, "surface")
    assert np.linalg.norm(mouth_s - tip_s) == pytest.approx(1e-3, rel=1e-12)
    assert mouth_s[1] == pytest.approx(g.root_projection, abs=1e-14)


def test_seam_duplicates_the_crack_nodes_but_the_tip(pair):
    """The seam: the embedded line holds mesh nodes; all but the tip are duplicated, the
    element count is unchanged, and every element keeps its vertices' coordinates exactly."""
    g = pair.pinion
    tip, mouth = crack_line(g, RootCrack("pinion", 0, 1e-3))
    h = g.module / 4.0
    mesh = sector_mesh(g, elements_per_module=4.0, seams=[(tip, mouth)], refine_points=[(tip, h / 4, 2 * h)])
    split, on, copies, n = _split_seam(mesh, tip, mouth, 1e-9 * g.module)
    assert on.size >= 3 and copies.size == on.size
    assert split.t.shape == mesh.t.shape
    assert split.p.shape[1] == mesh.p.shape[1] + on.size
    assert np.allclose(split.p[:, copies], mesh.p[:, on], rtol=0, atol=0)
    assert not np.any(np.linalg.norm(mesh.p[:, on].T - tip, axis=1) < 1e-9 * g.module)  # the tip stays one node
    # both sides of the line use the seam: some elements the originals, some the copies
    assert np.isin(split.t, on).any() and np.isin(split.t, copies).any()
    def area(m):
        p, t = m.p, m.t
        return 0.5 * ((p[0, t[1]] - p[0, t[0]]) * (p[1, t[2]] - p[1, t[0]])
                      - (p[0, t[2]] - p[0, t[0]]) * (p[1, t[1]] - p[1, t[0]]))

    # only coincident nodes relabelled (scikit-fem may permute an element's vertices: the
    # area from coordinate differences ~0.1 mm then differs by a few ulp)
    assert np.allclose(np.abs(area(split)), np.abs(area(mesh)), rtol=1e-12, atol=0)
    assert np.all(area(mesh) != 0)


def test_crack_opens_and_softens_the_tooth(cracked):
    """A crack on the loaded (tension) side opens under every load (so the contact-free seam
    is valid), makes the tooth more compliant in both models at every position, and a deeper
    crack more so."""
    for res in cracked.values():
        assert res.min_opening_ratio >= 0.0
        assert np.all(res.fe_increase_percent > 0) and np.all(res.pem_increase_percent > 0)
    assert np.all(cracked[1e-3].fe_increase_percent > cracked[0.5e-3].fe_increase_percent)
    assert np.all(cracked[1e-3].pem_increase_percent > cracked[0.5e-3].pem_increase_percent)


def test_crack_fe_and_pem_disagree_in_the_measured_way(cracked):
    """The recorded finding of docs/fe.md, checked on the coarse mesh: at the root of the
    contact path the FE increase is several times the PEM's (1 mm: +29 % vs +5 %; 4 vs 16
    elements per module changes the FE figure by < 1 point, faulted_convergence.csv), and
    along the path the FE increase falls while the PEM's rises."""
    res = cracked[1e-3]
    fe, pem = res.fe_increase_percent, res.pem_increase_percent
    assert fe[0] > 3 * pem[0]
    assert fe[0] > fe[-1] and pem[0] < pem[-1]


def test_chip_leaves_the_lower_contacts_alone(pair):
    """A tip broken off across the face: the PEM keeps the healthy compliance below the break
    bit for bit, and the FE changes it by less than 0.5 % (measured 0.03-0.08 % on this mesh,
    the section fit's resolution; the crack effects above are ≥ 5 %)."""
    g = pair.pinion
    res = faulted_tooth_fe(pair, Chip("pinion", 0, 0.7 * g.tip_height), n_positions=5, elements_per_module=4.0)
    assert 1 <= res.roll.size < 5  # the contacts above the break are dropped
    assert np.all(res.height < 0.7 * g.tip_height)
    assert np.array_equal(res.pem_faulted, res.pem_healthy)
    assert np.all(np.abs(res.fe_increase_percent) < 0.5)


@pytest.mark.parametrize("fault", [
    RootCrack("pinion", 0, 0.0),
    RootCrack("pinion", 0, 1e-3, depth_end=0.5e-3),
    RootCrack("pinion", 0, 1e-3, extent=8e-3),
    Chip("pinion", 0, 5e-3, shape="corner"),
    Chip("pinion", 0, 5e-3, width=4e-3),
    Pit("pinion", 0, 4e-3, 8e-3, 0.5e-3, 0.25e-3),
])
def test_faults_a_2d_model_cannot_hold_are_refused(pair, fault):
    """Zero or 3D crack fronts, corner and part-face chips, other kinds: one-line ParameterError."""
    with pytest.raises(ParameterError):
        faulted_tooth_fe(pair, fault, n_positions=3, elements_per_module=4.0)


def test_chip_above_every_contact_is_refused(pair):
    with pytest.raises(ParameterError, match="no contact position lies below"):
        faulted_tooth_fe(pair, Chip("pinion", 0, 1e-4), n_positions=3, elements_per_module=4.0)


def test_fe_command_refuses_a_fault_it_cannot_hold_before_meshing(capsys):
    """``geardyn fe --fault`` takes the grammar of every --fault; a spall or a crack front that
    varies along the face is refused in one line, exit code 2, before any FE work."""
    for spec in ("spall:phase=0.5,length=2mm,width=4mm,depth=0.2mm", "crack:depth=1mm,extent=5mm",
                 "chip:height=5mm,shape=corner"):
        assert main(["fe", "--preset", "classic-19-48", "--fault", spec]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "2D FE" in err
    assert main(["fe", "--preset", "classic-19-48", "--fault", "crack:depth=-1mm"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


@pytest.mark.slow
def test_fe_command_checks_a_crack_and_a_chip(capsys, tmp_path):
    """``geardyn fe --fault`` on the coarse mesh: the JSON ``faults`` list as in docs/json.md,
    the crack softens the tooth in both models, the chip's PEM increase is exactly 0, and
    faulted.csv is written."""
    out = cli_json(capsys, ["fe", "--preset", "classic-19-48", "--plane", "stress", "--elements-per-module", "4",
                            "--fault", "crack:depth=1mm", "--fault", "chip:height=5mm", "--out", str(tmp_path),
                            "--json"])
    check(_expand_planes(out), "fe", present={"files"})
    crack, chip = out["faults"]
    assert crack["fe_mean_increase_percent"] > 0 and crack["pem_mean_increase_percent"] > 0
    assert chip["pem_max_increase_percent"] == 0.0 and abs(chip["fe_max_increase_percent"]) < 0.5
    assert (tmp_path / "faulted.csv").is_file()


@pytest.mark.slow
def test_crack_increase_converges(pair):
    """The 1 mm crack's FE increase on 8 and 16 elements per module agrees within 0.5 points
    (measured 0.13, faulted_convergence.csv); 4 → 8 changes it by < 1 point."""
    res = {d: faulted_tooth_fe(pair, RootCrack("pinion", 0, 1e-3), n_positions=3, elements_per_module=d)
           for d in (4.0, 8.0, 16.0)}
    assert np.max(np.abs(res[16.0].fe_increase_percent - res[8.0].fe_increase_percent)) < 0.5
    assert np.max(np.abs(res[8.0].fe_increase_percent - res[4.0].fe_increase_percent)) < 1.0


@pytest.mark.slow
def test_faulted_study_runs_every_case(pair):
    """The study of docs/fe.md at its settings: every crack opens, both models rank the depths
    alike at every position, the chips change the FE by < 0.5 %."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GeardynWarning)
        study = faulted_study(pair)
    assert len(study) == 10
    for anchor in ("tip", "surface"):
        cracks = [study[f"crack {q:g} mm, {anchor}"] for q in (0.5, 1, 2, 3)]
        for a, b in zip(cracks, cracks[1:]):
            assert np.all(b.fe_increase_percent > a.fe_increase_percent)
            assert np.all(b.pem_increase_percent > a.pem_increase_percent)
        assert all(c.min_opening_ratio >= 0 for c in cracks)
    for name, res in study.items():
        if name.startswith("chip"):
            assert np.all(np.abs(res.fe_increase_percent) < 0.5)
