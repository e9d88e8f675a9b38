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


def golden_classic() -> dict:
    ms = mesh_stiffness(load_preset("classic-19-48").pair, samples_per_mesh=20)
    comps = {k: np.asarray(v).tolist() for k, v in ms.healthy_compliance.items()}
    return {
        "preset": "classic-19-48",
        "samples_per_mesh": 20,
        "local_angle_rad": ms.local_angle.tolist(),
        "compliance_m_per_N": comps,
        "k_N_per_m": ms.k.tolist(),
    }


def main() -> None:
    out = HERE / "stiffness_classic_19_48.json"
    out.write_text(json.dumps(golden_classic(), indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
