"""The firmware builds for Uno and Mega, fits, and refuses tables it cannot play."""

from __future__ import annotations

import subprocess

import pytest

from tests.helpers.firmware import FIRMWARE, avr_size, make, sine_table, write_header

UNO_FLASH, UNO_RAM = 32768, 2048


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


def test_three_joint_table_builds_for_the_mega_only_and_says_so(fw, tmp_path):
    """Issue 11: a 3-joint table built only with MCUS=atmega2560, which nothing said."""
    header = write_header(sine_table(20, joints=3), tmp_path / "t3.h")
    proc = make(tmp_path / "b", header, "firmware")
    assert proc.returncode == 0, proc.stderr
    assert "3 joints: building for atmega2560 (Mega) only" in proc.stdout
    assert (tmp_path / "b" / "atmega2560" / "symfish.hex").is_file()
    assert not (tmp_path / "b" / "atmega328p").exists()


@pytest.mark.parametrize("how", ["MCUS=atmega328p", "uno-elf"])
def test_three_joints_for_the_uno_fail_first_with_the_reason(fw, tmp_path, how):
    """The first error is the real one: no cascade of undefined-OCR1C errors."""
    header = write_header(sine_table(20, joints=3), tmp_path / "t3.h")
    target = how if how.startswith("MCUS") else str(tmp_path / "b" / "atmega328p" / "symfish.elf")
    proc = make(tmp_path / "b", header, target)
    assert proc.returncode != 0
    first = proc.stderr.strip().splitlines()[0]
    assert "has 3 joints; atmega328p (Uno) drives at most 2" in first, proc.stderr
    assert 'MCUS="atmega2560"' in first and "OCR1C" not in proc.stderr


def test_compiling_a_three_joint_table_for_the_uno_by_hand_reports_only_the_reason(fw, tmp_path):
    """Without the Makefile (avr-gcc directly) the one error is the joint count, not OCR1C."""
    write_header(sine_table(20, joints=3), tmp_path / "symfish_table.h")
    src = FIRMWARE / "src"
    files = [str(src / f) for f in ("main.c", "player.c", "link.c", "uart.c", "frame.c", "table.c")]
    proc = subprocess.run(
        [
            "avr-gcc",
            "-mmcu=atmega328p",
            "-std=gnu99",
            "-Os",
            "-DF_CPU=16000000UL",
            f"-I{src}",
            f"-I{tmp_path}",
            "-c",
            *files,
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    errors = [line for line in proc.stderr.splitlines() if ": error:" in line]
    assert proc.returncode != 0 and len(errors) == 1, proc.stderr
    assert "table.c" in errors[0] and "more joints than Timer1" in errors[0]


@pytest.mark.parametrize("rate", [25.0, 200.0])
def test_unsupported_rate_is_refused_before_compiling(fw, tmp_path, rate):
    header = write_header(sine_table(20, rate=rate), tmp_path / "symfish_table.h", host_only=True)
    proc = make(tmp_path / "b", header, str(tmp_path / "b" / "atmega328p" / "symfish.elf"))
    assert proc.returncode != 0
    first = proc.stderr.strip().splitlines()[0]
    assert f"rate {rate:.0f} Hz, the firmware plays 40-100 Hz" in first, proc.stderr
    assert not (tmp_path / "b" / "atmega328p").exists()
    direct = subprocess.run(
        [
            "avr-gcc",
            "-mmcu=atmega328p",
            "-DF_CPU=16000000UL",
            f"-I{FIRMWARE / 'src'}",
            f"-I{tmp_path}",
            "-fsyntax-only",
            str(FIRMWARE / "src" / "table.c"),
        ],
        capture_output=True,
        text=True,
    )
    assert "table rate must be an integer in [40, 100] Hz" in direct.stderr  # the C guard stays
