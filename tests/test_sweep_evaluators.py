"""Sweep evaluators declare themselves (geardyn.sweeps.evaluators), and a gear case's model is
the model of its configuration (issue 17, item 11: one way to build a model, no names tested)."""

from __future__ import annotations

import pytest

from geardyn.errors import ConfigError, ParameterError
from geardyn.presets import load_preset
from geardyn.sweeps.evaluators import EVALUATORS, EvaluatorSpec, register_evaluator
from geardyn.sweeps.spec import parse_spec


def _constant(params):
    return {"y": float(params.get("x", 0.0))}


def test_builtin_evaluators_are_registered():
    assert {"gear", "ishigami"} <= set(EVALUATORS)
    gear = EVALUATORS["gear"]
    assert gear.takes_config and gear.has_pits and gear.record_layout is not None
    assert "speed" in gear.parameters and gear.response_units["k_mean_N_per_m"] == "N/m"
    assert not EVALUATORS["ishigami"].takes_config


def test_the_spec_reader_reads_the_declarations_not_the_name():
    register_evaluator(EvaluatorSpec(name="test-plain", evaluate=_constant, parameters={"x": ""},
                                     response_units={"y": "1"}))
    spec = parse_spec({"sweep": {"kind": "test-plain"}, "grid": {"x": [1.0, 2.0]}})
    assert spec.units == {"y": "1"} and "config" not in spec.fixed
    with pytest.raises(ConfigError, match="takes no configuration"):
        parse_spec({"sweep": {"kind": "test-plain", "preset": "classic-19-48"}, "grid": {"x": [1.0]}})
    with pytest.raises(ConfigError, match="has no pits"):
        parse_spec({"sweep": {"kind": "test-plain"}, "grid": {"x": [1.0]},
                    "random_pits": {"n_layouts": 1, "seed": 0, "n_pits": 1}})


def test_a_name_is_registered_once():
    register_evaluator(EvaluatorSpec(name="test-once", evaluate=_constant))
    with pytest.raises(ParameterError, match="already registered"):
        register_evaluator(EvaluatorSpec(name="test-once", evaluate=lambda p: {}))
    with pytest.raises(ParameterError, match="lower-case"):
        EvaluatorSpec(name="a:b", evaluate=_constant)


def test_a_plain_case_is_the_model_of_its_configuration():
    # the case builder goes through model_from_config: the same table, parameters and fingerprint
    from geardyn.dynamics.build import model_from_config
    from geardyn.sweeps.gear import case_model

    cfg = load_preset("classic-19-48")
    model, pair, pits = case_model({"config": cfg.text, "speed": 100.0})
    reference = model_from_config(cfg)
    assert pits == () and pair == cfg.pair
    assert model.fingerprint == reference.fingerprint
    # a varied torque is the configuration's model with that torque
    torqued, _, _ = case_model({"config": cfg.text, "speed": 100.0, "input_torque": 150.0})
    assert torqued.fingerprint == model_from_config(cfg, torque=150.0).fingerprint
    assert torqued.fingerprint != model.fingerprint
