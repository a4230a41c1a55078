"""Files the library runs from that live at the top of the repository for people to read.

``ocp/`` (the optimisation scenarios and their models) and ``codegen/firmware/``
(the Arduino firmware's sources and Makefile) stay where users look for them.
In a checkout this package reaches them through two symbolic links
(``resources/ocp`` and ``resources/firmware``); when a wheel is built, setuptools
copies the files behind the links into the wheel as package data, so an
installed symfish finds them here too. Find them with :func:`resource_path`.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from symfish.infra.errors import SymfishError

__all__ = ["resource_path", "scenario_path", "firmware_path"]


def resource_path(*parts: str) -> Path:
    """Path of a bundled resource, e.g. ``resource_path("ocp", "paper_p2p.toml")``.

    :class:`SymfishError` naming the path when this installation does not ship it.
    """
    path = Path(str(resources.files(__name__).joinpath(*parts)))
    if not path.exists():
        raise SymfishError(f"no bundled resource {'/'.join(parts)!r} (looked for {path})")
    return path


def scenario_path(name: str) -> Path:
    """A bundled optimisation scenario of ``ocp/`` by file name, e.g. ``"paper_p2p.toml"``."""
    return resource_path("ocp", name)


def firmware_path() -> Path:
    """The bundled firmware source folder (``codegen/firmware``: its ``Makefile`` and ``src/``)."""
    return resource_path("firmware")
