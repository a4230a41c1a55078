"""Lazily exported package names: every one resolves, a submodule never shadows a same-named export,
and importing a package loads none of what it exports."""

from __future__ import annotations

import importlib
import subprocess
import sys
import types
import warnings

import pytest

LAZY_PACKAGES = [
    "symfish.compile",
    "symfish.demo",
    "symfish.derive",
    "symfish.export",
    "symfish.gait",
    "symfish.interop",
    "symfish.link",
    "symfish.markers",
    "symfish.model",
    "symfish.optimize",
    "symfish.reference",
    "symfish.studies",
    "symfish.swim",
    "symfish.waves",
]


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_every_public_name_resolves_to_what_its_module_defines(package):
    pkg = importlib.import_module(package)
    for name in pkg.__all__:
        with warnings.catch_warnings():  # symfish.swim's study names warn (test_a_moved_name_warns_once_...)
            warnings.simplefilter("ignore", DeprecationWarning)
            value = getattr(pkg, name)
        assert value is not None and name in dir(pkg)
        assert not isinstance(value, types.ModuleType), f"{package}.{name} is a module, not its export"


def test_a_same_named_submodule_does_not_replace_the_export():
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            (
                "import symfish.waves.lighthill\n"  # the submodule first, as another module would
                "from symfish.waves import lighthill, families\n"
                "import symfish.waves.builtin\n"
                "print(callable(lighthill), type(lighthill).__name__, len(families()) > 10)"
            ),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stdout.split() == ["True", "function", "True"]


def test_importing_a_package_loads_none_of_its_exports():
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            (
                "import sys\nimport symfish.swim, symfish.waves, symfish.gait, symfish.export, symfish.optimize\n"
                "print(sorted(m for m in sys.modules if m in ('numpy', 'casadi', 'scipy', 'sympy')))"
            ),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stdout.strip() == "[]"


def test_an_unknown_name_is_an_attribute_error():
    import symfish.swim

    with pytest.raises(AttributeError, match="no attribute 'run_nothing'"):
        symfish.swim.run_nothing  # noqa: B018


def test_a_moved_name_warns_once_and_is_the_new_packages_object():
    code = (
        "import warnings\n"
        "warnings.simplefilter('always')\n"
        "with warnings.catch_warnings(record=True) as seen:\n"
        "    import symfish.swim, symfish.studies\n"
        "    same = symfish.swim.run_p2p is symfish.studies.run_p2p and symfish.swim.run_p2p is not None\n"
        "print(same, [str(w.message) for w in seen if w.category is DeprecationWarning])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    same, messages = done.stdout.split(" ", 1)
    assert same == "True"
    assert messages.strip() == "['symfish.swim.run_p2p moved to symfish.studies: import it from there']"
