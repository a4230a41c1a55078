"""Build the firmware with a table, flash it onto an Arduino with avrdude, check it answers.

:func:`flash_board` is the whole job (``symfish flash`` only parses and prints):

1. read the exported C header (:func:`~symfish.export.c_header.read_c_header`:
   its CRC is checked) and refuse it unless the board plays it
   (:func:`~symfish.export.firmware.check_playable`);
2. check that ``avrdude`` and the serial port exist (:class:`LinkError`
   otherwise, before anything is built);
3. build ``codegen/firmware`` for that MCU with that table (``make``);
4. flash ``symfish.hex`` through the Arduino bootloader
   (:func:`avrdude_command`: Uno ``-c arduino -p m328p -b 115200``, Mega
   ``-c wiring -p m2560 -b 115200 -D``);
5. open the port, HELLO the board (it reboots after flashing) and check it
   runs this build: MCU, joint count, limits, a valid compiled table whose
   CRC (STATUS) is the header's; with ``start=True``, START it (a board
   that was not powered on fresh comes up stopped at neutral).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from symfish.compile.cache import cache_dir
from symfish.export.c_header import read_c_header
from symfish.export.firmware import Mcu, check_playable, get_mcu
from symfish.export.table import SetpointTable
from symfish.infra.errors import CompileError, LinkError, SymfishError
from symfish.link.board import BAUDRATE, Board
from symfish.link.boards import BOARDS
from symfish.link.messages import BoardInfo
from symfish.resources import firmware_path

__all__ = [
    "AVRDUDE_SETTINGS",
    "FlashReport",
    "firmware_dir",
    "build_firmware",
    "avrdude_command",
    "flash_hex",
    "flash_board",
]

AVRDUDE_SETTINGS: dict[str, tuple[str, ...]] = {b.key: b.avrdude_args for b in BOARDS}
"""avrdude options for each board's stock bootloader (Optiboot; stk500v2 with no chip erase),
from :data:`symfish.link.boards.BOARDS`."""


@dataclass(frozen=True)
class FlashReport:
    """What :func:`flash_board` did: the image, the avrdude command, the board's HELLO.

    ``mode`` is the board's mode at the end ("playing", or "neutral" when it
    came up stopped and was not started); ``build_s``/``flash_s`` wall times (s).
    """

    mcu: Mcu
    hex_path: Path
    command: tuple[str, ...]
    info: BoardInfo
    mode: str
    table_crc16: int
    build_s: float
    flash_s: float


def firmware_dir() -> Path:
    """The bundled firmware sources (``codegen/firmware``); LinkError if this install lacks them."""
    try:
        folder = firmware_path()
    except SymfishError as exc:
        raise LinkError(f"{exc}: pass firmware=/path/to/codegen/firmware") from None
    if not (folder / "Makefile").is_file():
        raise LinkError(
            f"firmware sources incomplete at {folder} (no Makefile): pass firmware=/path/to/codegen/firmware"
        )
    return folder


def build_firmware(
    header: str | os.PathLike[str],
    mcu: str | Mcu,
    build_dir: str | os.PathLike[str],
    *,
    firmware: str | os.PathLike[str] | None = None,
) -> Path:
    """``make`` the firmware for ``mcu`` with the table ``header`` into ``build_dir``.

    Returns ``build_dir/<mcu>/symfish.hex`` (its ELF is ``symfish.elf`` beside it).
    """
    board = get_mcu(mcu)
    source = Path(firmware) if firmware is not None else firmware_dir()
    if shutil.which("make") is None or shutil.which("avr-gcc") is None:
        raise CompileError(
            "building the firmware needs make and avr-gcc (apt-get install make gcc-avr avr-libc binutils-avr)"
        )
    build = Path(build_dir).resolve()
    proc = subprocess.run(
        [
            "make",
            "-s",
            "-C",
            str(source),
            f"BUILD={build}",
            f"TABLE={Path(header).resolve()}",
            f"MCUS={board.name}",
            "firmware",
        ],
        capture_output=True,
        text=True,
    )
    hex_path = build / board.name / "symfish.hex"
    if proc.returncode != 0 or not hex_path.is_file():
        tail = "\n".join(proc.stderr.strip().splitlines()[:12])
        raise CompileError(f"firmware build for {board.label} failed:\n{tail}")
    return hex_path


def avrdude_command(
    mcu: str | Mcu, port: str, hex_path: str | os.PathLike[str], *, avrdude: str = "avrdude"
) -> list[str]:
    """The avrdude command line that flashes ``hex_path`` through the board's bootloader."""
    board = get_mcu(mcu)
    return [avrdude, *AVRDUDE_SETTINGS[board.key], "-P", port, "-U", f"flash:w:{hex_path}:i"]


def _check_tools(avrdude: str, port: str) -> str:
    exe = shutil.which(avrdude)
    if exe is None:
        raise LinkError(
            f"avrdude not found ({avrdude!r} is not on PATH): install it with `apt-get install avrdude` (or `make apt`)"
        )
    if "://" not in port and not Path(port).exists():
        raise LinkError(
            f"serial port {port} does not exist: is the board plugged in? "
            "(an Arduino is usually /dev/ttyACM0 or /dev/ttyUSB0)"
        )
    return exe


def flash_hex(hex_path: str | os.PathLike[str], mcu: str | Mcu, port: str, *, avrdude: str = "avrdude") -> list[str]:
    """Flash ``hex_path`` through the bootloader of the board on ``port``; return the command.

    :class:`LinkError` when avrdude or the port is missing, or avrdude fails
    (its last lines of output in the message).
    """
    cmd = avrdude_command(mcu, port, hex_path, avrdude=_check_tools(avrdude, port))
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    except subprocess.TimeoutExpired:
        raise LinkError(f"avrdude did not finish flashing {port} within 180 s") from None
    if proc.returncode != 0:
        tail = "\n".join(proc.stderr.strip().splitlines()[-6:])
        raise LinkError(f"avrdude failed (exit {proc.returncode}) flashing {port}: {tail}")
    return cmd


def _check_board(board: Board, mcu: Mcu, table: SetpointTable) -> BoardInfo:
    """HELLO and STATUS must show this build: MCU, joints, limits, the table's CRC."""
    info = board.hello()
    found = (info.mcu, info.joints, info.min_us, info.max_us, info.neutral_us)
    wanted = (mcu.name, table.joints, tuple(table.min_us), tuple(table.max_us), tuple(table.neutral_us))
    status = board.status()
    if found != wanted or not info.flash_table_valid or status.source != "flash" or status.crc16 != table.crc16:
        raise LinkError(
            f"the board on {board.port} answers but does not run the firmware just flashed: "
            f"HELLO {found}, flash table valid {info.flash_table_valid}, STATUS table "
            f"{status.source} 0x{status.crc16:04x}; expected {wanted}, flash 0x{table.crc16:04x}"
        )
    return info


def flash_board(
    header: str | os.PathLike[str],
    mcu: str | Mcu,
    port: str,
    *,
    avrdude: str = "avrdude",
    build_dir: str | os.PathLike[str] | None = None,
    firmware: str | os.PathLike[str] | None = None,
    connect_timeout_s: float = 8.0,
    start: bool = False,
    log: Callable[[str], None] | None = None,
) -> FlashReport:
    """Build the firmware with ``header``, flash it onto the board on ``port``, HELLO it.

    ``log`` receives one line per step. Raises :class:`ExportError` for a table
    the board cannot play, :class:`CompileError` when the build fails and
    :class:`LinkError` for a missing avrdude or port, a failed flash, or a
    board that does not answer as the new firmware.
    """
    say = log or (lambda line: None)
    board = get_mcu(mcu)
    table = read_c_header(header)
    check_playable(table, board, compiled=True, consequence="nothing flashed")
    _check_tools(avrdude, port)  # before the build: a missing tool or port fails fast
    t0 = time.monotonic()
    say(f"building the firmware for {board.label} with {header}")
    build = Path(build_dir) if build_dir is not None else cache_dir() / "firmware"
    hex_path = build_firmware(header, board, build, firmware=firmware)
    t1 = time.monotonic()
    say("flashing: " + " ".join(avrdude_command(board, port, hex_path, avrdude=avrdude)))
    cmd = flash_hex(hex_path, board, port, avrdude=avrdude)
    t2 = time.monotonic()
    say(f"waiting for the board on {port} to answer HELLO at {BAUDRATE} baud")
    with Board(port, connect_timeout_s=connect_timeout_s) as link:
        link.hello()
        held = link.status()
        if held.source == "persisted":  # an `upload --persist` table replaces the compiled one
            say(
                f"the board holds a persisted table (CRC 0x{held.crc16:04x}) that would play "
                "instead of the flashed one: forgetting it (the board restarts)"
            )
            link.forget()
        info = _check_board(link, board, table)
        if start:
            link.start()
        mode = link.status().mode
    return FlashReport(board, hex_path, tuple(cmd), info, mode, table.crc16, t1 - t0, t2 - t1)
