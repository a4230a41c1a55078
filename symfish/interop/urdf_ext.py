"""The symfish URDF extension: the model file's own data in elements other URDF readers ignore.

Namespace :data:`NAMESPACE` (prefix ``symfish``), written by
:func:`symfish.interop.urdf.urdf_text` and read by
:func:`symfish.interop.urdf_import.import_urdf`:

* under ``<robot>``: ``<symfish:model description base/>``,
  ``<symfish:water …/>`` (every key of the ``[water]`` table), one
  ``<symfish:servo name …/>`` per servo and one ``<symfish:table name …/>``
  per other table of the model (``[markers]``);
* in each ``<link>``: ``<symfish:link …/>`` — ``length_m``, ``span_m``,
  ``width_m``, ``volume_m3``, ``centre_m``, ``buoyancy_centre_m`` (points in
  the link's DH frame i, as in the model file), ``wetted_length_m``;
* in each ``<joint>``: ``<symfish:joint …/>`` — ``servo``, the DH row
  (``theta_offset_rad d_m a_m alpha_rad``) and ``calibration`` (an inline table).

Every attribute is a model-file key whose value is a TOML value
(:func:`symfish.interop.extension.toml_value`), so keys added to the model
format later survive without a change here. Pinocchio (urdfdom) and MuJoCo's
URDF loader skip elements they do not know.
"""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from symfish.infra.errors import ModelError
from symfish.infra.guard import read_input
from symfish.interop.extension import ModelTables, parse_toml_value, toml_value

__all__ = ["NAMESPACE", "PREFIX", "ext_element", "read_urdf_extension"]

#: The extension's XML namespace.
NAMESPACE = "urn:symfish:urdf-extension:1"
#: Its prefix in written files.
PREFIX = "symfish"


def ext_element(tag: str, table: dict[str, Any], **first: str) -> ET.Element:
    """``<symfish:TAG key="TOML value" …/>`` (``first``: plain attributes written before the keys)."""
    return ET.Element(f"{PREFIX}:{tag}", {**first, **{k: toml_value(v) for k, v in table.items()}})


def _table(el: ET.Element | None, file: str, where: str, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    if el is None:
        return {}
    return {k: parse_toml_value(v, file, f"{where}.{k}") for k, v in el.attrib.items() if k not in skip}


def read_urdf_extension(path: str | Path) -> ModelTables | None:
    """The extension's tables in a URDF file, or ``None`` when it has no ``<symfish:model>``.

    Call it after :func:`~symfish.interop.urdf_read.read_urdf_chain` (which refuses an oversized or
    malformed file first)."""
    file = str(path)
    root = ET.parse(io.BytesIO(read_input(path, "URDF", ModelError))).getroot()
    ns = f"{{{NAMESPACE}}}"
    head = root.find(f"{ns}model")
    if head is None:
        return None
    servos = {
        el.get("name", ""): _table(el, file, f"symfish:servo {el.get('name')!r}", ("name",))
        for el in root.findall(f"{ns}servo")
    }
    links = {
        el.get("name"): _table(el.find(f"{ns}link"), file, f"link {el.get('name')!r}.symfish:link")
        for el in root.findall("link")
        if el.find(f"{ns}link") is not None
    }
    joints = {
        el.get("name"): _table(el.find(f"{ns}joint"), file, f"joint {el.get('name')!r}.symfish:joint")
        for el in root.findall("joint")
        if el.find(f"{ns}joint") is not None
    }
    tables = {
        el.get("name", ""): _table(el, file, f"symfish:table {el.get('name')!r}", ("name",))
        for el in root.findall(f"{ns}table")
    }
    return ModelTables(
        _table(head, file, "symfish:model"),
        _table(root.find(f"{ns}water"), file, "symfish:water"),
        servos,
        links,
        joints,
        tables,
    )
