"""Helpers of the firmware tests: tables, headers, builds, pulse checks."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from symfish.export.c_header import table_to_c_header
from symfish.export.table import SetpointTable
from symfish.link.simulator import SimRecord

FIRMWARE = Path(__file__).resolve().parents[2] / "codegen" / "firmware"
CYCLES_PER_US = 16


def require(tools: list[str], headers: list[str] = ()) -> None:
    """Skip (locally) or fail (CI=true) when a tool or header is missing."""
    missing = [t for t in tools if shutil.which(t) is None]
    missing += [h for h in headers if not Path(h).is_file()]
    if missing:
        msg = f"firmware toolchain missing: {', '.join(missing)} (run `make apt`)"
        if os.environ.get("CI") == "true":
            pytest.fail(msg)
        pytest.skip(msg)


def sine_table(n: int, joints: int = 2, amp: float = 300.0, rate: float = 50.0,
               phase: float = 0.0) -> SetpointTable:
    """A smooth test gait of ``n`` samples, distinct per joint (µs)."""
    i = np.arange(n)[:, None]
    j = np.arange(joints)[None, :]
    pulses = np.rint(1500 + amp * np.sin(2 * np.pi * i / n + phase + j * np.pi / 3)).astype(int)
    names = tuple(f"joint{k + 1}" for k in range(joints))
    return SetpointTable(names, rate, pulses, (900,) * joints, (2100,) * joints,
                         (1500,) * joints)


def write_header(table: SetpointTable, path: Path, crc: int | None = None) -> Path:
    """The exporter's C header of ``table``; ``crc`` overrides its checksum."""
    text = table_to_c_header(table)
    if crc is not None:
        text = re.sub(r"SYMFISH_TABLE_CRC16 0x[0-9a-f]+u", f"SYMFISH_TABLE_CRC16 0x{crc:04x}u",
                      text)
    path.write_text(text)
    return path


def make(build: Path, header: Path, *targets: str) -> subprocess.CompletedProcess[str]:
    """Run the firmware Makefile into ``build`` with ``header`` as the table."""
    return subprocess.run(
        ["make", "-s", "-C", str(FIRMWARE), f"BUILD={build}", f"TABLE={header}", *targets],
        capture_output=True, text=True, timeout=300,
    )


def steady_widths(rec: SimRecord, joint: int, skip: int = 1) -> np.ndarray:
    """Pulse widths of ``joint`` in whole µs, after ``skip`` start-up pulses."""
    cycles = rec.pulses[joint][skip:, 1]
    assert np.all(cycles % (CYCLES_PER_US // 2) == 0), "width not on the 0.5 µs timer grid"
    return cycles / CYCLES_PER_US


def match_cyclic(widths: np.ndarray, column: np.ndarray) -> int:
    """Offset k with widths[i] == column[(k + i) % n] for all i, or -1."""
    n = len(column)
    for k in range(n):
        expect = column[(k + np.arange(len(widths))) % n]
        if np.array_equal(widths, expect):
            return k
    return -1
