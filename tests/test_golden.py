"""Golden tier: pinned stiffness components along the profile of the classic pair.

The file is written by ``python tests/golden/regenerate.py``; regenerate only when the physics
is meant to change, and review the diff. Tolerance 1e-11 relative: the values depend on the
quadrature (converged to ~3e-13) and on libm round-off across machines, not on anything else.
What differs between machines, with the same code: libm's sin/cos/tan/arctan (1-2 ulp), FMA
contraction and the summation order of numpy's SIMD reductions over the positive Gauss sums
(24-72 nodes, <= n u ≈ 8e-15 relative), and the reciprocals and sums of a few compliances:
~1e-14, a thousand times below 1e-11. The local angles (rtol 1e-13) are closed-form geometry
of a few operations each.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent / "golden"
sys.path.insert(0, str(HERE))

import pytest  # noqa: E402
from regenerate import FILES, golden_classic  # noqa: E402


@pytest.mark.parametrize("geometry", list(FILES), ids=lambda g: g or "default")
def test_classic_components_pinned(geometry):
    pinned = json.loads((HERE / FILES[geometry]).read_text(encoding="utf-8"))
    now = golden_classic(geometry)
    assert now["foundation_geometry"] == pinned["foundation_geometry"]
    np.testing.assert_allclose(now["local_angle_rad"], pinned["local_angle_rad"], rtol=1e-13)
    assert now["compliance_m_per_N"].keys() == pinned["compliance_m_per_N"].keys()
    for name, values in pinned["compliance_m_per_N"].items():
        np.testing.assert_allclose(now["compliance_m_per_N"][name], values, rtol=1e-11, atol=1e-24, err_msg=name)
    np.testing.assert_allclose(now["k_N_per_m"], pinned["k_N_per_m"], rtol=1e-11)
