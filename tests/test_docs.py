"""Docs that run: every ```python block in docs/*.md is executed.

Blocks of one file share a namespace, in order, like a reader typing them into one session.
Use ```text (or another language tag) for snippets that are not meant to run.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def doc_files():
    return sorted(p for p in DOCS.glob("*.md") if BLOCK.search(p.read_text(encoding="utf-8")))


@pytest.mark.parametrize("path", doc_files(), ids=lambda p: p.name)
def test_doc_examples_run(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    namespace: dict = {"__name__": "__doc_example__"}
    for i, block in enumerate(BLOCK.findall(path.read_text(encoding="utf-8"))):
        exec(compile(block, f"{path.name}[block {i}]", "exec"), namespace)
