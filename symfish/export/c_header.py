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
(CRC-16/XMODEM over the samples as little-endian uint16, sample-major). The
rate must be a whole number of Hz (the firmware's timer runs on integer Hz).
Every row ends with a comma (valid C). Text from metadata is sanitised so it
cannot end the comment.

Size: avr-gcc refuses any single object over 32767 bytes (16-bit ``size_t``),
i.e. more than 16383 setpoints (``length × joints``), on the ATmega328P and the
ATmega2560 alike; the writer refuses such a table up front with that reason
(``max_bytes=None`` lifts the check, e.g. for a host-only build).
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from symfish.errors import BadValue, ExportError
from symfish.export._common import check_writable, model_summary, wave_summary
from symfish.export.atomic import atomic_write_text
from symfish.export.table import SetpointTable

__all__ = ["table_to_c_header", "write_c_header", "AVR_MAX_OBJECT_BYTES"]

AVR_MAX_OBJECT_BYTES = 32767
"""Largest single object avr-gcc accepts (16-bit ``size_t``): 16383 uint16 setpoints."""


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


def _check_size(table: SetpointTable, max_bytes: int | None) -> None:
    size = 2 * table.length * table.joints
    if max_bytes is not None and size > max_bytes:
        raise ExportError(
            "setpoint table too large for one AVR array; nothing written",
            [BadValue("2 bytes × length × joints", size,
                     f"<= {max_bytes} bytes (avr-gcc's object limit): at most "
                     f"{max_bytes // (2 * table.joints)} samples of {table.joints} joints; "
                     "lower the rate or the duration, or pass max_bytes=None for a host build")],
        )


def table_to_c_header(table: SetpointTable, *,
                      max_bytes: int | None = AVR_MAX_OBJECT_BYTES) -> str:
    """The C header text of ``table`` (format above; deterministic).

    Refuses a table whose ``symfish_table`` would exceed ``max_bytes`` bytes.
    """
    check_writable(table)
    rate = _integer_rate(table)
    _check_size(table, max_bytes)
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


def write_c_header(table: SetpointTable, path: str | os.PathLike[str], *,
                   max_bytes: int | None = AVR_MAX_OBJECT_BYTES) -> Path:
    """Write ``table`` as a C header, atomically; nothing is written if a check fails."""
    check_writable(table, path)
    return atomic_write_text(path, table_to_c_header(table, max_bytes=max_bytes))
