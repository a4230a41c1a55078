"""The package's import structure: no cycles between symfish modules; imports deferred only when it pays.

Every ``import`` statement counts, module-level and in-function alike: an
import tucked into a function to dodge a cycle is still a cycle (the two
modules still need each other), it only fails later. An import inside a
function is there only to defer a heavy third-party package (:data:`HEAVY`)
that its module (or, for a CLI verb, the command line) has not loaded yet.
"""

from __future__ import annotations

import argparse
import ast
import subprocess
import sys
from pathlib import Path

from symfish.cli import VERBS, build_parser
from tests.helpers.imports import (
    find_cycles,
    from_target,
    import_graph,
    import_target,
    lazy_first,
    lazy_names,
    module_files,
    parse_file,
)

#: cycles another change removes; a stale entry fails the test (the sweep writer's is gone)
KNOWN_CYCLES: set[frozenset[str]] = set()


def test_the_cycle_finder_finds_a_planted_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert [set(c) for c in find_cycles(graph)] == [{"a", "b", "c"}]
    assert find_cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_in_function_and_relative_imports() -> None:
    graph = import_graph()
    assert "symfish.infra.errors" in graph["symfish"]  # package __init__
    assert "symfish.swim.fish" in graph["symfish.swim"]
    assert "symfish.gait.plots" in graph["symfish.cli.gait"]  # imported inside run()


def test_no_import_cycles() -> None:
    cycles = {frozenset(c) for c in find_cycles(import_graph())}
    unexpected = [" ↔ ".join(sorted(c)) for c in cycles - KNOWN_CYCLES]
    stale = [" ↔ ".join(sorted(c)) for c in KNOWN_CYCLES - cycles]
    assert not unexpected, f"import cycles: {unexpected}"
    assert not stale, f"these cycles are gone, delete them from KNOWN_CYCLES: {stale}"


#: third-party packages worth deferring: the command line must start in well under a second,
#: and each of these costs from a tenth of a second (numpy, casadi, symengine, rich's console)
#: to over a second (matplotlib.pyplot, distributed, scipy.optimize) to import; the standard
#: library stays
HEAVY = {
    "rich",
    "matplotlib",
    "distributed",
    "dask",
    "scipy",
    "sympy",
    "osqp",
    "qpsolvers",
    "pinocchio",
    "mujoco",
    "geomdl",
    "xarray",
    "pandas",
    "numpy",
    "casadi",
    "symengine",
    "PIL",
    "serial",
    "cobs",
    "threadpoolctl",
}


def _names(
    node: ast.Import | ast.ImportFrom,
    module: str,
    is_package: bool,
    files: dict[str, Path],
    lazy: dict[str, dict[str, str]],
    first: dict[str, tuple[str, ...]] | None = None,
) -> set[str]:
    """The modules an import statement loads; with ``first`` (:func:`lazy_first`), a lazily exported
    name's package's ``first`` modules too (``from symfish.waves import Wave`` registers the built-in
    wave families: it loads their modules, SciPy's splines with them)."""
    if isinstance(node, ast.Import):
        return {alias.name for alias in node.names}
    base = import_target(module, is_package, node)
    found = {from_target(base, a.name, files, lazy) for a in node.names}
    if first and base in first and any(f"{base}.{a.name}" not in files for a in node.names):
        found.update(first[base])
    return found


class _Imports(ast.NodeVisitor):
    """Import statements that run on import (``top``) and those inside functions (``inner``)."""

    def __init__(self) -> None:
        self.top: list[ast.Import | ast.ImportFrom] = []
        self.inner: list[tuple[str, ast.Import | ast.ImportFrom]] = []
        self._function: list[str] = []

    def visit_FunctionDef(self, node: ast.FunctionDef | ast.AsyncFunctionDef) -> None:
        self._function.append(node.name)
        self.generic_visit(node)
        self._function.pop()

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_If(self, node: ast.If) -> None:
        test = node.test
        if (test.id if isinstance(test, ast.Name) else getattr(test, "attr", None)) == "TYPE_CHECKING":
            for child in node.orelse:  # the body never runs: annotations only
                self.visit(child)
        else:
            self.generic_visit(node)

    def visit_Import(self, node: ast.Import | ast.ImportFrom) -> None:
        if self._function:
            self.inner.append((self._function[0], node))
        else:
            self.top.append(node)

    visit_ImportFrom = visit_Import


#: each file's scan, per syntax tree (:func:`~tests.helpers.imports.parse_file` gives one per text):
#: ``deferred_imports`` rescans a module for every CLI module whose start-up reaches it. Only read.
_SCANS: dict[ast.Module, _Imports] = {}


def _scan(path: Path) -> _Imports:
    tree = parse_file(path)
    found = _SCANS.get(tree)
    if found is None:
        found = _SCANS[tree] = _Imports()
        found.visit(tree)
    return found


def heavy_on_import() -> dict[str, set[str]]:
    """Module → the heavy packages importing it pulls in (through module-level imports)."""
    files, lazy, first = module_files(), lazy_names(), lazy_first()
    direct = {}
    for name, path in files.items():
        pkg = path.name == "__init__.py"
        direct[name] = set().union(*(_names(n, name, pkg, files, lazy, first) for n in _scan(path).top))
    memo: dict[str, set[str]] = {}

    def visit(name: str, seen: frozenset[str]) -> set[str]:
        if name in memo:
            return memo[name]
        found = {d.split(".")[0] for d in direct[name] if d.split(".")[0] in HEAVY}
        parents = [name.rsplit(".", i)[0] for i in range(1, name.count(".") + 1)]
        for dep in [*direct[name], *parents]:  # importing a.b.c runs a and a.b first
            if dep in files and dep not in seen:
                found |= visit(dep, seen | {dep})
        memo[name] = found
        return found

    return {name: visit(name, frozenset({name})) for name in files}


def cli_on_start() -> set[str]:
    """The heavy packages :func:`symfish.cli.build_parser` loads with every verb's options."""
    heavy = heavy_on_import()
    return set().union(heavy["symfish.cli"], *(heavy[f"symfish.cli.{m}"] for m in VERBS.values()))


def cli_start_modules(verb_module: str | None = None) -> set[str]:
    """The symfish modules the command line loads before it runs a verb (module-level imports):
    ``symfish.cli``'s and, given, those of the chosen verb's module (the only one imported)."""
    files, lazy, first = module_files(), lazy_names(), lazy_first()
    todo, seen = ["symfish.cli", *([verb_module] if verb_module else [])], set()
    while todo:
        name = todo.pop()
        if name in seen or name not in files:
            continue
        seen.add(name)
        path = files[name]
        todo += [name.rsplit(".", i)[0] for i in range(1, name.count(".") + 1)]
        for node in _scan(path).top:
            todo += _names(node, name, path.name == "__init__.py", files, lazy, first)
    return seen


def deferred_imports() -> list[tuple[str, str, str, set[str]]]:
    """Every in-function import: (module, function, imported, what it defers).

    What a function's import defers is the heavy packages its module has not
    loaded already; for a CLI module that is also a symfish module the command
    line does not load to parse with it (a verb's work, kept off ``symfish VERB
    --help``'s module count: only the chosen verb's module is imported).
    """
    files, heavy, lazy, first = module_files(), heavy_on_import(), lazy_names(), lazy_first()
    out = []
    for name, path in files.items():
        in_cli = name == "symfish.cli" or name.startswith("symfish.cli.")
        start = cli_start_modules(name) if in_cli else set()
        for function, node in _scan(path).inner:
            pkg = path.name == "__init__.py"
            also = _names(node, name, pkg, files, lazy, first) - _names(node, name, pkg, files, lazy)
            for dep in _names(node, name, pkg, files, lazy):
                pulls = set().union(*(heavy.get(d, {d.split(".")[0]} & HEAVY) for d in (dep, *also)))
                own = {dep} if in_cli and dep in files and dep not in start else set()
                out.append((name, function, dep, (pulls - heavy[name]) | own))
    return out


#: modules another change rewrites; a stale entry fails (the sweep writer's ore <-> ore_plots is done)
KNOWN_NEEDLESS: set[str] = set()


def test_in_function_imports_only_defer_heavy_packages() -> None:
    found = [(m, f"{m}.{f}: {dep}") for m, f, dep, defers in deferred_imports() if not defers]
    stale = KNOWN_NEEDLESS - {m for m, _ in found}
    assert not stale, f"no needless in-function import left in {stale}: delete from KNOWN_NEEDLESS"
    needless = sorted({line for m, line in found if m not in KNOWN_NEEDLESS})
    assert not needless, "move these imports to the top of their module:\n" + "\n".join(needless)


def test_the_deferral_check_sees_a_heavy_import() -> None:
    found = {(m, dep): defers for m, _, dep, defers in deferred_imports()}
    assert found[("symfish.reference.mujoco", "mujoco")] == {"mujoco"}
    assert found[("symfish.cli.swim", "symfish.model.read")] == {"symfish.model.read"}  # a verb's work, off the start
    # a lazily exported name loads its package's ``first`` modules: the wave families, SciPy's splines
    assert "scipy" in found[("symfish.gait.dimension", "symfish.waves.registry")]
    swim = cli_start_modules("symfish.cli.swim")
    assert "symfish.model.read" not in swim and "symfish.cli.console" in swim
    assert "symfish.cli.swim" not in cli_start_modules() and "symfish.cli.verbs" in cli_start_modules()


def test_the_cli_start_up_is_what_the_check_assumes() -> None:
    """The heavy packages ``symfish`` really loads to build its parser = those the AST walk predicts."""
    code = (
        "import sys; from symfish.cli import build_parser; build_parser(); "
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & {set(HEAVY)!r}))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert ast.literal_eval(done.stdout.strip()) == sorted(cli_on_start())


#: what ``symfish --help`` or ``symfish VERB --help`` may load: the standard library and the
#: command line's own modules (122 for ``--help`` today, 139 at most, for ``export``: ``import
#: numpy`` alone is 185, ``import rich.console`` 100), none of HEAVY
START_UP_MODULES = 145


def _start_up(argv: list[str]) -> tuple[int, list[str], list[str]]:
    """Modules loaded by ``symfish ARGV``: their count, the HEAVY packages, the verb modules."""
    code = (
        f"import sys\nfrom symfish.cli import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n    pass\n"
        "print(len(sys.modules)); print(sorted({m.split('.')[0] for m in sys.modules})); print(sorted(sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    count, loaded, names = done.stdout.strip().splitlines()[-3:]
    verbs = {f"symfish.cli.{m}" for m in VERBS.values()}
    return int(count), sorted(set(ast.literal_eval(loaded)) & HEAVY), sorted(verbs & set(ast.literal_eval(names)))


def test_the_command_line_starts_without_the_heavy_stack() -> None:
    """The parser names every verb and option without importing the work behind them (counted
    modules, not timed): a verb imports NumPy, CasADi, rich, … when it runs, and only the chosen
    verb's module is imported to parse its options."""
    for argv in (["--help"], *([verb, "--help"] for verb in VERBS)):
        count, heavy, verbs = _start_up(argv)
        assert not heavy, f"symfish {' '.join(argv)} loads {heavy}"
        assert count <= START_UP_MODULES, f"symfish {' '.join(argv)} loads {count} modules"
        assert verbs == ([f"symfish.cli.{VERBS[argv[0]]}"] if len(argv) == 2 else []), verbs


def test_the_start_up_check_sees_a_heavy_import() -> None:
    count, heavy, verbs = _start_up(["families"])  # a verb that runs: it loads the wave stage (CasADi)
    assert "casadi" in heavy and "rich" in heavy and count > START_UP_MODULES
    assert verbs == ["symfish.cli.families"]


def test_the_verb_list_is_the_one_the_verbs_give() -> None:
    """``symfish --help`` lists the verbs from :mod:`symfish.cli.verbs` without importing them: the
    same text as the parser built with every verb's module, and each verb parses as before."""
    full = build_parser()
    assert build_parser(()).format_help() == full.format_help()
    for verb in VERBS:
        lazy = build_parser([verb])
        assert lazy.format_help() == full.format_help()
        assert _verb_parser(lazy, verb).format_help() == _verb_parser(full, verb).format_help(), verb


def _verb_parser(parser: argparse.ArgumentParser, verb: str) -> argparse.ArgumentParser:
    return parser._subparsers._group_actions[0].choices[verb]


def test_identify_loads_no_wave_family_nor_splines() -> None:
    """``symfish identify``'s job fits the markers' midline with a planar chain: importing it registers
    no wave family, so neither the families' SX expressions nor SciPy's splines are built or loaded; nor
    the derivation (SymEngine), which a cached replay does not need."""
    code = (
        "import sys, symfish.identify.run\n"
        "print(sorted(m for m in ('symfish.waves.builtin', 'scipy.interpolate', 'xarray', 'symengine')"
        " if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
