"""CSV export of a setpoint table: ``#`` header lines with units, then one row per sample.

Layout (deterministic bytes, ``\\n`` line ends, no timestamps)::

    # symfish setpoint table
    # symfish_version: 0.1.0
    # model: paper_fish (sha256 <64 hex>)
    # wave: lh-cubic
    # rate_hz: 50.0
    # samples: 50
    # joints: body_yaw,tail_yaw
    # min_us: 900,900
    # max_us: 2100,2100
    # neutral_us: 1500,1500
    # crc16: 0x1d0f
    # samples_sha256: <64 hex>
    # metadata: {...sorted compact JSON...}
    # units: t_s = time (s); <joint>_us = pulse width (µs); <joint>_rad = joint angle (rad)
    t_s,body_yaw_us,tail_yaw_us,body_yaw_rad,tail_yaw_rad
    0.000000,1500,1500,0.000000000,0.000000000

Times are printed ``%.6f`` (µs resolution), angles ``%.9f`` (nrad), pulses as
integers; the ``_rad`` columns are present when the table carries angles.
:func:`read_csv` requires and checks the CRC and hash, so a hand-edited file is
caught; a file without them is refused unless ``allow_unverified=True``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

import symfish
from symfish.export._common import (
    FORMAT_NAME,
    check_writable,
    dumps_json,
    missing_integrity,
    model_summary,
    read_table_file,
    wave_summary,
)
from symfish.export.atomic import atomic_write_text
from symfish.export.table import SetpointTable, table_crc16, table_sha256
from symfish.infra.errors import BadValue, ExportError
from symfish.infra.guard import check_depth

__all__ = ["table_to_csv", "write_csv", "read_csv", "parse_csv"]


def _ints(values: tuple[int, ...]) -> str:
    return ",".join(str(int(v)) for v in values)


def _header_lines(table: SetpointTable, with_angles: bool) -> list[str]:
    names = table.joint_names
    columns = ["t_s"] + [f"{n}_us" for n in names]
    if with_angles:
        columns += [f"{n}_rad" for n in names]
    return [
        f"# {FORMAT_NAME}",
        f"# symfish_version: {symfish.__version__}",
        f"# model: {model_summary(table.metadata)}",
        f"# wave: {wave_summary(table.metadata)}",
        f"# rate_hz: {float(table.rate_hz)!r}",
        f"# samples: {table.length}",
        f"# joints: {','.join(names)}",
        f"# min_us: {_ints(table.min_us)}",
        f"# max_us: {_ints(table.max_us)}",
        f"# neutral_us: {_ints(table.neutral_us)}",
        f"# crc16: 0x{table.crc16:04x}",
        f"# samples_sha256: {table.samples_sha256}",
        f"# metadata: {dumps_json(table.metadata)}",
        "# units: t_s = time (s); <joint>_us = pulse width (µs); <joint>_rad = joint angle (rad)",
        ",".join(columns),
    ]


def table_to_csv(table: SetpointTable, *, angles: bool = True) -> str:
    """The CSV text of ``table`` (angle columns when ``angles`` and the table has them)."""
    check_writable(table)
    with_angles = angles and table.angles_rad is not None
    j = table.joints
    row_fmt = "%.6f" + ",%d" * j + (",%.9f" * j if with_angles else "") + "\n"
    times = (np.arange(table.length) / table.rate_hz).tolist()
    pulses = np.asarray(table.pulses_us).astype(np.int64).tolist()
    if with_angles:
        # + 0.0 turns -0.0 into 0.0, so equal tables give equal bytes.
        ang = (np.asarray(table.angles_rad, dtype=float) + 0.0).tolist()
        body = "".join(row_fmt % (t, *p, *a) for t, p, a in zip(times, pulses, ang, strict=True))
    else:
        body = "".join(row_fmt % (t, *p) for t, p in zip(times, pulses, strict=True))
    return "\n".join(_header_lines(table, with_angles)) + "\n" + body


def write_csv(table: SetpointTable, path: str | os.PathLike[str], *, angles: bool = True) -> Path:
    """Write ``table`` as CSV, atomically; nothing is written if a check fails."""
    check_writable(table, path)
    return atomic_write_text(path, table_to_csv(table, angles=angles))


def _fail(source: str, line: int, message: str, value: object, allowed: str) -> ExportError:
    return ExportError(
        f"{source}: not a valid {FORMAT_NAME} CSV: {message}",
        [BadValue(f"line {line}" if line else "header", value, allowed, source)],
    )


def _parse_header(lines: list[str], source: str) -> tuple[dict[str, str], int]:
    """``# key: value`` lines up to the column line; return them and its index."""
    if not lines or lines[0].strip() != f"# {FORMAT_NAME}":
        raise _fail(source, 1, "missing title line", lines[0] if lines else "", f"'# {FORMAT_NAME}'")
    fields: dict[str, str] = {}
    for k, line in enumerate(lines[1:], start=1):
        if not line.startswith("#"):
            return fields, k
        key, sep, value = line[1:].strip().partition(":")
        if sep:
            fields[key.strip()] = value.strip()
    raise _fail(source, len(lines), "no column line", "", "a line 't_s,<joint>_us,...'")


def _require(fields: dict[str, str], key: str, source: str) -> str:
    if key not in fields:
        raise _fail(source, 0, f"header field {key!r} missing", None, f"'# {key}: ...'")
    return fields[key]


def _int_tuple(text: str, key: str, source: str) -> tuple[int, ...]:
    try:
        return tuple(int(v) for v in text.split(","))
    except ValueError:
        raise _fail(source, 0, f"bad {key}", text, "comma-separated integers") from None


def _parse_rows(lines: list[str], first: int, source: str, n_cols: int) -> np.ndarray:
    try:
        data = np.loadtxt(lines[first:], delimiter=",", dtype=float, ndmin=2)
    except ValueError as exc:
        raise _fail(source, first + 1, f"bad row ({exc})", None, f"{n_cols} numbers") from None
    if data.shape[1] != n_cols:
        raise _fail(source, first + 1, "wrong number of columns", data.shape, f"{n_cols} columns")
    return data


def parse_csv(text: str, source: str = "<csv>", *, allow_unverified: bool = False) -> SetpointTable:
    """A :class:`SetpointTable` from CSV text written by :func:`table_to_csv`.

    The ``crc16`` and ``samples_sha256`` lines are required (and checked);
    ``allow_unverified=True`` accepts a table that lacks them (a table that
    has them is checked all the same).
    """
    lines = text.splitlines()
    fields, col_line = _parse_header(lines, source)
    names = tuple(_require(fields, "joints", source).split(","))
    try:
        rate = float(_require(fields, "rate_hz", source))
        metadata = json.loads(fields.get("metadata", "{}"))
    except (ValueError, RecursionError) as exc:
        raise _fail(
            source, 0, f"bad rate_hz or metadata ({exc or 'nested too deeply'})", None, "a number / JSON"
        ) from None
    check_depth(metadata, source, ExportError)
    columns = lines[col_line].split(",")
    base = ["t_s"] + [f"{n}_us" for n in names]
    with_angles = columns == base + [f"{n}_rad" for n in names]
    if columns != base and not with_angles:
        raise _fail(source, col_line + 1, "columns do not match the joints", columns, ",".join(base))
    data = _parse_rows(lines, col_line + 1, source, len(columns))
    j = len(names)
    pulses = data[:, 1 : 1 + j]
    if not np.array_equal(pulses, np.rint(pulses)):
        raise _fail(source, col_line + 2, "non-integer pulse", None, "integer µs")
    table = SetpointTable(
        joint_names=names,
        rate_hz=rate,
        pulses_us=pulses.astype(np.int64),
        min_us=_int_tuple(_require(fields, "min_us", source), "min_us", source),
        max_us=_int_tuple(_require(fields, "max_us", source), "max_us", source),
        neutral_us=_int_tuple(_require(fields, "neutral_us", source), "neutral_us", source),
        angles_rad=data[:, 1 + j :] if with_angles else None,
        metadata=metadata if isinstance(metadata, dict) else {},
    )
    _verify(table, fields, data[:, 0], source, allow_unverified)
    return table


def _require_integrity(fields: dict[str, str], source: str) -> None:
    for key in ("crc16", "samples_sha256"):
        if key not in fields:
            raise missing_integrity(source, "line", f"# {key}:")


def _verify(
    table: SetpointTable, fields: dict[str, str], t_s: np.ndarray, source: str, allow_unverified: bool = False
) -> None:
    """Check sample count, times, CRC and hash against the header."""
    if not allow_unverified:
        _require_integrity(fields, source)
    if fields.get("samples") not in (None, str(table.length)):
        raise _fail(source, 0, "sample count differs from the header", table.length, f"{fields['samples']} samples")
    if not np.allclose(t_s, np.arange(table.length) / table.rate_hz, rtol=0.0, atol=1e-6):
        raise _fail(source, 0, "t_s column is not i / rate_hz", None, f"rate {table.rate_hz} Hz")
    crc = fields.get("crc16")
    if crc is not None and crc.lower() != f"0x{table_crc16(table.pulses_us):04x}":
        raise _fail(source, 0, "CRC-16 mismatch (file edited or corrupt)", crc, f"0x{table_crc16(table.pulses_us):04x}")
    sha = fields.get("samples_sha256")
    if sha is not None and sha != table_sha256(table.pulses_us):
        raise _fail(source, 0, "samples sha256 mismatch (file edited or corrupt)", sha, table_sha256(table.pulses_us))


def read_csv(path: str | os.PathLike[str], *, allow_unverified: bool = False) -> SetpointTable:
    """Read a table written by :func:`write_csv`; :class:`ExportError` if invalid.

    The CRC-16, sha256, sample count and times are verified (a file without
    the CRC or hash line is refused unless ``allow_unverified``); the servo limits
    are not (call ``table.check_limits()`` before use, as the uploader does),
    so a bad file can still be inspected.
    """
    return read_table_file(path, lambda text, file: parse_csv(text, file, allow_unverified=allow_unverified))
