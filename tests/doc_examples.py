"""Run the python blocks of a markdown file and compare what they print with the document.

A ```python block that prints must be followed (blank lines allowed, nothing else) by a
```text block holding its expected output. Comparison (:func:`compare_output`): line by
line, the text between numbers exactly (trailing spaces ignored), integers exactly, and
other numbers to the precision they are printed with: |actual − expected| ≤ one unit in the
last printed digit (so that a value on a rounding boundary may round either way on another
machine), or 1e-6 relative when that is larger.
"""

from __future__ import annotations

import contextlib
import io
import re

FENCE = re.compile(r"^```(\w*)\n(.*?)^```[ \t]*$", re.S | re.M)
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
RTOL = 1e-6


def examples(text: str) -> list[tuple[str, str | None]]:
    """(code, expected output or None) for every python block of ``text``, in order."""
    blocks = [(m.group(1), m.group(2), m.start(), m.end()) for m in FENCE.finditer(text)]
    out = []
    for i, (lang, body, _, end) in enumerate(blocks):
        if lang != "python":
            continue
        expected = None
        if i + 1 < len(blocks):
            nxt = blocks[i + 1]
            if nxt[0] == "text" and not text[end:nxt[2]].strip():
                expected = nxt[1]
        out.append((body, expected))
    return out


def _unit(token: str) -> float:
    """One unit in the last printed digit of a decimal literal."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.split(".", 1)[1]) if "." in mantissa else 0
    return 10.0 ** (-decimals + (int(exponent) if exponent else 0))


def compare_output(actual: str, expected: str, where: str) -> None:
    """Assert that ``actual`` matches ``expected`` (see the module docstring)."""
    a_lines = [line.rstrip() for line in actual.strip("\n").splitlines()]
    e_lines = [line.rstrip() for line in expected.strip("\n").splitlines()]
    assert len(a_lines) == len(e_lines), f"{where}: {len(a_lines)} lines printed, {len(e_lines)} documented:\n{actual}"
    for a, e in zip(a_lines, e_lines):
        assert NUMBER.split(a) == NUMBER.split(e), f"{where}: printed {a!r}, documented {e!r}"
        for x, y in zip(NUMBER.findall(a), NUMBER.findall(e)):
            if re.fullmatch(r"[-+]?\d+", y):
                assert x == y, f"{where}: printed {a!r}, documented {e!r}"
            else:
                tol = max(_unit(y), RTOL * abs(float(y)))
                assert abs(float(x) - float(y)) <= tol * (1 + 1e-9), f"{where}: printed {a!r}, documented {e!r}"


def run_examples(text: str, name: str, namespace: dict) -> int:
    """Execute every python block of ``text`` in ``namespace``; compare printed output.

    Returns the number of blocks whose output was compared.
    """
    compared = 0
    for i, (code, expected) in enumerate(examples(text)):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            exec(compile(code, f"{name}[block {i}]", "exec"), namespace)
        printed = buf.getvalue()
        where = f"{name} python block {i}"
        if printed.strip():
            assert expected is not None, f"{where} prints but no ```text block with its output follows:\n{printed}"
            compare_output(printed, expected, where)
            compared += 1
        else:
            assert expected is None, f"{where} prints nothing, but a ```text output block follows it"
    return compared
