"""The package's layout: packages grouped by meaning, a shallow import graph, verbs apart from each other.

The import depth is the longest chain of import statements from module to
module inside ``symfish`` (every statement: module-level, in-function and
``TYPE_CHECKING`` alike; ``from package import name`` counts as an import of
the module the package's lazy exports take ``name`` from), each module once
per chain: :func:`tests.helpers.imports.import_graph`, a DAG by
``tests/test_structure.py::test_no_import_cycles``.
"""

from __future__ import annotations

import functools

from symfish.cli import VERBS
from tests.helpers.imports import PACKAGE, import_graph

MAX_IMPORT_DEPTH = 12  #: the seams issue's bound (the chain was 20 deep before the layout change)

#: what each top-level package holds, in the order data flows (ARCHITECTURE.md draws it)
PACKAGES = {
    "infra": "errors, file guards, atomic files, caches, executors, labelled results, plots",
    "model": "the fish model: its data, the file reader, schema bounds, markers, the fitted band",
    "models": "bundled model files",
    "derive": "SymPy/SymEngine derivation of the dynamics",
    "compile": "CasADi functions, RNEA/ABA, generated C, caches",
    "water": "hydrodynamic terms, coefficients and friction laws",
    "waves": "body-wave families and their registry",
    "gait": "inverse kinematics, gaits, torques, servo checks",
    "swim": "the swim engine: the ODE, integrators, control, metrics",
    "studies": "studies built on the engine: one swim, point to point, operating regions",
    "optimize": "trajectory optimisation and its checks",
    "markers": "marker recordings of a real fish",
    "identify": "calibration of the water model against recordings",
    "export": "servo setpoint tables",
    "link": "the serial link and the boards' firmware",
    "interop": "URDF and MJCF",
    "reference": "independent implementations for tests and benchmarks",
    "demo": "the demo pipeline as a library job",
    "cli": "argument parsing and printing",
    "data": "bundled recordings",
    "resources": "package data: scenarios and firmware",
}


def longest_chain(graph: dict[str, set[str]]) -> list[str]:
    """The longest import chain of ``graph`` (a DAG), as the list of its modules."""

    @functools.cache
    def chain(module: str) -> tuple[str, ...]:
        below = max((chain(m) for m in graph[module]), key=len, default=())
        return (module, *below)

    return list(max((chain(m) for m in graph), key=len))


def test_the_depth_measure_counts_a_planted_chain() -> None:
    graph = {"a": {"b", "d"}, "b": {"c"}, "c": set(), "d": set()}
    assert longest_chain(graph) == ["a", "b", "c"]


def test_the_import_depth_stays_within_its_bound() -> None:
    chain = longest_chain(import_graph())
    assert len(chain) - 1 <= MAX_IMPORT_DEPTH, f"{len(chain) - 1} imports deep: " + " → ".join(chain)


def test_no_verb_imports_another_verb() -> None:
    """A verb's module parses and prints; what two verbs share lives in a module of its own."""
    graph = import_graph()
    verbs = {f"symfish.cli.{module}" for module in VERBS.values()}
    assert verbs <= set(graph), sorted(verbs - set(graph))
    crossed = sorted(f"{v} → {d}" for v in verbs for d in graph[v] & verbs)
    assert not crossed, crossed


def test_the_top_level_holds_packages_only() -> None:
    """No flat modules at the top: every module belongs to a package that says what it holds."""
    modules = sorted(p.name for p in PACKAGE.glob("*.py"))
    packages = sorted(p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists())
    assert modules == ["__init__.py"], modules
    assert packages == sorted(PACKAGES), sorted(set(packages) ^ set(PACKAGES))
