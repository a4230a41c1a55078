"""One board table (issue 24 item 4): symfish.link.boards.BOARDS is each board's facts, once.

The firmware's generated blocks (board.h, protocol.h, Makefile, the simavr
harness) equal what the table generates; the host's limits, avrdude's
options and the CLI help come from the same entries; avr-gcc's and simavr's
part descriptions agree with each entry; a new entry reaches every block.
"""

from __future__ import annotations

import dataclasses
import re
import shutil
import subprocess

import pytest

from symfish.export.firmware import MCUS
from symfish.link import boards as B
from symfish.link.flash import AVRDUDE_SETTINGS
from tests.helpers.firmware import FIRMWARE, require


def test_generated_blocks_are_fresh():
    stale = B.check_blocks(FIRMWARE)
    assert not stale, f"run `python -m symfish.link.boards` (stale: {', '.join(stale)})"


def test_writing_blocks_is_deterministic(tmp_path):
    copy = tmp_path / "firmware"
    shutil.copytree(FIRMWARE, copy, ignore=shutil.ignore_patterns("build*"))
    assert B.write_blocks(copy) == []  # fresh: nothing rewritten
    board_h = copy / "src" / "board.h"
    board_h.write_text(board_h.read_text().replace("BOARD_RAM_VALUES 200u", "BOARD_RAM_VALUES 999u"))
    assert B.write_blocks(copy) == ["src/board.h"]
    for name in B.BLOCK_FILES:
        assert (copy / name).read_text() == (FIRMWARE / name).read_text()


def test_host_tables_are_the_board_table():
    assert list(MCUS) == [b.key for b in B.BOARDS]
    for b in B.BOARDS:
        m = MCUS[b.key]
        assert (m.name, m.board, m.mcu_id, m.max_joints, m.ram_values, m.flash_bytes, m.bootloader_bytes) == (
            b.mcu,
            b.label,
            b.mcu_id,
            b.max_joints,
            b.ram_values,
            b.flash_bytes,
            b.bootloader_bytes,
        )
        assert AVRDUDE_SETTINGS[b.key] == b.avrdude_args
    assert len({b.mcu_id for b in B.BOARDS}) == len(B.BOARDS)


def test_cli_help_names_every_board():
    import argparse

    from symfish.cli import export, flash

    for verb in (export, flash):
        sub = argparse.ArgumentParser().add_subparsers()
        p = verb.add_parser(sub)
        action = next(a for a in p._actions if "--mcu" in a.option_strings)
        assert tuple(action.choices) == tuple(b.key for b in B.BOARDS)
        assert B.board_help() in action.help
    for b in B.BOARDS:
        assert f"{b.key} (" in B.board_help() and f"<= {b.max_joints} joints" in B.board_help()


@pytest.mark.parametrize("board", B.BOARDS, ids=lambda b: b.key)
def test_entry_matches_avr_gcc(board):
    """avr-gcc defines the entry's macro for its -mmcu, and the pins and vectors exist."""
    require(["avr-gcc"])
    probe = "\n".join(
        [
            "#include <avr/io.h>",
            *(f"int b{i} = P{board.servo_port}{bit};" for i, bit in enumerate(board.servo_bits)),
            f"int ddr = sizeof(DDR{board.servo_port});",
            *(f"#ifndef {v}\n#error {v}\n#endif" for v in board.uart),
        ]
    )
    proc = subprocess.run(
        ["avr-gcc", f"-mmcu={board.mcu}", "-dM", "-E", "-x", "c", "-"], input=probe, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    macros = dict(re.findall(r"^#define (\w+) (.*)$", proc.stdout, re.M))
    assert board.macro in macros
    assert int(macros["FLASHEND"].rstrip("uUlL"), 0) + 1 == board.flash_bytes


def test_harness_refuses_a_board_not_in_the_table(fw, tmp_path):
    proc = subprocess.run(
        [str(fw.harness), "-m", "atmega168", "-t", "0.01", "-o", str(tmp_path / "o"), str(fw.elf("atmega328p"))],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2 and "no servo pins" in proc.stderr


def test_a_new_entry_reaches_every_block(monkeypatch):
    """The walk of adding a board: one entry, and every generated block names it."""
    extra = dataclasses.replace(
        B.BOARDS[0],
        key="nano-every",
        mcu="atmega4809",
        label="Nano Every",
        macro="__AVR_ATmega4809__",
        mcu_id=3,
        servo_bits=(0, 1, 2),
        arduino_pins=("D6", "D3", "D5"),
    )
    monkeypatch.setattr(B, "BOARDS", (*B.BOARDS, extra))
    board_h, protocol_h = B.render_block("src/board.h"), B.render_block("src/protocol.h")
    makefile, harness = B.render_block("Makefile"), B.render_block("sim/harness.c")
    assert "#elif defined(__AVR_ATmega4809__)" in board_h and "atmega4809 (Nano Every)" in board_h
    assert "#define MCU_ID_ATMEGA4809 3u" in protocol_h
    assert "ALL_MCUS := atmega328p atmega2560 atmega4809" in makefile
    assert "MAX_JOINTS_atmega4809 := 3" in makefile
    assert "{\"atmega4809\", 'B', 3, {0, 1, 2}}," in harness
    assert "nano-every (ATmega4809, <= 3 joints)" in B.board_help()
