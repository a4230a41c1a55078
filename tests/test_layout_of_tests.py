"""The test tree's own rules: helpers in ``tests.helpers``, test folders are packages, no path edits.

A test module that imports another test module runs that module's tests'
imports and fixtures twice under two names; a ``sys.path`` edit makes an
import work only after the conftest that made it has run.
"""

from __future__ import annotations

import ast
from pathlib import Path

TESTS = Path(__file__).resolve().parent
DATA = TESTS / "data"


def _sources() -> list[Path]:
    return sorted(p for p in TESTS.rglob("*.py") if DATA not in p.parents)


def _imported(tree: ast.AST) -> list[str]:
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.append(node.module)
    return names


def test_no_test_module_imports_another_or_a_conftest():
    bad = [
        (str(p.relative_to(TESTS)), name)
        for p in _sources()
        for name in _imported(ast.parse(p.read_text(encoding="utf-8")))
        if name.rsplit(".", 1)[-1].startswith("test_") or name.rsplit(".", 1)[-1] == "conftest"
    ]
    assert bad == []


def test_nothing_in_the_tests_edits_sys_path():
    bad = [
        str(p.relative_to(TESTS))
        for p in _sources()
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8")))
        if isinstance(node, ast.Attribute)
        and node.attr == "path"
        and isinstance(node.value, ast.Name)
        and node.value.id == "sys"
    ]
    assert bad == []


def test_every_module_that_is_not_a_test_or_conftest_is_a_helper():
    allowed = {"__init__.py", "conftest.py"}
    bad = [
        str(p.relative_to(TESTS))
        for p in _sources()
        if not p.name.startswith("test_") and p.name not in allowed and p.parent != TESTS / "helpers"
    ]
    assert bad == []


def test_every_folder_of_tests_is_a_package():
    folders = {p.parent for p in _sources()} | {TESTS / "helpers"}
    assert sorted(str(d.relative_to(TESTS.parent)) for d in folders if not (d / "__init__.py").is_file()) == []
