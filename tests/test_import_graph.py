"""No import cycles in geardyn, function-level imports included (issue 17, item 11).

The import graph is read from the source with :mod:`ast`, not by importing: every ``import``
and ``from ... import`` anywhere in a module (module level, inside functions and methods,
in ``try`` blocks) is an edge, relative imports resolved against the importing module's
package. Two kinds of statement are left out, each for a reason:

* the bodies of ``if TYPE_CHECKING:`` blocks: they never run, they only name types for
  annotations (which ``from __future__ import annotations`` keeps as strings);
* imports of the importer's own ancestor packages (``from geardyn import __version__`` in
  ``geardyn.provenance``): Python has started those packages before the importer's body
  runs, so such an import can never start a cycle.

Importing ``a.b.c`` from outside ``a.b`` also runs ``a/b/__init__.py``: the graph has an
edge to every ancestor package of the target that is not an ancestor of the importer.

Checked: no cycle between modules, and, in every package, no cycle between its children
(modules and sub-packages, each standing for everything inside it), so that the pipeline of
docs/architecture.md is a layering at every level. A function-level import that exists for
start-up speed (a heavy library, or a geardyn module that loads one) is fine as long as it
follows the layers; one that dodges a cycle fails here.
"""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src"

# Edges (importer, imported) left out of the graph, each with the reason and when it goes
# (none today; an entry needs its reason beside it).
ALLOWED: frozenset[tuple[str, str]] = frozenset()


def _modules(root: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package) of every module under ``root`` (a ``src`` folder)."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_pkg)
    return out


def _ancestors(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def import_graph(root: Path, top: str) -> dict[tuple[str, str], list[int]]:
    """Edges (importer, imported) -> line numbers, between the modules of package ``top``."""
    mods = _modules(root)
    edges: dict[tuple[str, str], list[int]] = defaultdict(list)

    def add(src: str, target: str, line: int) -> None:
        while target not in mods and "." in target:  # "import a.b.c" of a name that is not a module
            target = target.rsplit(".", 1)[0]
        for t in [*_ancestors(target), target]:
            if t in mods and t != src and t not in _ancestors(src):
                edges[(src, t)].append(line)

    for name, (path, is_pkg) in mods.items():
        if name.split(".")[0] != top:
            continue
        package = name if is_pkg else name.rsplit(".", 1)[0]

        def visit(node: ast.AST) -> None:
            if isinstance(node, ast.If) and _is_type_checking(node.test):
                for child in node.orelse:  # the body only names types for annotations
                    visit(child)
                return
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == top:
                        add(name, alias.name, node.lineno)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[:len(base) - (node.level - 1)]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                if module.split(".")[0] == top:
                    for alias in node.names:
                        full = f"{module}.{alias.name}"
                        add(name, full if full in mods else module, node.lineno)
            for child in ast.iter_child_nodes(node):
                visit(child)

        visit(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
    return dict(edges)


def _cycles(nodes, adjacency) -> list[list[str]]:
    """One cycle (a closed path) in every strongly connected component with one (Tarjan)."""
    index, low, stack, on_stack, comps, counter = {}, {}, [], set(), [], [0]

    def connect(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(adjacency.get(v, ())):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(comp)

    for v in sorted(nodes):
        if v not in index:
            connect(v)
    cycles = []
    for comp in comps:  # a shortest closed path through the component's first node (BFS)
        start = min(comp)
        prev, frontier, found = {start: None}, [start], None
        while frontier and found is None:
            nxt = []
            for v in frontier:
                for w in sorted(adjacency.get(v, ())):
                    if w == start:
                        found = v
                        break
                    if w in comp and w not in prev:
                        prev[w] = v
                        nxt.append(w)
                if found is not None:
                    break
            frontier = nxt
        path, v = [], found
        while v is not None:
            path.append(v)
            v = prev[v]
        cycles.append([*reversed(path), start])
    return cycles


def layer_cycles(edges, allowed=frozenset()) -> list[str]:
    """Every cycle between modules, and between the children of each package, as text."""
    edges = {e: lines for e, lines in edges.items() if e not in allowed}
    problems = []
    adjacency = defaultdict(set)
    for a, b in edges:
        adjacency[a].add(b)
    nodes = {n for e in edges for n in e}
    for cycle in _cycles(nodes, adjacency):
        steps = [f"{a} -> {b} (line {', '.join(map(str, sorted(set(edges[(a, b)]))))})"
                 for a, b in zip(cycle, cycle[1:])]
        problems.append("module cycle: " + "; ".join(steps))
    # children of one package: a.b.x.y -> a.b.z becomes a.b.x -> a.b.z inside package a.b
    per_package: dict[str, dict[str, set]] = defaultdict(lambda: defaultdict(set))
    why: dict[tuple[str, str], list[str]] = defaultdict(list)
    for (a, b), lines in edges.items():
        pa, pb = a.split("."), b.split(".")
        i = 0
        while i < min(len(pa), len(pb)) and pa[i] == pb[i]:
            i += 1
        if i >= len(pa) or i >= len(pb):
            continue  # one contains the other: a package and its own modules
        ca, cb = ".".join(pa[:i + 1]), ".".join(pb[:i + 1])
        per_package[".".join(pa[:i])][ca].add(cb)
        why[(ca, cb)].append(f"{a} -> {b} (line {min(lines)})")
    for package, adjacency in sorted(per_package.items()):
        for cycle in _cycles(set(adjacency), adjacency):
            steps = [f"{a} -> {b} [{why[(a, b)][0]}]" for a, b in zip(cycle, cycle[1:])]
            problems.append(f"cycle between the parts of {package}: " + "; ".join(steps))
    return problems


@pytest.fixture(scope="module")
def geardyn_edges():
    return import_graph(SRC, "geardyn")


def test_geardyn_has_no_import_cycle(geardyn_edges):
    problems = layer_cycles(geardyn_edges, ALLOWED)
    assert not problems, "\n".join(problems)


def test_every_allowed_edge_still_exists(geardyn_edges):
    # an allowance outliving its import would hide the next cycle through it
    stale = sorted(ALLOWED - set(geardyn_edges))
    assert not stale, f"remove from ALLOWED (no such import any more): {stale}"


def test_the_graph_sees_function_level_imports(geardyn_edges):
    # the lazy imports of the command modules are most of geardyn's cross-module imports
    assert ("geardyn.cli.stiffness_cmd", "geardyn.stiffness.summary") in geardyn_edges
    assert ("geardyn.sweeps.gear", "geardyn.dynamics.cases") in geardyn_edges  # inside functions
    assert len(geardyn_edges) > 400


def test_no_module_is_named_by_a_string():
    # "pkg.mod:function" strings hide an import from this graph (and from every reader):
    # registries, or a plain import, instead
    named = re.compile(r"""["']geardyn(\.\w+)+:\w+["']""")
    hits = [f"{p.relative_to(SRC)}:{n}" for p in sorted((SRC / "geardyn").rglob("*.py"))
            for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if named.search(line)]
    assert not hits, hits


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        f = tmp_path / "pkg" / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text, encoding="utf-8")
    return tmp_path


def test_the_checker_finds_a_function_level_cycle_and_prints_it(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "low.py": "def f():\n    from pkg.high import g\n    return g\n",
        "high.py": "from . import low\n",  # relative import, resolved to pkg.low
    })
    problems = layer_cycles(import_graph(root, "pkg"))
    assert problems and "pkg.low -> pkg.high (line 2)" in problems[0] and "pkg.high -> pkg.low (line 1)" in problems[0]


def test_the_checker_skips_type_checking_blocks_and_sees_package_cycles(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "a/__init__.py": "",
        "a/x.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.b.y import T\n",
        "a/z.py": "import pkg.b.w\n",
        "b/__init__.py": "",
        "b/y.py": "from ..a import x\n",
        "b/w.py": "",
    })
    edges = import_graph(root, "pkg")
    assert ("pkg.a.x", "pkg.b.y") not in edges  # annotations only
    assert ("pkg.b.y", "pkg.a.x") in edges and ("pkg.a.z", "pkg.b") in edges  # b/__init__ runs too
    problems = layer_cycles(edges)
    # no module cycle, but the sub-packages a and b import each other
    assert len(problems) == 1 and problems[0].startswith("cycle between the parts of pkg: pkg.a -> pkg.b")
