"""Write and read setpoint tables by format: CSV, JSON, C header.

:func:`write_table` picks the format from ``fmt`` or the file suffix
(``.csv``, ``.json``, ``.h``). Every writer re-checks
:meth:`SetpointTable.check_limits` (and the other checks of a writable table)
before producing any byte, renders the whole file in memory and writes it
atomically, so a refused table leaves nothing behind and an existing file is
never half-overwritten. Output is deterministic: the same table gives the same
bytes. The per-format modules (:mod:`.csv_format`, :mod:`.json_format`,
:mod:`.c_header`) document each layout.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from symfish.export.c_header import table_to_c_header, write_c_header
from symfish.export.csv_format import read_csv, table_to_csv, write_csv
from symfish.export.json_format import read_json, table_to_json, write_json
from symfish.export.options import TABLE_FORMATS
from symfish.export.table import SetpointTable
from symfish.infra.errors import BadValue, ExportError

__all__ = [
    "TABLE_FORMATS",
    "SUFFIX_FORMATS",
    "format_for_path",
    "render_table",
    "write_table",
    "read_table",
    "write_csv",
    "write_json",
    "write_c_header",
    "read_csv",
    "read_json",
    "table_to_csv",
    "table_to_json",
    "table_to_c_header",
]

"""Every format a setpoint table can be written in (also the file suffixes)."""

SUFFIX_FORMATS: dict[str, str] = {f".{fmt}": fmt for fmt in TABLE_FORMATS}
"""File suffix → format name."""

_RENDER: dict[str, Callable[..., str]] = {
    "csv": table_to_csv,
    "json": table_to_json,
    "h": table_to_c_header,
}
_WRITE: dict[str, Callable[..., Path]] = {
    "csv": write_csv,
    "json": write_json,
    "h": write_c_header,
}
_READ: dict[str, Callable[..., SetpointTable]] = {
    "csv": read_csv,
    "json": read_json,
}


def format_for_path(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """Format name ("csv", "json", "h") from ``fmt`` or the suffix of ``path``."""
    if fmt is not None:
        name = fmt.lower().lstrip(".")
        name = "h" if name in ("c", "header", "c-header") else name
        if name not in _RENDER:
            raise ExportError("unknown table format", [BadValue("fmt", fmt, "one of: csv, json, h")])
        return name
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIX_FORMATS:
        raise ExportError(
            f"cannot tell the table format of {str(path)!r}",
            [BadValue("suffix", suffix, "one of: " + ", ".join(SUFFIX_FORMATS))],
        )
    return SUFFIX_FORMATS[suffix]


def render_table(table: SetpointTable, fmt: str, **options: Any) -> str:
    """The text of ``table`` in format ``fmt`` ("csv", "json" or "h"), checked first.

    ``options`` go to the format's renderer: ``angles=False`` (CSV),
    ``mcu="uno"|"mega"`` or ``host_only=True`` (C header).
    """
    return _RENDER[format_for_path("", fmt)](table, **options)


def write_table(table: SetpointTable, path: str | os.PathLike[str], fmt: str | None = None, **options: Any) -> Path:
    """Write ``table`` to ``path`` in ``fmt`` or the format its suffix names; return the path.

    ``options`` as for :func:`render_table`.
    """
    return _WRITE[format_for_path(path, fmt)](table, path, **options)


def read_table(
    path: str | os.PathLike[str], fmt: str | None = None, *, allow_unverified: bool = False
) -> SetpointTable:
    """Read a CSV or JSON table (C headers are write-only).

    Its CRC-16 and samples sha256 must be present and right; a file without
    them is refused unless ``allow_unverified=True``.
    """
    name = format_for_path(path, fmt)
    if name not in _READ:
        raise ExportError(
            f"cannot read {str(path)!r}: C headers are write-only", [BadValue("format", name, "csv or json")]
        )
    return _READ[name](path, allow_unverified=allow_unverified)
