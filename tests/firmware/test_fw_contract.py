"""symfish.export.firmware states what the C firmware does: checked against its headers.

The C side is read by avr-gcc's own preprocessor (``-dM -E`` of ``board.h``
per MCU), so ``#if`` blocks, ``u`` suffixes and includes are resolved as the
firmware build resolves them; the Makefile's copy is read from its text.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from symfish.export import firmware as contract
from symfish.export.c_header import table_to_c_header
from symfish.infra.errors import ExportError
from tests.helpers.firmware import FIRMWARE, avr_size, make, require, sine_table, write_header


def _macros(mcu: str, include: Path) -> dict[str, str]:
    """Every macro ``board.h`` defines when compiled for ``mcu``."""
    proc = subprocess.run(
        [
            "avr-gcc",
            f"-mmcu={mcu}",
            "-DF_CPU=16000000UL",
            "-dM",
            "-E",
            f"-I{FIRMWARE / 'src'}",
            f"-I{include}",
            "-x",
            "c",
            str(FIRMWARE / "src" / "board.h"),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    return dict(re.findall(r"^#define (\w+) (.*)$", proc.stdout, re.M))


def _int(macros: dict[str, str], name: str) -> int:
    """Macro ``name`` as an integer (``200u``, ``0x7FFF``, or another macro's name)."""
    text = macros[name].strip("()")
    while text in macros:
        text = macros[text].strip("()")
    return int(text.rstrip("uUlL"), 0)


@pytest.fixture(scope="module")
def headers(tmp_path_factory: pytest.TempPathFactory) -> Path:
    require(["avr-gcc"])
    folder = tmp_path_factory.mktemp("contract")
    write_header(sine_table(10), folder / "symfish_table.h")
    return folder


@pytest.mark.parametrize("key", sorted(contract.MCUS))
def test_board_constants_equal_the_c_headers(headers: Path, key: str) -> None:
    mcu = contract.MCUS[key]
    c = _macros(mcu.name, headers)
    assert _int(c, "BOARD_MAX_JOINTS") == mcu.max_joints
    assert _int(c, "BOARD_RAM_VALUES") == mcu.ram_values
    assert _int(c, "BOARD_MCU_ID") == mcu.mcu_id
    assert _int(c, "FLASHEND") + 1 == mcu.flash_bytes  # avr-libc's part description
    assert _int(c, "SYMFISH_RATE_MIN") == contract.RATE_MIN_HZ
    assert _int(c, "SYMFISH_RATE_MAX") == contract.RATE_MAX_HZ
    assert _int(c, "SYMFISH_PULSE_MIN_US") == contract.PULSE_MIN_US
    assert _int(c, "SYMFISH_PULSE_MAX_US") == contract.PULSE_MAX_US
    assert _int(c, "__PTRDIFF_MAX__") == contract.AVR_MAX_OBJECT_BYTES  # avr-gcc's object limit
    # issue 23: a whole RAM buffer fits one EEPROM record (14-byte header, values, CRC)
    assert 14 + 2 * mcu.ram_values + 2 <= _int(c, "E2END") + 1


def test_makefile_states_the_same_contract() -> None:
    text = (FIRMWARE / "Makefile").read_text()
    var = dict(re.findall(r"^(\w+) := (.*)$", text, re.M))
    assert var["ALL_MCUS"].split() == [m.name for m in contract.MCUS.values()]
    for mcu in contract.MCUS.values():
        assert int(var[f"MAX_JOINTS_{mcu.name}"]) == mcu.max_joints
        assert var[f"BOARD_{mcu.name}"] == mcu.board
    assert (int(var["RATE_MIN"]), int(var["RATE_MAX"])) == (contract.RATE_MIN_HZ, contract.RATE_MAX_HZ)


def test_firmware_code_fits_its_flash_reserve(fw) -> None:
    """The flash budget for compiled tables assumes the code stays within the reserve."""
    for mcu in contract.MCUS.values():
        flash, _ = avr_size(fw.elf(mcu.name, notable=True))
        assert flash <= contract.CODE_RESERVE_BYTES, (mcu.name, flash)


def test_largest_uno_table_links_and_one_more_sample_is_refused(fw, tmp_path: Path) -> None:
    uno = contract.MCUS["uno"]
    n = uno.max_samples(2, compiled=True)
    header = tmp_path / "big.h"
    header.write_text(table_to_c_header(sine_table(n), mcu="uno"))
    proc = make(tmp_path / "b", header, "MCUS=atmega328p", "firmware")
    assert proc.returncode == 0, proc.stderr
    flash, _ = avr_size(tmp_path / "b" / "atmega328p" / "symfish.elf")
    assert flash <= uno.flash_bytes - uno.bootloader_bytes  # leaves the bootloader its room
    with pytest.raises(ExportError, match="it would fit the Mega") as err:
        table_to_c_header(sine_table(n + 1), mcu="uno")
    assert f"at most {n} samples" in str(err.value)
