"""Public names of a package, imported when first used (PEP 562).

A package ``__init__`` lists what it re-exports and from which module; the
module is imported only when one of its names is first read, so importing a
small, light part of a package (the command line's option lists, say) does
not load the NumPy/CasADi stages beside it::

    __getattr__, __dir__ = lazy_exports(__name__, {
        "symfish.studies.free_swim": ("SwimReport", "run_swim"),
    })

``from symfish.swim import run_swim`` works as before; ``__all__`` lists the
same names. Where an exported name is also a submodule's (``symfish.waves.lighthill``,
the module, and ``lighthill``, its function), the name stays the function once the
module is imported, as it did when the package imported everything up front.

A module that moved keeps its old path for one release as an alias
(:func:`symfish.infra.moved.moved_module`): reading a name from it imports the new module, returns
its object and warns once (``DeprecationWarning``) where to import it from now.
"""

from __future__ import annotations

import importlib
import sys
import types
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = ["lazy_exports", "exported_names"]


def exported_names(exports: Mapping[str, Sequence[str]]) -> list[str]:
    """Every name ``exports`` (module → names) re-exports, in order."""
    return [name for names in exports.values() for name in names]


class _LazyPackage(types.ModuleType):
    """A package whose exported names are not replaced by same-named submodules on their import."""

    def __setattr__(self, name: str, value: Any) -> None:
        exported = self.__dict__.get("_lazy_exported", ())
        if name in exported and isinstance(value, types.ModuleType) and value.__name__ == f"{self.__name__}.{name}":
            return  # the import system binding the submodule: the export keeps the name
        super().__setattr__(name, value)


def lazy_exports(
    package: str,
    exports: Mapping[str, Sequence[str]],
    first: Sequence[str] = (),
    moved: Mapping[str, str] | None = None,
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package`` for the names ``exports`` maps
    (module → names it provides); a name is looked up in its module on first use, then kept.

    ``first`` are modules imported before the first name is looked up, for what
    they do on import (the wave package's built-in families register themselves).
    ``moved`` maps names this package still exports but that now belong to
    another package to it: the first read of each warns (``DeprecationWarning``).
    """
    where = {name: module for module, names in exports.items() for name in names}
    home = sys.modules[package]
    home._lazy_exported = frozenset(where)
    home.__class__ = _LazyPackage

    def __getattr__(name: str) -> Any:
        try:
            module = where[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        for needed in first:
            importlib.import_module(needed)
        value = getattr(importlib.import_module(module), name)
        if moved and name in moved:
            warnings.warn(
                f"{package}.{name} moved to {moved[name]}: import it from there", DeprecationWarning, stacklevel=2
            )
        setattr(sys.modules[package], name, value)  # the next read is a plain attribute
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(where))

    return __getattr__, __dir__
