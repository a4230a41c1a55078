"""The package's import structure: no cycles between symfish modules.

Every ``import`` statement counts, module-level and in-function alike: an
import tucked into a function to dodge a cycle is still a cycle (the two
modules still need each other), it only fails later.
"""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import symfish

PACKAGE = Path(symfish.__file__).parent

#: cycles another change removes; a stale entry fails the test (the sweep writer's is gone)
KNOWN_CYCLES: set[frozenset[str]] = set()


def module_files() -> dict[str, Path]:
    """Dotted module name → file, for every module of the package."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _target(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[:len(base) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def import_graph() -> dict[str, set[str]]:
    """Module → the symfish modules it imports anywhere in its body (itself excluded)."""
    files = module_files()
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                edges.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = _target(name, path.name == "__init__.py", node)
                for alias in node.names:
                    full = f"{base}.{alias.name}"
                    edges.add(full if full in files else base)
        graph[name] = {e for e in edges if e in files and e != name}
    return graph


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Cycles of ``graph``: one per strongly connected tangle, found by breaking an edge at a time."""
    graph = {k: set(v) for k, v in graph.items()}
    cycles = []
    while True:
        try:
            graphlib.TopologicalSorter(graph).prepare()
            return cycles
        except graphlib.CycleError as exc:
            cycle = exc.args[1]  # [a, ..., a], each importing the one before it
            cycles.append(cycle)
            graph[cycle[1]].discard(cycle[0])


def test_the_cycle_finder_finds_a_planted_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert [set(c) for c in find_cycles(graph)] == [{"a", "b", "c"}]
    assert find_cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_in_function_and_relative_imports() -> None:
    graph = import_graph()
    assert "symfish.errors" in graph["symfish"]  # package __init__
    assert "symfish.swim.fish" in graph["symfish.swim"]
    assert "symfish.gait.plots" in graph["symfish.cli.gait"]  # imported inside run()


def test_no_import_cycles() -> None:
    cycles = {frozenset(c) for c in find_cycles(import_graph())}
    unexpected = [" ↔ ".join(sorted(c)) for c in cycles - KNOWN_CYCLES]
    stale = [" ↔ ".join(sorted(c)) for c in KNOWN_CYCLES - cycles]
    assert not unexpected, f"import cycles: {unexpected}"
    assert not stale, f"these cycles are gone, delete them from KNOWN_CYCLES: {stale}"
