"""The firmware builds for Uno and Mega, fits, and refuses tables it cannot play."""

from __future__ import annotations

import re
import subprocess

import pytest
from fw_helpers import make, sine_table, write_header

UNO_FLASH, UNO_RAM = 32768, 2048


def avr_size(elf) -> tuple[int, int]:
    """(flash bytes, static RAM bytes) of an ELF, from avr-size -A."""
    out = subprocess.run(["avr-size", "-A", str(elf)], capture_output=True, text=True,
                         check=True).stdout
    sec = {m[0]: int(m[1]) for m in re.findall(r"^(\.\w+)\s+(\d+)", out, re.M)}
    return (sec.get(".text", 0) + sec.get(".data", 0),
            sec.get(".data", 0) + sec.get(".bss", 0) + sec.get(".noinit", 0))


def test_uno_fits_with_a_quarter_to_spare(fw):
    flash, ram = avr_size(fw.elf("atmega328p"))
    assert flash <= 0.75 * UNO_FLASH, flash
    assert ram <= 0.75 * UNO_RAM, ram


def test_mega_fits(fw):
    flash, ram = avr_size(fw.elf("atmega2560"))
    assert flash <= 256 * 1024 and ram <= 0.85 * 8192, (flash, ram)


def test_hex_files_are_written(fw):
    for mcu in ("atmega328p", "atmega2560"):
        text = (fw.dir / mcu / "symfish.hex").read_text()
        assert text.startswith(":") and text.rstrip().endswith(":00000001FF")


def test_three_joints_build_on_mega_but_not_on_uno(fw, tmp_path):
    header = write_header(sine_table(20, joints=3), tmp_path / "t3.h")
    mega = make(tmp_path / "b", header, str(tmp_path / "b" / "atmega2560" / "symfish.elf"))
    assert mega.returncode == 0, mega.stderr
    uno = make(tmp_path / "b", header, str(tmp_path / "b" / "atmega328p" / "symfish.elf"))
    assert uno.returncode != 0
    assert "more joints than Timer1 output-compare channels" in uno.stderr


@pytest.mark.parametrize("rate", [25.0, 200.0])
def test_unsupported_rate_is_a_compile_error(fw, tmp_path, rate):
    header = write_header(sine_table(20, rate=rate), tmp_path / "t.h")
    proc = make(tmp_path / "b", header, str(tmp_path / "b" / "atmega328p" / "symfish.elf"))
    assert proc.returncode != 0
    assert "table rate must be an integer in [40, 100] Hz" in proc.stderr
