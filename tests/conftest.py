"""Shared fixtures. Matplotlib uses the non-interactive Agg backend in every test."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest

from geardyn.presets import load_preset


@pytest.fixture(scope="session")
def classic_pair():
    """The classic 19/48 pair of the ``classic-19-48`` preset."""
    return load_preset("classic-19-48").pair

from hypothesis import settings

# reproducible property tests: the same examples on every machine and in CI
settings.register_profile("geardyn", derandomize=True, print_blob=True)
settings.load_profile("geardyn")
