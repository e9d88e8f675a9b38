"""Every public name of every geardyn module has a numpydoc docstring that names its parameters
and, where its code raises, a Raises section (as python-control's docstring test does).

Walks the package with pkgutil and imports every module; a module that needs an optional
extra (e.g. ``geardyn.validation.fe`` without gmsh) is skipped when its import fails with
ImportError. For a class, the parameters are those of ``__init__`` and may be described in
the class docstring or in ``__init__``'s; "raises" is looked for in the class source.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import pytest

import geardyn

_SKIP_PARAMS = {"self", "cls"}


def _modules():
    names = ["geardyn"]
    names += [m.name for m in pkgutil.walk_packages(geardyn.__path__, prefix="geardyn.")]
    out = []
    for name in sorted(names):
        try:
            out.append(importlib.import_module(name))
        except ImportError:  # an optional extra is not installed
            continue
    return out


def _public_objects():
    seen = set()
    for module in _modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue  # constants and type aliases carry no signature to document
            if getattr(obj, "__module__", "").split(".")[0] != "geardyn":
                continue
            key = (obj.__module__, obj.__qualname__)
            if key in seen:
                continue
            seen.add(key)
            yield f"{obj.__module__}.{obj.__qualname__}", obj


def _section(doc: str, title: str) -> str | None:
    """The body of a numpydoc section (up to the next underlined title), or None."""
    m = re.search(rf"^\s*{title}\s*\n\s*-{{3,}}\s*\n(.*?)(?=^\s*\w[\w ]*\n\s*-{{3,}}\s*$|\Z)", doc,
                  flags=re.S | re.M)
    return m.group(1) if m else None


def _documented_names(section: str) -> set[str]:
    names = set()
    for line in section.splitlines():
        if line.strip() and not line.startswith((" " * 8, "\t\t")) and re.match(r"^\s{0,4}\S", line):
            head = line.split(":")[0]
            for part in head.split(","):
                names.add(part.strip().lstrip("*"))
    return names


def _params(obj) -> list[str]:
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values()
            if p.name not in _SKIP_PARAMS and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


OBJECTS = dict(_public_objects())

# Public names whose docstrings do not meet the rule yet, in modules that other branches are
# rewriting (issue 7): strict xfail, so that each one that gets fixed turns this test red until
# it is taken off the list. Do not add names here; fix the docstring.
PENDING = frozenset({
})


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_public_docstring(name, request):
    if name in PENDING:
        request.applymarker(pytest.mark.xfail(strict=True, reason="docstring incomplete (PENDING list)"))
    assert not _problems(name, OBJECTS[name]), _problems(name, OBJECTS[name])


def _problems(name, obj) -> list[str]:
    doc = inspect.getdoc(obj) or ""
    if not doc.strip():
        return [f"{name} has no docstring"]
    docs = [doc]
    if inspect.isclass(obj) and "__init__" in vars(obj) and inspect.getdoc(obj.__init__):
        docs.append(inspect.getdoc(obj.__init__))
    params = _params(obj)
    if inspect.isclass(obj) and "__init__" not in vars(obj) and not hasattr(obj, "__dataclass_fields__"):
        params = []  # the inherited object.__init__ takes nothing of its own
    if params:
        described = set()
        for d in docs:
            for title in ("Parameters", "Attributes", "Other Parameters"):
                sec = _section(d, title)
                if sec:
                    described |= _documented_names(sec)
        missing = [p for p in params if p not in described]
        if missing:
            return [f"{name}: parameter(s) {missing} not named in its Parameters section"]
    try:
        source = inspect.getsource(obj)
    except (OSError, TypeError):
        source = ""
    body = source.split('"""', 2)[-1] if source.count('"""') >= 2 else source
    if re.search(r"^\s*raise\s+\w", body, flags=re.M):
        if not any(_section(d, "Raises") for d in docs):
            return [f"{name} raises but has no Raises section"]
    return []


def _undocumented(x, y):
    """Adds.

    Parameters
    ----------
    x
        A number.
    """
    if x < 0:
        raise ValueError("x < 0")
    return x + y


def _no_raises(x):
    """Checks.

    Parameters
    ----------
    x
        A number.
    """
    if x < 0:
        raise ValueError("x < 0")


def test_checker_catches_missing_parameters_and_raises():
    assert "['y'] not named" in _problems("f", _undocumented)[0]
    assert "no Raises section" in _problems("g", _no_raises)[0]
