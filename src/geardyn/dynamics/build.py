"""Assemble a :class:`GearDynamicsModel` from a configuration (preset or file) and faults.

The mesh stiffness comes from :func:`geardyn.stiffness.mesh_stiffness`, whose
:class:`~geardyn.stiffness.MeshStiffness` provides what the model reads: ``angle`` (uniform,
from 0, rad), ``k`` (N/m), ``period`` (rad), ``samples_per_mesh`` and ``n_mesh_cycles``.
"""

from __future__ import annotations

from typing import Sequence

from geardyn.dynamics.model import GearDynamicsModel, from_mapping

__all__ = ["model_from_config", "stiffness_options"]


def stiffness_options(config, *, samples_per_mesh: int | None = None) -> dict:
    """Keyword options of :func:`geardyn.stiffness.mesh_stiffness` from the config's
    [stiffness] table (:func:`geardyn.stiffness.mesh.stiffness_options`), with
    ``samples_per_mesh`` overriding the table's and defaulting to 200."""
    from geardyn.stiffness.mesh import stiffness_options as parse

    options = parse(config.table("stiffness"), source=config.source)
    if samples_per_mesh is not None:
        options["samples_per_mesh"] = samples_per_mesh
    options.setdefault("samples_per_mesh", 200)
    return options


def model_from_config(config, *, faults: Sequence = (), samples_per_mesh: int | None = None,
                      stiffness=None, toml_text: str | None = None, description: str = "") -> GearDynamicsModel:
    """The 6-DOF model of a parsed configuration (:class:`geardyn.presets.Config`).

    Parameters
    ----------
    config
        Needs ``.pair``, ``.source``, ``.table("dynamics")`` and ``.table("stiffness")``.
    faults
        Tooth faults for the mesh stiffness (healthy when empty).
    samples_per_mesh
        Stiffness-table samples per mesh; default the config's [stiffness] value, else 200.
    stiffness
        A ready mesh-stiffness table (then ``faults`` and ``samples_per_mesh`` are unused).
    toml_text
        The configuration's text, kept with results for provenance; default ``config.text``.
    description
        Free-form text kept with results (e.g. the faults).
    """
    params = from_mapping(config.table("dynamics"), where=f"{config.source} [dynamics]")
    if stiffness is None:
        from geardyn.stiffness import mesh_stiffness

        stiffness = mesh_stiffness(config.pair, faults=tuple(faults),
                                   **stiffness_options(config, samples_per_mesh=samples_per_mesh))
    if toml_text is None:
        toml_text = getattr(config, "text", None) or None
    return GearDynamicsModel.from_table(config.pair, params, stiffness, config_toml=toml_text,
                                        description=description)
