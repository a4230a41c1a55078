"""The package's import graph as the structure and layout tests read it (every import statement).

Every ``import`` statement counts, module-level and in-function alike; ``from
package import name`` counts as an import of the module the package's lazy
exports (:mod:`symfish.infra.lazy`) take ``name`` from.
"""

from __future__ import annotations

import ast
import functools
import graphlib
from pathlib import Path

import symfish

__all__ = [
    "PACKAGE",
    "module_files",
    "import_target",
    "from_target",
    "lazy_targets",
    "lazy_names",
    "import_graph",
    "find_cycles",
    "parse_file",
]

PACKAGE = Path(symfish.__file__).parent

#: (file, its text) → its syntax tree: the structure and layout tests walk the package's files
#: many times over (every CLI module's start-up set rescans the modules it reaches); a tree is
#: parsed once per text, so an edited file is parsed again. The trees are only read.
_TREES: dict[tuple[Path, str], ast.Module] = {}


def parse_file(path: Path) -> ast.Module:
    """The syntax tree of ``path``'s current text (parsed once per text; do not modify it)."""
    text = path.read_text(encoding="utf-8")
    tree = _TREES.get((path, text))
    if tree is None:
        tree = _TREES[(path, text)] = ast.parse(text)
    return tree


def module_files() -> dict[str, Path]:
    """Dotted module name → file, for every module of the package (a new dict each call)."""
    return dict(_module_files(tuple(sorted(PACKAGE.rglob("*.py")))))


@functools.cache
def _module_files(paths: tuple[Path, ...]) -> dict[str, Path]:
    out = {}
    for path in paths:
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def import_target(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def lazy_targets(node: ast.AST) -> set[str]:
    """The modules a ``lazy_exports(__name__, {module: names}, first=(...))`` call imports on use."""
    if not (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "lazy_exports"):
        return set()
    found = set()
    for arg in [*node.args[1:], *(k.value for k in node.keywords)]:
        keys = arg.keys if isinstance(arg, ast.Dict) else getattr(arg, "elts", [])
        found.update(k.value for k in keys if isinstance(k, ast.Constant) and isinstance(k.value, str))
    return found


def lazy_names() -> dict[str, dict[str, str]]:
    """Package → {name: the module it is lazily exported from} (see :mod:`symfish.infra.lazy`)."""
    out: dict[str, dict[str, str]] = {}
    for name, path in module_files().items():
        if path.name != "__init__.py":
            continue
        for node in ast.walk(parse_file(path)):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "lazy_exports":
                exports = node.args[1]
                for key, value in zip(exports.keys, exports.values, strict=True):
                    out.setdefault(name, {}).update({e.value: key.value for e in value.elts})
    return out


def lazy_first() -> dict[str, tuple[str, ...]]:
    """Package → the modules its ``lazy_exports(..., first=(...))`` imports before any exported name
    (what ``from package import name`` loads besides the name's own module)."""
    out: dict[str, tuple[str, ...]] = {}
    for name, path in module_files().items():
        if path.name != "__init__.py":
            continue
        for node in ast.walk(parse_file(path)):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "lazy_exports":
                for kw in node.keywords:
                    if kw.arg == "first" and isinstance(kw.value, ast.Tuple | ast.List):
                        out[name] = tuple(e.value for e in kw.value.elts if isinstance(e, ast.Constant))
    return out


def from_target(base: str, alias: str, files: dict[str, Path], lazy: dict[str, dict[str, str]]) -> str:
    """The module ``from base import alias`` loads: a submodule, a lazy export's module, or base."""
    if f"{base}.{alias}" in files:
        return f"{base}.{alias}"
    return lazy.get(base, {}).get(alias, base)


def import_graph() -> dict[str, set[str]]:
    """Module → the symfish modules it imports anywhere in its body, lazily exported ones
    included (itself excluded)."""
    files, lazy = module_files(), lazy_names()
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        edges = set()
        for node in ast.walk(parse_file(path)):
            edges |= lazy_targets(node)
            if isinstance(node, ast.Import):
                edges.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = import_target(name, path.name == "__init__.py", node)
                edges.update(from_target(base, alias.name, files, lazy) for alias in node.names)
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
