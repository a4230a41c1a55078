"""Modules that moved, old path → new path: each old path is an alias that warns once.

The layout groups modules by what they hold (:doc:`/architecture`); the paths
users imported before keep working until :data:`REMOVED_IN` through the
aliases left at the old places (:func:`symfish.infra.lazy.moved_module`), which
import nothing until a name is read.
"""

from __future__ import annotations

__all__ = ["MOVED", "REMOVED_IN"]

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
}
