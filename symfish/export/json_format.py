"""JSON export of a setpoint table: metadata, checksums and integer samples.

One JSON object, sorted keys, compact separators, ASCII, ending in ``\\n``:
deterministic bytes for a given table (floats use Python's shortest
round-trip repr; no timestamps). Keys:

- ``format`` ("symfish setpoint table"), ``format_version`` (1),
  ``symfish_version``;
- ``model`` {name, sha256} and ``wave`` {family, parameters} when the table
  metadata has them (else null);
- ``rate_hz`` (Hz), ``length`` (samples), ``joints``, ``joint_names``,
  ``limits`` {min_us, max_us, neutral_us} (µs, per joint);
- ``crc16`` (CRC-16/XMODEM of the samples as little-endian uint16, an int, as
  the firmware computes it) and ``crc16_hex``; ``samples_sha256`` of the same
  bytes;
- ``samples``: list of rows of integer µs; ``angles_rad``: rows of floats
  (rad) or null; ``metadata``: the table's whole metadata.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

import symfish
from symfish.export._common import FORMAT_NAME, check_writable, dumps_json, missing_integrity, read_table_file
from symfish.export.atomic import atomic_write_text
from symfish.export.table import SetpointTable, table_crc16, table_sha256
from symfish.infra.errors import BadValue, ExportError
from symfish.infra.guard import check_depth

__all__ = [
    "table_to_dict",
    "table_to_json",
    "write_json",
    "read_json",
    "parse_json",
    "FORMAT_VERSION",
]

FORMAT_VERSION = 1


def table_to_dict(table: SetpointTable) -> dict[str, Any]:
    """The JSON document of ``table`` as a plain dict."""
    meta = table.metadata
    angles = None
    if table.angles_rad is not None:
        angles = (np.asarray(table.angles_rad, dtype=float) + 0.0).tolist()
    return {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "symfish_version": symfish.__version__,
        "model": meta.get("model"),
        "wave": meta.get("wave"),
        "rate_hz": float(table.rate_hz),
        "length": table.length,
        "joints": table.joints,
        "joint_names": list(table.joint_names),
        "limits": {
            "min_us": [int(v) for v in table.min_us],
            "max_us": [int(v) for v in table.max_us],
            "neutral_us": [int(v) for v in table.neutral_us],
        },
        "crc16": table.crc16,
        "crc16_hex": f"0x{table.crc16:04x}",
        "samples_sha256": table.samples_sha256,
        "samples": np.asarray(table.pulses_us).astype(np.int64).tolist(),
        "angles_rad": angles,
        "metadata": meta,
    }


def table_to_json(table: SetpointTable) -> str:
    """The JSON text of ``table`` (deterministic; see the module docstring)."""
    check_writable(table)
    return dumps_json(table_to_dict(table)) + "\n"


def write_json(table: SetpointTable, path: str | os.PathLike[str]) -> Path:
    """Write ``table`` as JSON, atomically; nothing is written if a check fails."""
    check_writable(table, path)
    return atomic_write_text(path, table_to_json(table))


def _bad(source: str, field: str, value: object, allowed: str) -> ExportError:
    return ExportError(f"{source}: not a valid {FORMAT_NAME} JSON file", [BadValue(field, value, allowed, source)])


def _table_from_doc(doc: dict[str, Any], source: str) -> SetpointTable:
    try:
        limits = doc["limits"]
        pulses = np.array(doc["samples"], dtype=np.int64)
        angles = None if doc.get("angles_rad") is None else np.array(doc["angles_rad"], dtype=float)
        names = tuple(str(n) for n in doc["joint_names"])
        table = SetpointTable(
            joint_names=names,
            rate_hz=float(doc["rate_hz"]),
            pulses_us=pulses.reshape(-1, len(names)) if pulses.size == 0 else pulses,
            min_us=tuple(int(v) for v in limits["min_us"]),
            max_us=tuple(int(v) for v in limits["max_us"]),
            neutral_us=tuple(int(v) for v in limits["neutral_us"]),
            angles_rad=angles,
            metadata=dict(doc.get("metadata") or {}),
        )
    except KeyError as exc:
        raise _bad(source, str(exc.args[0]), None, "a required key") from None
    except (TypeError, ValueError) as exc:
        raise _bad(source, "samples/limits", str(exc), "rows of integers, one per joint") from None
    return table


def parse_json(text: str, source: str = "<json>", *, allow_unverified: bool = False) -> SetpointTable:
    """A :class:`SetpointTable` from JSON text written by :func:`table_to_json`.

    ``crc16`` and ``samples_sha256`` are required and checked;
    ``allow_unverified=True`` accepts a document that lacks them.
    """
    try:
        doc = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise _bad(source, "document", str(exc) or "nested past the parser's recursion", "valid JSON") from None
    check_depth(doc, source, ExportError)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT_NAME:
        raise _bad(source, "format", doc.get("format") if isinstance(doc, dict) else doc, repr(FORMAT_NAME))
    table = _table_from_doc(doc, source)
    if table.pulses_us.ndim != 2 or table.pulses_us.shape[1] != table.joints:
        raise _bad(source, "samples", table.pulses_us.shape, "rows of one value per joint")
    checks = [
        ("length", doc.get("length"), table.length),
        ("crc16", doc.get("crc16"), table_crc16(table.pulses_us)),
        ("samples_sha256", doc.get("samples_sha256"), table_sha256(table.pulses_us)),
    ]
    for key, stated, actual in checks:
        if stated is None and allow_unverified and key != "length":
            continue
        if stated is None and key != "length":
            raise missing_integrity(source, "key", key)
        if stated != actual:
            raise _bad(source, key, stated, f"{actual!r} computed from the samples (file edited or corrupt)")
    return table


def read_json(path: str | os.PathLike[str], *, allow_unverified: bool = False) -> SetpointTable:
    """Read a table written by :func:`write_json`; :class:`ExportError` if invalid.

    The CRC-16, sha256 and length are verified (a document without the CRC
    or hash is refused unless ``allow_unverified``); the servo limits are not (call
    ``table.check_limits()`` before use, as the uploader does).
    """
    return read_table_file(path, lambda text, file: parse_json(text, file, allow_unverified=allow_unverified))
