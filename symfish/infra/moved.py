"""Modules that moved, old path → new path: each old path is an alias that warns once.

The layout groups modules by what they hold (ARCHITECTURE.md); the paths
users imported before keep working until :data:`REMOVED_IN`: importing
``symfish`` installs :class:`MovedFinder`, which answers an import of an old
path with an alias module (:func:`moved_module`) that imports nothing until a
name is read. No file is left at the old places.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import types
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["MOVED", "REMOVED_IN", "moved_module", "MovedFinder", "install"]

REMOVED_IN = "0.3"

MOVED: dict[str, str] = {
    "symfish.errors": "symfish.infra.errors",
    "symfish.guard": "symfish.infra.guard",
    "symfish.atomic": "symfish.infra.atomic",
    "symfish.fileset": "symfish.infra.fileset",
    "symfish.caches": "symfish.infra.caches",
    "symfish.executor": "symfish.infra.executor",
    "symfish.lazy": "symfish.infra.lazy",
    "symfish.labelled": "symfish.infra.labelled",
    "symfish.plots": "symfish.infra.plots",
    "symfish.hydro": "symfish.water.hydro",
    "symfish.skin_friction": "symfish.water.skin_friction",
    "symfish.validate": "symfish.model.validate",
    "symfish.bounds": "symfish.model.bounds",
    "symfish.band": "symfish.model.band",
    "symfish.marker_layout": "symfish.model.markers",
    "symfish.swim.p2p": "symfish.studies.p2p",
    "symfish.swim.p2p_notes": "symfish.studies.p2p_notes",
    "symfish.swim.p2p_plots": "symfish.studies.p2p_plots",
    "symfish.swim.p2p_result": "symfish.studies.p2p_result",
    "symfish.swim.p2p_table": "symfish.studies.p2p_table",
    "symfish.swim.ore": "symfish.studies.ore",
    "symfish.swim.ore_cells": "symfish.studies.ore_cells",
    "symfish.swim.ore_plots": "symfish.studies.ore_plots",
    "symfish.swim.ore_result": "symfish.studies.ore_result",
    "symfish.swim.swim_plots": "symfish.studies.swim_plots",
    "symfish.swim.animate": "symfish.studies.animate",
    "symfish.swim.report": "symfish.studies.free_swim",
    "symfish.swim.mujoco_check": "symfish.reference.mujoco",
}


def moved_module(old: str) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of the alias left at ``old``, a path in
    :data:`MOVED`: names resolve in the new module, the first read warns."""
    new = MOVED[old]
    warned = False

    def __getattr__(name: str) -> Any:
        nonlocal warned
        if name.startswith("__"):
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        try:
            value = getattr(importlib.import_module(new), name)
        except AttributeError:
            raise AttributeError(f"module {old!r} (now {new!r}) has no attribute {name!r}") from None
        if not warned:
            warned = True
            warnings.warn(
                f"{old} moved to {new}: import {name} from {new} ({old} is removed in symfish {REMOVED_IN})",
                DeprecationWarning,
                stacklevel=2,
            )
        return value

    def __dir__() -> list[str]:
        return sorted(getattr(importlib.import_module(new), "__all__", ()))

    return __getattr__, __dir__


class _Alias(types.ModuleType):
    """An old path's module: names are read from the new module, and set there (so a test's
    ``monkeypatch.setattr(old_module, name, ...)`` patches what the code runs)."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name.startswith("__"):
            super().__setattr__(name, value)
        else:
            setattr(importlib.import_module(MOVED[self.__name__]), name, value)

    def __delattr__(self, name: str) -> None:
        delattr(importlib.import_module(MOVED[self.__name__]), name)


class MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Answers the old paths of :data:`MOVED` (and nothing else) with their alias modules; first on
    ``sys.meta_path``, so a stale copy of an old file (another checkout on the path) is never imported."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        return importlib.util.spec_from_loader(fullname, self) if fullname in MOVED else None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        return _Alias(spec.name)

    def exec_module(self, module: types.ModuleType) -> None:
        module.__doc__ = (
            f"Moved to {MOVED[module.__name__]}; this path warns once and is removed in symfish {REMOVED_IN}."
        )
        getattr_, dir_ = moved_module(module.__name__)
        object.__setattr__(module, "__getattr__", getattr_)
        object.__setattr__(module, "__dir__", dir_)


def install() -> None:
    """Put one :class:`MovedFinder` on ``sys.meta_path`` (again is a no-op)."""
    if not any(isinstance(f, MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, MovedFinder())
