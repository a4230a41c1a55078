"""The host link drives the simulated board through a pty with serial.Serial.

simavr runs in real time here (the harness holds simulated time to the wall
clock), so each test costs a few wall seconds.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from symfish.infra.errors import LinkError
from symfish.link.board import Board, RejectedError
from symfish.link.protocol import (
    Frame,
    MsgType,
    Reason,
    begin_payload,
    chunk_payload,
    encode_frame,
    set_payload,
)
from symfish.link.simulator import SimulatedBoard
from symfish.link.upload import plan_upload, upload
from tests.helpers.firmware import (
    board_steps,
    max_step,
    ramp_frames,
    sine_table,
    steady_widths,
    switch_point,
    wait_frames,
    wire_frames,
)

UNO = "atmega328p"
F = 16_000_000


def test_upload_swaps_the_table_at_the_next_frame(fw):
    new = sine_table(100, amp=200.0, phase=1.0)
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        info = board.hello()
        assert (info.mcu, info.joints, info.flash_table_valid) == (UNO, 2, True)
        assert info.min_us == (900, 900) and info.max_us == (2100, 2100)
        before = board.status()
        assert (before.mode, before.source, before.crc16) == ("playing", "flash", fw.table.crc16)
        wait_frames(board, 10)
        # no slew limit to speak of: this test is about when the swap happens
        upload(board, new, progress=False, max_step_us=(1200, 1200))
        after = board.status()
        wait_frames(board, 10)
    assert (after.source, after.length, after.crc16, after.mode) == ("ram", 100, new.crc16, "playing")
    rec = sim.record
    commit = [r for r in wire_frames(rec.rx) if r[0].type == MsgType.COMMIT]
    assert len(commit) == 1
    t_commit = commit[0][2]
    ack = next(
        r for r in wire_frames(rec.tx) if r[0].type == MsgType.ACK and r[0].payload[:1] == bytes([MsgType.COMMIT])
    )
    k = ramp_frames(rec, fw.table, upto=15)  # the power-on ramp
    assert k >= 1
    for j in range(2):
        widths = steady_widths(rec, j, skip=k)
        s = switch_point(widths, fw.table.pulses_us[:, j], new.pulses_us[:, j])
        assert s > 0, f"joint {j}: pulses are not old table, then new table"
        if j == 0:  # the swap happens at the first frame boundary after the commit is handled
            rises = rec.pulses[0][k:, 0]
            # t_commit is when the last byte arrived. Handling it checks the CRC of the
            # whole table (200 words through _crc_xmodem_update, with the pulse ISRs
            # firing: measured up to 1.35 ms), so a commit landing that close before a
            # boundary swaps at the next one. Allow 3 ms of handling, never a whole frame
            # (20 ms) more; the ACK is sent once the swap is done, so it follows it.
            latency = 3 * F // 1000
            assert rises[s - 1] < t_commit + latency and t_commit <= rises[s] <= t_commit + F // 50 + latency
            assert rises[s] <= ack[1] <= rises[s] + latency


def test_bad_uploads_are_rejected_and_the_old_table_keeps_playing(fw):
    table = sine_table(60, amp=100.0)
    plan = plan_upload(table)
    chunks = [p for k, p in plan if k == MsgType.CHUNK]
    rejections = []
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        board.hello()

        def expect(reason, kind, payload=b""):
            with pytest.raises(RejectedError) as err:
                board.request(kind, payload)
            assert err.value.reason == reason and sim.port in str(err.value)
            rejections.append(reason)

        # corrupted: whole-table CRC does not match the data
        board.request(MsgType.BEGIN, begin_payload(2, 50, 60, table.crc16 ^ 1, (1200, 1200)))
        for c in chunks:
            board.request(MsgType.CHUNK, c)
        expect(Reason.BAD_TABLE_CRC, MsgType.COMMIT)
        # truncated: commit before the last chunk; then an upload abandoned halfway
        board.request(MsgType.BEGIN, begin_payload(2, 50, 60, table.crc16, (1200, 1200)))
        for c in chunks[:-1]:
            board.request(MsgType.CHUNK, c)
        expect(Reason.INCOMPLETE, MsgType.COMMIT)
        board.request(MsgType.BEGIN, begin_payload(2, 50, 60, table.crc16, (1200, 1200)))
        board.request(MsgType.CHUNK, chunks[0])
        # out of limits: one pulse above max voids the whole upload
        board.request(MsgType.BEGIN, begin_payload(2, 50, 2, 0, (1200, 1200)))
        expect(Reason.OUT_OF_LIMITS, MsgType.CHUNK, chunk_payload(0, [1500, 2101, 1500, 1500]))
        expect(Reason.NO_UPLOAD, MsgType.COMMIT)
        # a chunk out of order, a wrong joint count, rate, size
        board.request(MsgType.BEGIN, begin_payload(2, 50, 60, table.crc16, (1200, 1200)))
        expect(Reason.BAD_OFFSET, MsgType.CHUNK, chunks[1])
        expect(Reason.BAD_JOINTS, MsgType.BEGIN, begin_payload(3, 50, 60, 0, (1200, 1200, 1200)))
        expect(Reason.BAD_RATE, MsgType.BEGIN, begin_payload(2, 30, 60, 0, (1200, 1200)))
        expect(Reason.TOO_BIG, MsgType.BEGIN, begin_payload(2, 50, 101, 0, (1200, 1200)))
        expect(Reason.UNKNOWN_TYPE, 0x42)
        status = wait_frames(board, 60)
    assert len(rejections) == 9
    # static data + the deepest stack seen still leave a quarter of the 2 KiB
    assert status.stack_free_bytes >= 512, status.stack_free_bytes
    assert (status.source, status.crc16, status.mode) == ("flash", fw.table.crc16, "playing")
    # never disturbed: after the power-on ramp, the compiled table to the end
    k = ramp_frames(sim.record, fw.table)
    assert k >= 1
    for j in range(2):
        widths = steady_widths(sim.record, j, skip=k)
        assert len(widths) > 55  # more than one pass through the table
        assert np.array_equal(widths, fw.table.pulses_us[np.arange(len(widths)) % 50, j])


def test_line_corruption_is_detected_and_retries_run_once(fw):
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        board.hello()
        board.request(MsgType.BEGIN, begin_payload(2, 50, 40, 0, (1200, 1200)))
        # counted from here: bytes lost while the board was still starting up count too
        bad_before = board.status().bad_frames
        ser = board._serial
        wire = bytearray(encode_frame(Frame(200, MsgType.CHUNK, chunk_payload(0, [1500] * 8))))
        wire[5] ^= 0x10
        good = b"\x00" + encode_frame(Frame(201, MsgType.CHUNK, chunk_payload(0, [1500] * 8)))
        replies = []
        for data in (b"\x00" + bytes(wire), good, good):  # the 2nd good one: a retry
            ser.write(data)
            replies += _replies(ser, 1)
        status = board.status()
    kinds = [(r.seq, r.type, r.payload[:2]) for r in replies]
    assert kinds[0] == (0xFF, MsgType.NAK, bytes([0, Reason.BAD_FRAME]))
    assert kinds[1] == kinds[2] == (201, MsgType.ACK, bytes([MsgType.CHUNK, 8]))
    assert replies[1] == replies[2]
    assert status.bad_frames - bad_before == 1 and status.upload_received == 8 and status.uploading


def _replies(ser, n: int, timeout_s: float = 5.0) -> list:
    """The next ``n`` decoded frames read from ``ser``."""
    got, data, deadline = [], b"", time.monotonic() + timeout_s
    while len(got) < n and time.monotonic() < deadline:
        data += ser.read(ser.in_waiting or 1)
        got = [r[0] for r in wire_frames(np.array([[0, b] for b in data]).reshape(-1, 2))]
        time.sleep(0.002)
    return got


def test_stop_set_and_start(fw):
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        board.hello()
        board.stop()
        stopped = wait_frames(board, 12)  # back to neutral within the slew limit
        board.set_setpoint(0, 1234, timeout_s=30.0)
        manual = wait_frames(board, 12)
        with pytest.raises(LinkError, match=r"outside the limits .*\[900, 2100\] µs; nothing"):
            board.set_setpoint(1, 2200)  # refused by the host; the board refuses it too:
        with pytest.raises(RejectedError, match="OUT_OF_LIMITS"):
            board.request(MsgType.SET, set_payload(1, 2200))
        with pytest.raises(RejectedError, match="BAD_JOINT"):
            board.request(MsgType.SET, set_payload(2, 1500))
        board.start()
        playing = wait_frames(board, 12)  # ramped in, then playing
    assert (stopped.mode, stopped.pulse_us) == ("neutral", (1500, 1500))
    assert manual.mode == "manual" and manual.pulse_us[0] == 1234
    assert playing.mode == "playing" and playing.next_index > 0
    widths0 = steady_widths(sim.record, 0, skip=0)
    assert np.count_nonzero(widths0 == 1234) >= 2  # the held setpoint really pulsed
    assert np.count_nonzero(widths0 == 1500) >= 2
    steps = board_steps(fw.table)  # STOP, SET and START moved within the slew limit
    for j in range(2):
        assert max_step(np.append(1500, steady_widths(sim.record, j))) <= steps[j]


def test_mega_without_table_boots_neutral_and_takes_a_2x500_upload_fast(fw):
    mega = "atmega2560"
    big = sine_table(500, amp=400.0)
    with SimulatedBoard(fw.harness, fw.elf(mega, notable=True), mega) as sim, Board(sim.port) as board:
        info = board.hello()
        boot = board.status()
        with pytest.raises(RejectedError, match="NO_TABLE"):
            board.start()
        upload(board, big, progress=False, max_step_us=(1200, 1200))
        idle = board.status()
        board.start()
        wait_frames(board, 10)
    assert not info.flash_table_valid and info.max_samples >= 500
    assert (boot.mode, boot.source, boot.pulse_us) == ("neutral", "none", (1500, 1500))
    assert (idle.mode, idle.source, idle.length) == ("neutral", "ram", 500)
    rec = sim.record
    rx = wire_frames(rec.rx)
    tx = wire_frames(rec.tx)
    begin = next(r for r in rx if r[0].type == MsgType.BEGIN)
    commit_ack = next(r for r in tx if r[0].type == MsgType.ACK and r[0].payload[:1] == bytes([MsgType.COMMIT]))
    upload_s = (commit_ack[2] - begin[1]) / F
    assert upload_s <= 1.0, upload_s
    for j in range(2):
        widths = steady_widths(rec, j, skip=0)
        s = switch_point(widths, np.array([1500]), big.pulses_us[:, j])
        assert s > 0
