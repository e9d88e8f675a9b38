"""Value semantics: content fingerprints, equality without array ==, read-only result arrays."""

from __future__ import annotations

import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

from geardyn.checks import check_number
from geardyn.errors import GeometryError, ParameterError
from geardyn.fingerprint import canonical, fingerprint
from geardyn.presets import load_config, load_preset
from geardyn.stiffness import mesh_stiffness


def test_canonical_form_is_exact_and_typed():
    assert canonical(0.1) == 0.1 and fingerprint(-0.0) != fingerprint(0.0)
    assert canonical(float("nan")) == "nan" and canonical(-math.inf) == "-inf"
    assert canonical(np.float64(2.5)) == 2.5 and canonical(np.int32(3)) == 3
    a = canonical(np.arange(3.0))
    assert a["shape"] == [3] and a["array"] == "<f8"
    # one ulp changes the fingerprint; the same values in another container do not
    assert fingerprint(1.0) != fingerprint(np.nextafter(1.0, 2.0))
    assert fingerprint({"a": 1, "b": [1.0, 2.0]}) == fingerprint({"b": (1.0, 2.0), "a": 1})
    assert fingerprint(np.arange(4.0)) != fingerprint(np.arange(4.0).reshape(2, 2))
    with pytest.raises(TypeError):
        canonical({1, 2})


def test_config_fingerprint_depends_on_si_inputs_only(tmp_path):
    text = load_preset("classic-19-48").text
    a = tmp_path / "a.toml"
    a.write_text(text, encoding="utf-8")
    # other name, comments and unit spelling, the same SI values
    b = tmp_path / "b.toml"
    b.write_text("# a copy\n" + text.replace('name = "classic-19-48"', 'name = "copy"')
                 .replace('module = "3.2 mm"', 'module = "0.0032 m"'), encoding="utf-8")
    c = tmp_path / "c.toml"
    c.write_text(text.replace('face_width = "16 mm"', 'face_width = "16.5 mm"', 1), encoding="utf-8")
    ca, cb, cc = load_config(a), load_config(b), load_config(c)
    assert ca.fingerprint == cb.fingerprint and ca == cb and hash(ca) == hash(cb)
    assert ca.fingerprint != cc.fingerprint and ca != cc
    assert len(ca.fingerprint) == 64 and int(ca.fingerprint, 16) >= 0


_SCRIPT = """
from geardyn.presets import load_preset
from geardyn.dynamics.build import model_from_config
from geardyn.stiffness.mesh import stiffness_from_config
cfg = load_preset("classic-19-48")
t = stiffness_from_config(cfg, samples_per_mesh=16)
print(cfg.fingerprint, t.fingerprint, model_from_config(cfg, stiffness=t).fingerprint)
"""


def test_fingerprints_are_stable_across_processes():
    """The same inputs give the same fingerprints in a fresh interpreter (no hash salt, no ids)."""
    from geardyn.dynamics.build import model_from_config
    from geardyn.stiffness.mesh import stiffness_from_config

    cfg = load_preset("classic-19-48")
    t = stiffness_from_config(cfg, samples_per_mesh=16)
    here = [cfg.fingerprint, t.fingerprint, model_from_config(cfg, stiffness=t).fingerprint]
    env = {"PYTHONHASHSEED": "12345"}
    import os

    out = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True, check=True,
                         env={**os.environ, **env}).stdout.split()
    assert out == here


def test_tables_and_models_compare_by_content(classic_pair):
    from geardyn.dynamics.build import model_from_config

    a = mesh_stiffness(classic_pair, samples_per_mesh=16)
    b = mesh_stiffness(classic_pair, samples_per_mesh=16)
    c = mesh_stiffness(classic_pair, samples_per_mesh=16, foundation=False)
    assert a == b and hash(a) == hash(b) and a != c  # no "truth value of an array" error
    assert len({a, b, c}) == 2
    cfg = load_preset("classic-19-48")
    m1 = model_from_config(cfg, stiffness=a)
    m2 = model_from_config(cfg, stiffness=b, description="another description")
    assert m1 == m2 and m1 != model_from_config(cfg, stiffness=c)
    # pickling (Dask) keeps the value and its fingerprint
    assert pickle.loads(pickle.dumps(m1)) == m1 and pickle.loads(pickle.dumps(a)).fingerprint == a.fingerprint


def test_result_arrays_are_read_only(classic_pair):
    from geardyn.dynamics import simulate
    from geardyn.dynamics.build import model_from_config

    table = mesh_stiffness(classic_pair, samples_per_mesh=16)
    for arr in (table.k, table.angle, table.k_pair, table.pinion_tooth, *table.healthy_compliance.values()):
        with pytest.raises(ValueError):
            arr[0] = 0
    model = model_from_config(load_preset("classic-19-48"), stiffness=table)
    res = simulate(model, speed=100.0, duration=0.01)
    for arr in (res.time, res.displacement, res.velocity, res.acceleration, res.dte, res.mesh_force,
                res.mesh_stiffness, model.modal.natural_frequencies, model.modal.mode_shapes):
        with pytest.raises(ValueError):
            arr.flat[0] = 0
    assert res == res and res != simulate(model, speed=100.0, duration=0.01)  # identity, never an array ==
    assert res.fingerprint == simulate(model, speed=100.0, duration=0.01).fingerprint


def test_gear_pair_side(classic_pair):
    p = classic_pair
    assert p.side("pinion") is p.pinion and p.side("gear") is p.gear
    with pytest.raises(GeometryError, match="gear='wheel' must be 'pinion' or 'gear'"):
        p.side("wheel")
    s = np.linspace(p.contact_start, p.contact_end, 5)
    for side in ("pinion", "gear"):  # roll and position_of_roll are inverses (round-off)
        np.testing.assert_allclose(p.position_of_roll(side, p.roll(side, s)), s, rtol=1e-14)
    assert p.active_start_radius("pinion") == p.pinion_start_radius and p.active_start_radius("gear") == p.gear_end_radius


@pytest.mark.parametrize(
    "value, bound, match",
    [(True, "finite", "is not a finite number"), ("1", "finite", "is not a finite number"),
     (math.nan, "finite", "is not a finite number"), (0.0, "positive", "x=0.0 m must be > 0"),
     (-1e-9, "non_negative", "must be >= 0")],
)
def test_check_number(value, bound, match):
    with pytest.raises(ParameterError, match=match):
        check_number("x", value, bound=bound, unit="m")
    assert check_number("x", np.float32(0.5), bound="positive") == 0.5


def test_no_generated_eq_on_arrays():
    """No dataclass holding arrays keeps the generated ``==`` (it raises "truth value of an
    array is ambiguous"): each uses eq=False (identity) or defines its own ``__eq__``."""
    import dataclasses
    import importlib
    import inspect
    import pkgutil

    import geardyn

    offenders = []
    for info in pkgutil.walk_packages(geardyn.__path__, "geardyn."):
        try:
            mod = importlib.import_module(info.name)
        except ImportError:  # an optional extra that is not installed
            continue
        for name, cls in vars(mod).items():
            if not (inspect.isclass(cls) and dataclasses.is_dataclass(cls) and cls.__module__ == mod.__name__):
                continue
            holds_arrays = any("ndarray" in str(f.type) for f in dataclasses.fields(cls))
            eq = cls.__dict__.get("__eq__")
            # the generated __eq__ is not compiled from the class's own source file
            generated = cls.__dataclass_params__.eq and eq is not None and eq.__code__.co_filename != inspect.getfile(cls)
            if holds_arrays and generated:
                offenders.append(f"{info.name}.{name}")
    assert offenders == []
