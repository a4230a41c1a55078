"""`symfish flash`: build with a table, avrdude with the bootloader settings, then HELLO.

Debian bookworm's avrdude 7.1 has no dry-run programmer (it came in 7.2).
So the real avrdude runs the exact command line against stand-ins for the
two bootloaders behind a pty (``stk500.py``: Optiboot's STK500 v1 for the Uno,
stk500boot's STK500 v2 for the Mega), and what they received must be the
hex, byte for byte; the hex is the ELF that simavr runs, and that ELF in
simavr behind a pty stands in for the freshly flashed board for the HELLO
step (with a recording stand-in for avrdude, which logs its argv).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from symfish.cli import main
from symfish.export.firmware import MCUS
from symfish.infra.errors import LinkError
from symfish.link.board import Board
from symfish.link.flash import avrdude_command, build_firmware, flash_board, flash_hex
from symfish.link.simulator import SimulatedBoard
from tests.helpers.firmware import (
    match_cyclic,
    recording_avrdude,
    require,
    sine_table,
    steady_widths,
    wait_frames,
    write_header,
)
from tests.helpers.stk500 import Optiboot, Stk500v2Boot

UNO = "atmega328p"


def hex_image(path: Path) -> bytearray:
    """The bytes of an Intel hex file from address 0 (record types 00 and 01 only)."""
    image = bytearray()
    for line in path.read_text().split():
        n, addr, kind = int(line[1:3], 16), int(line[3:7], 16), int(line[7:9], 16)
        assert kind in (0, 1), f"unexpected record type {kind}"
        if kind == 0:
            image.extend(b"\xff" * max(0, addr + n - len(image)))
            image[addr : addr + n] = bytes.fromhex(line[9 : 9 + 2 * n])
    return image


def test_avrdude_command_lines_use_the_arduino_bootloaders():
    assert avrdude_command("uno", "/dev/ttyACM0", "/b/symfish.hex") == [
        "avrdude",
        "-c",
        "arduino",
        "-p",
        "m328p",
        "-b",
        "115200",
        "-P",
        "/dev/ttyACM0",
        "-U",
        "flash:w:/b/symfish.hex:i",
    ]
    assert avrdude_command("mega", "/dev/ttyACM1", "/b/symfish.hex") == [
        "avrdude",
        "-c",
        "wiring",
        "-p",
        "m2560",
        "-b",
        "115200",
        "-D",
        "-P",
        "/dev/ttyACM1",
        "-U",
        "flash:w:/b/symfish.hex:i",
    ]
    require(["avrdude"])
    programmers = subprocess.run(["avrdude", "-c", "?"], capture_output=True, text=True).stderr
    parts = subprocess.run(["avrdude", "-p", "?"], capture_output=True, text=True).stderr
    for programmer, part in (("arduino", "m328p"), ("wiring", "m2560")):
        assert f"\n  {programmer} " in programmers and f"\n  {part} " in parts


@pytest.mark.parametrize("key", ["uno", "mega"])
def test_real_avrdude_writes_the_hex_through_the_bootloader(fw, key):
    """avrdude 7.1 with the exact options programs and verifies the image, nothing else."""
    require(["avrdude"])
    mcu = MCUS[key]
    image = fw.dir / mcu.name / "symfish.hex"
    boot_cls = Optiboot if key == "uno" else Stk500v2Boot
    with boot_cls() as boot:
        cmd = flash_hex(image, key, boot.port)
    data = hex_image(image)
    assert cmd == avrdude_command(key, boot.port, image, avrdude=cmd[0])
    assert boot.flash[: len(data)] == data and len(data) > 4000
    assert set(boot.flash[len(data) :]) == {0xFF}  # nothing written beyond the image
    if key == "mega":
        assert 0x12 not in boot.commands  # -D: no chip erase, which stk500boot mishandles
        assert 0x14 in boot.commands  # avrdude read the flash back and verified it


def test_flash_builds_flashes_and_the_board_answers_hello(fw, tmp_path, capsys):
    require(["avr-objcopy"])
    table = sine_table(60, amp=200.0, phase=1.0)
    header = write_header(table, tmp_path / "gait.h")
    build = tmp_path / "build"
    image = build_firmware(header, "uno", build)  # what flash_board flashes (make is a no-op then)
    elf = image.with_suffix(".elf")
    again = tmp_path / "again.hex"
    subprocess.run(["avr-objcopy", "-O", "ihex", "-R", ".eeprom", str(elf), str(again)], check=True)
    assert image.read_bytes() == again.read_bytes()
    top = len(hex_image(image))
    assert 4000 < top <= MCUS["uno"].flash_bytes - MCUS["uno"].bootloader_bytes
    avrdude, log = recording_avrdude(tmp_path)
    with SimulatedBoard(fw.harness, elf, UNO) as sim:
        with Board(sim.port) as board:
            board.stop()  # as after a reset: stopped at neutral
        args = [
            "flash",
            str(header),
            "--mcu",
            "uno",
            "--port",
            sim.port,
            "--avrdude",
            str(avrdude),
            "--build",
            str(build),
        ]
        rc_stopped = main(args)
        stopped = capsys.readouterr().out
        rc = main([*args, "--start"])
        port = sim.port
        with Board(sim.port) as board:
            status = wait_frames(board, 30)  # START ramps in within the slew limit first
    out = capsys.readouterr().out
    stopped = " ".join(stopped.split())
    assert rc_stopped == 0 and f"0x{table.crc16:04x}, neutral the board is stopped" in stopped
    assert rc == 0, out
    assert "CRC 0x" in out and "playing" in out and "stopped" not in out
    assert log.read_text().splitlines() == avrdude_command("uno", port, image)[1:]
    assert f"table CRC 0x{table.crc16:04x}" in out and "atmega328p, 2 joints" in out
    assert (status.mode, status.source, status.crc16) == ("playing", "flash", table.crc16)
    widths = steady_widths(sim.record, 1, skip=5)  # after --start it played the flashed table
    assert len(widths) >= 15 and match_cyclic(widths[-15:], table.pulses_us[:, 1]) >= 0


def test_a_board_running_other_firmware_is_reported(fw, tmp_path):
    header = write_header(sine_table(30, amp=100.0), tmp_path / "other.h")
    avrdude, _ = recording_avrdude(tmp_path)
    with (
        SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim,
        pytest.raises(LinkError, match="does not run the firmware just flashed"),
    ):
        flash_board(header, "uno", sim.port, avrdude=str(avrdude), build_dir=tmp_path / "b", connect_timeout_s=3.0)


def test_missing_avrdude_or_port_is_a_link_error_before_any_build(tmp_path):
    header = write_header(sine_table(20), tmp_path / "t.h")
    build = tmp_path / "never"
    with pytest.raises(LinkError, match="avrdude not found .*apt-get install avrdude"):
        flash_board(header, "uno", "/dev/null", avrdude=str(tmp_path / "no-avrdude"), build_dir=build)
    avrdude, _ = recording_avrdude(tmp_path)
    with pytest.raises(LinkError, match="serial port /dev/ttyNOPE0 does not exist"):
        flash_board(header, "uno", "/dev/ttyNOPE0", avrdude=str(avrdude), build_dir=build)
    assert not build.exists()


def test_failing_avrdude_is_a_link_error_with_its_reason(fw, tmp_path):
    header = write_header(sine_table(20), tmp_path / "t.h")
    avrdude, _ = recording_avrdude(tmp_path, rc=1, stderr="avrdude: stk500_recv(): programmer is not responding")
    with pytest.raises(LinkError, match="exit 1.*programmer is not responding"):
        flash_board(header, "mega", "/dev/null", avrdude=str(avrdude), build_dir=tmp_path / "b")


def test_a_table_the_board_cannot_play_is_refused_before_building(tmp_path, capsys):
    header = write_header(sine_table(20, joints=3), tmp_path / "t3.h")
    avrdude = shutil.which("true") or "true"
    assert (
        main(
            [
                "flash",
                str(header),
                "--mcu",
                "uno",
                "--port",
                "/dev/null",
                "--avrdude",
                avrdude,
                "--build",
                str(tmp_path / "b"),
            ]
        )
        == 2
    )
    err = " ".join(capsys.readouterr().err.split())
    assert "it would fit the Mega (atmega2560)); nothing flashed" in err
    assert not (tmp_path / "b").exists()
