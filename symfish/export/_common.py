"""Checks and helpers shared by the table writers and readers (private)."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from symfish.export.table import SetpointTable
from symfish.infra.errors import BadValue, ExportError
from symfish.infra.guard import guarded, read_input

__all__ = [
    "check_writable",
    "dumps_json",
    "model_summary",
    "wave_summary",
    "FORMAT_NAME",
    "missing_integrity",
    "read_table_file",
]

FORMAT_NAME = "symfish setpoint table"


def _json_default(obj: Any) -> Any:
    """Let NumPy scalars and arrays in metadata serialise as plain JSON."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, tuple | set | frozenset):
        return sorted(obj) if isinstance(obj, set | frozenset) else list(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON-serialisable")


def dumps_json(obj: Any) -> str:
    """Deterministic JSON: sorted keys, compact separators, ASCII, no NaN/inf."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False, default=_json_default
    )


def _limit_problems(table: SetpointTable) -> list[BadValue]:
    problems: list[BadValue] = []
    for key in ("min_us", "max_us", "neutral_us"):
        values = getattr(table, key)
        if len(values) != table.joints:
            problems.append(BadValue(key, values, f"{table.joints} values, one per joint"))
            continue
        for j, v in enumerate(values):
            if not (isinstance(v, int | np.integer) and 0 <= v <= 0xFFFF):
                problems.append(BadValue(f"{key}[{j}]", v, "an integer in [0, 65535] µs"))
    if not problems:
        for j, name in enumerate(table.joint_names):
            lo, mid, hi = table.min_us[j], table.neutral_us[j], table.max_us[j]
            if not lo <= mid <= hi:
                problems.append(BadValue(f"joint {name} limits", (lo, mid, hi), "min_us <= neutral_us <= max_us"))
    return problems


def _sample_problems(table: SetpointTable) -> list[BadValue]:
    problems: list[BadValue] = []
    if not (isinstance(table.rate_hz, int | float) and math.isfinite(table.rate_hz) and table.rate_hz > 0):
        problems.append(BadValue("rate_hz", table.rate_hz, "a finite rate > 0 Hz"))
    if table.length < 1:
        problems.append(BadValue("length", table.length, ">= 1 sample"))
    pulses = np.asarray(table.pulses_us)
    if pulses.dtype.kind == "f" and not np.array_equal(pulses, np.rint(pulses)):
        problems.append(BadValue("pulses_us", "non-integer values", "integer microseconds"))
    elif pulses.dtype.kind not in "iuf":
        problems.append(BadValue("pulses_us.dtype", str(pulses.dtype), "an integer array"))
    if table.angles_rad is not None:
        angles = np.asarray(table.angles_rad)
        if angles.shape != pulses.shape or not np.all(np.isfinite(angles)):
            problems.append(
                BadValue("angles_rad", f"shape {angles.shape}", f"finite values of shape {pulses.shape}, or None")
            )
    for j, name in enumerate(table.joint_names):
        if not name or any(c in name for c in ',\n\r"#') or not name.isprintable():
            problems.append(BadValue(f"joint_names[{j}]", name, 'a non-empty printable name without , " # or newline'))
    return problems


def check_writable(table: SetpointTable, path: object = None) -> None:
    """Raise :class:`ExportError` unless ``table`` can be written faithfully.

    Runs ``table.check_limits()`` first (the servo limits), then checks the
    shape, rate, limit tuples, integer samples, angles and metadata.
    """
    table.check_limits()
    problems = _limit_problems(table) + _sample_problems(table)
    try:
        dumps_json(table.metadata)
    except (TypeError, ValueError) as exc:
        problems.append(
            BadValue("metadata", type(table.metadata).__name__, f"JSON-serialisable without NaN/inf ({exc})")
        )
    if problems:
        where = f" to {str(path)!r}" if path is not None else ""
        raise ExportError(f"setpoint table cannot be written{where}; nothing written", problems)


def model_summary(metadata: dict[str, Any], digits: int | None = None) -> str:
    """``"paper_fish (sha256 0123…)"`` from ``metadata["model"]``, or ``"unknown"``."""
    model = metadata.get("model")
    if not isinstance(model, dict) or "name" not in model:
        return "unknown"
    sha = str(model.get("sha256") or "")
    sha = sha[:digits] if digits else sha
    return f"{model['name']} (sha256 {sha or 'unknown'})"


def wave_summary(metadata: dict[str, Any]) -> str:
    """The wave family named in ``metadata["wave"]["family"]``, or ``"unknown"``."""
    wave = metadata.get("wave")
    if isinstance(wave, dict) and wave.get("family"):
        return str(wave["family"])
    if isinstance(wave, str) and wave:
        return wave
    return "unknown"


def missing_integrity(source: str, what: str, key: str) -> ExportError:
    """The refusal of a table file without its ``crc16`` or ``samples_sha256`` (``what``: line/key)."""
    return ExportError(
        f"{source}: the table's integrity {what} {key!r} is missing, so an edited or "
        "corrupted sample cannot be detected; nothing read (pass allow_unverified=True, "
        "or `symfish upload --allow-unverified`, to use it anyway)",
        [BadValue(key, None, f"a required {what}", source)],
    )


def read_table_file(path: str | os.PathLike[str], parse: Callable[[str, str], SetpointTable]) -> SetpointTable:
    """``parse(text, file)`` of a table file, read under the guard: size limit
    (:data:`symfish.infra.guard.LIMITS_MB` ``"table"``), UTF-8, and any error other than an
    :class:`ExportError` (or a NumPy warning) turned into one naming the file."""
    raw = read_input(path, "table", ExportError)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ExportError(f"cannot read {str(path)!r}: not UTF-8 text (byte {exc.start})") from None
    with guarded(ExportError, str(path), "a symfish setpoint table"):
        return parse(text, str(path))
