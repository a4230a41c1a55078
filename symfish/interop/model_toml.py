"""A model table as TOML text with comments (the writer behind ``symfish import-model``).

Only what model files need: a header comment, the ``[model]``, ``[water]``
and ``[servos.NAME]`` tables and the ``[[links]]`` / ``[[joints]]`` arrays
with their ``[joints.calibration]`` sub-tables. Each value is a
:class:`Field` that may carry a trailing comment. Floats use ``repr`` (read
back exactly), so the same table always gives the same bytes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from symfish.interop.extension import toml_value
from symfish.interop.frames import num

__all__ = ["Field", "model_toml"]


@dataclass(frozen=True)
class Field:
    """A value and an optional comment written after it."""

    value: Any
    comment: str | None = None


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return num(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(float(x) if not isinstance(x, str) else x) for x in v) + "]"
    if isinstance(v, dict):
        return toml_value(v)
    return num(float(v))


def _lines(table: dict[str, Field | dict]) -> list[str]:
    out = []
    for key, f in table.items():
        if isinstance(f, Field):
            line = f"{key} = {_value(f.value)}"
            out.append(f"{line}  # {f.comment}" if f.comment else line)
    return out


def model_toml(
    header: list[str],
    model: dict[str, Field],
    water: dict[str, Field],
    servos: dict[str, dict[str, Field]],
    links: list[dict[str, Field]],
    joints: list[dict[str, Any]],
    tables: dict[str, dict[str, Field]] | None = None,
) -> str:
    """The TOML text of a model table (see the module docstring); ``tables``: other tables ([markers])."""
    out = [f"# {line}" for line in header]
    out += ["", "[model]", *_lines(model), "", "[water]", *_lines(water)]
    for name, table in (tables or {}).items():
        out += ["", f"[{json.dumps(name)}]", *_lines(table)]
    for name, table in servos.items():
        out += ["", f"[servos.{json.dumps(name)}]", *_lines(table)]
    for link in links:
        out += ["", "[[links]]", *_lines(link)]
    for joint in joints:
        out += ["", "[[joints]]", *_lines(joint), "[joints.calibration]", *_lines(joint["calibration"])]
    return "\n".join(out) + "\n"
