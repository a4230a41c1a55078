"""Moved modules: every old path still gives the new module's objects, warns once, and imports nothing early."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from symfish.infra.moved import MOVED

PROBE = """
import importlib, json, sys, warnings
from symfish.infra.moved import MOVED
out = {}
for old, new in MOVED.items():
    alias = importlib.import_module(old)
    loaded = new in sys.modules
    names = list(importlib.import_module(new).__all__)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        same = all(getattr(alias, n) is getattr(sys.modules[new], n) for n in names)
    moved_warnings = [str(w.message) for w in caught if issubclass(w.category, DeprecationWarning)]
    out[old] = {"same": same, "names": len(names), "warnings": moved_warnings, "dir": dir(alias) == sorted(names)}
print(json.dumps(out))
"""


def test_every_old_path_resolves_to_the_new_objects_and_warns_once():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    found = json.loads(done.stdout)
    assert set(found) == set(MOVED)
    for old, seen in found.items():
        assert seen["same"] and seen["names"] > 0 and seen["dir"], old
        assert len(seen["warnings"]) == 1, (old, seen["warnings"])
        assert MOVED[old] in seen["warnings"][0] and "removed in symfish" in seen["warnings"][0]


def test_an_alias_imports_nothing_until_a_name_is_read():
    probe = (
        "import sys, symfish.errors, symfish.hydro\n"
        "print('symfish.water.hydro' in sys.modules, 'casadi' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "False"]


def test_a_name_the_new_module_lacks_is_an_attribute_error():
    import symfish.guard

    with pytest.raises(AttributeError, match="now 'symfish.infra.guard'"):
        symfish.guard.no_such_reader  # noqa: B018


def test_setting_a_name_through_an_old_path_sets_it_where_the_code_reads_it(monkeypatch):
    import symfish.plots

    import symfish.infra.plots

    def fake_save(fig, path):  # noqa: ANN001, ANN202
        return path

    with pytest.warns(DeprecationWarning, match="symfish.plots moved to symfish.infra.plots"):
        monkeypatch.setattr(symfish.plots, "save", fake_save)  # reads the old value first: the one warning
    assert symfish.infra.plots.save is fake_save
