"""Regenerate the golden arrays: python tests/golden/regenerate.py

Review the diff of the JSON files before committing: a change means the physics changed.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from geardyn.presets import load_preset
from geardyn.stiffness import mesh_stiffness

HERE = Path(__file__).parent


# the library's default model, and the foundation convention that was the default before
# root_circle (its numbers must not move when the default does)
FILES = {None: "stiffness_classic_19_48.json",
         "involute_extension": "stiffness_classic_19_48_involute_extension.json"}


def golden_classic(foundation_geometry: str | None = None) -> dict:
    options = {} if foundation_geometry is None else {"foundation_geometry": foundation_geometry}
    ms = mesh_stiffness(load_preset("classic-19-48").pair, samples_per_mesh=20, **options)
    comps = {k: np.asarray(v).tolist() for k, v in ms.healthy_compliance.items()}
    return {
        "preset": "classic-19-48",
        "samples_per_mesh": 20,
        "foundation_geometry": ms.options["foundation_geometry"],
        "local_angle_rad": ms.local_angle.tolist(),
        "compliance_m_per_N": comps,
        "k_N_per_m": ms.k.tolist(),
    }


def main() -> None:
    for geometry, name in FILES.items():
        out = HERE / name
        out.write_text(json.dumps(golden_classic(geometry), indent=1) + "\n", encoding="utf-8")
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
