"""Docs that run: every ```python block in docs/*.md is executed, and what it prints is
compared with the ```text block that follows it (tests/doc_examples.py says how).

Blocks of one file share a namespace, in order, like a reader typing them into one session.
Use ```text (or another language tag) for snippets that are not meant to run.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from doc_examples import FENCE, compare_output, run_examples

DOCS = Path(__file__).resolve().parents[1] / "docs"


def doc_files():
    return sorted(p for p in DOCS.glob("*.md")
                  if any(m.group(1) == "python" for m in FENCE.finditer(p.read_text(encoding="utf-8"))))


@pytest.mark.parametrize("path", doc_files(), ids=lambda p: p.name)
def test_doc_examples_run(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    run_examples(path.read_text(encoding="utf-8"), path.name, {"__name__": "__doc_example__"})


def test_output_comparison_can_fail():
    compare_output("k 4.12e+08 N/m, 19 teeth\n", "k 4.13e+08 N/m, 19 teeth", "ok: one unit in the last digit")
    for printed in ("k 4.15e+08 N/m, 19 teeth", "k 4.12e+08 N/m, 18 teeth", "k 4.12e+08 N/mm, 19 teeth", ""):
        with pytest.raises(AssertionError):
            compare_output(printed, "k 4.13e+08 N/m, 19 teeth", "must fail")


def test_no_pointers_outside_the_repository():
    """Docs and docstrings cite papers and standards, never files outside the repository."""
    import re

    root = DOCS.parent
    files = [root / "README.md", *DOCS.glob("*.md"), *(root / "src").rglob("*.py"), *(root / "src").rglob("*.toml")]
    pattern = re.compile(r"shared/|physics\.md|seed-errata|DESIGN\.md|STYLE\.md")
    hits = [f"{p.relative_to(root)}:{i + 1}" for p in files
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines()) if pattern.search(line)]
    assert hits == []
