"""Local one-at-a-time sensitivity: definitions, the healthy gear's exact zeros, validated
varied geometry, and responses on one steady-state period equal to those of a 10 s record."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.errors import GeometryError
from geardyn.presets import load_preset
from geardyn.dynamics.cases import contact_ratio_limits, pair_with_contact_ratio
from geardyn.sweeps.gear import case_model, evaluate_case
from geardyn.sensitivity.local import local_sensitivity
from geardyn.signals.responses import responses

from conftest import rpm


@pytest.fixture(scope="module")
def config():
    return load_preset("classic-19-48")


@pytest.fixture(scope="module")
def study(config):
    return local_sensitivity(config, speeds=[rpm(3000)], executor="serial")


def test_healthy_gear_has_exactly_zero_sensitivity_to_pit_parameters(study):
    s = study.sensitivity
    for kind in ("central", "plus", "minus"):
        vals = s[kind].sel(severity="healthy", parameter=["pit_depth", "pit_radius", "pit_roll"]).values
        assert np.all(vals == 0.0)  # exactly: the varied runs are the base run (same key)
    # while the pitted states respond to the pits
    assert np.all(np.abs(s["central"].sel(severity="50%", parameter="pit_depth",
                                          response="dte_p2p_m").values) > 0)


def test_central_difference_matches_direct_evaluation(study, config):
    """S from the study equals the formula applied to independent evaluate_case calls."""
    h = study.steps["pit_radius"]
    base = {"config": config.text, "speed": rpm(3000), "severity": 0.5, "n_pits": 4,
            "contact_ratio": config.pair.contact_ratio}
    from geardyn.dynamics.cases import row_defaults

    base.update(row_defaults(config.pair, 0.5))
    r0 = evaluate_case(base)["rms_acc_gear_m_per_s2"]
    rp = evaluate_case({**base, "pit_radius": base["pit_radius"] * (1 + h)})["rms_acc_gear_m_per_s2"]
    rm = evaluate_case({**base, "pit_radius": base["pit_radius"] * (1 - h)})["rms_acc_gear_m_per_s2"]
    s = study.sensitivity
    got = s["central"].sel(severity="50%", parameter="pit_radius", response="rms_acc_gear_m_per_s2").values[0]
    assert got == pytest.approx((rp - rm) / (2 * h * r0), rel=1e-12)  # same runs, round-off only
    plus = s["plus"].sel(severity="50%", parameter="pit_radius", response="rms_acc_gear_m_per_s2").values[0]
    assert plus == pytest.approx((rp - r0) / (h * r0), rel=1e-12)


def test_contact_ratio_step_is_limited_to_valid_geometry(study, config):
    lim = contact_ratio_limits(config.pair)
    eps = config.pair.contact_ratio
    assert lim["max"] < 1.2 * eps  # +20 % of eps_alpha is not a valid geometry for this pair
    assert "undercut" in lim["reason_max"]
    h = study.steps["contact_ratio"]
    assert 0 < h < 0.2 and eps * (1 + h) <= lim["max"] and eps * (1 - h) >= lim["min"]
    assert study.steps["pit_depth"] == 0.2
    with pytest.raises(GeometryError, match="outside the range"):
        pair_with_contact_ratio(config.pair, 1.2 * eps)
    varied = pair_with_contact_ratio(config.pair, eps * (1 + h))
    assert varied.contact_ratio == pytest.approx(eps * (1 + h), rel=1e-12)  # Brent to 1e-14 in c
    # the tip clearance is kept
    for g0, g1 in ((config.pair.pinion, varied.pinion), (config.pair.gear, varied.gear)):
        assert g1.dedendum_coefficient - g1.addendum_coefficient == pytest.approx(
            g0.dedendum_coefficient - g0.addendum_coefficient, abs=1e-12)


def test_pits_follow_the_tooth_when_the_addendum_changes(config):
    """A varied geometry keeps each pit centre on the same involute point (roll angle)."""
    from geardyn.stiffness.faults.pits import _roll_of_height

    base = {"config": config.text, "speed": rpm(3000), "severity": 0.25}
    _, pair0, pits0 = case_model(base)
    _, pair1, pits1 = case_model({**base, "contact_ratio": config.pair.contact_ratio * 0.9})
    for p0, p1 in zip(pits0, pits1):
        r0 = float(_roll_of_height(pair0.pinion, p0.height))
        r1 = float(_roll_of_height(pair1.pinion, p1.height))
        assert r1 == pytest.approx(r0, rel=1e-9)  # root find of the height, ~1e-12
        assert (p1.radius, p1.depth, p1.z) == (p0.radius, p0.depth, p0.z)
    assert pits1[0].height != pits0[0].height  # the root moved, the height from it changed


def test_responses_on_one_period_equal_those_of_a_10_s_record(config):
    """The steady state tiles one period: responses on the period equal those of the whole
    periods of a 10 s record (to summation round-off), and the 10 s record repeats the
    period exactly."""
    from geardyn.dynamics import simulate
    from geardyn.dynamics.cases import case_period

    model, _, _ = case_model({"config": config.text, "speed": rpm(3000), "severity": 0.5})
    period = case_period(model, rpm(3000))
    one = simulate(model, speed=rpm(3000), duration=period, solver="steady")
    rec = simulate(model, speed=rpm(3000), duration=10.0, solver="steady")
    n = one.time.size
    k = rec.time.size // n  # whole periods in 10 s (500 at 3000 rpm)
    assert k >= 400
    tiled = rec.acceleration[: k * n, 1].reshape(k, n)
    assert np.array_equal(tiled, np.broadcast_to(one.acceleration[:, 1], tiled.shape))
    r1 = responses(one)
    # the same definitions evaluated on the k-period record directly
    from geardyn.signals.indicators import kurtosis

    acc = rec.acceleration[: k * n, 1]
    assert r1["rms_acc_gear_m_per_s2"] == pytest.approx(float(np.sqrt(np.mean((acc - acc.mean()) ** 2))), rel=1e-12)
    assert r1["kurtosis"] == pytest.approx(kurtosis(acc), rel=1e-10)
    assert r1["dte_p2p_m"] == float(np.ptp(rec.dte[: k * n]))
    spec = np.abs(np.fft.rfft(acc)) * 2 / acc.size  # mesh harmonic: line k*z of the long DFT
    z = model.n_mesh_cycles
    assert r1["mesh_harmonic_1_m_per_s2"] == pytest.approx(spec[k * z], rel=1e-9)  # FFT round-off over 1e6 points


def test_responses_need_a_whole_period(config):
    from geardyn.dynamics import simulate
    from geardyn.errors import ParameterError

    model, _, _ = case_model({"config": config.text, "speed": rpm(3000), "severity": 0.5})
    short = simulate(model, speed=rpm(3000), duration=1e-3, solver="steady")
    with pytest.raises(ParameterError, match="whole period"):
        responses(short)


def test_samples_per_mesh_reaches_every_case(config):
    """A study's stiffness resolution is that of its cases: the default (the configuration's,
    200) given explicitly computes the same responses exactly (same table), and a coarser
    table is what every task of the spec carries."""
    from geardyn.sensitivity.local import local_spec

    spec, _ = local_spec(config, speeds=[rpm(1500)], severities=["50%"], parameters=["pit_depth"],
                         samples_per_mesh=100)
    assert all(s["samples_per_mesh"] == 100 for s in spec.samples)
    default, _ = local_spec(config, speeds=[rpm(1500)], severities=["50%"], parameters=["pit_depth"])
    assert all("samples_per_mesh" not in s for s in default.samples)
    case = {k: v for k, v in default.samples[0].items() if k != "_coords"} | {"config": config.text}
    r_default = evaluate_case(case)
    assert evaluate_case({**case, "samples_per_mesh": 200}) == r_default  # exactly: the same table and run
    coarse = evaluate_case({**case, "samples_per_mesh": 100})
    # the same pair on a coarser table: the mean moves only by how the contact-change kinks
    # fall on the samples (4.5e-5 measured), so 1e-3 says it is the same table, resampled
    assert coarse["k_mean_N_per_m"] == pytest.approx(r_default["k_mean_N_per_m"], rel=1e-3)
    assert coarse != r_default


def test_rpm_coordinate_is_the_given_numbers(config):
    """local_sensitivity takes rad/s only (speeds=); its rpm coordinate gives the rpm back as
    written (1000, not the round trip 999.9999999999999); rpm= is refused (the library is SI)."""
    res = local_sensitivity(config, speeds=[1000 * math.pi / 30, 3000 * math.pi / 30], severities=("healthy",),
                            parameters=("pit_depth",), executor="serial")
    assert res.to_dict()["rpm"] == [1000.0, 3000.0]
    np.testing.assert_array_equal(res.sensitivity["speed"].values, [1000 * math.pi / 30, 3000 * math.pi / 30])
    with pytest.raises(TypeError, match="rpm"):
        local_sensitivity(config, rpm=[1000], executor="serial")
