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

from pathlib import Path

from symfish.errors import ExportError
from symfish.interop.mjcf import mjcf_text, write_mjcf
from symfish.interop.urdf import urdf_text, write_urdf
from symfish.interop.urdf_import import ImportedModel, import_urdf, write_imported
from symfish.model import FishModel

__all__ = ["urdf_text", "write_urdf", "mjcf_text", "write_mjcf", "import_urdf", "write_imported",
           "ImportedModel", "export_model", "FORMATS"]

FORMATS = ("urdf", "mjcf")


def export_model(model: FishModel, fmt: str, out: str | Path) -> Path:
    """Write ``model`` as ``fmt`` ("urdf" or "mjcf") to ``out`` atomically; return the path."""
    if fmt == "urdf":
        return write_urdf(model, out)
    if fmt == "mjcf":
        return write_mjcf(model, out)
    raise ExportError(f"unknown model format {fmt!r}: one of {', '.join(FORMATS)}")
