"""Doors to other robotics tools: a model out as URDF or MJCF, a URDF serial chain in.

* :mod:`symfish.interop.frames` — the chain's fixed transforms in the
  joint-frame convention URDF and MJCF use (shared by both exporters);
* :mod:`symfish.interop.urdf` — :func:`urdf_text`, :func:`write_urdf`;
* :mod:`symfish.interop.mjcf` — :func:`mjcf_text`, :func:`write_mjcf`;
* :mod:`symfish.interop.urdf_read` — a URDF serial chain of revolute joints at
  q = 0 (bodies merged across fixed joints, axes in the root frame);
* :mod:`symfish.interop.dh_fit` — DH rows from the joint axes (common normals);
* :mod:`symfish.interop.urdf_import` — :func:`import_urdf`: URDF → model TOML.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from symfish.infra.errors import ExportError
from symfish.infra.lazy import lazy_exports

if TYPE_CHECKING:
    from symfish.model.fish import FishModel

__all__ = [
    "urdf_text",
    "write_urdf",
    "mjcf_text",
    "write_mjcf",
    "import_urdf",
    "write_imported",
    "ImportedModel",
    "export_model",
    "FORMATS",
]

FORMATS = ("urdf", "mjcf")


def export_model(model: FishModel, fmt: str, out: str | Path) -> Path:
    """Write ``model`` as ``fmt`` ("urdf" or "mjcf") to ``out`` atomically; return the path."""
    if fmt == "urdf":
        from symfish.interop.urdf import write_urdf  # NumPy: loaded when a file is written

        return write_urdf(model, out)
    if fmt == "mjcf":
        from symfish.interop.mjcf import write_mjcf

        return write_mjcf(model, out)
    raise ExportError(f"unknown model format {fmt!r}: one of {', '.join(FORMATS)}")


__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.interop.mjcf": ("mjcf_text", "write_mjcf"),
        "symfish.interop.urdf": ("urdf_text", "write_urdf"),
        "symfish.interop.urdf_import": ("ImportedModel", "import_urdf", "write_imported"),
    },
)
