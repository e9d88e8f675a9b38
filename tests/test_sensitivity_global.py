"""Global sensitivity end to end (SALib sampling → sweep → SALib analysis) on the Ishigami
function, whose indices are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geardyn.sensitivity.global_ import global_sensitivity, ishigami_problem


def _ishigami_exact(a=7.0, b=0.1):
    """Closed-form Sobol indices (Sobol' & Levitan 1999; Saltelli et al. 2008)."""
    v1 = 0.5 * (1 + b * math.pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * math.pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


def test_sobol_on_ishigami_through_the_sweep_machinery():
    s1_exact, st_exact = _ishigami_exact()
    res = global_sensitivity(ishigami_problem(), kind="ishigami", method="sobol", n=2048, seed=1,
                             second_order=False, executor="processes", workers=2)
    assert res.samples.shape == (2048 * 5, 3) and res.summary["n_failed"] == 0
    ind = res.indices["y"]
    for key, exact in (("S1", s1_exact), ("ST", st_exact)):
        est, conf = np.array(ind[key]), np.array(ind[key + "_conf"])
        # the bootstrap half-width of the 95 % interval, with a floor for S ≈ 0 estimates
        assert np.all(np.abs(est - exact) <= 3 * conf + 0.01), (key, est, exact, conf)


def test_morris_on_ishigami_ranks_like_the_closed_form():
    res = global_sensitivity(ishigami_problem(), kind="ishigami", method="morris", n=200, seed=2, executor="serial")
    mu = np.array(res.indices["y"]["mu_star"])
    sigma = np.array(res.indices["y"]["sigma"])
    assert res.samples.shape == (200 * 4, 3)
    # x3 acts only through its interaction with x1: mu* of x3 is non-zero but its effect is
    # all interaction (sigma > mu*), and x1 (main effect + interaction) ranks first
    assert mu[0] > mu[2] > 0 and sigma[2] > mu[2]


def test_unknown_method_is_refused():
    from geardyn.errors import ParameterError

    with pytest.raises(ParameterError, match="method"):
        global_sensitivity(ishigami_problem(), kind="ishigami", method="fast", n=8, executor="serial")


def test_confidence_intervals_are_reproducible_with_seed_zero():
    """seed=0 fixes the bootstrap intervals too (SALib skips seeding for a falsy seed, so
    the study passes it a nonzero one derived from the seed)."""
    a, b = (global_sensitivity(ishigami_problem(), kind="ishigami", method="sobol", n=64, seed=0,
                               executor="serial").indices["y"] for _ in range(2))
    assert a["S1_conf"] == b["S1_conf"] and a["ST_conf"] == b["ST_conf"]
