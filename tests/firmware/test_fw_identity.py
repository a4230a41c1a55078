"""Table identity (issue 23): STATUS names the table, `symfish status` prints it, versions."""

from __future__ import annotations

import struct
import time

import pytest

from symfish.cli import main
from symfish.export.formats import write_table
from symfish.link.board import Board, RejectedError
from symfish.link.messages import BoardInfo
from symfish.link.protocol import (
    Frame,
    FrameError,
    FrameSplitter,
    MsgType,
    Reason,
    decode_frame,
    encode_frame,
)
from symfish.link.simulator import SimulatedBoard
from tests.helpers.firmware import sine_table

UNO = "atmega328p"


def test_status_names_the_table_after_an_upload_and_after_a_reset(fw, tmp_path, capsys):
    table = sine_table(80, amp=200.0)
    path = write_table(table, tmp_path / "gait.json")
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim:
        assert main(["upload", str(path), "--port", sim.port]) == 0
        uploaded = capsys.readouterr().out
        assert main(["status", "--port", sim.port]) == 0
        first = capsys.readouterr().out
        sim.reset()
        time.sleep(0.3)
        assert main(["status", "--port", sim.port, "--timeout", "0.5"]) == 0  # reconnect
        second = capsys.readouterr().out
    assert f"checked: the board plays table CRC 0x{table.crc16:04x}, 80 samples of 2 joints at 50 Hz" in uploaded
    assert (
        f"table: ram, CRC 0x{table.crc16:04x}, 80 samples of 2 joints at 50 Hz, slew limit 60/60 µs per frame" in first
    )
    assert "atmega328p, firmware 1.2, link protocol v3" in first
    assert "persisted table (EEPROM): none" in first and "last reset: power-on" in first
    # the reset pin: the RAM table is gone, the compiled one is ready, the cause is named
    assert f"table: flash, CRC 0x{fw.table.crc16:04x}, 50 samples" in second
    assert "mode: neutral" in second and "last reset: external" in second


def test_hello_is_the_same_in_every_version_so_an_old_host_can_name_both(fw):
    """A v2 host sends HELLO (empty) and parses the reply as v2 did; a v2 BEGIN is refused."""
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port) as board:
        replies, split, deadline = [], FrameSplitter(), time.monotonic() + 5
        while not replies and time.monotonic() < deadline:
            board._serial.write(encode_frame(Frame(7, MsgType.HELLO)))
            time.sleep(0.1)
            for enc in split.feed(board._serial.read(board._serial.in_waiting or 1)):
                try:
                    frame = decode_frame(enc)
                except FrameError:
                    continue  # bytes of the board starting up
                if frame.seq == 7 and frame.type == MsgType.ACK:  # not an unsolicited NAK
                    replies.append(frame)
        reply = replies[0]
        info = BoardInfo.from_payload(reply.payload[1:])  # the layout v2 hosts parse
        board.info = info
        with pytest.raises(RejectedError) as err:  # a v2 BEGIN: no slew limits
            board.request(MsgType.BEGIN, struct.pack("<BBHH", 2, 50, 10, 0))
    assert (reply.seq, reply.type, reply.payload[0]) == (7, MsgType.ACK, MsgType.HELLO)
    assert info.proto_version == 3 and info.joints == 2
    assert err.value.reason == Reason.BAD_LENGTH
