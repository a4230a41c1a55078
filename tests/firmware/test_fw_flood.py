"""Serial floods (issue 11, defect 1): the board neither resets nor moves.

Before the fix the main loop drained the receive ring without returning while
bytes kept coming and answered with blocking writes, so the watchdog (fed once
per pass) reset the board within 257 ms of a flood, the uploaded RAM table was
lost and a STOPped board autostarted its compiled table.
"""

from __future__ import annotations

import random
import time

import numpy as np

from symfish.infra.errors import LinkError
from symfish.link.board import Board
from symfish.link.messages import BoardStatus
from symfish.link.protocol import Frame, MsgType, encode_frame
from symfish.link.simulator import SimulatedBoard
from symfish.link.upload import upload
from tests.helpers.firmware import CYCLES_PER_US, sine_table, steady_widths, wait_frames, wire_frames

UNO = "atmega328p"
LINE_BYTES_PER_S = 11_764  # 117 647 baud, 10 bits per byte


def floods() -> dict[str, bytes]:
    """The four floods of the issue, back to back on the wire."""
    rng = random.Random(11)
    corrupted = []
    for i in range(600):
        wire = bytearray(encode_frame(Frame(i % 255, MsgType.STATUS)))
        k = rng.randrange(len(wire) - 1)
        wire[k] = (wire[k] ^ rng.randrange(1, 256)) or 1  # corrupt, keep the delimiter
        corrupted.append(bytes(wire))
    noise = bytes(0 if rng.random() < 0.5 else rng.randrange(1, 256) for _ in range(10_000))
    return {
        "hello x400": b"".join(encode_frame(Frame(i % 255, MsgType.HELLO)) for i in range(400)),
        "corrupted x600": b"".join(corrupted),
        "status x1000": b"".join(encode_frame(Frame(i % 255, MsgType.STATUS)) for i in range(1000)),
        "noise 1e4 half zeros": noise,
    }


def _flood(board: Board, data: bytes, timeout_s: float = 20.0) -> BoardStatus:
    """Write ``data`` at once, then the board's STATUS once it answers again.

    While the flood is still on the line the board NAKs the frames it cut,
    which uses up a request's retries: ask again until the deadline.
    """
    ser = board._serial
    ser.write(data)
    ser.flush()
    time.sleep(len(data) / LINE_BYTES_PER_S)
    deadline = time.monotonic() + timeout_s
    while True:
        ser.reset_input_buffer()
        try:
            return board.status()
        except LinkError:
            if time.monotonic() > deadline:
                raise


def test_floods_neither_reset_nor_start_a_stopped_board(fw):
    table = sine_table(100, amp=200.0, phase=1.0)
    with SimulatedBoard(fw.harness, fw.elf(UNO), UNO) as sim, Board(sim.port, timeout_s=1.0) as board:
        board.hello()
        upload(board, table, progress=False)
        board.stop()
        before = wait_frames(board, 8)  # at neutral within the slew limit (60 µs/frame)
        after = {}
        for name, data in floods().items():
            after[name] = _flood(board, data)
        board.start()
        playing = wait_frames(board, 10)  # ramped in, then the table
    rec = sim.record
    assert len(rec.resets) == 0, f"the board reset at cycles {rec.resets[:, 0].tolist()}"
    for name, st in after.items():
        assert st.frames > before.frames, name  # the same boot, still counting
        assert (st.mode, st.pulse_us) == ("neutral", (1500, 1500)), name
        assert (st.source, st.length, st.crc16) == ("ram", 100, table.crc16), name
        assert st.reset_flags == before.reset_flags, name
    assert (playing.mode, playing.source, playing.crc16) == ("playing", "ram", table.crc16)
    # every pulse from the STOP until the START was neutral: the board never moved
    starts = [r for r in wire_frames(rec.rx) if r[0].type == MsgType.START]
    stops = [r for r in wire_frames(rec.rx) if r[0].type == MsgType.STOP]
    assert len(starts) == 1 and len(stops) == 1
    for j in range(2):
        rises = rec.pulses[j][:, 0]
        held = (rises > stops[0][2] + 6 * 16_000_000 // 50) & (rises < starts[0][2])
        widths = np.rint(rec.pulses[j][held, 1] / CYCLES_PER_US)
        assert len(widths) > 100 and np.all(widths == 1500), j
        # and after the START the uploaded table plays from its first sample
        tail = steady_widths(rec, j)[-3:]
        assert np.isin(tail, table.pulses_us[:, j]).all()
