"""C header export: a ``PROGMEM`` ``uint16_t`` table the Arduino firmware compiles in.

The format is fixed (the firmware is built against it)::

    /* symfish setpoint table — generated, do not edit */
    /* model: paper_fish (sha256 0123456789abcdef), wave: lh-cubic, 50 samples at 50 Hz */
    #ifndef SYMFISH_TABLE_H
    #define SYMFISH_TABLE_H
    #include <stdint.h>
    #ifdef __AVR__
    #include <avr/pgmspace.h>
    #else
    #ifndef PROGMEM
    #define PROGMEM
    #endif
    #endif
    #define SYMFISH_TABLE_JOINTS 2
    #define SYMFISH_TABLE_LENGTH 50
    #define SYMFISH_TABLE_RATE_HZ 50
    #define SYMFISH_TABLE_CRC16 0x1d0fu
    static const uint16_t symfish_min_us[SYMFISH_TABLE_JOINTS] = {900, 900};
    static const uint16_t symfish_max_us[SYMFISH_TABLE_JOINTS] = {2100, 2100};
    static const uint16_t symfish_neutral_us[SYMFISH_TABLE_JOINTS] = {1500, 1500};
    static const uint16_t symfish_table[SYMFISH_TABLE_LENGTH][SYMFISH_TABLE_JOINTS] PROGMEM = {
      {1500, 1500},
      ...
    };
    #endif

Samples are in µs, row = sample (time i / RATE_HZ s), column = joint in the
model's order. ``SYMFISH_TABLE_CRC16`` is :attr:`SetpointTable.crc16`
(CRC-16/XMODEM over the samples as little-endian uint16, sample-major). Every
row ends with a comma (valid C). Text from metadata is sanitised so it cannot
end the comment.

A header is firmware input, so the writer refuses (before any byte is
written) a table the firmware cannot play: :func:`symfish.export.firmware.check_playable`
names the reason (rate outside 40–100 Hz, more joints than the board drives,
a table larger than its flash, a pulse outside the firmware's range) and the
board it would fit. ``mcu="uno"|"mega"`` checks for that board; otherwise any
board that fits will do. ``host_only=True`` skips these checks (a whole-number
rate is still required), e.g. for a host build or a benchmark.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from symfish.export._common import check_writable, model_summary, read_table_file, wave_summary
from symfish.export.atomic import atomic_write_text
from symfish.export.firmware import AVR_MAX_OBJECT_BYTES, Mcu, check_playable
from symfish.export.table import SetpointTable, table_crc16
from symfish.infra.errors import BadValue, ExportError

__all__ = ["table_to_c_header", "write_c_header", "parse_c_header", "read_c_header", "AVR_MAX_OBJECT_BYTES"]


def _comment_safe(text: str) -> str:
    """Printable ASCII only, and no ``*/`` that would close the comment early."""
    text = re.sub(r"[^\x20-\x7e]", "?", text)
    return text.replace("*/", "*_/")


def _integer_rate(table: SetpointTable) -> int:
    rate = float(table.rate_hz)
    rounded = int(round(rate))
    if abs(rate - rounded) > 1e-9 * max(rate, 1.0) or rounded < 1:
        raise ExportError(
            "a C header table needs a whole-number rate; nothing written",
            [BadValue("rate_hz", table.rate_hz, "an integer number of Hz >= 1 for the C header")],
        )
    return rounded


def _c_list(values: Iterable[int]) -> str:
    return "{" + ", ".join(str(int(v)) for v in values) + "}"


def table_to_c_header(table: SetpointTable, *, mcu: str | Mcu | None = None, host_only: bool = False) -> str:
    """The C header text of ``table`` (format above; deterministic).

    Refuses a table the firmware on ``mcu`` (default: any board) cannot play,
    unless ``host_only``.
    """
    check_writable(table)
    if not host_only:
        check_playable(table, mcu, compiled=True)
    rate = _integer_rate(table)
    model = _comment_safe(model_summary(table.metadata, digits=16))
    wave = _comment_safe(wave_summary(table.metadata))
    rows = np.asarray(table.pulses_us).astype(np.int64).tolist()
    body = "".join("  {" + ", ".join(map(str, row)) + "},\n" for row in rows)
    return (
        "/* symfish setpoint table \u2014 generated, do not edit */\n"
        f"/* model: {model}, wave: {wave}, {table.length} samples at {rate} Hz */\n"
        "#ifndef SYMFISH_TABLE_H\n"
        "#define SYMFISH_TABLE_H\n"
        "#include <stdint.h>\n"
        "#ifdef __AVR__\n"
        "#include <avr/pgmspace.h>\n"
        "#else\n"
        "#ifndef PROGMEM\n"
        "#define PROGMEM\n"
        "#endif\n"
        "#endif\n"
        f"#define SYMFISH_TABLE_JOINTS {table.joints}\n"
        f"#define SYMFISH_TABLE_LENGTH {table.length}\n"
        f"#define SYMFISH_TABLE_RATE_HZ {rate}\n"
        f"#define SYMFISH_TABLE_CRC16 0x{table.crc16:04x}u\n"
        f"static const uint16_t symfish_min_us[SYMFISH_TABLE_JOINTS] = {_c_list(table.min_us)};\n"
        f"static const uint16_t symfish_max_us[SYMFISH_TABLE_JOINTS] = {_c_list(table.max_us)};\n"
        "static const uint16_t symfish_neutral_us[SYMFISH_TABLE_JOINTS] = "
        f"{_c_list(table.neutral_us)};\n"
        "static const uint16_t symfish_table[SYMFISH_TABLE_LENGTH][SYMFISH_TABLE_JOINTS] "
        "PROGMEM = {\n"
        f"{body}"
        "};\n"
        "#endif\n"
    )


def write_c_header(
    table: SetpointTable, path: str | os.PathLike[str], *, mcu: str | Mcu | None = None, host_only: bool = False
) -> Path:
    """Write ``table`` as a C header, atomically; nothing is written if a check fails."""
    check_writable(table, path)
    return atomic_write_text(path, table_to_c_header(table, mcu=mcu, host_only=host_only))


def _define(text: str, name: str, source: str, pattern: str = r"(\d+)") -> str:
    match = re.search(rf"^#define {name} {pattern}\s*$", text, re.M)
    if match is None:
        raise ExportError(
            f"{source}: not a symfish table header", [BadValue(name, None, f"a '#define {name}' line", source)]
        )
    return match.group(1)


def _limits(text: str, name: str, source: str) -> tuple[int, ...]:
    match = re.search(rf"symfish_{name}\[SYMFISH_TABLE_JOINTS\] = \{{([\d, ]*)\}};", text)
    if match is None:
        raise ExportError(
            f"{source}: not a symfish table header", [BadValue(f"symfish_{name}", None, "one value per joint", source)]
        )
    return tuple(int(v) for v in match.group(1).split(","))


def parse_c_header(text: str, source: str = "<header>") -> SetpointTable:
    """The table of a header written by :func:`table_to_c_header` (joint names
    ``joint1``…, no metadata); :class:`ExportError` if it is not one, or if its
    samples do not match its length or CRC (edited or corrupt)."""
    joints = int(_define(text, "SYMFISH_TABLE_JOINTS", source))
    length = int(_define(text, "SYMFISH_TABLE_LENGTH", source))
    rate = int(_define(text, "SYMFISH_TABLE_RATE_HZ", source))
    crc = int(_define(text, "SYMFISH_TABLE_CRC16", source, r"0x([0-9a-fA-F]{1,4})u"), 16)
    body = text.partition("PROGMEM = {\n")[2].partition("};")[0]
    rows = [[int(v) for v in row.split(",")] for row in re.findall(r"\{([\d, ]+)\},", body)]
    pulses = np.array(rows, dtype=np.int64).reshape(-1, joints) if rows else np.zeros((0, joints))
    if pulses.shape != (length, joints) or any(len(r) != joints for r in rows):
        raise ExportError(
            f"{source}: the table's samples do not match its defines (edited?)",
            [BadValue("symfish_table", f"{len(rows)} rows", f"{length} rows of {joints} values", source)],
        )
    if table_crc16(pulses) != crc:
        raise ExportError(
            f"{source}: CRC-16 mismatch (file edited or corrupt)",
            [
                BadValue(
                    "SYMFISH_TABLE_CRC16",
                    f"0x{crc:04x}",
                    f"0x{table_crc16(pulses):04x} computed from the samples",
                    source,
                )
            ],
        )
    names = tuple(f"joint{k + 1}" for k in range(joints))
    return SetpointTable(
        names,
        float(rate),
        pulses,
        _limits(text, "min_us", source),
        _limits(text, "max_us", source),
        _limits(text, "neutral_us", source),
    )


def read_c_header(path: str | os.PathLike[str]) -> SetpointTable:
    """Read a table header written by :func:`write_c_header` (see :func:`parse_c_header`)."""
    return read_table_file(path, parse_c_header)
