"""The C header compiles (gcc, avr-gcc) and a C program reads back the exact samples."""

from __future__ import annotations

import binascii
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from symfish.export import SetpointTable, build_table, write_table
from symfish.model import FishModel
from tests.helpers.export import WAVE

GCC = shutil.which("gcc")
AVR_GCC = shutil.which("avr-gcc")

PRINT_PROGRAM = r"""
#include <stdio.h>
#include "table.h"

/* CRC-16/XMODEM as avr-libc's _crc_xmodem_update, over little-endian bytes. */
static uint16_t crc_xmodem(uint16_t crc, uint8_t data) {
    crc ^= (uint16_t)data << 8;
    for (int i = 0; i < 8; i++)
        crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
    return crc;
}

int main(void) {
    uint16_t crc = 0;
    printf("%d %d %d\n", SYMFISH_TABLE_JOINTS, SYMFISH_TABLE_LENGTH, SYMFISH_TABLE_RATE_HZ);
    for (int j = 0; j < SYMFISH_TABLE_JOINTS; j++)
        printf("%u %u %u\n", symfish_min_us[j], symfish_max_us[j], symfish_neutral_us[j]);
    for (int i = 0; i < SYMFISH_TABLE_LENGTH; i++) {
        for (int j = 0; j < SYMFISH_TABLE_JOINTS; j++) {
            uint16_t v = symfish_table[i][j];
            crc = crc_xmodem(crc_xmodem(crc, (uint8_t)(v & 0xffu)), (uint8_t)(v >> 8));
            printf(j ? " %u" : "%u", v);
        }
        printf("\n");
    }
    printf("%u %u\n", crc, (unsigned)SYMFISH_TABLE_CRC16);
    return 0;
}
"""


@pytest.fixture()
def header(table: SetpointTable, tmp_path: Path) -> Path:
    return write_table(table, tmp_path / "table.h")


def _run(cmd: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    result = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return result


@pytest.mark.skipif(GCC is None, reason="gcc not on PATH")
def test_header_passes_gcc_syntax_check(header: Path) -> None:
    _run(
        [GCC, "-fsyntax-only", "-std=c99", "-pedantic", "-x", "c", str(header)],  # type: ignore[list-item]
        header.parent,
    )


@pytest.mark.skipif(AVR_GCC is None, reason="avr-gcc not on PATH")
@pytest.mark.parametrize("mcu", ["atmega328p", "atmega2560"])
def test_header_passes_avr_gcc_syntax_check(header: Path, mcu: str) -> None:
    _run(
        [AVR_GCC, f"-mmcu={mcu}", "-fsyntax-only", "-x", "c", str(header)],  # type: ignore[list-item]
        header.parent,
    )


@pytest.mark.skipif(GCC is None, reason="gcc not on PATH")
def test_compiled_program_prints_the_samples_and_crc(table: SetpointTable, header: Path) -> None:
    src = header.parent / "print_table.c"
    src.write_text(PRINT_PROGRAM)
    exe = header.parent / "print_table"
    _run(
        [GCC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(src)],  # type: ignore[list-item]
        header.parent,
    )
    lines = _run([str(exe)], header.parent).stdout.splitlines()
    assert lines[0].split() == ["2", "50", "50"]
    limits = [tuple(map(int, ln.split())) for ln in lines[1:3]]
    assert limits == list(zip(table.min_us, table.max_us, table.neutral_us, strict=True))
    samples = np.array([[int(v) for v in ln.split()] for ln in lines[3:53]])
    np.testing.assert_array_equal(samples, table.pulses_us)
    crc_c, crc_define = map(int, lines[53].split())
    le = np.asarray(table.pulses_us, dtype="<u2").tobytes()
    assert crc_c == crc_define == binascii.crc_hqx(le, 0) == table.crc16


def test_crc_define_is_crc_hqx_of_little_endian_samples(table: SetpointTable, header: Path) -> None:
    match = re.search(r"#define SYMFISH_TABLE_CRC16 0x([0-9a-f]{4})u\n", header.read_text())
    assert match is not None
    le = np.asarray(table.pulses_us, dtype="<u2").tobytes()
    assert int(match.group(1), 16) == binascii.crc_hqx(le, 0)


@pytest.mark.skipif(GCC is None, reason="gcc not on PATH")
def test_three_joint_header_compiles(tmp_path: Path) -> None:
    from symfish.model import load_model

    model: FishModel = load_model("fish_4link")
    angles = 0.2 * np.sin(np.linspace(0, 2 * np.pi, 20, endpoint=False))[:, None] * np.ones(3)
    path = write_table(build_table(model, angles, 50.0, metadata={"wave": WAVE}), tmp_path / "t.h")
    _run([GCC, "-fsyntax-only", "-x", "c", str(path)], tmp_path)  # type: ignore[list-item]
    assert "#define SYMFISH_TABLE_JOINTS 3\n" in path.read_text()


def test_table_too_big_for_avr_refused_unless_lifted(paper_fish: FishModel, tmp_path: Path) -> None:
    from symfish.infra.errors import ExportError

    big = build_table(paper_fish, np.zeros((8192, 2)), 50.0)  # 32768 bytes
    with pytest.raises(ExportError, match="no symfish board") as err:
        write_table(big, tmp_path / "big.h")
    assert "8191 samples" in str(err.value)
    assert not (tmp_path / "big.h").exists()
    write_table(big, tmp_path / "big.h", host_only=True)
    fits = build_table(paper_fish, np.zeros((8191, 2)), 50.0)
    path = write_table(fits, tmp_path / "fits.h")
    if AVR_GCC is not None:
        _run([AVR_GCC, "-mmcu=atmega2560", "-fsyntax-only", "-x", "c", str(path)], tmp_path)
