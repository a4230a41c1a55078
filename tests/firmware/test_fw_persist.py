"""Persisted tables (issue 23): EEPROM across resets, power cycles and a power cut mid-write.

The harness keeps the EEPROM in a file (``-e``): every run is a power-on with
that EEPROM, and ending a run (SIGTERM) is a power cut that saves it as it is
at that moment. It also holds EEPE for 3.4 ms per byte, as the chip does.
"""

from __future__ import annotations

import time

import numpy as np

from symfish.cli import main
from symfish.export.formats import write_table
from symfish.link.board import Board
from symfish.link.simulator import SimulatedBoard, run_sim
from symfish.link.upload import upload
from tests.helpers.firmware import (
    CYCLES_PER_US,
    max_step,
    ramp_frames,
    recording_avrdude,
    sine_table,
    status_after_reset,
    steady_widths,
    wait_frames,
)

UNO = "atmega328p"
MEGA = "atmega2560"
F = 16_000_000
RECORD_HEADER = 14  # marker, format, joints, rate, length, CRC, 3 slew limits


def test_a_persisted_table_survives_a_reset_and_plays_after_a_power_cycle(fw, tmp_path, capsys):
    table = sine_table(100, amp=200.0, phase=1.0)
    eeprom = tmp_path / "uno.eeprom"
    path = write_table(table, tmp_path / "gait.csv")
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO, eeprom=eeprom) as sim:
        assert main(["upload", str(path), "--port", sim.port, "--persist"]) == 0
        out = capsys.readouterr().out
        with Board(sim.port) as board:
            persisted = board.status()
            sim.reset()  # the reset pin: not a power-on, the board stays stopped
            time.sleep(0.05)
            after_reset = status_after_reset(board)
            held = wait_frames(board, 5)
    assert f"persisted: {16 + 400} bytes of EEPROM" in out, out
    assert (persisted.source, persisted.stored, persisted.stored_crc16) == ("persisted", "valid", table.crc16)
    assert persisted.store_written == persisted.store_total == 416
    # after the reset the persisted table (not the compiled one) is ready, not playing
    assert (after_reset.source, after_reset.crc16, after_reset.length) == ("persisted", table.crc16, 100)
    assert after_reset.reset_cause == ("external",) and after_reset.stored == "valid"
    assert (held.mode, held.pulse_us) == ("neutral", (1500, 1500))
    image = eeprom.read_bytes()
    assert len(image) == 1024 and image[0] == 0xA5 and image[416:] == b"\xff" * (1024 - 416)
    values = np.frombuffer(image[RECORD_HEADER : RECORD_HEADER + 400], dtype="<u2")
    assert np.array_equal(values.reshape(100, 2), table.pulses_us)

    # a power cycle: the board powers on with that EEPROM and ramps into the persisted table
    rec = run_sim(fw.harness, fw.elf(UNO), UNO, 3.0, eeprom=eeprom)
    k = ramp_frames(rec, table)
    assert 1 <= k <= 5, k
    for j in range(2):
        widths = steady_widths(rec, j)
        assert len(widths) >= 145
        assert max_step(np.append(1500, widths[: k + 1])) <= 60  # the limit sent with it
        expect = table.pulses_us[np.arange(len(widths) - k) % 100, j]
        assert np.array_equal(rec.pulses[j][k:, 1], expect * CYCLES_PER_US)  # exact to the cycle
    assert eeprom.read_bytes() == image  # reading it changed nothing


def test_power_lost_mid_write_leaves_the_compiled_table(fw, tmp_path):
    eeprom = tmp_path / "mega.eeprom"
    first = sine_table(100, amp=150.0)
    second = sine_table(500, amp=300.0, phase=0.5)
    with SimulatedBoard(fw.harness, fw.elf(MEGA), MEGA, eeprom=eeprom) as sim, Board(sim.port) as board:
        upload(board, first, progress=False, persist=True)  # a valid record to lose
        valid = board.status()
        upload(board, second, progress=False)
        total = board.persist()
        while (st := board.status()).store_written < total // 2:
            assert st.stored == "writing"
            time.sleep(0.05)
        cut = board.status()
    # the power is cut here, halfway through the 2 016-byte record
    assert (valid.stored, valid.stored_crc16) == ("valid", first.crc16)
    assert total == 16 + 2000 and cut.stored == "writing" and cut.store_written < total
    image = eeprom.read_bytes()
    assert image[0] == 0x00  # marked "being written" before anything else was
    rec = run_sim(fw.harness, fw.elf(MEGA), MEGA, 2.0, eeprom=eeprom)
    k = ramp_frames(rec, fw.table)  # the compiled table, neither of the uploaded ones
    assert k >= 1
    with SimulatedBoard(fw.harness, fw.elf(MEGA), MEGA, eeprom=eeprom) as sim, Board(sim.port) as board:
        boot = board.status()
    assert (boot.source, boot.crc16, boot.mode) == ("flash", fw.table.crc16, "playing")
    assert boot.stored == "incomplete (a write never finished)"


def test_a_corrupted_record_is_ignored_with_the_reason(fw, tmp_path):
    eeprom = tmp_path / "uno.eeprom"
    table = sine_table(60, amp=100.0)
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO, eeprom=eeprom) as sim, Board(sim.port) as board:
        upload(board, table, progress=False, persist=True)
    image = bytearray(eeprom.read_bytes())
    image[RECORD_HEADER + 7] ^= 0x01  # one bit of one sample
    eeprom.write_bytes(bytes(image))
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO, eeprom=eeprom) as sim, Board(sim.port) as board:
        boot = board.status()
        idle = wait_frames(board, 3)
    assert boot.stored == "invalid (CRC mismatch)"
    assert (idle.source, idle.crc16, idle.mode) == ("flash", fw.table.crc16, "playing")


def test_flash_forgets_a_persisted_table_so_the_flashed_one_plays(fw, tmp_path):
    """avrdude leaves the EEPROM alone: the record would replace the newly flashed table."""
    from symfish.link.flash import flash_board

    eeprom = tmp_path / "uno.eeprom"
    header = fw.dir / "symfish_table.h"  # the table fw's ELF was built with
    avrdude, _ = recording_avrdude(tmp_path)
    lines = []
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO, eeprom=eeprom) as sim:
        with Board(sim.port) as board:
            upload(board, sine_table(60, amp=100.0), progress=False, persist=True)
            assert board.forget() is True  # it was playing: the board restarts
            restarted = status_after_reset(board)
            assert board.forget() is False  # nothing left to forget: no restart
            upload(board, sine_table(60, amp=100.0), progress=False, persist=True)
        report = flash_board(header, "uno", sim.port, avrdude=str(avrdude), build_dir=fw.dir, log=lines.append)
        with Board(sim.port) as board:
            after = board.status()
    assert (restarted.source, restarted.stored, restarted.mode) == ("flash", "none", "neutral")
    assert restarted.reset_cause == ("watchdog",)
    assert any("holds a persisted table" in line for line in lines)
    assert report.table_crc16 == fw.table.crc16
    assert (after.source, after.crc16, after.stored) == ("flash", fw.table.crc16, "none")
    assert eeprom.read_bytes()[0] == 0xFF  # the marker: blank, the record is void
