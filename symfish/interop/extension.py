"""What a model file says that URDF and MJCF cannot hold, as tables of model-file keys.

:func:`model_tables` splits a :class:`~symfish.model.FishModel` into the parts
the exporters carry beside the formats' own elements (mass, COM, inertia,
joint placement and angle limits stay in those):

* ``model``: ``description``, ``base``;
* ``water``: every field of :class:`~symfish.model.Water` (generic: a field the
  model gains later is carried too);
* ``servos``: per servo name, every field but ``name``;
* ``links``: per link name, every field but ``name``, ``mass_kg``, ``com_m``
  and ``inertia_kg_m2`` (the section's both extents, volume, length, geometric
  centre and centre of buoyancy, in the link's DH frame i — the file's own
  numbers); fields left at their default (``None``) are omitted;
* ``joints``: per joint name, the servo's name, the DH row and the
  ``calibration`` table;
* ``tables``: the model's other tables (``[markers]``), generic.

In MJCF (:func:`flat_fields`) each value is one ``<custom>`` field named
``symfish/<section>[/<name>]/<key>``: a ``<numeric>`` for numbers and lists of
numbers, a ``<text>`` holding the TOML value for the rest. In URDF, values
are written as TOML values (:func:`toml_value`: ``0.08``,
``[0.075, 0.0, 0.0]``, ``"HS-5646WP"``, inline tables), read back by
:func:`parse_toml_value`, so each keeps its type and its exact double.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import tomllib
from dataclasses import dataclass
from typing import Any

from symfish.infra.errors import BadValue, ModelError
from symfish.interop.frames import num
from symfish.model.fish import FishModel

__all__ = [
    "ModelTables",
    "model_tables",
    "toml_value",
    "parse_toml_value",
    "flat_fields",
    "is_numeric",
    "IN_FORMAT_LINK_KEYS",
    "IN_FORMAT_JOINT_KEYS",
]

#: Link fields the URDF/MJCF elements themselves hold (not repeated in the extension).
IN_FORMAT_LINK_KEYS = ("name", "mass_kg", "com_m", "inertia_kg_m2")
#: Joint fields the URDF/MJCF elements themselves hold.
IN_FORMAT_JOINT_KEYS = ("name", "angle_min_rad", "angle_max_rad")

#: FishModel fields the tables above hold (or the file's identity): the rest are its other tables.
_MODEL_FIELDS = ("name", "description", "base", "water", "links", "joints", "path", "sha256")
_LITERAL = re.compile(r"[ !#-&(-~]*")  # printable ASCII without ' (and without ")
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


@dataclass(frozen=True)
class ModelTables:
    """The extension's tables (see the module docstring); plain TOML-able values."""

    model: dict[str, Any]
    water: dict[str, Any]
    servos: dict[str, dict[str, Any]]
    links: dict[str, dict[str, Any]]
    joints: dict[str, dict[str, Any]]
    tables: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)  #: other tables ([markers])


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {
            f.name: _plain(getattr(value, f.name))
            for f in dataclasses.fields(value)
            if getattr(value, f.name) is not None
        }
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def _fields(obj: Any, skip: tuple[str, ...]) -> dict[str, Any]:
    return {
        f.name: _plain(getattr(obj, f.name))
        for f in dataclasses.fields(obj)
        if f.name not in skip and getattr(obj, f.name) is not None
    }


def _water_table(model: FishModel) -> dict[str, Any]:
    """The ``[water]`` table as its file has it: every field, the optional terms' list only when it names
    some, and their coefficients as their own keys (not the ``extra`` pairs they are kept in)."""
    w = model.water
    table = _fields(w, ("terms", "extra"))
    if w.terms:
        table["terms"] = list(w.terms)
    return {**table, **dict(w.extra)}


def model_tables(model: FishModel) -> ModelTables:
    """The model's extension tables (see the module docstring)."""
    servos = {j.servo.name: _fields(j.servo, ("name",)) for j in model.joints}
    joints = {}
    for j in model.joints:
        table = _fields(j, IN_FORMAT_JOINT_KEYS + ("servo",))
        joints[j.name] = {"servo": j.servo.name, **table}
    return ModelTables(
        model={"description": model.description, "base": model.base},
        water=_water_table(model),
        servos=servos,
        links={link.name: _fields(link, IN_FORMAT_LINK_KEYS) for link in model.links},
        joints=joints,
        tables={k: v for k, v in _fields(model, _MODEL_FIELDS).items() if isinstance(v, dict)},
    )


def toml_value(value: Any) -> str:
    """A value as TOML text: floats in shortest exact form, strings escaped, lists, inline tables."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return num(value)
    if isinstance(value, str):
        if _LITERAL.fullmatch(value):
            return f"'{value}'"  # a TOML literal string: no escapes needed
        return json.dumps(value, ensure_ascii=True).replace("\x7f", "\\u007f")
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {type(value).__name__}")


def _key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else json.dumps(key, ensure_ascii=True)


def parse_toml_value(text: str, file: str, where: str) -> Any:
    """A TOML value read back from :func:`toml_value`'s text; a ModelError naming file and field."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(
            f"cannot import {file}", [BadValue(where, text, f"must be a TOML value (symfish extension): {exc}", file)]
        ) from None


def flat_fields(tables: ModelTables) -> dict[str, Any]:
    """The tables flattened to ``symfish/<section>[/<name>]/<key>[/<subkey>]`` → value (MJCF custom names)."""
    out: dict[str, Any] = {}

    def put(prefix: str, table: dict[str, Any]) -> None:
        for key, value in table.items():
            if isinstance(value, dict):
                put(f"{prefix}/{key}", value)
            else:
                out[f"{prefix}/{key}"] = value

    put("symfish/model", tables.model)
    put("symfish/water", tables.water)
    for name, table in tables.tables.items():
        put(f"symfish/{name}", table)
    for section, named in (("servo", tables.servos), ("link", tables.links), ("joint", tables.joints)):
        for name, table in named.items():
            put(f"symfish/{section}/{name}", table)
    return out


def is_numeric(value: Any) -> bool:
    """A number or a list of numbers (not a bool): an MJCF ``<numeric>``; anything else is ``<text>``."""
    items = value if isinstance(value, list) else [value]
    return bool(items) and all(isinstance(v, int | float) and not isinstance(v, bool) for v in items)
